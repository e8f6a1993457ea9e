#!/usr/bin/env bash
# CPU time per trace (user seconds, /usr/bin/time), old and new binaries alternated (old: the work
# tree with HEAD's version of every file the change touches):
# (U(repeat 21) - U(repeat 1)) / 20 per method and ray set, single thread, Sponza SAH. CPU time,
# unlike wall time, does not count the time a process waits for the two cores shared with
# other jobs. Usage: ab_cpu.sh OLD NEW OUTDIR ROUNDS
set -u
OLD=$1; NEW=$2; OUT=$3; ROUNDS=${4:-2}
S=/work/shared/scenes/dabrovic_sponza.obj.gz
mkdir -p "$OUT"
for kind in primary diffuse; do
  [ -f "$OUT/rays_$kind.npy" ] || RAYCODE_CACHE=/tmp/rc_cache_new "$NEW" rays "$S" --kind $kind \
    --width 256 --height 256 --out "$OUT/rays_$kind.npy" > /dev/null
done
echo "round kind method binary repeat user_s" > "$OUT/cpu.txt"
for r in $(seq 1 "$ROUNDS"); do
  for kind in primary diffuse; do
    for m in stack-dist stack-axis raycode-axis raycode-geo hapala raycode-trail dist-trail dist-trail-short raycode-sib; do
      for v in old new; do
        bin=$OLD; [ "$v" = new ] && bin=$NEW
        for rep in 1 21; do
          u=$( { RAYCODE_CACHE=/tmp/rc_cache_$v /usr/bin/time -f "%U" "$bin" trace --scene "$S" \
                 --rays "$OUT/rays_$kind.npy" --method $m --threads 1 --repeat $rep > /dev/null; } 2>&1 | tail -1)
          echo "$r $kind $m $v $rep $u" >> "$OUT/cpu.txt"
        done
      done
    done
  done
done
