#!/bin/sh
# The Debian package on a clean Debian 12: builds crumble_<version>_<arch>.deb with
# `cpack -G DEB` in BUILD_DIR, makes a minimal bookworm root with debootstrap, installs the
# package there with apt (`apt-get install ./crumble_*.deb`, which fetches what it needs from
# the mirror) and checks, inside the root, with the package's Depends only:
#   crumble --version and crumble-render --version name the package's version;
#   crumble check passes on every installed scene under /usr/share/crumble/scenes;
#   crumble run of two installed scenes completes (a bond breaks; frames are written);
# then with the packages its Recommends field names added (each without its own recommends):
#   crumble-render draws one of those frames under xvfb-run (a PNG);
#   /usr/share/crumble/viz/figures.py draws the paper's figures from the runs (PNGs).
# A user's plain `apt-get install` takes the Recommends too, so it gets both.
#
#   tests/install/test_deb.sh BUILD_DIR
#
# Needs root, debootstrap and network access to the mirror (DEBIAN_MIRROR, default
# http://deb.debian.org/debian); about 300 MB under TMPDIR (default /tmp) while it runs, all
# removed at the end. CRUMBLE_DEB_BASE=FILE.tar keeps the bare debootstrap result: unpacked
# from FILE.tar when it exists (saves the debootstrap step, about 4 minutes), written there
# when it does not.
set -eu
fail() { echo "FAIL: $*" >&2; exit 1; }
[ $# -eq 1 ] || fail "usage: tests/install/test_deb.sh BUILD_DIR (a configured and built crumble build folder)"
build=$(cd "$1" && pwd)
[ "$(id -u)" = 0 ] || fail "test_deb.sh needs root (debootstrap and chroot); run it as root"
command -v debootstrap > /dev/null || fail "debootstrap not found: apt-get install debootstrap (tools/install-deps.sh)"
mirror=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
start=$(date +%s)

cmake --build "$build" > /dev/null || fail "building $build failed"
(cd "$build" && rm -f crumble_*.deb && cpack -G DEB > cpack.log 2>&1) ||
  fail "cpack -G DEB failed: $(tail -5 "$build/cpack.log")"
deb=$(ls "$build"/crumble_*.deb)
version=$(dpkg-deb -f "$deb" Version)
echo "test_deb: built $(basename "$deb") in $(($(date +%s) - start)) s"

root=$(mktemp -d "${TMPDIR:-/tmp}/crumble-deb.XXXXXX")
cleanup() {
  umount "$root/proc" 2> /dev/null || true
  # --one-file-system: never descend into a mount left inside the root.
  rm -rf --one-file-system "$root"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if [ -n "${CRUMBLE_DEB_BASE:-}" ] && [ -f "$CRUMBLE_DEB_BASE" ]; then
  tar -C "$root" -xf "$CRUMBLE_DEB_BASE" || fail "cannot unpack $CRUMBLE_DEB_BASE (remove it to debootstrap afresh)"
else
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.debootstrap.log" 2>&1 ||
    fail "debootstrap bookworm from $mirror failed: $(tail -5 "$root.debootstrap.log")"
  rm -f "$root.debootstrap.log"
  if [ -n "${CRUMBLE_DEB_BASE:-}" ]; then
    tar -C "$root" -cf "$CRUMBLE_DEB_BASE" . || fail "cannot write $CRUMBLE_DEB_BASE"
  fi
fi
echo "test_deb: bookworm root ready at $(($(date +%s) - start)) s"

cp /etc/resolv.conf "$root/etc/resolv.conf"
mount -t proc proc "$root/proc"
cp "$deb" "$root/tmp/"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LC_ALL=C.UTF-8 "$@"; }
in_root apt-get update -qq > "$build/test_deb-apt.log" 2>&1 || fail "apt-get update in the root failed: $(tail -5 "$build/test_deb-apt.log")"
apt_install() {
  in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" \
    >> "$build/test_deb-apt.log" 2>&1 || fail "apt-get install $* failed: $(tail -20 "$build/test_deb-apt.log")"
}

# The checks, as scripts run inside the root: first with the package's Depends alone (the
# commands need nothing else), then with its Recommends added (rendering and the figures).
cat > "$root/tmp/check_depends.sh" << 'EOF'
set -eu
version=$1
fail() { echo "FAIL (in the Debian 12 root, Depends only): $*" >&2; exit 1; }
cd /tmp
crumble --version | grep -q "^crumble $version " || fail "crumble --version: $(crumble --version)"
crumble-render --version | grep -q "^crumble-render $version " || fail "crumble-render --version: $(crumble-render --version)"
for scene in /usr/share/crumble/scenes/*.toml; do
  crumble check "$scene" > check.out 2>&1 || fail "crumble check $scene: $(tail -3 check.out)"
  grep -q "^ok$" check.out || fail "crumble check $scene did not end with ok"
done
crumble run /usr/share/crumble/scenes/bonded_pair_tension.toml --out pair > pair.log 2>&1 ||
  fail "crumble run bonded_pair_tension: $(tail -3 pair.log)"
grep -q '"status": "completed"' pair/summary.json || fail "bonded_pair_tension did not complete"
grep -q '"breaks": 1,' pair/summary.json || fail "the bond of bonded_pair_tension did not break"
crumble run /usr/share/crumble/scenes/two_ball_impact.toml --out impact --set output.frames_every=2000 \
  > impact.log 2>&1 || fail "crumble run two_ball_impact: $(tail -3 impact.log)"
ls impact/frames/frame_*.vtp > /dev/null || fail "two_ball_impact wrote no frame"
echo "Depends: $(crumble --version); $(ls /usr/share/crumble/scenes | wc -l) installed scenes checked, two run"
EOF
cat > "$root/tmp/check_recommends.sh" << 'EOF'
set -eu
fail() { echo "FAIL (in the Debian 12 root, with Recommends): $*" >&2; exit 1; }
cd /tmp
frame=$(ls impact/frames/frame_*.vtp | tail -1)
xvfb-run -a crumble-render "$frame" impact.png > render.log 2>&1 || fail "crumble-render $frame: $(cat render.log)"
[ "$(head -c 4 impact.png | od -An -c | tr -d ' ')" = "211PNG" ] || fail "crumble-render did not write a PNG"
/usr/share/crumble/viz/figures.py pair impact --out figs > figs.log 2>&1 || fail "figures.py: $(cat figs.log)"
[ "$(ls figs/*.png | wc -l)" -ge 5 ] || fail "figures.py wrote only $(ls figs | wc -l) figures"
echo "Recommends: a frame rendered under xvfb-run, $(ls figs/*.png | wc -l) figures drawn"
EOF

apt_install "/tmp/$(basename "$deb")"
echo "test_deb: installed with its Depends at $(($(date +%s) - start)) s ($(du -sm --one-file-system "$root" | cut -f1) MB)"
in_root sh /tmp/check_depends.sh "$version"
recommends=$(dpkg-deb -f "$deb" Recommends | tr ',' ' ')
apt_install $recommends
echo "test_deb: installed its Recommends ($recommends) at $(($(date +%s) - start)) s ($(du -sm --one-file-system "$root" | cut -f1) MB)"
in_root sh /tmp/check_recommends.sh
echo "test_deb: ok in $(($(date +%s) - start)) s"
