#!/bin/sh
# ctest "man_pages": each generated page renders with `man -l` without a warning, names the
# command's version, and lists every option and subcommand of the command's own --help (and of
# each subcommand's --help), so the page cannot fall behind the help text.
#   test_man.sh MAN_DIR EXECUTABLE...   (the page of EXECUTABLE is MAN_DIR/<its name>.1.gz)
set -eu
man_dir=$1; shift
fail() { echo "FAIL: $*" >&2; exit 1; }
export LC_ALL=C  # the ASCII device: hyphens render as -, not as a Unicode minus
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The long options and subcommand names a --help lists (CLI11: two-space indented entries).
terms() { sed -n 's/^  \([a-z-][^ ]*\).*/\1/p' | sed 's/^-h,//'; }

for exe in "$@"; do
  name=$(basename "$exe")
  page=$man_dir/$name.1.gz
  [ -s "$page" ] || fail "$page is missing"
  MANWIDTH=100 MAN_KEEP_FORMATTING=0 man --warnings -l "$page" > "$work/$name.txt" 2> "$work/$name.err" ||
    fail "man -l $page exited non-zero: $(cat "$work/$name.err")"
  [ ! -s "$work/$name.err" ] || fail "man -l $page warns: $(cat "$work/$name.err")"
  # Formatting off: plain text (no overstrike), so words can be looked up.
  col -b < "$work/$name.txt" > "$work/$name.plain"
  version=$("$exe" --version | cut -d' ' -f2)
  grep -q "$name $version" "$work/$name.plain" || fail "$name(1) does not name version $version"
  "$exe" --help > "$work/help"
  subs=$(sed -n '/^Subcommands:/,/^$/p' "$work/help" | terms)
  for t in $(terms < "$work/help") $(for s in $subs; do "$exe" "$s" --help | terms; done); do
    grep -q -- "$t" "$work/$name.plain" || fail "$name(1) lacks '$t' of its --help"
  done
  for s in $subs; do
    grep -q "^ *$name $s$" "$work/$name.plain" || fail "$name(1) has no section for '$name $s'"
  done
done
echo "man_pages: ok"
