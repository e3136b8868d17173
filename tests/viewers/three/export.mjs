// glTF written by another program, read by litbake: three.js's GLTFExporter
// (in headless Chromium, export.html) writes each scene of export.html as
// .glb and as .gltf; `litbake info --json` must report the triangles,
// points and lines (and the vertices only they use), vertex colours and
// world-space bounds that three.js counts in the same scene, and `litbake bake` must bake it, keeping every
// triangle. (The npm package ships no model files, only examples/jsm, so
// its exporter makes them.)
//   node export.mjs LITBAKE WORK_DIR
// Exit: 0 pass, 1 fail, 77 skip (no Chromium).
import { execFile } from 'node:child_process';
import { mkdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { promisify } from 'node:util';
import { openPage, tally } from './harness.mjs';

const run = promisify(execFile);
const [litbake, work] = [process.argv[2], path.resolve(process.argv[3] || 'exported')];
const t = tally();
const check = t.check;

async function info(file) {
  const { stdout } = await run(litbake, ['info', file, '--json']);
  return JSON.parse(stdout);
}

let opened;
const watchdog = setTimeout(() => { console.log('FAIL: timed out'); process.exit(1); }, 120000);
try {
  await mkdir(work, { recursive: true });
  opened = await openPage('export.html');
  const { page } = opened;
  const revision = await page.evaluate(() => window.litbake.THREE_REVISION);
  console.log(`three.js r${revision} GLTFExporter, ${opened.version}`);
  const names = await page.evaluate(() => window.litbake.names);
  for (const name of names) {
    for (const binary of [true, false]) {
      const got = await page.evaluate(([n, b]) => window.litbake.exportScene(n, b), [name, binary]);
      const file = path.join(work, `${name}.${binary ? 'glb' : 'gltf'}`);
      await writeFile(file, binary ? Buffer.from(got.bytes) : got.json);
      const tag = path.basename(file), want = got.want;
      const i = await info(file);
      check(i.triangles === want.triangles, `${tag}: litbake reads ${i.triangles} triangles, three.js wrote ${want.triangles}`);
      check(i.skipped_points_lines === want.skipped,
            `${tag}: ${i.skipped_points_lines} points/lines skipped, three.js wrote ${want.skipped}`);
      check(i.colors === want.colored, `${tag}: vertex colours ${i.colors}, three.js ${want.colored}`);
      check(i.unused_vertices === want.unused,
            `${tag}: ${i.unused_vertices} vertices unused by triangles, three.js has ${want.unused}`);
      // Bounds: the node transforms applied (float32 positions, so 1e-5 of the size).
      const size = Math.max(...want.max.map((x, k) => x - want.min[k]));
      let boundsErr = 0;
      for (let k = 0; k < 3; ++k)
        boundsErr = Math.max(boundsErr, Math.abs(i.bounds.min[k] - want.min[k]), Math.abs(i.bounds.max[k] - want.max[k]));
      check(boundsErr <= 1e-5 * size, `${tag}: bounds differ by ${boundsErr} (size ${size})`);
      const out = path.join(work, `${name}-${binary ? 'glb' : 'gltf'}-lit.ply`);
      await run(litbake, ['bake', file, '-o', out, '-q']);
      const baked = await info(out);
      check(baked.triangles === want.triangles, `${tag}: the bake wrote ${baked.triangles} triangles of ${want.triangles}`);
      console.log(`${tag}: ${i.triangles} triangles (three.js ${want.triangles}), ${i.skipped_points_lines} points/lines` +
                  ` skipped (${want.skipped}), colours ${i.colors}, bounds within ${boundsErr.toExponential(2)}; baked`);
    }
  }
} catch (e) {
  check(false, e.stack || e);
} finally {
  clearTimeout(watchdog);
  if (opened) await opened.close();
}
console.log(`three.js export: ${t.passed} passed, ${t.failed} failed`);
process.exit(t.failed ? 1 : 0);
