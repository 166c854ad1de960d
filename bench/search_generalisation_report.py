#!/usr/bin/env python3
"""The table and the plot of bench/search_generalisation.sh's raw.csv (one line per search run).

Usage: bench/search_generalisation_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv and RESULTS_DIR/README.md;
writes RESULTS_DIR/table.md and RESULTS_DIR/views_vs_area.png)
"""
import csv
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"default": "default (map-derived prior, detector misses as the update assumes)",
          "uniform": "--prior uniform", "kind": "--detector-misses=false (never misses a target in view)"}


def median_text(values):
    return f"{statistics.median(values):g}" if values else "—"


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    about = open(os.path.join(results, "README.md")).read().strip()
    configurations = list(dict.fromkeys(r["configuration"] for r in rows))
    lines = [about, "", "Made by bench/search_generalisation_report.py from raw.csv.", "",
             "| configuration | search_room: found within 15 views (seeds 1–10) | median views to a find (paper: 15) | "
             "generated rooms: found within 15 views per 24 m² | median views to a find per 24 m² | "
             "found at all (≤ 70 views) |",
             "|---|---|---|---|---|---|"]
    for c in configurations:
        room = [r for r in rows if r["configuration"] == c and not r["scene"].startswith("generated:")]
        rooms = [r for r in rows if r["configuration"] == c and r["scene"].startswith("generated:")]
        room_views = [int(r["views"]) for r in room if r["found_at_truth"] == "1"]
        scaled = [int(r["views"]) * 24 / float(r["floor_m2"]) for r in rooms if r["found_at_truth"] == "1"]
        within = sum(int(r["within_budget"]) for r in rooms)
        lines.append(f"| {LABELS.get(c, c)} | {sum(int(r['within_budget']) for r in room)}/{len(room)} | "
                     f"{median_text(room_views)} | {within}/{len(rooms)} ({100 * within / max(1, len(rooms)):.0f} %) | "
                     f"{median_text([round(v, 1) for v in scaled])} | "
                     f"{sum(int(r['found_at_truth']) for r in rooms)}/{len(rooms)} |")
    lines += ["", "Per support of the target (generated rooms, found within budget / rooms):", "",
              "| configuration | " + " | ".join(["floor", "table", "shelf", "cabinet"]) + " |", "|---|---|---|---|---|"]
    for c in configurations:
        cells = []
        for support in ["floor", "table", "shelf", "cabinet"]:
            sel = [r for r in rows if r["configuration"] == c and r["scene"].startswith("generated:") and r["support"] == support]
            cells.append(f"{sum(int(r['within_budget']) for r in sel)}/{len(sel)}")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    figure, axes = plt.subplots(figsize=(9.5, 4.5))
    areas = sorted({float(r["floor_m2"]) for r in rows if r["scene"].startswith("generated:")})
    if areas:
        xs = [min(areas) - 2, max(areas) + 2]
        axes.plot(xs, [15 * x / 24 for x in xs], color="black", linewidth=1, label="budget: 15 views per 24 m²")
    markers = {"default": ("o", "#0072B2"), "uniform": ("s", "#E69F00"), "kind": ("^", "#009E73")}
    for c in configurations:
        marker, colour = markers.get(c, ("o", "grey"))
        sel = [r for r in rows if r["configuration"] == c and r["scene"].startswith("generated:")]
        found = [r for r in sel if r["found_at_truth"] == "1"]
        missed = [r for r in sel if r["found_at_truth"] != "1"]
        axes.scatter([float(r["floor_m2"]) for r in found], [int(r["views"]) for r in found], marker=marker,
                     facecolors="none", edgecolors=colour, label=f"{c}: found")
        axes.scatter([float(r["floor_m2"]) for r in missed], [72] * len(missed), marker="x", color=colour,
                     label=f"{c}: not found in 70 views")
    axes.set_xlabel("floor area of the generated room (m²)")
    axes.set_ylabel("views to a find at the truth")
    axes.set_title("Object search in 30 generated rooms (planner seed 1)")
    axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    figure.tight_layout()
    figure.savefig(os.path.join(results, "views_vs_area.png"), dpi=110)
    print(f"search_generalisation_report: wrote {os.path.join(results, 'table.md')} and views_vs_area.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
