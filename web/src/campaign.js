// SPDX-License-Identifier: MIT
// The report of `halemu campaign` (report.html next to campaign.csv): renderCampaignReport(
// root, data) draws the pass-rate matrix (scenario and fault case x trigger, red / green,
// each cell linking to its runs' own report.html), the failing runs with their reasons and
// replay commands, the pass rates per fault class and the detection latencies (docs/report.md).
import { dataTable, barChart, stripChart, allCharts, echarts } from './plots.js';
import './style.css';

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}

function base(p) {
  return String(p).split('/').pop();
}

function num(v, digits = 4) {
  if (v === null || v === undefined || !Number.isFinite(Number(v))) return '-';
  return String(Number(Number(v).toPrecision(digits)));
}

/**
 * A run's fault case without its trigger: the campaign appends ",<trigger>" to each fault
 * that has no trigger of its own (docs/faults.md, "Campaigns").
 */
export function faultCase(row) {
  const t = row.trigger || '';
  const parts = (row.faults || []).map((f) => (t && f.endsWith(',' + t) ? f.slice(0, f.length - t.length - 1) : f));
  return parts.length ? parts.join(' + ') : 'nominal';
}

/** The matrix: rows (scenario, fault case) x columns (trigger), each cell its runs. */
export function campaignMatrix(rows) {
  const triggers = [];
  const keys = [];
  const cells = new Map();
  for (const r of rows) {
    const trig = r.trigger || '-';
    if (!triggers.includes(trig)) triggers.push(trig);
    const key = base(r.scenario) + '\u0000' + faultCase(r);
    if (!keys.includes(key)) keys.push(key);
    const k = key + '\u0000' + trig;
    if (!cells.has(k)) cells.set(k, []);
    cells.get(k).push(r);
  }
  return { triggers, keys, cells };
}

function header(root, c) {
  const h = el('header');
  h.append(el('h1', 'halemu campaign: ' + c.name));
  const facts = el('p', undefined, 'facts');
  for (const [k, v] of [['file', c.campaign_file], ['shard', c.shard], ['runs', `${c.completed} of ${c.runs} (matrix ${c.matrix_runs})`],
    ['failed', c.failed], ['interrupted', c.interrupted ? 'yes' : 'no']]) {
    const span = el('span');
    span.append(el('b', k + ':'), ' ' + v);
    facts.append(span);
  }
  h.append(facts);
  root.append(h);
  const box = el('section', undefined, 'verdicts');
  const head = el('div', `${c.pass ? 'PASS' : 'FAIL'}  ${c.completed - c.failed}/${c.completed} runs passed`, 'overall ' + (c.pass ? 'pass' : 'fail'));
  head.id = 'overall';
  box.append(head);
  root.append(box);
  return box;
}

/**
 * The heat-map colour of a pass rate (0..1): red at 0 through amber to green at 1, dark enough
 * for white text.
 */
export function passRateColor(rate) {
  const r = Math.max(0, Math.min(1, rate));
  return `hsl(${Math.round(4 + 136 * r)}, 68%, ${Math.round(44 - 14 * r)}%)`;
}

function matrix(parent, c, links) {
  const m = campaignMatrix(c.rows);
  parent.append(el('h2', 'Pass rate per fault case and trigger'));
  parent.append(el('p', 'A heat map: each cell runs passed / runs (seeds), coloured by its pass rate ' +
    '(scale below); \u2717 marks a failed run; the links open each run\'s own report (a run without one ' +
    'links its log).', 'note'));
  const scale = el('div', undefined, 'heat-scale');
  scale.append(el('span', '0 %'));
  const bar = el('span', undefined, 'heat-bar');
  bar.style.background = `linear-gradient(to right, ${[0, 0.25, 0.5, 0.75, 1].map(passRateColor).join(', ')})`;
  scale.append(bar, el('span', '100 % of its runs passed'));
  parent.append(scale);
  const wrap = el('div', undefined, 'matrix-wrap');
  const rows = m.keys.map((key) => {
    const [scenario, fcase] = key.split('\u0000');
    const cells = [scenario, { text: fcase, cls: 'case' }];
    let total = 0;
    let passed = 0;
    for (const trig of m.triggers) {
      const runs = m.cells.get(key + '\u0000' + trig) || [];
      if (!runs.length) {
        cells.push({ text: '', cls: 'empty' });
        continue;
      }
      const ok = runs.filter((r) => r.pass).length;
      total += runs.length;
      passed += ok;
      const node = document.createElement('div');
      node.append(el('b', `${ok}/${runs.length}`));
      for (const r of runs) {
        const l = links[r.run] || {};
        const href = l.report || l.log;
        const a = el(href ? 'a' : 'span', `${r.run}${r.pass ? '' : ' \u2717'}`, 'run-link ' + (r.pass ? 'pass' : 'fail'));
        if (href) a.href = href;
        a.title = `seed ${r.seed}: ${r.pass ? 'pass' : r.failed || 'fail'}`;
        a.dataset.run = r.run;
        node.append(' ', a);
      }
      cells.push({ node, cls: 'cell ' + (ok === runs.length ? 'pass' : 'fail'), title: trig,
        style: `background: ${passRateColor(ok / runs.length)}`, data: { rate: ok / runs.length } });
    }
    return { cells, data: { scenario, case: fcase, runs: total, passed } };
  });
  dataTable(wrap, { id: 'matrix', cls: 'matrix', rows,
    columns: ['scenario', 'fault case', ...m.triggers.map((t) => (t === '-' ? 'no fault (nominal)' : 'trigger ' + t))] });
  parent.append(wrap);
}

function failures(parent, c, links) {
  const failed = c.rows.filter((r) => !r.pass);
  parent.append(el('h2', `Failing runs (${failed.length})`));
  if (!failed.length) {
    parent.append(el('p', 'none: every run passed its verdicts', 'note'));
    return;
  }
  dataTable(parent, {
    id: 'failures',
    columns: ['run', 'scenario', 'faults', 'trigger', 'reason', 'replay'],
    rows: failed.map((r) => {
      const l = links[r.run] || {};
      return {
        cls: 'failed-run',
        data: { run: r.run },
        cells: [l.report || l.log ? { text: r.run, href: l.report || l.log } : r.run, base(r.scenario),
          (r.faults || []).join(' + ') || 'nominal', r.trigger || '-', { text: r.failed || `exit ${r.exit_code}`, cls: 'reason' },
          { text: r.command, code: true }],
      };
    }),
  });
}

function groups(parent, c) {
  parent.append(el('h2', 'Pass rate and detection time per fault class and per trigger'));
  const grid = el('div', undefined, 'grid');
  parent.append(grid);
  for (const [title, g, id] of [['fault class', c.by_fault, 'by-fault'], ['trigger', c.by_trigger, 'by-trigger']]) {
    const box = el('section', undefined, 'plot');
    box.append(el('h3', 'per ' + title));
    dataTable(box, {
      id,
      columns: [title, 'runs', 'passed', 'detection p50, s', 'p99, s', 'max, s'],
      rows: Object.entries(g).map(([name, v]) => ({
        data: { name, runs: v.runs, passed: v.passed },
        cells: [name, v.runs, { text: v.passed, cls: v.passed === v.runs ? 'pass' : 'fail' }, num(v.detection_p50_s),
          num(v.detection_p99_s), num(v.detection_max_s)],
      })),
    });
    grid.append(box);
  }
  const names = Object.keys(c.by_fault);
  barChart(grid, {
    title: 'Pass rate per fault class, %', xName: '% of runs passed', xMax: 100, categories: names,
    series: [{ name: 'passed', color: '#1b7f3b', data: names.map((n) => 100 * c.by_fault[n].passed / c.by_fault[n].runs) }],
  });
  // detection latencies of the first fault of each run, per fault class
  const lat = c.rows.filter((r) => r.detection_latency_s !== null && r.detection_latency_s !== undefined);
  if (lat.length) {
    const cats = [...new Set(lat.map((r) => (r.faults.length ? faultCase(r).split(',')[0] : 'nominal')))];
    stripChart(grid, {
      title: 'Detection latency of each run\'s first fault', xName: 's', categories: cats, xMin: 0,
      series: [true, false].map((ok) => ({ name: ok ? 'run passed' : 'run failed', color: ok ? '#1b7f3b' : '#c62828',
        data: lat.filter((r) => r.pass === ok).map((r) => [r.detection_latency_s, cats.indexOf(faultCase(r).split(',')[0])]) })),
    });
  }
}

/** Renders the whole campaign report into root from the data object (docs/report.md). */
export function renderCampaignReport(root, data) {
  const c = data.campaign;
  const links = data.links || {};
  const box = header(root, c);
  matrix(box, c, links);
  failures(box, c, links);
  groups(root, c);
  window.halemuReport = {
    ready: true,
    charts: allCharts().map((ch) => ({ title: ch.getDom().parentElement.querySelector('h3').textContent,
      points: Number(ch.getDom().dataset.points) })),
  };
}

export { echarts };

const dataEl = document.getElementById('halemu-data');
if (dataEl) renderCampaignReport(document.getElementById('app') || document.body, JSON.parse(dataEl.textContent));
