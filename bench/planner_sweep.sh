#!/usr/bin/env bash
# The planners through their run records: a small sweep of each planner, every run's run.json kept under
# bench/results/planner_sweep/ (the raw outputs), and bench/aggregate_runs.py's tables and plots made from them.
#   - object search on the search room: λ_MC in {0.5, 3, 30} × seeds 1-3, 30 views with --keep-going;
#   - object modelling of the statue: strategies newuoa, circle, random × seeds 1-3.
# Usage: bench/planner_sweep.sh [build dir, default build]   (run it alone: the engine uses every core)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
results="$here/bench/results/planner_sweep"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The plots need matplotlib: Debian's python3 has it (python3-matplotlib) where another python3 comes first.
python=python3
[ -x /usr/bin/python3 ] && python=/usr/bin/python3
rm -rf "$results"
mkdir -p "$results/search" "$results/model"
for mc in 0.5 3 30; do
  for seed in 1 2 3; do
    "$build/vantage" search --scene "$here/assets/scenes/search_room.yaml" --robot "$here/robots/hrp2.yaml" \
      --out "$work/search-mc$mc-$seed" --seed "$seed" --max-views 30 --keep-going --lambda-mc "$mc" > /dev/null
    mkdir -p "$results/search/mc$mc-$seed" && cp "$work/search-mc$mc-$seed/run.json" "$results/search/mc$mc-$seed/"
  done
done
for strategy in newuoa circle random; do
  for seed in 1 2 3; do
    "$build/vantage" model --scene "$here/assets/scenes/statue.yaml" --robot "$here/robots/hrp2.yaml" \
      --out "$work/model-$strategy-$seed" --seed "$seed" --strategy "$strategy" > /dev/null 2>&1
    mkdir -p "$results/model/$strategy-$seed" && cp "$work/model-$strategy-$seed/run.json" "$results/model/$strategy-$seed/"
  done
done
"$python" "$here/bench/aggregate_runs.py" "$results/search" --group-by lambda_mc \
  --metrics outcome.distance_m,outcome.unknown_pct,views.planning_s --table "$results/search.md" \
  --plot "$results/search_distance.png" --plot-metric outcome.distance_m
"$python" "$here/bench/aggregate_runs.py" "$results/model" --group-by strategy \
  --metrics outcome.views,outcome.truth.observed_true_surface,outcome.unknown_surface_fraction,views.planning_s \
  --table "$results/model.md" --plot "$results/model_views.png" --plot-metric outcome.views
echo "wrote $results/{search,model}.md and the plots beside them" >&2
