#!/usr/bin/env bash
# scripts/slurm-array.sh under a real Slurm: a private controller and one node (this machine) on free loopback
# ports, with their own munge daemon and key, all in a temporary folder; two inputs submitted as an array with
# sbatch --wait, then the same array again, which must skip both. Every daemon is stopped on every way out.
# usage: test_slurm_array.sh FOLIATE_BINARY SOURCE_DIR SCRATCH_DIR
set -euo pipefail
tool=$(realpath "$1")
src=$(realpath "$2")
dir=$3
rm -rf "$dir"
mkdir -p "$dir"
source "$(dirname "${BASH_SOURCE[0]}")/batch_inputs.sh"
for program in slurmctld slurmd sbatch squeue scancel sinfo munged; do
  command -v "$program" > /dev/null || fail "$program not found: install Slurm with FOLIATE_SLOW=1 scripts/setup"
done

# The daemons' folder is outside the build tree: munge refuses a socket folder whose parents others may write
# to, and Unix socket paths must stay short.
run=$(mktemp -d /tmp/foliate-slurm.XXXXXX)
daemons=()
alive() {
  for pid in "${daemons[@]}"; do kill -0 "$pid" 2> /dev/null && return 0; done
  return 1
}
stop_daemons() {
  # Jobs are cancelled first: a job's slurmstepd outlives slurmd by design, and would go on running foliate.
  if [ ${#daemons[@]} -gt 1 ]; then
    scancel --quiet --user="$(id -un)" 2> /dev/null || true
    for _ in $(seq 25); do [ -z "$(squeue -h 2> /dev/null)" ] && break; sleep 0.2; done
  fi
  # TERM is the daemons' own way to shut down; KILL for one that does not.
  for signal in TERM KILL; do
    for pid in "${daemons[@]}"; do kill -"$signal" "$pid" 2> /dev/null || true; done
    for _ in $(seq 25); do alive || break; sleep 0.2; done
  done
  rm -rf "$run"
}
on_exit() {
  code=$?
  if [ $code != 0 ]; then
    for log in "$run"/log/* "$dir"/*.log; do
      [ -f "$log" ] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }
    done
  fi
  stop_daemons
  exit $code
}
trap on_exit EXIT
trap 'exit 130' INT TERM

# munge: Slurm's own authentication, with a private key and socket.
mkdir -p "$run/munge" "$run/log" "$run/state" "$run/spool"
chmod 755 "$run" "$run/munge"
head -c 1024 /dev/urandom > "$run/munge/key"
chmod 600 "$run/munge/key"
munged --foreground --socket="$run/munge/socket" --key-file="$run/munge/key" --log-file="$run/log/munged.log" \
  --pid-file="$run/munge/pid" --seed-file="$run/munge/seed" > /dev/null 2>&1 &
daemons+=($!)

ports=$(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
read -r ctld_port node_port <<< "$ports"
host=$(hostname -s)
# The node as slurmd measures it (CPUs, sockets, memory), so the controller does not drain it for a mismatch.
node=$(slurmd -C | head -n 1)
export SLURM_CONF=$run/slurm.conf
cat > "$SLURM_CONF" << EOF
ClusterName=foliatetest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$run/munge/socket
StateSaveLocation=$run/state
SlurmdSpoolDir=$run/spool
SlurmctldPidFile=$run/slurmctld.pid
SlurmdPidFile=$run/slurmd.pid
SlurmctldLogFile=$run/log/slurmctld.log
SlurmdLogFile=$run/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
ReturnToService=2
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
for _ in $(seq 50); do [ -S "$run/munge/socket" ] && break; sleep 0.2; done
slurmctld -D -i > "$run/log/slurmctld.out" 2>&1 &
daemons+=($!)
slurmd -D > "$run/log/slurmd.out" 2>&1 &
daemons+=($!)
# A watcher stops them too when this script is killed outright (ctest's timeout sends SIGKILL, and no trap
# runs); after a normal exit it finds the folder gone and ends.
( while kill -0 $$ 2> /dev/null && [ -d "$run" ]; do sleep 1; done; [ -d "$run" ] && stop_daemons ) \
  > /dev/null 2>&1 &
state=
for _ in $(seq 60); do
  state=$(sinfo -h -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the Slurm node did not come up (state '${state:-none}')"

two_inputs "$dir"
opts=("${quick[@]}" --quiet)

# docs/batch.md's command; sbatch passes FOLIATE on (its default --export=ALL). --wait returns the largest
# exit code of the array's tasks.
submit() {  # log-prefix
  FOLIATE=$tool timeout 300 sbatch --quiet --array=1-2 --wait --chdir="$dir" --output="$dir/$1-%a.log" \
    "$src/scripts/slurm-array.sh" "$dir/list.txt" "$dir/out" "${opts[@]}"
}
submit first || fail "the array's first submission"
for name in a b; do
  [ -f "$dir/out/$name/report.json" ] || fail "no $dir/out/$name/report.json"
  # 2: the script's #SBATCH --cpus-per-task, which Slurm hands the task as SLURM_CPUS_PER_TASK.
  [ "$(threads "$dir/out/$name/report.json")" = 2 ] || fail "$name did not run on the task's 2 CPUs"
done
before=$(stat -c %Y "$dir/out/a/report.json" "$dir/out/b/report.json")
submit again || fail "the array's second submission"
for task in 1 2; do
  grep -q skipped "$dir/again-$task.log" || fail "task $task ran again: $(cat "$dir/again-$task.log")"
done
[ "$(stat -c %Y "$dir/out/a/report.json" "$dir/out/b/report.json")" = "$before" ] ||
  fail "the second submission rewrote a finished folder"
echo "slurm array: a private controller ran both tasks, and skipped both when they were submitted again"
