#!/usr/bin/env python3
"""Two nmenc option sets on many meshes: BD-rate of the second against the first (run by hand).

usage: bench/option_bd_rate.py BUILD "OPTIONS_A" "OPTIONS_B" MESH...
e.g.   bench/option_bd_rate.py build "" "--feature-angle 40" corpus/fandisk.obj ...

Per mesh and option set, nmenc at -q 40, 60 and 80 with --stats; the BD-rate is the mean
difference of log(bytes) over the PSNR range both curves cover (piecewise-linear, 50
points), the H ratio the geometric mean of the finest level's Hausdorff distance B / A
over the three points. Prints one line per mesh, then the median and mean BD-rate and the
H geo-mean (the numbers of the README's feature-angle comparison).
"""
import json, math, os, subprocess, sys, tempfile
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bd_curve import bd
tmp = tempfile.mkdtemp(prefix="option_bd_")
b, A, B = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
def curve(m, extra, tag):
    pts = []
    for q in (40, 60, 80):
        st = os.path.join(tmp, f"{tag}.json")
        r = subprocess.run([f"{b}/nmenc", m, "-o", os.path.join(tmp, f"{tag}.nmsh"), "-f", "-q", str(q), "--stats", st] + extra, capture_output=True, text=True)
        if r.returncode: return None
        d = json.load(open(st)); last = d["levels"][-1]
        pts.append((last["psnr"], math.log(d["bytes"]), last["hausdorff"]))
    return sorted(pts)
rs = []
for m in sys.argv[4:]:
    a = curve(m, A, "a"); c = curve(m, B, "b")
    if not a or not c: print(os.path.basename(m), "fail", flush=True); continue
    r = bd(a, c); h = math.exp(sum(math.log(y[2] / x[2]) for x, y in zip(a, c)) / 3)
    rs.append((r, h))
    print(f"{os.path.basename(m):30s} BD-rate {r:+6.1f} %  H ratio {h:.3f}  A {[(round(p,1), round(math.exp(l))) for p,l,_ in a]}  B {[(round(p,1), round(math.exp(l))) for p,l,_ in c]}", flush=True)
ok = [r for r in rs if not math.isnan(r[0])]
ok.sort()
if ok: print(f"median BD-rate {ok[len(ok)//2][0]:+.1f} %, mean {sum(r for r,_ in ok)/len(ok):+.1f} %, H geo-mean {math.exp(sum(math.log(h) for _,h in ok)/len(ok)):.3f} over {len(ok)}")
