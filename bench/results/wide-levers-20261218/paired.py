import json, sys, statistics as st
d=json.load(open(sys.argv[1]))
S={}
for x in d['series']:
    S[(x['binary'],x['scene'].split('/')[-1].split('.')[0],x['builder'],x['kind'],x['method'])]=x
bins=sorted({k[0] for k in S})
sets=sorted({k[1:4] for k in S})
def med(a): return st.median(a)
print("| set | bin | w8-raycode × w8-stack (median of per-round) | w8-raycode × embree | w8-stack × embree | parent_steps w8-rc | tri_tests w8 | node_visits w8-rc |")
print("|---|---|---|---|---|---|---|---|")
for s in sets:
    for b in bins:
        rc=S.get((b,)+s+('wide8-raycode',)); sk=S.get((b,)+s+('wide8-stack',)); em=S.get((b,)+s+('embree-rtcIntersect1',))
        if not rc: continue
        r1=med([a/c for a,c in zip(sk['seconds'],rc['seconds'])])
        r2=med([a/c for a,c in zip(em['seconds'],rc['seconds'])]) if em else float('nan')
        r3=med([a/c for a,c in zip(em['seconds'],sk['seconds'])]) if em else float('nan')
        print(f"| {' '.join(s)} | {b} | {r1:.3f} | {r2:.3f} | {r3:.3f} | {rc['counters']['parent_steps']:.2f} | {sk['counters']['tri_tests']:.2f} | {rc['counters']['node_visits']:.2f} |")
if len(bins)==2:
    print("\nnew × old per method (median of per-round time ratio old/new):")
    for m in ['wide8-stack','wide8-raycode','wide4-stack','wide4-raycode','stack-dist']:
        rs=[]
        for s in sets:
            n=S.get(('new',)+s+(m,)); o=S.get(('old',)+s+(m,))
            if n and o: rs.append(med([a/c for a,c in zip(o['seconds'],n['seconds'])]))
        if rs:
            g=1
            for r in rs: g*=r
            print(m, 'geomean', round(g**(1/len(rs)),3), [round(r,3) for r in rs])
