#!/bin/bash
B=${RAYCODE_BIN:-build/release/bin/raycode}
S=/work/shared/scenes
for sc in dabrovic_sponza.obj.gz conference.obj.gz stanford_dragon_vrip.ply.gz; do
 for b in sah sbvh; do
  for t in 1 2; do
   if [ $t = 1 ]; then pre="taskset -c 0"; else pre=""; fi
   $pre $B bench $S/$sc --builder $b --methods wide8-stack --kinds primary --width 8 --height 8 --repeat 1 --threads-list 1 --json /tmp/bt_${sc%%.*}_${b}_$t.json > /dev/null 2>&1
   python3 - <<PY
import json
j=json.load(open('/tmp/bt_${sc%%.*}_${b}_$t.json'))
r={x['method']:x for x in j['results']}
w=r['wide8-stack']
print("${sc%%.*}", "$b", "threads=$t", "raycode build_ms=%.0f collapse_ms=%.0f total=%.0f" % (w['build_ms'], w['collapse_ms'], w['build_ms']+w['collapse_ms']),
      "embree-default=%.0f embree-high=%.0f" % (r['embree-default']['build_ms'], r['embree-high']['build_ms']))
PY
  done
 done
done
