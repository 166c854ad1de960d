#!/usr/bin/env bash
# Sets Vantage up on a fresh Debian 12 machine (as root) and then runs one job:
#   scripts/setup.sh run    install, build, score the built-in search room with its sample poses
#   scripts/setup.sh test   install, build, run the whole test suite through ctest
set -euo pipefail
job=${1:-run}
top=$(cd "$(dirname "$0")/.." && pwd)
build=${VANTAGE_BUILD_DIR:-$top/build}
cd "$top"

packages=$(grep -v '^#' scripts/debian-packages.txt | tr '\n' ' ')
missing=""
for p in $packages; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  echo "== installing Debian packages:$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >&2
  # shellcheck disable=SC2086
  apt-get install -y -q --no-install-recommends $missing >&2
fi

echo "== building in $build" >&2
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release >&2
cmake --build "$build" -j"$(nproc)" >&2

case "$job" in
  run)
    # The main job: candidate views from where a search starts, in the room as the robot knows it then (floor,
    # walls and the free space around it; the rest unknown), ranked by the unknown voxels each would see.
    mkdir -p out
    "$build/vantage" score --world assets/scenes/search_room_unknown.yaml --camera assets/cameras/default.yaml \
      --poses assets/poses/search_room_start_candidates.csv --rank unknown_voxels --format table \
      --render-best out/best_view.png
    ;;
  test)
    # Mesa's EGL and llvmpipe were installed above: a GL test that cannot run is a failure here, not a skip.
    VANTAGE_TESTS_REQUIRE_GL=1 ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
    ;;
  *)
    echo "usage: scripts/setup.sh run|test" >&2
    exit 2
    ;;
esac
