#!/usr/bin/env python3
"""Tables and the ranked failure list from run.py's and draco_curve.py's JSON lines (run by hand).

usage: bench/unseen/report.py [--results /tmp/unseen9/results.jsonl] [--curve /tmp/unseen9/draco_curve.jsonl] > report.md
Draco's bytes and Hausdorff at nmsh's PSNR: log-linear interpolation on its -qp 7..16 curve
(n/a outside it); Draco's bytes at nmsh's Hausdorff distance: log-log interpolation on the same
curve (the max-error rate: a file with a larger Hausdorff distance at equal PSNR may still be
smaller than Draco's at equal Hausdorff distance). Nominal PSNR: 40 + 0.6 q (76 dB at the default q 60, 94 dB at -q 90), within 1.5 dB.
"""
import argparse, json, math

SOURCES = {'npm': 'npm', 'cura': 'deb cura', 'prusa': 'deb prusa-slicer', 'oscad': 'deb openscad-testing-data',
           'geomview': 'deb geomview', 'minetest': 'deb minetest-data', 'scad': 'openscad example'}


def at_psnr(curve, P, key):
    c = sorted((p['psnr'], p[key]) for p in curve if p['psnr'] is not None and p[key] and p[key] > 0)
    for (p0, b0), (p1, b1) in zip(c, c[1:]):
        if p0 <= P <= p1 and p1 > p0:
            return math.exp(math.log(b0) + (math.log(b1) - math.log(b0)) * (P - p0) / (p1 - p0))
    return None


def at_hausdorff(curve, H):
    c = sorted((p['hausdorff'], p['bytes']) for p in curve if p['hausdorff'] and p['hausdorff'] > 0 and p['bytes'])
    if not H or H <= 0:
        return None
    for (h0, b0), (h1, b1) in zip(c, c[1:]):
        if h0 <= H <= h1 and h1 > h0:
            w = (math.log(H) - math.log(h0)) / (math.log(h1) - math.log(h0))
            return math.exp(math.log(b0) + (math.log(b1) - math.log(b0)) * w)
    return None


def f(x, fmt='%.1f'):
    return 'n/a' if x is None else fmt % x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--results', default='/tmp/unseen9/results.jsonl')
    ap.add_argument('--curve', default='/tmp/unseen9/draco_curve.jsonl')
    a = ap.parse_args()
    rows = [json.loads(l) for l in open(a.results) if l.strip()]
    curves = {}
    try:
        curves = {json.loads(l)['mesh']: json.loads(l)['curve'] for l in open(a.curve) if l.strip()}
    except FileNotFoundError:
        pass
    out_rows = []
    print('| mesh | source | V | F | comp | bnd loops | nm edges | genus | nmparam folds / no chart | nmenc rc | repairs (stderr kinds) | levels over base V | nmsh B | PSNR | -q 90 B | PSNR | Draco qp11 B | PSNR | nmsh / Draco B at nmsh PSNR | HD nmsh / Draco at nmsh PSNR | nmsh / Draco B at nmsh HD | -q 90: at nmsh HD | nmenc s | nmenc / Draco time |')
    print('|---|---|---:|---:|---:|---:|---:|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    fails = []
    for r in rows:
        t, d, q, dr, pa = r['topology'], r['default'], r['q90'], r['draco'], r.get('param', {})
        name = r['name']
        src = SOURCES.get(name.split('_')[0], '?')
        cur = curves.get(r['mesh'], [])
        ratio = hd = None
        if d.get('psnr'):
            db = at_psnr(cur, d['psnr'], 'bytes')
            dh = at_psnr(cur, d['psnr'], 'hausdorff')
            ratio = d['bytes'] / db if db else None
            hd = d['hausdorff'] / dh if dh else None
        hb = hb90 = None
        if d.get('hausdorff'):
            db = at_hausdorff(cur, d['hausdorff'])
            hb = d['bytes'] / db if db else None
        if q.get('hausdorff'):
            db = at_hausdorff(cur, q['hausdorff'])
            hb90 = q['bytes'] / db if db else None
        ratio90 = None
        if q.get('psnr'):
            db = at_psnr(cur, q['psnr'], 'bytes')
            ratio90 = q['bytes'] / db if db else None
        nrep = len(d.get('repairs', {}))
        rep = '; '.join(l.split('repaired: ')[1].split(' (')[0] for l in d.get('stderr', []) if 'repaired:' in l)
        msg = str(d['rc']) if d['rc'] == 0 else '%d: %s' % (d['rc'], (d['stderr'][-1] if d['stderr'] else '')[:120])
        tr = d['wall'] / max(dr.get('wall', 0), 0.01) if d['rc'] == 0 else None
        folds = '%s / %s' % (pa.get('folds'), pa.get('no_chart_triangles')) if pa.get('rc') == 0 else 'rc %s: %s' % (
            pa.get('rc'), (pa.get('stderr') or [''])[-1][:80])
        g = t.get('genus')
        print('| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |' % (
            name, src, t.get('vertices'), t.get('faces'), t.get('components'), t.get('boundary_loops'),
            t.get('nonmanifold_edges'), g if isinstance(g, int) and g >= 0 else 'n/a', folds, msg, rep or '-',
            ('input as base' if d.get('input_base') else '%s over %s' % (d.get('levels'), d.get('base_vertices'))) if d['rc'] == 0 else '-', d.get('bytes', '-'), f(d.get('psnr')), q.get('bytes', '-'), f(q.get('psnr')),
            dr.get('bytes', '-'), f(dr.get('psnr')), f(ratio, '%.2f'), f(hd, '%.2f'), f(hb, '%.2f'), f(hb90, '%.2f'),
            f(d.get('wall'), '%.1f'),
            f(tr, '%.0f')))
        out_rows.append((d, q, ratio, ratio90, hd, pa, hb, hb90))
        # failures, by severity
        for tag, e in (('default', d), ('-q 90', q)):
            cmd = e.get('cmd', '')
            if e['rc'] not in (0, 1):
                fails.append((0, name, '%s: nmenc exit %d (%s)' % (tag, e['rc'], ' | '.join(e['stderr'][-2:])), cmd))
            elif e['rc'] == 1:
                fails.append((1, name, '%s: refused: %s' % (tag, e['stderr'][-1] if e['stderr'] else ''), cmd))
            elif e.get('dec_rc', 0) != 0:
                fails.append((0, name, '%s: nmdec exit %d on nmenc output: %s' % (tag, e['dec_rc'], e.get('dec_error')), cmd))
            elif e.get('psnr') is not None and e.get('reported_psnr') and abs(e['psnr'] - e['reported_psnr']) > 1.0:
                fails.append((0, name, '%s: nmenc reports %.2f dB, decoded file measures %.2f dB' % (
                    tag, e['reported_psnr'], e['psnr']), cmd))
        if pa.get('rc') != 0 or (pa.get('folds') or 0) > 0 or (pa.get('no_chart_triangles') or 0) > 0 or (pa.get('unmapped_vertices') or 0) > 0:
            fails.append((2, name, 'nmparam: rc %s, folds %s, unmapped %s, no-chart triangles %s %s' % (
                pa.get('rc'), pa.get('folds'), pa.get('unmapped_vertices'), pa.get('no_chart_triangles'),
                ' | '.join(pa.get('stderr', [])[-1:])), 'nmparam %s --json' % r['mesh']))
        if d['rc'] == 0 and d.get('psnr') is not None and d['psnr'] < 74.5:
            fails.append((3, name, 'default: %.2f dB, below 76 - 1.5 (ceiling %s, at_ceiling %s, %s levels)' % (
                d['psnr'], f(d.get('ceiling_psnr')), d.get('at_ceiling'), d.get('levels')), d['cmd']))
        if q['rc'] == 0 and q.get('psnr') is not None and q['psnr'] < 92.5:
            fails.append((3, name, '-q 90: %.2f dB, below 94 - 1.5 (ceiling %s, at_ceiling %s, %s levels)' % (
                q['psnr'], f(q.get('ceiling_psnr')), q.get('at_ceiling'), q.get('levels')), q['cmd']))
        if ratio and ratio > 1.0:
            fails.append((3.5, name, 'default: %d B, %.2f x Draco\'s bytes at %.1f dB' % (d['bytes'], ratio, d['psnr']), d['cmd']))
        if ratio90 and ratio90 > 1.0:
            fails.append((3.5, name, '-q 90: %d B, %.2f x Draco\'s bytes at %.1f dB' % (q['bytes'], ratio90, q['psnr']), q['cmd']))
        for tag, e, x in (('default', d, hb), ('-q 90', q, hb90)):
            if x and x > 1.0:
                fails.append((3.7, name, '%s: %d B, %.2f x Draco\'s bytes at its Hausdorff distance (%.3f %% of diagonal)' % (
                    tag, e['bytes'], x, 100 * e['hausdorff']), e['cmd']))
        if hd and hd > 2.0:
            fails.append((4, name, 'default: Hausdorff %.3f %% of diagonal, %.2f x Draco\'s at %.1f dB' % (
                100 * d['hausdorff'], hd, d['psnr']), d['cmd']))
    import statistics as S
    ok = [x for x in out_rows if x[0]['rc'] == 0]
    med = lambda v: S.median(v) if v else float('nan')
    print()
    print('%d meshes; nmenc exit 0 on %d (default) and %d (-q 90); nmparam folds > 0 on %d, no-chart triangles on %d; '
          'default PSNR median %.2f dB (min %.2f), -q 90 median %.2f dB (min %.2f); nmsh / Draco bytes at equal PSNR '
          'median %.2f (default, %d meshes, %d above 1) and %.2f (-q 90, %d above 1); Hausdorff nmsh / Draco at equal PSNR median '
          '%.2f (max %.2f, %d above 2); nmsh / Draco bytes at equal Hausdorff distance median %.2f (default, %d meshes, '
          '%d above 1) and %.2f (-q 90, %d meshes, %d above 1)' % (
              len(out_rows), len(ok), sum(1 for x in out_rows if x[1]['rc'] == 0),
              sum(1 for x in out_rows if (x[5].get('folds') or 0) > 0),
              sum(1 for x in out_rows if (x[5].get('no_chart_triangles') or 0) > 0),
              med([x[0]['psnr'] for x in ok if x[0].get('psnr')]), min(x[0]['psnr'] for x in ok if x[0].get('psnr')),
              med([x[1]['psnr'] for x in out_rows if x[1].get('psnr')]),
              min(x[1]['psnr'] for x in out_rows if x[1].get('psnr')),
              med([x[2] for x in out_rows if x[2]]), sum(1 for x in out_rows if x[2]),
              sum(1 for x in out_rows if x[2] and x[2] > 1),
              med([x[3] for x in out_rows if x[3]]), sum(1 for x in out_rows if x[3] and x[3] > 1),
              med([x[4] for x in out_rows if x[4]]), max(x[4] for x in out_rows if x[4]),
              sum(1 for x in out_rows if x[4] and x[4] > 2),
              med([x[6] for x in out_rows if x[6]]), sum(1 for x in out_rows if x[6]), sum(1 for x in out_rows if x[6] and x[6] > 1),
              med([x[7] for x in out_rows if x[7]]), sum(1 for x in out_rows if x[7]), sum(1 for x in out_rows if x[7] and x[7] > 1)))
    print()
    labels = {0: 'crash / hang / wrong file', 1: 'refusal', 2: 'folds / parameterization', 3: 'PSNR below nominal',
              3.5: 'larger than Draco at equal PSNR', 3.7: 'larger than Draco at equal Hausdorff distance', 4: 'Hausdorff > 2 x Draco at equal PSNR'}
    print('## Failures, most severe first\n')
    for sev, name, what, cmd in sorted(fails, key=lambda x: (x[0], x[1])):
        print('- **%s** `%s`: %s  \n  `%s`' % (labels[sev], name, what, cmd.strip()))


if __name__ == '__main__':
    main()
