#!/usr/bin/env bash
# The rendering-core figures: views/s of each backend at 160×120 on 1000 seeded poses of the search room and of
# the 20 × 20 × 3 m building (9.6 M voxels): pixel counts only (default camera, unlimited range), and with the
# volumetric counts (assets/cameras/default.yaml: recognition range 0.3–6 m, which bounds the candidate voxels).
# Usage: bench/run_core_bench.sh [build dir] [output dir]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build}
out=${2:-$top/out/bench}
mkdir -p "$out"
for world in search_room building; do
  "$build/vantage" bench --world "$top/assets/scenes/$world.yaml" --sizes 160x120 --batches 1,16,256 \
    --poses 1000 --repeats 5 --out "$out/core_$world.json"
  "$build/vantage" bench --world "$top/assets/scenes/$world.yaml" --sizes 160x120 --batches 256 \
    --poses 1000 --repeats 3 --volumetric --camera "$top/assets/cameras/default.yaml" --out "$out/core_${world}_volumetric.json"
done
