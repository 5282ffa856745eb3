#!/usr/bin/env node
// Writes an npm mesh package's {positions, cells} (mikolalysenko's format) as an OFF file.
// usage: node js_to_off.js PACKAGE_DIR[/FILE.js] OUT.off
const [src, out] = process.argv.slice(2);
const m = require(require('path').resolve(src));
const P = m.positions, C = m.cells;
const lines = ['OFF', `${P.length} ${C.length} 0`];
for (let i = 0; i < P.length; i++) { const p = P[i]; lines.push(`${p[0]} ${p[1]} ${p[2]}`); }
for (const c of C) lines.push(`${c.length} ${Array.from(c).join(' ')}`);
require('fs').writeFileSync(out, lines.join('\n') + '\n');
