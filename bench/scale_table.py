#!/usr/bin/env python3
"""Scale table for issue 13: nmenc (defaults) against draco_encoder -qp 11 -cl 10, same run.

usage: bench/scale_table.py [--build DIR] [--reference DIR] [--scratch DIR] [--no-x16] [--samples N] [--threads N] [MESH ...]
Default meshes: horse and igea from ../shared/corpus, igea x4 and x16 from --scratch
(made there by bench/make_scale_meshes.py when missing). One encoder at a time; per
run: wall time, CPU time and peak memory (/usr/bin/time -v), bytes, PSNR of the decoded mesh
against the input (build/nmdist, --no-validate so Draco's degenerate faces are
measured too). Prints a markdown table, the nmenc/Draco time ratios and the growth
of nmenc's time from igea x1 to x16. --reference DIR also runs DIR/nmenc (an older
build, decoded with --build's nmdec) on each mesh right after the current one, so old and
new are compared in the same minute. CPU s is user + system time (on a loaded machine
wall time says more about the others' load). Long (x16: minutes and GBs): run it niced, alone.
"""
import argparse, os, re, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--build", default=os.path.join(root, "build"))
ap.add_argument("--reference", help="directory of an older nmenc to run alongside (same run)")
ap.add_argument("--scratch", default="/tmp/nmsh-scale")
ap.add_argument("--no-x16", action="store_true", help="skip igea x16")
ap.add_argument("--samples", type=int, default=1000000, help="nmdist area samples (default 1000000)")
ap.add_argument("--threads", type=int, default=0, help="nmenc/nmdist --threads (default 0 = every core)")
ap.add_argument("meshes", nargs="*")
a = ap.parse_args()

shared = os.path.join(root, "..", "shared", "corpus")
meshes = a.meshes
if not meshes:
    x4, x16 = os.path.join(a.scratch, "igeax4.ply"), os.path.join(a.scratch, "igeax16.ply")
    if not (os.path.exists(x4) and os.path.exists(x16)):
        subprocess.run([sys.executable, os.path.join(here, "make_scale_meshes.py"), a.scratch], check=True)
    meshes = [os.path.join(shared, "horse.ply"), os.path.join(shared, "igea.ply"), x4] + ([] if a.no_x16 else [x16])


def timed(cmd):
    """Runs cmd under /usr/bin/time -v: (seconds, peak bytes, CPU seconds); exits on failure."""
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"scale_table: error: {' '.join(cmd)} failed: {p.stderr.strip().splitlines()[-1:]}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    parts = [float(x) for x in wall.split(":")]
    secs = sum(x * 60 ** i for i, x in enumerate(reversed(parts)))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) * 1024
    cpu = sum(float(re.search(rf"{k} time \(seconds\): (\S+)", p.stderr).group(1)) for k in ("User", "System"))
    return secs, rss, cpu


def psnr(ref, mesh):
    p = subprocess.run([os.path.join(a.build, "nmdist"), ref, mesh, "--json", "--no-validate", "--quiet",
                        "--samples", str(a.samples), "--threads", str(a.threads)], capture_output=True, text=True)
    if p.returncode != 0:
        return float("nan")
    m = re.search(r'"psnr":\s*([-0-9.eE+]+|null)', p.stdout)
    return float("inf") if not m or m.group(1) == "null" else float(m.group(1))


def vertex_count(path):
    """Input vertices from the file's header (PLY, OFF) or its v lines (OBJ)."""
    with open(path, "rb") as f:
        data = f.read()
    head = data[:4096].decode("latin-1")
    m = re.search(r"element vertex (\d+)", head)
    if m:
        return int(m.group(1))
    if path.lower().endswith(".off"):
        words = [w for line in head.splitlines() if not line.startswith("#") for w in line.split()]
        return int(words[1]) if words and words[0] == "OFF" else int(words[0])
    return sum(1 for line in data.splitlines() if line.startswith(b"v "))


tmp = tempfile.mkdtemp(prefix="scale_table.")
rows = []
for mesh in meshes:
    name = os.path.splitext(os.path.basename(mesh))[0]
    V = vertex_count(mesh)
    drc, drc_ply = os.path.join(tmp, name + ".drc"), os.path.join(tmp, name + ".drc.ply")
    t, mem, cpu = timed(["draco_encoder", "-i", mesh, "-o", drc, "-qp", "11", "-cl", "10"])
    subprocess.run(["draco_decoder", "-i", drc, "-o", drc_ply], check=True, capture_output=True)
    rows.append(dict(mesh=name, V=V, codec="draco -qp 11 -cl 10", s=t, cpu=cpu, mem=mem, bytes=os.path.getsize(drc),
                     psnr=psnr(mesh, drc_ply)))
    print(f"scale_table: {name}: draco {t:.1f} s", file=sys.stderr)
    os.remove(drc_ply)
    encoders = [("nmenc (defaults)", a.build)] + ([("nmenc, reference build", a.reference)] if a.reference else [])
    for label, bindir in encoders:
        nm, nm_ply = os.path.join(tmp, name + ".nmsh"), os.path.join(tmp, name + ".nmsh.ply")
        t, mem, cpu = timed([os.path.join(bindir, "nmenc"), mesh, "-o", nm, "-f", "--quiet", "--threads", str(a.threads)])
        subprocess.run([os.path.join(a.build, "nmdec"), nm, "-o", nm_ply, "--quiet"], check=True, capture_output=True)
        rows.append(dict(mesh=name, V=V, codec=label, s=t, cpu=cpu, mem=mem, bytes=os.path.getsize(nm),
                         psnr=psnr(mesh, nm_ply)))
        print(f"scale_table: {name}: {label} {t:.1f} s", file=sys.stderr)
        os.remove(nm_ply)

print("| mesh | input V | codec | time s | CPU s | peak MB | KB / input V | bytes | PSNR dB | time / Draco | CPU / Draco |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    draco = next(d for d in rows if d["mesh"] == r["mesh"] and d["codec"].startswith("draco"))
    print(f"| {r['mesh']} | {r['V']} | {r['codec']} | {r['s']:.1f} | {r['cpu']:.1f} | {r['mem'] / 2**20:.0f} | "
          f"{r['mem'] / 1024 / max(r['V'], 1):.2f} | {r['bytes']} | {r['psnr']:.1f} | {r['s'] / max(draco['s'], 1e-9):.1f}x | "
          f"{r['cpu'] / max(draco['cpu'], 1e-9):.1f}x |")
nm = {r["mesh"]: r for r in rows if r["codec"] == "nmenc (defaults)"}
if "igea" in nm and "igeax16" in nm:
    print(f"\nnmenc time growth igea x1 -> x16: {nm['igeax16']['s'] / nm['igea']['s']:.1f}x "
          f"(input {nm['igeax16']['V'] / nm['igea']['V']:.1f}x)")
if "igea" in nm and "igeax4" in nm:
    print(f"nmenc time growth igea x1 -> x4: {nm['igeax4']['s'] / nm['igea']['s']:.1f}x")
