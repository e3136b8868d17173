// three.js check of litbake's outputs: starts a localhost HTTP server, opens
// page.html in headless Chromium (playwright-core driving the system's
// /usr/bin/chromium), loads each file with PLYLoader / OBJLoader /
// GLTFLoader and compares the loaded geometry with expected.json (what
// litbake wrote, from make_viewer_files).
//   node run.mjs FILES_DIR
// Exit: 0 pass, 1 fail, 77 skip (no Chromium).
//
// Colour spaces (three.js ColorManagement, working space linear sRGB):
// PLYLoader and OBJLoader take file colours as sRGB and store linear values
// (PLYLoader keeps uchar colours as bytes: round(255 * linear), the same
// 8-bit linear rounding litbake's .glb uses); GLTFLoader keeps COLOR_0 as the
// linear values the file holds (a normalized Uint8Array for .glb,
// Float32Array for .gltf). So every format must give the same linear colour:
// srgb_to_linear(litbake's display value), rounded to 8 bits where the
// attribute is 8-bit.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { openPage, tally } from './harness.mjs';

const filesDir = path.resolve(process.argv[2] || '.');

const srgbToLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const linearToSrgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);

const t = tally();
const check = t.check;

let opened;
const watchdog = setTimeout(() => { console.log('FAIL: timed out'); process.exit(1); }, 120000);
try {
  opened = await openPage('page.html', filesDir);
  const page = opened.page;
  const revision = await page.evaluate(() => window.litbake.THREE_REVISION);
  console.log(`three.js r${revision}, ${opened.version}`);

  const expected = JSON.parse(await readFile(path.join(filesDir, 'expected.json'), 'utf8'));
  for (const mesh of expected.meshes) {
    const tris = mesh.triangles, nCorners = tris.length;
    const linearOf = {};  // per file: the loaded linear colour at every corner
    for (const f of mesh.files) {
      const got = await page.evaluate((name) => window.litbake.load(name), f.name);
      const tag = `${f.name}`;
      const corner = (k) => (got.index ? got.index[k] : k);
      const nLoaded = got.positions.length / got.positionItemSize;
      const faces = got.index ? got.index.length / 3 : nLoaded / 3;
      check(faces === mesh.faces, `${tag}: ${faces} faces, litbake wrote ${mesh.faces}`);
      check(got.meshes === 1, `${tag}: ${got.meshes} meshes`);
      check(got.colors !== null, `${tag}: no colour attribute`);
      if (got.colors === null || faces !== mesh.faces) continue;
      const indexed = got.index !== null || f.name.endsWith('.ply');
      check(indexed ? nLoaded === mesh.vertices : nLoaded === 3 * mesh.faces,
            `${tag}: reader holds ${nLoaded} vertices (litbake wrote ${mesh.vertices})`);
      const cs = got.colorItemSize, scale = got.colorNormalized && got.colorArrayType === 'Uint8Array' ? 255 : 1;
      let posErr = 0, colErr = 0, rawMismatch = 0, backErr = 0;
      const lin = new Float64Array(3 * nCorners);
      for (let k = 0; k < nCorners; ++k) {
        const v = tris[k], i = corner(k);
        for (let c = 0; c < 3; ++c) {
          posErr = Math.max(posErr, Math.abs(got.positions[3 * i + c] - mesh.positions[3 * v + c]));
          const raw = got.colors[cs * i + c];
          const l = raw / scale;
          lin[3 * k + c] = l;
          let want;
          if (f.colors === 'display_unorm8') {
            want = srgbToLinear(mesh.display_unorm8[3 * v + c] / 255);
            if (scale === 255) {
              // three.js's PLYLoader re-quantizes the linear value to a byte: the byte litbake's .glb holds.
              want = Math.round(want * 255) / 255;
              if (raw !== mesh.linear_unorm8[3 * v + c]) rawMismatch++;
            }
          } else if (f.colors === 'linear_unorm8') {
            want = mesh.linear_unorm8[3 * v + c] / 255;
            if (raw !== mesh.linear_unorm8[3 * v + c]) rawMismatch++;
          } else {
            want = mesh.linear_float[3 * v + c];
            if (Math.fround(want) !== raw) rawMismatch++;
          }
          colErr = Math.max(colErr, Math.abs(l - want));
          // What the viewer puts on screen (sRGB output) vs litbake's byte.
          backErr = Math.max(backErr, Math.abs(Math.round(255 * linearToSrgb(l)) - mesh.display_unorm8[3 * v + c]));
        }
      }
      linearOf[f.name] = lin;
      check(posErr <= 1e-5, `${tag}: positions differ by ${posErr}`);
      check(colErr <= 2e-6, `${tag}: linear colours differ by ${colErr}`);
      check(rawMismatch === 0, `${tag}: ${rawMismatch} raw COLOR_0 values differ from the file`);
      // 8-bit linear attributes lose up to 6 display steps in the darkest values (gltf.h).
      const backTol = scale === 255 ? 6 : f.colors === 'linear_float' ? 1 : 0;
      check(backErr <= backTol, `${tag}: displayed bytes differ from litbake's by ${backErr} (allowed ${backTol})`);
      if (got.materialType !== undefined) {
        check(got.materialType === 'MeshBasicMaterial', `${tag}: material ${got.materialType}, expected unlit MeshBasicMaterial`);
        check(got.vertexColorsMaterial === true, `${tag}: material does not use vertex colours`);
        check(got.materialColor.every((x) => x === 1), `${tag}: base colour ${got.materialColor} is not white`);
      }
      console.log(`${tag}: ${faces} faces, ${nLoaded} vertices in three.js (${got.colorArrayType}${got.colorNormalized ? ' normalized' : ''}` +
                  ` x${cs}), max position error ${posErr.toExponential(2)}, max linear colour error ${colErr.toExponential(2)},` +
                  ` displayed bytes within ${backErr}` + (got.materialType ? `, material ${got.materialType}` : ''));
    }
    // The same colour whatever the format: PLY (sRGB in the file) vs glTF
    // (linear in the file), both as three.js holds them.
    const ply = linearOf[`torus-${mesh.variant}.ply`], obj = linearOf[`torus-${mesh.variant}.obj`];
    const gltf = linearOf[`torus-${mesh.variant}.gltf`], glb = linearOf[`torus-${mesh.variant}.glb`];
    if (ply && obj && gltf && glb) {
      // 8-bit attributes (PLY, .glb) must agree exactly; float ones (OBJ,
      // .gltf) within one displayed step (.gltf holds the unquantized bake).
      let dGlb = 0, dGltf = 0;
      for (let k = 0; k < ply.length; ++k) {
        dGlb = Math.max(dGlb, Math.abs(glb[k] - ply[k]));
        dGltf = Math.max(dGltf, Math.abs(Math.round(255 * linearToSrgb(gltf[k])) - Math.round(255 * linearToSrgb(obj[k]))));
      }
      check(dGlb === 0, `${mesh.variant}: glb and PLY linear colours differ in three.js by ${dGlb}`);
      check(dGltf <= 1, `${mesh.variant}: glTF (float) and OBJ colours differ on screen by ${dGltf} steps`);
      console.log(`${mesh.variant}: same colours across formats: glb = PLY (max difference ${dGlb}), glTF vs OBJ within ${dGltf} displayed 8-bit step(s)`);
    }
  }
} catch (e) {
  check(false, e.stack || e);
} finally {
  clearTimeout(watchdog);
  if (opened) await opened.close();
}
console.log(`three.js: ${t.passed} passed, ${t.failed} failed`);
process.exit(t.failed ? 1 : 0);
