#!/usr/bin/env bash
# Issue 5 (paper 000) measurements for `vantage search` in assets/scenes/search_room.yaml:
#   1. views needed to find the target, seeds 1..10, at most 15 views (the paper: found after 15 views);
#   2. the λ_MC sweep of the paper's table (50 views, λ_NI = 1000, seeds 1-3): total distance and unknown left;
#   3. the planning-time split with 1000 candidates (--translation-window 1 --rotation-window 1
#      --max-candidates 1000 --bench), median; --xy-step 0.05 with the default windows gives only ~120-300.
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
echo "== lambda_MC sweep (seeds 1-3, 50 views each, lambda_NI 1000, --keep-going: exploring on after a find) =="
echo "lambda_mc,seed,views,total_distance_m,unknown_left_pct"
for mc in 0.01 0.1 0.2 0.5 2 3; do
  for seed in 1 2 3; do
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
echo "== planning time with 1000 candidates (windows 1, cap 1000; median over views 2..) =="
"$build/vantage" search --scene $scene --robot $robot --out "$out/bench" --seed 1 --max-views 15 \
  --translation-window 1 --rotation-window 1 --max-candidates 1000 --bench | tee "$out/bench.txt" | tail -3
python3 - "$out/bench/views.csv" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))[1:]
for k in ["candidates", "rated", "visibility_map_s", "candidates_s", "rating_s", "path_s", "planning_s"]:
    print(f"median {k}: {statistics.median(float(r[k]) for r in rows):.4g}")
PY
