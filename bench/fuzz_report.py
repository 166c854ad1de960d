#!/usr/bin/env python3
"""The fuzzing table from bench/fuzz.sh's runs.csv lines: executions, time and findings per target.

Usage: bench/fuzz_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv, writes RESULTS_DIR/table.md)

raw.csv holds runs.csv lines as bench/fuzz.sh wrote them (date, target, seconds, executions, executions_per_s,
corpus_files, findings), from one or more campaigns, and RESULTS_DIR/README.md says which build and command each
came from. A target's executions are summed over its runs (each run starts from the corpus the previous left).
"""
import csv
import os
import sys

TARGETS = ["octomap_bt", "octomap_ot", "scene", "camera", "robot", "poses_csv", "poses_json", "trajectory_tum",
           "parameters"]
GOAL = 10_000_000  # issue 19: every target at least 10 million executions


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    about = open(os.path.join(results, "README.md")).read().strip()
    lines = [about, "", "Made by bench/fuzz_report.py from raw.csv.", "",
             "| target | runs | executions | seconds | executions/s | corpus files (last run) | findings | 10 M reached |",
             "|---|---|---|---|---|---|---|---|"]
    for target in TARGETS:
        runs = [r for r in rows if r["target"] == target]
        if not runs:
            lines.append(f"| {target} | 0 | — | — | — | — | — | no |")
            continue
        executions = sum(int(r["executions"]) for r in runs)
        seconds = sum(int(r["seconds"]) for r in runs)
        findings = sum(int(r["findings"]) for r in runs)
        rate = executions / seconds if seconds else 0
        lines.append(f"| {target} | {len(runs)} | {executions:,} | {seconds:,} | {rate:,.0f} | {runs[-1]['corpus_files']} | "
                     f"{findings} | {'yes' if executions >= GOAL else 'no'} |")
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"fuzz_report: wrote {os.path.join(results, 'table.md')}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
