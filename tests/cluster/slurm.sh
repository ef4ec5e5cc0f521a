#!/usr/bin/env bash
# tests/cluster/slurm.sh - runs README's Slurm recipe ("Tiles and many
# machines") on a private one-node Slurm on this host and checks the merged
# image against the whole render, byte for byte; then makes one tile task
# fail, checks that the afterok merge never runs, and runs README's re-run of
# the failed tasks. The sbatch file and the commands are taken from README's
# blocks marked "<!-- tests/cluster/slurm.sh: NAME -->", so the manual cannot
# drift from what is tested.
#
#   tests/cluster/slurm.sh [BUILD_DIR]      (default: build; needs BUILD_DIR/raycast)
#
# Installs slurm-wlm and munge with apt-get when missing (root only). Starts
# munged, slurmctld and slurmd from a configuration in a temporary folder
# (loopback, free ports, state, spool, logs, pid files, munge key and socket
# all there), stops exactly those daemons by process id and removes the
# folder on exit. Exit 0: passed; 77: skipped (Slurm cannot be installed or
# started here); 1: a check failed; 2: bad usage.
set -euo pipefail
export LC_ALL=C

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" 2>/dev/null && pwd) || { echo "slurm.sh: error: no build folder '${1:-build}'" >&2; exit 2; }
[[ -x $build/raycast ]] || { echo "slurm.sh: error: no $build/raycast: build it first" >&2; exit 2; }
readme=$root/README.md
bound=300                       # seconds any one wait may take
deadline=$((SECONDS + bound))

say() { echo "slurm.sh: [${SECONDS}s] $*" >&2; }
fail() { say "FAILED: $*"; show_logs; exit 1; }
skip() { say "SKIPPED: $*"; show_logs; exit 77; }
show_logs() {
  [[ -n ${work:-} && -d $work/log ]] || return 0
  local f
  for f in "$work"/log/*.log; do [[ -s $f ]] && { echo "--- $f (tail)" >&2; tail -n 15 "$f" >&2; }; done
  return 0
}

install_slurm() {
  command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
    command -v sbatch >/dev/null && command -v munged >/dev/null && return 0
  [[ $(id -u) == 0 ]] || skip "Slurm is not installed and installing needs root"
  command -v apt-get >/dev/null || skip "Slurm is not installed and there is no apt-get"
  say "installing slurm-wlm and munge"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge; } >&2 ||
    skip "apt-get could not install slurm-wlm and munge"
}

# The block after README's marker line "<!-- tests/cluster/slurm.sh: NAME -->".
readme_block() {
  python3 - "$readme" "$1" <<'PY'
import sys
lines = open(sys.argv[1], encoding="utf-8").read().split("\n")
marker = f"<!-- tests/cluster/slurm.sh: {sys.argv[2]} -->"
hits = [i for i, line in enumerate(lines) if line.strip() == marker]
if len(hits) != 1 or not lines[hits[0] + 1].startswith("```"):
    sys.exit(f"README.md: want one '{marker}' followed by a fenced block, found {len(hits)}")
body = []
for line in lines[hits[0] + 2:]:
    if line.startswith("```"):
        print("\n".join(body))
        sys.exit(0)
    body.append(line)
sys.exit(f"README.md: the block after '{marker}' is not closed")
PY
}

free_ports() {
  python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))'
}

write_config() {
  local node ctld_port slurmd_port
  node=$(hostname -s)
  read -r ctld_port slurmd_port < <(free_ports)
  # slurmd -C prints this host's real CPUs, sockets, cores and memory.
  local hw
  hw=$(slurmd -C | sed -n 's/^NodeName=[^ ]* //p')
  [[ -n $hw ]] || skip "slurmd -C reported no hardware"
  cat >"$work/slurm.conf" <<CONF
ClusterName=raycastci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$(id -un)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
# No cgroups: this may run in a container.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# Start each array task as soon as the node is free (by default a batch
# job may wait 3 s, which makes 8 tiny tasks take half a minute).
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
}

pids=()
start_daemons() {
  mkdir -p "$work"/{munge,state,spool,log}
  chmod 755 "$work/munge"     # munged wants its socket reachable by all
  dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$work/munge/munge.key"
  munged --foreground --force --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" \
         --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
         --seed-file="$work/munge/munged.seed" 2>>"$work/log/munged.log" &
  pids+=($!)
  wait_for 20 "munged to answer" munge_answers || skip "munged does not start"
  slurmctld -D -f "$work/slurm.conf" 2>>"$work/log/slurmctld.log" &
  pids+=($!)
  slurmd -D -f "$work/slurm.conf" 2>>"$work/log/slurmd.log" &
  pids+=($!)
  wait_for 60 "the node to be idle" node_idle || skip "slurmctld and slurmd do not bring the node up"
}
munge_answers() { munge -n --socket="$work/munge/munge.socket" </dev/null 2>/dev/null | unmunge --socket="$work/munge/munge.socket" >/dev/null 2>&1; }
node_idle() {
  local pid
  for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null || skip "a daemon (process $pid) exited at start"; done
  [[ $(sinfo -h -N -o %T 2>/dev/null) == idle ]]
}

stop_daemons() {
  local pid i
  ((${#pids[@]})) || return 0
  if ((${#pids[@]} > 1)) && kill -0 "${pids[1]}" 2>/dev/null; then   # the controller runs: cancel what is left
    scancel --quiet --full "--user=$(id -un)" 2>/dev/null || true
    wait_for 20 "the jobs to end" no_jobs 2>/dev/null || true
  fi
  wait_for 10 "the job steps to end" no_steps 2>/dev/null || kill -KILL $(our_steps) 2>/dev/null || true
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    pid=${pids[i]}
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null || true
  done
}
# The slurmstepd processes of this Slurm: they carry its SLURM_CONF from slurmd.
our_steps() {
  local pid
  for pid in $(pgrep -x slurmstepd); do
    [[ $(cut -d' ' -f3 "/proc/$pid/stat" 2>/dev/null) != Z ]] &&
      tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qxF "SLURM_CONF=$SLURM_CONF" && echo "$pid"
  done
  return 0
}
no_steps() { [[ -z $(our_steps) ]]; }
no_jobs() { [[ -z $(squeue -h -o %i 2>/dev/null) ]]; }

cleanup() {
  local status=$?
  stop_daemons
  rm -rf "$work"
  exit "$status"
}

# wait_for SECONDS WHAT COMMAND...: polls COMMAND until it succeeds, at most
# SECONDS and never past the script's own bound.
wait_for() {
  local limit=$((SECONDS + $1)) what=$2
  shift 2
  ((limit < deadline)) || limit=$deadline
  until "$@"; do
    ((SECONDS < limit)) || { say "gave up waiting for $what"; return 1; }
    sleep 0.5
  done
}

job_field() {   # job_field JOB FIELD: FIELD=value of each line of scontrol's record
  scontrol -o show job "$1" 2>/dev/null | grep -o "\b$2=[^ ]*" | cut -d= -f2-
}
job_done() { [[ $(job_field "$1" JobState) =~ ^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY)$ ]]; }
array_done() { ! job_field "$1" JobState | grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY)$'; }
merge_stuck() { [[ $(job_field "$1" Reason) == DependencyNeverSatisfied ]]; }
merge_ended_or_stuck() { job_done "$1" || merge_stuck "$1"; }

run_block() {   # runs README's block NAME in this shell: it sets job and merge
  local code
  code=$(readme_block "$1") || fail "README's '$1' block is missing"
  eval "$code" || fail "README's '$1' block failed"
}

check_merged() {
  wait_for 240 "the merge job $merge" merge_ended_or_stuck "$merge" || fail "the merge did not end in time"
  merge_stuck "$merge" && fail "a task failed, the merge is held: $(grep -H . slurm-"$job"_*.out | head -n 3)"
  [[ $(job_field "$merge" JobState) == COMPLETED ]] ||
    fail "the merge job ended $(job_field "$merge" JobState): $(cat slurm-"$merge".out 2>/dev/null)"
  cmp whole.bmp out.bmp || fail "the merged image differs from the whole render"
}

work=$(mktemp -d "${TMPDIR:-/tmp}/raycast-slurm.XXXXXX")
trap cleanup EXIT
trap 'exit 1' INT TERM
install_slurm
write_config
export SLURM_CONF=$work/slurm.conf
start_daemons
say "one-node Slurm up (daemons ${pids[*]})"

export PATH=$build:$PATH
mkdir "$work/run" && cd "$work/run"
cp "$root/testcases/scene06_bunny_1k.txt" scene.txt
cp -r "$root/testcases/mesh" mesh
raycast --quiet scene.txt whole.bmp || fail "the whole render failed"
readme_block render.sbatch >render.sbatch || fail "README's render.sbatch block is missing"

say "README's recipe: array job and afterok merge"
run_block submit
check_merged

say "a failing task: tile 3's output is a folder, so raycast cannot write it"
rm -rf tiles out.bmp slurm-*.out
mkdir -p tiles/3.tile
run_block submit
wait_for 240 "the array job $job" array_done "$job" || fail "the array job did not end in time"
states=$(scontrol -o show job "$job" | grep -o '\bArrayTaskId=[0-9]* .*\bJobState=[A-Z_]*' |
         sed 's/ArrayTaskId=\([0-9]*\) .*JobState=\(.*\)/\1 \2/' | sort -n | paste -sd' ' -)
[[ $states == "0 COMPLETED 1 COMPLETED 2 COMPLETED 3 FAILED 4 COMPLETED 5 COMPLETED 6 COMPLETED 7 COMPLETED" ]] ||
  fail "want only task 3 failed, have: $states"
wait_for 30 "the merge to be held" merge_stuck "$merge" ||
  fail "the merge is $(job_field "$merge" JobState) ($(job_field "$merge" Reason)), not held by its dependency"
[[ ! -e out.bmp ]] || fail "the merge ran although a task failed"
grep -q 'raycast: .*error' "slurm-${job}_3.out" ||
  fail "task 3's log slurm-${job}_3.out does not carry raycast's error: $(cat "slurm-${job}_3.out")"

say "README's re-run of the failed tasks, then the merge"
rmdir tiles/3.tile
stuck=$merge
run_block rerun
[[ $(job_field "$stuck" JobState) == CANCELLED ]] || fail "the held merge $stuck was not cancelled"
[[ $(job_field "$job" ArrayTaskId | paste -sd' ' -) == 3 ]] ||
  fail "the re-run ran tasks '$(job_field "$job" ArrayTaskId | paste -sd' ' -)', want only 3"
check_merged
say "passed: the merged image equals the whole render, after a clean run and after a re-run of task 3"
