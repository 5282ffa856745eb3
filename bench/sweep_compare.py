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
                     work=rc.get("encoded_vertices"))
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
        print(f"  {r['mesh']}: {r['ref']['bytes']} -> {r['new']['bytes']} bytes (exit {r['ref']['rc']} -> {r['new']['rc']})")
    for label, keep in (("all", lambda r: True), ("input as base", lambda r: r["new"].get("input_base") is True),
                        ("pyramid", lambda r: r["new"].get("input_base") is False)):
        g = [r for r in rows if keep(r)]
        if not g:
            continue
        cr, cn = sum(r["ref"]["cpu"] for r in g), sum(r["new"]["cpu"] for r in g)
        print(f"{label}: {len(g)} meshes, CPU {cr:.1f} s -> {cn:.1f} s ({cn / cr:.2f}x)")


if __name__ == "__main__":
    sys.exit(main())
