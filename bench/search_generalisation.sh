#!/usr/bin/env bash
# Issue 12: the object search (paper 000) on scenes it was not tuned on.
#   - assets/scenes/search_room.yaml (the paper's scene), planner seeds 1-10, at most 15 views;
#   - 30 generated rooms (`--scene generated:1` .. `generated:30`, planner seed 1), each with a view budget of
#     15 views per 24 m² of floor (rounded up): the search runs to at most 70 views and a find counts when it
#     came within the budget (the views before the budget do not depend on max_views).
# The defaults were tuned on search_room seeds 11-20 and generated rooms 101-120; none of the scenes or seeds
# here was used for tuning. Each configuration runs with the defaults (map-derived prior, model-consistent
# detector) and, for comparison, with --prior uniform and with --detector-misses=false.
# A run whose run.json exists is not run again (a sweep that was cut short goes on where it stopped).
# Writes one line per run to OUT/raw.csv (from each run's run.json and scene.yaml); bench/search_generalisation_report.py
# turns a raw.csv into the table and the plot.
# Usage: bench/search_generalisation.sh [build dir, default build] [output dir, default out/search_generalisation]
#        [configurations, default "default uniform kind"] [scene sets, default "room generated"]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
out=${2:-out/search_generalisation}
configurations=${3:-default uniform kind}
sets=${4:-room generated}
robot=robots/hrp2.yaml
mkdir -p "$out"
jobs=$(nproc)
for configuration in $configurations; do
  case $configuration in
    default) extra="" ;;
    uniform) extra="--prior uniform" ;;
    kind) extra="--detector-misses=false" ;;
    *) echo "search_generalisation: unknown configuration '$configuration' (default, uniform, kind)" >&2; exit 2 ;;
  esac
  mkdir -p "$out/$configuration"
  export VANTAGE="$build/vantage" RUNS="$out/$configuration" ROBOT="$robot" EXTRA="$extra"
  {
    if [[ " $sets " == *" room "* ]]; then
      for seed in $(seq 1 10); do echo "assets/scenes/search_room.yaml $seed 15"; done
    fi
    if [[ " $sets " == *" generated "* ]]; then
      for scene in $(seq 1 30); do echo "generated:$scene 1 70"; done
    fi
  } | xargs -P "$jobs" -L 1 bash -c '
      name=$(echo "$0" | sed "s|assets/scenes/||; s|\.yaml||; s|:|_|")
      dir="$RUNS/${name}_seed$1"
      [ -f "$dir/run.json" ] && exit 0  # done in an earlier, interrupted sweep
      "$VANTAGE" search --scene "$0" --robot "$ROBOT" --out "$dir" --seed "$1" --max-views "$2" $EXTRA \
        > "$dir.log" 2>&1 || { echo "search_generalisation: $0 seed $1 failed (see $dir.log)" >&2; exit 255; }'
  echo "search_generalisation: $configuration done"
done
/usr/bin/python3 - "$out" $configurations <<'PY'
import csv, glob, json, math, os, sys, yaml
out, configurations = sys.argv[1], sys.argv[2:]
rows = []
for configuration in configurations:
    for run_json in sorted(glob.glob(f"{out}/{configuration}/*/run.json")):
        folder = os.path.dirname(run_json)
        run = json.load(open(run_json))
        scene = run["inputs"]["scene"]
        scene_file = os.path.join(folder, "scene.yaml") if scene.startswith("generated:") else scene
        description = yaml.safe_load(open(scene_file))
        lo, hi = description["bounds"]["min"], description["bounds"]["max"]
        area = (hi[0] - lo[0]) * (hi[1] - lo[1])
        budget = math.ceil(15 * area / 24 - 1e-9)
        target = next(o for o in description["objects"] if o.get("label") == "landmark")
        support = open(scene_file).readline().split("the target on the ")[-1].rstrip(".\n") if scene.startswith("generated:") else "floor"
        views = list(csv.DictReader(open(os.path.join(folder, "views.csv"))))
        first_seen = next((int(v["view"]) for v in views if int(v["target_points"]) > 0), "")
        outcome = run["outcome"]
        at_truth = outcome["truth"]["found_at_truth"]
        rows.append({"configuration": configuration, "scene": scene, "seed": run["seed"], "floor_m2": f"{area:.2f}",
                     "budget": budget, "support": support, "found_at_truth": int(at_truth), "views": outcome["views"],
                     "within_budget": int(at_truth and outcome["views"] <= budget), "first_in_view": first_seen,
                     "distance_m": f"{outcome['distance_m']:.2f}", "target_z": target["pose"]["position"][2]})
if not rows:
    sys.exit(f"search_generalisation: no run.json under {out}")
with open(f"{out}/raw.csv", "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"search_generalisation: wrote {out}/raw.csv ({len(rows)} runs)")
PY
