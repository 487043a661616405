#!/usr/bin/env bash
# viz/paraview/open_run.py, checked on a small crumble run: renders its view off-screen and checks
# the picture (tests/viz/check_paraview.py) and the saved state.
#
#   tests/viz/test_paraview.sh SOURCE_DIR CRUMBLE_BIN WORK_DIR
#
# Needs ParaView's pvpython (Debian 12: tools/with-paraview.sh installs ParaView for the duration
# of one command), an X display (Debian's ParaView renders through GLX; without DISPLAY the
# script runs itself under `xvfb-run -a`, one X server for all its renders), and crumble-render
# beside CRUMBLE_BIN (the camera and colours are compared with it).
# Exit 0: all checks passed; 1: a check failed (the message names it).
set -u

if [ $# -ne 3 ]; then
  echo "usage: $0 SOURCE_DIR CRUMBLE_BIN WORK_DIR" >&2
  exit 1
fi
SRC=$1
CRUMBLE=$2
WORK=$3
OPEN_RUN="$SRC/viz/paraview/open_run.py"
RENDER="$(dirname "$CRUMBLE")/crumble-render"

fail() {
  echo "test_paraview: FAIL $1" >&2
  exit 1
}

command -v pvpython > /dev/null || fail "setup: no pvpython on the PATH (install ParaView, e.g. tools/with-paraview.sh $0 ...)"
if [ -z "${DISPLAY:-}" ]; then
  command -v xvfb-run > /dev/null || fail "setup: no DISPLAY and no xvfb-run (Debian package xvfb)"
  # -noreset: an X server resets when its last client disconnects and refuses connections for
  # a moment; pvpython connects more than once (a capability probe first), so without it
  # renders fail now and then with "bad X server connection".
  exec xvfb-run -a -s "-noreset -screen 0 1280x1024x24" "$0" "$@"
fi
[ -x "$CRUMBLE" ] || fail "setup: $CRUMBLE is not an executable"
[ -x "$RENDER" ] || fail "setup: $RENDER is not an executable (build target crumble-render)"

rm -rf "$WORK"
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
RUN="$WORK/run"

# Ten balls in two agglomerates; the three bonds joining the two halves of agglomerate 1 break
# at step 2, so the last frame (step 300) has three fragments.
"$CRUMBLE" run "$SRC/tests/viz/data/fragments_scene.toml" --out "$RUN" > "$WORK/crumble.log" 2>&1 ||
  fail "setup: crumble run failed (see $WORK/crumble.log)"

# open_run.py NAME RUN [OPTIONS]: NAME.png, the camera line in NAME.log
open_run() {
  local name=$1 run=$2
  shift 2
  pvpython "$OPEN_RUN" "$run" "$@" --screenshot "$WORK/$name.png" --size 800x600 \
    > "$WORK/$name.log" 2>&1 ||
    fail "render: open_run.py $run $* exited with status $? (see $WORK/$name.log)"
}

open_run only_broken "$RUN" --only-broken
open_run cut_x "$RUN" --cut x
open_run all "$RUN"  # last on run/: its crumble.pvsm is the one check (d) loads
cp -r "$RUN" "$WORK/run_contacts"
rm "$WORK/run_contacts/crumble.pvsm"
pvpython "$SRC/tests/viz/data/make_contacts.py" "$WORK/run_contacts" > "$WORK/make_contacts.log" 2>&1 ||
  fail "setup: make_contacts.py failed (see $WORK/make_contacts.log)"
open_run contacts "$WORK/run_contacts" --contacts
open_run contacts_hidden "$WORK/run_contacts"

# A run of 408 balls with its contact networks as crumble writes them (inline binary data): every
# frame and contacts file must read (open_run.py stops, status 1, on a file ParaView cannot read).
"$CRUMBLE" run "$SRC/tests/cli/scenes/resume_triaxial.toml" --out "$WORK/run_large" > "$WORK/crumble_large.log" 2>&1 ||
  fail "setup: crumble run of resume_triaxial.toml failed (see $WORK/crumble_large.log)"
[ -f "$WORK/run_large/contacts.pvd" ] || fail "setup: resume_triaxial.toml wrote no contacts.pvd"
open_run large "$WORK/run_large" --contacts
echo "test_paraview: ok   a 408-ball run with its contact networks reads and renders"

"$RENDER" "$RUN/frames/frame_000300.vtp" "$WORK/render.png" --size 800x600 \
  > "$WORK/render.log" 2>&1 || fail "render: crumble-render failed (see $WORK/render.log)"

# Errors: a folder without frames.pvd (status 1) and a bad option (status 2), each named.
mkdir -p "$WORK/empty"
pvpython "$OPEN_RUN" "$WORK/empty" > "$WORK/err_folder.log" 2>&1
status=$?
{ [ $status -eq 1 ] && grep -q "$WORK/empty: no frames.pvd" "$WORK/err_folder.log"; } ||
  fail "errors: a folder without frames.pvd gave status $status and: $(cat "$WORK/err_folder.log")"
pvpython "$OPEN_RUN" "$RUN" --cut w > "$WORK/err_option.log" 2>&1
status=$?
{ [ $status -eq 2 ] && grep -q -- "--cut must be x, y or z, got 'w'" "$WORK/err_option.log"; } ||
  fail "errors: --cut w gave status $status and: $(cat "$WORK/err_option.log")"
echo "test_paraview: ok   errors: no frames.pvd (status 1), --cut w (status 2), both named"

pvpython "$SRC/tests/viz/check_paraview.py" "$WORK" > "$WORK/check.log" 2>&1
status=$?
grep "^check_paraview:" "$WORK/check.log"
[ $status -eq 0 ] || fail "checks: see above and $WORK/check.log"
echo "test_paraview: all checks passed"
