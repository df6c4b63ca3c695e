// Validates one glTF 2.0 file (.gltf with its external .bin resources, or .glb) with the
// Khronos glTF-Validator installed in .ci/node_modules, and prints the JSON report on stdout.
// Usage: node .ci/validate.mjs FILE
// Exit code: 0 when the report was produced (read issues.numErrors / numWarnings from it),
// 2 when the validator could not run (missing file, undetectable format).
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node .ci/validate.mjs FILE.gltf|FILE.glb');
  process.exit(2);
}
const full = path.resolve(file);
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(full));
} catch (e) {
  console.error(String(e));
  process.exit(2);
}
try {
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(full),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        const p = path.resolve(path.dirname(full), decodeURIComponent(uri));
        fs.readFile(p, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
      }),
  });
  console.log(JSON.stringify(report, null, 2));
} catch (e) {
  console.error(String(e));
  process.exit(2);
}
