#!/usr/bin/env python3
"""Paper 000's λ_MC table beside ours, from bench/search_lambda_mc.sh's raw.csv.

Usage: bench/search_lambda_mc_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv and RESULTS_DIR/README.md, writes
RESULTS_DIR/table.md)
"""
import csv
import os
import statistics
import sys

# Paper 000, the table of section III (50 views, λ_NI = 1000): the published figures.
PAPER = {0.01: (91.3, 13.8), 0.1: (71.4, 13.7), 0.2: (56.3, 13.7), 0.5: (45.7, 16.0), 2.0: (21.0, 21.0), 3.0: (16.0, 19.0)}
UNITS = {"si": "MC in metres walked and radians (--mc-units si, the default)",
         "paper": "MC in 5 cm navigation cells and degrees (--mc-units paper)"}


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    about = open(os.path.join(results, "README.md")).read().strip()
    values = sorted(PAPER)
    lines = [about, "", "Made by bench/search_lambda_mc_report.py from raw.csv; medians over planner seeds 1–5.", "",
             "| | " + " | ".join(f"λ_MC {v:g}" for v in values) + " |", "|---|" + "---|" * len(values)]
    lines.append("| paper: total distance (m) | " + " | ".join(f"{PAPER[v][0]:g}" for v in values) + " |")
    lines.append("| paper: unknown left (%) | " + " | ".join(f"{PAPER[v][1]:g}" for v in values) + " |")
    for units in ["si", "paper"]:
        for metric, label in [("distance_m", "total distance (m)"), ("unknown_pct", "unknown left (%)")]:
            cells = []
            for v in values:
                sel = [float(r[metric]) for r in rows if r["mc_units"] == units and abs(float(r["lambda_mc"]) - v) < 1e-12]
                cells.append(f"{statistics.median(sel):.1f}" if sel else "—")
            lines.append(f"| {UNITS[units]}: {label} | " + " | ".join(cells) + " |")
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"search_lambda_mc_report: wrote {os.path.join(results, 'table.md')}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
