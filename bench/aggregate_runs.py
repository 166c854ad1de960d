#!/usr/bin/env python3
"""Per-configuration statistics over planner runs: reads the run.json ("vantage-run/1") that each planner run
(`vantage search`, `vantage model`, ...) writes beside its CSV, groups the runs into configurations and writes a
Markdown table, optionally a CSV (one row per configuration and metric) and a PNG plot.

Usage: bench/aggregate_runs.py DIR_OR_FILE... [--group-by P1,P2] [--metrics M1,M2] [--success FIELD]
       [--table OUT.md] [--csv OUT.csv] [--plot OUT.png] [--plot-metric M]

Field names are parameter names as in "parameters" (lambda_mc, objective.lambda_z) or dotted paths into the run
(backend.name, outcome.views); `views.X` is, per run, the median of X over its per-view records.
Exit status 2: a file that is not valid JSON or not vantage-run/1 (one line on stderr naming it).
"""
import argparse
import csv
import json
import math
import pathlib
import statistics
import sys
import textwrap

FORMAT = "vantage-run/1"
MISSING = object()  # absent field (distinct from JSON null)


def fail(message, status=2):
    print(f"aggregate_runs: {message}".replace("\n", " "), file=sys.stderr)
    sys.exit(status)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            run = json.load(f)
    except (OSError, ValueError) as e:  # ValueError covers JSONDecodeError and UnicodeDecodeError
        fail(f"{path}: not valid JSON ({e})")
    if not isinstance(run, dict) or run.get("format") != FORMAT:
        found = json.dumps(run.get("format")) if isinstance(run, dict) else type(run).__name__
        fail(f"{path}: not a {FORMAT} file (format: {found})")
    for key, kind in (("parameters", dict), ("outcome", dict), ("views", list)):
        if not isinstance(run.setdefault(key, kind()), kind):
            fail(f"{path}: not a {FORMAT} file ({key} is not a JSON {'object' if kind is dict else 'array'})")
    if not all(isinstance(v, dict) for v in run["views"]):
        fail(f"{path}: not a {FORMAT} file (views holds a non-object)")
    return run


def find_runs(args):
    paths = []
    for arg in args:
        p = pathlib.Path(arg)
        if p.is_dir():
            paths += sorted(p.rglob("run.json"))
        elif p.is_file():
            paths.append(p)
        else:
            fail(f"{arg}: no such file or directory")
    paths = sorted(set(paths))  # sorted: the same runs give the same output, whatever the argument order
    if not paths:
        fail(f"no run.json under {' '.join(args)}")
    return [load(p) for p in paths]


def lookup(obj, path):
    """Value at a dotted path; a key may itself contain dots (parameters are flat: "objective.lambda_z")."""
    if not isinstance(obj, dict):
        return MISSING
    if path in obj:
        return obj[path]
    for i, ch in enumerate(path):
        if ch == "." and isinstance(obj.get(path[:i]), dict):
            found = lookup(obj[path[:i]], path[i + 1:])
            if found is not MISSING:
                return found
    return MISSING


def field(run, name):
    """A path into the run (command, backend.name, outcome.views), else a parameter name (lambda_mc)."""
    value = lookup(run, name)
    return value if value is not MISSING else lookup(run["parameters"], name)


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def metric_value(run, name):
    if name.startswith("views."):
        # Per-view fields (timings) become one number per run, so that each run weighs the same.
        xs = [v[name[6:]] for v in run["views"] if is_number(v.get(name[6:]))]
        return statistics.median(xs) if xs else MISSING
    value = field(run, name)
    return value if is_number(value) else MISSING


def default_metrics(runs):
    names = {}  # a dict keeps the first-seen order (files are sorted, so this is deterministic)
    for r in runs:
        for k, v in r["outcome"].items():
            if is_number(v):
                names.setdefault("outcome." + k)
    for r in runs:
        for view in r["views"]:
            for k, v in view.items():
                if k.endswith("_s") and is_number(v):
                    names.setdefault("views." + k)
    return list(names)


def freeze(v):
    """Hashable form of a JSON value, for grouping (lists are allowed as parameter values)."""
    if isinstance(v, list):
        return tuple(freeze(x) for x in v)
    if isinstance(v, dict):
        return tuple(sorted((k, freeze(x)) for k, x in v.items()))
    return v


def default_grouping(runs):
    keys = ["command", "planner", "backend.name"]
    names = {}
    for r in runs:
        for k in r["parameters"]:
            names.setdefault(k)
    for k in names:
        if k != "seed" and len({freeze(r["parameters"].get(k, MISSING)) for r in runs}) > 1:
            # A parameter that shares its name with a path into the run needs the explicit prefix.
            keys.append(f"parameters.{k}" if any(lookup(r, k) is not MISSING for r in runs) else k)
    return keys


def fmt_value(v):
    if v is MISSING:
        return "—"
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return v if isinstance(v, str) else repr(v)


def sort_key(v):
    # Numbers sort numerically (2 before 10), then strings, then absent values.
    if v is MISSING:
        return (2, "")
    if isinstance(v, (int, float)):
        return (0, float(v))
    return (1, fmt_value(v))


def fmt_num(v):
    if v is None:
        return "—"
    if float(v).is_integer() and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.1f}" if abs(v) >= 1000 else f"{v:.4g}"


def seeds_text(seeds):
    """Distinct seeds, consecutive integers as ranges: 1-5,7."""
    ints = sorted({s for s in seeds if isinstance(s, int) and not isinstance(s, bool)})
    parts, i = [], 0
    while i < len(ints):
        j = i
        while j + 1 < len(ints) and ints[j + 1] == ints[j] + 1:
            j += 1
        parts.append(str(ints[i]) if i == j else f"{ints[i]}-{ints[j]}")
        i = j + 1
    others = sorted({fmt_value(s) for s in seeds if s is not MISSING and not (isinstance(s, int) and s in ints)})
    return ",".join(parts + others) or "—"


def summarize(xs):
    if not xs:
        return None
    xs = sorted(xs)
    # statistics.quantiles needs two points; one run has Q1 = Q3 = its value.
    q1, q3 = statistics.quantiles(xs, n=4, method="inclusive")[0::2] if len(xs) > 1 else (xs[0], xs[0])
    return {"median": statistics.median(xs), "q1": q1, "q3": q3, "iqr": q3 - q1, "min": xs[0], "max": xs[-1]}


def aggregate(runs, keys, metrics, success):
    groups = {}
    for r in runs:
        groups.setdefault(tuple(freeze(field(r, k)) for k in keys), []).append(r)
    configs = []
    for key in sorted(groups, key=lambda vals: [sort_key(v) for v in vals]):
        rs = groups[key]
        flags = [v for v in (field(r, success) for r in rs) if isinstance(v, (bool, int, float))]
        values = {}
        for m in metrics:
            xs = [x for x in (metric_value(r, m) for r in rs) if x is not MISSING]
            values[m] = (xs, summarize(xs))
        configs.append({"values": [field(rs[0], k) for k in keys], "frozen": key, "runs": len(rs),
                        "seeds": seeds_text([r.get("seed", MISSING) for r in rs]),
                        "success": (sum(bool(v) for v in flags), len(flags)) if flags else None,
                        "metrics": values})
    return configs


def markdown(runs, keys, configs, metrics, success):
    # Columns only for the grouping values that tell configurations apart; the rest is said once above.
    varying = [i for i in range(len(keys)) if len({c["frozen"][i] for c in configs}) > 1] or list(range(len(keys)))
    common = [f"{keys[i]} = {fmt_value(configs[0]['values'][i])}" for i in range(len(keys)) if i not in varying]
    out = [f"# {len(runs)} runs, {len(configs)} configurations", ""]
    if common:
        out += ["Common to all: " + ", ".join(common) + ".", ""]
    out += ["n: runs that have the metric. Q1, Q3: statistics.quantiles(method='inclusive'); IQR = Q3 − Q1. "
            "`views.X`: per run, the median of X over its views.", ""]
    has_success = any(c["success"] for c in configs)
    head = [keys[i] for i in varying] + ["runs", "seeds"] + ([f"success ({success})"] if has_success else [])
    out += [row(head), row(["---"] * len(head))]
    for c in configs:
        cells = [fmt_value(c["values"][i]) for i in varying] + [str(c["runs"]), c["seeds"]]
        if has_success:
            k, n = c["success"] or (0, 0)
            cells.append(f"{k}/{n} ({100 * k / n:.0f} %)" if n else "—")
        out.append(row(cells))
    for m in metrics:
        head = [keys[i] for i in varying] + ["n", "median", "Q1", "Q3", "IQR", "min", "max"]
        out += ["", f"## {m}", "", row(head), row(["---"] * len(head))]
        for c in configs:
            xs, s = c["metrics"][m]
            stats = [fmt_num(s[k] if s else None) for k in ("median", "q1", "q3", "iqr", "min", "max")]
            out.append(row([fmt_value(c["values"][i]) for i in varying] + [f"{len(xs)}/{c['runs']}"] + stats))
    return "\n".join(out) + "\n", varying


def row(cells):
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def write_csv(path, keys, configs, metrics):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(keys + ["runs", "seeds", "success_count", "success_runs", "success_rate", "metric", "n",
                           "median", "q1", "q3", "iqr", "min", "max"])
        for c in configs:
            k, n = c["success"] or ("", "")
            rate = repr(k / n) if n else ""
            for m in metrics or [""]:
                xs, s = c["metrics"].get(m, ([], None))
                stats = [repr(float(s[x])) if s else "" for x in ("median", "q1", "q3", "iqr", "min", "max")]
                values = ["" if v is MISSING else fmt_value(v) for v in c["values"]]
                w.writerow(values + [c["runs"], c["seeds"], k, n, rate, m, len(xs) if m else ""] + stats)


def plot(path, runs, keys, varying, configs, metric):
    try:
        import matplotlib
        matplotlib.use("Agg")  # headless: no display on the build machines
        import matplotlib.pyplot as plt
    except ImportError:
        fail(f"--plot needs matplotlib (Debian: python3-matplotlib), not importable by {sys.executable}", 1)
    # Tick labels: the grouping values that tell configurations apart (absent ones left out, e.g. another
    # planner's parameters), one per line; the figure widens with the longest line so that labels do not overlap.
    labels = ["\n".join([f"{keys[i]}={fmt_value(c['values'][i])}" for i in varying if c["values"][i] is not MISSING]
                        + [f"n={len(c['metrics'][metric][0])}"]) for c in configs]
    longest = max(len(line) for label in labels for line in label.split("\n"))
    fig, ax = plt.subplots(figsize=(max(5.0, len(configs) * max(1.3, 0.08 * longest) + 2), 4.8))
    boxes, positions = [], []
    for pos, c in enumerate(configs, 1):
        xs, s = c["metrics"][metric]
        if s:
            boxes.append({"med": s["median"], "q1": s["q1"], "q3": s["q3"], "whislo": s["min"],
                          "whishi": s["max"], "fliers": []})
            positions.append(pos)
        # Each run as a dot, spread evenly sideways (not randomly: the same runs give the same picture).
        offsets = [0.0] if len(xs) == 1 else [-0.15 + 0.3 * j / (len(xs) - 1) for j in range(len(xs))]
        ax.scatter([pos + o for o in offsets], xs, s=14, color="tab:red", alpha=0.7, zorder=3)
    if boxes:  # the table's own statistics, so that the picture and the table agree exactly
        ax.bxp(boxes, positions=positions, widths=0.5, showfliers=False)
    else:
        ax.text(0.5, 0.5, f"no run has {metric}", transform=ax.transAxes, ha="center")
    ax.set_xticks(range(1, len(configs) + 1))
    ax.set_xticklabels(labels, rotation=30 if len(configs) > 6 else 0, ha="right" if len(configs) > 6 else "center")
    ax.set_xlim(0.4, len(configs) + 0.6)
    ax.set_xlabel(textwrap.fill(", ".join(keys[i] for i in varying), 100))
    ax.set_ylabel(metric)
    names = sorted({f"{r.get('command', '?')} / {r.get('planner', '?')}" for r in runs})
    ax.set_title(f"{', '.join(names)}: {metric} ({len(runs)} runs)\n"
                 "box: Q1–Q3, line: median, whiskers: min–max, dots: runs", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def names_list(text):
    return [x.strip() for x in text.split(",") if x.strip()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", metavar="DIR_OR_FILE", help="run.json files, or folders searched recursively")
    ap.add_argument("--group-by", type=names_list, metavar="P1,P2", help="group by these fields only (default: command, planner, "
                    "backend.name and every parameter that differs between runs, seed excluded)")
    ap.add_argument("--metrics", type=names_list, metavar="M1,M2", help="default: every numeric outcome field and views.X for "
                    "every per-view numeric field X ending in _s")
    ap.add_argument("--success", default="outcome.success", metavar="FIELD", help="boolean field counted as success")
    ap.add_argument("--table", metavar="OUT.md", help="Markdown output (default: stdout)")
    ap.add_argument("--csv", metavar="OUT.csv", help="CSV output, one row per configuration and metric")
    ap.add_argument("--plot", metavar="OUT.png", help="PNG output: one box per configuration")
    ap.add_argument("--plot-metric", metavar="M", help="metric of the plot (default: the first metric)")
    args = ap.parse_args(argv)

    runs = find_runs(args.inputs)
    keys = args.group_by or default_grouping(runs)
    for k in keys:
        if all(field(r, k) is MISSING for r in runs):
            print(f"aggregate_runs: warning: no run has {k}", file=sys.stderr)
    metrics = args.metrics or default_metrics(runs)
    plot_metric = args.plot_metric or (metrics[0] if metrics else None)
    if args.plot and plot_metric is None:
        fail("--plot: no metric to plot (no numeric outcome field; name one with --plot-metric)")
    extra = [plot_metric] if args.plot and plot_metric not in metrics else []
    configs = aggregate(runs, keys, metrics + extra, args.success)

    table, varying = markdown(runs, keys, configs, metrics, args.success)
    if args.table:
        pathlib.Path(args.table).write_text(table)
    else:
        sys.stdout.write(table)
    if args.csv:
        write_csv(args.csv, keys, configs, metrics)
    if args.plot:
        plot(args.plot, runs, keys, varying, configs, plot_metric)


if __name__ == "__main__":
    main()
