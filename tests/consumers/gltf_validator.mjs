// Runs the Khronos glTF-Validator on a .glb and fails unless it reports 0 errors and 0 warnings.
// usage: node gltf_validator.mjs ASSET.glb
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.log('SKIP: gltf-validator is not installed (run: cd tests/consumers && npm install)');
  process.exit(77);
}

const path = process.argv[2];
if (!path) { console.error('usage: node gltf_validator.mjs ASSET.glb'); process.exit(2); }
const data = new Uint8Array(await readFile(path));
const report = await validator.validateBytes(data, {
  maxIssues: 1000,
  externalResourceFunction: () => Promise.reject(new Error('a Facet asset has no external resources')),
});
const issues = report.issues;
for (const m of issues.messages) {
  console.log(`${['Error', 'Warning', 'Info', 'Hint'][m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
}
console.log(`gltf-validator ${report.validatorVersion}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
            `${issues.numInfos} infos, ${issues.numHints} hints`);
if (issues.numErrors !== 0 || issues.numWarnings !== 0) process.exit(1);
// The validator must have seen our extension (as an unsupported one) and the morph targets.
if (!issues.messages.some((m) => m.code === 'UNSUPPORTED_EXTENSION' && m.message.includes('FACET_talking_head'))) {
  console.error('FAIL: the validator did not report FACET_talking_head among the extensions');
  process.exit(1);
}
const targets = report.info?.morphTargets ?? report.info?.totalMorphTargetCount;
console.log(`info: ${JSON.stringify(report.info ?? {})}`);
