#!/usr/bin/env python3
"""Two nmenc builds, the same options, on many meshes: BD-rate of the second against the first.

usage: bench/perf15/build_bd_rate.py NMENC_A NMENC_B "OPTIONS" MESH...
       (QS="35 40 45" in the environment: those -q points instead of 40 60 80)

bench/option_bd_rate.py's method with two binaries instead of two option sets: per mesh
and build, nmenc at -q 40, 60 and 80 with --stats; the BD-rate is the mean difference of
log(bytes) over the PSNR range both curves cover (piecewise-linear, 50 points), the H ratio
the geometric mean of the finest level's Hausdorff distance B / A over the three points.
Also counts the points whose streams are byte-identical. Prints one line per mesh, then the
median, mean and worst BD-rate.
"""
import filecmp, json, math, os, subprocess, sys, tempfile
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from bd_curve import bd
tmp = tempfile.mkdtemp(prefix="build_bd_")
A, B, opts = sys.argv[1], sys.argv[2], sys.argv[3].split()
same = total = 0
QS = [int(q) for q in os.environ.get("QS", "40 60 80").split()]
def curve(nmenc, m, tag):
    pts = []
    for q in QS:
        st = os.path.join(tmp, f"{tag}{q}.json")
        r = subprocess.run([nmenc, m, "-o", os.path.join(tmp, f"{tag}{q}.nmsh"), "-f", "-q", str(q), "--stats", st] + opts, capture_output=True, text=True)
        if r.returncode: return None
        d = json.load(open(st)); last = d["levels"][-1]
        pts.append((last["psnr"], math.log(d["bytes"]), last["hausdorff"]))
    return sorted(pts)
rs = []
for m in sys.argv[4:]:
    a = curve(A, m, "a"); c = curve(B, m, "b")
    if not a or not c: print(os.path.basename(m), "fail", flush=True); continue
    ident = sum(filecmp.cmp(os.path.join(tmp, f"a{q}.nmsh"), os.path.join(tmp, f"b{q}.nmsh"), shallow=False) for q in QS)
    same += ident; total += len(QS)
    r = bd(a, c); h = math.exp(sum(math.log(y[2] / x[2]) for x, y in zip(a, c)) / len(QS))
    rs.append((r, h, os.path.basename(m)))
    print(f"{os.path.basename(m):30s} BD-rate {r:+6.2f} %  H ratio {h:.3f}  same {ident}/{len(QS)}  A {[(round(p,2), round(math.exp(l))) for p,l,_ in a]}  B {[(round(p,2), round(math.exp(l))) for p,l,_ in c]}", flush=True)
ok = sorted(r for r in rs if not math.isnan(r[0]))
if ok:
    print(f"median BD-rate {ok[len(ok)//2][0]:+.2f} % (lower middle {ok[(len(ok)-1)//2][0]:+.2f}), mean {sum(r[0] for r in ok)/len(ok):+.2f} %, "
          f"best {ok[0][0]:+.2f} % ({ok[0][2]}), worst {ok[-1][0]:+.2f} % ({ok[-1][2]}), H geo-mean {math.exp(sum(math.log(r[1]) for r in ok)/len(ok)):.3f} over {len(ok)}; "
          f"{same}/{total} streams identical")
