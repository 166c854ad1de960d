#!/usr/bin/env python3
"""Mutation check of the core (issue 19): each mutation below is applied on its own to a copy of the source tree,
the copy is rebuilt, and the fast suites run on it; a mutation the suites still pass (a survivor) is a gap in the
tests. Covers the OctoMap reader's guards, pixel classification, pose parsing and the counting.

    tests/mutation_check.py [--work DIR] [--only NAME ...] [--list]

--work: where the copy and its build live (default build-mutation/ in the checkout); reused between runs, so only
the first build is a full one. Prints one line per mutation (killed by which test, or SURVIVED) and exits 1 if any survived.
Takes about a minute per mutation on two cores after the first build.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

# (name, file, original text, mutated text). Each original must occur in the file exactly once.
MUTATIONS = [
    ("ot record guard: a record's size -> sizeof(float)", "engine/octomap_io.cpp",
     "constexpr std::size_t kRecordBytes = sizeof(float) + 1;", "constexpr std::size_t kRecordBytes = sizeof(float);"),
    ("ot depth guard dropped", "engine/octomap_io.cpp",
     "if (children != 0 && depth >= kTreeDepth)", "if (children != 0 && depth > kTreeDepth)"),
    ("ot log-odds finiteness not checked", "engine/octomap_io.cpp",
     "if (!std::isfinite(log_odds))", "if (false && !std::isfinite(log_odds))"),
    ("bt record guard: 2 bytes -> 1", "engine/octomap_io.cpp",
     "if (bytes.size() - offset < 2)", "if (bytes.size() - offset < 1)"),
    ("bt childless inner node accepted", "engine/octomap_io.cpp", "if (any == 0)", "if (any < 0)"),
    ("bt depth guard off by one", "engine/octomap_io.cpp",
     "if (inner > 0 && depth + 1 >= kTreeDepth)", "if (inner > 0 && depth >= kTreeDepth)"),
    ("header node count not compared with the body", "engine/octomap_io.cpp",
     "if (nodes != header.size)", "if (nodes < header.size)"),
    ("pixel range: max_range exclusive", "engine/view_counting.cpp",
     "if (range < camera.min_range || range > camera.max_range) return PixelClass::out_of_range;",
     "if (range < camera.min_range || range >= camera.max_range) return PixelClass::out_of_range;"),
    ("pixel range: min_range ignored", "engine/view_counting.cpp",
     "if (range < camera.min_range || range > camera.max_range) return PixelClass::out_of_range;",
     "if (range > camera.max_range) return PixelClass::out_of_range;"),
    ("pixel range: min_range exclusive", "engine/view_counting.cpp",
     "if (range < camera.min_range || range > camera.max_range) return PixelClass::out_of_range;",
     "if (range <= camera.min_range || range > camera.max_range) return PixelClass::out_of_range;"),
    ("pixel class: unknown counted as occupied", "engine/view_counting.cpp",
     "case Label::unknown: return PixelClass::unknown;", "case Label::unknown: return PixelClass::occupied;"),
    ("landmark pixels of a second tally dropped when merged", "engine/view_counting.cpp",
     "  landmark_ids_.insert(landmark_ids_.end(), other.landmark_ids_.begin(), other.landmark_ids_.end());\n", ""),
    ("a landmark seen by exactly landmark_min_px pixels not counted", "engine/view_counting.cpp",
     "if (j - i >= options.landmark_min_px) ++counts.distinct_landmarks;",
     "if (j - i > options.landmark_min_px) ++counts.distinct_landmarks;"),
    ("GPU histograms: a landmark seen by exactly landmark_min_px pixels not counted", "engine/view_counting.cpp",
     "return entry.second >= options.landmark_min_px;", "return entry.second > options.landmark_min_px;"),
    ("compute shader: max_range exclusive", "shaders/compute_raycast.glsl",
     "if (range < limits.z || range > limits.w) return 4u;", "if (range < limits.z || range >= limits.w) return 4u;"),
    ("raster shader: max_range exclusive", "shaders/raster_labels.frag.glsl",
     "range <= range_limits.y", "range < range_limits.y"),
    ("compute shader: min_range exclusive", "shaders/compute_raycast.glsl",
     "if (range < limits.z || range > limits.w) return 4u;", "if (range <= limits.z || range > limits.w) return 4u;"),
    ("raster shader: min_range exclusive", "shaders/raster_labels.frag.glsl",
     "range >= range_limits.x", "range > range_limits.x"),
    ("pose numbers: infinity accepted", "engine/pose_io.cpp",
     "if (!std::isfinite(value)) throw", "if (std::isnan(value)) throw"),
    ("pose numbers: trailing characters accepted", "engine/pose_io.cpp",
     "if (number.empty() || error != std::errc() || end != digits.data() + digits.size())",
     "if (number.empty() || error != std::errc())"),
    ("quaternion norm tolerance widened tenfold", "engine/pose_io.cpp",
     "if (std::abs(norm - 1.0) > kUnitQuaternionTolerance)", "if (std::abs(norm - 1.0) > 10 * kUnitQuaternionTolerance)"),
    ("pose inside unknown counted as free", "engine/view_counting.cpp",
     "case Label::unknown: return PoseStatus::inside_unknown;", "case Label::unknown: return PoseStatus::ok;"),
    ("world: a uniform brick keeps its dense cells", "engine/world.cpp",
     "      brick.dense.reset();\n      brick.uniform = cell;", "      brick.uniform = cell;"),
    ("memory budget: a dense brick not counted", "engine/world.cpp",
     "    account_blocks(sizeof(*brick.dense));\n", ""),
    ("world: a partial brick's runs start at an even x", "engine/world.cpp",
     "offset_in_brick({from.x(), y, z}), run, cell)", "offset_in_brick({from.x() & ~1, y, z}), run, cell)"),
    ("pose CSV: a pose's columns read in header order, not by name", "engine/pose_io.cpp",
     "cells[field_columns[k]]", "cells[k]"),
]

# The fast suites (ctest names): readers, world model, counting core on every backend, the command's error paths.
FAST = (r"^(PoseIo|TumTrajectory|Camera|CameraIo|SceneTest|World|YamlFields|InputErrorMessage|MemoryBudget|"
        r"OctomapIoBadInput|Formats/OctomapIoFormat|OctomapIoReference|Backends/Conformance|Backends/VolumetricOracle|"
        r"Cli)\.")
# Slow cases left out of every run (minutes under the reference backend); the ones above catch what they would.
SLOW = r"StereoMade|LargeMostlyUniform|MillionsOfVoxels|Calibrate|Search|Model|Explore|Map"


def run(command, cwd, **kwargs):
    return subprocess.run(command, cwd=cwd, text=True, capture_output=True, **kwargs)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", default=None)
    parser.add_argument("--only", nargs="*", help="mutations whose name contains one of these")
    parser.add_argument("--list", action="store_true")
    args = parser.parse_args()
    chosen = [m for m in MUTATIONS if not args.only or any(o in m[0] for o in args.only)]
    if args.list:
        for name, path, _, _ in chosen:
            print(f"{path}: {name}")
        return 0
    top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    args.work = args.work or os.path.join(top, "build-mutation")  # git-ignored, like every build*/
    # The build sits inside the copy as build/ does in a checkout, so that ccache (paths taken relative to
    # CCACHE_BASEDIR) finds the objects of an earlier build of either and the first build here is short.
    source = os.path.join(args.work, "src")
    build = os.path.join(source, "build")
    # The copy: the tracked and the new files of the working tree, as they are now (mutations never touch it).
    files = run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], top, check=True).stdout.split()
    for relative in files:
        target = os.path.join(source, relative)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        if not os.path.exists(target) or open(os.path.join(top, relative), "rb").read() != open(target, "rb").read():
            shutil.copy2(os.path.join(top, relative), target)
    for name, path, original, _ in chosen:
        count = open(os.path.join(source, path)).read().count(original)
        if count != 1:
            print(f"mutation '{name}': its text occurs {count} times in {path} (want 1); fix the list", file=sys.stderr)
            return 2
    launcher = ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"] if shutil.which("ccache") else []
    os.environ.setdefault("CCACHE_BASEDIR", os.path.commonpath([top, os.path.abspath(args.work)]))
    run(["cmake", "-S", source, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DVANTAGE_BUILD_BENCH=OFF"] + launcher,
        top, check=True)
    jobs = str(os.cpu_count() or 2)

    def build_and_test():
        made = run(["cmake", "--build", build, "-j", jobs], top)
        if made.returncode != 0:
            return "does not compile", made.stdout[-2000:] + made.stderr[-2000:]
        tests = run(["ctest", "--test-dir", build, "-R", FAST, "-E", SLOW, "-j", jobs, "--stop-on-failure",
                     "--timeout", "300"], top, env=dict(os.environ, VANTAGE_TESTS_REQUIRE_GL="1"))
        failed = re.findall(r"\d+ - (\S+) \((?:Failed|Timeout|SEGFAULT|Subprocess aborted)", tests.stdout)
        return ("killed by " + failed[0]) if failed else ("SURVIVED" if tests.returncode == 0 else "killed"), tests.stdout

    print("== baseline (no mutation)", flush=True)
    verdict, log = build_and_test()
    if verdict != "SURVIVED":
        print(f"the unmutated copy does not pass the fast suites ({verdict}):\n{log[-3000:]}", file=sys.stderr)
        return 2
    survivors = 0
    for name, path, original, mutated in chosen:
        file = os.path.join(source, path)
        text = open(file).read()
        started = time.time()
        try:
            open(file, "w").write(text.replace(original, mutated, 1))
            verdict, _ = build_and_test()
        finally:
            open(file, "w").write(text)
        survivors += verdict == "SURVIVED"
        print(f"{verdict:<70} {time.time() - started:5.0f} s  {path}: {name}", flush=True)
    print(f"== {len(chosen) - survivors} of {len(chosen)} mutations killed, {survivors} survived")
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())
