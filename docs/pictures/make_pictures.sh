#!/usr/bin/env bash
# Writes the example pictures of docs/pictures/README.md from the shipped scenes, with the build's `vantage`:
#   bash docs/pictures/make_pictures.sh [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
vantage=${1:-$top/build}/vantage
out=$top/docs/pictures
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$top"

# A label render of the search room from behind the large obstacle, the target box in view, and its depth preview.
"$vantage" render --world assets/scenes/search_room.yaml --camera assets/cameras/default.yaml \
  --pose "4.1,1.0,1.3,62,30" --out "$out/label_render.png" --depth "$work/depth.png"
cp "$work/depth.preview.png" "$out/depth_preview.png"
# The README's main job: the candidate view of the partly known room that sees the most unknown voxels.
"$vantage" score --world assets/scenes/search_room_unknown.yaml --camera assets/cameras/default.yaml \
  --poses assets/poses/search_room_start_candidates.csv --rank unknown_voxels --format table \
  --render-best "$out/best_view.png" >/dev/null

# The object search (paper 000) on the simulated HRP-2 until it finds the target.
"$vantage" search --scene assets/scenes/search_room.yaml --robot robots/hrp2.yaml --out "$work/search" --seed 1 >/dev/null
cp "$work/search/top_down.png" "$out/search_top_down.png"
cp "$work/search/visibility_slice.png" "$out/search_visibility_slice.png"
# The same in a generated room (issue 12), the target on a table among clutter.
"$vantage" search --scene generated:16 --robot robots/hrp2.yaml --out "$work/generated" --seed 1 --max-views 70 >/dev/null
cp "$work/generated/top_down.png" "$out/search_generated_room.png"

# Next-best-view modelling (paper 001) of the statue: the landscape after the first view.
"$vantage" model --scene assets/scenes/statue.yaml --robot robots/hrp2.yaml --out "$work/model" --seed 1 \
  --stop.max-views 3 >/dev/null
cp "$work/model/landscape.png" "$out/model_landscape.png"
# The amphora modelled (issue 12): the true scene and the robot's final map, rendered from the same side view.
"$vantage" model --scene assets/scenes/amphora.yaml --robot robots/hrp2.yaml \
  --parameters assets/modelling/amphora.yaml --out "$work/amphora" --seed 1 >/dev/null
"$vantage" render --world assets/scenes/amphora.yaml --camera assets/cameras/vga.yaml --pose "0,1.5,0.9,-90,0" \
  --out "$out/model_amphora_truth.png"
"$vantage" render --world "$work/amphora/final_map.bt" --camera assets/cameras/vga.yaml --pose "0,1.5,0.9,-90,0" \
  --out "$out/model_amphora_map.png"

# MPC exploration (paper 003): 120 steps of the rover.
"$vantage" explore --scene assets/scenes/vo_room.yaml --robot robots/rover.yaml --out "$work/explore" --seed 1 \
  --max-steps 120 >/dev/null
cp "$work/explore/trajectory.png" "$out/explore_trajectory.png"
echo "wrote $(ls "$out"/*.png | wc -l) pictures in $out"
