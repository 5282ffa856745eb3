#!/usr/bin/env python3
"""nmenc defaults on many meshes against a Draco curve at the same PSNR (run by hand).

usage: bench/unseen_sweep.py --build build --out sweep.jsonl MESH...

Per mesh: nmenc -q 60 (exit code, bytes), nmdec, PSNR by nmdist against the input; Draco
-cl 10 at -qp 7..14 (OFF inputs converted to OBJ for draco_encoder); Draco's bytes at
nmsh's PSNR by log-linear interpolation; one JSON line per mesh and a summary at the end.
Used for the README's 138-mesh CGAL sweep (Debian libcgal-demo's data/meshes/*.off).
"""
import argparse, json, math, os, statistics, subprocess, sys, tempfile, time


def run(cmd, timeout=600):
    t = time.time()
    try:
        p = subprocess.run(['nice'] + cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t
    except subprocess.TimeoutExpired:
        return 124, '', 'timeout', time.time() - t


def off_to_obj(src, dst):
    toks = []
    for line in open(src):
        line = line.split('#')[0].strip()
        if line:
            toks += line.split()
    if not toks or not toks[0].startswith('OFF'):
        return False
    nv, nf = int(toks[1]), int(toks[2])
    i = 4
    with open(dst, 'w') as o:
        for _ in range(nv):
            o.write('v %s %s %s\n' % tuple(toks[i:i + 3]))
            i += 3
        for _ in range(nf):
            n = int(toks[i])
            idx = [int(x) + 1 for x in toks[i + 1:i + 1 + n]]
            i += 1 + n
            for k in range(1, n - 1):
                o.write('f %d %d %d\n' % (idx[0], idx[k], idx[k + 1]))
    return True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', default='build')
    ap.add_argument('--out', default='sweep.jsonl')
    ap.add_argument('meshes', nargs='+')
    a = ap.parse_args()
    B = a.build
    work = tempfile.mkdtemp(prefix='nmsh-sweep-')

    def psnr(ref, mesh):
        rc, o, _, _ = run([B + '/nmdist', ref, mesh, '--samples', '200000', '--json'])
        if rc:
            return None
        p = json.loads(o)['psnr']
        return 200.0 if p is None else p

    rows = []
    with open(a.out, 'w') as out:
        for f in a.meshes:
            name = os.path.splitext(os.path.basename(f))[0]
            w = os.path.join(work, name)
            src = f
            if f.endswith('.off'):
                try:
                    src = w + '.obj' if off_to_obj(f, w + '.obj') else f
                except (ValueError, IndexError):
                    src = f
            rc, _, err, t = run([B + '/nmenc', f, '-o', w + '.nmsh', '-f', '--quiet'])
            row = {'mesh': name, 'rc': rc, 'seconds': round(t, 2)}
            if rc:
                row['error'] = err.strip().split('\n')[-1][:200]
            else:
                row['bytes'] = os.path.getsize(w + '.nmsh')
                if run([B + '/nmdec', w + '.nmsh', '-o', w + '.ply', '-f', '--quiet'])[0] == 0:
                    row['psnr'] = psnr(f, w + '.ply')
            curve = []
            for qp in range(7, 15):
                if run(['draco_encoder', '-i', src, '-o', w + '.drc', '-qp', str(qp), '-cl', '10'])[0]:
                    continue
                if run(['draco_decoder', '-i', w + '.drc', '-o', w + '.dr.ply'])[0]:
                    continue
                p = psnr(f, w + '.dr.ply')
                if p is not None:
                    curve.append((p, os.path.getsize(w + '.drc')))
            row['draco'] = curve
            c = sorted(set(curve))
            if row.get('psnr') and len(c) >= 2 and c[0][0] < c[-1][0]:
                P = row['psnr']
                i = next((j for j in range(len(c) - 1) if c[j + 1][0] >= P), len(c) - 2)
                (p0, b0), (p1, b1) = c[i], c[i + 1]
                if p1 > p0:
                    lb = math.log(b0) + (math.log(b1) - math.log(b0)) * (P - p0) / (p1 - p0)
                    row['draco_bytes_at_psnr'] = round(math.exp(lb))
                    row['ratio'] = round(row['bytes'] / math.exp(lb), 3)
            out.write(json.dumps(row) + '\n')
            out.flush()
            rows.append(row)
            print(name, rc, row.get('bytes'), row.get('psnr'), row.get('ratio'), row.get('error', ''), flush=True)
    ratios = [r['ratio'] for r in rows if 'ratio' in r and r.get('bytes', 0) > 1000]
    print('%d meshes, %d failed; over 1 KB: %d, median nmsh/Draco %.3f, above Draco %d' %
          (len(rows), sum(1 for r in rows if r['rc']), len(ratios),
           statistics.median(ratios) if ratios else float('nan'), sum(x > 1 for x in ratios)))


if __name__ == '__main__':
    sys.exit(main())
