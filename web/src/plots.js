// SPDX-License-Identifier: MIT
// Reusable plot building blocks of halemu's reports (run report now, compare and campaign
// reports later): time charts with the phases shaded and the events marked, an X-Y chart, the
// verdict table. Everything takes plain data; nothing here knows where the data came from.
import * as echarts from 'echarts/core';
import { LineChart, ScatterChart, BarChart } from 'echarts/charts';
import {
  GridComponent, TooltipComponent, LegendComponent, DataZoomComponent, MarkAreaComponent,
  MarkLineComponent, TitleComponent, ToolboxComponent,
} from 'echarts/components';
import { CanvasRenderer } from 'echarts/renderers';

echarts.use([LineChart, ScatterChart, BarChart, GridComponent, TooltipComponent, LegendComponent,
  DataZoomComponent, MarkAreaComponent, MarkLineComponent, TitleComponent, ToolboxComponent,
  CanvasRenderer]);

export { echarts };

/** Firmware phases (TELEMETRY_STATE.PHASE) and their shading colours. */
export const PHASES = [
  { name: 'sitting', color: 'rgba(120,120,120,0.10)' },
  { name: 'sit-to-stand', color: 'rgba(255,170,0,0.16)' },
  { name: 'standing', color: 'rgba(40,170,80,0.13)' },
  { name: 'stand-to-sit', color: 'rgba(60,120,230,0.15)' },
  { name: 'seating', color: 'rgba(160,90,200,0.14)' },
];

/** Name of a phase number (-1 or unknown: "no telemetry"). */
export function phaseName(p) {
  return p >= 0 && p < PHASES.length ? PHASES[p].name : 'no telemetry';
}

/** Colour of an event kind: faults and falls red, the rest grey-blue. */
export function eventColor(kind) {
  if (/fall|emergency|estop|fault|past_stop|unsupported|other_contact|hoist/.test(kind)) {
    return '#d62728';
  }
  return '#4a6fa5';
}

/** [[x, y], ...] from two columns; null y (unknown) stays a gap. */
export function pairs(xs, ys, scale = 1, offset = 0) {
  const out = new Array(xs.length);
  for (let i = 0; i < xs.length; i++) {
    const y = ys ? ys[i] : null;
    out[i] = [xs[i], y === null || y === undefined ? null : y * scale + offset];
  }
  return out;
}

let groupCounter = 0;
const charts = [];

/** Every chart made so far (tests and resizing). */
export function allCharts() {
  return charts;
}

/**
 * The header rows of a chart: the legend wrapped onto as many rows as its entries need (never
 * paged, so no entry hides behind an arrow), the toolbox on its own row below it (its icons
 * never cover a label inside the plot), the plot below both. Returns the legend and toolbox
 * options and the grid's top, px, for the chart's current width.
 */
export function headerRows(el, names, fontSize = 11) {
  const itemWidth = 14, itemGap = 6, rowHeight = 20;
  const ctx = document.createElement('canvas').getContext('2d');
  ctx.font = `${fontSize}px sans-serif`;
  const width = Math.max(200, el.clientWidth - 16);
  let rows = names.length ? 1 : 0;
  let x = 0;
  for (const n of names) {
    const w = itemWidth + 5 + ctx.measureText(n).width + itemGap;
    if (x > 0 && x + w > width) { rows++; x = 0; }
    x += w;
  }
  const legendHeight = rows * rowHeight + 6;
  return {
    legend: { top: 0, left: 0, right: 0, type: 'plain', itemWidth, itemGap, textStyle: { fontSize } },
    toolboxTop: legendHeight,
    gridTop: legendHeight + 18 + 16,  // the toolbox row, then room for the y axis' name
  };
}

/** A round axis start at or below `min` (0.001 s, the first period, starts the axis at 0). */
export function niceMin(min, max) {
  if (min === undefined || max === undefined || !(max > min)) return min;
  const step = 10 ** Math.floor(Math.log10((max - min) / 10));
  return Math.floor(min / step + 1e-9) * step;
}

function makeBox(parent, title, cls) {
  const box = document.createElement('section');
  box.className = 'plot ' + (cls || '');
  const h = document.createElement('h3');
  h.textContent = title;
  const el = document.createElement('div');
  el.className = 'chart';
  box.append(h, el);
  parent.append(box);
  return el;
}

// The first and last time stamp of any series (the axis' range when cfg gives none).
function firstT(series) {
  let t;
  for (const s of series) if (s.data.length && (t === undefined || s.data[0][0] < t)) t = s.data[0][0];
  return t;
}
function lastT(series) {
  let t;
  for (const s of series) {
    if (s.data.length && (t === undefined || s.data[s.data.length - 1][0] > t)) t = s.data[s.data.length - 1][0];
  }
  return t;
}

/**
 * A time chart. cfg: {title, yName, series: [{name, data: [[t, y]...], color, dashed, dotted,
 * width, opacity, hidden, limits: [y...]}], phases: [{phase, t0, t1}], events: [{t, kind, detail}], yMin, yMax,
 * group: charts sharing zoom and cursor, bands: [{y0, y1, color, name}]}.
 * Returns the ECharts instance.
 */
export function timeChart(parent, cfg) {
  const el = makeBox(parent, cfg.title, 'time');
  const head = headerRows(el, cfg.series.map((x) => x.name));
  el.style.height = (264 + head.gridTop) + 'px';  // the plot keeps its height under the legend
  const chart = echarts.init(el, null, { renderer: 'canvas' });
  const selected = {};
  const series = cfg.series.map((s) => {
    if (s.hidden) selected[s.name] = false;
    const out = {
      name: s.name, type: 'line', data: s.data, showSymbol: false, connectNulls: false,
      lineStyle: { width: s.width || 1.4, type: s.dotted ? 'dotted' : s.dashed ? 'dashed' : 'solid',
        opacity: s.opacity ?? 1 },
      emphasis: { disabled: true },
      sampling: 'lttb',
    };
    if (s.color) { out.color = s.color; out.itemStyle = { color: s.color }; }
    if (s.limits && s.limits.length) {
      out.markLine = {
        silent: true, symbol: 'none',
        lineStyle: { type: 'dotted', width: 1.2, color: s.color || '#a00' },
        label: { formatter: s.limitLabel || 'limit', position: 'insideEndTop', fontSize: 10 },
        data: s.limits.map((y) => ({ yAxis: y })),
      };
    }
    return out;
  });
  // phases shaded, fault intervals, events marked: on a series of their own (no data)
  const areas = (cfg.phases || []).filter((p) => p.phase >= 0).map((p) => [
    { xAxis: p.t0, name: phaseName(p.phase), itemStyle: { color: PHASES[p.phase].color } },
    { xAxis: p.t1 },
  ]);
  for (const b of cfg.bands || []) {
    areas.push([{ yAxis: b.y0, name: b.name || '', itemStyle: { color: b.color } }, { yAxis: b.y1 }]);
  }
  // events: thin lines, their names on hover (many events close together stay readable)
  const marks = (cfg.events || []).map((e) => ({
    xAxis: e.t, name: e.kind + (e.detail ? ': ' + e.detail : ''),
    lineStyle: { color: eventColor(e.kind), type: 'solid', width: 1, opacity: 0.8 },
    label: { show: false },
    emphasis: { label: { show: true, formatter: '{b}', fontSize: 10, position: 'insideEndTop' } },
  }));
  series.push({
    name: 'phases / events', type: 'line', data: [], silent: true,
    markArea: { silent: true, label: { show: true, position: 'insideTop', fontSize: 9, color: '#555' }, data: areas },
    markLine: { silent: false, symbol: 'none', data: marks },
    tooltip: { show: false },
  });
  chart.setOption({
    animation: false,
    grid: { left: 60, right: 20, top: head.gridTop, bottom: 52 },
    legend: { ...head.legend, selected, data: cfg.series.map((x) => x.name) },
    tooltip: {
      trigger: 'axis', axisPointer: { type: 'line' },
      valueFormatter: (v) => (v === null || v === undefined ? '-' : Number(v).toFixed(cfg.digits ?? 3)),
    },
    toolbox: { right: 0, top: head.toolboxTop, itemSize: 13,
      feature: { dataZoom: { yAxisIndex: 'none' }, restore: {}, saveAsImage: {} } },
    xAxis: { type: 'value', name: 't, s', nameLocation: 'end', nameGap: 4, max: cfg.xMax,
      min: niceMin(cfg.xMin ?? firstT(cfg.series), cfg.xMax ?? lastT(cfg.series)) },
    yAxis: { type: 'value', name: cfg.yName, min: cfg.yMin, max: cfg.yMax, scale: true, nameGap: 8,
      axisLabel: { formatter: (v) => String(Number(v.toPrecision(4))) } },
    dataZoom: [{ type: 'inside', xAxisIndex: 0, filterMode: 'none' },
      { type: 'slider', xAxisIndex: 0, height: 16, bottom: 6, filterMode: 'none' }],
    series,
  });
  if (cfg.group) chart.group = cfg.group;
  el.dataset.points = String(cfg.series.reduce((n, s) => n + s.data.filter((p) => p[1] !== null).length, 0));
  charts.push(chart);
  return chart;
}

/**
 * An X-Y chart (paths in data order). cfg: {title, xName, yName, xMin, xMax, yMin, yMax,
 * xInverse, series: [{name, data: [[x, y]...], color, dashed, width, symbol}], bands, aspect}.
 */
export function xyChart(parent, cfg) {
  const el = makeBox(parent, cfg.title, 'xy');
  const head = headerRows(el, cfg.series.map((s) => s.name).concat(cfg.bands && cfg.bands.length ? [cfg.bandName || 'region'] : []));
  el.style.height = ((cfg.height || 300) - 36 + head.gridTop) + 'px';
  const chart = echarts.init(el, null, { renderer: 'canvas' });
  const series = cfg.series.map((s) => ({
    name: s.name, type: s.scatter ? 'scatter' : 'line', data: s.data,
    showSymbol: !!s.symbol, symbolSize: s.symbolSize || 4, symbol: s.symbol || 'circle',
    color: s.color, itemStyle: { color: s.color },
    lineStyle: { width: s.width || 1.2, type: s.dashed ? 'dashed' : 'solid', color: s.color },
    areaStyle: s.fill ? { color: s.fill, origin: 'auto' } : undefined,
    emphasis: { disabled: true }, silent: !!s.silent,
  }));
  if (cfg.bands && cfg.bands.length) {
    series.push({
      name: cfg.bandName || 'region', type: 'line', data: [], silent: true,
      markArea: {
        silent: true, label: { show: true, position: 'insideTopLeft', fontSize: 9, color: '#555' },
        data: cfg.bands.map((b) => [{ yAxis: b.y0, name: b.name || '', itemStyle: { color: b.color } }, { yAxis: b.y1 }]),
      },
    });
  }
  chart.setOption({
    animation: false,
    grid: { left: 60, right: 20, top: head.gridTop, bottom: 40 },
    legend: head.legend,
    tooltip: { trigger: 'item', valueFormatter: (v) => Number(v).toFixed(3) },
    toolbox: { right: 0, top: head.toolboxTop, itemSize: 13, feature: { dataZoom: {}, restore: {}, saveAsImage: {} } },
    xAxis: { type: 'value', name: cfg.xName, min: cfg.xMin, max: cfg.xMax, inverse: !!cfg.xInverse, nameLocation: 'middle', nameGap: 24 },
    yAxis: { type: 'value', name: cfg.yName, min: cfg.yMin, max: cfg.yMax, nameGap: 8 },
    dataZoom: [{ type: 'inside', xAxisIndex: 0, filterMode: 'none' }, { type: 'inside', yAxisIndex: 0, filterMode: 'none' }],
    series,
  });
  el.dataset.points = String(cfg.series.filter((s) => !s.outline).reduce((n, s) => n + s.data.length, 0));
  charts.push(chart);
  return chart;
}

function fmt(v, unit) {
  if (v === null || v === undefined) return 'never observed';
  if (typeof v === 'boolean') return v ? 'true' : 'false';
  const n = Number(v);
  const s = Math.abs(n) >= 1000 || Number.isInteger(n) ? String(Math.round(n * 1000) / 1000) : n.toPrecision(4);
  return unit ? s + ' ' + unit : s;
}

/**
 * The verdict table: one row per verdict {name, pass, value, limit, unit}, red or green,
 * under an overall PASS / FAIL line with the failures. summary: the run's summary.json.
 */
export function verdictTable(parent, summary) {
  const box = document.createElement('section');
  box.className = 'verdicts';
  const pass = !!summary.pass;
  const head = document.createElement('div');
  head.className = 'overall ' + (pass ? 'pass' : 'fail');
  head.id = 'overall';
  head.textContent = (pass ? 'PASS' : 'FAIL') + '  ' + (summary.scenario || '');
  box.append(head);
  const table = document.createElement('table');
  table.id = 'verdict-table';
  table.innerHTML = '<thead><tr><th>verdict</th><th>result</th><th>value</th><th>limit</th></tr></thead>';
  const body = document.createElement('tbody');
  const rows = (summary.verdicts || []).slice();
  rows.push({ name: 'deadline_misses', pass: summary.deadline_misses <= summary.max_deadline_misses,
    value: summary.deadline_misses, limit: summary.max_deadline_misses, unit: 'periods' });
  for (const v of rows) {
    const tr = document.createElement('tr');
    tr.className = v.pass ? 'pass' : 'fail';
    tr.dataset.name = v.name;
    tr.dataset.pass = String(!!v.pass);
    const cells = [v.name, v.pass ? 'pass' : 'FAIL', fmt(v.value, v.unit), fmt(v.limit, v.unit)];
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.append(td);
    }
    body.append(tr);
  }
  table.append(body);
  box.append(table);
  if ((summary.failures || []).length) {
    const ul = document.createElement('ul');
    ul.className = 'failures';
    for (const f of summary.failures) {
      const li = document.createElement('li');
      li.textContent = f;
      ul.append(li);
    }
    box.append(ul);
  }
  parent.append(box);
  return box;
}

/**
 * The events table: time, kind, detail; fault words named with `faultNames` (bit -> name).
 */
export function eventTable(parent, events, faultNames) {
  const box = document.createElement('section');
  box.className = 'events';
  const h = document.createElement('h2');
  h.textContent = `Events (${events.length})`;
  box.append(h);
  if (!events.length) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = 'none: no oracle event, no e-stop, no controller emergency';
    box.append(p);
    parent.append(box);
    return box;
  }
  const table = document.createElement('table');
  table.id = 'event-table';
  table.innerHTML = '<thead><tr><th>t, s</th><th>event</th><th>detail</th></tr></thead>';
  const body = document.createElement('tbody');
  for (const e of events) {
    const tr = document.createElement('tr');
    let detail = e.detail || '';
    const m = /fault_bits 0x([0-9a-f]+)/i.exec(detail);
    if (m && faultNames) {
      const bits = parseInt(m[1], 16);
      const names = [];
      for (let b = 0; b < 32; b++) if ((bits >>> b) & 1) names.push(faultNames[b] || 'bit ' + b);
      detail += names.length ? ' (' + names.join(', ') + ')' : ' (cleared)';
    }
    for (const [c, color] of [[Number(e.t).toFixed(3)], [e.kind, eventColor(e.kind)], [detail]]) {
      const td = document.createElement('td');
      td.textContent = c;
      if (color) td.style.color = color;
      tr.append(td);
    }
    body.append(tr);
  }
  table.append(body);
  box.append(table);
  parent.append(box);
  return box;
}

/**
 * A plain table. cfg: {id, columns: [header text...], rows: [{cells: [cell...], cls, data}]}
 * where a cell is text or {text, cls, href, title, code}; `data` becomes the row's data-*
 * attributes (tests read them). Returns the table.
 */
export function dataTable(parent, cfg) {
  const table = document.createElement('table');
  if (cfg.id) table.id = cfg.id;
  if (cfg.cls) table.className = cfg.cls;
  const head = document.createElement('thead');
  const htr = document.createElement('tr');
  for (const c of cfg.columns) {
    const th = document.createElement('th');
    th.textContent = c;
    htr.append(th);
  }
  head.append(htr);
  const body = document.createElement('tbody');
  for (const r of cfg.rows) {
    const tr = document.createElement('tr');
    if (r.cls) tr.className = r.cls;
    for (const [k, v] of Object.entries(r.data || {})) tr.dataset[k] = String(v);
    for (const cell of r.cells) {
      const td = document.createElement('td');
      const c = cell !== null && typeof cell === 'object' ? cell : { text: cell };
      if (c.cls) td.className = c.cls;
      if (c.title) td.title = c.title;
      if (c.style) td.style.cssText = c.style;
      for (const [k, v] of Object.entries(c.data || {})) td.dataset[k] = String(v);
      if (c.node) {
        td.append(c.node);
      } else if (c.href) {
        const a = document.createElement('a');
        a.href = c.href;
        a.textContent = c.text;
        td.append(a);
      } else if (c.code) {
        const code = document.createElement('code');
        code.textContent = c.text;
        td.append(code);
      } else {
        td.textContent = c.text === null || c.text === undefined ? '-' : String(c.text);
      }
      tr.append(td);
    }
    body.append(tr);
  }
  table.append(head, body);
  parent.append(table);
  return table;
}

/**
 * Values per category as points (one row per category, a series per group): cfg: {title,
 * xName, categories: [name...], series: [{name, color, symbol, symbolSize, data: [[x,
 * categoryIndex]...]}], height, marks: [{x, name}]}. E.g. event times of each engine's runs.
 */
export function stripChart(parent, cfg) {
  const el = makeBox(parent, cfg.title, 'xy');
  const stripHead = headerRows(el, cfg.series.map((s) => s.name));
  el.style.height = ((cfg.height || Math.max(160, 60 + 34 * cfg.categories.length)) - 30 + stripHead.gridTop) + 'px';
  const chart = echarts.init(el, null, { renderer: 'canvas' });
  const series = cfg.series.map((s) => ({
    name: s.name, type: 'scatter', data: s.data, color: s.color, itemStyle: { color: s.color, opacity: s.opacity ?? 0.85 },
    symbol: s.symbol || 'circle', symbolSize: s.symbolSize || 8, emphasis: { disabled: true },
    markLine: s.marks && s.marks.length ? { silent: true, symbol: 'none', lineStyle: { type: 'dotted', color: s.color },
      data: s.marks.map((m) => ({ xAxis: m.x, name: m.name })) } : undefined,
  }));
  chart.setOption({
    animation: false,
    grid: { left: Math.min(260, 20 + 7 * Math.max(...cfg.categories.map((c) => c.length), 4)), right: 24, top: stripHead.gridTop, bottom: 36 },
    legend: stripHead.legend,
    tooltip: { trigger: 'item', formatter: (p) => `${p.seriesName}<br>${cfg.categories[Math.round(p.value[1])]}: ${Number(p.value[0]).toFixed(4)}` },
    toolbox: { right: 0, top: stripHead.toolboxTop, itemSize: 13, feature: { dataZoom: {}, restore: {}, saveAsImage: {} } },
    xAxis: { type: 'value', name: cfg.xName, nameLocation: 'middle', nameGap: 22, scale: true, min: cfg.xMin, max: cfg.xMax },
    // integer ticks are the categories (min -1, max n: the ends stay unlabelled)
    yAxis: { type: 'value', min: -1, max: cfg.categories.length, interval: 1, inverse: true,
      axisLabel: { formatter: (v) => (Number.isInteger(v) && cfg.categories[v] !== undefined ? cfg.categories[v] : '') },
      axisTick: { show: false },
      splitLine: { show: false } },
    series,
  });
  el.dataset.points = String(cfg.series.reduce((n, s) => n + s.data.length, 0));
  charts.push(chart);
  return chart;
}

/**
 * Horizontal bars per category: cfg: {title, xName, categories, series: [{name, color,
 * data: [value...]}], refLine: x (e.g. 1 = at the limit), refName, height, xMax}.
 */
export function barChart(parent, cfg) {
  const el = makeBox(parent, cfg.title, 'xy');
  const barHead = headerRows(el, cfg.series.map((s) => s.name));
  el.style.height = ((cfg.height || Math.max(180, 70 + 18 * cfg.categories.length * Math.max(1, cfg.series.length / 1.5))) - 30 + barHead.gridTop) + 'px';
  const chart = echarts.init(el, null, { renderer: 'canvas' });
  const series = cfg.series.map((s, i) => ({
    name: s.name, type: 'bar', data: s.data.map((v) => (v === null || v === undefined || !Number.isFinite(v) ? null : v)),
    color: s.color, itemStyle: { color: s.color }, emphasis: { disabled: true }, barMaxWidth: 14,
    markLine: i === 0 && cfg.refLine !== undefined ? { silent: true, symbol: 'none',
      lineStyle: { color: '#c62828', type: 'dashed', width: 1.5 },
      label: { formatter: cfg.refName || '', position: 'end', fontSize: 10 }, data: [{ xAxis: cfg.refLine }] } : undefined,
  }));
  chart.setOption({
    animation: false,
    grid: { left: Math.min(280, 20 + 7 * Math.max(...cfg.categories.map((c) => c.length), 4)), right: 40, top: barHead.gridTop, bottom: 36 },
    legend: barHead.legend,
    tooltip: { trigger: 'axis', axisPointer: { type: 'shadow' },
      valueFormatter: (v) => (v === null || v === undefined ? '-' : Number(v).toPrecision(3)) },
    toolbox: { right: 0, top: barHead.toolboxTop, itemSize: 13, feature: { saveAsImage: {} } },
    xAxis: { type: 'value', name: cfg.xName, nameLocation: 'middle', nameGap: 22, min: 0, max: cfg.xMax },
    yAxis: { type: 'category', data: cfg.categories, inverse: true, axisLabel: { fontSize: 11 } },
    series,
  });
  el.dataset.points = String(cfg.series.reduce((n, s) => n + s.data.filter((v) => v !== null && Number.isFinite(v)).length, 0));
  charts.push(chart);
  return chart;
}

/** A titled group of plots (with an optional note); returns its grid to put plots in. */
export function section(root, title, note) {
  const sec = document.createElement('div');
  sec.className = 'group';
  const h = document.createElement('h2');
  h.textContent = title;
  sec.append(h);
  if (note) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = note;
    sec.append(p);
  }
  const grid = document.createElement('div');
  grid.className = 'grid';
  sec.append(grid);
  root.append(sec);
  return grid;
}

/** Legend of the phase colours, as a row of chips. */
export function phaseLegend(parent) {
  const div = document.createElement('div');
  div.className = 'phase-legend';
  PHASES.forEach((p, i) => {
    const span = document.createElement('span');
    span.className = 'chip';
    span.style.background = p.color.replace(/0\.1\d\)/, '0.45)');
    span.textContent = i + ' ' + p.name;
    div.append(span);
  });
  parent.append(div);
}

/** Connects charts so that zoom and the cursor move together; returns the group id. */
export function connectGroup(list) {
  const id = 'halemu-group-' + (++groupCounter);
  for (const c of list) c.group = id;
  echarts.connect(id);
  return id;
}

window.addEventListener('resize', () => charts.forEach((c) => c.resize()));
