// Runs the Khronos glTF validator (npm gltf-validator, installed next to this script by
// scripts/install-deps.sh) on one .glb/.gltf file. Prints the JSON report; exits 0 when the file has
// no errors and no warnings (infos and hints are printed, not failed: a skin that no mesh uses is
// reported as UNUSED_OBJECT info, which is how an armature without a mesh looks), 1 when it has,
// 2 when the file or the validator cannot be loaded (the CTest test treats 2 as "skip").
import { readFileSync } from "node:fs";
import { basename } from "node:path";

const file = process.argv[2];
if (!file) {
  console.error("usage: node validate_gltf.mjs FILE.glb");
  process.exit(2);
}
let validator;
try {
  validator = await import("gltf-validator");
} catch (e) {
  console.error(`validate_gltf: the gltf-validator package is not installed (${e.message});` +
                " run scripts/install-deps.sh");
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(readFileSync(file));
} catch (e) {
  console.error(`validate_gltf: cannot read ${file}: ${e.message}`);
  process.exit(2);
}
const validate = validator.validateBytes ?? validator.default.validateBytes;
let report;
try {
  report = await validate(bytes, { uri: basename(file), maxIssues: 0 });
} catch (e) {
  console.error(`validate_gltf: ${file} is not a glTF/GLB the validator can read: ${e}`);
  process.exit(1);
}
console.log(JSON.stringify(report, null, 2));
const { numErrors, numWarnings, numInfos } = report.issues;
console.error(`validate_gltf: ${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
process.exit(numErrors > 0 || numWarnings > 0 ? 1 : 0);
