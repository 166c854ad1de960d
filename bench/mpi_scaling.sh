#!/usr/bin/env bash
# Scaling of `vantage score --mpi` on this machine: views/s of one process against 1, 2 and 4 MPI ranks
# (mpirun --oversubscribe, one thread each), on the benchmarks' generated 40 x 30 x 3 m storey with seeded poses,
# full scoring (volumetric on). Whole-process wall time, world loading included, median of REPEATS runs, the
# configurations taking turns so that drift in the machine's speed hits them alike. Also the bytes that cross the
# wire per pose, as rank 0 counts them. Raw runs go to bench/results/mpi_scaling/raw.csv; the table and the plot
# (bench/results/mpi_scaling/{table.md,scaling.png}) are made from it by bench/mpi_scaling_report.py.
# Usage: bench/mpi_scaling.sh [build dir, default build] [poses, default 6000] [repeats, default 3]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
count="${2:-6000}"
repeats="${3:-3}"
results="$here/bench/results/mpi_scaling"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # mpirun as root (CI, these machines)
python3 - "$count" > "$work/poses.csv" <<'PY'
import random, sys
random.seed(15)
print("x,y,z,pan_deg,tilt_deg")
for _ in range(int(sys.argv[1])):
    print("%.6f,%.6f,%.6f,%.3f,%.3f" % (random.uniform(1, 39), random.uniform(1, 29), random.uniform(0.8, 1.8),
                                        random.uniform(-180, 180), random.uniform(-30, 45)))
PY
score=(score --world generated:7 --camera "$here/assets/cameras/default.yaml" --poses "$work/poses.csv" --threads 1)
mkdir -p "$results"
echo "configuration,ranks,repeat,poses,wall_s,bytes_per_pose,cpu,cores" > "$results/raw.csv"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
for repeat in $(seq 1 "$repeats"); do
  for configuration in single mpi1 mpi2 mpi4; do
    start=$(date +%s.%N)
    if [ "$configuration" = single ]; then
      "$build/vantage" "${score[@]}" --out "$work/out.csv" 2> "$work/err"
      ranks=1
      bytes=0
    else
      ranks="${configuration#mpi}"
      mpirun -q --oversubscribe -np "$ranks" "$build/vantage" "${score[@]}" --mpi --out "$work/out.csv" 2> "$work/err"
      bytes="$(sed -n 's/.* \([0-9.]*\) bytes per pose sent$/\1/p' "$work/err")"
    fi
    end=$(date +%s.%N)
    echo "$configuration,$ranks,$repeat,$count,$(echo "$end - $start" | bc),$bytes,\"$cpu\",$(nproc)" >> "$results/raw.csv"
    echo "$configuration repeat $repeat: $(echo "$end - $start" | bc) s" >&2
  done
done
# The plot needs matplotlib: Debian's python3 has it (python3-matplotlib) where another python3 comes first.
python=python3
[ -x /usr/bin/python3 ] && python=/usr/bin/python3
"$python" "$here/bench/mpi_scaling_report.py" "$results"
