#!/usr/bin/env python3
"""Summaries and the table of bench/explore_sweep.sh (paper 003, Table 1).

  explore_report.py header                       the raw.csv header
  explore_report.py summarise RUN_DIR CPU CORES  one raw.csv line from a run's run.json and steps.csv
  explore_report.py report RESULTS_DIR           table.md (and plots when matplotlib is there) from raw.csv alone
"""
import csv
import json
import statistics
import sys
from pathlib import Path

FIELDS = ["scene", "h_loc", "w_loc", "predict", "seed", "steps", "end", "odometry_lost", "coverage_pct", "true_coverage_pct",
          "max_step_error_m", "distance_m", "prediction_abs_error", "prediction_rel_error", "median_planning_ms",
          "cpu", "cores"]


def header():
    print(",".join(FIELDS))


def summarise(run_dir, cpu, cores):
    run_dir = Path(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    params = record["parameters"]
    truth = record["outcome"]["truth"]
    rows = list(csv.DictReader((run_dir / "steps.csv").open()))
    distance = 0.0
    for a, b in zip(rows, rows[1:]):
        distance += ((float(b["true_x"]) - float(a["true_x"])) ** 2 + (float(b["true_y"]) - float(a["true_y"])) ** 2) ** 0.5
    # Predicted (N at the next step, for the chosen control) against what the odometry really followed into it,
    # over the steps where the odometry worked; relative to the points tracked at the step.
    errors, relative = [], []
    for r in rows:
        if r["tracked_next"] == "" or int(r["tracked_now"]) == 0:
            continue
        e = abs(int(r["predicted_next"]) - int(r["tracked_next"]))
        errors.append(e)
        relative.append(e / int(r["tracked_now"]))
    planning = [float(r["planning_ms"]) for r in rows if r["planning_ms"] != ""]
    values = {
        "scene": Path(record["inputs"]["scene"]).stem, "h_loc": params["h_loc"], "w_loc": params["w_loc"], "predict": params["predict"], "seed": params["seed"],
        "steps": len(rows), "end": record["outcome"]["end"], "odometry_lost": int(bool(truth["odometry_lost"])),
        "coverage_pct": f'{100 * truth["coverage"]:.2f}', "true_coverage_pct": f'{100 * truth["true_coverage"]:.2f}',
        "max_step_error_m": f'{truth["max_step_error_m"]:.4f}', "distance_m": f"{distance:.2f}",
        "prediction_abs_error": f"{statistics.mean(errors):.2f}" if errors else "",
        "prediction_rel_error": f"{statistics.mean(relative):.4f}" if relative else "",
        "median_planning_ms": f"{statistics.median(planning):.3f}" if planning else "",
        "cpu": f'"{cpu}"', "cores": cores,
    }
    print(",".join(str(values[f]) for f in FIELDS))


def report(results):
    results = Path(results)
    runs = list(csv.DictReader((results / "raw.csv").open()))
    groups = {}
    for r in runs:
        groups.setdefault((r.get("scene", "vo_room"), r["predict"], int(r["h_loc"]), float(r["w_loc"])), []).append(r)
    scenes = ", ".join(sorted({r.get("scene", "vo_room") for r in runs}))
    lines = [f"# Paper 003, Table 1: `vantage explore` in {scenes}", "",
             f"Written by bench/explore_report.py from raw.csv ({len(runs)} runs, {runs[0]['cpu']}, "
             f"{runs[0]['cores']} cores). Coverage = the robot's own explored free area / the true free area at the "
             "end of the run; a run ends when its odometry is lost or after max_steps. Max step error = the largest "
             "|estimated - true| translation of one step's motion. Prediction error = mean |N(X_n+1) - points followed "
             "into step n+1| over the run. Predict `paper` = the paper's eqs. 1-10 less the band along the image's edges "
             "where the odometry finds no corner (ours); `occlusion` also drops points the robot's map hides. Every "
             "run's parameters (stereo_range and turn_back_sequences among them) are in its run.json in runs.tar.gz.",
             "",
             "| scene | predict | H_loc | w_loc | runs | odometry lost | max step error >= 0.10 m | max step error (median, max) m "
             "| coverage median % (min-max) | truly swept median % | distance median m | prediction error (points, rel.) "
             "| MPC step median ms |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (scene, predict, h, w), rs in sorted(groups.items()):
        cov = [float(r["coverage_pct"]) for r in rs]
        swept = [float(r["true_coverage_pct"]) for r in rs]
        err = [float(r["max_step_error_m"]) for r in rs]
        dist = [float(r["distance_m"]) for r in rs]
        pe = [float(r["prediction_abs_error"]) for r in rs if r["prediction_abs_error"]]
        pr = [float(r["prediction_rel_error"]) for r in rs if r["prediction_rel_error"]]
        ms = [float(r["median_planning_ms"]) for r in rs if r["median_planning_ms"]]
        lost = sum(int(r["odometry_lost"]) for r in rs)
        big = sum(e >= 0.10 for e in err)
        lines.append(f"| {scene} | {predict} | {h} | {w:g} | {len(rs)} | {lost} | {big} | {statistics.median(err):.3f}, {max(err):.3f} "
                     f"| {statistics.median(cov):.1f} ({min(cov):.1f}-{max(cov):.1f}) | {statistics.median(swept):.1f} "
                     f"| {statistics.median(dist):.1f} | {statistics.mean(pe) if pe else 0:.1f}, "
                     f"{statistics.mean(pr) if pr else 0:.3f} | {statistics.median(ms) if ms else 0:.2f} |")
    lines += ["", "Per run:", "", "| scene | predict | H_loc | w_loc | seed | steps | end | odometry lost | coverage % "
              "| max step error m | distance m |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(f"| {r.get('scene', 'vo_room')} | {r['predict']} | {r['h_loc']} | {r['w_loc']} | {r['seed']} | {r['steps']} | {r['end']} "
                     f"| {r['odometry_lost']} | {r['coverage_pct']} | {r['max_step_error_m']} | {r['distance_m']} |")
    pictures = sorted(results.glob("trajectory_*.png"))
    if pictures:
        lines += ["", "Trajectories of the first seed (blue: visual odometry, red: truth; light blue: explored by the "
                  "robot; black: obstacles in its map, grey: true ones):", ""]
        lines += [f"![{p.stem}]({p.name})" for p in pictures]
    (results / "table.md").write_text("\n".join(lines) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("explore_report.py: no matplotlib, table only", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    # The plots by (scene, H_loc, w_loc), the paper's prediction only.
    paper = {(k[0], k[2], k[3]): v for k, v in groups.items() if k[1] == "paper"}
    several = len({k[0] for k in paper}) > 1
    for scene, h in sorted({k[:2] for k in paper}):
        keys = sorted(k for k in paper if k[:2] == (scene, h))
        ws = [k[2] for k in keys]
        meds = [statistics.median(float(r["coverage_pct"]) for r in paper[k]) for k in keys]
        axes[0].plot(ws, meds, "o-", label=f"{scene + ', ' if several else ''}H_loc = {h}")
        for k in keys:
            axes[0].scatter([k[2]] * len(paper[k]), [float(r["coverage_pct"]) for r in paper[k]], s=8, alpha=0.4)
    axes[0].set_xlabel("w_loc")
    axes[0].set_ylabel("coverage % (median line, runs as dots)")
    axes[0].legend()
    axes[0].set_title("Coverage against w_loc and H_loc")
    for k, rs in sorted(paper.items()):
        axes[1].scatter([k[2] + 0.003 * k[1]] * len(rs), [float(r["max_step_error_m"]) for r in rs], s=12,
                        label=f"{k[0] + ', ' if several else ''}H_loc {k[1]}" if k[2] == 0.07 or k[1] == 0 else None)
    axes[1].axhline(0.10, color="grey", ls="--", lw=0.8)
    axes[1].set_xlabel("w_loc (offset by H_loc)")
    axes[1].set_ylabel("max step error (m)")
    axes[1].set_title("Largest one-step odometry error per run")
    fig.tight_layout()
    fig.savefig(results / "table1.png", dpi=110)
    print(f"explore_report.py: wrote {results / 'table.md'} and {results / 'table1.png'}", file=sys.stderr)


if __name__ == "__main__":
    command = sys.argv[1] if len(sys.argv) > 1 else ""
    if command == "header":
        header()
    elif command == "summarise" and len(sys.argv) == 5:
        summarise(*sys.argv[2:])
    elif command == "report" and len(sys.argv) == 3:
        report(sys.argv[2])
    else:
        sys.exit(__doc__)
