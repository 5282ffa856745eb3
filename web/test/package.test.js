// The npm package as a web developer gets it: `npm pack` of web/, unpacked into a scratch
// node_modules/nmsh-decoder, then (in Node, no browser) imported by its name: the files
// the package lists are enough to decode a golden stream bit-identically with the .wasm
// found next to nmsh.js, the worker entry point resolves, and a TypeScript consumer of
// nmsh.d.ts type-checks under --strict (Debian's tsc) while a wrong use does not.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const WEB = fileURLToPath(new URL('..', import.meta.url));
const ROOT = fileURLToPath(new URL('../..', import.meta.url));
let dir, pkg;

before(() => {
  dir = mkdtempSync(join(tmpdir(), 'nmsh-package-'));
  const tgz = execFileSync('npm', ['pack', '--silent', '--pack-destination', dir], { cwd: WEB, encoding: 'utf8' }).trim().split('\n').pop();
  pkg = join(dir, 'node_modules', 'nmsh-decoder');
  mkdirSync(pkg, { recursive: true });
  execFileSync('tar', ['-xzf', join(dir, tgz), '-C', pkg, '--strip-components=1']);
});
after(() => { if (dir) rmSync(dir, { recursive: true, force: true }); });

test('packedPackageDecodesAGoldenStreamByItsName', () => {
  const file = 'icosahedron-vnm-3-butterfly-v2.nmsh';
  const script = `
    import { readFileSync } from 'node:fs';
    import { decodeAll, NMSH_ERRORS } from 'nmsh-decoder';
    import { levelHash } from ${JSON.stringify(join(WEB, 'test/golden-hash.js'))};
    const { levels } = await decodeAll(readFileSync(${JSON.stringify(join(ROOT, 'corpus/golden', file))}));
    console.log(JSON.stringify({ hashes: levels.map(levelHash), errors: NMSH_ERRORS,
                                 worker: import.meta.resolve('nmsh-decoder/worker') }));`;
  writeFileSync(join(dir, 'check.mjs'), script);
  const out = JSON.parse(execFileSync(process.execPath, [join(dir, 'check.mjs')], { cwd: dir, encoding: 'utf8' }));
  const want = readFileSync(join(ROOT, 'corpus/golden/hashes.txt'), 'utf8').split('\n')
    .filter((l) => l.startsWith(file + ' ')).map((l) => l.split(' ')[4]);
  assert.equal(want.length, 4);
  assert.deepEqual(out.hashes, want);
  assert.ok(out.errors.includes('NonFinite'));
  assert.ok(existsSync(fileURLToPath(out.worker)), out.worker);
  assert.ok(existsSync(join(pkg, 'dist/nmsh_decoder.wasm')));
});

const tsc = ['/usr/bin/tsc', join(WEB, 'node_modules/.bin/tsc')].find((p) => existsSync(p));
// No @types: web/node_modules' @types/node is newer than Debian's tsc reads, and the
// package needs only the DOM's types.
const TSCONFIG = { compilerOptions: { strict: true, noEmit: true, module: 'nodenext', moduleResolution: 'nodenext',
                                      target: 'es2022', lib: ['es2022', 'dom'], types: [] } };

function typeCheck(name, source) {
  writeFileSync(join(dir, name), source);
  writeFileSync(join(dir, 'tsconfig.json'), JSON.stringify({ ...TSCONFIG, files: [name] }));
  try {
    execFileSync(tsc, ['-p', join(dir, 'tsconfig.json')], { cwd: dir, encoding: 'utf8' });
    return '';
  } catch (e) {
    return e.stdout || String(e);
  }
}

test('typesCheckAConsumerAndRejectAWrongUse', { skip: !tsc && 'no tsc (scripts/web-setup.sh installs node-typescript)' }, () => {
  writeFileSync(join(dir, 'package.json'), JSON.stringify({ type: 'module' }));
  const good = typeCheck('good.ts', `
    import { initNmsh, NmshDecoder, NmshError, type NmshLevel, type NmshWorkerReply } from 'nmsh-decoder';
    export async function show(res: Response, draw: (p: Float32Array, i: Uint32Array, origin: Float64Array) => void): Promise<number> {
      await initNmsh();
      const dec = new NmshDecoder({ maxVertices: 1 << 20, stopAfterLevel: 3 });
      let last: NmshLevel | null = null;
      try {
        for await (const piece of res.body as unknown as AsyncIterable<Uint8Array>)
          for (const level of dec.append(piece)) { draw(level.positionsF32(), level.indices, level.origin); last = level.copy(); }
        dec.finish();
      } catch (e) {
        if (e instanceof NmshError && e.code === 'Truncated') return e.levels.length;
        throw e;
      } finally {
        dec.dispose();
      }
      const header = dec.header, origin: Float64Array | null = dec.origin;
      if (origin) draw(new Float32Array(0), new Uint32Array(0), origin);
      return (last?.triangles ?? 0) + (header ? header.levelCount : 0);
    }
    export function onReply(m: NmshWorkerReply): number {
      return m.type === 'level' ? m.positions.length + m.indices.length + m.origin[0] : 0;
    }`);
  assert.equal(good, '', good);
  // Checks the types say something: a misspelt option, a wrong error code and a number as bytes fail.
  const bad = typeCheck('bad.ts', `
    import { NmshDecoder, NmshError } from 'nmsh-decoder';
    const dec = new NmshDecoder({ maxVertexes: 10 });
    dec.append(42);
    export const same = (e: NmshError) => e.code === 'Truncatd';`);
  assert.match(bad, /bad\.ts\(3,\d+\): error .*maxVertexes/);
  assert.match(bad, /bad\.ts\(4,\d+\): error .*'number'.*BufferSource/);
  assert.match(bad, /bad\.ts\(5,\d+\): error .*Truncatd/);
});
