// SPDX-License-Identifier: MIT
// The report of a real `halemu campaign` (two 1.5 s seated worlds, one of which fails its
// verdict, nominal and one sensor fault, two seeds: 8 runs with the real firmware) in headless
// Chromium: loads offline with no console error; the pass-rate matrix, computed here from
// campaign.csv, is the page's cell by cell (runs, passed, red / green), every run link opens
// that run's own report.html; the failing runs are listed with campaign.csv's reason and
// replay command; every plot has data. Also `--json`: one object that agrees with
// campaign.json.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { launch, openPage, check, main, patientFirmware } from './browser.mjs';
import { shortWorlds, parseCsv } from './fixtures.mjs';

const root = path.join(path.dirname(process.env.HALEMU_RUN_DIR), 'campaign');

main('report of a real campaign', async () => {
  fs.rmSync(root, { recursive: true, force: true });
  const worlds = shortWorlds(path.join(root, 'worlds'));
  const file = path.join(root, 'tiny.yaml');
  fs.writeFileSync(file, [
    'name: tiny',
    `scenarios: [${worlds.pass}, ${worlds.fail}]`,
    'seeds: [1, 2]',
    'nominal: true',
    'triggers:',
    '  - {at_s: 0.5}',
    'faults:',
    '  - {id: S2, target: knee_r, offset_deg: 15}',
    '',
  ].join('\n'));
  const dir = path.join(root, 'out');
  const r = spawnSync(process.env.HALEMU, ['campaign', file, '--jobs', '2', '--out', dir,
    '--firmware', patientFirmware(root), '--json'], { encoding: 'utf8' });
  check(r.status === 1, `halemu campaign exited ${r.status} (a run fails by design): ${r.stderr}`);
  const json = JSON.parse(r.stdout);
  const cj = JSON.parse(fs.readFileSync(path.join(dir, 'campaign.json'), 'utf8'));
  check(json.command === 'campaign' && json.out_dir === dir && json.exit_code === 1, '--json header');
  check(json.pass === cj.pass && json.failed === cj.failed && json.runs === cj.runs, '--json figures vs campaign.json');
  check(json.failures.length === cj.rows.filter((x) => !x.pass).length, '--json failures');
  check(json.report === path.join(dir, 'report.html'), '--json report');

  const rows = parseCsv(fs.readFileSync(path.join(dir, 'campaign.csv'), 'utf8'));
  check(rows.length === 8, `${rows.length} runs in campaign.csv`);
  const failed = rows.filter((x) => x.pass !== 'true');
  check(failed.length >= 4, `${failed.length} failing runs (seated-stand fails by design)`);
  // the expected matrix, from the CSV: (scenario, fault case) x trigger
  const expected = new Map();
  for (const x of rows) {
    const fcase = x.fault_ids === 'nominal' ? 'nominal' : x.faults.replace(',' + x.trigger, '');
    const key = `${x.scenario}|${fcase}|${x.trigger || '-'}`;
    const e = expected.get(key) || { runs: [], passed: 0 };
    e.runs.push(x.run);
    e.passed += x.pass === 'true' ? 1 : 0;
    expected.set(key, e);
  }

  const { browser } = await launch();
  try {
    const { page, errors } = await openPage(browser, { width: 1400, height: 1000 });
    await page.route(/^(?!file:)/, (route) => { errors.push('network: ' + route.request().url()); route.abort(); });
    await page.goto('file://' + path.join(dir, 'report.html'));
    await page.waitForFunction(() => window.halemuReport && window.halemuReport.ready, null, { timeout: 30000 });
    const overall = await page.$eval('#overall', (e) => e.textContent);
    check(overall.startsWith(cj.pass ? 'PASS' : 'FAIL'), `banner '${overall}'`);

    // the matrix, cell by cell
    const cells = await page.evaluate(() => {
      const heads = [...document.querySelectorAll('#matrix thead th')].map((th) => th.textContent);
      return [...document.querySelectorAll('#matrix tbody tr')].flatMap((tr) => [...tr.children].slice(2).map((td, i) => ({
        scenario: tr.dataset.scenario, fcase: tr.dataset.case,
        trigger: heads[i + 2] === 'no fault (nominal)' ? '-' : heads[i + 2].replace(/^trigger /, ''),
        cls: td.className, count: td.querySelector('b') ? td.querySelector('b').textContent : '',
        rate: td.dataset.rate, background: getComputedStyle(td).backgroundColor,
        links: [...td.querySelectorAll('.run-link')].map((a) => ({ run: a.dataset.run, href: a.getAttribute('href') })),
      })));
    });
    const shown = cells.filter((c) => !c.cls.includes('empty'));
    check(shown.length === expected.size, `${shown.length} matrix cells vs ${expected.size}`);
    for (const c of shown) {
      const e = expected.get(`${c.scenario}|${c.fcase}|${c.trigger}`);
      check(e, `cell ${c.scenario} / ${c.fcase} / ${c.trigger} is in campaign.csv`);
      check(c.count === `${e.passed}/${e.runs.length}`, `cell ${c.fcase} ${c.count} vs ${e.passed}/${e.runs.length}`);
      check(c.cls.includes(e.passed === e.runs.length ? 'pass' : 'fail'), `cell ${c.fcase} colour ${c.cls}`);
      // a heat map: the cell's colour is its pass rate's (one colour per rate)
      check(Number(c.rate) === e.passed / e.runs.length, `cell ${c.fcase} rate ${c.rate}`);
      check(c.links.map((l) => l.run).sort().join() === e.runs.slice().sort().join(), `cell ${c.fcase} links its runs`);
      for (const l of c.links) {
        check(l.href === `runs/${l.run}/report.html`, `link of ${l.run}: ${l.href}`);
        check(fs.existsSync(path.join(dir, l.href)), `${l.href} exists`);
      }
    }
    const colourOf = new Map();
    for (const c of shown) {
      check(!colourOf.has(c.rate) || colourOf.get(c.rate) === c.background, `rate ${c.rate}: one colour`);
      colourOf.set(c.rate, c.background);
    }
    check(new Set(colourOf.values()).size === colourOf.size, `different rates, different colours: ${[...colourOf]}`);
    // a run link opens that run's own report
    const first = shown[0].links[0];
    const sub = await browser.newPage();
    await sub.goto('file://' + path.join(dir, first.href));
    await sub.waitForFunction(() => window.halemuReport && window.halemuReport.ready, null, { timeout: 30000 });
    const cmd = await sub.$eval('code.replay', (e) => e.textContent);
    check(cmd.includes(`/runs/${first.run}`), `the linked report is ${first.run}'s`);
    await sub.close();

    // the failing runs with campaign.csv's reason and replay command
    const frows = await page.$$eval('#failures tbody tr', (trs) => trs.map((tr) => ({
      run: tr.dataset.run, cells: [...tr.children].map((td) => td.textContent) })));
    check(frows.length === failed.length, `${frows.length} failure rows vs ${failed.length}`);
    for (const f of failed) {
      const row = frows.find((x) => x.run === f.run);
      check(row && row.cells[4] === f.failed_verdicts && row.cells[5] === f.command, `failure row of ${f.run}`);
    }
    // every chart has data
    const charts = await page.evaluate(() => window.halemuReport.charts);
    check(charts.length >= 1, 'charts');
    for (const c of charts) check(c.points > 0, `chart '${c.title}' has no data`);
    check(errors.length === 0, 'console / page errors:\n' + errors.join('\n'));
    if (process.env.HALEMU_CAMPAIGN_SCREENSHOT) {
      await page.screenshot({ path: process.env.HALEMU_CAMPAIGN_SCREENSHOT, fullPage: true });
    }
  } finally {
    await browser.close();
  }
});
