#!/usr/bin/env python3
"""Scale inputs for issue 13: a mesh after 1 and 2 rounds of 1-to-4 midpoint subdivision.

usage: bench/make_scale_meshes.py [--input MESH.ply] [--rounds 1 2] [--seed 1] [--noise 0.02] OUTDIR
Writes OUTDIR/<name>x4.ply, OUTDIR/<name>x16.ply (binary little-endian PLY, float32 xyz,
int32 faces). Each new (midpoint) vertex moves by a seeded uniform offset of up to
`noise` x its edge's length per axis, so the finer meshes are not exactly planar inside
each original triangle (a remesher would otherwise see the input's facets). The same
seed gives the same bytes. Input: binary little-endian PLY with float xyz and uchar/int
face lists (the corpus igea.ply); default ../shared/corpus/igea.ply. Pure Python
(no numpy): ~1 min and ~1.5 GB for igea x16. The outputs are scratch, not committed.
"""
import argparse, array, os, random, struct, sys


def read_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    if "format binary_little_endian 1.0" not in header:
        sys.exit(f"make_scale_meshes: error: {path}: only binary little-endian PLY is read")
    nv = nf = 0
    vprops = []
    face_types = None
    elem = None
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == "element":
            elem = w[1]
            if elem == "vertex":
                nv = int(w[2])
            elif elem == "face":
                nf = int(w[2])
        elif w[0] == "property" and elem == "vertex":
            vprops.append((w[1], w[2]))
        elif w[0] == "property" and elem == "face" and w[1] == "list":
            face_types = (w[2], w[3])
    if [p for p in vprops] != [("float", "x"), ("float", "y"), ("float", "z")]:
        sys.exit(f"make_scale_meshes: error: {path}: vertices must be float x y z only")
    if face_types not in (("uchar", "int"), ("uint8", "int32"), ("uchar", "uint"), ("uint8", "uint32")):
        sys.exit(f"make_scale_meshes: error: {path}: faces must be uchar-count int lists")
    pos = array.array("f")
    pos.frombytes(data[end:end + 12 * nv])
    tri = array.array("i")
    off = end + 12 * nv
    rec = struct.Struct("<B3i")
    for i in range(nf):
        n, a, b, c = rec.unpack_from(data, off)
        if n != 3:
            sys.exit(f"make_scale_meshes: error: {path}: face {i} is not a triangle")
        tri.extend((a, b, c))
        off += 13
    return pos, tri


def subdivide(pos, tri, rng, noise):
    """1-to-4 midpoint subdivision; each new vertex gets a seeded offset (edge order is the
    order edges are first met, so the result depends only on the input and the seed)."""
    pos = array.array("f", pos)
    nv = len(pos) // 3
    mid = {}
    out = array.array("i")
    for t in range(0, len(tri), 3):
        a, b, c = tri[t], tri[t + 1], tri[t + 2]
        m = []
        for u, v in ((a, b), (b, c), (c, a)):
            key = u * nv + v if u < v else v * nv + u
            k = mid.get(key)
            if k is None:
                k = len(pos) // 3
                mid[key] = k
                pu, pv = pos[3 * u:3 * u + 3], pos[3 * v:3 * v + 3]
                d = [pv[i] - pu[i] for i in range(3)]
                length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) ** 0.5
                amp = noise * length
                pos.extend(0.5 * (pu[i] + pv[i]) + rng.uniform(-amp, amp) for i in range(3))
            m.append(k)
        ab, bc, ca = m
        out.extend((a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca))
    return pos, out


def write_ply(path, pos, tri):
    nv, nf = len(pos) // 3, len(tri) // 3
    head = (f"ply\nformat binary_little_endian 1.0\ncomment make_scale_meshes.py\n"
            f"element vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {nf}\nproperty list uchar int vertex_indices\nend_header\n")
    rec = struct.Struct("<B3i")
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(head.encode("ascii"))
        f.write(pos.tobytes())
        buf = bytearray(13 * nf)
        for i in range(nf):
            rec.pack_into(buf, 13 * i, 3, tri[3 * i], tri[3 * i + 1], tri[3 * i + 2])
        f.write(buf)
    os.replace(tmp, path)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--input", default=os.path.join(here, "..", "..", "shared", "corpus", "igea.ply"))
    ap.add_argument("--rounds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--noise", type=float, default=0.02, help="offset per axis, fraction of the edge (default 0.02)")
    ap.add_argument("outdir")
    a = ap.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    name = os.path.splitext(os.path.basename(a.input))[0]
    pos, tri = read_ply(a.input)
    rng = random.Random(a.seed)
    for r in range(1, max(a.rounds) + 1):
        pos, tri = subdivide(pos, tri, rng, a.noise)
        if r in a.rounds:
            path = os.path.join(a.outdir, f"{name}x{4 ** r}.ply")
            write_ply(path, pos, tri)
            print(f"{path}: {len(pos) // 3} vertices, {len(tri) // 3} triangles")


if __name__ == "__main__":
    main()
