#!/usr/bin/env python3
"""nmenc (defaults and -q 90) and Draco -qp 11 -cl 10 on the unseen meshes (run by hand).

usage: bench/unseen/run.py [--build build] [--work /tmp/unseen9/work] [--out /tmp/unseen9/results.jsonl] MESH...
Per mesh, one at a time under nice, each command with a timeout: topology.py; nmparam --json
(folds, charts); nmenc MESH -o X --stats
(defaults, then -q 90); nmdec; draco_encoder -qp 11 -cl 10 (OFF and ASCII STL converted to OBJ first) and
draco_decoder; nmdist --json of every decode against the input; wall time and peak memory from
/usr/bin/time. One JSON line per mesh (meshes already in OUT are skipped, so a run can resume).
"""
import argparse, json, os, subprocess, sys, time
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from topology import topology, read_off, read_stl


def off_to_obj(src, dst):
    P, F = (read_off if src.lower().endswith('.off') else read_stl)(src)
    with open(dst, 'w') as o:
        o.writelines('v %r %r %r\n' % p for p in P)
        o.writelines('f %s\n' % ' '.join(str(i + 1) for i in f) for f in F)


def run(cmd, timeout):
    t = time.time()
    full = ['nice', '/usr/bin/time', '-f', '%e s %M KB'] + cmd
    try:
        p = subprocess.run(full, capture_output=True, text=True, timeout=timeout)
        err = p.stderr.rstrip('\n').split('\n')
        tm = err[-1] if err and err[-1].endswith(' KB') else ''
        err = err[:-1] if tm else err
        wall, kb = (float(tm.split()[0]), int(tm.split()[2])) if tm else (time.time() - t, 0)
        return dict(rc=p.returncode, stderr=[l for l in err if l], wall=wall, kb=kb, stdout=p.stdout)
    except subprocess.TimeoutExpired:
        return dict(rc=124, stderr=['timeout after %d s' % timeout], wall=time.time() - t, kb=0, stdout='')


def dist(build, ref, mesh, timeout):
    r = run([build + '/nmdist', ref, mesh, '--json', '-q'], timeout)
    if r['rc'] != 0:
        return dict(rc=r['rc'], error=' | '.join(r['stderr'])[-300:])
    j = json.loads(r['stdout'])
    return dict(psnr=j['psnr'], hausdorff=j['hausdorff'], rms=j['rms'])


def nmsh(build, mesh, work, tag, extra, timeout):
    out, st, dec = [os.path.join(work, tag + s) for s in ('.nmsh', '.json', '.ply')]
    for f in (out, st, dec):
        if os.path.exists(f):
            os.remove(f)
    e = run([build + '/nmenc', mesh, '-o', out, '--stats', st] + extra, timeout)
    res = dict(cmd='nmenc %s -o %s --stats %s %s' % (mesh, out, st, ' '.join(extra)), rc=e['rc'],
               stderr=e['stderr'][-12:], wall=e['wall'], kb=e['kb'])
    if e['rc'] != 0 or not os.path.exists(out):
        return res
    res['bytes'] = os.path.getsize(out)
    if os.path.exists(st):
        s = json.load(open(st))
        rc = s.get('rate_control', {})
        res['levels'] = len(s.get('levels', [])) - 1
        res['base_vertices'] = rc.get('base_vertices')
        res['input_base'] = rc.get('input_base')
        res['at_ceiling'] = rc.get('at_ceiling')
        res['ceiling_psnr'] = rc.get('ceiling_psnr')
        res['reported_psnr'] = rc.get('psnr')
        res['repairs'] = {k: v for k, v in s.get('repairs', {}).items() if v}
        res['param_seconds'] = s.get('param_seconds')
        lv = s.get('levels', [])
        res['non_normal'] = lv[-1].get('non_normal') if lv else None
        res['finest_vertices'] = lv[-1].get('vertices') if lv else None
    d = run([build + '/nmdec', out, '-o', dec, '-f'], timeout)
    res['dec_rc'], res['dec_wall'] = d['rc'], d['wall']
    if d['rc'] != 0:
        res['dec_error'] = ' | '.join(d['stderr'])[-300:]
        return res
    res.update(dist(build, mesh, dec, timeout))
    return res


def draco(build, mesh, work, timeout):
    src = mesh
    ascii_stl = mesh.lower().endswith('.stl') and open(mesh, 'rb').read(5) == b'solid' and \
        read_stl(mesh)[0] and os.path.getsize(mesh) != 84 + 50 * (len(read_stl(mesh)[1]))
    if mesh.lower().endswith('.off') or ascii_stl:  # draco_encoder reads neither OFF nor ASCII STL
        src = os.path.join(work, 'draco_in.obj')
        off_to_obj(mesh, src)
    drc, dec = os.path.join(work, 'd.drc'), os.path.join(work, 'd.ply')
    for f in (drc, dec):
        if os.path.exists(f):
            os.remove(f)
    e = run(['draco_encoder', '-i', src, '-o', drc, '-qp', '11', '-cl', '10'], timeout)
    res = dict(rc=e['rc'], wall=e['wall'], kb=e['kb'])
    if e['rc'] != 0 or not os.path.exists(drc):
        res['error'] = ' | '.join(e['stderr'] + e['stdout'].split('\n'))[-300:]
        return res
    res['bytes'] = os.path.getsize(drc)
    d = run(['draco_decoder', '-i', drc, '-o', dec], timeout)
    if d['rc'] != 0:
        res['dec_error'] = ' | '.join(d['stderr'])[-300:]
        return res
    res.update(dist(build, mesh, dec, timeout))
    return res


def done_meshes(out):
    """Meshes already in the JSON-lines file `out` (a rerun resumes after them)."""
    if not os.path.exists(out):
        return set()
    return {json.loads(l)['mesh'] for l in open(out) if l.strip()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', default='build')
    ap.add_argument('--work', default='/tmp/unseen9/work')
    ap.add_argument('--out', default='/tmp/unseen9/results.jsonl')
    ap.add_argument('--timeout', type=int, default=600)
    ap.add_argument('meshes', nargs='+')
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    done = done_meshes(a.out)
    for m in a.meshes:
        m = os.path.abspath(m)
        if m in done:
            continue
        name = os.path.basename(m)
        work = os.path.join(a.work, name)
        os.makedirs(work, exist_ok=True)
        t0 = time.time()
        r = dict(mesh=m, name=name)
        try:
            r['topology'] = topology(m)
        except Exception as ex:  # a reader this script lacks is no nmsh failure
            r['topology'] = dict(error=str(ex)[:200])
        pr = run([build + '/nmparam', m, '--json'], a.timeout)
        try:
            pj = json.loads(pr['stdout'])
            r['param'] = {k: pj.get(k) for k in ('folds', 'unmapped_vertices', 'no_chart_triangles', 'fold_retries',
                                                 'kept_for_folds', 'base_vertices', 'euler_input',
                                                 'boundary_loops_input', 'stretch_linf_max', 'area_p99', 'seconds')}
        except ValueError:
            r['param'] = {}
        r['param'].update(rc=pr['rc'], stderr=pr['stderr'][-6:], wall=pr['wall'])
        r['default'] = nmsh(build, m, work, 'def', [], a.timeout)
        r['q90'] = nmsh(build, m, work, 'q90', ['-q', '90'], a.timeout)
        r['draco'] = draco(build, m, work, a.timeout)
        r['seconds'] = time.time() - t0
        with open(a.out, 'a') as o:
            o.write(json.dumps(r) + '\n')
        dd, dr = r['default'], r['draco']
        print('%-40s rc %s %s B %s dB | q90 %s dB | draco %s B %s dB | %.0f s' % (
            name, dd['rc'], dd.get('bytes'), dd.get('psnr'), r['q90'].get('psnr'), dr.get('bytes'), dr.get('psnr'),
            r['seconds']), flush=True)


if __name__ == '__main__':
    main()
