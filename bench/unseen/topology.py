#!/usr/bin/env python3
"""Input topology of a mesh file, independent of nmsh's reader (pure Python, run by hand).

Welds exactly equal positions (STL stores one copy per corner), drops faces that repeat an
index, then counts: vertices, faces, components, boundary edges and loops, non-manifold edges
(3+ faces), Euler characteristic and genus (only when every edge has 1 or 2 faces).
usage: bench/unseen/topology.py MESH  -> one JSON line
"""
import json, struct, sys


def read_off(path):
    """OFF with polygon faces; per-face colours after the indices are skipped (geomview writes them)."""
    lines = [l.split('#')[0].split() for l in open(path, errors='replace')]
    lines = [l for l in lines if l]
    head = lines[0]
    rest = head[1:] if len(head) > 1 else lines[1]
    i = 1 if len(head) > 1 else 2
    nv, nf = int(rest[0]), int(rest[1])
    P = [tuple(map(float, lines[i + k][:3])) for k in range(nv)]
    F = []
    for l in lines[i + nv:i + nv + nf]:
        n = int(l[0]); F.append([int(x) for x in l[1:1 + n]])
    return P, F


def read_obj(path):
    P, F = [], []
    for line in open(path, errors='replace'):
        s = line.split()
        if not s:
            continue
        if s[0] == 'v':
            P.append(tuple(map(float, s[1:4])))
        elif s[0] == 'f':
            idx = []
            for t in s[1:]:
                k = int(t.split('/')[0])
                idx.append(k - 1 if k > 0 else len(P) + k)
            F.append(idx)
    return P, F


def read_stl(path):
    data = open(path, 'rb').read()
    P, F = [], []
    if len(data) >= 84:
        n = struct.unpack_from('<I', data, 80)[0]
        if 84 + 50 * n == len(data):
            for k in range(n):
                v = struct.unpack_from('<12f', data, 84 + 50 * k)
                b = len(P)
                P += [v[3:6], v[6:9], v[9:12]]
                F.append([b, b + 1, b + 2])
            return P, F
    cur = []
    for line in data.decode(errors='replace').splitlines():
        s = line.split()
        if s and s[0] == 'vertex':
            cur.append(tuple(map(float, s[1:4])))
        elif s and s[0] == 'endfacet':
            b = len(P); P += cur; F.append(list(range(b, b + len(cur)))); cur = []
    return P, F


def read_ply(path):
    data = open(path, 'rb').read()
    end = data.index(b'end_header') + len(b'end_header')
    while data[end:end + 1] in (b'\r', b'\n'):
        end += 1
        if data[end - 1:end] == b'\n':
            break
    header = data[:end].decode().splitlines()
    fmt = header[1].split()[1]
    elems = []
    for l in header:
        s = l.split()
        if s and s[0] == 'element':
            elems.append([s[1], int(s[2]), []])
        elif s and s[0] == 'property':
            elems[-1][2].append(s[1:])
    P, F = [], []
    if fmt == 'ascii':
        lines = data[end:].decode().split('\n')
        li = 0
        for name, n, props in elems:
            for _ in range(n):
                s = lines[li].split(); li += 1
                if name == 'vertex':
                    P.append(tuple(map(float, s[:3])))
                elif name == 'face':
                    c = int(s[0]); F.append([int(x) for x in s[1:1 + c]])
        return P, F
    raise SystemExit('binary PLY not needed by this set: ' + path)


def topology(path):
    ext = path.lower().rsplit('.', 1)[-1]
    P, F = {'off': read_off, 'obj': read_obj, 'stl': read_stl, 'ply': read_ply}[ext](path)
    weld, idmap = {}, []
    for p in P:
        idmap.append(weld.setdefault(p, len(weld)))
    tris = []
    for f in F:
        g = [idmap[i] for i in f]
        for k in range(1, len(g) - 1):  # fan, as the readers do
            t = (g[0], g[k], g[k + 1])
            if len(set(t)) == 3:
                tris.append(t)
    parent = list(range(len(weld)))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]; a = parent[a]
        return a
    edges = {}
    used = set()
    for t in tris:
        used.update(t)
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            k = (a, b) if a < b else (b, a)
            edges[k] = edges.get(k, 0) + 1
        ra, rb, rc = find(t[0]), find(t[1]), find(t[2])
        parent[rb] = ra; parent[find(rc)] = ra
    comps = len({find(v) for v in used})
    bnd = [k for k, c in edges.items() if c == 1]
    nm = sum(1 for c in edges.values() if c > 2)
    bp = {v: v for e in bnd for v in e}

    def bfind(a):
        while bp[a] != a:
            bp[a] = bp[bp[a]]; a = bp[a]
        return a
    for a, b in bnd:
        bp[bfind(a)] = bfind(b)
    loops = len({bfind(v) for v in bp})
    V, E, Fn = len(used), len(edges), len(tris)
    chi = V - E + Fn
    genus = (2 * comps - chi - loops) / 2 if nm == 0 else None
    return dict(file_vertices=len(P), vertices=V, faces=Fn, components=comps, boundary_edges=len(bnd),
                boundary_loops=loops, nonmanifold_edges=nm, euler=chi,
                genus=(int(genus) if genus is not None and genus == int(genus) else genus))


if __name__ == '__main__':
    print(json.dumps(topology(sys.argv[1])))
