// Validates every .gltf and .glb in a folder with the Khronos glTF-Validator
// (npm gltf-validator) and fails on any error, and on any accessor or buffer
// view that nothing names (UNUSED_OBJECT at /accessors/ or /bufferViews/:
// the inputs check.sh bakes name all theirs, so such an object is one the
// bake replaced and left behind), and on an image left in a data URI inside
// a GLB (DATA_URI_GLB: the writer embeds it in the buffer); external images
// and buffers are read from beside each file.
//   node validate.mjs FOLDER
import { readFileSync, readdirSync } from "node:fs";
import { join, dirname } from "node:path";
import validator from "gltf-validator";

const folder = process.argv[2];
const files = readdirSync(folder).filter((f) => f.endsWith(".gltf") || f.endsWith(".glb")).sort();
let passed = 0, failed = 0;
for (const name of files) {
  const path = join(folder, name);
  const report = await validator.validateBytes(new Uint8Array(readFileSync(path)), {
    uri: name,
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(readFileSync(join(dirname(path), decodeURIComponent(uri))))),
  });
  const i = report.issues;
  const unused = i.messages.filter(
    (m) => (m.code === "UNUSED_OBJECT" && /^\/(accessors|bufferViews)\//.test(m.pointer ?? "")) ||
      m.code === "DATA_URI_GLB");
  const ok = i.numErrors === 0 && unused.length === 0;
  console.log(`${ok ? "ok  " : "FAIL"} ${name}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
  for (const m of i.messages.filter((m) => m.severity === 0)) console.log(`     ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  for (const m of i.messages.filter((m) => m.severity === 1)) console.log(`     warning ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  for (const m of unused) console.log(`     ${m.code} ${m.pointer}: ${m.message}`);
  if (ok) passed++;
  else failed++;
}
if (files.length === 0) {
  console.log(`no glTF files in ${folder}`);
  failed++;
}
console.log(`gltf-validator: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
