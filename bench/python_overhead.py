#!/usr/bin/env python3
"""What scoring from Python costs beyond the C++ API (issue 16: at most 5 %), in one process and one run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--poses 10000] [--repeats 7] [--backend embree]

Samples N poses in the free space of the built-in search room (seeded), then alternates: the C++ API's evaluate
on the poses already converted (Evaluator._time_cpp_evaluate, median of 1 call per round), and the Python call
evaluator.evaluate(camera, poses_array) (numpy in, a dict of numpy arrays out), for --repeats rounds each;
prints both medians and their ratio. Same evaluator, same camera, same poses, same threads, warmed up by one call
of each first.
"""
import argparse
import os
import statistics
import time

import numpy as np

import vantage

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def free_poses(world, count, seed):
    """count poses at free voxels of the world, random yaw, level; x, y, z, qw, qx, qy, qz."""
    rng = np.random.default_rng(seed)
    nx, ny, nz = world.dims
    poses = []
    while len(poses) < count:
        x, y, z = rng.integers(0, nx), rng.integers(0, ny), rng.integers(1, nz)
        if world.label(int(x), int(y), int(z)) != vantage.FREE:
            continue
        position = np.array(world.origin) + world.resolution * (np.array([x, y, z]) + 0.5)
        yaw = rng.uniform(-np.pi, np.pi)
        # Camera z along (cos yaw, sin yaw, 0), camera y down: rotation about world z after the base turn.
        base = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)
        turn = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        m = np.eye(4)
        m[:3, :3] = turn @ base
        m[:3, 3] = position
        poses.append(m)
    return np.array(poses)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--poses", type=int, default=10000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--backend", default="embree")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    world = vantage.load_world(os.path.join(SOURCE, "assets", "scenes", "search_room.yaml"))
    camera = vantage.load_camera(os.path.join(SOURCE, "assets", "cameras", "default.yaml"))
    evaluator = vantage.make_evaluator(args.backend, world)
    poses = free_poses(world, args.poses, args.seed)
    evaluator.evaluate(camera, poses)
    evaluator._time_cpp_evaluate(camera, poses, 1)
    cpp, python = [], []
    for _ in range(args.repeats):
        cpp.append(evaluator._time_cpp_evaluate(camera, poses, 1))
        start = time.perf_counter()
        evaluator.evaluate(camera, poses)
        python.append(time.perf_counter() - start)
    c, p = statistics.median(cpp), statistics.median(python)
    print(f"{args.poses} poses, {args.backend}, {args.repeats} rounds: C++ API median {c:.4f} s, Python median "
          f"{p:.4f} s, Python / C++ = {p / c:.4f} ({100 * (p / c - 1):+.2f} %)")


if __name__ == "__main__":
    main()
