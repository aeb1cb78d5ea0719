// SPDX-License-Identifier: MIT
// `halemu view DIR` in headless Chromium: the replay page served on loopback; moving the
// time slider moves the stick figure, whose knee angle and knee position are the trace's
// (forward kinematics recomputed here from trace.csv and the page's body lengths).
import path from 'node:path';
import { launch, openPage, check, readTrace, rowAt, startHalemu, main } from './browser.mjs';

const dir = process.env.HALEMU_RUN_DIR;

main('halemu view slider', async () => {
  const trace = readTrace(path.join(dir, 'trace.csv'));
  const { child, match } = await startHalemu(['view', dir, '--port', '0'], /http:\/\/127\.0\.0\.1:(\d+)\//);
  const { browser } = await launch();
  try {
    const { page, errors } = await openPage(browser);
    await page.goto(match[0]);
    await page.waitForFunction(() => window.halemuMonitor && window.halemuMonitor.ready);
    const frames = await page.evaluate(() => window.halemuMonitor.frames);
    const body = await page.evaluate(() => JSON.parse(document.getElementById('halemu-data').textContent).config.body);
    check(frames > 10, `${frames} replay frames`);
    const seen = [];
    for (const f of [0.05, 0.5, 0.95]) {
      const i = Math.floor(f * (frames - 1));
      await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, String(i));
      const d = await page.$eval('#stick', (s) => ({ ...s.dataset }));
      // the left shank's knee end as drawn
      const shank = await page.$$eval('#stick line', (ls) => ls.map((l) => [l.getAttribute('x2'), l.getAttribute('y2')]));
      const t = Number(d.t);
      const r = rowAt(trace, t);
      check(r >= 0, `slider time ${t} is a trace row`);
      const knee = trace.rows[r][trace.col('theta_knee_l_true')];
      const ankle = trace.rows[r][trace.col('theta_ankle_l_true')];
      check(Math.abs(Number(d.kneeDeg) - knee * 180 / Math.PI) < 0.01, `t=${t}: knee ${d.kneeDeg} deg vs trace ${knee * 180 / Math.PI}`);
      // knee point: ankle + shank (sin, cos) of the shank angle (= ankle angle, foot flat)
      const kx = body.shank_length_m * Math.sin(ankle);
      const kz = body.ankle_height_m + body.shank_length_m * Math.cos(ankle);
      check(Math.abs(Number(d.kneeX) - kx) < 1e-3 && Math.abs(Number(d.kneeZ) - kz) < 1e-3, `t=${t}: knee at ${d.kneeX},${d.kneeZ} vs ${kx},${kz}`);
      check(shank.some(([x, z]) => Math.abs(Number(x) - kx) < 1e-3 && Math.abs(Number(z) - kz) < 1e-3), `t=${t}: a drawn shank ends at the knee`);
      seen.push({ t, knee: Number(d.kneeDeg), kx, kz });
    }
    check(seen[0].t < seen[1].t && seen[1].t < seen[2].t, 'slider times increase');
    // play advances the slider (from a quarter of the run)
    await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, String(Math.floor(0.25 * (frames - 1))));
    const before = Number(await page.$eval('#slider', (s) => s.value));
    await page.click('#play');
    await page.waitForTimeout(600);
    await page.click('#play');
    const after = Number(await page.$eval('#slider', (s) => s.value));
    check(after > before, `play: slider ${before} -> ${after}`);
    check(errors.length === 0, 'console / page errors:\n' + errors.join('\n'));
    if (process.env.HALEMU_VIEW_SCREENSHOT) {
      await page.$eval('#slider', (s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }, String(Math.floor(Number(process.env.HALEMU_VIEW_SCREENSHOT_AT || 0.5) * (frames - 1))));
      await page.screenshot({ path: process.env.HALEMU_VIEW_SCREENSHOT, fullPage: true });
    }
  } finally {
    await browser.close();
    child.kill('SIGTERM');
  }
  const { code } = await child.exited;
  check(code === 0, `halemu view exit ${code} after SIGTERM`);
});
