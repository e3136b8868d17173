// The part of the three.js checks that run.mjs (loaders reading litbake's
// outputs) and export.mjs (GLTFExporter writing files litbake reads) share:
// a localhost HTTP server for a page of this folder, three.js
// (node_modules/three) and a files folder, and headless Chromium
// (playwright-core driving the system's /usr/bin/chromium, or $CHROMIUM)
// with the page open.
import { createServer } from 'node:http';
import { readFile, mkdtemp, rm, access } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const here = path.dirname(fileURLToPath(import.meta.url));

const types = { '.html': 'text/html', '.js': 'text/javascript', '.json': 'application/json',
                '.ply': 'application/octet-stream', '.obj': 'text/plain', '.glb': 'model/gltf-binary',
                '.gltf': 'model/gltf+json' };

// Exits with 77 (ctest's skip) when there is no Chromium.
export async function chromiumOrSkip() {
  const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
  try { await access(chromiumPath); } catch {
    console.log(`SKIP: no Chromium at ${chromiumPath}`);
    process.exit(77);
  }
  return chromiumPath;
}

// Serves `pageName` at /, node_modules/three at /three/ and filesDir (if
// given) at /files/, opens the page and waits for window.litbakeReady.
// Returns { page, version, close }.
export async function openPage(pageName, filesDir) {
  const chromiumPath = await chromiumOrSkip();
  const { chromium } = await import('playwright-core');
  const roots = { '/three/': path.join(here, 'node_modules', 'three') };
  if (filesDir) roots['/files/'] = filesDir;
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    let file = null;
    if (url.pathname === '/favicon.ico') { res.writeHead(204); res.end(); return; }
    if (url.pathname === '/' || url.pathname === '/' + pageName) file = path.join(here, pageName);
    for (const [prefix, root] of Object.entries(roots)) {
      if (url.pathname.startsWith(prefix)) {
        const p = path.resolve(root, '.' + decodeURIComponent(url.pathname.slice(prefix.length - 1)));
        if (p.startsWith(root + path.sep)) file = p;
      }
    }
    try {
      if (!file) throw new Error('not found');
      const body = await readFile(file);
      res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
      res.end(body);
    } catch {
      res.writeHead(404);
      res.end();
    }
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const base = `http://127.0.0.1:${server.address().port}`;
  const profile = await mkdtemp(path.join(tmpdir(), 'litbake-chromium-'));
  let context;
  const close = async () => {
    if (context) await context.close().catch(() => {});
    server.close();
    await rm(profile, { recursive: true, force: true }).catch(() => {});
  };
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: chromiumPath,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const page = context.pages()[0] || await context.newPage();
    page.on('console', (m) => { if (m.type() === 'error') console.log(`page: ${m.text()}`); });
    page.on('pageerror', (e) => console.log(`page error: ${e.message}`));
    await page.goto(`${base}/${pageName}`);
    await page.waitForFunction(() => window.litbakeReady === true, null, { timeout: 30000 });
    const version = await context.browser()?.version?.() ?? 'chromium';
    return { page, version, close };
  } catch (e) {
    await close();
    throw e;
  }
}

// A pass/fail tally that prints each failure.
export function tally() {
  const t = { passed: 0, failed: 0 };
  t.check = (ok, what) => {
    if (ok) t.passed++;
    else { t.failed++; console.log(`FAIL: ${what}`); }
  };
  return t;
}
