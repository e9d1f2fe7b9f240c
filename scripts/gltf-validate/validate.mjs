// Runs the Khronos glTF validator on each file named on the command line.
//
//   node scripts/gltf-validate/validate.mjs FILE...
//
// Prints one line per file, `FILE: N errors, M warnings, I infos, H hints`, followed by
// the first few errors and warnings (code, JSON pointer, message). External resources of
// a .gltf (a .bin beside it) are read relative to that file. Exits 1 if any file has an
// error or cannot be validated at all, 2 on wrong usage, 0 otherwise.
//
// Install once with `npm ci` (or `npm install`) in this folder.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const SHOWN = 5; // issues printed per file and severity
const SEVERITY = ["error", "warning", "info", "hint"];

/** Reads an external resource named by `uri`, relative to the file being validated. */
function resourceReader(file) {
  return (uri) => readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)));
}

/** Validates one file; returns true if it has no errors. */
async function validateFile(file) {
  let report;
  try {
    const bytes = new Uint8Array(await readFile(file));
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 1000,
      externalResourceFunction: resourceReader(file),
    });
  } catch (err) {
    console.log(`${file}: cannot validate: ${err}`);
    return false;
  }
  const issues = report.issues;
  console.log(
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
      `${issues.numInfos} infos, ${issues.numHints} hints`,
  );
  for (const severity of [0, 1]) {
    const shown = issues.messages.filter((m) => m.severity === severity).slice(0, SHOWN);
    for (const m of shown) {
      console.log(`  ${SEVERITY[severity]} ${m.code} at ${m.pointer ?? "(file)"}: ${m.message}`);
    }
  }
  return issues.numErrors === 0;
}

async function main(files) {
  if (files.length === 0) {
    console.error("usage: node validate.mjs FILE...");
    return 2;
  }
  let ok = true;
  for (const file of files) {
    ok = (await validateFile(file)) && ok;
  }
  return ok ? 0 : 1;
}

process.exitCode = await main(process.argv.slice(2));
