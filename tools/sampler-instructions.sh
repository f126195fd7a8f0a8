#!/usr/bin/env bash
# Instructions per film point of PixelSampler (render/sampler.h), measured with callgrind:
# tools/sampler_instructions.cpp takes every point of a film 64 pixels wide in a
# [[gnu::noinline]] function, take_all (1 spp) or take_all_tiles (above: 16 x 16 tiles in
# batches of 128 samples, as render/frame_context.h's tile loop), and this divides that
# function's inclusive instruction count (Ir) by the number of samples, for each spp and
# replica count; the
# same loops and sums without the sampler's calls ("null") give the harness's own share,
# and the difference is the sampler's
# (`replicas` requested, K used: replica_count).
# Usage: tools/sampler-instructions.sh [SOURCE_ROOT] [SAMPLES]
#   SOURCE_ROOT: the tree whose sampler is measured (default: this one; e.g. /work/main
#   for another checkout's), compiled at -O3 -DNDEBUG like the Release build.
#   SAMPLES: about how many samples per measurement (default 1048576).
#   SPPS (environment): the spp values measured (default the list below), e.g.
#   SPPS="$(seq -s' ' 1 20)" tools/sampler-instructions.sh . 262144
#   REPLICAS (environment): the render.replicas values measured (default "1 4").
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
root=${1:-$here}
samples=${2:-1048576}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
${CXX:-g++} -std=c++20 -O3 -DNDEBUG -I"$root/include" "$here/tools/sampler_instructions.cpp" \
  "$root/src/render/sampler.cpp" -o "$work/sampler_instructions"
printf '%-6s %-9s %-5s %-9s %-9s %-9s %s\n' spp replicas K samples total harness sampler
for spp in ${SPPS:-1 2 3 4 5 6 7 8 12 16 17 24 34 48 64 100 128 256 1000 1024 4096}; do
  for replicas in ${REPLICAS:-1 4}; do
    measure() { # Ir of take_all, args as the driver's
      valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" --toggle-collect='*take_all*' \
        "$work/sampler_instructions" "$@" >"$work/stdout" 2>/dev/null
      awk '/^summary:/ {print $2}' "$work/cg.out"
    }
    null=$(measure "$spp" "$replicas" "$samples" null)
    ir=$(measure "$spp" "$replicas" "$samples")
    n=$(cut -d' ' -f1 "$work/stdout")
    k=$(cut -d' ' -f2 "$work/stdout")
    printf '%-6s %-9s %-5s %-9s %-9.1f %-9.1f %.1f\n' "$spp" "$replicas" "$k" "$n" \
      "$(echo "$ir / $n" | bc -l)" "$(echo "$null / $n" | bc -l)" "$(echo "($ir - $null) / $n" | bc -l)"
  done
done
