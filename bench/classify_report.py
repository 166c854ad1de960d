#!/usr/bin/env python3
"""table.md of bench/results/classify/ from the raw outputs bench/classify_bench.sh copied there (summary.csv,
episodes.csv, timings.json). Usage: bench/classify_report.py RESULTS_DIR"""
import csv, json, os, sys


def main(results):
    timings = json.load(open(os.path.join(results, "timings.json")))
    rows = list(csv.DictReader(open(os.path.join(results, "summary.csv"))))
    episodes = list(csv.DictReader(open(os.path.join(results, "episodes.csv"))))
    by = {r["strategy"]: r for r in rows}
    nvp = by.get("nvp")
    solver, training, wall = timings["solver"], timings["training"], timings["wall_s"]
    run = json.load(open(os.path.join(results, "run.json")))
    K, g0 = run["parameters"]["wrong_decision_cost"], run["parameters"]["measurement_cost"]
    hypotheses = len({e["truth"] for e in episodes})
    scenes = len({e["scene"] for e in episodes})
    starts = len({(e["scene"], e["start"]) for e in episodes}) // max(1, scenes)
    def table(rows):
        lines = ["| strategy | accuracy | measurements | movement (m) | total cost | nvp − this (cost) | median online step (ms) |",
                 "|---|---|---|---|---|---|---|"]
        for r in rows:
            f = lambda k: float(r[k])
            diff = "—" if not r["nvp_minus_this_cost"] else f"{f('nvp_minus_this_cost'):.2f} [{f('nvp_minus_this_low'):.2f}, {f('nvp_minus_this_high'):.2f}]"
            lines.append(f"| {r['strategy']} | {100 * f('accuracy'):.1f} % [{100 * f('accuracy_low'):.1f}, {100 * f('accuracy_high'):.1f}] "
                         f"| {f('measurements'):.2f} [{f('measurements_low'):.2f}, {f('measurements_high'):.2f}] "
                         f"| {f('movement_m'):.2f} | {f('total_cost'):.2f} [{f('total_cost_low'):.2f}, {f('total_cost_high'):.2f}] "
                         f"| {diff} | {f('median_online_ms'):.4f} |")
        return lines

    md = ["# Active classification, paper 004 (`bench/classify_bench.sh`)", "",
          f"{scenes} test scenes (seeds {min(int(e['scene_seed']) for e in episodes)}–"
          f"{max(int(e['scene_seed']) for e in episodes)}, {scenes / hypotheses:g} per hypothesis) × {starts} random "
          f"starts per strategy; K = {K:g}, g0 = {g0:g}; the baselines stop at p ≥ {timings['stop_probability']:g} (tuned on the "
          f"validation scenes, below). Machine: {timings['machine']['cpu']}, "
          f"{timings['machine']['cores']} cores. Means with 95 % bootstrap intervals (2000 resamples); "
          "\"nvp − this\" is the paired difference of total cost per episode (same scene, same start).", "",
          ] + table(rows)
    if nvp:
        md += ["", "Measurements of each baseline against the planner's: " + ", ".join(
            f"{s} {100 * (float(by[s]['measurements']) / float(nvp['measurements']) - 1):+.0f} %"
            for s in by if s not in ("nvp", "static")) + "."]
    tuning = list(csv.reader(open(os.path.join(results, "tuning.csv"))))
    by_p = {}
    for p, strategy, measurements in tuning:
        by_p.setdefault(p, {})[strategy] = float(measurements)
    md += ["", "Tuning the stopping probability on the validation scenes (seeds 1–35, 6 starts), mean measurements: " +
           "; ".join(f"p ≥ {p}: nvp {v['nvp']:.2f}, random {v['random']:.2f}" for p, v in by_p.items()) + "."]
    paper = os.path.join(results, "summary_stop_0.6.csv")
    if os.path.exists(paper):
        md += ["", "The same test episodes with the paper's stopping probability 0.6:", ""] + table(
            list(csv.DictReader(open(paper))))
    md += ["", "| stage | wall time | detail |", "|---|---|---|",
           f"| train | {wall['train']:.0f} s | {training['seconds']:.0f} s building, the rest validating; single-view "
           f"accuracy on validation scenes {100 * training['single_view_accuracy']:.1f} % |",
           f"| solve | {wall['solve']:.0f} s | {solver['seconds']:.1f} s solving, {solver['iterations']} Perseus iterations, "
           f"{solver['alpha_vectors']} α-vectors over {solver['beliefs']} beliefs; cost from the uniform belief "
           f"{solver['start_lower_bound']:.2f} (lower bound) – {solver['start_upper_bound']:.2f} (policy) |",
           f"| tuning | {wall['tuning']:.0f} s | nvp and random on the validation scenes at 6 stopping probabilities |",
           f"| run | {wall['run']:.0f} s | {len(episodes)} episodes, rendering and detecting included |", "",
           f"The solver's predicted cost from the uniform belief, {solver['predicted_cost']:.3f}, against "
           f"{solver['simulated_episodes']} episodes simulated from the model: {solver['simulated_cost']:.3f} "
           f"({100 * (solver['simulated_cost'] / solver['predicted_cost'] - 1):+.1f} %).", "",
           "Single-view accuracy against depth noise (validation scenes): " + ", ".join(
               f"×{a['scale']:g} {100 * a['accuracy']:.1f} %" for a in training["accuracy_by_noise_scale"]) + ".", "",
           "![single-view decisions](train_confusion.png) ![accuracy against noise](train_accuracy_vs_noise.png)", "",
           "![nvp](confusion_nvp.png) ![greedy-mi](confusion_greedy-mi.png)", "",
           "![random](confusion_random.png) ![static](confusion_static.png)", "",
           "![belief over one episode](belief_episode.png)", ""]
    open(os.path.join(results, "table.md"), "w").write("\n".join(md))
    print(f"classify_report: wrote {results}/table.md")


if __name__ == "__main__":
    main(sys.argv[1])
