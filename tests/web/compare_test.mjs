// SPDX-License-Identifier: MIT
// The report of a real `halemu compare` (a 1.5 s seated world, Bullet vs ODE, the real
// firmware, one perturbed repetition) in headless Chromium: loads offline with no console
// error; the banner, the verdict agreement table, the signal table and the event table match
// comparison.json; every plot has data; both engines are on the same axes, each with the
// extremes of its own nominal trace.csv (read here, independently of the C++ extraction);
// the links to the runs' reports resolve.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { launch, openPage, check, readTrace, main, patientFirmware } from './browser.mjs';
import { shortWorlds } from './fixtures.mjs';

const root = path.join(path.dirname(process.env.HALEMU_RUN_DIR), 'compare');
const near = (a, b, rel = 1e-3) => Math.abs(a - b) <= rel * Math.max(1, Math.abs(b));

main('report of a real comparison', async () => {
  fs.rmSync(root, { recursive: true, force: true });
  const worlds = shortWorlds(path.join(root, 'worlds'), Number(process.env.HALEMU_COMPARE_DURATION || 1.5));
  const scenario = process.env.HALEMU_COMPARE_SCENARIO || worlds.pass;
  const firmware = patientFirmware(root);
  const dir = path.join(root, 'out');
  const r = spawnSync(process.env.HALEMU, ['compare', scenario, '--runs', process.env.HALEMU_COMPARE_RUNS || '1',
    '--jobs', '2', '--out', dir, '--firmware', firmware, '--quiet'], { encoding: 'utf8' });
  check(r.status === 0 || r.status === 1, `halemu compare exited ${r.status}: ${r.stderr}`);
  check(r.stdout === '', `--quiet printed: ${r.stdout}`);
  const cmp = JSON.parse(fs.readFileSync(path.join(dir, 'comparison.json'), 'utf8'));
  const [a, b] = cmp.backends;

  const { browser } = await launch();
  try {
    const { page, errors } = await openPage(browser, { width: 1400, height: 1000 });
    await page.route(/^(?!file:)/, (route) => { errors.push('network: ' + route.request().url()); route.abort(); });
    await page.goto('file://' + path.join(dir, 'report.html'));
    await page.waitForFunction(() => window.halemuReport && window.halemuReport.ready, null, { timeout: 30000 });

    // the banner is the result
    const overall = await page.$eval('#overall', (e) => e.textContent);
    check(overall.startsWith(cmp.result.toUpperCase()), `banner '${overall}' vs result ${cmp.result}`);

    // verdict agreement: one row per comparison.json verdict, each engine's outcome, agree
    const vrows = await page.$$eval('#verdict-agreement tbody tr', (trs) => trs.map((tr) => ({
      name: tr.dataset.name, agree: tr.dataset.agree === 'true',
      cells: [...tr.children].map((td) => ({ text: td.textContent, cls: td.className })) })));
    check(cmp.verdicts.length > 0 && vrows.length === cmp.verdicts.length, `${vrows.length} agreement rows vs ${cmp.verdicts.length}`);
    const word = (v) => (v === null ? '-' : v ? 'pass' : 'FAIL');
    for (const v of cmp.verdicts) {
      const row = vrows.find((x) => x.name === v.name);
      check(row, `agreement row for ${v.name}`);
      check(row.agree === v.agree, `${v.name}: agree ${row.agree} vs ${v.agree}`);
      check(row.cells[1].text === word(v.nominal[a]) && row.cells[2].text === word(v.nominal[b]), `${v.name} nominal cells`);
      check(row.cells[5].text === `${v.passes[a]}/${v.runs[a]}` && row.cells[6].text === `${v.passes[b]}/${v.runs[b]}`, `${v.name} passes`);
      check(row.cells[7].cls === (v.agree ? 'pass' : 'fail'), `${v.name} agree cell colour`);
    }

    // signals: one row per compared signal, its RMS difference (deg for angles) and verdict
    const srows = await page.$$eval('#signal-table tbody tr', (trs) => trs.map((tr) => ({
      column: tr.dataset.column, consistent: tr.dataset.consistent === 'true', within: tr.dataset.within,
      cells: [...tr.children].map((td) => td.textContent) })));
    check(srows.length === cmp.signals.length, `${srows.length} signal rows vs ${cmp.signals.length}`);
    for (const s of cmp.signals) {
      const row = srows.find((x) => x.column === s.column);
      check(row && row.consistent === s.consistent && row.within === s.within, `signal ${s.column}`);
      const scale = s.unit === 'rad' ? 180 / Math.PI : 1;
      if (s.difference.rms !== null) check(near(parseFloat(row.cells[3]), s.difference.rms * scale), `${s.column} RMS ${row.cells[3]} vs ${s.difference.rms * scale}`);
    }
    // events: one row per event, the nominal times
    const erows = await page.$$eval('#compare-event-table tbody tr', (trs) => trs.map((tr) => ({
      name: tr.dataset.name, consistent: tr.dataset.consistent === 'true', cells: [...tr.children].map((td) => td.textContent) })));
    check(erows.length === cmp.events.length, `${erows.length} event rows vs ${cmp.events.length}`);
    for (const e of cmp.events) {
      const row = erows.find((x) => x.name === e.name);
      check(row && row.consistent === e.consistent, `event ${e.name}`);
      if (e.nominal_t[a] !== null) check(near(parseFloat(row.cells[1]), e.nominal_t[a]), `${e.name} ${a} time`);
    }

    // every chart has data
    const charts = await page.evaluate(() => [...document.querySelectorAll('.chart')].map((el) => {
      const opt = window.HalemuCompare.echarts.getInstanceByDom(el).getOption();
      return { title: el.parentElement.querySelector('h3').textContent,
        series: opt.series.map((s) => ({ name: s.name, data: (s.data || []).map((p) => (Array.isArray(p) ? p[1] : p)) })) };
    }));
    check(charts.length >= 13, `${charts.length} charts`);
    for (const c of charts) {
      const n = c.series.reduce((k, s) => k + s.data.filter((y) => y !== null && y !== undefined).length, 0);
      check(n > 0, `chart '${c.title}' has no data`);
    }
    // both engines on the left leg's axes, each with its own trace's knee extremes
    const left = charts.find((c) => c.title.startsWith('left leg'));
    for (const eng of [a, b]) {
      const s = left.series.find((x) => x.name === `knee ${eng}`);
      check(s, `left leg chart has 'knee ${eng}'`);
      const run = cmp.runs.find((x) => x.backend === eng && x.kind === 'nominal');
      const trace = readTrace(path.join(dir, run.trace));
      const col = trace.col('theta_knee_l_true');
      const knee = trace.rows.map((row) => row[col] * 180 / Math.PI);
      const plotted = s.data.filter((y) => y !== null);
      check(near(Math.max(...plotted), Math.max(...knee)) && near(Math.min(...plotted), Math.min(...knee)),
        `${eng} knee extremes ${Math.min(...plotted)}..${Math.max(...plotted)} vs trace ${Math.min(...knee)}..${Math.max(...knee)}`);
    }
    // the links to the runs' own reports resolve to files
    const hrefs = await page.$$eval('p.links a', (as) => as.map((x) => x.getAttribute('href')));
    check(hrefs.length === cmp.runs.length, `${hrefs.length} run links vs ${cmp.runs.length} runs`);
    for (const h of hrefs) check(!h.startsWith('/') && fs.existsSync(path.join(dir, h)), `link ${h} resolves`);

    check(errors.length === 0, 'console / page errors:\n' + errors.join('\n'));
    if (process.env.HALEMU_COMPARE_SCREENSHOT) {
      await page.screenshot({ path: process.env.HALEMU_COMPARE_SCREENSHOT, fullPage: true,
        clip: { x: 0, y: 0, width: 1400, height: Number(process.env.HALEMU_SCREENSHOT_HEIGHT || 1900) } });
    }
  } finally {
    await browser.close();
  }
});
