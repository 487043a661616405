#!/bin/sh
# The default job: the small triaxial scene, then its figures, before/after pictures and a movie.
#   tools/default-job.sh [BUILD_DIR=build] [OUT=out/small_triaxial]
set -e
build=${1:-build}
out=${2:-out/small_triaxial}
"$build/bin/crumble" run scenes/small_triaxial.toml --out "$out"
/usr/bin/python3 viz/figures.py "$out" --out "$out/figures"
first=$(ls "$out"/frames/frame_*.vtp | head -n 1)
last=$(ls "$out"/frames/frame_*.vtp | tail -n 1)
xvfb-run -a "$build/bin/crumble-render" "$first" "$out/figures/before.png" --cut y
xvfb-run -a "$build/bin/crumble-render" "$last" "$out/figures/after.png" --cut y
xvfb-run -a "$build/bin/crumble-render" "$last" "$out/figures/after_broken_only.png" --only-broken
xvfb-run -a "$build/bin/crumble-render" --movie "$out" "$out/figures/movie.png" --cut y --fps 2 > "$out/movie.log"
echo "figures and pictures in $out/figures/"
