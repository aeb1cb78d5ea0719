// SPDX-License-Identifier: MIT
// The report of `halemu compare` (report.html next to comparison.json): renderCompareReport(
// root, data) draws the verdict agreement, both engines' nominal runs on the same axes, the
// event times and their distributions over the perturbed runs, and every signal's measured
// difference against its tolerance and the dt vs dt/2 convergence floor (docs/report.md).
import {
  timeChart, connectGroup, pairs, allCharts, phaseLegend, dataTable, stripChart, barChart,
  section, phaseName, echarts,
} from './plots.js';
import './style.css';

const DEG = 180 / Math.PI;
const JOINTS = ['hip', 'knee', 'ankle'];
const SIDES = [['l', 'left'], ['r', 'right']];
const JOINT_COLORS = { hip: '#1f77b4', knee: '#d62728', ankle: '#2ca02c' };
const PAD_COLORS = { toe: '#9467bd', ball: '#ff7f0e', heel: '#17becf' };
// engine 0 solid, engine 1 dashed (and its own colour where one colour per engine)
const ENGINE_COLORS = ['#1f4e99', '#d9480f'];

function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}

function num(v, digits = 4) {
  if (v === null || v === undefined || !Number.isFinite(Number(v))) return '-';
  return String(Number(Number(v).toPrecision(digits)));
}

/** A quantity's display unit and scale: radians shown in degrees. */
function display(unit) {
  return unit === 'rad' ? { unit: 'deg', scale: DEG } : { unit, scale: 1 };
}

function passCell(v) {
  if (v === null || v === undefined) return { text: '-', cls: 'na' };
  return v ? { text: 'pass', cls: 'pass' } : { text: 'FAIL', cls: 'fail' };
}

function okCell(ok, yes = 'yes', no = 'NO') {
  return ok ? { text: yes, cls: 'pass' } : { text: no, cls: 'fail' };
}

function header(root, c, data) {
  const h = el('header');
  h.append(el('h1', 'halemu compare: ' + c.scenario));
  const facts = el('p', undefined, 'facts');
  for (const [k, v] of [
    ['engines', c.backends.join(' vs ')], ['seed', c.seed],
    ['runs per engine', `nominal + ${c.runs_per_engine} perturbed + one at h/2`],
    ['physics step', `${c.physics_step_us} us (h/2 = ${c.half_step_us} us)`],
    ['control period', c.control_period_us + ' us'], ['duration', c.duration_s + ' s'],
    ['wall time', num(c.wall_time_s, 3) + ' s'],
  ]) {
    const span = el('span');
    span.append(el('b', k + ':'), ' ' + v);
    facts.append(span);
  }
  h.append(facts);
  if (c.command_line) h.append(el('code', c.command_line, 'replay'));
  // each engine's nominal run report
  const links = el('p', undefined, 'links');
  links.append('Run reports: ');
  for (const e of data.engines) {
    if (e.report) {
      const a = el('a', `${e.backend} nominal`);
      a.href = e.report;
      links.append(a, ' ');
    }
  }
  for (const r of data.runs || []) {
    if (r.report && r.kind !== 'nominal') {
      const a = el('a', r.id);
      a.href = r.report;
      a.className = 'minor';
      links.append(a, ' ');
    }
  }
  h.append(links);
  root.append(h);
}

function overall(root, c) {
  const box = el('section', undefined, 'verdicts');
  const ok = c.result === 'consistent';
  const head = el('div', `${c.result.toUpperCase()}  ${c.backends.join(' vs ')}`, 'overall ' + (ok ? 'pass' : 'fail'));
  head.id = 'overall';
  box.append(head);
  // the verdicts of both engines side by side, agreement red / green
  box.append(el('h3', 'Verdict agreement (nominal, h/2, and passes over the perturbed repetitions)'));
  const [a, b] = c.backends;
  dataTable(box, {
    id: 'verdict-agreement',
    columns: ['verdict', `${a}`, `${b}`, `${a} h/2`, `${b} h/2`, `${a} passes`, `${b} passes`, 'agree'],
    rows: c.verdicts.map((v) => ({
      cls: v.agree ? 'agree' : 'disagree',
      data: { name: v.name, agree: v.agree },
      cells: [v.name, passCell(v.nominal[a]), passCell(v.nominal[b]), passCell(v.half_step[a]),
        passCell(v.half_step[b]), `${v.passes[a]}/${v.runs[a]}`, `${v.passes[b]}/${v.runs[b]}`,
        okCell(v.agree)],
    })),
  });
  if ((c.reasons || []).length) {
    const ul = el('ul', undefined, 'failures');
    for (const r of c.reasons) ul.append(el('li', r));
    box.append(ul);
  }
  root.append(box);
}

/** Both engines' nominal runs on the same axes. */
function signalPlots(root, c, data) {
  const engines = data.engines.map((e, i) => ({ ...e, i }));
  const live = engines.filter((e) => e.data);
  for (const e of engines) {
    if (!e.data) root.append(el('p', `No plots of ${e.backend}: ${e.error || 'no data'}`, 'note'));
  }
  if (!live.length) return [];
  const base = live[0].data;
  const t0 = Math.min(...live.map((e) => e.data.series.t[0] ?? 0));
  const t1 = Math.max(...live.map((e) => e.data.series.t[e.data.series.t.length - 1] ?? 1));
  const events = [];
  for (const e of live) {
    for (const ev of (e.data.summary && e.data.summary.events) || []) {
      events.push({ t: ev.t, kind: ev.kind, detail: e.backend + (ev.detail ? ': ' + ev.detail : '') });
    }
  }
  const common = { phases: base.phases || [], events, xMin: t0, xMax: t1 };
  const charts = [];
  const add = (grid, cfg) => {
    const ch = timeChart(grid, { ...common, ...cfg });
    charts.push(ch);
    return ch;
  };
  // one series per engine of one column
  const per = (name, column, scale, color, extra = {}) => live.map((e) => ({
    name: `${name} ${e.backend}`, data: pairs(e.data.series.t, e.data.series[column], scale),
    color: color || ENGINE_COLORS[e.i], dashed: e.i === 1, ...extra,
  }));

  const angles = section(root, 'Joint angles, both engines',
    `Ground truth of the nominal runs; solid: ${c.backends[0]}, dashed: ${c.backends[1]}. ` +
    `Phases shaded as ${live[0].backend}'s firmware showed them. Flexion positive, degrees.`);
  for (const [s, leg] of SIDES) {
    const series = [];
    for (const j of JOINTS) series.push(...per(j, `theta_${j}_${s}_true`, DEG, JOINT_COLORS[j]));
    add(angles, { title: `${leg} leg: hip, knee, ankle`, yName: 'deg', series, digits: 1 });
  }
  const mass = (base.meta && base.meta.body_mass_kg) || 1;
  const torques = section(root, 'Joint torques applied, both engines',
    `Applied by the power units, per body mass (${mass} kg), N m/kg; blue left, red right; ` +
    `solid ${c.backends[0]}, dashed ${c.backends[1]}.`);
  for (const j of JOINTS) {
    add(torques, { title: `${j} torque`, yName: 'N m/kg', series: [
      ...per('left', `tau_${j}_l_applied`, 1 / mass, '#1f77b4'),
      ...per('right', `tau_${j}_r_applied`, 1 / mass, '#d62728'),
    ] });
  }
  const cop = section(root, 'Centre of pressure, pad forces, seat, trunk, CoM');
  add(cop, { title: 'COP A-P, % of the support polygon (true; the firmware\'s hidden)', yName: '%', yMin: -20, yMax: 120, digits: 1,
    series: [...per('true', 'cop_pct_true', 1), ...per('firmware', 'cop_pct', 1, '#888', { hidden: true })] });
  for (const [s, leg] of SIDES) {
    const series = [];
    for (const pad of ['toe', 'ball', 'heel']) series.push(...per(pad, `frf_${pad}_${s}_true`, 1, PAD_COLORS[pad]));
    add(cop, { title: `Pad forces, ${leg} shoe (true)`, yName: 'N', series, digits: 1 });
  }
  add(cop, { title: 'Seat force', yName: 'N', series: per('seat', 'seat_force', 1), digits: 1 });
  add(cop, { title: 'Trunk angle (forward positive)', yName: 'deg', series: per('trunk', 'trunk_angle', DEG), digits: 1 });
  add(cop, { title: 'Centre of mass', yName: 'm', series: [
    ...per('x', 'com_x', 1, '#2ca02c'), ...per('z', 'com_z', 1, '#8c564b')] });
  connectGroup(charts);
  return charts;
}

/** Every signal's difference against its tolerance and the convergence floor. */
function signalTable(root, c) {
  const [a, b] = c.backends;
  const grid = section(root, 'Signals: measured difference vs tolerance and floor',
    `RMS and max of ${a} - ${b} (nominal runs, common clock). Floor: ${c.tolerances.floor_factor} x the sum of ` +
    `both engines' dt vs dt/2 differences (what neither engine resolves); limit: the larger of tolerance and ` +
    'floor; within "spread": the nominal pair exceeds the limit but the median over the nominal and perturbed ' +
    'pairs does not. Tolerances from ' + (c.tolerances.sources || []).join(', ') + '.');
  const wrap = el('div', undefined, 'wide');
  grid.append(wrap);
  dataTable(wrap, {
    id: 'signal-table',
    columns: ['signal', 'quantity', 'unit', 'RMS diff', 'max diff', 'at t, s', 'tolerance RMS / max',
      `conv. ${a} RMS`, `conv. ${b} RMS`, 'floor RMS / max', 'limit RMS / max', 'median pair RMS / max', 'within', 'consistent'],
    rows: c.signals.map((s) => {
      const d = display(s.unit);
      const f = (v) => num(v === null ? null : v * d.scale);
      return {
        cls: s.consistent ? 'agree' : 'disagree',
        data: { column: s.column, consistent: s.consistent, within: s.within },
        cells: [s.column, s.quantity, d.unit, f(s.difference.rms), f(s.difference.max), num(s.difference.t_max),
          `${f(s.tolerance.rms)} / ${f(s.tolerance.max)}`, f(s.convergence[a].rms), f(s.convergence[b].rms),
          `${f(s.floor.rms)} / ${f(s.floor.max)}`, `${f(s.limit.rms)} / ${f(s.limit.max)}`,
          s.pair_median ? `${f(s.pair_median.rms)} / ${f(s.pair_median.max)}` : '-', s.within,
          okCell(s.consistent)],
      };
    }),
  });
  // per quantity: the worst measured difference over its limit, against 1
  const quantities = [...new Set(c.signals.map((s) => s.quantity))];
  const worst = (q, key, bound) => Math.max(...c.signals.filter((s) => s.quantity === q)
    .map((s) => (s[bound][key] > 0 && s.difference[key] !== null ? s.difference[key] / s[bound][key] : 0)));
  barChart(grid, {
    title: 'Per quantity: worst difference over its tolerance (bars) and over its limit (tolerance or floor)',
    xName: 'measured / bound (1 = at the bound)', categories: quantities, refLine: 1, refName: 'bound',
    series: [
      { name: 'max / tolerance', color: '#9aa9c9', data: quantities.map((q) => worst(q, 'max', 'tolerance')) },
      { name: 'RMS / tolerance', color: '#c9d3e6', data: quantities.map((q) => worst(q, 'rms', 'tolerance')) },
      { name: 'max / limit', color: '#1f4e99', data: quantities.map((q) => worst(q, 'max', 'limit')) },
      { name: 'RMS / limit', color: '#5b7fc4', data: quantities.map((q) => worst(q, 'rms', 'limit')) },
    ],
  });
  // the convergence floor per signal: each engine's h vs h/2 RMS against the tolerance
  const names = c.signals.map((s) => s.column);
  barChart(grid, {
    title: 'Convergence: each engine\'s h vs h/2 RMS difference over the tolerance RMS',
    xName: 'RMS(h - h/2) / tolerance RMS', categories: names, refLine: 1, refName: 'tolerance',
    series: [a, b].map((e, i) => ({ name: e, color: ENGINE_COLORS[i],
      data: c.signals.map((s) => (s.tolerance.rms > 0 && s.convergence[e].rms !== null ? s.convergence[e].rms / s.tolerance.rms : null)) })),
  });
}

/** Event times: nominal per engine, the distributions over the perturbed runs. */
function eventSection(root, c) {
  const [a, b] = c.backends;
  const grid = section(root, `Events (${c.events.length})`,
    'Phase entries and the oracle\'s events, matched by name. Distribution: over each engine\'s perturbed ' +
    `repetitions (mean +- std, min .. max, present/runs); limit: max(tolerance ${c.tolerances.event_time_s} s, floor) + ` +
    `${c.tolerances.spread_sigmas} standard errors.`);
  const wrap = el('div', undefined, 'wide');
  grid.append(wrap);
  if (!c.events.length) {
    wrap.append(el('p', 'no event in either engine\'s runs', 'note'));
    return;
  }
  const dist = (d) => (d.present ? `${num(d.mean)} +- ${num(d.std, 2)} (${num(d.min)} .. ${num(d.max)}) ${d.present}/${d.runs}` : `absent 0/${d.runs}`);
  dataTable(wrap, {
    id: 'compare-event-table',
    columns: ['event', `${a} t, s`, `${b} t, s`, 'difference, s', `${a} perturbed`, `${b} perturbed`,
      `conv. ${a} / ${b}, s`, 'limit, s', 'consistent', 'note'],
    rows: c.events.map((e) => ({
      cls: e.consistent ? 'agree' : 'disagree',
      data: { name: e.name, consistent: e.consistent },
      cells: [e.name, num(e.nominal_t[a]), num(e.nominal_t[b]), num(e.nominal_difference_s), dist(e.distribution[a]),
        dist(e.distribution[b]), `${num(e.convergence_s[a])} / ${num(e.convergence_s[b])}`, num(e.limit_s),
        okCell(e.consistent), e.note || ''],
    })),
  });
  // the times as points: perturbed runs small, nominal large
  const cats = c.events.map((e) => e.name);
  const series = [];
  [a, b].forEach((eng, i) => {
    const off = i === 0 ? -0.15 : 0.15;
    series.push({ name: `${eng} perturbed`, color: ENGINE_COLORS[i], symbolSize: 7, opacity: 0.6,
      data: c.events.flatMap((e, k) => e.distribution[eng].times.filter((x) => x !== null).map((x) => [x, k + off])) });
    series.push({ name: `${eng} nominal`, color: ENGINE_COLORS[i], symbol: i === 0 ? 'diamond' : 'triangle', symbolSize: 13,
      data: c.events.flatMap((e, k) => (e.nominal_t[eng] === null ? [] : [[e.nominal_t[eng], k + off]])) });
  });
  stripChart(grid, { title: 'Event times per engine (nominal and perturbed runs)', xName: 't, s', categories: cats, series });
}

/** Renders the whole compare report into root from the data object (docs/report.md). */
export function renderCompareReport(root, data) {
  const c = data.comparison;
  header(root, c, data);
  overall(root, c);
  phaseLegend(root);
  const charts = signalPlots(root, c, data);
  signalTable(root, c);
  eventSection(root, c);
  window.halemuReport = {
    ready: true,
    timeCharts: charts.length,
    charts: allCharts().map((ch) => ({ title: ch.getDom().parentElement.querySelector('h3').textContent,
      points: Number(ch.getDom().dataset.points) })),
    phaseName,
  };
}

export { echarts };

// the page: render the embedded data
const dataEl = document.getElementById('halemu-data');
if (dataEl) renderCompareReport(document.getElementById('app') || document.body, JSON.parse(dataEl.textContent));
