#!/usr/bin/env python3
"""The table and the plot of bench/search_generalisation.sh's raw.csv (one line per search run).

Usage: bench/search_generalisation_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv and RESULTS_DIR/README.md;
writes RESULTS_DIR/table.md and RESULTS_DIR/views_vs_area.png)
"""
import csv
import math
import os
import statistics
import sys

import numpy as np
import yaml

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"default": "default (map-derived prior, detector misses as the update assumes)",
          "uniform": "--prior uniform", "kind": "--detector-misses=false (never misses a target in view)"}


# The search's defaults these figures assume (planners/visibility_map/search_parameters.h): P_d, the visibility
# grid's orientation step; and the budget of bench/search_generalisation.sh, 15 views per 24 m² of floor.
DETECTION_PROBABILITY, ORIENTATION_STEP_DEG = 0.9, 18.0
ROOM_PER_VIEW_M2 = 24 / 15


def view_footprints(robot, target_half_height=0.075):
    """Per head configuration (camera height, tilt) of the search's visibility grid: the floor area (m²) where a
    target resting on the floor would lie inside the left image and inside the recognition range, and that area
    weighted by the search's detection chance there (P_d times eq. 1 of paper 000 at the range). The floor is open
    and flat (no walls, nothing in the way), so these are the most one view can judge. Numeric, on a 1 cm grid of
    target centres (the target's centre height above the floor is `target_half_height`). `robot`: a robot file
    (robots/*.yaml) as read."""
    stereo, head, recognition = robot["stereo"], robot["head"], robot["recognition"]
    r_min, r_max = recognition["min_range"], recognition["max_range"]
    mean, sigma = (r_min + r_max) / 2, (r_max - r_min) / 2
    tilt_min, tilt_max = head["tilt_limits_deg"]
    # The visibility grid's tilts (make_visibility_grid): multiples of the orientation step within the limits, and
    # the limits themselves.
    step_deg = ORIENTATION_STEP_DEG
    tilts = [k * step_deg for k in range(math.ceil(tilt_min / step_deg - 1e-9), math.floor(tilt_max / step_deg + 1e-9) + 1)]
    tilts = sorted(set([tilt_min] + tilts + [tilt_max]))
    step = 0.01
    xs, ys = np.meshgrid(np.arange(step / 2, r_max, step), np.arange(-r_max + step / 2, r_max, step))
    rows = []
    for height in head["camera_heights"]:
        drop = height - target_half_height
        for tilt in tilts:
            t = math.radians(tilt)
            forward = math.cos(t) * xs + math.sin(t) * drop  # camera z (the camera looks along +x, tilted down)
            down = -math.sin(t) * xs + math.cos(t) * drop    # camera y (image rows grow downwards)
            ahead = forward > 1e-6
            u = stereo["fx"] * -ys / np.where(ahead, forward, 1) + stereo["cx"]
            v = stereo["fy"] * down / np.where(ahead, forward, 1) + stereo["cy"]
            rng = np.sqrt(xs ** 2 + ys ** 2 + drop ** 2)
            seen = (ahead & (u >= -0.5) & (u < stereo["image_width"] - 0.5) & (v >= -0.5) &
                    (v < stereo["image_height"] - 0.5) & (rng >= r_min) & (rng <= r_max))
            chance = DETECTION_PROBABILITY * np.exp(-(rng - mean) ** 2 / (2 * sigma ** 2))
            rows.append((height, tilt, seen.sum() * step * step, (chance * seen).sum() * step * step))
    return rows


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
    lines += ["", "Target in view (any of its points within the recognition range) within the budget, whether or not it "
              "was then found (generated rooms):", "", "| configuration | in view within budget |", "|---|---|"]
    for c in configurations:
        sel = [r for r in rows if r["configuration"] == c and r["scene"].startswith("generated:")]
        seen = sum(1 for r in sel if r["first_in_view"] and int(r["first_in_view"]) <= int(r["budget"]))
        lines.append(f"| {c} | {seen}/{len(sel)} |")
    robot = yaml.safe_load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "robots", "hrp2.yaml")))
    footprints = view_footprints(robot)
    best = max(footprints, key=lambda f: f[3])
    stereo, recognition = robot["stereo"], robot["recognition"]
    lines += ["", f"What one view can judge (robots/hrp2.yaml: {stereo['image_width']} × {stereo['image_height']} at "
              f"fx {stereo['fx']:g}, recognition range {recognition['min_range']:g}–{recognition['max_range']:g} m; "
              f"P_d {DETECTION_PROBABILITY:g}): the open floor on which a target would be in the image and in range, "
              "per head configuration of the visibility grid, and that floor weighted by the chance of detecting the "
              f"target there. The budget of 15 views per 24 m² leaves each view {ROOM_PER_VIEW_M2:.1f} m² of the room.",
              "",
              "| camera height (m) | tilt (°) | floor in view and in range (m²) | weighted by the detection chance (m²) |",
              "|---|---|---|---|"]
    lines += [f"| {h:g} | {t:g} | {a:.2f} | {q:.2f} |" for h, t, a, q in footprints if a > 0]
    lines += ["", f"At best ({best[0]:g} m, {best[1]:g}°) a view judges {best[3]:.2f} m² of floor. For a target placed "
              "at random on the floor of an empty room of area A, the chance that any of N views detects it is at most "
              f"the sum of their chances, N · {best[3]:.2f} m² / A, however the views overlap; with the budget's "
              f"N = A / {ROOM_PER_VIEW_M2:.1f} m² that is at most {100 * best[3] / ROOM_PER_VIEW_M2:.0f} %, and a search also spends views on mapping the room "
              "and on confirming a detection."]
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
