#!/usr/bin/env bash
# Packs vantage_engine_bench (`vantage info` and `vantage bench` on the engine alone), the shared libraries it needs
# that a bare Ubuntu/Debian with only an NVIDIA driver lacks, and the assets into bundle/payload.tar.gz (git-ignored),
# with bundle/run_gpu_bench.sh, which unpacks it and runs the GL benchmarks there. The payload is kept under the
# 64 MiB a device call carries (the script says so when it is not): `vantage` itself would need ~300 shared
# libraries (planners, robots, OpenCV's codecs, PCL, VTK), the engine's bench about 30.
#
# Kept out: the C runtime and loader (libc, libm, libpthread, libdl, librt, ld-linux), which every base system has
# and which must match the kernel's glibc, and the NVIDIA driver's own libraries (libEGL_nvidia, libGLX_nvidia,
# ...), which come with the driver. The glvnd loaders (libEGL, libOpenGL, libGLdispatch) are bundled: a
# driver-only machine may have the vendor library without the loader. Mesa is not bundled, so on a machine
# without a GPU driver the bundle finds no EGL vendor and the GL backends report BackendUnavailable.
#
# Usage: bench/gpu_bundle.sh [build dir] [bundle dir]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build}
bundle=${2:-$top/bundle}
binary=$build/vantage_engine_bench
[[ -x $binary ]] || { echo "gpu_bundle.sh: no executable at $binary (build the vantage_engine_bench target first)" >&2; exit 2; }

rm -rf "$bundle"
staging=$(mktemp -d)
trap 'rm -rf "$staging"' EXIT
payload=$staging/vantage_bundle
mkdir -p "$payload/lib"
cp "$binary" "$payload/vantage_engine_bench"
cp -r "$top/assets" "$payload/assets"

# Every resolved dependency except the base C runtime; a dependency ldd cannot find is an error, not a gap.
missing=$(ldd "$binary" | awk '/not found/ {print $1}')
if [[ -n $missing ]]; then
  echo "gpu_bundle.sh: ldd cannot resolve: $missing" >&2
  exit 2
fi
base_system='^(linux-vdso|ld-linux|libc|libm|libpthread|libdl|librt|libresolv|libutil)\.so'
ldd "$binary" | awk '$2 == "=>" && $3 ~ /^\// {print $1, $3}' | while read -r name path; do
  if [[ $name =~ $base_system ]]; then continue; fi
  cp -L "$path" "$payload/lib/$name"
done
# libOpenGL and libEGL dispatch through libGLdispatch, which ldd lists only when it is a direct dependency.
for name in libGLdispatch.so.0; do
  if [[ ! -e $payload/lib/$name ]]; then
    path=$(ldconfig -p | awk -v n="$name" '$1 == n {print $NF; exit}')
    [[ -n $path ]] && cp -L "$path" "$payload/lib/$name"
  fi
done
mkdir -p "$bundle"
tar -C "$staging" -czf "$bundle/payload.tar.gz" vantage_bundle

cat > "$bundle/run_gpu_bench.sh" <<'EOF'
#!/usr/bin/env bash
# Unpacks payload.tar.gz (beside this script) into $VANTAGE_BUNDLE_DIR (default: a new temporary folder), replacing
# an earlier unpacked copy there, and runs `vantage_engine_bench info` and the GL benchmarks from it. JSON goes to
# $OUT/gpu_bench.json when OUT is set.
# VANTAGE_REQUIRE_GPU defaults to 1 (refuse llvmpipe); set VANTAGE_REQUIRE_GPU=0 to try the bundle on a machine
# without a GPU.
set -euo pipefail
if [[ -n ${VANTAGE_BUNDLE_DIR:-} ]]; then
  unpack_to=$VANTAGE_BUNDLE_DIR
  mkdir -p "$unpack_to"
else
  unpack_to=$(mktemp -d)
  trap 'rm -rf "$unpack_to"' EXIT
fi
rm -rf "$unpack_to/vantage_bundle"  # no library of an older payload may stay first on the library path
tar -C "$unpack_to" -xzf "$(cd "$(dirname "$0")" && pwd)/payload.tar.gz"
here=$unpack_to/vantage_bundle
export LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export VANTAGE_ASSETS="$here/assets"  # the libraries sit in lib/, not beside share/vantage/assets
nvidia_json=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
if [[ -f $nvidia_json ]]; then export __EGL_VENDOR_LIBRARY_FILENAMES=$nvidia_json; fi
export VANTAGE_REQUIRE_GPU=${VANTAGE_REQUIRE_GPU:-1}
out_args=()
if [[ -n ${OUT:-} ]]; then
  mkdir -p "$OUT"
  out_args=(--out "$OUT/gpu_bench.json")
fi
# Arguments, when given, replace the default grid (e.g. a short smoke run: --sizes 64x48 --batches 16 --poses 50).
grid=(--sizes 64x48,160x120,320x240 --batches 1,16,256)
if (($#)); then grid=("$@"); fi
"$here/vantage_engine_bench" info
"$here/vantage_engine_bench" bench --world "$here/assets/scenes/search_room.yaml" --backends egl-compute,egl,embree \
  "${grid[@]}" "${out_args[@]}"
# The default scoring (pixel and volumetric counts) on the generated map and the stereo-made OctoMap, with
# unlimited range and with the default camera's 6 m recognition range, as bench/volumetric_bench.sh measures it.
for world in generated:1 "$here/assets/maps/building_stereo.bt"; do
  name=$(basename "${world%%:*}" .bt)
  for camera in none "$here/assets/cameras/default.yaml"; do
    camera_args=()
    range=unlimited
    if [[ $camera != none ]]; then camera_args=(--camera "$camera"); range=6m; fi
    volumetric_out=()
    if [[ -n ${OUT:-} ]]; then volumetric_out=(--out "$OUT/gpu_volumetric_${name}_${range}.json"); fi
    "$here/vantage_engine_bench" bench --world "$world" "${camera_args[@]}" --backends egl-compute,egl,embree --sizes 160x120 \
      --batches 16 --volumetric "${volumetric_out[@]}"
  done
done
EOF
chmod +x "$bundle/run_gpu_bench.sh"
size=$(stat -c %s "$bundle/payload.tar.gz")
echo "bundle: $bundle/payload.tar.gz ($((size / 1048576)) MiB packed, $(du -sh "$payload" | cut -f1) unpacked)," \
  "$(ls "$payload/lib" | wc -l) libraries: $(ls "$payload/lib" | tr '\n' ' ')"
# What a device call carries (64 MiB) holds the working tree too.
if ((size > 48 * 1048576)); then
  echo "gpu_bundle.sh: warning: the payload is over 48 MiB; with the working tree it may not fit a device call" >&2
fi
