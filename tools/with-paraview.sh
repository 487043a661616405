#!/usr/bin/env bash
# Runs one command with Debian's ParaView installed, then puts the build packages back.
#
#   tools/with-paraview.sh CMD [ARGS...]      (as root)
#   e.g. tools/with-paraview.sh tests/viz/test_paraview.sh "$(pwd)" build/bin/crumble build/paraview-test
#
# On Debian 12, python3-paraview conflicts with python3-vtk9 (both ship the vtkmodules Python
# package), so installing ParaView removes python3-vtk9 and libvtk9-dev (the runtime libvtk9.1
# stays, so built crumble binaries keep running). This script installs paraview and
# python3-paraview (no recommends), runs CMD, and whatever the outcome (also on Ctrl-C or a
# failed install) reinstalls libvtk9-dev and python3-vtk9, which removes python3-paraview, and
# in the same apt-get call removes paraview unless it was installed before: the machine is left
# as tools/install-deps.sh and the README's build commands expect.
# Exit status: CMD's; 1 when ParaView cannot be installed; if CMD passed but the packages cannot
# be put back, 1, as the next build would fail.
set -u

if [ $# -eq 0 ]; then
  echo "usage: $0 CMD [ARGS...]: runs CMD with ParaView installed (as root)" >&2
  exit 2
fi
if [ "$(id -u)" != 0 ]; then
  echo "$0: apt-get needs root: run it as root (e.g. sudo $0 $*)" >&2
  exit 2
fi

# WITH_PARAVIEW_DRY_RUN=1: apt-get only simulates (-s) and prints what it would install and
# remove; CMD still runs (without ParaView, unless it was there already).
SIMULATE=""
[ "${WITH_PARAVIEW_DRY_RUN:-0}" = 1 ] && SIMULATE=-s
apt_install() {
  DEBIAN_FRONTEND=noninteractive apt-get $SIMULATE install -y -qq --no-install-recommends "$@"
}

# "paraview-" in an install list removes the package in the same transaction
remove_paraview="paraview-"
dpkg-query -W -f='${Status}' paraview 2> /dev/null | grep -q "install ok installed" &&
  remove_paraview=""

status=1
restore() {
  trap - EXIT INT TERM
  echo "with-paraview: putting back libvtk9-dev python3-vtk9 (removes ParaView)" >&2
  if ! apt_install libvtk9-dev python3-vtk9 $remove_paraview; then
    echo "with-paraview: FAILED to reinstall libvtk9-dev python3-vtk9; run" \
      "'apt-get install libvtk9-dev python3-vtk9' before the next build" >&2
    [ "$status" -eq 0 ] && status=1
  fi
  exit "$status"
}
trap restore EXIT
trap 'status=130; exit' INT  # exit runs the EXIT trap
trap 'status=143; exit' TERM

if [ -z "$SIMULATE" ]; then
  apt-get update -qq || echo "with-paraview: apt-get update failed; trying the current lists" >&2
fi
echo "with-paraview: installing paraview python3-paraview (removes libvtk9-dev python3-vtk9)" >&2
if ! apt_install paraview python3-paraview; then
  echo "with-paraview: cannot install paraview python3-paraview (see apt-get's message above)" >&2
  status=1
  exit
fi
"$@"
status=$?
exit
