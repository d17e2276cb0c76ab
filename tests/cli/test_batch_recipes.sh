#!/usr/bin/env bash
# docs/batch.md's two recipes, run for real on two small inputs written here: the Slurm array script's task
# logic (SLURM_ARRAY_TASK_ID set by hand, as sbatch would) and the GNU parallel command with its --resume-failed.
# usage: test_batch_recipes.sh FOLIATE_BINARY SOURCE_DIR SCRATCH_DIR
set -euo pipefail
tool=$1
src=$2
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
source "$(dirname "${BASH_SOURCE[0]}")/batch_inputs.sh"

two_inputs "$dir"
opts=("${quick[@]}" --quiet)

# Slurm: one task per line; the task's CPUs become --threads; a finished folder is skipped; no line is 64.
for task in 1 2; do
  SLURM_ARRAY_TASK_ID=$task SLURM_CPUS_PER_TASK=2 FOLIATE=$tool "$src/scripts/slurm-array.sh" "$dir/list.txt" \
    "$dir/slurm" "${opts[@]}" || fail "slurm task $task"
done
for name in a b; do
  [ -f "$dir/slurm/$name/report.json" ] || fail "slurm: no $dir/slurm/$name/report.json"
  [ "$(threads "$dir/slurm/$name/report.json")" = 2 ] || fail "slurm: $name did not run on the task's 2 CPUs"
done
before=$(stat -c %Y "$dir/slurm/a/report.json")
again=$(SLURM_ARRAY_TASK_ID=1 FOLIATE=$tool "$src/scripts/slurm-array.sh" "$dir/list.txt" "$dir/slurm" "${opts[@]}")
[[ "$again" == *skipped* ]] || fail "slurm: a finished task ran again: $again"
[ "$(stat -c %Y "$dir/slurm/a/report.json")" = "$before" ] || fail "slurm: the finished folder was rewritten"
set +e
SLURM_ARRAY_TASK_ID=3 FOLIATE=$tool "$src/scripts/slurm-array.sh" "$dir/list.txt" "$dir/slurm" 2> /dev/null
code=$?
env -u SLURM_ARRAY_TASK_ID FOLIATE=$tool "$src/scripts/slurm-array.sh" "$dir/list.txt" "$dir/slurm" 2> /dev/null
unset_code=$?
set -e
[ $code = 64 ] || fail "slurm: a task past the list's end gave $code, not 64"
[ $unset_code != 0 ] || fail "slurm: no SLURM_ARRAY_TASK_ID was accepted"

# GNU parallel: docs/batch.md's command; a second run with the same joblog redoes nothing.
mkdir -p "$dir/parallel"
run_parallel() {
  parallel -j 2 --joblog "$dir/joblog" --resume-failed \
    "test -f $dir/parallel/{/.}/report.json || $tool run {} --out $dir/parallel/{/.} --threads 1 ${opts[*]}" \
    :::: "$dir/list.txt"
}
run_parallel || fail "parallel"
for name in a b; do
  [ -f "$dir/parallel/$name/report.json" ] || fail "parallel: no $dir/parallel/$name/report.json"
  [ "$(threads "$dir/parallel/$name/report.json")" = 1 ] || fail "parallel: $name ignored --threads 1"
done
before=$(stat -c %Y "$dir/parallel/b/report.json")
run_parallel || fail "parallel rerun"
[ "$(stat -c %Y "$dir/parallel/b/report.json")" = "$before" ] || fail "parallel: the rerun redid a finished input"
[ "$(grep -c . "$dir/joblog")" = 3 ] || fail "parallel: the joblog should hold a header and two jobs"
# Without the joblog every job runs again, and the report.json test skips the finished folders.
rm "$dir/joblog"
run_parallel || fail "parallel rerun without the joblog"
[ "$(stat -c %Y "$dir/parallel/b/report.json")" = "$before" ] || fail "parallel: a rerun without the joblog redid b"
echo "batch recipes: slurm array task logic and GNU parallel pass"
