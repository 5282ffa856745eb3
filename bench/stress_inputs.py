#!/usr/bin/env python3
"""Generated hard inputs through nmenc defaults and nmdec (run by hand, prints a table).

usage: bench/stress_inputs.py --build build [--out DIR] [--only NAME,...]

Each case is a shape a user's files contain and the corpus does not: a CAD assembly of
1,500 parts, a terrain, a two-sided sheet, an unwelded triangle soup, a 1000:1 tube,
UV-sphere poles and fan caps of high valence, a 20,000-spoke bipyramid, slivers, a model
1e7 from the origin and one 1e-9 in size. Per case: exit code, seconds, bytes, and the
decoded file's PSNR and Hausdorff distance against the input by nmdist (the decoded
file as nmdec writes it by default, so a writer that loses precision shows here).
"""
import argparse, json, math, os, random, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))


def write_off(path, V, F):
    with open(path, 'w') as o:
        o.write('OFF\n%d %d 0\n' % (len(V), len(F)))
        for v in V:
            o.write('%.17g %.17g %.17g\n' % v)
        for f in F:
            o.write('3 %d %d %d\n' % f)


def icosphere(sub):
    t = (1 + 5 ** .5) / 2
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    V = [tuple(c / math.sqrt(sum(x * x for x in v)) for c in v) for v in V]
    for _ in range(sub):
        mid, nf = {}, []

        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                p = [(V[a][i] + V[b][i]) / 2 for i in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                V.append(tuple(x / n for x in p))
                mid[k] = len(V) - 1
            return mid[k]
        for a, b, c in F:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = nf
    return V, F


def grid_faces(nx, ny):
    F = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a = j * nx + i
            F += [(a, a + 1, a + nx + 1), (a, a + nx + 1, a + nx)]
    return F


def fan_solid(n, h, rfun, bands=1):
    """Extruded outline r(theta) with fan-triangulated caps (a CAD STL's cylinder or gear)."""
    V = [(0, 0, 0), (0, 0, h)]
    for j in range(bands + 1):
        for i in range(n):
            t = 2 * math.pi * i / n
            V.append((rfun(t) * math.cos(t), rfun(t) * math.sin(t), h * j / bands))
    idx = lambda j, i: 2 + j * n + (i % n)
    F = []
    for i in range(n):
        F += [(0, idx(0, i + 1), idx(0, i)), (1, idx(bands, i), idx(bands, i + 1))]
        for j in range(bands):
            a, b, c, d = idx(j, i), idx(j, i + 1), idx(j + 1, i + 1), idx(j + 1, i)
            F += [(a, b, c), (a, c, d)]
    return V, F


def uv_sphere(S, R):
    V = [(0, 0, 1)]
    for j in range(1, R):
        th = math.pi * j / R
        V += [(math.sin(th) * math.cos(2 * math.pi * i / S), math.sin(th) * math.sin(2 * math.pi * i / S), math.cos(th))
              for i in range(S)]
    V.append((0, 0, -1))
    idx = lambda j, i: 1 + (j - 1) * S + (i % S)
    F = [(0, idx(1, i), idx(1, i + 1)) for i in range(S)]
    for j in range(1, R - 1):
        for i in range(S):
            F += [(idx(j, i), idx(j + 1, i), idx(j + 1, i + 1)), (idx(j, i), idx(j + 1, i + 1), idx(j, i + 1))]
    F += [(len(V) - 1, idx(R - 1, i + 1), idx(R - 1, i)) for i in range(S)]
    return V, F


def read_obj(path):
    V, F = [], []
    for line in open(path):
        p = line.split()
        if p and p[0] == 'v':
            V.append(tuple(float(x) for x in p[1:4]))
        elif p and p[0] == 'f':
            idx = [int(x.split('/')[0]) - 1 for x in p[1:]]
            F += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    return V, F


def cases(rng):
    def components():
        bv, bf = icosphere(1)
        V, F = [], []
        for _ in range(1500):
            c = [rng.uniform(0, 40) for _ in range(3)]
            r, o = rng.uniform(0.2, 0.6), len(V)
            V += [(c[0] + r * x, c[1] + r * y, c[2] + r * z) for x, y, z in bv]
            F += [(a + o, b + o, d + o) for a, b, d in bf]
        return V, F

    def terrain():
        n = 300
        V = [(i / (n - 1), j / (n - 1), 0.05 * math.sin(9 * i / (n - 1)) * math.cos(7 * j / (n - 1)) + 0.002 * rng.random())
             for j in range(n) for i in range(n)]
        return V, grid_faces(n, n)

    def double_sided():
        n = 60
        V = [(i / (n - 1), j / (n - 1), 0.1 * math.sin(3 * i / (n - 1))) for j in range(n) for i in range(n)]
        F = grid_faces(n, n)
        return V, F + [(a, c, b) for a, b, c in F]

    def soup():
        sv, sf = icosphere(4)
        V, F = [], []
        for a, b, c in sf:
            F.append((len(V), len(V) + 1, len(V) + 2))
            V += [sv[a], sv[b], sv[c]]
        return V, F

    def tube():
        nu, nv = 12, 2000
        V = [(0.01 * math.cos(2 * math.pi * i / nu), 0.01 * math.sin(2 * math.pi * i / nu), 10 * j / (nv - 1))
             for j in range(nv) for i in range(nu)]
        F = []
        for j in range(nv - 1):
            for i in range(nu):
                a, b = j * nu + i, j * nu + (i + 1) % nu
                F += [(a, b, b + nu), (a, b + nu, a + nu)]
        return V, F

    def triangles():
        V, F = [], []
        for _ in range(10000):
            c = [rng.uniform(0, 10) for _ in range(3)]
            F.append((len(V), len(V) + 1, len(V) + 2))
            V += [tuple(c[j] + rng.uniform(-0.1, 0.1) for j in range(3)) for _ in range(3)]
        return V, F

    def bipyramid():
        n = 4000
        V = [(0, 0, 1), (0, 0, -1)] + [(math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n), 0) for i in range(n)]
        F = []
        for i in range(n):
            a, b = 2 + i, 2 + (i + 1) % n
            F += [(0, a, b), (1, b, a)]
        return V, F

    def slivers():
        nx, ny = 2000, 20
        V = [(i / (nx - 1) * 0.01, j / (ny - 1) * 10, 0.001 * math.sin(j)) for j in range(ny) for i in range(nx)]
        return V, grid_faces(nx, ny)

    fandisk = os.path.join(HERE, '..', 'corpus', 'fandisk.obj')

    def moved(offset, scale):
        V, F = read_obj(fandisk)
        return [tuple(x * scale + o for x, o in zip(v, offset)) for v in V], F

    return [
        ('components1500', components),
        ('terrain300', terrain),
        ('double_sided', double_sided),
        ('unwelded_soup', soup),
        ('tube_1000to1', tube),
        ('isolated_triangles', triangles),
        ('uv_sphere_128', lambda: uv_sphere(128, 64)),
        ('cylinder_fan_1024', lambda: fan_solid(1024, 3.0, lambda t: 1.0)),
        ('gear_fan_720', lambda: fan_solid(720, 0.3, lambda t: 1.08 if math.sin(24 * t) > 0 else 1.0)),
        ('bipyramid_4000', bipyramid),
        ('sliver_sheet', slivers),
        ('fandisk_far', lambda: moved((1e7, -3e6, 5e5), 1.0)),
        ('fandisk_tiny', lambda: moved((0, 0, 0), 1e-9)),
    ]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', default='build')
    ap.add_argument('--out', default='/tmp/nmsh_stress')
    ap.add_argument('--only', default='')
    ap.add_argument('--timeout', type=int, default=900)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    only = set(x for x in a.only.split(',') if x)
    rng = random.Random(7)
    print('| case | V | exit | seconds | bytes | PSNR dB | Hausdorff % diag | message |')
    print('|---|---:|---:|---:|---:|---:|---:|---|')
    for name, make in cases(rng):
        if only and name not in only:
            continue
        V, F = make()
        src = os.path.join(a.out, name + '.off')
        write_off(src, V, F)
        nm, dec = os.path.join(a.out, name + '.nmsh'), os.path.join(a.out, name + '.ply')
        t = time.time()
        try:
            p = subprocess.run([os.path.join(a.build, 'nmenc'), src, '-o', nm, '-f'], capture_output=True, text=True,
                               timeout=a.timeout)
            lines = p.stderr.strip().splitlines()
            # The repairs on success, the error otherwise.
            msg = '; '.join(l.replace('nmenc: repaired: ', '') for l in lines if 'repaired' in l) if p.returncode == 0 \
                else (lines or [''])[-1]
            rc = p.returncode
        except subprocess.TimeoutExpired:
            rc, msg = 124, 'timeout'
        secs = time.time() - t
        size = psnr = haus = ''
        if rc == 0:
            subprocess.run([os.path.join(a.build, 'nmdec'), nm, '-o', dec, '-f', '--quiet'], check=True)
            d = json.loads(subprocess.run([os.path.join(a.build, 'nmdist'), src, dec, '--samples', '200000', '--json'],
                                          capture_output=True, text=True, check=True).stdout)
            size = os.path.getsize(nm)
            psnr = '%.2f' % d['psnr'] if d['psnr'] is not None else 'inf'
            haus = '%.4f' % (100 * d['hausdorff'])
        print('| %s | %d | %d | %.1f | %s | %s | %s | %s |' % (name, len(V), rc, secs, size, psnr, haus,
                                                             msg.replace('|', '/')[:120]))
        sys.stdout.flush()


if __name__ == '__main__':
    main()
