#!/usr/bin/env bash
#SBATCH --job-name=relray-frames
#SBATCH --cpus-per-task=4
#SBATCH --output=relray-frames-%A_%a.log
# A Slurm job array that renders one frame sequence: task i of N renders the i-th of N
# contiguous parts of the frame range, in one process (the scene prepared once per task).
# A frame's bytes depend only on the scene, the options and its frame number (with
# --reproducible, which this script adds), so the frames equal those of a single run.
#
# usage: sbatch --array=0-N1 tools/slurm-frames.sh --frames FIRST:LAST RENDER_ARGS...
#   RENDER_ARGS are those of `relray render` (scene, --worldline, --fps or --per-row, -o
#   with a %04d field, ...). The task adds --frames (its part), --threads
#   $SLURM_CPUS_PER_TASK, --reproducible and --resume (a re-submitted array skips the frames
#   that are already complete).
# e.g.   sbatch --array=0-7 tools/slurm-frames.sh --frames 0:72 scenes/fig8_accelerating.json \
#            --worldline scenes/fig8_worldline.csv --fps 8 -o out/fig8.%04d.exr
#   (the 73 frames 0 to 72 that the worldline holds at 8 frames per unit of tau: task 0
#   writes out/fig8.0000.exr to out/fig8.0008.exr, ..., task 7 out/fig8.0063.exr to
#   out/fig8.0072.exr, each task's output going to relray-frames-<job id>_<task id>.log,
#   run from the repository root after the README's build). A task
#   starts in the folder sbatch was run from, so relative names resolve there: on a cluster
#   of several nodes that folder, the inputs and the output folder must be shared by all.
# tools/slurm-check.sh runs this script under a real one-node Slurm; the set-up for a
# cluster is in docs/worldlines.md ("Running on a Slurm cluster").
# The relray binary: $RELRAY if set, else build/relray in the submit folder, else relray on
# PATH (sbatch runs a copy of this script, so it cannot look next to itself).
set -euo pipefail
die() { echo "slurm-frames: error: $*" >&2; exit 1; }

[ "${1:-}" = "--frames" ] && [ $# -ge 3 ] || die "usage: sbatch --array=0-N1 tools/slurm-frames.sh --frames FIRST:LAST RENDER_ARGS..."
[[ "$2" =~ ^([0-9]+):([0-9]+)$ ]] || die "--frames: expected FIRST:LAST with whole numbers, got '$2'"
first=$((10#${BASH_REMATCH[1]})) last=$((10#${BASH_REMATCH[2]}))
[ "$first" -le "$last" ] || die "--frames: FIRST must be <= LAST, got '$2'"
shift 2
: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch --array=0-N1)}"
: "${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task (submit with sbatch --array=0-N1)}"
min="${SLURM_ARRAY_TASK_MIN:-0}"
task=$((SLURM_ARRAY_TASK_ID - min)) tasks="$SLURM_ARRAY_TASK_COUNT"
[ "$task" -ge 0 ] && [ "$task" -lt "$tasks" ] || die "task $SLURM_ARRAY_TASK_ID is outside the array ($min to $((min + tasks - 1)); give --array as a contiguous range)"

# Contiguous parts whose sizes differ by at most one frame.
total=$((last - first + 1))
a=$((first + task * total / tasks))
b=$((first + (task + 1) * total / tasks - 1))
if [ "$a" -gt "$b" ]; then
  echo "slurm-frames: task $SLURM_ARRAY_TASK_ID has no frames ($total frames for $tasks tasks)"
  exit 0
fi

relray="${RELRAY:-}"
if [ -z "$relray" ] && [ -x "${SLURM_SUBMIT_DIR:-.}/build/relray" ]; then relray="${SLURM_SUBMIT_DIR:-.}/build/relray"; fi
[ -n "$relray" ] || relray="$(command -v relray || true)"
[ -n "$relray" ] && [ -x "$relray" ] || die "no relray binary (set RELRAY=/path/to/relray)"

echo "slurm-frames: task $SLURM_ARRAY_TASK_ID of $tasks: frames $a:$b"
exec "$relray" render "$@" --frames "$a:$b" --threads "${SLURM_CPUS_PER_TASK:-1}" --reproducible --resume
