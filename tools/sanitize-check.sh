#!/usr/bin/env bash
# The sanitizer and second-compiler check (README "Development"; issue 13 items 1 to 3):
#   1. builds relray and its tests with Debian's clang 14 (`clang++`), AddressSanitizer and
#      UndefinedBehaviorSanitizer (-DRELRAY_SANITIZE=ON, no recovery), warnings as errors;
#   2. runs the test suite under them (every CLI run of the end-to-end tests is the
#      sanitized binary too), all but a few tests that only repeat whole renders (`heavy`
#      below); any sanitizer report aborts the process and fails its test;
#   3. runs each libFuzzer target for a short fixed time (tools/fuzz.sh).
#
#   bash tools/sanitize-check.sh [--build DIR] [--fuzz-seconds N]
#
# Defaults: DIR build-sanitize, 20 s per fuzz target (0 skips fuzzing). One build serves
# both: the libraries carry libFuzzer's coverage instrumentation (-DRELRAY_FUZZ=ON, which
# implies RELRAY_SANITIZE), which the test binaries link without the fuzzer runtime. Exits non-zero on
# the first failure. CI runs it in the fresh root after the README's two commands.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-sanitize
fuzz_seconds=20
while [ $# -gt 0 ]; do
  case "$1" in
  --build) build="$2"; shift ;;
  --fuzz-seconds) fuzz_seconds="$2"; shift ;;
  -h | --help) sed -n '2,13p' "$0"; exit 0 ;;
  *) echo "sanitize-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
t0=$(date +%s)
say() { echo "sanitize-check: [$(($(date +%s) - t0)) s] $*"; }

# -O2 keeps the suite's renders fast; -g1 gives line numbers in reports at a small cost.
say "configuring $build (clang++, RELRAY_SANITIZE=ON, RELRAY_FUZZ=ON)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DRELRAY_SANITIZE=ON -DRELRAY_FUZZ=ON \
  -DRELRAY_BUILD_TESTS=ON -DRELRAY_BUILD_BENCHMARKS=OFF >/dev/null
say "building"
cmake --build "$build" -j2
# abort_on_error: a report kills the process with SIGABRT, so that no test can mistake it
# for relray's own exit code 1. Leaks are reported too (detect_leaks).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=abort_on_error=1:halt_on_error=1:print_stacktrace=1
# Leaks inside third-party libraries only (the file says which and why); relray's own are
# still reported.
export LSAN_OPTIONS="suppressions=$(pwd)/tools/lsan-suppressions.txt:print_suppressions=0"
# Left out under the sanitizers, to keep CI within its 30 minutes: tests that only repeat
# whole renders of code every other end-to-end test already runs sanitized (every scene in
# scenes/ twice over, the paper-figure and video scripts, a 1M-triangle JSON parse). They
# run in the release build of the README's test command.
# The real Slurm test (SlurmFrames.*) is left out too: it tests tools/slurm-frames.sh and
# Slurm, and its renders are the sequence code that Sequence.* and RenderFarm.* run sanitized.
heavy='^(FastPaths\.|FramesToVideo\.|PaperFigures\.ScriptWritesSrgbPngsSheetAndExposures$|ExrHeader\.InlineMeshesAreSummarisedNotCopied$|SlurmFrames\.)'
say "running the test suite under ASan + UBSan (without the whole-render repeats: $heavy)"
ctest --test-dir "$build" --output-on-failure -j2 -E "$heavy"
if [ "$fuzz_seconds" -gt 0 ]; then
  say "fuzzing each target for $fuzz_seconds s"
  bash tools/fuzz.sh --seconds "$fuzz_seconds" --build "$build" --no-build
fi
say "passed: clang build, test suite under ASan + UBSan, fuzz targets"
