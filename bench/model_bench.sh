#!/usr/bin/env bash
# Paper 001's next-best-view modelling on the statue: views needed per strategy and seed, and the cost of a
# NEWUOA minimum (medians over every minimum of every view of the NEWUOA runs).
#
#   bench/model_bench.sh [BUILD_DIR] [SEEDS...]     (defaults: build, seeds 1 2 3 4 5)
#
# Prints one summary line per run (from `vantage model`), a table of views per strategy and seed, and the
# medians of the per-minimum wall time and evaluations and of the evaluations/s per view (from --bench).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
shift || true
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3 4 5)
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores; backend embree"
declare -A views
for strategy in newuoa circle random; do
  for seed in "${seeds[@]}"; do
    log="$out/$strategy-$seed.txt"
    "$build/vantage" model --scene "$here/assets/scenes/statue.yaml" --robot "$here/robots/hrp2.yaml" \
      --out "$out/$strategy-$seed" --strategy "$strategy" --seed "$seed" --bench > "$log" 2> /dev/null
    summary="$(grep '^model:' "$log")"
    echo "$summary"
    n="$(sed -n 's/^model: [a-z ]* after \([0-9]*\) views.*/\1/p' <<< "$summary")"
    pct="$(sed -n 's/.*unknown surface [0-9]* voxels, \([0-9.]*\) %.*/\1/p' <<< "$summary")"
    state="$(sed -n 's/^model: \(modelled\|not modelled\) .*/\1/p' <<< "$summary")"
    mark=""; [ "$state" = modelled ] || mark="*"
    views[$strategy,$seed]="$n$mark ($pct %)"
  done
done
echo
echo "views to model the statue (* = not modelled: stopped by no change / max views; unknown surface left in %)"
printf '| strategy |'; for seed in "${seeds[@]}"; do printf ' seed %s |' "$seed"; done; echo
printf '|---|'; for seed in "${seeds[@]}"; do printf -- '---|'; done; echo
for strategy in newuoa circle random; do
  printf '| %s |' "$strategy"; for seed in "${seeds[@]}"; do printf ' %s |' "${views[$strategy,$seed]}"; done; echo
done
echo
# Per-view bench lines of the NEWUOA runs: "... median S s and E evaluations per minimum; N evaluations in T s = R evaluations/s ..."
cat "$out"/newuoa-*.txt | grep '^bench view' | python3 -c '
import re, statistics, sys
s, e, r, t, m = [], [], [], [], []
for line in sys.stdin:
    g = re.search(r"(\d+) minima from \d+ starts, median ([\d.]+) s and (\d+) evaluations per minimum; (\d+) evaluations in ([\d.]+) s = (\d+) evaluations/s", line)
    minima, sec, ev, n, total, rate = g.groups()
    s.append(float(sec)); e.append(int(ev)); r.append(int(rate)); t.append(float(total)); m.append(float(total) / int(minima))
print(f"NEWUOA over {len(s)} planned views: per minimum median wall {statistics.median(s):.4f} s (max of the view medians {max(s):.4f} s), "
      f"median {statistics.median(e)} evaluations; per view median optimisation {statistics.median(t):.3f} s, "
      f"amortised {statistics.median(m):.4f} s per minimum; median {statistics.median(r)} evaluations/s")
'
