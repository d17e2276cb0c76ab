#!/usr/bin/env bash
# One task of a Slurm job array foliates one input: task i takes the i-th line of LIST (docs/batch.md).
#   sbatch --array=1-$(wc -l < LIST) scripts/slurm-array.sh LIST OUTDIR [foliate run options]
# Each input gets OUTDIR/NAME (NAME: the file name without its extension, so names must be unique in LIST);
# a folder that already holds report.json is a finished run (foliate writes run folders atomically) and is
# skipped, so resubmitting the array redoes only what failed. The run uses the task's CPUs (--threads).
#SBATCH --job-name=foliate
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=02:00:00
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: slurm-array.sh LIST OUTDIR [foliate run options]" >&2
  exit 64
fi
list=$1
out=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?slurm-array.sh: SLURM_ARRAY_TASK_ID is not set (submit with sbatch --array)}
input=$(sed -n "${task}p" "$list")
if [ -z "$input" ]; then
  echo "slurm-array.sh: $list has no line $task" >&2
  exit 64
fi
name=$(basename "$input")
name=${name%.*}
if [ -f "$out/$name/report.json" ]; then
  echo "slurm-array.sh: $out/$name is finished; skipped"
  exit 0
fi
mkdir -p "$out"
exec "${FOLIATE:-foliate}" run "$input" --out "$out/$name" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
