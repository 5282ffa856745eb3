#!/usr/bin/env python3
"""Draco's rate-distortion curve per mesh: draco_encoder -cl 10 at -qp 7..16 (run by hand).

usage: bench/unseen/draco_curve.py [--build build] [--out /tmp/unseen9/draco_curve.jsonl] MESH...
Per qp: bytes, and PSNR / Hausdorff / RMS by nmdist --json (--samples 300000 --threads 1) against the
input. report.py interpolates Draco's bytes and Hausdorff at nmsh's PSNR on this curve.
"""
import argparse, json, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from run import run, off_to_obj, done_meshes
from topology import read_stl


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', default='build')
    ap.add_argument('--work', default='/tmp/unseen9/work-draco')
    ap.add_argument('--out', default='/tmp/unseen9/draco_curve.jsonl')
    ap.add_argument('meshes', nargs='+')
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    done = done_meshes(a.out)
    for m in map(os.path.abspath, a.meshes):
        if m in done:
            continue
        w = os.path.join(a.work, os.path.basename(m))
        os.makedirs(w, exist_ok=True)
        src = m
        binary_stl = m.lower().endswith('.stl') and os.path.getsize(m) == 84 + 50 * len(read_stl(m)[1])
        if m.lower().endswith('.off') or (m.lower().endswith('.stl') and not binary_stl):
            src = os.path.join(w, 'in.obj')
            off_to_obj(m, src)
        curve = []
        for qp in range(7, 17):
            drc, dec = os.path.join(w, 'd.drc'), os.path.join(w, 'd.ply')
            if run(['draco_encoder', '-i', src, '-o', drc, '-qp', str(qp), '-cl', '10'], 300)['rc']:
                continue
            if run(['draco_decoder', '-i', drc, '-o', dec], 300)['rc']:
                continue
            d = run([build + '/nmdist', m, dec, '--json', '-q', '--samples', '300000', '--threads', '1'], 600)
            if d['rc']:
                continue
            j = json.loads(d['stdout'])
            curve.append(dict(qp=qp, bytes=os.path.getsize(drc), psnr=j['psnr'], hausdorff=j['hausdorff'],
                              rms=j['rms']))
        with open(a.out, 'a') as o:
            o.write(json.dumps(dict(mesh=m, curve=curve)) + '\n')
        print(os.path.basename(m), len(curve), flush=True)


if __name__ == '__main__':
    main()
