#!/usr/bin/env bash
# Issue 5 (paper 000) measurements for `vantage search` in assets/scenes/search_room.yaml:
#   1. views needed to find the target, seeds 1..10, at most 15 views (the paper: found after 15 views);
#   2. the λ_MC sweep of the paper's table (50 views, λ_NI = 1000, seeds 1-5, plus λ_MC 10 and 30 beyond the
#      paper's range): total distance and unknown left;
#   3. the planning-time split with 1000 candidates (--translation-window 1 --rotation-window 1
#      --max-candidates 1000 --bench), median, for the default rating (bound, then exact in bound order) and for
#      rating every candidate exactly (--rate-all, the paper's way) in the same run; both choose the same views;
#   4. views to find the target, seeds 1..30, for the default detector (misses as the Bayes update assumes) and for
#      --detector-misses=false (never misses a target in view).
# Usage: bench/search_sweep.sh [build dir, default build-lead] [output dir, default /tmp/vantage_search_sweep]
# Run it alone on the machine for the timing part: the rating engine uses every core.
set -euo pipefail
build=${1:-build-lead}
out=${2:-/tmp/vantage_search_sweep}
scene=assets/scenes/search_room.yaml
robot=robots/hrp2.yaml
mkdir -p "$out"
echo "== views to find the target (max 15) =="
for seed in 1 2 3 4 5 6 7 8 9 10; do
  summary=$("$build/vantage" search --scene $scene --robot $robot --out "$out/seed$seed" --seed $seed --max-views 15 | tail -1)
  echo "seed $seed: $summary"
done
echo "== the same with every configuration a candidate (--translation-window 1 --rotation-window 1, cap 1000) =="
for seed in 1 2 3 4 5 6 7 8 9 10; do
  summary=$("$build/vantage" search --scene $scene --robot $robot --out "$out/wide$seed" --seed $seed --max-views 15 \
    --translation-window 1 --rotation-window 1 --max-candidates 1000 | tail -1)
  echo "seed $seed: $summary"
done
echo "== lambda_MC sweep (seeds 1-5, 50 views each, lambda_NI 1000, --keep-going: exploring on after a find) =="
echo "lambda_mc,seed,views,total_distance_m,unknown_left_pct"
for mc in 0.01 0.1 0.2 0.5 2 3 10 30; do
  for seed in 1 2 3 4 5; do
    "$build/vantage" search --scene $scene --robot $robot --out "$out/mc$mc-$seed" --seed $seed --max-views 50 \
      --keep-going --lambda-ni 1000 --lambda-mc $mc > /dev/null 2>&1
    tail -1 "$out/mc$mc-$seed/views.csv" | awk -F, -v mc=$mc -v seed=$seed '{print mc "," seed "," $1 "," $20 "," $21}'
  done
done | tee "$out/lambda_mc.csv"
python3 - "$out/lambda_mc.csv" <<'PY'
import csv, statistics, sys
rows = list(csv.reader(open(sys.argv[1])))
for mc in sorted({r[0] for r in rows}, key=float):
    sel = [r for r in rows if r[0] == mc]
    print(f"lambda_mc {mc}: median distance {statistics.median(float(r[3]) for r in sel):.1f} m, "
          f"median unknown left {statistics.median(float(r[4]) for r in sel):.1f} %")
PY
echo "== planning time with 1000 candidates (windows 1, cap 1000; median over views 2..): bound first vs --rate-all =="
for round in 1 2 3; do  # alternating, so that both see the same machine load
  for mode in bound all; do
    extra=""; [ $mode = all ] && extra="--rate-all"
    "$build/vantage" search --scene $scene --robot $robot --out "$out/bench_${mode}_$round" --seed 1 --max-views 15 \
      --translation-window 1 --rotation-window 1 --max-candidates 1000 --bench $extra > "$out/bench_${mode}_$round.txt" 2>&1
  done
done
python3 - "$out" <<'PY'
import csv, statistics, sys
keys = ["candidates", "rated", "rated_exactly", "visibility_map_s", "candidates_s", "rating_s", "path_s", "planning_s"]
medians = {}
for mode in ["bound", "all"]:
    rows = [r for k in (1, 2, 3) for r in list(csv.DictReader(open(f"{sys.argv[1]}/bench_{mode}_{k}/views.csv")))[1:]]
    medians[mode] = {k: statistics.median(float(r[k]) for r in rows) for k in keys}
    print(mode + ": " + ", ".join(f"{k} {medians[mode][k]:.4g}" for k in keys))
print(f"planning time, --rate-all / bound first: {medians['all']['planning_s'] / medians['bound']['planning_s']:.2f}x")
bound_rows, all_rows = ([line.split(",")[:12] for line in open(f"{sys.argv[1]}/bench_{m}_1/views.csv")]
                        for m in ("bound", "all"))
same = bound_rows == all_rows  # view, configuration, DP, NI, MC, RF, candidates
print("same views and ratings in both modes:", same)
PY
echo "== views to find the target, seeds 1-30: the default detector, then --detector-misses=false =="
for extra in "" "--detector-misses=false"; do
  found=0; views=""
  for seed in $(seq 1 30); do
    summary=$("$build/vantage" search --scene $scene --robot $robot --out "$out/d$seed" --seed $seed --max-views 15 $extra 2>/dev/null | tail -1)
    if [[ $summary == *"within one voxel of the truth"* ]]; then
      found=$((found + 1)); views="$views $(echo "$summary" | sed 's/.*found after \([0-9]*\) views.*/\1/')"
    else views="$views -"; fi
  done
  echo "detector ${extra:-default}: found at the truth in $found of 30; views:$views"
done
