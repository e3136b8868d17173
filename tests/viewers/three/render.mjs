// three.js renders litbake's glTF outputs in headless Chromium (WebGL on
// Chromium's software renderer) and the pixels are checked against the
// modulated colour: BoxTextured (Khronos sample, Debian's assimp models)
// baked under one light along +z of diffuse 0.5 (dim.json; ambient 0.2), so
// the face toward the camera is lit 0.7 (OpenGL 2.1 equation 2.1, the base
// colour 1). Three renders of the same view:
//   ignore: the bake with --texture ignore: the lit colour alone, 0.7;
//   texture: the input's texture alone (unlit, no vertex colours);
//   keep:   the default bake: must be srgb(linear(ignore) x linear(texture))
//           at every pixel of the face (the viewer's COLOR_0 x texel, which
//           is OpenGL's lit colour x texel, GL_MODULATE; docs/textures.md).
// Two-sided lighting without a viewer (dim-two-side.json) writes every face
// twice, the back copy with reversed winding and lit as the back (ambient
// only, 0.2); the material is single-sided, so three.js culls the copy
// facing away and the +z face shows its front copy, 0.7, as box-ignore.glb
// does (a double-sided material would let the back copy, drawn last at the
// same depth, win). And 2CylinderEngine (67 nodes placing 29 meshes, 14 of them several times)
// baked and rendered: one three.js mesh per placed primitive, every one
// unlit with vertex colours, and lit pixels on screen.
//   node render.mjs LITBAKE_CLI MODELS_DIR FILES_DIR
// Exit: 0 pass, 1 fail, 77 skip (no Chromium or no models).
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { here, openPage, tally } from './harness.mjs';

const [cli, models, filesDir] = process.argv.slice(2).map((p) => path.resolve(p));
const box = path.join(models, 'BoxTextured-glTF-Binary/BoxTextured.glb');
const engine = path.join(models, '2CylinderEngine-glTF-Binary/2CylinderEngine.glb');
if (!existsSync(box) || !existsSync(engine)) {
  console.log(`SKIP: no Khronos samples under ${models}`);
  process.exit(77);
}
mkdirSync(filesDir, { recursive: true });
const scene = path.join(here, 'dim.json');
const bake = (input, out, ...opts) =>
  execFileSync(cli, ['bake', input, '-o', path.join(filesDir, out), '-q', ...opts,
                     ...(opts.includes('--scene') ? [] : ['--scene', scene])]);
bake(box, 'box-keep.glb');
bake(box, 'box-ignore.glb', '--texture', 'ignore');
bake(box, 'box-two-side.glb', '--texture', 'ignore', '--scene', path.join(here, 'dim-two-side.json'));
bake(engine, 'engine.glb');

const lin = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const srgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
const t = tally();
const check = t.check;
const size = 64;

let opened;
const watchdog = setTimeout(() => { console.log('FAIL: timed out'); process.exit(1); }, 180000);
try {
  opened = await openPage('render.html', filesDir);
  const page = opened.page;
  const render = (name, half, textureOnly) =>
    page.evaluate(([n, s, h, o]) => window.litbake.render(n, s, h, o), [name, size, half, textureOnly]);
  console.log(`three.js r${await page.evaluate(() => window.litbake.THREE_REVISION)}, ${opened.version}`);
  // The box is 1 x 1 x 1 at the origin: [-1, 1]^2 puts its +z face on pixels 16 to 47.
  const keep = await render('box-keep.glb', 1, false);
  const ignore = await render('box-ignore.glb', 1, false);
  const texture = await render('box-keep.glb', 1, true);
  check(keep.textured === 1 && keep.vertexColored === 1 && keep.unlit === 1,
        `box-keep.glb: ${keep.textured} textured, ${keep.vertexColored} vertex-coloured, ${keep.unlit} unlit meshes`);
  check(ignore.textured === 0, `box-ignore.glb: ${ignore.textured} textured meshes`);
  let worstLit = 0, worstModulated = 0, texels = new Set(), darker = 0, n = 0;
  for (let y = 20; y < 44; ++y)
    for (let x = 20; x < 44; ++x) {
      const i = 4 * (y * size + x);
      for (let c = 0; c < 3; ++c) {
        const want = 255 * srgb(lin(ignore.pixels[i + c] / 255) * lin(texture.pixels[i + c] / 255));
        worstModulated = Math.max(worstModulated, Math.abs(keep.pixels[i + c] - want));
        worstLit = Math.max(worstLit, Math.abs(ignore.pixels[i + c] - 255 * 0.7));
      }
      texels.add(texture.pixels.slice(i, i + 3).join(','));
      darker += keep.pixels[i] < texture.pixels[i] || texture.pixels[i] === 0 ? 1 : 0;
      ++n;
    }
  console.log(`box: lit colour within ${worstLit.toFixed(2)} steps of 0.7, keep within ${worstModulated.toFixed(2)} ` +
              `steps of lit x texel over ${n} pixels, ${texels.size} distinct texels`);
  // 2 steps: the 8-bit linear COLOR_0 (gltf_unorm8) and the renderer's rounding.
  check(worstLit <= 2, `box-ignore.glb: the lit face is ${worstLit} steps from 0.7 x 255`);
  check(worstModulated <= 2, `box-keep.glb: ${worstModulated} steps from srgb(linear(lit) x linear(texel))`);
  check(texels.size > 1, 'the texture shows no detail');
  check(darker === n, `box-keep.glb: ${n - darker} pixels not darker than the texture alone`);

  const two = await render('box-two-side.glb', 1, false);
  let worstTwo = 0;
  for (let y = 20; y < 44; ++y)
    for (let x = 20; x < 44; ++x)
      for (let c = 0; c < 3; ++c) worstTwo = Math.max(worstTwo, Math.abs(two.pixels[4 * (y * size + x) + c] - 255 * 0.7));
  console.log(`two-sided box: ${two.frontSide} of ${two.meshes} meshes single-sided, the +z face within ` +
              `${worstTwo.toFixed(2)} steps of 0.7`);
  check(two.frontSide === two.meshes, `box-two-side.glb: ${two.meshes - two.frontSide} double-sided meshes`);
  check(worstTwo <= 2, `box-two-side.glb: the +z face is ${worstTwo} steps from its front copy's 0.7 x 255`);

  const e = await render('engine.glb', 0, false);
  let lit = 0;
  for (let i = 0; i < e.pixels.length; i += 4) lit += e.pixels[i] + e.pixels[i + 1] + e.pixels[i + 2] > 0 ? 1 : 0;
  console.log(`engine: ${e.meshes} meshes, ${e.unlit} unlit, ${e.vertexColored} vertex-coloured, ${lit} lit pixels`);
  check(e.meshes === e.unlit && e.meshes === e.vertexColored, 'engine.glb: not every mesh unlit with vertex colours');
  // 115: the primitives of the meshes its 67 mesh nodes place (counted from its JSON with Python).
  check(e.meshes === 115, `engine.glb: ${e.meshes} meshes`);
  check(lit > size * size / 20, `engine.glb: ${lit} lit pixels`);
  // Pictures for docs/viewers.md, 256 x 256.
  const big = (name, half, textureOnly) =>
    page.evaluate(([n, h, o]) => window.litbake.render(n, 256, h, o), [name, half, textureOnly]);
  for (const [name, file, half, textureOnly] of [['box-keep', 'box-keep.glb', 1, false],
                                                 ['box-ignore', 'box-ignore.glb', 1, false],
                                                 ['box-texture', 'box-keep.glb', 1, true],
                                                 ['engine', 'engine.glb', 0, false]]) {
    const r = await big(file, half, textureOnly);
    writeFileSync(path.join(filesDir, `${name}-three.png`), Buffer.from(r.png.split(',')[1], 'base64'));
  }
} catch (err) {
  console.log(`FAIL: ${err.message}`);
  t.failed++;
} finally {
  clearTimeout(watchdog);
  if (opened) await opened.close();
}
console.log(`three.js render: ${t.passed} passed, ${t.failed} failed`);
process.exit(t.failed ? 1 : 0);
