// SPDX-License-Identifier: MIT
// Small fixtures of the compare and campaign browser tests: short seated worlds (a copy of
// worlds/faults/seated.yaml cut to a shorter duration, its firmware parameters file made
// absolute), one that passes and one whose verdict fails, and a CSV reader for campaign.csv.
import fs from 'node:fs';
import path from 'node:path';

/**
 * Writes into dir: seated-short.yaml (passes: seated, no transfer) and seated-stand.yaml (the
 * same world asked to be standing by 1 s: fails standing_reached_by_s). Returns their paths.
 */
export function shortWorlds(dir, duration_s = 1.5) {
  const worlds = process.env.HALEMU_WORLDS;
  const src = fs.readFileSync(path.join(worlds, 'faults/seated.yaml'), 'utf8');
  const params = path.join(worlds, 'firmware/trial-patient.yaml');
  const text = src
    .replace(/^duration_s: .*$/m, `duration_s: ${duration_s}`)
    .replace(/params_file: .*$/m, `params_file: ${params}`);
  if (text === src || !text.includes(params)) throw new Error('worlds/faults/seated.yaml changed shape: fix tests/web/fixtures.mjs');
  fs.mkdirSync(dir, { recursive: true });
  const pass = path.join(dir, 'seated-short.yaml');
  const fail = path.join(dir, 'seated-stand.yaml');
  fs.writeFileSync(pass, text.replace(/^name: .*$/m, 'name: seated-short'));
  fs.writeFileSync(fail, text.replace(/^name: .*$/m, 'name: seated-stand') + '  standing_reached_by_s: 1.0\n');
  return { pass, fail };
}

/** CSV text (RFC 4180 quoting) as an array of objects keyed by the header. */
export function parseCsv(text) {
  const records = [];
  let field = '';
  let record = [];
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"' && text[i + 1] === '"') { field += '"'; i++; } else if (ch === '"') quoted = false; else field += ch;
    } else if (ch === '"') {
      quoted = true;
    } else if (ch === ',') {
      record.push(field); field = '';
    } else if (ch === '\n') {
      record.push(field); records.push(record); record = []; field = '';
    } else {
      field += ch;
    }
  }
  if (field !== '' || record.length) { record.push(field); records.push(record); }
  const [head, ...rows] = records;
  return rows.map((r) => Object.fromEntries(head.map((h, i) => [h, r[i]])));
}
