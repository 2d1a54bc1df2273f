#!/usr/bin/env node
// Validates one GLB (or .gltf) file with the Khronos glTF-Validator and prints the
// validator's report as JSON on stdout.
// Exit status: 0 = no errors (warnings/infos/hints allowed), 1 = the report has errors,
// 2 = bad usage, unreadable file or the validator could not parse the asset at all.
// Used by tests/core/io/export_validator_test.cpp; install with `npm ci` (scripts/setup.sh).
'use strict';

const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function main() {
  const file = process.argv[2];
  if (!file || process.argv.length > 3) {
    console.error('usage: node validate.js FILE.glb');
    return 2;
  }
  let bytes;
  try {
    bytes = fs.readFileSync(file);
  } catch (e) {
    console.error(`validate.js: cannot read '${file}': ${e.message}`);
    return 2;
  }
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: path.basename(file),
    maxIssues: 0,            // 0 = report every issue, so a failing test shows them all
    writeTimestamp: false,   // reports of the same file are byte-identical
    // Resources outside the file (a .gltf's .bin or images) are resolved beside it.
    externalResourceFunction: (uri) =>
      fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))),
  });
  console.log(JSON.stringify(report, null, 2));
  return report.issues.numErrors > 0 ? 1 : 0;
}

main().then(
  (code) => { process.exitCode = code; },
  (err) => {
    console.error(`validate.js: the validator rejected '${process.argv[2]}': ${err}`);
    process.exitCode = 2;
  });
