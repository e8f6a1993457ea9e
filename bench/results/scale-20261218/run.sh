#!/bin/bash
# usage: run.sh BIN LABEL SIZES...
BIN=$1; LABEL=$2; shift 2
D=${OUT_DIR:-/tmp/raycode-scale}; mkdir -p $D
[ -f $D/rays.npy ] || $BIN rays proc:soup:1000000 --kind primary --width 64 --height 64 --out $D/rays.npy >/dev/null
for n in "$@"; do
  /usr/bin/time -v $BIN trace --scene proc:soup:$n --rays $D/rays.npy --method wide8-stack --repeat 1 --threads 0 --out $D/h_${LABEL}_$n.npy --stats $D/s_${LABEL}_$n.json > $D/o_${LABEL}_$n.txt 2> $D/t_${LABEL}_$n.txt
  rss=$(grep "Maximum resident" $D/t_${LABEL}_$n.txt | awk '{print $NF}')
  el=$(grep "Elapsed" $D/t_${LABEL}_$n.txt | awk '{print $NF}')
  bms=$(python3 -c "import json;j=json.load(open('$D/s_${LABEL}_$n.json'));print(j['build_ms'], j.get('collapse_ms'))")
  echo "$LABEL $n rss_kb=$rss elapsed=$el build_ms,collapse_ms=$bms B/tri=$(python3 -c "print(round($rss*1024/$n,1))")"
done
