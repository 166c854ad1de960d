#!/usr/bin/env bash
# Where the pixel path's time goes (issue 18 item 4, goal 15,000 views/s at 160x120 on 2 threads): `vantage bench`
# on the built-in search room, embree, 160x120, batches of 256, pixel counts only, first plain (views/s, median of
# 5 runs), then under `perf record` with 1 and 2 threads. The samples are split by shared object: Embree's library
# (its BVH traversal and ray-quad tests, which Vantage calls in coherent streams of 16-ray packets) against
# Vantage's own code (ray set-up, the depth resolve, pixel classes, counting), TBB (its scheduler) and the rest
# (loader, kernel, libc). While Embree casts the rays, the pixel path cannot beat views/s ÷ Embree's share: that
# ceiling is what the report states beside the goal. The whole process is sampled, set-up included (world loading,
# Embree's BVH build, which counts as Embree's), with each cell running ~6 s against a set-up of ~0.2 s.
# Usage: bench/pixel_profile.sh [build dir]   (needs perf: apt-get install linux-perf)
# Raw outputs (the bench CSV, perf's reports as text) go to bench/results/pixel_profile/raw/;
# bench/pixel_profile_report.py writes bench/results/pixel_profile/table.md from them.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
raw="$here/bench/results/pixel_profile/raw"
command -v perf > /dev/null || { echo "bench/pixel_profile.sh: perf is not installed (apt-get install linux-perf)" >&2; exit 2; }
[ -x "$build/vantage" ] || { echo "bench/pixel_profile.sh: no $build/vantage (build first)" >&2; exit 2; }
rm -rf "$raw"
mkdir -p "$raw"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cells=(--backends embree --sizes 160x120 --batches 256)
"$build/vantage" bench "${cells[@]}" --threads 1 2 --repeats 5 --target-s 1 --csv "$raw/bench.csv" > /dev/null
for threads in 1 2; do
  perf record -q -F 999 -o "$scratch/perf.data" "$build/vantage" bench "${cells[@]}" --threads "$threads" --repeats 3 \
    --target-s 2 > /dev/null
  perf report -i "$scratch/perf.data" --no-children --sort dso --stdio -n 2> /dev/null > "$raw/perf_dso_${threads}.txt"
  perf report -i "$scratch/perf.data" --no-children --sort dso,symbol --stdio -n --percent-limit 0.5 2> /dev/null \
    > "$raw/perf_symbols_${threads}.txt"
done
{ sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1; nproc; } > "$raw/machine.txt"
python3 "$here/bench/pixel_profile_report.py" "$here/bench/results/pixel_profile"
