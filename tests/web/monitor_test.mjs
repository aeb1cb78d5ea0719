// SPDX-License-Identifier: MIT
// `halemu run --monitor` in headless Chromium: the page updates live while the run goes
// (paced --rtf 2), every frame shown is a row of the run's trace.csv (knee angle and time),
// the page hears the end of the run; the server listens on loopback.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { launch, openPage, check, readTrace, rowAt, startHalemu, patientFirmware, main } from './browser.mjs';

// One paced run watched by the page, with the firmware's bus-silence timeouts relaxed
// (patientFirmware). Should the firmware still stop the run early (summary.json: died
// during the run), the run is retried, at most three times; every other failure fails at once.
main('live monitor', async () => {
  for (let attempt = 1; ; attempt++) {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'halemu-monitor-'));
    try {
      await watchOneRun(dir);
      fs.rmSync(dir, { recursive: true, force: true });
      return;
    } catch (e) {
      let died = false;
      try {
        died = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8')).firmware.died_during_run;
      } catch (_) { /* no summary: not that case */ }
      if (!died || attempt >= 3) throw e;
      console.log(`attempt ${attempt}: the firmware stopped the run early (machine too loaded?), again: ${e.message}`);
      fs.rmSync(dir, { recursive: true, force: true });
    }
  }
});

async function watchOneRun(dir) {
  const scenario = path.join(process.env.HALEMU_WORLDS, process.env.HALEMU_MONITOR_SCENARIO || 'sit-to-stand.yaml');
  const rtf = process.env.HALEMU_MONITOR_RTF || '2';
  const shotAt = Number(process.env.HALEMU_MONITOR_SCREENSHOT_AT || 6);  // s of simulated time
  // the browser and its page first: the paced run (16 s at 2x: 8 s) must not be over before
  // it looks (on a loaded machine opening the page once took longer than the whole run:
  // ERR_CONNECTION_REFUSED, the server already gone)
  const { browser } = await launch();
  const { page, errors } = await openPage(browser);
  const { child, match } = await startHalemu(
    ['run', scenario, '--out', dir, '--no-progress', '--monitor=0', '--rtf', rtf,
      '--firmware', patientFirmware(path.dirname(dir))],
    /monitor on (http:\/\/127\.0\.0\.1:\d+\/)/);
  const samples = [];
  let finished = false;
  let shot = false;
  try {
    await page.goto(match[1]);
    await page.waitForFunction(() => window.halemuMonitor && window.halemuMonitor.frames > 0, null, { timeout: 20000 });
    // sample what the page shows until the run ends
    for (let i = 0; i < 800 && !finished; i++) {
      const s = await page.evaluate(() => ({ t: Number(document.getElementById('stick').dataset.t),
        knee: Number(document.getElementById('stick').dataset.kneeDeg), frames: window.halemuMonitor.frames,
        finished: window.halemuMonitor.finished, phase: document.querySelector('.phase').textContent }));
      samples.push(s);
      finished = s.finished;
      if (process.env.HALEMU_MONITOR_SCREENSHOT && !shot && s.t >= shotAt) {
        shot = true;
        await page.screenshot({ path: process.env.HALEMU_MONITOR_SCREENSHOT, fullPage: true });
      }
      await page.waitForTimeout(50);
    }
    check(errors.filter((e) => !/events/.test(e)).length === 0, 'console / page errors:\n' + errors.join('\n'));
  } finally {
    await browser.close();
  }
  const { code } = await child.exited;
  check(code === 0 || code === 1, `halemu run exit ${code}`);
  check(finished, 'the page heard the end of the run');
  // it moved while the run went: many distinct, increasing times
  const times = [...new Set(samples.map((s) => s.t))];
  check(times.length >= 5, `${times.length} distinct frames seen`);
  for (let i = 1; i < samples.length; i++) check(samples[i].t >= samples[i - 1].t, 'frame times never go back');
  // every frame shown is the trace's row at that time
  const trace = readTrace(path.join(dir, 'trace.csv'));
  const kc = trace.col('theta_knee_l_true');
  for (const s of samples) {
    const r = rowAt(trace, s.t);
    check(r >= 0, `frame t=${s.t} is a trace row`);
    check(Math.abs(trace.rows[r][kc] * 180 / Math.PI - s.knee) < 0.01, `t=${s.t}: knee ${s.knee} vs trace ${trace.rows[r][kc] * 180 / Math.PI}`);
  }
  // the last frame is the run's last row
  const lastT = trace.rows[trace.rows.length - 1][trace.col('t')];
  check(Math.abs(samples[samples.length - 1].t - lastT) < 1e-6, `last frame t=${samples[samples.length - 1].t} vs ${lastT}`);
}
