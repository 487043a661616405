#!/bin/sh
# Writes the peer codes' common scene for crumble: make.sh DIR [N_AGG=562] [STEPS=2000] [SEED=1]
#   DIR/balls.csv, bonds.csv, box.txt  from /work/shared/peers/make_scene.py (needs python3-numpy)
#   DIR/scene.toml                     bonded ([import] of balls and bonds, parallel bonds)
#   DIR/scene_unbonded.toml            the same balls without bonds
# 562 agglomerates: 28,662 balls, 102,257 bonds (the peers' benchmark scene).
set -eu
[ $# -ge 1 ] || { echo "usage: $0 DIR [N_AGG=562] [STEPS=2000] [SEED=1]" >&2; exit 2; }
dir=$1; n_agg=${2:-562}; steps=${3:-2000}; seed=${4:-1}
here=$(cd "$(dirname "$0")" && pwd)
/usr/bin/python3 -c "import numpy" 2>/dev/null || {
  echo "$0: /usr/bin/python3 lacks numpy: apt-get install -y python3-numpy" >&2; exit 1; }
/usr/bin/python3 /work/shared/peers/make_scene.py "$n_agg" "$dir" "$seed"
box=$(tr -d ' \n' < "$dir/box.txt")
sed -e "s/@BOX@/$box/g" -e "s/@STEPS@/$steps/g" -e 's/ *# bonded$//' -e 's/\( *\)# bonded: /\1# /' \
  "$here/scene.toml.in" > "$dir/scene.toml"
sed -e "s/@BOX@/$box/g" -e "s/@STEPS@/$steps/g" -e '/# bonded/d' \
  "$here/scene.toml.in" > "$dir/scene_unbonded.toml"
echo "$dir/scene.toml, $dir/scene_unbonded.toml: $steps steps, box $box m"
