#!/usr/bin/env bash
# Builds relray's libFuzzer targets with clang (ASan + UBSan + coverage) and runs each for a
# fixed time (README "Development"; issue 13 item 3).
#
#   bash tools/fuzz.sh [--seconds N] [--build DIR] [--jobs J] [--no-build] [TARGET...]
#
# --no-build runs the targets already built in DIR (tools/sanitize-check.sh builds them
# with its test build).
#
# TARGET is scene_loader, worldline_reader, worldline_profile, ray_list_reader,
# spectrum_table, gltf_loader or exr_reader (default: all seven). Each target starts from its
# seed corpus fuzz/corpus/<target-kind>/ (copied, never written) plus what earlier runs
# found in DIR/corpus/<target>/, with the dictionary fuzz/<kind>.dict. A crash, a leak, a
# sanitizer report or a failed check (fuzz/fuzz_check.h) stops the run, leaves the input
# as DIR/crash-* and makes the script exit non-zero. The last line per target is
# "fuzz: <target>: N runs in S s, cov C, ft F, corpus K: no crash".
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60
build=build-fuzz
jobs=2
build_it=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
  --seconds) seconds="$2"; shift ;;
  --build) build="$2"; shift ;;
  --jobs) jobs="$2"; shift ;;
  --no-build) build_it=0 ;;
  -h | --help) sed -n '2,14p' "$0"; exit 0 ;;
  scene_loader | worldline_reader | worldline_profile | ray_list_reader | spectrum_table | gltf_loader | exr_reader) targets+=("$1") ;;
  *) echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[ ${#targets[@]} -gt 0 ] || targets=(scene_loader worldline_reader worldline_profile ray_list_reader spectrum_table gltf_loader exr_reader)

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found (bash tools/install-deps.sh installs it)" >&2
  exit 2
fi
if [ "$build_it" = 1 ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DRELRAY_FUZZ=ON \
    -DRELRAY_BUILD_TESTS=OFF -DRELRAY_BUILD_BENCHMARKS=OFF >"$build.configure.log" 2>&1 ||
    { cat "$build.configure.log" >&2; exit 1; }
  cmake --build "$build" -j"$jobs" --target "${targets[@]/#/fuzz_}"
fi

status=0
for t in "${targets[@]}"; do
  case "$t" in
  scene_loader) kind=scene ;;
  worldline_reader) kind=worldline ;;
  worldline_profile) kind=worldline_profile ;;
  ray_list_reader) kind=ray_list ;;
  spectrum_table) kind=spectrum_table ;;
  gltf_loader) kind=gltf ;;
  exr_reader) kind=exr ;;
  esac
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/fuzz_$t.log"
  echo "fuzz: running $t for $seconds s (log $log)"
  # -max_len 65536: whole scene files, not only their first 4 KB. -rss_limit_mb: a parser
  # that needs more than 2 GB for a 64 KB input is a finding. Leaks are findings too.
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/fuzz/fuzz_$t" "$corpus" "fuzz/corpus/$kind" -dict="fuzz/$kind.dict" -max_total_time="$seconds" \
    -max_len=65536 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$build/" \
    >"$log" 2>&1; then
    runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
    line=$(grep -E '#[0-9]+' "$log" | grep -E 'cov: ' | tail -n 1)
    cov=$(echo "$line" | sed -nE 's/.*cov: ([0-9]+).*/\1/p')
    ft=$(echo "$line" | sed -nE 's/.*ft: ([0-9]+).*/\1/p')
    echo "fuzz: $t: ${runs:-?} runs in $seconds s, cov ${cov:-?}, ft ${ft:-?}, corpus $(ls "$corpus" | wc -l): no crash"
  else
    echo "fuzz: $t FAILED; the end of $log:" >&2
    tail -n 40 "$log" >&2
    status=1
  fi
done
exit $status
