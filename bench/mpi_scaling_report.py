#!/usr/bin/env python3
"""The MPI scaling table and plot from bench/mpi_scaling.sh's raw.csv (medians over the repeats).

Usage: bench/mpi_scaling_report.py RESULTS_DIR   (reads RAW RESULTS_DIR/raw.csv, writes table.md and scaling.png)

The model of N machines: each machine scores at the rate measured here for its ranks; rank 0 hands out poses and
gathers counts, so the job is bound by min(N x machine rate, link bandwidth / bytes per pose). The bandwidths are
assumptions (1 and 10 Gbit/s Ethernet), the bytes per pose measured.
"""
import csv
import os
import statistics
import sys


def main(results):
    rows = list(csv.DictReader(open(os.path.join(results, "raw.csv"))))
    by = {}
    for r in rows:
        by.setdefault(r["configuration"], []).append(r)
    order = [c for c in ("single", "mpi1", "mpi2", "mpi4") if c in by]
    single = statistics.median(float(r["wall_s"]) for r in by["single"])
    poses = int(rows[0]["poses"])
    lines = [f"Generated 40 x 30 x 3 m storey at 5 cm, {poses} seeded poses, 160 x 120 camera, full scoring (pixels and "
             f"volumetric counts), embree, one thread per process; {rows[0]['cpu']}, {rows[0]['cores']} cores. Whole-process "
             f"wall time (world loading included), median of {len(by['single'])} runs; made by bench/mpi_scaling_report.py "
             "from raw.csv.", "",
             "| configuration | processes | wall s (median) | views/s | x single process | bytes per pose |",
             "|---|---|---|---|---|---|"]
    rates = {}
    bytes_per_pose = 0.0
    for c in order:
        wall = statistics.median(float(r["wall_s"]) for r in by[c])
        rates[c] = poses / wall
        b = statistics.median(float(r["bytes_per_pose"] or 0) for r in by[c])
        if c != "single":
            bytes_per_pose = max(bytes_per_pose, b)
        label = "one process, no MPI" if c == "single" else f"mpirun -np {c[3:]} --mpi"
        lines.append(f"| {label} | {by[c][0]['ranks']} | {wall:.2f} | {rates[c]:.0f} | {single / wall:.2f}x | {b:.1f} |")
    machine = max(rates.values())
    lines += ["", f"Model of N machines like this one ({machine:.0f} views/s each, the best row above), "
              f"{bytes_per_pose:.1f} bytes per pose through rank 0:", "",
              "| machines | compute bound views/s | 1 Gbit/s bound | 10 Gbit/s bound |", "|---|---|---|---|"]
    for n in (1, 4, 16, 64, 256):
        lines.append(f"| {n} | {n * machine:,.0f} | {125e6 / bytes_per_pose:,.0f} | {1.25e9 / bytes_per_pose:,.0f} |")
    lines += ["", "![views/s against ranks](scaling.png)", ""]
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("mpi_scaling_report: matplotlib missing, no plot", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    xs = [int(by[c][0]["ranks"]) for c in order if c != "single"]
    ys = [rates[c] for c in order if c != "single"]
    ax.plot(xs, ys, "o-", label="vantage score --mpi (measured)")
    ax.axhline(rates["single"], color="grey", linestyle="--", label="one process, no MPI")
    ax.plot(xs, [rates["single"] * min(x, int(rows[0]["cores"])) for x in xs], ":", color="green",
            label=f"ideal on {rows[0]['cores']} cores")
    ax.set_xlabel("MPI ranks (one thread each, oversubscribed beyond the cores)")
    ax.set_ylabel("views/s (whole process, median)")
    ax.set_xticks(xs)
    ax.set_title("vantage score --mpi on one machine")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(results, "scaling.png"), dpi=100)
    print(f"mpi_scaling_report: wrote {results}/table.md and scaling.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
