#!/usr/bin/env bash
# tools/slurm-frames.sh under a real Slurm (issue 27 item 5): starts munged, slurmctld and
# slurmd for one node on localhost (Debian's slurm-wlm 22.05, a minimal slurm.conf in a
# temporary folder), submits the script as a real job array with sbatch, kills one task
# with SIGKILL in the middle of a frame, submits that task index again (the script adds
# --resume), and checks every frame byte for byte against one `relray render` process.
#
#   sudo bash tools/slurm-check.sh [--relray PATH] [--keep]
#
# --relray: the binary the jobs run (default build/relray); --keep: leave the temporary
# folder (confs, daemon logs, job logs, frames) for inspection. It also checks that the
# script's #SBATCH lines took effect: the job name, the log file name
# relray-frames-<job>_<task>.log in the submit folder, 4 CPUs per task and relray run
# with --threads 4.
#
# Needs root (slurmd starts jobs as their user) and the programs of slurm-wlm and munge
# (tools/install-deps.sh installs them). Without them it prints the reason and exits 77
# (ctest's SKIP_RETURN_CODE), unless RELRAY_REQUIRE_SLURM=1 (set by tools/fresh-root-check.sh),
# which makes any missing prerequisite a failure (exit 1): CI cannot pass with it skipped.
# Every wait on Slurm is bounded (none goes on past 240 s from the start; ctest's timeout is
# 300 s), and on every exit, failure and SIGINT/SIGTERM included (not a SIGKILL of this
# script), it cancels its jobs, stops the daemons it started and removes its folder. No
# systemd is used: the daemons are started directly, so it runs in a chroot (as CI's).
set -euo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
relray="$src/build/relray"
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
  --relray) relray="$2"; shift ;;
  --keep) keep=1 ;;
  -h | --help) sed -n '2,21p' "$0"; exit 0 ;;
  *) echo "slurm-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

t0=$(date +%s)
deadline=$((t0 + 240))
say() { echo "slurm-check: [$(($(date +%s) - t0)) s] $*"; }
skip() {
  if [ "${RELRAY_REQUIRE_SLURM:-}" = "1" ]; then
    echo "slurm-check: FAILED: $* and RELRAY_REQUIRE_SLURM=1" >&2
    exit 1
  fi
  echo "slurm-check: skipped: $*"
  exit 77
}

# Prerequisites.
[ "$(id -u)" -eq 0 ] || skip "needs root (slurmd starts the jobs as their user)"
for p in munged slurmctld slurmd sbatch squeue sinfo scancel scontrol timeout; do
  command -v "$p" >/dev/null 2>&1 || skip "no $p on PATH (tools/install-deps.sh installs slurm-wlm and munge)"
done
[ -x "$relray" ] || skip "no relray binary at $relray (build it, or give --relray PATH)"
relray=$(cd "$(dirname "$relray")" && pwd)/$(basename "$relray")

jobs_submitted=()
fail() {
  echo "slurm-check: FAILED: $*" >&2
  exit 1
}

# The pids of the relray processes of the jobs (their -o is in this folder).
relray_pids() {
  local f p
  for f in $(grep -lsF -- "$tmp/frames" /proc/[0-9]*/cmdline 2>/dev/null); do
    p=${f#/proc/}
    p=${p%/cmdline}
    [ "$(tr '\0' '\n' <"$f" 2>/dev/null | head -n 1)" = "$relray" ] && echo "$p"
  done
  return 0
}

stop_pidfile() { # stop_pidfile FILE NAME: TERM, up to 10 s, then KILL.
  local pid
  [ -s "$1" ] || return 0
  pid=$(cat "$1")
  kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  echo "slurm-check: $2 (pid $pid) did not stop on SIGTERM; sending SIGKILL" >&2
  kill -KILL "$pid" 2>/dev/null || true
}

cleanup() {
  local rc=$?
  set +e
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$tmp"/log/*.log "$tmp"/munge/munged.log "$tmp"/submit/*.log; do
      [ -s "$f" ] && { echo "---- $f (last 15 lines)"; tail -n 15 "$f"; }
    done
  fi
  if [ ${#jobs_submitted[@]} -gt 0 ] && [ -s "$tmp/run/slurmctld.pid" ]; then
    timeout 10 scancel "${jobs_submitted[@]}" 2>/dev/null
    for _ in $(seq 50); do
      [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  stop_pidfile "$tmp/run/slurmd.pid" slurmd
  stop_pidfile "$tmp/run/slurmctld.pid" slurmctld
  stop_pidfile "$tmp/run/munged.pid" munged
  # A job's relray that outlived slurmd (none should).
  for p in $(relray_pids); do kill -KILL "$p" 2>/dev/null; done
  if [ "$keep" -eq 1 ]; then
    echo "slurm-check: folder kept: $tmp"
  else
    rm -rf --one-file-system "$tmp"
  fi
  exit "$rc"
}
# The folder of everything: a+x all the way down, as munged requires of its socket's path.
tmp=$(mktemp -d "${TMPDIR:-/tmp}/relray-slurm.XXXXXX")
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
chmod 755 "$tmp"
mkdir -m 755 "$tmp/run"
mkdir -m 700 "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log"
mkdir "$tmp/submit" "$tmp/frames" "$tmp/reference"
export SLURM_CONF="$tmp/slurm.conf"

left() { echo $((deadline - $(date +%s))); }
# wait_for SECONDS WHAT COMMAND...: polls COMMAND every 0.05 s.
wait_for() {
  local limit=$(($(date +%s) + $1)) what=$2
  shift 2
  while ! "$@"; do
    [ "$(date +%s)" -lt "$limit" ] && [ "$(left)" -gt 0 ] || fail "timed out waiting for $what"
    sleep 0.05
  done
}

# Two free TCP ports on 127.0.0.1 (a connection refused means nothing listens there).
free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 40000))
    [ "$p" != "${1:-}" ] || continue
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return 0
    fi
  done
  fail "no free TCP port found"
}
ctld_port=$(free_port)
slurmd_port=$(free_port "$ctld_port")

# slurmd finds its node by the short host name.
node=$(uname -n)
node=${node%%.*}

# munge: a private key and socket, run as root.
head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
chmod 400 "$tmp/munge/munge.key"
munged --socket="$tmp/run/munge.socket" --key-file="$tmp/munge/munge.key" \
  --log-file="$tmp/munge/munged.log" --pid-file="$tmp/run/munged.pid" \
  --seed-file="$tmp/munge/munged.seed" --origin=127.0.0.1 || fail "munged did not start"

# One node of 12 CPUs (more than the machine may have: SlurmdParameters=config_overrides
# keeps it from being drained), so that the three tasks of 4 CPUs each (the script's
# #SBATCH --cpus-per-task=4) run at once. No cgroups anywhere: proctrack/linuxproc,
# task/none, no accounting.
cat >"$SLURM_CONF" <<EOF
ClusterName=relray-check
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$tmp/run/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
MpiDefault=none
ReturnToService=2
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=12 RealMemory=1000 State=UNKNOWN
PartitionName=check Nodes=$node Default=YES MaxTime=10 State=UP
EOF
# slurmd 22.05 always loads a cgroup plugin, and the default (autodetect) fails where
# /sys/fs/cgroup is not mounted (a chroot): cgroup/v1 loads without touching any cgroup
# file system, and nothing here uses one.
echo "CgroupPlugin=cgroup/v1" >"$tmp/cgroup.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
node_idle() { [ "$(timeout 5 sinfo -h -n "$node" -o %T 2>/dev/null)" = "idle" ]; }
wait_for 60 "node $node to be idle (sinfo)" node_idle
say "munged, slurmctld and slurmd running; node $node idle (ports $ctld_port, $slurmd_port)"

# The sequence: 6 frames of scenes/default.json along the hyperbolic worldline, each about
# three seconds at 64x36 and 6144 spp on two cores: long enough that the kill, sent when
# frame 2 appears, lands in frame 3 even when other tests load the machine. (At 2048 spp,
# a second a frame, the test failed once in a loaded ctest -j2 run, its output lost; a
# late kill is the one timing it depends on.)
scene_args=("$src/scenes/default.json" --worldline "$src/scenes/worldline_hyperbolic.csv" --fps 0.25
  --spp 6144 --set 'camera.resolution=[64,36]')
render_args=("${scene_args[@]}" -o "$tmp/frames/f.%04d.exr")
frame() { printf 'f.%04d.exr' "$1"; }

cd "$tmp/submit"
export RELRAY="$relray"
job=$(timeout 30 sbatch --parsable --array=0-2 "$src/tools/slurm-frames.sh" --frames 0:5 "${render_args[@]}") ||
  fail "sbatch refused the array"
job=${job%%;*}
jobs_submitted+=("$job")
say "submitted array job $job (tasks 0-2, frames 0:5: 0:1, 2:3, 4:5)"
log1="$tmp/submit/relray-frames-${job}_1.log"

# Task 1 is running relray: every task's relray has --threads 4 from SLURM_CPUS_PER_TASK.
started() { grep -qs "^slurm-frames: task 1 of 3: frames 2:3" "$log1"; }
wait_for 60 "task 1 to start (its log $log1)" started
three_running() { [ "$(relray_pids | wc -w)" -ge 3 ]; }
wait_for 30 "three relray processes" three_running
for p in $(relray_pids); do
  cmd=$(tr '\0' ' ' <"/proc/$p/cmdline" 2>/dev/null || true)
  [ -z "$cmd" ] || [[ "$cmd" == *" --threads 4 --reproducible --resume"* ]] ||
    fail "a task's relray was not run with --threads 4: $cmd"
done

# Kill task 1 once frame 2 is written (it has its final name only when complete), in the
# middle of frame 3.
frame2_done() { [ -e "$tmp/frames/$(frame 2)" ]; }
wait_for 120 "task 1 to write frame 2" frame2_done
timeout 10 scancel --signal=KILL "${job}_1" || fail "scancel could not kill task ${job}_1 (finished already?)"
say "task ${job}_1 killed (SIGKILL) after frame 2"

array_done() { [ -z "$(timeout 5 squeue -h -j "$job" -o %i 2>/dev/null)" ]; }
wait_for "$(left)" "array job $job to finish" array_done
[ ! -e "$tmp/frames/$(frame 3)" ] || fail "task 1 wrote frame 3 before the kill reached it"
for k in 0 1 2 4 5; do [ -s "$tmp/frames/$(frame "$k")" ] || fail "frame $k missing after the array"; done
info=$(timeout 10 scontrol show job "${job}_1")
state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$info" | head -n 1)
[ "$state" != "COMPLETED" ] || fail "task ${job}_1 is COMPLETED although it was killed"
# The #SBATCH lines: job name, 4 CPUs per task, the log's name (in the submit folder).
grep -q "JobName=relray-frames" <<<"$info" || fail "the job is not named relray-frames: $info"
grep -q "CPUs/Task=4" <<<"$info" || fail "the task did not get 4 CPUs per task: $info"
for t in 0 1 2; do
  [ -s "$tmp/submit/relray-frames-${job}_$t.log" ] || fail "no log relray-frames-${job}_$t.log in the submit folder"
done
say "array done: frames 0-2 and 4-5 written, frame 3 not; task 1 ended $state; #SBATCH name, CPUs and log names took effect"

# Submit task index 1 again: a one-task array, which renders what is missing of 0:5. The
# complete frames must not be written again (same inode and modification time).
stamps() { for k in 0 1 2 4 5; do stat -c "$k %i %y" "$tmp/frames/$(frame "$k")"; done; }
before=$(stamps)
job2=$(timeout "$(left)" sbatch --parsable --wait --array=1 "$src/tools/slurm-frames.sh" --frames 0:5 "${render_args[@]}") ||
  fail "the re-submitted task failed"
job2=${job2%%;*}
jobs_submitted+=("$job2")
log2="$tmp/submit/relray-frames-${job2}_1.log"
grep -q "^slurm-frames: task 1 of 1: frames 0:5" "$log2" || fail "unexpected task line in $log2"
[ "$(stamps)" = "$before" ] || fail "the re-submitted task wrote complete frames again: $before -> $(stamps)"
[ -s "$tmp/frames/$(frame 3)" ] || fail "the re-submitted task did not write frame 3"
say "re-submitted task ${job2}_1 left the 5 complete frames untouched (--resume) and wrote frame 3"

# One process, as the reference.
"$relray" render "${scene_args[@]}" -o "$tmp/reference/f.%04d.exr" --frames 0:5 --reproducible -q >/dev/null ||
  fail "the one-process render failed"
for k in 0 1 2 3 4 5; do
  cmp "$tmp/reference/$(frame "$k")" "$tmp/frames/$(frame "$k")" || fail "frame $k differs from the one-process render"
done
left_over=$(cd "$tmp/frames" && ls -A | grep -v '^f\.000[0-5]\.exr$' || true)
[ -z "$left_over" ] || fail "files other than the 6 frames in the frames folder: $left_over"
say "passed: 6 frames of the Slurm array (one task killed mid-frame and re-submitted) equal one process byte for byte"
