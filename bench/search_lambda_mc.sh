#!/usr/bin/env bash
# Paper 000's λ_MC table re-measured (issue 12): the object search in assets/scenes/search_room.yaml, 50 views
# with --keep-going, λ_NI = 1000, planner seeds 1-5, for the paper's λ_MC values 0.01 ... 3, with MC in our units
# (--mc-units si: metres walked, radians) and in the paper's as we read them (--mc-units paper: 5 cm navigation
# cells, degrees). One line per run in OUT/raw.csv; bench/search_lambda_mc_report.py makes the table.
# Usage: bench/search_lambda_mc.sh [build dir, default build] [output dir, default out/search_lambda_mc]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
out=${2:-out/search_lambda_mc}
mkdir -p "$out"
export VANTAGE="$build/vantage" RUNS="$out"
for units in si paper; do
  for mc in 0.01 0.1 0.2 0.5 2 3; do
    for seed in 1 2 3 4 5; do echo "$units $mc $seed"; done
  done
done | xargs -P "$(nproc)" -L 1 bash -c '
  dir="$RUNS/$0-mc$1-seed$2"
  [ -f "$dir/run.json" ] && exit 0  # done in an earlier, interrupted sweep
  "$VANTAGE" search --scene assets/scenes/search_room.yaml --robot robots/hrp2.yaml --out "$dir" --seed $2 \
    --max-views 50 --keep-going --lambda-ni 1000 --lambda-mc $1 --mc-units $0 > "$dir.log" 2>&1 ||
    { echo "search_lambda_mc: $0 λ_MC $1 seed $2 failed (see $dir.log)" >&2; exit 255; }'
/usr/bin/python3 - "$out" <<'PY'
import csv, glob, json, os, sys
out = sys.argv[1]
rows = []
for run_json in sorted(glob.glob(f"{out}/*/run.json")):
    run = json.load(open(run_json))
    p, o = run["parameters"], run["outcome"]
    rows.append({"mc_units": p["mc_units"], "lambda_mc": p["lambda_mc"], "seed": run["seed"], "views": o["views"],
                 "distance_m": f"{o['distance_m']:.2f}", "unknown_pct": f"{o['unknown_pct']:.2f}",
                 "found_at_truth": int(o["truth"]["found_at_truth"])})
if not rows:
    sys.exit(f"search_lambda_mc: no run.json under {out}")
with open(f"{out}/raw.csv", "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"search_lambda_mc: wrote {out}/raw.csv ({len(rows)} runs)")
PY
