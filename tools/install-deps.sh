#!/bin/sh
# Installs everything crumble needs on Debian 12 (as root).
# About 60 s on a fresh machine, under 1 s when everything is present. clang-14 and
# libclang-rt-14-dev (libFuzzer and the sanitizer runtimes, only recommended by clang-14's
# libclang-common-14-dev) build tools/test-fuzz.sh's fuzzer. man-db and bsdextrautils (man -l,
# col) check the generated man pages; dpkg-dev (dpkg-shlibdeps) lets `cpack -G DEB` find the
# package's runtime dependencies; debootstrap makes the clean root of tests/install/test_deb.sh.
# zlib1g-dev: the chunk CRCs of crumble-render's animated PNG; python3-pil reads it back in its test.
# lammps: tests/cli/test_oracle.sh runs the LAMMPS decks `crumble oracle export` writes.
set -e
SUDO=""
[ "$(id -u)" = 0 ] || SUDO=sudo
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  build-essential cmake ninja-build pkg-config libeigen3-dev libvtk9-dev libgtest-dev \
  libgmock-dev librapidcheck-dev libboost-graph-dev libbenchmark-dev libtomlplusplus-dev \
  libcli11-dev xvfb xauth python3-matplotlib clang-14 libclang-rt-14-dev man-db bsdextrautils \
  dpkg-dev debootstrap zlib1g-dev python3-pil lammps >/dev/null
