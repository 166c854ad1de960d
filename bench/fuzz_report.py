#!/usr/bin/env python3
"""The fuzzing table from bench/fuzz.sh's runs.csv lines: executions, time and findings per target.

Usage: bench/fuzz_report.py RESULTS_DIR   (reads RESULTS_DIR/raw.csv, writes RESULTS_DIR/table.md)

raw.csv holds runs.csv lines as bench/fuzz.sh wrote them (date, target, seconds, executions, executions_per_s,
corpus_files, findings), from one or more campaigns, and RESULTS_DIR/README.md says which build and command each
came from. A target's executions are summed over its runs (each run starts from the corpus the previous left).
"""
import csv
import datetime
import os
import sys

TARGETS = ["octomap_bt", "octomap_ot", "octomap_landmarks", "scene", "camera", "robot", "poses_csv", "poses_json",
           "trajectory_tum", "parameters"]
GOAL = 10_000_000  # issue 19: every target at least 10 million executions, on the reader as it is now
# When a target's reader last changed (UTC, the commit's time): runs that started before fuzzed an older reader
# and count in the total only. camera: ROS 2 layout and lens validation (acd0ef4, ee1a46c); robot: refuses
# distorted cameras (acd0ef4); octomap_bt and octomap_ot: the header Vantage writes and parses before liboctomap
# reads the body, the landmark file beside the map (dd1d5d3, ee1a46c); poses_csv: named columns in any order
# (e183f5a); scene: random landmarks found near their region, row by row (6699c83, 1a17084, 15fcd8c, 5c1c913, fc94cb2).
READER_CHANGED = {"scene": "2026-12-25T01:37:31Z", "camera": "2026-12-24T10:04:14Z", "robot": "2026-12-24T09:10:37Z",
                  "octomap_bt": "2026-12-24T10:04:14Z", "octomap_ot": "2026-12-24T10:04:14Z",
                  "octomap_landmarks": "2026-12-24T10:04:14Z", "poses_csv": "2026-12-23T18:30:00Z"}


def started(run):
    """When a runs.csv line's run started, as an ISO UTC time comparable with READER_CHANGED."""
    end = datetime.datetime.strptime(run["date"], "%Y-%m-%dT%H:%M:%SZ")
    return (end - datetime.timedelta(seconds=int(run["seconds"]))).strftime("%Y-%m-%dT%H:%M:%SZ")


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    about = open(os.path.join(results, "README.md")).read().strip()
    lines = [about, "", "Made by bench/fuzz_report.py from raw.csv.", "",
             "| target | runs | executions | on the current reader | seconds | executions/s | corpus files (last run) | "
             "findings | 10 M reached on the current reader |",
             "|---|---|---|---|---|---|---|---|---|"]
    for target in TARGETS:
        runs = [r for r in rows if r["target"] == target]
        if not runs:
            lines.append(f"| {target} | 0 | — | — | — | — | — | — | no |")
            continue
        executions = sum(int(r["executions"]) for r in runs)
        seconds = sum(int(r["seconds"]) for r in runs)
        findings = sum(int(r["findings"]) for r in runs)
        rate = executions / seconds if seconds else 0
        # A run's line is written when it ends: it started `seconds` before its date.
        changed = READER_CHANGED.get(target, "")
        current = sum(int(r["executions"]) for r in runs if started(r) >= changed)
        lines.append(f"| {target} | {len(runs)} | {executions:,} | {current:,} | {seconds:,} | {rate:,.0f} | "
                     f"{runs[-1]['corpus_files']} | {findings} | {'yes' if current >= GOAL else 'no'} |")
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"fuzz_report: wrote {os.path.join(results, 'table.md')}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
