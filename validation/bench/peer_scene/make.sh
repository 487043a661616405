#!/bin/sh
# Writes the peer codes' common scene for crumble:
#   make.sh PEERS_DIR DIR [N_AGG=562] [STEPS=2000] [SEED=1]
# PEERS_DIR: the folder of the peer benchmark setup (it holds make_scene.py and the peers'
# decks, yade/ and lammps/). Writes
#   DIR/balls.csv, bonds.csv, box.txt  from PEERS_DIR/make_scene.py (needs python3-numpy)
#   DIR/scene.toml                     bonded ([import] of balls and bonds, parallel bonds)
#   DIR/scene_unbonded.toml            the same balls without bonds
# 562 agglomerates: 28,662 balls, 102,257 bonds (the peers' benchmark scene).
set -eu
usage="usage: $0 PEERS_DIR DIR [N_AGG=562] [STEPS=2000] [SEED=1]
  PEERS_DIR: the folder of the peer benchmark setup, the one holding make_scene.py"
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
peers=$1; dir=$2; n_agg=${3:-562}; steps=${4:-2000}; seed=${5:-1}
[ -f "$peers/make_scene.py" ] || {
  echo "$0: no make_scene.py in '$peers': pass the folder of the peer benchmark setup as PEERS_DIR" >&2
  echo "$usage" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
/usr/bin/python3 -c "import numpy" 2>/dev/null || {
  echo "$0: /usr/bin/python3 lacks numpy: apt-get install -y python3-numpy" >&2; exit 1; }
/usr/bin/python3 "$peers/make_scene.py" "$n_agg" "$dir" "$seed"
box=$(tr -d ' \n' < "$dir/box.txt")
sed -e "s/@BOX@/$box/g" -e "s/@STEPS@/$steps/g" -e 's/ *# bonded$//' -e 's/\( *\)# bonded: /\1# /' \
  "$here/scene.toml.in" > "$dir/scene.toml"
sed -e "s/@BOX@/$box/g" -e "s/@STEPS@/$steps/g" -e '/# bonded/d' \
  "$here/scene.toml.in" > "$dir/scene_unbonded.toml"
echo "$dir/scene.toml, $dir/scene_unbonded.toml: $steps steps, box $box m"
