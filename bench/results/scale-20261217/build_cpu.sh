#!/usr/bin/env bash
# Build cost as CPU time, which waiting for the shared cores does not inflate: per scene, the
# user+sys seconds of `trace` on an empty ray set (load + build + the stack-dist layout) minus
# those of `rays --width 1 --height 1` (load only), each under /usr/bin/time -v.
# Usage: build_cpu.sh BIN OUTDIR "SPEC:BUILDER ..."
set -u
BIN=$1; OUT=$2; RUNS=$3
mkdir -p "$OUT"
[ -f /tmp/zero_rays.npy ] || python3 -c "import struct,sys; h=b\"{'descr': '<f4', 'fortran_order': False, 'shape': (0, 8), }\"; h=h+b' '*(118-len(h))+b'\n'; open('/tmp/zero_rays.npy','wb').write(b'\x93NUMPY\x01\x00'+struct.pack('<H',len(h))+h)"
for run in $RUNS; do
  spec=${run%:*}; b=${run##*:}; tag=$(echo "$spec" | tr ':' '_')
  [ -f "$OUT/load_$tag.txt" ] || /usr/bin/time -v "$BIN" rays "$spec" --width 1 --height 1 --out /tmp/one_ray.npy > "$OUT/load_$tag.txt" 2>&1
  /usr/bin/time -v "$BIN" trace --scene "$spec" --builder "$b" --rays /tmp/zero_rays.npy --method stack-dist \
    --repeat 1 --stats "$OUT/build_${tag}_$b.json" > "$OUT/build_${tag}_$b.txt" 2>&1
done
