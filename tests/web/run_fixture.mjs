// SPDX-License-Identifier: MIT
// CTest fixture of the browser tests: one real `halemu run` (sit-to-stand, or
// $HALEMU_FIXTURE_SCENARIO from worlds/) into
// $HALEMU_RUN_DIR. A finished run passes (exit 0) or fails its verdicts (exit 1): both leave
// a report; exit 2 (broken setup) fails the fixture.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { patientFirmware } from './browser.mjs';

const dir = process.env.HALEMU_RUN_DIR;
const scenario = path.join(process.env.HALEMU_WORLDS, process.env.HALEMU_FIXTURE_SCENARIO || 'sit-to-stand.yaml');
fs.rmSync(dir, { recursive: true, force: true });
fs.mkdirSync(dir, { recursive: true });
// the firmware with relaxed bus-silence timeouts (a loaded machine; see browser.mjs)
const firmware = patientFirmware(path.dirname(dir));
const r = spawnSync(process.env.HALEMU, ['run', scenario, '--out', dir, '--no-progress', '--firmware', firmware], { stdio: 'inherit' });
if (r.status !== 0 && r.status !== 1) {
  console.error(`FAIL run fixture: halemu exited ${r.status}`);
  process.exit(1);
}
for (const f of ['summary.json', 'trace.csv', 'report.html']) {
  if (!fs.existsSync(path.join(dir, f))) {
    console.error(`FAIL run fixture: no ${f} in ${dir}`);
    process.exit(1);
  }
}
console.log(`PASS run fixture (halemu exit ${r.status})`);
