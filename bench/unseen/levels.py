#!/usr/bin/env python3
"""Issue 10's convergence check on unseen meshes: nmenc -q 95 --levels 3/4/5 (run by hand).

usage: bench/unseen/levels.py [--build build] [--out /tmp/unseen9/levels.jsonl] MESH...
Per mesh and level count: nmenc MESH -o X --stats J -q 95 --levels L, nmdec, nmdist --json against
the input (PSNR, Hausdorff). At a fine step PSNR should not fall as levels are added.
"""
import argparse, json, os, sys
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from run import nmsh


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', default='build')
    ap.add_argument('--work', default='/tmp/unseen9/work-levels')
    ap.add_argument('--out', default='/tmp/unseen9/levels.jsonl')
    ap.add_argument('--levels', default='3,4,5')
    ap.add_argument('meshes', nargs='+')
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    for m in map(os.path.abspath, a.meshes):
        w = os.path.join(a.work, os.path.basename(m))
        os.makedirs(w, exist_ok=True)
        row = dict(mesh=m, runs=[])
        for L in a.levels.split(','):
            r = nmsh(build, m, w, 'L' + L, ['-q', '95', '--levels', L], 600)
            row['runs'].append(dict(levels=int(L), rc=r['rc'], bytes=r.get('bytes'), psnr=r.get('psnr'),
                                    hausdorff=r.get('hausdorff'), non_normal=r.get('non_normal'),
                                    wall=r['wall'], cmd=r['cmd'], err=r['stderr'][-1:] if r['rc'] else []))
        with open(a.out, 'a') as o:
            o.write(json.dumps(row) + '\n')
        print(os.path.basename(m), ' | '.join('L%d %s B %s dB HD %s' % (x['levels'], x['bytes'],
              None if x['psnr'] is None else round(x['psnr'], 2),
              None if x['hausdorff'] is None else round(100 * x['hausdorff'], 3)) for x in row['runs']), flush=True)


if __name__ == '__main__':
    main()
