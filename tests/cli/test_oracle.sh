#!/bin/sh
# crumble oracle: the cases export as crumble scenes, LAMMPS decks and YADE scripts (where the
# peer can express them, else the export says why), each run is judged PASS against its expected
# values, spoilt results are judged FAIL (exit 1: a force 1% high, a bond 2% weaker, platen
# forces 10% high), and unknown cases and peers are refused.
# The LAMMPS part runs Debian's lmp (tools/install-deps.sh installs it). The YADE scripts run
# here without YADE, through tests/cli/yade_standin.py (tools/oracle-yade.sh runs them in YADE).
# tools/oracle-yade.sh's refusals are checked too (no DIR; no yade on the PATH).
# crush_agglomerate's expected values are crumble's reference run of it, so crumble passing it
# is a golden check (the build still gives that run); its bands are shown to discriminate by
# the spoilt runs below and to hold the chaotic spread by ctest oracle_spread.
# Usage: test_oracle.sh CRUMBLE WORKDIR YADE_STANDIN ORACLE_YADE_SH
set -u
crumble=$1
work=$2
standin=$3
tool=$4
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$crumble" oracle list > "$work/list" || fail "oracle list failed"
# Columns: case, family, lammps, yade, what.
[ -n "$(awk '$1 == "co2_al_alloy" && $3 == "yes"' "$work/list")" ] || fail "oracle list: no co2_al_alloy for LAMMPS: $(cat "$work/list")"
[ -n "$(awk '$1 == "co3_al_oxide_e05" && $3 == "no"' "$work/list")" ] || fail "oracle list: co3_al_oxide_e05 should say LAMMPS cannot"
yade_cases=$(awk 'NR > 1 && $4 == "yes" { print $1 }' "$work/list")
[ "$(echo $yade_cases | wc -w)" = 10 ] || fail "oracle list: YADE should run 10 cases: $(cat "$work/list")"

# crumble's own runs of every case pass.
"$crumble" oracle export all "$work/crumble" > "$work/export.log" || fail "export --for crumble failed"
cases=$(sed -n '2,$s/ .*//p' "$work/list")
for c in $cases; do
  # The triaxial case is eight runs of a few minutes each: tests/cli/test_oracle_triaxial.sh runs it.
  [ "$c" = triaxial_small ] && continue
  [ -f "$work/crumble/$c/scene.toml" ] && [ -f "$work/crumble/$c/expected.json" ] || fail "$c: scene.toml or expected.json not written"
  (cd "$work/crumble/$c" && "$crumble" run scene.toml --out out > run.log 2>&1) || fail "$c: crumble run failed"
  "$crumble" oracle judge "$c" "$work/crumble/$c" > "$work/crumble/$c/judge.log"; code=$?
  [ "$code" = 0 ] || fail "$c: crumble's own run judged $code: $(cat "$work/crumble/$c/judge.log")"
  grep -q "quantities pass, 0 fail" "$work/crumble/$c/judge.log" || fail "$c: no count line"
done

# A result spoilt by 1% in force: the peak fails and the judge exits 1.
c=co2_al_alloy
awk -F, 'BEGIN { OFS = "," } NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "plane_Fn") col = k; print; next }
         { $col = $col * 1.01; print }' "$work/crumble/$c/out/walls.csv" > "$work/walls.csv" &&
  mv "$work/walls.csv" "$work/crumble/$c/out/walls.csv"
"$crumble" oracle judge "$c" "$work/crumble/$c" > "$work/spoilt.log"; code=$?
[ "$code" = 1 ] || fail "a 1% force error judged with exit $code: $(cat "$work/spoilt.log")"
grep -q "^peak_force .*FAIL" "$work/spoilt.log" || fail "peak_force not failed: $(cat "$work/spoilt.log")"

# YADE: every case it expresses is written as case.py, valid Python, whose constants are the
# case's (as crumble's scene has them), and which, run against the stand-in of YADE's interface,
# gives YADE crumble's contact coefficients and writes trace.csv in the judged layout; the case
# it cannot express is refused naming why, and nothing is written for it.
"$crumble" oracle export all "$work/yade" --for yade > "$work/yade.log"; code=$?
[ "$code" = 0 ] || fail "export all --for yade: exit $code: $(cat "$work/yade.log")"
grep -q "^co3_al_oxide_e05 .*not exported for YADE: .*never lets the dashpot pull" "$work/yade.log" ||
  fail "export all --for yade: co3_al_oxide_e05 not refused with its reason: $(cat "$work/yade.log")"
[ ! -e "$work/yade/co3_al_oxide_e05" ] || fail "co3_al_oxide_e05: a folder written for YADE"
# A value, every component of a vector, as numbers printed alike (%.17g: "0" and "0.0" agree).
as_numbers() { tr -d '[]() ' | awk -F, '{ for (k = 1; k <= NF; ++k) printf "%s%.17g", (k > 1 ? "," : ""), $k; print "" }'; }
scene_value() { sed -n "s/^$1 = \([^#]*\).*/\1/p" "$work/crumble/$c/scene.toml" | head -1 | as_numbers; }
script_value() { sed -n "s/^$1 = \([^#]*\).*/\1/p" "$work/yade/$c/case.py" | as_numbers; }
# The bond material's value of a key (the ball material has keys of the same names).
bond_value() { sed -n "/^\[\[bond_material\]\]/,/^\$/s/^$1 = \([^#]*\).*/\1/p" "$work/crumble/$c/scene.toml" | as_numbers; }
# The stand-in's ball 1 has rotation (0.1, 0.2, 0.3) rad, force (-1, -2, 3) N, torque (5, -6, 7) N m:
# each bond case's trace.csv drive and load columns, read off them with the case's component and sign.
standin_drive_load() {
  case $1 in
    bond_tension) echo "0,1" ;;    # opening x1 - 2 r; force along -x
    bond_shear) echo "0,2" ;;      # travel y1; force along -y
    bond_spin) echo "0.3,-7" ;;    # rotation about +z; torque about -z
  esac
}
for c in $yade_cases; do
  d="$work/yade/$c"
  [ -f "$d/case.py" ] && [ -f "$d/expected.json" ] || fail "$c: case.py or expected.json not written for YADE"
  python3 -m py_compile "$d/case.py" || fail "$c: case.py is not valid Python"
  family=$(awk -v c="$c" '$1 == c { print $2 }' "$work/list")
  if [ "$family" = impact ]; then
    for pair in E:young_modulus NU:poisson_ratio DENSITY:density R:radius VELOCITY:velocity FRICTION:friction \
                DT:dt STEPS:steps; do
      [ "$(script_value "${pair%%:*}")" = "$(scene_value "${pair#*:}")" ] ||
        fail "$c: case.py has ${pair%%:*} = $(script_value "${pair%%:*}"), the scene ${pair#*:} = $(scene_value "${pair#*:}")"
    done
    e=$(scene_value restitution)
    [ "$(script_value RESTITUTION)" = "${e:-1}" ] || fail "$c: case.py's RESTITUTION is not the scene's ${e:-1}"
    header="time,force,vn,vt,spin"
  else
    for pair in DENSITY:density R:radius V1:velocity DT:dt STEPS:steps; do
      [ "$(script_value "${pair%%:*}")" = "$(scene_value "${pair#*:}")" ] ||
        fail "$c: case.py has ${pair%%:*} = $(script_value "${pair%%:*}"), the scene ${pair#*:} = $(scene_value "${pair#*:}")"
    done
    spins=$(sed -n "s/^angular_velocity = \([^#]*\).*/\1/p" "$work/crumble/$c/scene.toml" | as_numbers | tr '\n' ' ')
    [ "$(script_value W0) $(script_value W1) " = "$spins" ] || fail "$c: case.py's W0, W1 are not the scene's spins $spins"
    for pair in KN_BAR:kn KS_BAR:ks SIGMA_C:normal_strength TAU_C:shear_strength LAMBDA:radius_factor; do
      [ "$(script_value "${pair%%:*}")" = "$(bond_value "${pair#*:}")" ] ||
        fail "$c: case.py has ${pair%%:*} = $(script_value "${pair%%:*}"), the bond material ${pair#*:} = $(bond_value "${pair#*:}")"
    done
    header="time,drive,load,energy,broken"
  fi
  (cd "$d" && python3 "$standin" case.py > standin.log 2>&1) || fail "$c: case.py against the stand-in: $(cat "$d/standin.log")"
  [ "$(head -1 "$d/trace.csv")" = "$header" ] || fail "$c: trace.csv header: $(head -1 "$d/trace.csv")"
  [ "$(($(wc -l < "$d/trace.csv") - 1))" = "$(script_value STEPS)" ] || fail "$c: trace.csv has not one row per step"
  if [ "$family" = bond ]; then
    got=$(tail -1 "$d/trace.csv" | cut -d, -f2,3 | as_numbers)
    [ "$got" = "$(standin_drive_load "$c" | as_numbers)" ] ||
      fail "$c: trace.csv's drive and load from the stand-in's ball are $got, not $(standin_drive_load "$c")"
  fi
done
"$crumble" oracle export co3_al_oxide_e05 "$work/y1" --for yade > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "not exported for YADE: .*never lets the dashpot pull" "$work/out" && [ ! -e "$work/y1/co3_al_oxide_e05" ] ||
  fail "a case YADE cannot express: exit $code: $(cat "$work/out")"

# tools/oracle-yade.sh without DIR, and where no yade is on the PATH: exit 2, saying what to do.
sh "$tool" > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "^usage: tools/oracle-yade.sh DIR" "$work/out" || fail "oracle-yade.sh without DIR: exit $code: $(cat "$work/out")"
mkdir -p "$work/no-yade" && ln -sf "$(command -v dirname)" "$work/no-yade/dirname"
PATH="$work/no-yade" /bin/sh "$tool" "$work/t" --crumble "$crumble" > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "yade is not installed; on Debian 12: apt-get install -y --no-install-recommends yade" "$work/out" ||
  fail "oracle-yade.sh without yade: exit $code: $(cat "$work/out")"

# Each bond case with both strengths 2% lower fails on every quantity the strength sets.
for c in $(sed -n '2,$s/^\(bond_[a-z]*\) .*/\1/p' "$work/list"); do
  d="$work/spoilt/$c"; mkdir -p "$d"
  (cd "$d" && "$crumble" run "$work/crumble/$c/scene.toml" --out out --set bond_material.pb.normal_strength=0.98e8 \
     --set bond_material.pb.shear_strength=0.98e8 > run.log 2>&1) || fail "$c spoilt: crumble run failed"
  "$crumble" oracle judge "$c" "$d" > "$d/judge.log"; code=$?
  [ "$code" = 1 ] || fail "$c: a 2% weaker bond judged with exit $code: $(cat "$d/judge.log")"
  [ "$(grep -c '_at_failure .*FAIL' "$d/judge.log")" = 3 ] || fail "$c: a 2% weaker bond not failed thrice: $(cat "$d/judge.log")"
done

# The crushed agglomerate: platen forces 10% high fail the peak force, one bond more broken
# fails the count; both bond strengths 2% lower move the closure at the peak out of its band.
c=crush_agglomerate
mkdir -p "$work/spoilt/$c/out"
awk -F, 'BEGIN { OFS = "," } NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "bonds_intact") col = k; print; next }
         { $col = $col - 1; print }' "$work/crumble/$c/out/history.csv" > "$work/spoilt/$c/out/history.csv"
awk -F, 'BEGIN { OFS = "," } NR == 1 { for (k = 1; k <= NF; ++k) if ($k ~ /_Fn$/) col[k] = 1; print; next }
         { for (k in col) $k = $k * 1.1; print }' "$work/crumble/$c/out/walls.csv" > "$work/spoilt/$c/out/walls.csv"
"$crumble" oracle judge "$c" "$work/spoilt/$c" > "$work/spoilt/$c/judge.log"; code=$?
[ "$code" = 1 ] && grep -q "^peak_force .*FAIL" "$work/spoilt/$c/judge.log" &&
  grep -q "^bonds_broken_at_390um .*FAIL" "$work/spoilt/$c/judge.log" ||
  fail "$c: forces 10% high, a bond more broken judged with exit $code: $(cat "$work/spoilt/$c/judge.log")"
d="$work/spoilt/${c}_weak"; mkdir -p "$d"
(cd "$d" && "$crumble" run "$work/crumble/$c/scene.toml" --out out --set bond_material.pb.normal_strength=0.98e8 \
   --set bond_material.pb.shear_strength=0.98e8 > run.log 2>&1) || fail "$c weak: crumble run failed"
"$crumble" oracle judge "$c" "$d" > "$d/judge.log"; code=$?
[ "$code" = 1 ] && grep -q "^closure_at_peak .*FAIL" "$d/judge.log" ||
  fail "$c: a 2% weaker bond judged with exit $code: $(cat "$d/judge.log")"

# crumble's crush run written as another code's trace.csv (its layout, docs/ORACLE.md) passes too.
d="$work/trace/$c"; mkdir -p "$d"
paste -d, "$work/crumble/$c/out/walls.csv" "$work/crumble/$c/out/history.csv" | awk -F, '
  NR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; print "time,closure,force,bonds_broken,fragments"; next }
  { printf "%.17g,%.17g,%.17g,%d,%d\n", $col["time"], 0.02 * $col["time"], ($col["bottom_Fn"] + $col["top_Fn"]) / 2,
           174 - $col["bonds_intact"], $col["fragments"] }' > "$d/trace.csv"
"$crumble" oracle judge "$c" "$d" > "$d/judge.log"; code=$?
[ "$code" = 0 ] && grep -q "^read: .*trace.csv" "$d/judge.log" || fail "$c from trace.csv judged $code: $(cat "$d/judge.log")"

# Refusals: a trace.csv without a column the family reads, an unknown case, a case LAMMPS
# cannot express, YADE.
mkdir -p "$work/noload"
printf 'time,drive,energy,broken\n0,0,0,0\n' > "$work/noload/trace.csv"
"$crumble" oracle judge bond_shear "$work/noload" > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "trace.csv: no column 'load'" "$work/out" || fail "a trace without load: exit $code: $(cat "$work/out")"
"$crumble" oracle judge no_such_case "$work" > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "no oracle case 'no_such_case'" "$work/out" || fail "unknown case: exit $code: $(cat "$work/out")"
"$crumble" oracle export co3_al_oxide_e05 "$work/l" --for lammps > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "not exported for LAMMPS" "$work/out" && [ ! -e "$work/l/co3_al_oxide_e05/in.lammps" ] ||
  fail "a case LAMMPS cannot express: exit $code: $(cat "$work/out")"
"$crumble" oracle export bond_twist "$work/y" --for yade > "$work/out" 2>&1; code=$?
[ "$code" = 2 ] && grep -q "not exported for YADE: YADE 2023.02a's cohesive contact .* no strength" "$work/out" || fail "bond --for yade: exit $code: $(cat "$work/out")"

# LAMMPS: every case it can express, run with Debian's lmp and judged.
command -v lmp > /dev/null || fail "lmp (Debian's lammps) is not installed: run tools/install-deps.sh"
"$crumble" oracle export all "$work/lammps" --for lammps > "$work/lammps.log" || fail "export --for lammps failed"
n=0
for d in "$work"/lammps/*/; do
  c=$(basename "$d")
  (cd "$d" && lmp -in in.lammps -log none > lmp.log 2>&1) || fail "$c: lmp failed: $(tail -3 "$d/lmp.log")"
  "$crumble" oracle judge "$c" "$d" > "$d/judge.log"; code=$?
  [ "$code" = 0 ] || fail "$c: LAMMPS judged $code: $(cat "$d/judge.log")"
  n=$((n + 1))
done
[ "$n" -ge 7 ] || fail "only $n cases ran in LAMMPS"
echo "ok: $(echo $cases | wc -w) cases judged for crumble, $n for LAMMPS, $(echo $yade_cases | wc -w) YADE scripts checked"
