#!/usr/bin/env bash
# Splits a frame range into chunks, one "A:B" per line, for one render job each
# (GNU parallel, a shell loop, any scheduler). Every chunk prepares the scene once and
# renders its frames in one process; frames do not depend on which chunk renders them.
#
# usage: tools/frame-ranges.sh FIRST:LAST FRAMES_PER_CHUNK
# e.g.   tools/frame-ranges.sh 0:95 24   prints 0:23, 24:47, 48:71, 72:95
set -euo pipefail
die() { echo "frame-ranges: error: $*" >&2; exit 1; }
[ $# -eq 2 ] || die "usage: tools/frame-ranges.sh FIRST:LAST FRAMES_PER_CHUNK"
[[ "$1" =~ ^([0-9]+):([0-9]+)$ ]] || die "expected FIRST:LAST with whole numbers, got '$1'"
first=$((10#${BASH_REMATCH[1]})) last=$((10#${BASH_REMATCH[2]}))
[ "$first" -le "$last" ] || die "FIRST must be <= LAST, got '$1'"
[[ "$2" =~ ^[1-9][0-9]*$ ]] || die "FRAMES_PER_CHUNK: expected a whole number >= 1, got '$2'"
for ((a = first; a <= last; a += $2)); do
  b=$((a + $2 - 1))
  echo "$a:$((b < last ? b : last))"
done
