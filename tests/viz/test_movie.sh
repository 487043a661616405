#!/bin/sh
# crumble-render --movie: one picture per frame of a run and an animated PNG of them. Pillow's
# APNG decoder (an independent reader) must find one movie frame per frame of frames.pvd, each
# pixel for pixel the picture written for it, shown 1/fps s, looping; the pictures must differ
# (the specimen is sheared and crushed between frames). Bad requests fail with a clear message.
#   test_movie.sh SOURCE_DIR CRUMBLE CRUMBLE_RENDER WORK_DIR   (needs an X display: xvfb-run)
set -u
src=$1; crumble=$2; render=$3; work=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$crumble" run "$src/tests/cli/scenes/resume_triaxial.toml" --out "$work/run" > "$work/run.log" 2>&1 ||
  fail "the run failed: $(tail -3 "$work/run.log")"
"$render" --movie "$work/run" "$work/movie.png" --fps 4 --size 320x240 > "$work/render.log" 2>&1 ||
  fail "crumble-render --movie failed: $(tail -3 "$work/render.log")"
grep -q "wrote $work/movie.png" "$work/render.log" || fail "no closing line: $(tail -1 "$work/render.log")"

/usr/bin/python3 - "$work" << 'PY' || exit 1
import sys, pathlib, xml.etree.ElementTree as ET
from PIL import Image, ImageChops
work = pathlib.Path(sys.argv[1])
def fail(msg):
    print("FAIL:", msg); sys.exit(1)
listed = [e.get("file") for e in ET.parse(work / "run" / "frames.pvd").iter("DataSet")]
if len(listed) < 2: fail(f"the run lists {len(listed)} frames; the test needs at least 2")
pictures = [work / "movie_frames" / (pathlib.Path(f).stem + ".png") for f in listed]
for p in pictures:
    if not p.is_file(): fail(f"no picture {p}")
movie = Image.open(work / "movie.png")
if not getattr(movie, "is_animated", False): fail("movie.png is not an animated PNG")
if movie.n_frames != len(listed): fail(f"{movie.n_frames} movie frames for {len(listed)} frames")
if movie.info.get("loop") != 0: fail(f"loop {movie.info.get('loop')}, expected 0 (for ever)")
for k, p in enumerate(pictures):
    movie.seek(k)
    if movie.size != (320, 240): fail(f"movie frame {k} is {movie.size}")
    if movie.info.get("duration") != 250: fail(f"movie frame {k} lasts {movie.info.get('duration')} ms, expected 250")
    if ImageChops.difference(movie.convert("RGB"), Image.open(p).convert("RGB")).getbbox() is not None:
        fail(f"movie frame {k} differs from {p.name}")
first, last = Image.open(pictures[0]).convert("RGB"), Image.open(pictures[-1]).convert("RGB")
if ImageChops.difference(first, last).getbbox() is None: fail("the first and last pictures are the same")
print(f"movie: {movie.n_frames} frames checked")
PY

# A folder without frames.pvd: exit 1, the message names the file.
mkdir -p "$work/empty"
"$render" --movie "$work/empty" "$work/none.png" > "$work/out" 2>&1; code=$?
[ $code -eq 1 ] && grep -q "frames.pvd" "$work/out" || fail "a folder without frames gave exit $code: $(cat "$work/out")"
# --fps out of range: exit 2, the message names the option.
"$render" --movie "$work/run" "$work/none.png" --fps 0 > "$work/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q -- "--fps" "$work/out" || fail "--fps 0 gave exit $code: $(cat "$work/out")"
echo "movie: all checks passed"
