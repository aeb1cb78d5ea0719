// SPDX-License-Identifier: MIT
// The report of a real run in headless Chromium: loads offline with no console error, the
// verdict table matches summary.json, every plot has data, the plotted extremes and the
// phase stretches match trace.csv (read here, independently of the C++ extraction).
import fs from 'node:fs';
import path from 'node:path';
import { launch, openPage, check, readTrace, main } from './browser.mjs';

const dir = process.env.HALEMU_RUN_DIR;

main('report of a real run', async () => {
  const summary = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8'));
  const trace = readTrace(path.join(dir, 'trace.csv'));
  const { browser } = await launch();
  try {
    const { page, errors } = await openPage(browser, { width: 1400, height: 1000 });
    // offline: any request off the file itself is an error
    await page.route(/^(?!file:)/, (route) => { errors.push('network: ' + route.request().url()); route.abort(); });
    await page.goto('file://' + path.join(dir, 'report.html'));
    await page.waitForFunction(() => window.halemuReport && window.halemuReport.ready, null, { timeout: 30000 });

    // the verdict table: one row per verdict of summary.json, pass/fail and the value
    const overall = await page.$eval('#overall', (e) => e.textContent);
    check(overall.startsWith(summary.pass ? 'PASS' : 'FAIL'), `banner '${overall}' vs pass=${summary.pass}`);
    const rows = await page.$$eval('#verdict-table tbody tr', (trs) => trs.map((tr) => ({
      name: tr.dataset.name, pass: tr.dataset.pass === 'true', cls: tr.className,
      cells: [...tr.children].map((td) => td.textContent) })));
    check(summary.verdicts.length > 0, 'the run has verdicts');
    for (const v of summary.verdicts) {
      const r = rows.find((x) => x.name === v.name);
      check(r, `row for verdict ${v.name}`);
      check(r.pass === v.pass && r.cls === (v.pass ? 'pass' : 'fail'), `verdict ${v.name}: page ${r.pass} vs ${v.pass}`);
      check(r.cells[1] === (v.pass ? 'pass' : 'FAIL'), `verdict ${v.name} result cell`);
      if (v.value === null) check(r.cells[2] === 'never observed', `${v.name} null value`);
      else check(Math.abs(parseFloat(r.cells[2]) - v.value) <= 1e-3 * Math.max(1, Math.abs(v.value)), `${v.name} value ${r.cells[2]} vs ${v.value}`);
    }

    // every chart has data; the plotted series as the page holds them
    const charts = await page.evaluate(() => [...document.querySelectorAll('.chart')].map((el) => {
      const opt = window.HalemuReport.echarts.getInstanceByDom(el).getOption();
      const title = el.parentElement.querySelector('h3').textContent;
      const series = opt.series.map((s) => ({ name: s.name, data: s.data.map((p) => p[1]), x: s.data.map((p) => p[0]),
        areas: s.markArea && s.markArea.data ? s.markArea.data.length : 0 }));
      return { title, series };
    }));
    check(charts.length >= 12, `${charts.length} charts`);
    for (const c of charts) {
      const n = c.series.reduce((k, s) => k + s.data.filter((y) => y !== null && y !== undefined).length, 0);
      check(n > 0, `chart '${c.title}' has no data`);
    }

    // the left knee's extremes are the trace's (the envelope keeps them; 5 digits)
    const left = charts.find((c) => c.title.startsWith('left leg'));
    const knee = left.series.find((s) => s.name === 'knee true').data.filter((y) => y !== null);
    const col = trace.col('theta_knee_l_true');
    const kneeTrace = trace.rows.map((r) => r[col] * 180 / Math.PI);
    const near = (a, b) => Math.abs(a - b) <= 1e-3 * Math.max(1, Math.abs(b));
    check(near(Math.max(...knee), Math.max(...kneeTrace)), `knee max ${Math.max(...knee)} vs ${Math.max(...kneeTrace)}`);
    check(near(Math.min(...knee), Math.min(...kneeTrace)), `knee min ${Math.min(...knee)} vs ${Math.min(...kneeTrace)}`);

    // the firmware's references (TELEMETRY_JOINT_REFS): per leg, a dashed series for every
    // joint whose theta_<joint>_<side>_ref column has a value, with the trace's extremes; the
    // hip and the knee always have one (the ankle only in the descent or a COP loss)
    for (const [s, leg] of [['l', 'left'], ['r', 'right']]) {
      const chart = charts.find((c) => c.title.startsWith(`${leg} leg`));
      for (const j of ['hip', 'knee', 'ankle']) {
        const rc = trace.col(`theta_${j}_${s}_ref`);
        check(rc >= 0, `trace.csv has theta_${j}_${s}_ref`);
        const refTrace = trace.rows.map((r) => r[rc] * 180 / Math.PI).filter((v) => !Number.isNaN(v));
        const series = chart.series.find((x) => x.name === `${j} reference`);
        if (j !== 'ankle') check(refTrace.length > trace.rows.length / 2, `${j}_${s} reference in most rows of trace.csv`);
        if (refTrace.length === 0) {
          check(!series, `${leg} ${j}: a reference series without a reference in trace.csv`);
          continue;
        }
        check(series, `${leg} leg: no '${j} reference' series`);
        const plotted = series.data.filter((y) => y !== null && y !== undefined);
        check(plotted.length > 0, `${leg} ${j} reference has no data`);
        check(near(Math.max(...plotted), Math.max(...refTrace)), `${leg} ${j} reference max ${Math.max(...plotted)} vs ${Math.max(...refTrace)}`);
        check(near(Math.min(...plotted), Math.min(...refTrace)), `${leg} ${j} reference min ${Math.min(...plotted)} vs ${Math.min(...refTrace)}`);
        // and where the trace has none, neither has the plot (before the first frame)
        const firstTrace = trace.rows.find((r) => !Number.isNaN(r[rc]))[trace.col('t')];
        const firstPlot = series.x[series.data.findIndex((y) => y !== null && y !== undefined)];
        check(firstPlot >= firstTrace - 0.05, `${leg} ${j} reference plotted from ${firstPlot} s, trace from ${firstTrace} s`);
      }
    }

    // the phases shaded: one area per stretch of a known phase in trace.csv
    const pc = trace.col('phase');
    let stretches = 0;
    let last = 'start';
    for (const r of trace.rows) {
      const p = Number.isNaN(r[pc]) ? -1 : r[pc];
      if (p !== last) { if (p >= 0) stretches++; last = p; }
    }
    const shaded = left.series.find((s) => s.name === 'phases / events').areas;
    check(shaded === stretches, `${shaded} shaded phase stretches vs ${stretches} in trace.csv`);

    check(errors.length === 0, 'console / page errors:\n' + errors.join('\n'));
    if (process.env.HALEMU_SCREENSHOT) {
      // the top: header, verdicts, events, joint angles and torques
      await page.screenshot({ path: process.env.HALEMU_SCREENSHOT, fullPage: true,
        clip: { x: 0, y: 0, width: 1400, height: Number(process.env.HALEMU_SCREENSHOT_HEIGHT || 2000) } });
    }
  } finally {
    await browser.close();
  }
});
