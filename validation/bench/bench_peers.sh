#!/bin/bash
# Side-by-side speed of crumble and the peer DEM codes (YADE, LAMMPS, LIGGGHTS) on their common
# scene (validation/bench/README.md): ns per ball-step = stepping wall time / (steps x balls),
# setup excluded, median of RUNS runs, one process at a time, one thread each, interleaved
# (round k runs every code once).
#   validation/bench/bench_peers.sh PEERS_DIR      (from the repository root)
# PEERS_DIR: the folder of the peer benchmark setup (make_scene.py, yade/agglo_triax.py,
# lammps/csv2lammps.py, lammps/csv2liggghts.py, lammps/in.agglom, lammps/in.agglom.liggghts).
# Environment: CRUMBLE (default build/bin/crumble), SCENE_DIR (default /tmp/crumble_peer_scene,
# made by peer_scene/make.sh when it has no scene.toml), STEPS (2000), RUNS (3), PEERS (1; 0
# times crumble only), WORK (scratch folder for outputs and logs, default SCENE_DIR/bench).
# crumble's time is the stage "seconds" of summary.json (stepping only); YADE's is its
# ns_per_particle_step (after 50 untimed warm-up steps); LAMMPS's and LIGGGHTS's the "Loop time".
# Peers are skipped when not installed; install them with
#   apt-get install -y --no-install-recommends yade lammps liggghts python3-numpy
# (never without --no-install-recommends: apt would then remove libvtk9-dev).
set -euo pipefail
usage="usage: $0 PEERS_DIR
  PEERS_DIR: the folder of the peer benchmark setup, the one holding make_scene.py and the
  peers' decks (yade/agglo_triax.py, lammps/in.agglom, ...)"
[ $# -eq 1 ] || { echo "$usage" >&2; exit 2; }
[ -f "$1/make_scene.py" ] || {
  echo "$0: no make_scene.py in '$1': pass the folder of the peer benchmark setup as PEERS_DIR" >&2
  echo "$usage" >&2; exit 2; }
peerdir=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
crumble=${CRUMBLE:-$repo/build/bin/crumble}
scene=${SCENE_DIR:-/tmp/crumble_peer_scene}
steps=${STEPS:-2000}
runs=${RUNS:-3}
peers=${PEERS:-1}
work=${WORK:-$scene/bench}
py=/usr/bin/python3
export OMP_NUM_THREADS=1

[ -x "$crumble" ] || { echo "no crumble binary at $crumble (set CRUMBLE)" >&2; exit 1; }
[ -f "$scene/scene.toml" ] || "$repo/validation/bench/peer_scene/make.sh" "$peerdir" "$scene" 562 "$steps" >&2
mkdir -p "$work"
balls=$(($(wc -l < "$scene/balls.csv") - 1))

median() { $py -c 'import statistics, sys; print("%.0f" % statistics.median(map(float, sys.argv[1:])))' "$@"; }
ns_of() { $py -c "print('%.1f' % ($1 / ($steps * $balls) * 1e9))"; }  # seconds -> ns per ball-step

# crumble: stage seconds of summary.json.
crumble_ns() {  # scene_file label run
  "$crumble" run "$1" --out "$work/crumble_$2_$3" --set "stage.press.steps=$steps" > "$work/crumble_$2_$3.log" 2>&1
  ns_of "$($py -c 'import json, sys; print(json.load(open(sys.argv[1]))["stages"][0]["seconds"])' \
           "$work/crumble_$2_$3/summary.json")"
}

# LAMMPS and LIGGGHTS: "Loop time of T on 1 procs for N steps with M atoms".
loop_ns() {  # log file
  local t
  t=$(awk '/^Loop time of/ {print $4}' "$1" | tail -1)
  [ -n "$t" ] || { echo "no Loop time in $1" >&2; exit 1; }
  ns_of "$t"
}

declare -A res
report_row() {  # key "code and model" ref_key
  local med
  med=$(median ${res[$1]})
  local ratio=""
  [ -n "$3" ] && ratio=$($py -c "print('%.2f' % ($med / $(median ${res[$3]})))")
  printf '| %s | %s | %s | %s |\n' "$2" "${res[$1]// /, }" "$med" "${ratio:-1}"
}

echo "scene $scene: $balls balls, $(($(wc -l < "$scene/bonds.csv") - 1)) bonds; $steps steps, $runs runs each" >&2
have_peer() { [ "$peers" = 1 ] && command -v "$1" > /dev/null; }
if have_peer lmp; then
  [ -f "$scene/scene.data" ] || $py "$peerdir/lammps/csv2lammps.py" "$scene" "$scene/scene" > "$work/csv2lammps.log"
fi
if have_peer liggghts; then
  [ -f "$scene/scene.lig.data" ] || $py "$peerdir/lammps/csv2liggghts.py" "$scene" "$scene/scene" > "$work/csv2liggghts.log"
fi
add() { res[$1]="${res[$1]:-}${res[$1]:+ }$2"; }  # key value: appends one run's figure
# Interleaved: each round runs every code once, so a change of the machine's load hits all.
for k in $(seq "$runs"); do
  echo "round $k of $runs, load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
  add cb "$(crumble_ns "$scene/scene.toml" bonded "$k")"
  if have_peer yade; then
    yade -j1 -n -x "$peerdir/yade/agglo_triax.py" "$scene" --steps "$steps" --warm 50 > "$work/yade_$k.log" 2>&1
    add yade "$($py -c 'import json, sys
for l in open(sys.argv[1]):
    if l.startswith("YADE-AGG-T: "): print("%.1f" % json.loads(l[12:])["ns_per_particle_step"])' "$work/yade_$k.log")"
  fi
  if have_peer lmp; then
    for mode in yes no; do
      (cd "$work" && lmp -in "$peerdir/lammps/in.agglom" -var scene "$scene/scene" -var nsteps "$steps" \
         -var vtop 0.05 -var bonds "$mode" -log "lammps_${mode}_$k.log" -screen none)
      add "lmp_$mode" "$(loop_ns "$work/lammps_${mode}_$k.log")"
    done
  fi
  add cu "$(crumble_ns "$scene/scene_unbonded.toml" unbonded "$k")"
  if have_peer liggghts; then
    (cd "$work" && liggghts -in "$peerdir/lammps/in.agglom.liggghts" -var scene "$scene/scene" -var nsteps "$steps" \
       -var vtop 0.05 -log "liggghts_$k.log" -screen "liggghts_$k.screen")
    add lig "$(loop_ns "$work/liggghts_$k.log")"
  fi
done

echo "| code and model | ns per ball-step, each run | median | peer / crumble (same case) |"
echo "|---|---|---|---|"
report_row cb "crumble, parallel bonds, energy ledger on" ""
[ -n "${res[yade]:-}" ] && report_row yade "YADE, CohFrictMat bonds with moments, energy on" cb
[ -n "${res[lmp_yes]:-}" ] && report_row lmp_yes "LAMMPS, harmonic bonds + bond/break" cb
report_row cu "crumble, unbonded, energy ledger on" ""
[ -n "${res[lmp_no]:-}" ] && report_row lmp_no "LAMMPS, gran/hooke/history, unbonded" cu
[ -n "${res[lig]:-}" ] && report_row lig "LIGGGHTS, hooke/history, unbonded" cu
exit 0
