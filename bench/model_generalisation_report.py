#!/usr/bin/env python3
"""The table and the plot of bench/model_generalisation.sh's raw.csv and curves.csv (object modelling against the
truth: three objects; NEWUOA with and without our extra start, the circle and the random baseline; ten seeds).

Usage: bench/model_generalisation_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv, curves.csv and README.md;
writes RESULTS_DIR/table.md and RESULTS_DIR/coverage_per_view.png)
"""
import csv
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STRATEGIES = ["newuoa", "newuoa_paper_starts", "circle", "random"]
COLOURS = {"newuoa": "#0072B2", "newuoa_paper_starts": "#56B4E9", "circle": "#E69F00", "random": "#009E73"}
MAX_VIEWS = 30


def views_to_95(row):
    """Views to 95 % of the observable true surface; a run that never got there counts as MAX_VIEWS + 1."""
    return int(row["views_to_95"]) if row["views_to_95"] else MAX_VIEWS + 1


def shown(value):
    return f"> {MAX_VIEWS}" if value > MAX_VIEWS else f"{value:g}"


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    curves = list(csv.DictReader(open(os.path.join(results, "curves.csv"))))
    about = open(os.path.join(results, "README.md")).read().strip()
    objects = list(dict.fromkeys(r["object"] for r in rows))
    lines = [about, "", "Made by bench/model_generalisation_report.py from raw.csv and curves.csv.", "",
             "| object | strategy | runs | median views to 95 % of the observable surface | reached 95 % | "
             "declared modelled | observable surface at \"modelled\" (min / median %) | observable surface after "
             "the last view (median %) | all true surface (median %; exact voxel) | false surface voxels (median) | "
             "median s per NEWUOA minimum |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for o in objects:
        for s in STRATEGIES:
            sel = [r for r in rows if r["object"] == o and r["strategy"] == s]
            if not sel:
                continue
            to95 = [views_to_95(r) for r in sel]
            modelled = [float(r["observable_pct_at_modelled"]) for r in sel if r["modelled"] == "1"]
            at_modelled = f"{min(modelled):.1f} / {statistics.median(modelled):.1f}" if modelled else "—"
            minima = [float(r["median_minimum_s"]) for r in sel if r["median_minimum_s"]]
            lines.append(
                f"| {o} | {s} | {len(sel)} | {shown(statistics.median(to95))} | "
                f"{sum(v <= MAX_VIEWS for v in to95)}/{len(sel)} | {len(modelled)}/{len(sel)} | {at_modelled} | "
                f"{statistics.median(float(r['observable_pct_at_end']) for r in sel):.1f} | "
                f"{statistics.median(float(r['true_surface_pct']) for r in sel):.1f}; "
                f"{statistics.median(float(r['true_surface_exact_pct']) for r in sel):.1f} | "
                f"{statistics.median(int(r['false_surface_voxels']) for r in sel):g} | "
                f"{f'{statistics.median(minima):.3f}' if minima else '—'} |")
    lines += ["", "NEWUOA against each baseline, seed by seed (views to 95 % of the observable surface; a run that never "
              "got there counts as 31):", "",
              "| object | baseline | NEWUOA fewer | equal | more | median difference (NEWUOA − baseline) |", "|---|---|---|---|---|---|"]
    for o in objects:
        newuoa = {r["seed"]: views_to_95(r) for r in rows if r["object"] == o and r["strategy"] == "newuoa"}
        for s in STRATEGIES[1:]:
            other = {r["seed"]: views_to_95(r) for r in rows if r["object"] == o and r["strategy"] == s}
            seeds = sorted(set(newuoa) & set(other), key=int)
            if not seeds:
                continue
            d = [newuoa[k] - other[k] for k in seeds]
            lines.append(f"| {o} | {s} | {sum(x < 0 for x in d)} | {sum(x == 0 for x in d)} | {sum(x > 0 for x in d)} | "
                         f"{statistics.median(d):g} |")
    observable = {o: statistics.median(float(r["observable_of_true_pct"]) for r in rows if r["object"] == o) for o in objects}
    lines += ["", "Observable share of each object's true surface (seen by some feasible noise-free view): " +
              ", ".join(f"{o} {observable[o]:.1f} %" for o in objects) + "."]
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    figure, axes = plt.subplots(1, len(objects), figsize=(4.2 * len(objects), 3.8), sharey=True, squeeze=False)
    for axis, o in zip(axes[0], objects):
        for s in STRATEGIES:
            per_view = {}
            for c in curves:
                if c["object"] == o and c["strategy"] == s:
                    per_view.setdefault(int(c["view"]), []).append(float(c["observable_surface_pct"]))
            if not per_view:
                continue
            xs = sorted(per_view)
            # A run that ended (modelled) keeps its last coverage for the later views of the median.
            last = {}
            for c in curves:
                if c["object"] == o and c["strategy"] == s:
                    last[c["seed"]] = max(last.get(c["seed"], (0, 0)), (int(c["view"]), float(c["observable_surface_pct"])))
            filled = []
            for x in xs:
                values = [float(c["observable_surface_pct"]) for c in curves
                          if c["object"] == o and c["strategy"] == s and int(c["view"]) == x]
                values += [v for seed, (n, v) in last.items() if n < x]
                filled.append(statistics.median(values))
            axis.plot(xs, filled, color=COLOURS[s], label=s, linewidth=2)
        axis.axhline(95, color="black", linewidth=0.8, linestyle="--")
        axis.set_title(f"{o} (median of {len({r['seed'] for r in rows if r['object'] == o})} seeds)")
        axis.set_xlabel("views")
        axis.set_xlim(1, MAX_VIEWS)
        axis.grid(alpha=0.3)
    axes[0][0].set_ylabel("observable true surface observed (%)")
    axes[0][0].legend(loc="lower right")
    figure.suptitle("Object modelling judged against the truth: coverage after each view (dashed: 95 %)")
    figure.tight_layout()
    figure.savefig(os.path.join(results, "coverage_per_view.png"), dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
