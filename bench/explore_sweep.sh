#!/usr/bin/env bash
# Paper 003's Table 1 grid with `vantage explore` in assets/scenes/vo_room.yaml (or SCENE; robots/rover.yaml, rendered
# textured stereo, stereo visual odometry as the only localisation), SEEDS seeds per row, plus the occlusion-aware
# prediction (--predict occlusion) on the rows named in OCCLUSION_ROWS with the same seeds. Every run's steps.csv
# and run.json are summarised into bench/results/explore/raw.csv (one line per run, by bench/explore_report.py
# summarise); bench/explore_report.py report then writes table.md and the plots from raw.csv alone. The
# trajectory pictures of the first seed of the w_loc = 0 row and of the best row are kept beside them.
# Seeds 1..5 are the reported ones; the scenario, the odometry and the planner were tuned on seeds 101..103 only.
# Usage: bench/explore_sweep.sh [build dir, default build]
#   env: SEEDS="1 2 3 4 5" MAX_STEPS=N (default: the parameter file's, 920) ROWS="h_loc:w_loc ..."
#        OCCLUSION_ROWS="1:0.05" JOBS=N
#        SCENE=assets/scenes/vo_room.yaml PARAMETERS=assets/exploration/default.yaml (the room's start is there)
#        RESULTS=bench/results/explore
# The held-out room: SCENE=assets/scenes/vo_room_north.yaml PARAMETERS=assets/exploration/vo_room_north.yaml
#   RESULTS=bench/results/explore_north ROWS="0:0 1:0.02 1:0.05" OCCLUSION_ROWS= SEEDS="1 2 3"
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
seeds="${SEEDS:-1 2 3 4 5}"
max_steps="${MAX_STEPS:-}"
# The paper's rows that its trend is read from: w_loc = 0; H_loc = 1 with w_loc from 0.02 past 0.07; H_loc 1 to 4
# at w_loc = 0.07. (All 12 of its settings are ROWS="0:0 1:0.02 1:0.05 1:0.07 1:0.11 2:0.02 2:0.05 2:0.07 2:0.11
# 3:0.07 3:0.08 4:0.07"; a run lasts up to 920 steps, about 3 min on one core.)
rows="${ROWS:-0:0 1:0.02 1:0.05 1:0.07 1:0.11 2:0.07 3:0.07 4:0.07}"
occlusion_rows="${OCCLUSION_ROWS-1:0.05}"  # set and empty: none
scene="$(realpath -m "${SCENE:-$here/assets/scenes/vo_room.yaml}")"
parameters="$(realpath -m "${PARAMETERS:-$here/assets/exploration/default.yaml}")"
results="$(realpath -m "${RESULTS:-$here/bench/results/explore}")"  # absolute: the tar below runs in the work folder
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$results"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
# Runs JOBS at a time (default: one per core), each with --threads 1, so that the cores are shared evenly.
jobs="${JOBS:-$(nproc)}"
list="$work/runs.txt"
: > "$list"
for row in $rows; do for seed in $seeds; do echo "${row%%:*} ${row##*:} paper $seed" >> "$list"; done; done
for row in $occlusion_rows; do for seed in $seeds; do echo "${row%%:*} ${row##*:} occlusion $seed" >> "$list"; done; done
export build here work max_steps scene parameters
xargs -P "$jobs" -L 1 sh -c '
  out="$work/h$0_w$1_$2_s$3"
  "$build/vantage" explore --scene "$scene" --parameters "$parameters" --robot "$here/robots/rover.yaml" \
    --out "$out" --h-loc "$0" --w-loc "$1" --predict "$2" --seed "$3" ${max_steps:+--max-steps "$max_steps"} --threads 1 \
    2> "$out.log" | sed "s/^/H_loc $0, w_loc $1, $2, seed $3: /" >&2' < "$list"
# The raw outputs (each run's steps.csv and run.json) are kept beside raw.csv as runs.tar.gz.
(cd "$work" && tar czf "$results/runs.tar.gz" $(sed 's/^\([^ ]*\) \([^ ]*\) \([^ ]*\) \([^ ]*\)$/h\1_w\2_\3_s\4\/steps.csv h\1_w\2_\3_s\4\/run.json/' "$list"))
python3 "$here/bench/explore_report.py" header > "$results/raw.csv"
rm -f "$results"/trajectory_*.png  # of an earlier grid
first_seed="$(echo $seeds | cut -d' ' -f1)"
while read -r h w predict seed; do
  out="$work/h${h}_w${w}_${predict}_s${seed}"
  python3 "$here/bench/explore_report.py" summarise "$out" "$cpu" "$(nproc)" >> "$results/raw.csv"
  if [ "$seed" = "$first_seed" ]; then cp "$out/trajectory.png" "$results/trajectory_h${h}_w${w}_${predict}.png"; fi
done < "$list"
"${PYTHON:-python3}" "$here/bench/explore_report.py" report "$results"
