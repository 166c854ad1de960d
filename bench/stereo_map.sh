#!/usr/bin/env bash
# Throughput of `vantage map` at 640x480 with 128 disparities (robots/rover.yaml: SGBM three-way, 5 px blocks,
# every 2nd pixel into the map at 5 cm) on this machine's cores. The simulated rover turns on the spot in the
# search room once, with --record; that recording (24 pairs) is then mapped REPEATS times through
# `--source recorded:`, so that the figures are disparity matching, triangulation and the log-odds update from
# images on disk, not rendering. Each run's --report gives wall-clock frames/s over the mapping loop (image
# reading included, world and robot loading not) and the seconds spent matching and integrating; the raw reports
# go to bench/results/stereo_map/raw.csv and bench/stereo_map_report.py writes table.md with the medians.
# Usage: bench/stereo_map.sh [build dir, default build] [repeats, default 5]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
repeats="${2:-5}"
results="$here/bench/results/stereo_map"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
robot="$here/robots/rover.yaml"
"$build/vantage" map --source "sim:$here/assets/scenes/search_room.yaml" --robot "$robot" --out "$work/sim.bt" \
  --record "$work/recording" > /dev/null
mkdir -p "$results"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
echo "repeat,frames,points,frames_per_second,matching_s,integration_s,seconds,cpu,cores" > "$results/raw.csv"
for repeat in $(seq 1 "$repeats"); do
  "$build/vantage" map --source "recorded:$work/recording" --robot "$robot" --bounds 0,0,0,6,4,1.5 \
    --out "$work/map.bt" --report "$work/report.json" > /dev/null
  python3 - "$work/report.json" "$repeat" "$cpu" "$(nproc)" >> "$results/raw.csv" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f'{sys.argv[2]},{r["frames"]},{r["points"]},{r["frames_per_second"]:.3f},{r["matching_seconds"]:.4f},'
      f'{r["integration_seconds"]:.4f},{r["seconds"]:.4f},"{sys.argv[3]}",{sys.argv[4]}')
PY
  tail -1 "$results/raw.csv" >&2
done
python3 "$here/bench/stereo_map_report.py" "$results"
