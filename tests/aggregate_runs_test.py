#!/usr/bin/env python3
"""Tests of bench/aggregate_runs.py on hand-written run.json files whose statistics are worked out by hand.
Run: python3 tests/aggregate_runs_test.py (ctest runs it as aggregate_runs)."""
import csv
import importlib.util
import json
import pathlib
import subprocess
import sys
import tempfile
import unittest

SCRIPT = pathlib.Path(__file__).resolve().parents[1] / "bench" / "aggregate_runs.py"

# 3 seeds x 2 values of lambda_mc: (seed, views, distance_m or None = absent, success, planning_s of each view).
RUNS = {
    2: [(1, 4, 10.0, True, [0.0, 1.0, 3.0]),  # per-run median planning_s 1.0
        (2, 7, 20.0, True, [2.0, 4.0]),       # 3.0
        (3, 10, 40.0, False, [5.0])],         # 5.0
    10: [(1, 2, 5.0, True, [0.5]),            # 0.5
         (2, 3, None, True, [0.5, 1.5]),      # 1.0
         (3, 9, 7.0, True, [])],              # no views: planning_s absent
}


def run_json(mc, seed, views, distance, success, planning):
    outcome = {"status": "found" if success else "not_found", "success": success, "views": views}
    if distance is not None:
        outcome["distance_m"] = distance
    return {
        "format": "vantage-run/1", "command": "search", "planner": "visibility_map", "version": "0.1.0",
        "git_revision": None, "machine": {"cpu": "test", "cores": 2, "gl_renderer": None},
        "backend": {"name": "embree", "threads": 0, "description": "Embree"},
        "inputs": {"scene": "assets/scenes/search_room.yaml", "robot": "robots/hrp2.yaml"},
        "seed": seed,
        "parameters": {"lambda_dp": 1000, "lambda_mc": mc, "max_views": 15, "keep_going": False,
                       "objective.lambda_z": 0.05, "weights": [1, 2], "seed": seed},
        "outcome": outcome,
        "views": [{"view": i + 1, "planning_s": p, "candidates": 100, "status": "chose"}
                  for i, p in enumerate(planning)],
        "started_utc": "2026-12-15T01:00:00Z", "wall_s": 1.0 + seed,
    }


def aggregate(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)


class AggregateRunsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        self.runs = self.dir / "runs"
        for mc, rows in RUNS.items():
            for seed, *rest in rows:
                # Folder names sort "mc10" before "mc2": the output must still sort 2 before 10.
                d = self.runs / f"mc{mc}" / f"seed{seed}"
                d.mkdir(parents=True)
                (d / "run.json").write_text(json.dumps(run_json(mc, seed, *rest)))
                (d / "views.csv").write_text("view\n1\n")  # other files beside it are ignored

    def tearDown(self):
        self.tmp.cleanup()

    def read_csv(self, *extra):
        out = self.dir / "out.csv"
        result = aggregate(self.runs, "--csv", out, *extra)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(out, newline="") as f:
            return list(csv.DictReader(f)), result

    def check_stats(self, row, n, median, q1, q3, lo, hi):
        self.assertEqual(int(row["n"]), n)
        for key, want in (("median", median), ("q1", q1), ("q3", q3), ("iqr", q3 - q1), ("min", lo), ("max", hi)):
            self.assertAlmostEqual(float(row[key]), want, msg=f"{row['metric']} {key}")

    def test_default_grouping_and_statistics(self):
        rows, result = self.read_csv()
        # Grouped by command, planner, backend and the one parameter that differs (not seed, not the constants).
        self.assertEqual(list(rows[0])[:5], ["command", "planner", "backend.name", "lambda_mc", "runs"])
        # Default metrics: numeric outcome fields (not the boolean success), then per-view *_s medians.
        self.assertEqual([r["metric"] for r in rows if r["lambda_mc"] == "2"],
                         ["outcome.views", "outcome.distance_m", "views.planning_s"])
        self.assertEqual([r["lambda_mc"] for r in rows], ["2"] * 3 + ["10"] * 3)  # numeric order
        by = {(r["lambda_mc"], r["metric"]): r for r in rows}
        first = by["2", "outcome.views"]
        self.assertEqual((first["command"], first["planner"], first["backend.name"]),
                         ("search", "visibility_map", "embree"))
        self.assertEqual((first["runs"], first["seeds"]), ("3", "1-3"))
        self.assertEqual((first["success_count"], first["success_runs"]), ("2", "3"))
        self.assertAlmostEqual(float(first["success_rate"]), 2 / 3)
        self.assertEqual(by["10", "outcome.views"]["success_count"], "3")
        # Inclusive quartiles of 3 values a <= b <= c: Q1 = (a + b) / 2, Q3 = (b + c) / 2.
        self.check_stats(first, 3, 7, 5.5, 8.5, 4, 10)
        self.check_stats(by["2", "outcome.distance_m"], 3, 20, 15, 30, 10, 40)
        self.check_stats(by["2", "views.planning_s"], 3, 3, 2, 4, 1, 5)
        self.check_stats(by["10", "outcome.views"], 3, 3, 2.5, 6, 2, 9)
        # Absent in one run: left out, n = 2. Two values a, b: Q1 = a + (b - a) / 4, Q3 = a + 3 (b - a) / 4.
        self.check_stats(by["10", "outcome.distance_m"], 2, 6, 5.5, 6.5, 5, 7)
        self.check_stats(by["10", "views.planning_s"], 2, 0.75, 0.625, 0.875, 0.5, 1.0)

        # The Markdown table goes to stdout: constant grouping values said once, n out of runs shown.
        md = result.stdout
        self.assertIn("# 6 runs, 2 configurations", md)
        self.assertIn("Common to all: command = search, planner = visibility_map, backend.name = embree.", md)
        self.assertIn("| lambda_mc | runs | seeds | success (outcome.success) |", md)
        self.assertIn("| 2 | 3 | 1-3 | 2/3 (67 %) |", md)
        self.assertIn("| 10 | 2/3 | 6 | 5.5 | 6.5 | 1 | 5 | 7 |", md)  # outcome.distance_m of lambda_mc 10
        self.assertLess(md.index("| 2 | 3 | 1-3"), md.index("| 10 | 3 | 1-3"))

    def test_group_by(self):
        rows, _ = self.read_csv("--group-by", "backend.name", "--metrics", "outcome.views,wall_s")
        self.assertEqual(list(rows[0])[:2], ["backend.name", "runs"])
        self.assertEqual([r["metric"] for r in rows], ["outcome.views", "wall_s"])
        views = rows[0]
        self.assertEqual((views["backend.name"], views["runs"], views["success_count"]), ("embree", "6", "5"))
        # Views 2, 3, 4, 7, 9, 10: median 5.5; Q1 at position 1.25 = 3.25, Q3 at 3.75 = 8.5.
        self.check_stats(views, 6, 5.5, 3.25, 8.5, 2, 10)
        self.check_stats(rows[1], 6, 3, 2.25, 3.75, 2, 4)  # wall_s = 1 + seed: 2, 2, 3, 3, 4, 4 (positions 1.25, 3.75)
        # A parameter whose name holds a dot, and a list-valued one.
        rows, _ = self.read_csv("--group-by", "objective.lambda_z,weights,lambda_mc", "--metrics", "outcome.views")
        self.assertEqual([(r["objective.lambda_z"], r["weights"], r["lambda_mc"]) for r in rows],
                         [("0.05", "[1, 2]", "2"), ("0.05", "[1, 2]", "10")])

    def test_deterministic(self):
        files = sorted(self.runs.rglob("run.json"))
        a = aggregate(*files)
        b = aggregate(*reversed(files), self.runs)  # other order, and every file twice
        self.assertEqual(a.returncode, 0, a.stderr)
        self.assertEqual(a.stdout, b.stdout)

    def test_bad_files(self):
        bad = self.dir / "bad"
        bad.mkdir()
        cases = {"not_json/run.json": "{not json", "other_format/run.json": json.dumps({"format": "vantage-run/2"}),
                 "array/run.json": "[1, 2]", "bad_views/run.json": json.dumps({"format": "vantage-run/1",
                                                                              "views": {"view": 1}})}
        for name, text in cases.items():
            path = bad / name
            path.parent.mkdir()
            path.write_text(text)
            for args in ([path], [self.runs, path]):  # alone, and beside good runs
                result = aggregate(*args)
                self.assertEqual(result.returncode, 2, name)
                self.assertEqual(len(result.stderr.splitlines()), 1, result.stderr)
                self.assertIn(str(path), result.stderr)
                self.assertEqual(result.stdout, "")
        result = aggregate(self.dir / "nowhere")
        self.assertEqual(result.returncode, 2)
        self.assertIn("nowhere", result.stderr)

    def test_plot(self):
        if importlib.util.find_spec("matplotlib") is None:
            self.skipTest(f"matplotlib not importable by {sys.executable}")
        png, md = self.dir / "views.png", self.dir / "table.md"
        result = aggregate(self.runs, "--plot", png, "--table", md, "--plot-metric", "views.planning_s")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stdout, "")  # the table went to --table
        self.assertIn("## views.planning_s", md.read_text())
        self.assertEqual(png.read_bytes()[:8], b"\x89PNG\r\n\x1a\n")
        self.assertGreater(png.stat().st_size, 5000)


if __name__ == "__main__":
    unittest.main()
