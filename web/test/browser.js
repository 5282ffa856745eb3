// Launches Debian's headless chromium (never a downloaded browser) with puppeteer-core and
// the repository's static server; shared by the tests and the benchmark.
import { mkdtempSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import puppeteer from 'puppeteer-core';
import { startServer } from '../serve.js';

export const CHROMIUM = process.env.NMSH_CHROMIUM ?? '/usr/bin/chromium';

export async function launch() {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} not found: run scripts/web-setup.sh (apt-get install chromium)`);
  const profile = mkdtempSync(join(tmpdir(), 'nmsh-chromium-'));
  const browser = await puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    userDataDir: profile,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           // WebGL2 without a GPU: ANGLE on SwiftShader (software).
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=800,600'],
  });
  const server = await startServer();
  const base = `http://127.0.0.1:${server.address().port}`;
  return {
    browser, base,
    async newPage() {
      const page = await browser.newPage();
      await page.setViewport({ width: 800, height: 600 });
      // Generous: the machine may be shared with parallel builds (no assertion is on time).
      page.setDefaultTimeout(120000);
      page.on('pageerror', (e) => console.error('page error:', e.message));
      return page;
    },
    async close() {
      await browser.close();
      server.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}
