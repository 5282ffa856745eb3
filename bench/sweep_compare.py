#!/usr/bin/env python3
"""Two nmenc builds on many meshes, alternating per mesh: bytes and CPU time (run by hand).

usage: bench/sweep_compare.py --build build --reference REF_DIR --out cmp.jsonl [--min-vertices N]
                              [--max-vertices N] MESH... [-- NMENC_OPTIONS...]

Per mesh: REF_DIR/nmenc and BUILD/nmenc (in turn first) with the same options (default: nmenc's defaults),
each under /usr/bin/time (CPU = user + system, peak RSS), niced, both with --stats (whose
per-level error measures cost the same for both when they choose the same file); its
rate_control block gives input_base, and from the new build rival_vertex_limit and
encoded_vertices (the finest-level vertices of every trial: the work done). One JSON line per mesh, then a
summary on stdout: files whose bytes differ, total CPU of each build and their ratio, per
group (input as base chosen or not). Alternating per mesh keeps both builds in the same
minute of a shared machine's load; totals over many meshes are what to compare (single
sub-second runs move by +-0.1 s). Used for bench/SCALE.md's perf5 section on the 138 CGAL
meshes (Debian libcgal-demo's data/meshes/*.off).
"""
import argparse, json, os, subprocess, sys, tempfile

BYTES_PER_DB = 1.08  # a pyramid's file per dB at 60-80 dB (codec/encode/encoder.cpp, kBytesPerDb)


def vertex_count(path):
    """Vertices from an OFF/PLY header or OBJ v lines (None if unknown)."""
    with open(path, "rb") as f:
        data = f.read()
    if path.lower().endswith(".obj"):
        return sum(1 for line in data.splitlines() if line.startswith(b"v "))
    text = data[:4096].decode("latin-1")
    if text.startswith("ply"):
        for line in text.splitlines():
            if line.startswith("element vertex"):
                return int(line.split()[2])
        return None
    words = [w for line in text.splitlines() for w in line.split("#")[0].split()]
    if words and words[0].endswith("OFF"):
        words = words[1:]
    try:
        return int(words[0])
    except (IndexError, ValueError):
        return None


def equal_psnr_change(ref, new):
    """Per cent bytes of the new file against the reference's rate-distortion curve at the
    new file's PSNR. Same candidate (base, input as base) and level count: the curve through
    both runs' other measured trials there (log bytes linear in PSNR between the two nearest
    points); otherwise the reference's file carried at BYTES_PER_DB."""
    import math
    same = all(ref.get(k) == new.get(k) for k in ("input_base", "larger_base", "levels"))
    pn = new["psnr"]
    pts = sorted({(p, math.log(b)) for L, p, b in ref.get("trials", []) + new.get("trials", [])
                  if same and L == ref.get("levels") and not (p == pn and b == new["bytes"])})
    if len(pts) >= 2:
        below = [q for q in pts if q[0] <= pn]
        above = [q for q in pts if q[0] > pn]
        a, b = (below[-1], above[0]) if below and above else (pts[:2] if not below else pts[-2:])
        if a[0] != b[0]:
            lb = a[1] + (b[1] - a[1]) * (pn - a[0]) / (b[0] - a[0])
            return 100 * (new["bytes"] / math.exp(lb) - 1)
    carried = ref["bytes"] * BYTES_PER_DB ** (pn - ref["psnr"])
    return 100 * (new["bytes"] / carried - 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--reference", required=True, help="directory of the reference nmenc")
    ap.add_argument("--out", default="sweep_compare.jsonl")
    ap.add_argument("--min-vertices", type=int, default=0)
    ap.add_argument("--max-vertices", type=int, default=0, help="0: no limit")
    ap.add_argument("meshes", nargs="+")
    argv = sys.argv[1:]
    opts = argv[argv.index("--") + 1:] if "--" in argv else []  # nmenc options
    a = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    work = tempfile.mkdtemp(prefix="nmsh-sweep-compare-")

    def run(nmenc, mesh, tag):
        # Both builds write --stats (it measures every level, which costs time: the same
        # work for both as long as they choose the same file).
        dst = os.path.join(work, tag + ".nmsh")
        cmd = ["nice", "/usr/bin/time", "-f", "%U %S %M", nmenc, mesh, "-f", "-o", dst, "--quiet"] + opts
        cmd += ["--stats", os.path.join(work, tag + ".json")]
        p = subprocess.run(cmd, capture_output=True, text=True)
        u, s, kb = p.stderr.strip().splitlines()[-1].split()
        r = {"rc": p.returncode, "bytes": os.path.getsize(dst) if p.returncode == 0 else -1,
             "cpu": float(u) + float(s), "kb": int(kb)}
        if p.returncode == 0:
            rc = json.load(open(os.path.join(work, tag + ".json"))).get("rate_control", {})
            r.update(input_base=rc.get("input_base"), limit=rc.get("rival_vertex_limit", 0),
                     work=rc.get("encoded_vertices"), psnr=rc.get("psnr"), levels=rc.get("levels"),
                     larger_base=rc.get("larger_base"),
                     trials=[(t["levels"], t["psnr"], t["bytes"]) for t in rc.get("trials", [])
                             if not t.get("probe") and "psnr" in t])
        return r

    rows = []
    with open(a.out, "w") as f:
        for mesh in a.meshes:
            v = vertex_count(mesh)
            if v is not None and (v < a.min_vertices or (a.max_vertices and v > a.max_vertices)):
                continue
            name = os.path.splitext(os.path.basename(mesh))[0]
            # The second of two back-to-back runs measured 5-10 % slower here (anchor_dense:
            # either build second), so the order alternates from mesh to mesh.
            if len(rows) % 2 == 0:
                ref = run(os.path.join(a.reference, "nmenc"), mesh, name + ".ref")
                new = run(os.path.join(a.build, "nmenc"), mesh, name + ".new")
            else:
                new = run(os.path.join(a.build, "nmenc"), mesh, name + ".new")
                ref = run(os.path.join(a.reference, "nmenc"), mesh, name + ".ref")
            row = {"mesh": name, "vertices": v, "ref": ref, "new": new}
            rows.append(row)
            f.write(json.dumps(row) + "\n")
            f.flush()
    diff = [r for r in rows if r["ref"]["bytes"] != r["new"]["bytes"] or r["ref"]["rc"] != r["new"]["rc"]]
    print(f"{len(rows)} meshes, {len(diff)} with different bytes or exit status")
    for r in diff:
        line = f"  {r['mesh']}: {r['ref']['bytes']} -> {r['new']['bytes']} bytes (exit {r['ref']['rc']} -> {r['new']['rc']})"
        pr, pn = r["ref"].get("psnr"), r["new"].get("psnr")
        if pr is not None and pn is not None and r["ref"]["bytes"] > 0 and r["new"]["bytes"] > 0:
            line += f", {pr:.2f} -> {pn:.2f} dB; at equal PSNR {equal_psnr_change(r['ref'], r['new']):+.2f} % bytes"
        print(line)
    for label, keep in (("all", lambda r: True), ("input as base", lambda r: r["new"].get("input_base") is True),
                        ("pyramid", lambda r: r["new"].get("input_base") is False)):
        g = [r for r in rows if keep(r)]
        if not g:
            continue
        cr, cn = sum(r["ref"]["cpu"] for r in g), sum(r["new"]["cpu"] for r in g)
        print(f"{label}: {len(g)} meshes, CPU {cr:.1f} s -> {cn:.1f} s ({cn / cr:.2f}x)")


if __name__ == "__main__":
    sys.exit(main())
