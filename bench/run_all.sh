#!/usr/bin/env bash
# One command for the benchmark report: builds what it needs (if not built), runs `vantage bench` on three worlds
# (search room; the 20 x 20 x 3 m building at 5 cm; the generated 40 x 30 x 3 m map), the peer baselines (OctoMap
# castRay, Open3D RaycastingScene) and the Google Benchmark micro-benchmarks, then writes
# out/bench/*.json|csv, copies them to bench/results/bench/ (the raw outputs committed beside the report, from which
# `bench/plot_results.py bench/results/bench bench` derives it again), then bench/RESULTS.md and bench/plots/*.png.
# Sized to finish in under 10 minutes on a 2-core machine from a clean build.
# Usage: bench/run_all.sh [build dir] [output dir]      (QUICK=1 for a smoke run of a minute or two, reported in
#        the output dir only)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build}
out=${2:-$top/out/bench}
jobs=${JOBS:-2}
mkdir -p "$out"
start=$(date +%s)

cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DVANTAGE_BUILD_BENCH=ON > "$out/cmake.log"
targets="vantage vantage_microbench"
if ! grep -q "Open3D not found" "$out/cmake.log"; then targets="$targets vantage_bench_peers"; fi
cmake --build "$build" -j"$jobs" --target $targets
echo "built in $(( $(date +%s) - start )) s"

if [ "${QUICK:-0}" = 1 ]; then
  sizes=64x48,160x120; batches=1,16,256; target=0.05; repeats=3; peer_sizes=64x48,160x120; budget=0.5
else
  sizes=64x48,160x120,320x240,640x480; batches=1,16,256,4096; target=0.1; repeats=3
  peer_sizes=64x48,160x120,320x240; budget=2
fi
rm -f "$out"/peers_*.json "$out"/peers_*.csv "$out"/peers_missing.txt  # no leftovers of an earlier run
for world in search_room building generated; do
  case $world in
    generated) spec=generated:1 ;;
    *) spec="$top/assets/scenes/$world.yaml" ;;
  esac
  # 4096 distinct poses so that the largest batch scores distinct views; the pool is cheap to draw.
  "$build/vantage" bench --world "$spec" --sizes $sizes --batches $batches --threads 1,0 --poses 4096 \
    --repeats $repeats --target-s $target --max-call-s 2 --out "$out/vantage_$world.json" --csv "$out/vantage_$world.csv"
  if [ -x "$build/vantage_bench_peers" ]; then
    "$build/vantage_bench_peers" --world "$spec" --sizes $peer_sizes --threads 1,0 --poses 64 --budget-s $budget \
      --out "$out/peers_$world.json" --csv "$out/peers_$world.csv"
  else
    echo "vantage_bench_peers not built (Open3D not found): no peer baselines" | tee "$out/peers_missing.txt"
  fi
done
"$build/vantage_microbench" --benchmark_min_time=0.1 --benchmark_out="$out/micro.json" --benchmark_out_format=json
# Debian's interpreter, where python3-matplotlib is installed (a pyenv python3 on PATH lacks it).
if [ "${QUICK:-0}" = 1 ]; then  # a smoke run: the committed results stay as they are
  /usr/bin/python3 "$top/bench/plot_results.py" "$out" "$out"
else
  rm -rf "$top/bench/results/bench" && mkdir -p "$top/bench/results/bench"
  cp "$out"/vantage_*.json "$out"/vantage_*.csv "$out"/micro.json "$top/bench/results/bench/"
  cp "$out"/peers_* "$top/bench/results/bench/" 2>/dev/null || true  # peers_missing.txt without Open3D
  /usr/bin/python3 "$top/bench/plot_results.py" "$top/bench/results/bench" "$top/bench"
fi
echo "run_all: $(( $(date +%s) - start )) s in all"
