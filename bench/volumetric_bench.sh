#!/usr/bin/env bash
# Throughput of the default scoring (pixel and volumetric counts) before and after exact volumetric visibility
# with occlusion bounds, measured the same way in one run: `vantage bench --volumetric` of a baseline binary and of
# this build, one right after the other per cell (same world, same 1000 seeded poses, 160x120, batches of 16, all
# cores, median of 5 runs), on the generated 40 x 30 x 3 m map and on the stereo-made OctoMap
# assets/maps/building_stereo.bt, with unlimited range (bench's default camera) and with assets/cameras/default.yaml
# (0.3-6 m recognition range, far 20 m). Beside them: this build's pixel counts alone, and OctoMap's per-pixel
# castRay (vantage_bench_peers, which measures pixel counts only, both sides on its own 64 poses, one thread and
# all cores).
# Usage: bench/volumetric_bench.sh BASELINE_VANTAGE [build dir]
#   BASELINE_VANTAGE: a vantage binary of the code before, e.g.
#     git worktree add /tmp/baseline d04d7f2 && cmake -S /tmp/baseline -B /tmp/baseline/build \
#       -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/baseline/build -j2 --target vantage
# Raw CSVs go to bench/results/volumetric/raw/; bench/volumetric_report.py writes bench/results/volumetric/table.md.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
baseline="${1:?usage: bench/volumetric_bench.sh BASELINE_VANTAGE [build dir]}"
build="${2:-$here/build}"
raw="$here/bench/results/volumetric/raw"
rm -rf "$raw"
mkdir -p "$raw"
cells=(--backends embree egl egl-compute --sizes 160x120 --batches 16 --threads 0 --poses 1000 --repeats 5
       --target-s 0.5 --max-call-s 20)
for world in generated:1 "$here/assets/maps/building_stereo.bt"; do
  name="$(basename "${world%%:*}" .bt)"
  for range in unlimited 6m; do
    camera=()
    [ "$range" = 6m ] && camera=(--camera "$here/assets/cameras/default.yaml")
    for side in baseline new; do
      binary="$build/vantage"
      [ "$side" = baseline ] && binary="$baseline"
      "$binary" bench --world "$world" "${camera[@]}" "${cells[@]}" --volumetric \
        --csv "$raw/${name}_${range}_${side}.csv" > /dev/null
      echo "$name $range $side: done" >&2
    done
    "$build/vantage" bench --world "$world" "${camera[@]}" "${cells[@]}" --csv "$raw/${name}_${range}_pixels.csv" \
      > /dev/null
  done
  if [ -x "$build/vantage_bench_peers" ]; then
    "$build/vantage_bench_peers" --world "$world" --sizes 160x120 --threads 1,0 --poses 64 --budget-s 2 \
      --csv "$raw/${name}_peers.csv" > /dev/null
  fi
done
{ sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1; nproc; } > "$raw/machine.txt"
python3 "$here/bench/volumetric_report.py" "$here/bench/results/volumetric"
