// Runs the Khronos glTF validator on a file and prints its issue counts and messages as one JSON line.
// Usage: LIGHTCAP_NPM_TOOLS=DIR node validate_gltf.mjs FILE.gltf   (DIR: where scripts/npm-tools.sh installed it)
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(process.env.LIGHTCAP_NPM_TOOLS + '/');
const validator = require('gltf-validator');
const file = process.argv[2];
const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), { uri: file, maxIssues: 1000 });
const issues = report.issues;
console.log(JSON.stringify({
  validator: report.validatorVersion,
  errors: issues.numErrors,
  warnings: issues.numWarnings,
  infos: issues.numInfos,
  hints: issues.numHints,
  messages: issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`),
}));
