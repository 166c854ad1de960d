#!/usr/bin/env bash
# The sanitizer job (CI runs it after the test suite): a clang build with AddressSanitizer and
# UndefinedBehaviorSanitizer (any report fails), the fast suites under it (readers, world model, counting core on
# every backend; CMakeLists.txt lists them), and a short run of every libFuzzer target (bench/fuzz.sh).
#   scripts/sanitize.sh [FUZZ_SECONDS]    default 10 s per fuzz target
# Builds into build-sanitize/ (VANTAGE_SANITIZE_BUILD_DIR). Needs the packages of scripts/setup.sh (clang).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${VANTAGE_SANITIZE_BUILD_DIR:-$top/build-sanitize}
fuzz_seconds=${1:-10}
cd "$top"

echo "== sanitized build in $build" >&2
# -O1: the sanitizers' usual level (readable reports, tolerable speed); asserts stay on (no NDEBUG). Static
# libraries: each fuzz target is then one self-contained program, to copy and replay a finding with.
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 -DCMAKE_CXX_COMPILER=clang++ \
  -DVANTAGE_BUILD_FUZZERS=ON -DVANTAGE_SANITIZERS=address,undefined -DVANTAGE_BUILD_BENCH=OFF -DBUILD_SHARED_LIBS=OFF >&2
cmake --build "$build" -j"$(nproc)" --target vantage_tests vantage_fuzzers >&2

echo "== fast suites under ASan + UBSan" >&2
# Leaks count (LeakSanitizer is on by default). GL tests must run where Mesa is installed, as in the main suite.
# The suites run as one process per core (gtest shards), not one per test as ctest would: a sanitized process
# takes a second to start, which was two thirds of the job. Left out for time (a minute each under the
# sanitizers; the Release suite runs them): the stereo-made map's conformance and the large uniform worlds.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
shards=$(nproc)
pids=()
for ((shard = 0; shard < shards; ++shard)); do
  GTEST_TOTAL_SHARDS=$shards GTEST_SHARD_INDEX=$shard VANTAGE_TESTS_REQUIRE_GL=1 "$build/vantage_tests" \
    --gtest_filter='-*StereoMadeOctomap*:*LargeMostlyUniform*' > "$build/sanitized_tests_$shard.log" 2>&1 &
  pids+=($!)
done
failed=0
for ((shard = 0; shard < shards; ++shard)); do
  if wait "${pids[$shard]}"; then
    tail -n 1 "$build/sanitized_tests_$shard.log" >&2
  else
    failed=1
    echo "== shard $shard failed; the end of its log ($build/sanitized_tests_$shard.log):" >&2
    tail -n 60 "$build/sanitized_tests_$shard.log" >&2
  fi
done
[ "$failed" -eq 0 ] || exit 1

echo "== fuzz smoke: ${fuzz_seconds} s per target" >&2
bash bench/fuzz.sh --build "$build" --seconds "$fuzz_seconds" --out "$build/fuzz"
