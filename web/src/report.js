// SPDX-License-Identifier: MIT
// The run report (report.html of every `halemu run`): renderRunReport(root, data) draws the
// verdict table and every plot from one data object (docs/report.md, "The data object").
// The page embeds that object as JSON in <script id="halemu-data">; this bundle renders it.
import {
  timeChart, xyChart, verdictTable, eventTable, phaseLegend, connectGroup, pairs, allCharts,
  phaseName, echarts, section, dataTable,
} from './plots.js';
import { FAULT_NAMES } from './faults.js';
import './style.css';

const DEG = 180 / Math.PI;
const JOINTS = ['hip', 'knee', 'ankle'];
const SIDES = [['l', 'left'], ['r', 'right']];
const JOINT_COLORS = { hip: '#1f77b4', knee: '#d62728', ankle: '#2ca02c' };
const PAD_COLORS = { toe: '#9467bd', ball: '#ff7f0e', heel: '#17becf' };

function column(data, name) {
  const c = data.series[name];
  return c === undefined ? null : c;
}

function hasData(col) {
  return !!col && col.some((v) => v !== null);
}

function meta(data) {
  return data.meta || {};
}

function header(root, data) {
  const s = data.summary || {};
  const h = document.createElement('header');
  const title = document.createElement('h1');
  title.textContent = 'halemu run report: ' + (s.scenario || '?');
  const p = document.createElement('p');
  p.className = 'facts';
  const facts = [
    ['backend', s.backend], ['mode', s.mode], ['seed', s.seed],
    ['simulated', s.sim_time_s !== undefined ? Number(s.sim_time_s).toFixed(3) + ' s of ' + s.duration_s + ' s' : '?'],
    ['real-time factor', s.real_time_factor !== undefined ? Number(s.real_time_factor).toFixed(2) : '?'],
    ['bus', s.bus ? s.bus.profile_description + ', load max ' + (100 * s.bus.load_max).toFixed(1) + ' %' : '?'],
    ['firmware', s.firmware ? s.firmware.status : '?'],
  ];
  p.innerHTML = '';
  for (const [k, v] of facts) {
    const span = document.createElement('span');
    span.innerHTML = '<b></b> ';
    span.firstChild.textContent = k + ':';
    span.append(String(v));
    p.append(span);
  }
  h.append(title, p);
  if (s.command_line) {
    const code = document.createElement('code');
    code.className = 'replay';
    code.textContent = s.command_line;
    h.append(code);
  }
  root.append(h);
}

/** Renders the whole report into root from the data object (see docs/report.md). */
export function renderRunReport(root, data) {
  const m = meta(data);
  const t = data.series.t;
  const common = {
    phases: data.phases || [],
    events: (data.summary && data.summary.events) || [],
    xMin: t.length ? t[0] : 0,
    xMax: t.length ? t[t.length - 1] : 1,
  };
  const timeCharts = [];
  const add = (grid, cfg) => {
    const c = timeChart(grid, { ...common, ...cfg });
    timeCharts.push(c);
    return c;
  };

  header(root, data);
  verdictTable(root, data.summary || {});
  eventTable(root, common.events, FAULT_NAMES);
  phaseLegend(root);
  for (const n of m.notes || []) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = 'Note: ' + n;
    root.append(p);
  }
  if (m.decimation && m.decimation.bucket_periods > 1) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = 'Time plots: ' + m.decimation.rows_in + ' control periods shown as the min/max envelope of ' +
      m.decimation.bucket_periods + '-period buckets (' + m.decimation.rows_out + ' points per signal); ' +
      'peaks are kept, timing within one bucket. Verdicts come from the full-rate ground truth.';
    root.append(p);
  }

  // joint angles per leg: true (solid), the firmware's measurement (dotted) and its
  // reference (dashed, TELEMETRY_JOINT_REFS) where the trace has one
  const angles = section(root, 'Joint angles',
    'Solid: ground truth; dotted: what the firmware measured (TELEMETRY_JOINTS); dashed: the ' +
    'firmware\'s reference (TELEMETRY_JOINT_REFS; the ankle has one only while it holds an angle, ' +
    'in the descent and when the COP is lost, and follows the COP otherwise). Flexion positive, degrees.');
  for (const [s, leg] of SIDES) {
    const series = [];
    for (const j of JOINTS) {
      const base = `theta_${j}_${s}`;
      series.push({ name: `${j} true`, data: pairs(t, column(data, base + '_true'), DEG), color: JOINT_COLORS[j] });
      series.push({ name: `${j} measured`, data: pairs(t, column(data, base + '_meas'), DEG), color: JOINT_COLORS[j], dotted: true });
      const ref = column(data, base + '_ref');
      if (hasData(ref)) {
        series.push({ name: `${j} reference`, data: pairs(t, ref, DEG), color: JOINT_COLORS[j], dashed: true, width: 2, opacity: 0.6 });
      }
    }
    add(angles, { title: `${leg} leg: hip, knee, ankle`, yName: 'deg', series, digits: 1 });
  }

  // torques normalised by body weight with the power units' limits
  const mass = m.body_mass_kg || 1;
  const torque = section(root, 'Joint torques',
    `Commanded (dashed) and applied (solid) torque per body mass (${mass} kg), N m/kg, flexion ` +
    'positive; dotted: the power unit\'s torque rating.');
  JOINTS.forEach((j, ji) => {
    const series = [];
    for (const [s, leg] of SIDES) {
      const i = (s === 'l' ? 0 : 3) + ji;
      const lim = m.torque_limit_Nm ? m.torque_limit_Nm[i] / mass : null;
      const color = s === 'l' ? '#1f77b4' : '#d62728';
      series.push({ name: `${leg} applied`, data: pairs(t, column(data, `tau_${j}_${s}_applied`), 1 / mass), color,
        limits: lim !== null && s === 'l' ? [lim, -lim] : [], limitLabel: 'rating' });
      series.push({ name: `${leg} commanded`, data: pairs(t, column(data, `tau_${j}_${s}_cmd`), 1 / mass), color, dashed: true });
    }
    // the axis spans the rating: how close to its limit each unit works
    const lim = m.torque_limit_Nm ? Math.max(m.torque_limit_Nm[ji], m.torque_limit_Nm[3 + ji]) / mass : null;
    add(torque, { title: `${j} torque`, yName: 'N m/kg', series,
      yMin: lim ? -Math.ceil(11 * lim) / 10 : undefined, yMax: lim ? Math.ceil(11 * lim) / 10 : undefined });
  });

  // COP in % of the support polygon, the reference region, the path on the feet
  const cop = section(root, 'Centre of pressure',
    'A-P COP in % of the support polygon (0 % heel pads, 100 % toe pads): the firmware\'s ' +
    '(from its FRF sensors) and the true one; shaded band: the firmware\'s reference region.');
  const pct = (x) => (m.pad_x_m ? 100 * (x - m.pad_x_m[2]) / (m.pad_x_m[0] - m.pad_x_m[2]) : null);
  const bands = [];
  if (m.cop_region_m) {
    bands.push({ y0: pct(m.cop_region_m[0]), y1: pct(m.cop_region_m[1]), color: 'rgba(40,170,80,0.18)', name: 'reference region' });
  }
  const copSeries = [
    { name: 'firmware', data: pairs(t, column(data, 'cop_pct')), color: '#d62728' },
    { name: 'true', data: pairs(t, column(data, 'cop_pct_true')), color: '#333' },
  ];
  const copRef = column(data, 'cop_ref_x_meas');
  if (hasData(copRef) && m.pad_x_m) {
    copSeries.push({ name: 'reference', data: t.map((tt, i) => [tt, copRef[i] === null ? null : pct(copRef[i])]), color: '#2ca02c', dashed: true });
  }
  if (m.cop_pct_within) {
    copSeries[1].limits = m.cop_pct_within;
    copSeries[1].limitLabel = 'pass range';
  }
  add(cop, { title: 'COP A-P, % of the support polygon', yName: '%', series: copSeries, bands, yMin: -20, yMax: 120, digits: 1 });
  // the M-L COP beside it (issue 18): from the mid-point of the ankle axes, his left positive
  const yTrue = column(data, 'y_cop_true');
  if (hasData(yTrue)) {
    const mlSeries = [
      { name: 'from the FRF readings', data: pairs(t, column(data, 'y_cop_meas'), 1000), color: '#d62728' },
      { name: 'true', data: pairs(t, yTrue, 1000), color: '#333' },
    ];
    if (m.foot_y_m) {
      mlSeries[1].limits = [-1000 * m.foot_y_m, 1000 * m.foot_y_m];
      mlSeries[1].limitLabel = 'foot centre lines';
    }
    add(cop, { title: 'COP M-L, mm from the mid-point of the ankles (his left positive)', yName: 'mm', series: mlSeries, digits: 1 });
  }
  if (data.ml_cop_by_phase && data.ml_cop_by_phase.length) {
    const mm = (v) => (v === null || v === undefined ? null : (1000 * v).toFixed(1));
    dataTable(cop, {
      id: 'ml-cop-by-phase',
      columns: ['phase', 'from, s', 'to, s', 'loaded periods', 'M-L COP mean, mm', 'std, mm', 'min, mm', 'max, mm'],
      rows: data.ml_cop_by_phase.map((p) => ({
        data: { phase: p.phase },
        cells: [phaseName(p.phase), p.t0.toFixed(3), p.t1.toFixed(3), p.samples, mm(p.mean_m), mm(p.std_m), mm(p.min_m), mm(p.max_m)],
      })),
    });
  }

  if (data.cop_path && m.pad_x_m) {
    const path = data.cop_path;
    const feet = [];
    for (const [s, leg] of SIDES) {
      const y = (s === 'l' ? 1 : -1) * (m.foot_y_m || 0.09);
      const w = (m.foot_width_m || 0.1) / 2;
      const x0 = m.pad_x_m[2];
      const x1 = m.pad_x_m[2] + (m.foot_length_m || 0.24);
      feet.push({ name: `${leg} foot`, outline: true, silent: true, color: '#888', width: 1.5,
        data: [[y - w, x0], [y + w, x0], [y + w * 1.15, x1 - 0.06], [y, x1], [y - w * 1.15, x1 - 0.06], [y - w, x0]] });
    }
    const yl = m.foot_y_m || 0.09;
    const poly = { name: 'support polygon', outline: true, silent: true, color: '#2ca02c', dashed: true,
      data: [[-yl, m.pad_x_m[2]], [yl, m.pad_x_m[2]], [yl, m.pad_x_m[0]], [-yl, m.pad_x_m[0]], [-yl, m.pad_x_m[2]]] };
    const copBands = m.cop_region_m ? [{ y0: m.cop_region_m[0], y1: m.cop_region_m[1], color: 'rgba(40,170,80,0.15)', name: 'reference region' }] : [];
    xyChart(cop, {
      title: 'COP path on the feet (seen from above, loaded feet only)',
      xName: 'M-L, m (wearer\'s left on the left)', yName: 'A-P from the ankle axis, m', xInverse: true,
      xMin: -0.3, xMax: 0.3, yMin: -0.12, yMax: 0.28, height: 420, bands: copBands,
      series: [...feet, poly,
        { name: 'firmware COP', data: path.y_meas.map((y, i) => [y, path.x_meas[i]]).filter((p) => p[0] !== null && p[1] !== null), color: '#d62728', width: 1 },
        { name: 'true COP', data: path.y_true.map((y, i) => [y, path.x_true[i]]), color: '#333', width: 1 }],
    });
  }

  // the feet, the seat, the trunk, the bus
  const forces = section(root, 'Forces, trunk and bus');
  for (const [s, leg] of SIDES) {
    const series = [];
    for (const pad of ['toe', 'ball', 'heel']) {
      series.push({ name: `${pad}`, data: pairs(t, column(data, `frf_${pad}_${s}`)), color: PAD_COLORS[pad] });
      series.push({ name: `${pad} true`, data: pairs(t, column(data, `frf_${pad}_${s}_true`)), color: PAD_COLORS[pad], dashed: true, hidden: true });
    }
    add(forces, { title: `FRF ${leg} shoe, per pad (measured; true hidden)`, yName: 'N', series, digits: 1 });
  }
  add(forces, { title: 'Seat force and hoist tension', yName: 'N', digits: 1, series: [
    { name: 'seat force', data: pairs(t, column(data, 'seat_force')), color: '#8c564b' },
    { name: 'hoist tension', data: pairs(t, column(data, 'hoist_force')), color: '#e377c2' },
  ] });
  const trunkSeries = [{ name: 'trunk true', data: pairs(t, column(data, 'trunk_angle'), DEG), color: '#333' }];
  if (hasData(column(data, 'trunk_angle_meas'))) {
    trunkSeries.push({ name: 'trunk (firmware)', data: pairs(t, column(data, 'trunk_angle_meas'), DEG), color: '#d62728', dashed: true });
  }
  add(forces, { title: 'Trunk angle (forward positive)', yName: 'deg', series: trunkSeries, digits: 1 });
  add(forces, { title: 'Bus load per control period', yName: '%', yMin: 0, digits: 1, series: [
    { name: 'bus load', data: pairs(t, column(data, 'bus_load'), 100), color: '#7f7f7f' },
  ] });

  connectGroup(timeCharts);
  window.halemuReport = {
    ready: true,
    charts: allCharts().map((c) => ({ title: c.getDom().parentElement.querySelector('h3').textContent,
      points: Number(c.getDom().dataset.points) })),
    phaseName,
  };
}

export { echarts };
/** The building blocks, for other report pages (compare, campaign). */
export * as plots from './plots.js';

// the page: render the embedded data
const el = document.getElementById('halemu-data');
if (el) {
  const root = document.getElementById('app') || document.body;
  renderRunReport(root, JSON.parse(el.textContent));
}
