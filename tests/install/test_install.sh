#!/bin/sh
# ctest "install": `cmake --install` into an empty prefix gives the commands, the scenes, viz/,
# the docs, the man pages and a CMake package that a program outside the tree builds against:
# examples/library, configured with only the prefix on CMAKE_PREFIX_PATH, runs an installed
# scene through the library and ends exactly where the installed `crumble run` of the same scene
# ends (same rows, fragments, ledger and state hash: the library is the engine the command
# links). A bond of the scene's pair breaks, so the run ends with two one-ball fragments.
#   test_install.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -eu
src=$1; build=$2; work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1 ||
  fail "cmake --install failed: $(tail -5 "$work/install.log")"
render=""
[ -e "$build/bin/crumble-render" ] && render="bin/crumble-render share/man/man1/crumble-render.1.gz"
for f in bin/crumble $render lib/libcrumble.a lib/cmake/crumble/crumbleConfig.cmake \
         lib/cmake/crumble/crumbleConfigVersion.cmake lib/cmake/crumble/crumbleTargets.cmake \
         share/crumble/scenes/small_triaxial.toml share/crumble/scenes/paper_triaxial.toml \
         share/crumble/scenes/two_ball_impact.toml share/crumble/scenes/bonded_pair_tension.toml \
         share/crumble/viz/figures.py share/crumble/viz/README.md share/doc/crumble/README.md \
         share/doc/crumble/LIBRARY.md share/man/man1/crumble.1.gz \
         include/crumble/engine/scene_build.hpp include/crumble/io/scene_toml.hpp \
         include/crumble/protocol/stages.hpp include/crumble/breakage/fragments.hpp; do
  [ -e "$prefix/$f" ] || fail "cmake --install did not install $f"
done
[ -x "$prefix/share/crumble/viz/figures.py" ] || fail "figures.py is installed without its execute bit"

# Every quoted include of an installed header is installed too (the headers are complete on
# their own, with include/crumble on the path).
for h in $(cd "$prefix/include/crumble" && find . -name '*.hpp' | sort); do
  for inc in $(sed -n 's/^#include "\(.*\)".*/\1/p' "$prefix/include/crumble/$h"); do
    [ -e "$prefix/include/crumble/$inc" ] ||
      fail "installed header $h includes $inc, which is not installed (add it to CRUMBLE_PUBLIC_HEADERS)"
  done
done

# The installed command runs from the prefix and knows its version.
"$prefix/bin/crumble" --version | grep -q "^crumble [0-9]" || fail "installed crumble --version: $("$prefix/bin/crumble" --version)"

# The example, against the prefix only (a fresh CMake cache; the source tree is not on any path).
cp -r "$src/examples/library" "$work/example"
cmake -S "$work/example" -B "$work/example/build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  > "$work/example-configure.log" 2>&1 || fail "configuring the example failed: $(tail -20 "$work/example-configure.log")"
cmake --build "$work/example/build" > "$work/example-build.log" 2>&1 ||
  fail "building the example failed: $(tail -20 "$work/example-build.log")"
if grep -q -- "-I$src/src\|-isystem $src/src" "$work/example/build/build.ninja" "$work/example/build/CMakeFiles/rules.ninja" 2>/dev/null; then
  fail "the example's build points into the source tree"
fi

# A find_package asking for a version the package does not promise is refused.
mkdir -p "$work/wrong"
printf 'cmake_minimum_required(VERSION 3.25)\nproject(w CXX)\nfind_package(crumble 1.0 REQUIRED)\n' \
  > "$work/wrong/CMakeLists.txt"
if cmake -S "$work/wrong" -B "$work/wrong/build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/wrong.log" 2>&1; then
  fail "find_package(crumble 1.0) was accepted by a 0.x package"
fi

scene=$prefix/share/crumble/scenes/bonded_pair_tension.toml
"$work/example/build/run_scene" "$scene" > "$work/example.out" 2>&1 ||
  fail "the example exited non-zero: $(cat "$work/example.out")"
"$prefix/bin/crumble" run "$scene" --out "$work/run" > "$work/run.log" 2>&1 ||
  fail "installed crumble run failed: $(tail -5 "$work/run.log")"

field() { sed -n "s/.*\"$1\": \"\{0,1\}\([^\",}]*\).*/\1/p" "$work/run/summary.json" | head -1; }
value() { sed -n "s/.*$1 \([^ ]*\).*/\1/p" "$work/example.out" | head -1; }
[ "$(value state_hash)" = "$(field state_hash)" ] ||
  fail "state hash: example $(value state_hash), crumble run $(field state_hash)"
[ "$(value residual)" = "$(field energy_residual)" ] ||
  fail "energy residual: example $(value residual), crumble run $(field energy_residual)"
[ "$(value boundary)" = "$(field E_boundary)" ] ||
  fail "boundary work: example $(value boundary), crumble run $(field E_boundary)"
rows=$(($(wc -l < "$work/run/history.csv") - 1))
grep -q "^rows $rows," "$work/example.out" || fail "example saw $(value rows) rows, history.csv has $rows"
grep -q "^fragments 2$" "$work/example.out" || fail "the broken pair should end as 2 fragments: $(cat "$work/example.out")"
[ "$(grep -c "^  fragment .*: 1 balls" "$work/example.out")" -eq 2 ] || fail "each fragment should be one ball"
echo "install: ok ($(value state_hash))"
