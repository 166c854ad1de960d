#!/usr/bin/env bash
# Issue 14: active object classification (paper 004) end to end, timed: `vantage classify train` (the detector and
# the observation model), `solve` (the POMDP policy) and `run` (70 test scenes × 6 starts × nvp, greedy-mi, random,
# static). Test scenes come from seeds 1000000 on; training renders objects alone and validates on scenes of seeds
# 1-35, so no test scene was seen before.
# The baselines' stopping probability is tuned as the paper tuned its 0.6, so that random makes about as many
# measurements as the planner: on the validation scenes (seeds 1-35, 6 starts), nvp and random at each candidate,
# the candidate whose random count is nearest nvp's is used on the test scenes; the test is also run at the paper's
# 0.6 for reference. The raw outputs are copied to bench/results/classify/ and bench/classify_report.py writes
# table.md from them.
# Usage: bench/classify_bench.sh [build dir, default build] [work dir, default out/classify]
#        (SCENES=, STARTS= for a shorter run; RESULTS= for another results folder)
set -euo pipefail
build=$(realpath "${1:-$(dirname "$0")/../build}")
out=$(realpath -m "${2:-$(dirname "$0")/../out/classify}")
cd "$(dirname "$0")/.."
results=${RESULTS:-bench/results/classify}
scenes=${SCENES:-70} starts=${STARTS:-6}
mkdir -p "$out" "$results"
vantage="$build/vantage"
seconds() { date +%s.%N; }
t0=$(seconds)
"$vantage" classify train --out "$out/model" --progress 2>&1 | tee "$out/train.log"
t1=$(seconds)
"$vantage" classify solve --model "$out/model" --out "$out/policy.json" --pomdpx "$out/model.pomdpx" --progress 2>&1 |
  tee "$out/solve.log"
t2=$(seconds)
: > "$out/tuning.csv"
for p in 0.6 0.7 0.8 0.9 0.95 0.98; do
  "$vantage" classify run --model "$out/model" --policy "$out/policy.json" --scenes 35 --starts 6 --scene-seed-base 1 \
    --strategy nvp,random --stop-probability "$p" --out "$out/tune-$p" > /dev/null
  awk -F, -v p="$p" 'NR > 1 { printf "%s,%s,%s\n", p, $1, $6 }' "$out/tune-$p/summary.csv" >> "$out/tuning.csv"
done
stop=$(/usr/bin/python3 - "$out/tuning.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
by = {}
for p, strategy, measurements in rows:
    by.setdefault(p, {})[strategy] = float(measurements)
print(min(by, key=lambda p: abs(by[p]["random"] - by[p]["nvp"])))
PY
)
echo "classify_bench: stopping probability $stop (random's measurements nearest nvp's on the validation scenes)"
t3=$(seconds)
"$vantage" classify run --model "$out/model" --policy "$out/policy.json" --scenes "$scenes" --starts "$starts" \
  --strategy nvp,greedy-mi,random,static --stop-probability "$stop" --out "$out/run" --progress 2>&1 | tee "$out/run.log"
t4=$(seconds)
"$vantage" classify run --model "$out/model" --policy "$out/policy.json" --scenes "$scenes" --starts "$starts" \
  --strategy nvp,greedy-mi,random,static --stop-probability 0.6 --out "$out/run-0.6" 2>&1 | tee "$out/run-0.6.log"
/usr/bin/python3 - "$out" "$results" "$t0" "$t1" "$t2" "$t3" "$t4" "$stop" <<'PY'
import json, os, platform, shutil, sys
out, results = sys.argv[1], sys.argv[2]
t0, t1, t2, t3, t4 = map(float, sys.argv[3:8])
stop = float(sys.argv[8])
model = json.load(open(f"{out}/model/model.json"))
policy = json.load(open(f"{out}/policy.json"))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
record = {"machine": {"cpu": cpu, "cores": os.cpu_count()},
          "wall_s": {"train": t1 - t0, "solve": t2 - t1, "tuning": t3 - t2, "run": t4 - t3},
          "stop_probability": stop,
          "training": model["training"], "options": model["options"], "solver": policy["solver"]}
json.dump(record, open(f"{results}/timings.json", "w"), indent=2)
for name in ["summary.csv", "episodes.csv", "run.json", "belief_episode.png", "confusion_nvp.png", "confusion_greedy-mi.png",
             "confusion_random.png", "confusion_static.png"]:
    shutil.copy(f"{out}/run/{name}", f"{results}/{name}")
for name in ["confusion.png", "accuracy_vs_noise.png"]:
    shutil.copy(f"{out}/model/{name}", f"{results}/train_{name}")
shutil.copy(f"{out}/tuning.csv", f"{results}/tuning.csv")
shutil.copy(f"{out}/run-0.6/summary.csv", f"{results}/summary_stop_0.6.csv")
PY
/usr/bin/python3 bench/classify_report.py "$results"
