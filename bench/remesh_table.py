#!/usr/bin/env python3
"""Remesher figures for issue 4: every mesh x {INM, VNM, VVM}, finest level and per level.

usage: bench/remesh_table.py [--build DIR] [--levels N] [--samples N] [MESH ...]
Default meshes: ../shared/corpus/* when present, else corpus/*, plus zone-sphere:6.
Prints markdown tables (finest level per mesh and method; per-level errors) and the
paper's targets: VNM/INM RMS ratio (median), VNM/VVM, non-normal %, volume error ratio.
"""
import argparse, glob, json, os, statistics, subprocess, sys, tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--build", default="build")
ap.add_argument("--levels", type=int, default=0)
ap.add_argument("--samples", type=int, default=300000)
ap.add_argument("meshes", nargs="*")
a = ap.parse_args()
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
meshes = a.meshes
if not meshes:
    shared = os.path.join(root, "..", "shared", "corpus")
    src = shared if os.path.isdir(shared) else os.path.join(root, "corpus")
    meshes = sorted(p for p in glob.glob(os.path.join(src, "*")) if p.endswith((".ply", ".obj", ".off", ".stl")))
    meshes.append("zone-sphere:6")

tool = os.path.join(a.build, "nmremesh")
METHODS = ("inm", "vnm", "vvm", "vnm1")
rows, per_level = [], []
tmp = tempfile.mkdtemp()
for m in meshes:
    name = os.path.basename(m)
    res = {}
    for method in METHODS:
        stats = os.path.join(tmp, f"{name}.{method}.json")
        cmd = [tool, m, "--method", method.rstrip("1"), "--stats", stats, "--quiet", "--samples", str(a.samples)]
        if method == "vnm1":  # nmenc's configuration: VNM on the finest level, INM below
            cmd += ["--vnm-levels", "1"]
        if a.levels:
            cmd += ["--levels", str(a.levels)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print(f"{name} {method}: FAILED: {p.stderr.strip()}", file=sys.stderr)
            continue
        res[method] = json.load(open(stats))
        print(f"{name} {method}: done", file=sys.stderr)
    if not res:
        continue
    rows.append((name, res))

def pct(x):
    return f"{100 * x:.4f}"

print("| mesh | V in | base | L | method | V out | non-normal | % | RMS % | Hausdorff % | volume % | remesh s |")
print("|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|")
ratios_inm, ratios_vvm, nn_pct, vol_ratio = [], [], [], []
for name, res in rows:
    for method in METHODS:
        if method not in res:
            continue
        d = res[method]
        f = d["levels"][-1]
        print(f"| {name} | {d['input_vertices']} | {d['base_vertices']} | {len(d['levels']) - 1} | {method} | {f['vertices']} | "
              f"{f['non_normal']} | {100 * f['non_normal'] / f['vertices']:.2f} | {pct(f['rms'])} | {pct(f['hausdorff'])} | "
              f"{f['volume_percent']:.3f} | {d['remesh_seconds']:.2f} |")
    if "inm" in res and "vnm" in res:
        ratios_inm.append(res["vnm"]["levels"][-1]["rms"] / res["inm"]["levels"][-1]["rms"])
        nn_pct.append((name, 100 * res["vnm"]["levels"][-1]["non_normal"] / res["vnm"]["levels"][-1]["vertices"]))
        vi = abs(res["inm"]["levels"][-1]["volume_percent"] - 100)
        vv = abs(res["vnm"]["levels"][-1]["volume_percent"] - 100)
        vol_ratio.append((name, vv / vi if vi > 0 else float("nan")))
    if "vvm" in res and "vnm" in res:
        ratios_vvm.append(res["vnm"]["levels"][-1]["rms"] / res["vvm"]["levels"][-1]["rms"])

print()
if ratios_inm:
    print(f"VNM/INM finest-level RMS: median {statistics.median(ratios_inm):.3f} (target <= 0.75); "
          f"per mesh {', '.join(f'{r:.2f}' for r in ratios_inm)}")
if ratios_vvm:
    print(f"VNM/VVM finest-level RMS: median {statistics.median(ratios_vvm):.3f} (target <= 1.15)")
if nn_pct:
    print("VNM non-normal % at the finest level: " + ", ".join(f"{n} {p:.2f}" for n, p in nn_pct))
nn1 = [(name, 100 * r["vnm1"]["levels"][-1]["non_normal"] / r["vnm1"]["levels"][-1]["vertices"],
        r["vnm1"]["levels"][-1]["rms"] / r["inm"]["levels"][-1]["rms"]) for name, r in rows if "vnm1" in r and "inm" in r]
if nn1:
    print("vnm1 (VNM on the finest level only, nmenc's default) non-normal % and RMS / INM's: " +
          ", ".join(f"{n} {p:.2f} ({q:.2f})" for n, p, q in nn1))
    print(f"vnm1/INM finest-level RMS: median {statistics.median(q for _, _, q in nn1):.3f}; vnm1/VVM: median "
          f"{statistics.median(r['vnm1']['levels'][-1]['rms'] / r['vvm']['levels'][-1]['rms'] for _, r in rows if 'vnm1' in r and 'vvm' in r):.3f}")
    def vol_err(d):
        return abs(d["levels"][-1]["volume_percent"] - 100)
    print("vnm1/INM volume error ratio: " + ", ".join(
        f"{name} {vol_err(r['vnm1']) / vol_err(r['inm']):.2f}" for name, r in rows
        if "vnm1" in r and "inm" in r and vol_err(r["inm"]) > 0))
if vol_ratio:
    print("VNM/INM volume error ratio (closed meshes; target <= 0.5): " + ", ".join(f"{n} {r:.2f}" for n, r in vol_ratio))

print("\nPer level (RMS % of bbox diagonal, INM / VNM / VVM):\n")
for name, res in rows:
    if not all(m in res for m in ("inm", "vnm", "vvm")):
        continue
    print(f"{name}: " + "; ".join(
        f"L{l['level']} {pct(res['inm']['levels'][i]['rms'])} / {pct(res['vnm']['levels'][i]['rms'])} / {pct(res['vvm']['levels'][i]['rms'])}"
        for i, l in enumerate(res["vnm"]["levels"]) if i > 0))
