#!/usr/bin/env bash
# The installed tree, as another project sees it (run by ctest as install_and_consume):
#   tests/install_test.sh BUILD_DIR SOURCE_DIR
# installs BUILD_DIR (shared or static libraries) into a scratch prefix; checks that the public headers include only installed headers and that
# the private ones stay out; builds examples/consumer against it with nothing but -DCMAKE_PREFIX_PATH and runs it;
# then moves the prefix elsewhere and runs the installed `vantage` from there (it must find its assets beside
# itself, not in the source tree, and its libraries through its RPATH).
set -euo pipefail
build=$(cd "$1" && pwd) source=$(cd "$2" && pwd)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
prefix=$scratch/prefix

cmake --install "$build" --prefix "$prefix" > "$scratch/install.log"
include=$prefix/include/vantage
[ -f "$include/vantage.h" ] || { echo "no umbrella header $include/vantage.h" >&2; exit 1; }
for private in engine/backends engine/yaml_fields.h; do
  [ ! -e "$include/$private" ] || { echo "private $private was installed" >&2; exit 1; }
done
# Every project header a public header includes is installed too.
missing=0
while IFS= read -r header; do
  while IFS= read -r included; do
    [ -f "$include/$included" ] || { echo "$header includes \"$included\", which is not installed" >&2; missing=1; }
  done < <(sed -n 's/^#include "\(\(engine\|robots\|planners\)\/[^"]*\)".*/\1/p' "$header")
done < <(find "$include" -name '*.h')
[ "$missing" = 0 ] || exit 1
[ -f "$prefix/share/vantage/assets/scenes/search_room.yaml" ] || { echo "assets not installed" >&2; exit 1; }
[ -f "$prefix/share/doc/vantage/LICENSE" ] || { echo "LICENSE not installed" >&2; exit 1; }

# The consumer sees the prefix only: a fresh configure with no cache from this build.
cmake -S "$source/examples/consumer" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$scratch/consumer_configure.log" || { cat "$scratch/consumer_configure.log" >&2; exit 1; }
cmake --build "$scratch/consumer" > "$scratch/consumer_build.log" 2>&1 || { cat "$scratch/consumer_build.log" >&2; exit 1; }
# A consumer linking the static libraries holds the engine in its own binary, in its build tree: it names the
# installed assets (engine/assets.h); a shared engine finds them beside itself.
consumer_env=()
[ -f "$prefix/lib/libvantage_engine.a" ] && consumer_env=(env "VANTAGE_ASSETS=$prefix/share/vantage/assets")
"${consumer_env[@]}" "$scratch/consumer/score_views" > "$scratch/consumer.out"
tail -n 1 "$scratch/consumer.out"
grep -q "; 0 disagreements;" "$scratch/consumer.out" || { echo "the backends disagree" >&2; exit 1; }

# Moved: the command still finds its libraries and assets, and says where the assets are.
mv "$prefix" "$scratch/moved"
info=$("$scratch/moved/bin/vantage" info)
echo "$info" | grep -Fx "assets: $scratch/moved/share/vantage/assets" > /dev/null ||
  { echo "the moved vantage does not use its own assets:" >&2; echo "$info" | head -n 3 >&2; exit 1; }
# The Python module (a shared build installs it) imports from the moved prefix, loads the libraries there and
# finds the assets beside them.
module=$(find "$scratch/moved/lib/python3/dist-packages" -name 'vantage*.so' 2> /dev/null | head -n 1)
if [ -n "$module" ] && [ -x /usr/bin/python3 ]; then
  if ldd "$module" | grep -e "$build" -e "not found" >&2; then
    echo "the moved Python module loads libraries from the build tree or misses some (above)" >&2
    exit 1
  fi
  PYTHONPATH=$(dirname "$module") /usr/bin/python3 -c "
import vantage
path = vantage.asset_path('scenes/search_room.yaml')
assert path.startswith('$scratch/moved/share/vantage/assets/'), path
print('python module: ok,', vantage.load_world(path).dims)"
fi
if ldd "$scratch/moved/bin/vantage" | grep -e "$build" -e "not found" >&2; then
  echo "the moved vantage loads libraries from the build tree or misses some (above)" >&2
  exit 1
fi
echo "install, consumer build and moved prefix: ok"
