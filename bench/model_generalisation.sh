#!/usr/bin/env bash
# Issue 12: next-best-view object modelling (paper 001) judged against the truth, on three objects:
#   - statue   (assets/scenes/statue.yaml, primitives, the paper's kind of object; parameters: the defaults),
#   - amphora  (assets/scenes/amphora.yaml, a mesh read through assimp; assets/modelling/amphora.yaml),
#   - chair    (assets/scenes/chair.yaml, primitives with a seat whose underside no head view sees;
#               assets/modelling/chair.yaml),
# each with the strategies newuoa (with our extra start at the sampled view that sees the most of what is left),
# newuoa_paper_starts (only the paper's starts round the computed one), circle (rings at several heights and
# radii, no view repeated) and random, seeds 1-10. The stop (the unknown surface a feasible view could still see
# ≤ 1 % of the start's) was chosen on statue seeds 11-15 and the extra start checked on statue seeds 11-20; the
# amphora and the chair were never used to choose anything. Every run goes on until it declares the object
# modelled, reaches 30 views or (the circle) has used up its rings (--stop.min-change-voxels 0: a baseline is not
# stopped by one view that happened to see little), so that "views to 95 % of the observable true surface" is measured for every strategy the same way.
# A run whose run.json exists is not run again (a sweep that was cut short goes on where it stopped).
# Writes OUT/raw.csv (one line per run, from its run.json) and OUT/curves.csv (per run and view the coverage,
# from its views.csv); bench/model_generalisation_report.py turns them into the table and the plot.
# Usage: bench/model_generalisation.sh [build dir, default build] [output dir, default out/model_generalisation]
#        [objects, default "statue amphora chair"] [seeds, default "1 2 3 4 5 6 7 8 9 10"]
set -euo pipefail
build=$(realpath "${1:-$(dirname "$0")/../build}")
out=$(realpath -m "${2:-$(dirname "$0")/../out/model_generalisation}")
cd "$(dirname "$0")/.."
objects=${3:-statue amphora chair}
seeds=${4:-$(seq 1 10)}
mkdir -p "$out"
export VANTAGE="$build/vantage" OUT="$out"
for object in $objects; do
  for strategy in newuoa newuoa_paper_starts circle random; do
    for seed in $seeds; do echo "$object $strategy $seed"; done
  done
done | xargs -P "$(nproc)" -L 1 bash -c '
    object=$0 strategy=$1 seed=$2
    variant=""
    [ "$strategy" = newuoa_paper_starts ] && variant="--newuoa.start-at-unknown=false"
    parameters=assets/modelling/$object.yaml
    [ "$object" = statue ] && parameters=assets/modelling/default.yaml
    dir="$OUT/$object/$strategy-seed$seed"
    [ -f "$dir/run.json" ] && exit 0  # done in an earlier, interrupted sweep
    mkdir -p "$OUT/$object"
    "$VANTAGE" model --scene "assets/scenes/$object.yaml" --robot robots/hrp2.yaml --parameters "$parameters" \
      --strategy "${strategy%_paper_starts}" $variant --seed "$seed" --stop.min-change-voxels 0 --out "$dir" > "$dir.log" 2>&1 ||
      { echo "model_generalisation: $object $strategy seed $seed failed (see $dir.log)" >&2; exit 255; }
    echo "model_generalisation: $object $strategy seed $seed: $(grep "^model: .* after" "$dir.log" | sed "s/^model: //; s/; unknown surface [0-9]* voxels.*observable/; observable/")" >&2'
/usr/bin/python3 - "$out" $objects <<'PY'
import csv, glob, json, os, sys
out, objects = sys.argv[1], sys.argv[2:]
rows, curves = [], []
for name in objects:
    for run_json in sorted(glob.glob(f"{out}/{name}/*/run.json")):
        run = json.load(open(run_json))
        outcome, truth = run["outcome"], run["outcome"]["truth"]
        views = list(csv.DictReader(open(os.path.join(os.path.dirname(run_json), "views.csv"))))
        strategy = run["parameters"]["strategy"]
        if strategy == "newuoa" and not run["parameters"]["newuoa.start_at_unknown"]:
            strategy = "newuoa_paper_starts"
        at_modelled = float(views[-1]["observable_surface_pct"]) if outcome["modelled"] else ""
        rows.append({"object": name, "strategy": strategy, "seed": run["seed"], "views": outcome["views"],
                     "end": outcome["end"], "modelled": int(outcome["modelled"]),
                     "observable_pct_at_end": f"{100 * truth['observed_observable_surface']:.2f}",
                     "observable_pct_at_modelled": at_modelled,
                     "views_to_95": truth["views_to_observable_coverage_95"] or "",
                     "true_surface_pct": f"{100 * truth['observed_true_surface']:.2f}",
                     "true_surface_exact_pct": f"{100 * truth['observed_true_surface_exact']:.2f}",
                     "observable_of_true_pct": f"{100 * truth['observable_surface_voxels'] / truth['true_surface_voxels']:.2f}",
                     "falsely_occupied_voxels": truth["falsely_occupied_voxels"],
                     "false_surface_voxels": truth["false_surface_voxels"],
                     "median_minimum_s": outcome.get("median_minimum_s", ""), "wall_s": f"{run['wall_s']:.2f}"})
        for v in views:
            curves.append({"object": name, "strategy": strategy, "seed": run["seed"], "view": v["view"],
                           "observable_surface_pct": v["observable_surface_pct"], "unknown_surface_pct": v["unknown_surface_pct"]})
if not rows:
    sys.exit(f"model_generalisation: no run.json under {out}")
for path, table in ((f"{out}/raw.csv", rows), (f"{out}/curves.csv", curves)):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
print(f"model_generalisation: wrote {out}/raw.csv ({len(rows)} runs) and {out}/curves.csv")
PY
