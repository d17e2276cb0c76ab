#!/usr/bin/env bash
# foliate batch (docs/batch.md, docs/cli.md) run for real on small inputs written here: a bad input fails with its
# exit code while the others finish, summary.json agrees with each run's report.json, a rerun skips the finished
# inputs without touching them, duplicate names are refused, a run killed by a signal or an interrupted
# batch is reported as such and redone by the next batch, and --max-memory reaches every run.
# usage: test_batch.sh FOLIATE_BINARY SCRATCH_DIR
set -euo pipefail
tool=$1
dir=$2
rm -rf "$dir"
mkdir -p "$dir/sub"
source "$(dirname "${BASH_SOURCE[0]}")/batch_inputs.sh"
cd "$dir"
# Runs foliate batch with stderr to ERR_FILE and leaves its exit code in $code.
batch() {  # ERR_FILE batch-arguments...
  local err=$1
  shift
  set +e
  "$tool" batch "$@" 2> "$err"
  code=$?
  set -e
}
py=/usr/bin/python3

# a, b (scaled and moved), sub/a (a second "a"); open.off lacks a face (65).
two_inputs .
octahedron 1 0 > sub/a.off
octahedron 1 0 7 > open.off

# 1. Two good inputs and a bad one, two at a time: the bad one fails with 65, the others finish; exit 1.
batch first.err a.off open.off b.off --out out -j 2 "${quick[@]}"
[ $code = 1 ] || fail "a batch with a failed input exited $code, not 1: $(cat first.err)"
grep -q "open failed, exit 65" first.err || fail "no progress line for the failed input: $(cat first.err)"
[ -f out/summary.md ] || fail "no summary.md"
# summary.json against each run's report.json: every figure is the run's.
$py - out <<'EOF' || fail "summary.json of the first batch"
import json, os, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
by = {e["name"]: e for e in s["inputs"]}
assert [e["name"] for e in s["inputs"]] == ["a", "open", "b"], s["inputs"]
assert s["totals"] == {"inputs": 3, "converged": 0, "not_converged": 2, "failed": 1, "skipped": 0,
                       "interrupted": 0, "not_started": 0}, s["totals"]
assert s["jobs"] == 2 and not s["interrupted"], s
bad = by["open"]
assert bad["outcome"] == "failed" and bad["exit_code"] == 65 and bad["report"] is None, bad
assert "not closed" in bad["reason"], bad["reason"]
assert "not closed" in open(bad["log"]).read()
assert not os.path.exists(os.path.join(out, "open"))
for name in ("a", "b"):
    e, r = by[name], json.load(open(os.path.join(out, name, "report.json")))
    f, m = e["report"], r["metrics"]
    assert e["outcome"] == "not_converged" and e["exit_code"] == 0 and e["reason"] == r["stop_reason"] == "max_steps", e
    assert e["wall_s"] > 0 and e["wall_s"] <= s["wall_s"], e
    assert f["converged"] == r["converged"] and f["stop_reason"] == r["stop_reason"] and f["steps"] == r["steps"] == 1
    assert f["leaves"] == len(r["leaves"]) == 2 and f["threads"] == r["threads"] == s["threads_per_run"]
    assert f["total_s"] == r["timing"]["total_s"] and f["peak_rss_mb"] == r["peak_rss_mb"]
    for key in ("final_sphericity", "initial_surface_error", "moment_drift", "volume_growth_error", "nesting_violations"):
        assert f[key] == m[key], (name, key, f[key], m[key])
    assert r["input"] == name + ".off", r["input"]
md = open(os.path.join(out, "summary.md")).read()
assert "| open.off | failed | 65 |" in md and "| a.off | not_converged | 0 | max_steps |" in md, md
EOF

# 2. The same batch again: a and b are skipped, their folders untouched; the bad input fails again.
before=$(stat -c '%i %Y' out/a/report.json out/b/report.json)
batch second.err a.off open.off b.off --out out -j 2 "${quick[@]}"
[ $code = 1 ] || fail "the rerun exited $code, not 1"
grep -q "2 of 3 inputs already finished" second.err || fail "the rerun did not say what it skipped: $(cat second.err)"
[ "$(stat -c '%i %Y' out/a/report.json out/b/report.json)" = "$before" ] || fail "the rerun rewrote a finished folder"
$py - out <<'EOF' || fail "summary.json of the rerun"
import json, os, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
by = {e["name"]: e for e in s["inputs"]}
assert s["totals"]["skipped"] == 2 and s["totals"]["failed"] == 1, s["totals"]
for name in ("a", "b"):
    e, r = by[name], json.load(open(os.path.join(out, name, "report.json")))
    assert e["outcome"] == "skipped" and e["exit_code"] is None and e["wall_s"] is None, e
    assert e["report"]["initial_surface_error"] == r["metrics"]["initial_surface_error"]
assert by["open"]["exit_code"] == 65
EOF

# 3. Two inputs named a: refused before anything is written (64).
batch dup.err a.off sub/a.off --out dup "${quick[@]}"
[ $code = 64 ] || fail "duplicate names gave $code, not 64"
grep -q "a.off and sub/a.off would both write dup/a" dup.err || fail "duplicate names: $(cat dup.err)"
[ ! -e dup ] || fail "a refused batch created its folder"

# 4. Long runs: one is killed by SIGSEGV (a crash: failed, the other keeps running), then the batch gets SIGINT,
#    passes it on and exits 130 with the interrupted run's leaves written; the next batch redoes both.
long=(--backend levelset --ls-resolution 16 --ls-original-resolution 16 --leaves 2 --max-steps 100000
      --sphericity 1e-9 --time-budget 40 --no-pictures)
# AddressSanitizer takes the SIGSEGV sent below for a memory fault of the run (a report, exit 1); handle_segv=0
# leaves it to kill the run as it kills an uninstrumented one. Other builds ignore ASAN_OPTIONS.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}handle_segv=0" "$tool" batch a.off b.off --out long -j 2 "${long[@]}" \
  2> long.err &
batch=$!
wait_for() {  # text: poll long.err for up to 30 s
  for _ in $(seq 300); do
    grep -q "$1" long.err && return 0
    sleep 0.1
  done
  fail "no '$1' in the batch's stderr: $(cat long.err)"
}
# A SIGINT that comes before a run's main() installs its handler ends the run at once, without a report. Startup
# is not bounded in time (a sanitized binary takes about 2 s to reach main), so wait for the handler itself:
# bit 1 (SIGINT) of SigCgt in /proc/PID/status.
wait_for_handler() {  # input: poll for up to 30 s
  local pid mask
  for _ in $(seq 300); do
    pid=$(pgrep -P $batch -f " run $1 " || true)
    mask=$([ -n "$pid" ] && awk '/^SigCgt:/ {print $2}' "/proc/$pid/status" 2> /dev/null || true)
    [ -n "$mask" ] && (( 0x$mask & 2 )) && return 0
    sleep 0.1
  done
  fail "the run of $1 did not install its SIGINT handler: $(cat long.err)"
}
wait_for "running 2"
wait_for_handler a.off
wait_for_handler b.off
sleep 1
kill -SEGV "$(pgrep -P $batch -f ' run a.off ')"
wait_for "a failed"
kill -INT $batch
set +e
wait $batch
code=$?
set -e
[ $code = 130 ] || fail "the interrupted batch exited $code, not 130: $(cat long.err)"
$py - long <<'EOF' || fail "summary.json of the interrupted batch"
import json, os, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
by = {e["name"]: e for e in s["inputs"]}
assert s["interrupted"], s
a, b = by["a"], by["b"]
assert a["outcome"] == "failed" and a["signal"] == 11 and a["exit_code"] == 139 and "signal 11" in a["reason"], a
assert b["outcome"] == "interrupted" and b["exit_code"] == 130, b
r = json.load(open(os.path.join(out, "b", "report.json")))
assert r["stop_reason"] == "interrupted" and b["report"]["steps"] == r["steps"], (b, r["stop_reason"])
EOF
"$tool" batch a.off b.off --out long -j 2 "${quick[@]}" 2> redo.err || fail "the batch after the interrupt: $(cat redo.err)"
grep -q "redoing 1 interrupted (b)" redo.err || fail "the batch did not say it redoes b: $(cat redo.err)"
$py - long <<'EOF' || fail "summary.json of the batch after the interrupt"
import json, os, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
assert [e["outcome"] for e in s["inputs"]] == ["not_converged", "not_converged"], s["inputs"]
assert json.load(open(os.path.join(out, "b", "report.json")))["stop_reason"] == "max_steps"
EOF

# 6. --max-memory is passed on to each run: below any process's needs, every run stops on it (70) with its leaf 0
#    and report, and is failed with the report's figures.
batch memory.err a.off --out memory "${quick[@]}" --max-memory 1
[ $code = 1 ] || fail "a batch whose runs exceed --max-memory exited $code, not 1: $(cat memory.err)"
$py - memory <<'EOF' || fail "summary.json of the batch with --max-memory 1"
import json, os, sys
out = sys.argv[1]
s = json.load(open(os.path.join(out, "summary.json")))
assert "--max-memory=1" in s["run_options"], s["run_options"]
a = s["inputs"][0]
assert a["outcome"] == "failed" and a["exit_code"] == 70 and a["report"]["stop_reason"] == "max_memory", a
r = json.load(open(os.path.join(out, "a", "report.json")))
assert r["options"]["max_memory_mb"] == 1 and r["stopped"]["reason"] == "max_memory", r["stopped"]
EOF
echo "foliate batch: failed input, summary, rerun, duplicate names, crash, interrupt and --max-memory pass"
