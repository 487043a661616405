#!/bin/sh
# crumble's oracle cases run in YADE and judged (docs/ORACLE.md, "YADE"): exports every case
# YADE expresses into DIR (`crumble oracle export all DIR --for yade`), runs `yade -n -x case.py`
# in each case folder (it writes trace.csv), judges it with `crumble oracle judge`, and prints
# each case's result, the judge's lines, and a count. The cases YADE cannot express are named
# with the reason and not counted.
#
# Usage: tools/oracle-yade.sh DIR [--crumble PATH]
#   DIR       where the case folders go (created; existing case files are overwritten)
#   --crumble the crumble binary (default: build/bin/crumble of this checkout, else crumble on PATH)
# Exit: 0 when every exported case passes, 1 when one fails or YADE stops with an error,
# 2 when the arguments, yade or crumble are missing.
#
# YADE is Debian 12's `yade` package (2023.02a):
#   apt-get install -y --no-install-recommends yade
# (without --no-install-recommends apt removes libvtk9-dev, which crumble's build needs).
set -u

usage() {
  echo "usage: tools/oracle-yade.sh DIR [--crumble PATH]" >&2
  exit 2
}

dir=""
crumble=""
while [ $# -gt 0 ]; do
  case $1 in
    --crumble) [ $# -ge 2 ] || usage; crumble=$2; shift 2 ;;
    -h|--help) sed -n '2,17s/^# \{0,1\}//p' "$0"; exit 0 ;;
    -*) echo "error: unknown option '$1'" >&2; usage ;;
    *) [ -z "$dir" ] || { echo "error: one DIR only (got '$dir' and '$1')" >&2; usage; }; dir=$1; shift ;;
  esac
done
[ -n "$dir" ] || { echo "error: no DIR given" >&2; usage; }

if [ -z "$crumble" ]; then
  crumble="$(cd "$(dirname "$0")/.." && pwd)/build/bin/crumble"
  [ -x "$crumble" ] || crumble=$(command -v crumble || true)
fi
[ -n "$crumble" ] && [ -x "$crumble" ] || {
  echo "error: no crumble binary: build it (cmake -S . -B build -G Ninja && ninja -C build) or pass --crumble PATH" >&2
  exit 2
}
command -v yade > /dev/null || {
  echo "error: yade is not installed; on Debian 12: apt-get install -y --no-install-recommends yade" >&2
  echo "       (the flag matters: without it apt removes libvtk9-dev, which crumble's build needs)" >&2
  exit 2
}

mkdir -p "$dir" || { echo "error: cannot create $dir" >&2; exit 2; }
dir=$(cd "$dir" && pwd)
echo "$(yade --version 2>/dev/null | tail -1); crumble: $("$crumble" --version | head -1)"
"$crumble" oracle export all "$dir" --for yade > "$dir/export.log" 2>&1 || {
  echo "error: crumble oracle export all $dir --for yade failed:" >&2
  cat "$dir/export.log" >&2
  exit 2
}
grep "not exported for YADE" "$dir/export.log"

passed=0
failed=0
for c in $(sed -n 's/^\([^ ]*\) .*\/case\.py$/\1/p' "$dir/export.log"); do
  d="$dir/$c"
  rm -f "$d/trace.csv"
  if ! (cd "$d" && yade -n -x case.py > yade.log 2>&1); then
    echo "FAIL $c: yade stopped: $(grep -m 1 'error' "$d/yade.log" || tail -1 "$d/yade.log") (all of it: $d/yade.log)"
    failed=$((failed + 1))
    continue
  fi
  "$crumble" oracle judge "$c" "$d" > "$d/judge.log" 2>&1
  code=$?
  if [ "$code" = 0 ]; then
    echo "PASS $c"
    passed=$((passed + 1))
  else
    echo "FAIL $c (judge exit $code)"
    failed=$((failed + 1))
  fi
  if [ "$code" -le 1 ]; then sed -n '3,$s/^/    /p' "$d/judge.log"; else sed 's/^/    /' "$d/judge.log"; fi
done
echo "oracle-yade: $passed passed, $failed failed ($(grep -c 'not exported for YADE' "$dir/export.log") not exported for YADE)"
[ "$failed" = 0 ] && [ "$passed" -gt 0 ]
