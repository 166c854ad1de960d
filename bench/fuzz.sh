#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (one per reader) for a given time each, from seed corpora made of the
# assets, the regression cases of tests/fuzz/regressions and small OctoMap files, and reports the executions:
#   bench/fuzz.sh [--build DIR] [--seconds N] [--runs N] [--out DIR] [TARGET ...]
#     --build    a build folder configured with -DVANTAGE_BUILD_FUZZERS=ON (default build-sanitize; see
#                scripts/sanitize.sh, which makes it; for long campaigns a build with -DVANTAGE_SANITIZERS=undefined
#                runs the YAML readers 3 to 10 times faster than AddressSanitizer's)
#     --seconds  time per target (default 60)
#     --runs     stop a target after this many executions instead, if sooner (default: no limit)
#     --out      where the corpora grow and the findings land (default out/fuzz); kept between runs
#     TARGET     octomap_bt octomap_ot octomap_landmarks scene camera robot poses_csv poses_json trajectory_tum parameters
#                (default: all)
# Appends one line per target to OUT/runs.csv (date, target, seconds, executions, executions/s, corpus files,
# findings) and prints them; exits 1 if any target found a crash, leak, hang or out-of-memory (its input is in
# OUT/findings/TARGET/, replay with: BUILD/fuzz_TARGET FILE).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=$top/build-sanitize
seconds=60
runs=-1
out=$top/out/fuzz
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --out) mkdir -p "$2"; out=$(cd "$2" && pwd); shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    -*) echo "bench/fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(octomap_bt octomap_ot octomap_landmarks scene camera robot poses_csv poses_json trajectory_tum
                                     parameters)
case "$seconds" in ''|*[!0-9]*) echo "bench/fuzz.sh: --seconds wants a whole number, not '$seconds'" >&2; exit 2 ;; esac
case "$runs" in -1) ;; ''|*[!0-9]*) echo "bench/fuzz.sh: --runs wants a whole number, not '$runs'" >&2; exit 2 ;; esac

# Seeds per target: the files of that kind the project ships, and the regression cases of issue 19.
regressions=$top/tests/fuzz/regressions
seeds_for() {
  case "$1" in
    octomap_bt) echo "$out/made_seeds/octomap_bt/"*.bt "$regressions"/*.bt ;;
    octomap_ot) echo "$out/made_seeds/octomap_ot/"*.ot ;;
    octomap_landmarks) echo "$out/made_seeds/octomap_landmarks/"*.csv ;;
    scene) echo "$top"/assets/scenes/*.yaml "$regressions"/scene_*.yaml "$regressions"/yaml_*.yaml ;;
    camera) echo "$top"/assets/cameras/*.yaml "$regressions"/camera_*.yaml "$regressions"/yaml_*.yaml ;;
    robot) echo "$top"/robots/*.yaml "$regressions"/yaml_*.yaml ;;
    poses_csv) echo "$top"/assets/poses/*.csv "$regressions"/*.csv ;;
    poses_json) echo "$top"/assets/poses/*.json "$regressions"/*.json ;;
    trajectory_tum) echo "$regressions"/*.txt ;;
    parameters) echo "$top"/assets/exploration/*.yaml "$top"/assets/modelling/*.yaml "$regressions"/yaml_*.yaml ;;
    *) echo "bench/fuzz.sh: no target '$1' (see --help)" >&2; exit 2 ;;
  esac
}

mkdir -p "$out/made_seeds"
"$build/vantage_fuzz_seeds" "$out/made_seeds" > /dev/null 2>&1  # liboctomap reports each write on stdout
[ -f "$out/runs.csv" ] || echo "date,target,seconds,executions,executions_per_s,corpus_files,findings" > "$out/runs.csv"
# Leaks are findings (in an AddressSanitizer build); hangs over 10 s and allocations over 2 GiB are too (libFuzzer's
# -timeout, -rss_limit_mb).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
found=0
for target in "${targets[@]}"; do
  binary=$build/fuzz_$target
  [ -x "$binary" ] || { echo "bench/fuzz.sh: $binary is not built (scripts/sanitize.sh builds it)" >&2; exit 2; }
  corpus=$out/corpus/$target findings=$out/findings/$target
  mkdir -p "$corpus" "$findings"
  # shellcheck disable=SC2046
  cp -n $(seeds_for "$target") "$corpus/" 2>/dev/null || true
  log=$out/logs/$target.log
  mkdir -p "$out/logs"
  status=0
  started=$(date +%s)
  # Findings of earlier runs stay in $findings; only those newer than this marker count for this one (kept in OUT,
  # where no clean-up of /tmp can take it away mid-run and stop this script before it writes its line).
  marker=$(mktemp "$out/.marker.XXXXXX")
  # The scratch file of each execution goes to /dev/shm (tests/fuzz/fuzz_input.h); a run that ends in a finding
  # leaves the input in $findings. -max_len: the text seeds are at most 14 KB, the OctoMap ones some 40 KB (the
  # readers' limits are far above; longer texts only slow the YAML parser).
  case "$target" in octomap_*) max_len=65536 ;; *) max_len=16384 ;; esac
  (cd "$findings" && "$binary" -max_total_time="$seconds" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" \
      -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" > "$log" 2>&1) || status=$?
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # libFuzzer's own count of seconds, or the wall time where a finding cut the run short (no "Done" line).
  elapsed=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  [ -n "$elapsed" ] || elapsed=$(($(date +%s) - started))
  files=$(find "$corpus" -type f | wc -l)
  artefacts=$(find "$findings" -type f -newer "$marker" | wc -l)
  rm -f "$marker"
  rate=$(awk -v n="${executions:-0}" -v s="$elapsed" 'BEGIN { printf "%.0f", (s > 0 ? n / s : 0) }')
  line="$(date -u +%FT%TZ),$target,$elapsed,${executions:-0},$rate,$files,$artefacts"
  echo "$line" >> "$out/runs.csv"
  echo "$line"
  if [ "$status" -ne 0 ] || [ "$artefacts" -gt 0 ]; then
    found=1
    echo "bench/fuzz.sh: fuzz_$target found something (exit $status); its log: $log; inputs: $findings" >&2
    grep -a -m 5 -E "ERROR|fuzz finding|runtime error|SUMMARY" "$log" >&2 || true
  fi
done
exit $found
