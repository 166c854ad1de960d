#!/usr/bin/env bash
# Writes assets/maps/building_stereo.bt: a real stereo-made OctoMap with ragged occupancy, for the volumetric
# conformance tests and benchmarks. The simulated rover (robots/rover.yaml: 640x480 stereo head, SGBM) turns on
# the spot at 0.45 m in eight rooms of assets/scenes/building.yaml, 24 pairs per turn; `vantage map` matches the
# pairs and integrates the noisy disparities at 5 cm. What no pair saw stays unknown, so the map has the large
# unobserved regions, speckle and ragged surfaces of a real scan.
# Usage: scripts/make_stereo_map.sh [build dir, default build]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 - > "$work/trajectory.tum" <<'PY'
import math
# In eight of the 5 m rooms, the points farthest (over 1.1 m) from any wall or furniture box below 0.7 m, so that
# both cameras stay in free space as the rover turns; the camera level, looking around in 15-degree steps.
stops = [(3.0, 3.8), (8.5, 3.5), (12.5, 3.9), (3.5, 8.5), (8.0, 6.8), (1.8, 11.9), (13.5, 8.5), (6.2, 12.5)]
t = 0.0
for x, y in stops:
    for k in range(24):
        yaw = 2 * math.pi * k / 24
        # Camera axes in the world: z forward (cos, sin, 0), x right (sin, -cos, 0), y down (0, 0, -1).
        r = [[math.sin(yaw), 0.0, math.cos(yaw)], [-math.cos(yaw), 0.0, math.sin(yaw)], [0.0, -1.0, 0.0]]
        w = math.sqrt(max(0.0, 1 + r[0][0] + r[1][1] + r[2][2])) / 2
        if w > 1e-6:
            qx, qy, qz = (r[2][1] - r[1][2]) / (4 * w), (r[0][2] - r[2][0]) / (4 * w), (r[1][0] - r[0][1]) / (4 * w)
        else:  # a half turn: the largest diagonal term gives the axis
            i = max(range(3), key=lambda a: r[a][a])
            j, k2 = (i + 1) % 3, (i + 2) % 3
            q = [0.0, 0.0, 0.0]
            q[i] = math.sqrt(max(0.0, 1 + r[i][i] - r[j][j] - r[k2][k2])) / 2
            q[j] = (r[j][i] + r[i][j]) / (4 * q[i])
            q[k2] = (r[k2][i] + r[i][k2]) / (4 * q[i])
            w = (r[k2][j] - r[j][k2]) / (4 * q[i])
            qx, qy, qz = q
        print(f"{t:.2f} {x} {y} 0.45 {qx:.9f} {qy:.9f} {qz:.9f} {w:.9f}")
        t += 0.1
PY
"$build/vantage" map --source "sim:$here/assets/scenes/building.yaml" --robot "$here/robots/rover.yaml" \
  --trajectory "$work/trajectory.tum" --out "$here/assets/maps/building_stereo.bt"
