#!/usr/bin/env python3
"""Tables (bench/RESULTS.md) and plots (bench/plots/*.png) from the JSON that bench/run_all.sh writes.

Usage: bench/plot_results.py OUT_DIR BENCH_DIR
Reads OUT_DIR/vantage_<world>.json, OUT_DIR/peers_<world>.json and OUT_DIR/micro.json (each optional).
       bench/plot_results.py --sections-only BENCH_DIR
Regenerates only the sections made from bench/results/ and keeps the benchmark tables above them.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: no display on the build machines
import matplotlib.pyplot as plt  # noqa: E402

WORLDS = ["search_room", "building", "generated"]


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def measured(cells):
    return [c for c in cells if "skipped" not in c]


def size_of(c):
    return f"{c['width']}x{c['height']}"


def fmt(x, digits=1):
    if x is None:
        return "–"
    if x >= 100:
        return f"{x:,.0f}"
    return f"{x:.{digits}f}"


def result_sections(bench_dir):
    """The sections after the engine's own benchmarks: those other scripts make from their raw outputs under
    bench/results/, and the notes."""
    md = []
    # Sections other scripts generate from their own raw outputs under bench/results/ (each says which script made
    # it).
    results = os.path.join(bench_dir, "results")
    sections = [("## MPI scaling (`bench/mpi_scaling.sh`)", os.path.join(results, "mpi_scaling", "table.md"), "mpi_scaling/", ""),
                ("## Maps from stereo (`bench/stereo_map.sh`)", os.path.join(results, "stereo_map", "table.md"),
                 "stereo_map/", ""),
                ("## Volumetric counts before and after exact visibility (`bench/volumetric_bench.sh`)",
                 os.path.join(results, "volumetric", "table.md"), "volumetric/", ""),
                ("## Where the pixel path's time goes (`bench/pixel_profile.sh`)",
                 os.path.join(results, "pixel_profile", "table.md"), "pixel_profile/", ""),
                ("## Exploration with localisation prediction, paper 003's Table 1 (`bench/explore_sweep.sh`)",
                 os.path.join(results, "explore", "table.md"), "explore/",
                 "![coverage and step error against w_loc and H_loc](results/explore/table1.png)"),
                ("## Exploration in the held-out room vo_room_north (`bench/explore_sweep.sh` with SCENE=...)",
                 os.path.join(results, "explore_north", "table.md"), "explore_north/",
                 "![coverage and step error against w_loc](results/explore_north/table1.png)"),
                ("## Exploration with the stereo range and no turn-back sequences (`bench/explore_sweep.sh` with "
                 "PARAMETERS=assets/exploration/stereo_range.yaml)",
                 os.path.join(results, "explore_stereo_range", "table.md"), "explore_stereo_range/",
                 "![coverage and step error against w_loc and H_loc](results/explore_stereo_range/table1.png)"),
                ("## Planner runs: object search, λ_MC sweep (`bench/planner_sweep.sh`)",
                 os.path.join(results, "planner_sweep", "search.md"), "planner_sweep/",
                 "![walked distance per λ_MC](results/planner_sweep/search_distance.png)"),
                ("## Planner runs: object modelling by strategy (`bench/planner_sweep.sh`)",
                 os.path.join(results, "planner_sweep", "model.md"), "planner_sweep/",
                 "![views per strategy](results/planner_sweep/model_views.png)"),
                ("## Object search beyond its own room (`bench/search_generalisation.sh`, issue 12)",
                 os.path.join(results, "search_generalisation", "table.md"), "search_generalisation/",
                 "![views to a find against floor area](results/search_generalisation/views_vs_area.png)"),
                ("## Object search: paper 000's λ_MC table in both units (`bench/search_lambda_mc.sh`, issue 12)",
                 os.path.join(results, "search_lambda_mc", "table.md"), "search_lambda_mc/", ""),
                ("## Object modelling judged against the truth (`bench/model_generalisation.sh`, issue 12)",
                 os.path.join(results, "model_generalisation", "table.md"), "model_generalisation/",
                 "![observable true surface observed after each view](results/model_generalisation/coverage_per_view.png)"),
                ("## Active classification, paper 004 (`bench/classify_bench.sh`, issue 14)",
                 os.path.join(results, "classify", "table.md"), "classify/", ""),
                ("## Fuzzing (`bench/fuzz.sh`, issue 19)", os.path.join(results, "fuzz", "table.md"), "fuzz/", "")]
    for title, path, images, plot in sections:
        if not os.path.exists(path):
            continue
        with open(path) as f:
            text = f.read().strip()
        # Image links are relative to the section's own folder; a section's own title line gives way to ours.
        text = text.replace("](", "](results/" + images) if images else text
        if text.startswith("# "):
            text = text[2:]
        text = text.replace("\n## ", "\n#### ")  # the section's own subsections sit below our heading
        if plot:
            text += "\n\n" + plot
        md += [title, "", text, ""]

    notes = os.path.join(bench_dir, "NOTES.md")
    if os.path.exists(notes):
        with open(notes) as f:
            md += ["## Notes: where each backend wins and why", "", f.read().strip(), ""]
    return md


def main(out_dir, bench_dir):
    plots = os.path.join(bench_dir, "plots")
    os.makedirs(plots, exist_ok=True)
    runs = {w: load(os.path.join(out_dir, f"vantage_{w}.json")) for w in WORLDS}
    peers = {w: load(os.path.join(out_dir, f"peers_{w}.json")) for w in WORLDS}
    micro = load(os.path.join(out_dir, "micro.json"))
    runs = {w: r for w, r in runs.items() if r}
    peers = {w: p for w, p in peers.items() if p}
    if not runs:
        sys.exit(f"plot_results: no vantage_*.json in {out_dir}")
    any_run = next(iter(runs.values()))
    machine = any_run["machine"]
    cores = machine["hardware_threads"]
    md = ["# Vantage benchmarks", "",
          "Generated by `bench/run_all.sh` (tables and plots by `bench/plot_results.py`); do not edit by hand.", "",
          f"- CPU: {machine['cpu']}, {cores} hardware threads",
          f"- GL renderer: {machine.get('gl_renderer', 'none')}",
          f"- Medians of {any_run['repeats']} runs per cell; the machine is shared, so compare ratios within a run.",
          ""]

    # ---- peers: the headline ----
    if peers:
        md += ["## Vantage against the tools in use today", "",
               "Same world, same seeded poses, same camera, in one run, each tool measured the same way: one untimed "
               "warm-up pass over the cell's poses (Open3D builds its BVH inside its first CastRays), then "
               f"at least {next(iter(peers.values())).get('repeats', 1)} timed passes (more while under 0.2 s), the median pass, with the cell's threads for "
               "every tool. Vantage is timed one pose per call (as the peers are called) and as one batch. `x castRay` = "
               "Vantage views/s ÷ OctoMap per-pixel `castRay` views/s (batched; per call in brackets). Agreement: share of "
               "views whose counts (unknown, occupied+landmark, background) are identical / share of pixels not in dispute.",
               "",
               "| world | threads | size | poses | Vantage (" + next(iter(peers.values()))["vantage"]["backend"] +
               ") v/s batched | per call | castRay v/s | Open3D v/s | x castRay | x Open3D | castRay agree (views / px) | "
               "Open3D agree (views / px) |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for w, p in peers.items():
            for c in p["cells"]:
                per_call = c.get("vantage_per_call_views_per_s")
                md.append(f"| {w} | {c['threads']} | {size_of(c)} | {c['poses']} | {fmt(c['vantage_views_per_s'])} | "
                          f"{fmt(per_call) if per_call else 'n/a'} | "
                          f"{fmt(c['castray_views_per_s'], 2)} | {fmt(c['open3d_views_per_s'])} | "
                          f"{c['speedup_vs_castray']:.0f}x"
                          f"{' (%.0fx)' % c['speedup_per_call_vs_castray'] if c.get('speedup_per_call_vs_castray') else ''} | "
                          f"{'%.1fx' % c['speedup_vs_open3d'] if c.get('speedup_vs_open3d') else 'n/a (wrong answers)'} | "
                          f"{100 * c['castray_identical_views']:.0f}% / {100 * c['castray_pixel_agreement']:.3f}% | "
                          f"{100 * c['open3d_identical_views']:.0f}% / {100 * c['open3d_pixel_agreement']:.3f}% |")
        md += ["", "| world | OctoMap leaves | OctoMap build s | OctoMap +MiB | Open3D triangles | Open3D build s | "
               "Open3D +MiB | Vantage build s |", "|---|---|---|---|---|---|---|---|"]
        for w, p in peers.items():
            md.append(f"| {w} | {p['octomap']['leaves']:,} | {p['octomap']['build_s']:.2f} | "
                      f"{p['octomap']['peak_rss_growth_mib']:.0f} | {p['open3d']['triangles']:,} | "
                      f"{p['open3d']['build_s']:.2f} | {p['open3d']['peak_rss_growth_mib']:.0f} | "
                      f"{p['vantage']['build_s']:.2f} |")
        for w, p in peers.items():
            if p["open3d"].get("problem"):
                md.append(f"\nOpen3D on {w}: **left out of the comparison** — {p['open3d']['problem']}. Its views/s "
                          "are still listed (the cost is real) but its answers are wrong, so no ratio is claimed.")
                break
        md.append("")
        # Bar plot: views/s of the three at each size, threads = all.
        fig, axes = plt.subplots(1, len(peers), figsize=(5 * len(peers), 4), squeeze=False)
        for ax, (w, p) in zip(axes[0], peers.items()):
            cells = [c for c in p["cells"] if c["threads"] == cores]
            xs = range(len(cells))
            width = 0.27
            for k, (key, name) in enumerate([("vantage_views_per_s", "Vantage " + p["vantage"]["backend"]),
                                             ("castray_views_per_s", "OctoMap castRay"),
                                             ("open3d_views_per_s", "Open3D RaycastingScene" +
                                              (" (wrong answers)" if p["open3d"].get("problem") else ""))]):
                ax.bar([x + (k - 1) * width for x in xs], [c[key] for c in cells], width, label=name)
            ax.set_xticks(list(xs), [size_of(c) for c in cells])
            ax.set_yscale("log")
            ax.set_title(f"{w}, {cores} threads")
            ax.set_ylabel("views/s")
        axes[0][0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(plots, "peers_views_per_s.png"), dpi=110)
        plt.close(fig)

    # ---- vantage bench tables ----
    md += ["## `vantage bench`: views/s per backend, image size, batch size, threads", ""]
    for w, r in runs.items():
        wd = r["world"]
        md += [f"### {w}: {wd['dims'][0]}×{wd['dims'][1]}×{wd['dims'][2]} = {wd['voxels'] / 1e6:.1f} M voxels at "
               f"{wd['resolution']} m ({wd['memory_mib']:.1f} MiB as bricks, loaded in {wd['load_s']:.2f} s)", ""]
        md += ["| backend | threads | size | batch | views/s | Mrays/s | latency p50 ms | p95 ms | peak RSS MiB |",
               "|---|---|---|---|---|---|---|---|---|"]
        for c in r["cells"]:
            if "skipped" in c:
                md.append(f"| {c['backend']} | {c['threads']} | {size_of(c) if 'width' in c else '–'} | "
                          f"{c.get('batch', '–')} | skipped: {c['skipped']} | | | | |")
                continue
            md.append(f"| {c['backend']} | {c['threads']} | {size_of(c)} | {c['batch']} | "
                      f"{fmt(c['views_per_s_median'])} | {fmt(c['mrays_per_s'])} | {c['latency_ms_p50']:.3f} | "
                      f"{c['latency_ms_p95']:.3f} | {c['peak_rss_mib']:.0f} |")
        md.append("")

    # Views/s by backend and image size (batch 256, all threads), one panel per world.
    fig, axes = plt.subplots(1, len(runs), figsize=(5 * len(runs), 4), squeeze=False)
    for ax, (w, r) in zip(axes[0], runs.items()):
        cells = [c for c in measured(r["cells"]) if c["threads"] == cores and c["batch"] == 256]
        # Skipped cells (a backend that cannot run here, a call over --max-call-s) are drawn as marks, not left out.
        skipped = [c for c in r["cells"] if "skipped" in c and c["threads"] == cores and c.get("batch", 256) == 256]
        backends = sorted({c["backend"] for c in cells} | {c["backend"] for c in skipped})
        sizes = []
        for c in cells + [c for c in skipped if "width" in c]:
            if size_of(c) not in sizes:
                sizes.append(size_of(c))
        width = 0.8 / max(1, len(backends))
        floor = min([c["views_per_s_median"] for c in cells] or [1.0]) / 3
        marked = False
        for k, b in enumerate(backends):
            by_size = {size_of(c): c["views_per_s_median"] for c in cells if c["backend"] == b}
            xs = [i + (k - (len(backends) - 1) / 2) * width for i in range(len(sizes))]
            bars = ax.bar(xs, [by_size.get(s, 0) for s in sizes], width, label=b)
            for x, s in zip(xs, sizes):
                if s in by_size:
                    continue
                why = next((c for c in skipped if c["backend"] == b and ("width" not in c or size_of(c) == s)), None)
                if why is None:
                    continue
                ax.bar([x], [floor], width, bottom=floor / 10, color="none", edgecolor=bars.patches[0].get_facecolor(),
                       hatch="///", label="skipped (see RESULTS.md)" if not marked else None)
                ax.text(x, floor * 1.2, "skipped", rotation=90, ha="center", va="bottom", fontsize=7)
                marked = True
        ax.set_xticks(range(len(sizes)), sizes)
        ax.set_yscale("log")
        ax.set_ylabel("views/s (batch 256)")
        ax.set_title(f"{w}, {cores} threads")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "views_per_s_by_backend_size.png"), dpi=110)
    plt.close(fig)

    # Time of one evaluate() call against the number of poses in it (log–log).
    fig, axes = plt.subplots(1, len(runs), figsize=(5 * len(runs), 4), squeeze=False)
    for ax, (w, r) in zip(axes[0], runs.items()):
        for b in sorted({c["backend"] for c in measured(r["cells"])}):
            for s in sorted({size_of(c) for c in measured(r["cells"])}, key=lambda t: int(t.split("x")[0])):
                pts = sorted((c["batch"], c["latency_ms_p50"] / 1e3) for c in measured(r["cells"])
                             if c["backend"] == b and size_of(c) == s and c["threads"] == cores)
                if len(pts) > 1:
                    ax.plot(*zip(*pts), marker="o", label=f"{b} {s}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("poses per call")
        ax.set_ylabel("seconds per call (median)")
        ax.set_title(f"{w}, {cores} threads")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "time_vs_poses.png"), dpi=110)
    plt.close(fig)

    # Seconds per view against world size (log–log), 160×120, all threads; peers beside Vantage's backends.
    fig, ax = plt.subplots(figsize=(6, 4.5))
    series = {}
    for w, r in runs.items():
        for c in measured(r["cells"]):
            if c["threads"] == cores and c["batch"] == 256 and size_of(c) == "160x120":
                series.setdefault(c["backend"], []).append((r["world"]["voxels"], 1 / c["views_per_s_median"]))
    for w, p in peers.items():
        for c in p["cells"]:
            if c["threads"] == cores and size_of(c) == "160x120":
                series.setdefault("OctoMap castRay", []).append((p["world"]["voxels"], 1 / c["castray_views_per_s"]))
                if not p["open3d"].get("problem"):
                    series.setdefault("Open3D", []).append((p["world"]["voxels"], 1 / c["open3d_views_per_s"]))
    for name, pts in series.items():
        ax.plot(*zip(*sorted(pts)), marker="o", label=name)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("world voxels")
    ax.set_ylabel("seconds per 160×120 view")
    ax.set_title(f"cost against world size ({cores} threads)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(plots, "time_vs_world_size.png"), dpi=110)
    plt.close(fig)

    md += ["## Plots", "",
           "![views/s by backend and size](plots/views_per_s_by_backend_size.png)", "",
           "![time against poses per call](plots/time_vs_poses.png)", "",
           "![time against world size](plots/time_vs_world_size.png)", ""]
    if peers:
        md += ["![Vantage, castRay, Open3D](plots/peers_views_per_s.png)", ""]

    if micro:
        md += ["## Micro-benchmarks (Google Benchmark, search room unless named)", "",
               "| benchmark | real time | unit | views/s |", "|---|---|---|---|"]
        for b in micro["benchmarks"]:
            vps = b.get("views/s")
            md.append(f"| {b['name']} | {b['real_time']:.3f} | {b['time_unit']} | {fmt(vps) if vps else ''} |")
        md.append("")

    md += result_sections(bench_dir)
    with open(os.path.join(bench_dir, "RESULTS.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"plot_results: wrote {os.path.join(bench_dir, 'RESULTS.md')} and {plots}/*.png")


def sections_only(bench_dir):
    """Regenerates the sections from bench/results/ (after a planner sweep, say) and keeps the engine's benchmark
    tables above them as the last bench/run_all.sh wrote them, whose raw JSON lives in its output folder only."""
    path = os.path.join(bench_dir, "RESULTS.md")
    text = open(path).read()
    first = text.find("\n## MPI scaling")
    if first < 0:
        sys.exit(f"plot_results: {path} has no '## MPI scaling' section to regenerate from")
    with open(path, "w") as f:
        f.write(text[:first + 1] + "\n".join(result_sections(bench_dir)) + "\n")
    print(f"plot_results: regenerated the bench/results sections of {path}")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--sections-only":
        sections_only(sys.argv[2])
    elif len(sys.argv) == 3:
        main(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
