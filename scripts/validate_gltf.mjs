#!/usr/bin/env node
// validate_gltf.mjs - runs the Khronos glTF validator (npm package gltf-validator, pinned in
// scripts/node/package.json; install with `npm install --prefix scripts/node`) on each file.
//
//   node scripts/validate_gltf.mjs FILE.gltf|FILE.glb...
//
// Prints one line per file: its error/warning/info/hint counts and the error and warning
// messages. External resources (.bin, images) are read relative to the glTF file, so missing
// or malformed ones are reported too. Exit codes: 0 every file clean (zero errors AND zero
// warnings), 1 any error or warning or unreadable file, 2 usage, 77 validator module missing
// (ctest SKIP_RETURN_CODE).
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import fs from 'node:fs/promises';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
let validator;
try {
    // Resolve from scripts/node, where the pinned copy lives, not from the caller's directory.
    validator = createRequire(path.join(here, 'node', 'package.json'))('gltf-validator');
} catch (e) {
    console.error('validate_gltf: gltf-validator not installed (run: npm install --prefix scripts/node)');
    process.exit(77);
}

const files = process.argv.slice(2);
if (files.length === 0) {
    console.error('usage: node scripts/validate_gltf.mjs FILE...');
    process.exit(2);
}

const oneLine = (s) => String(s).replace(/[\r\n]+/g, ' ');
let failed = false;
for (const file of files) {
    let bytes;
    try {
        bytes = new Uint8Array(await fs.readFile(file));
    } catch (e) {
        console.log(`${file}: cannot read: ${oneLine(e.message)}`);
        failed = true;
        continue;
    }
    const dir = path.dirname(path.resolve(file));
    let report;
    try {
        report = await validator.validateBytes(bytes, {
            uri: path.basename(file),
            maxIssues: 0,
            writeTimestamp: false,
            externalResourceFunction: async (uri) =>
                new Uint8Array(await fs.readFile(path.resolve(dir, decodeURIComponent(uri)))),
        });
    } catch (e) {
        console.log(`${file}: validator rejected the file: ${oneLine(e)}`);
        failed = true;
        continue;
    }
    const is = report.issues;
    const bad = is.messages.filter((m) => m.severity <= 1)
        .map((m) => `${m.severity === 0 ? 'E' : 'W'} ${m.code} ${m.pointer || ''} ${oneLine(m.message)}`.trim());
    console.log(`${file}: ${is.numErrors} errors, ${is.numWarnings} warnings, ${is.numInfos} infos, ` +
        `${is.numHints} hints${bad.length ? ': ' + bad.join('; ') : ''}`);
    if (is.numErrors > 0 || is.numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
