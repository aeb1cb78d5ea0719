// SPDX-License-Identifier: MIT
// The patient monitor: the COP dot in the support polygon with the reference region, a
// sagittal stick figure of the wearer in the suit and the chair, the phase and the active
// faults. Two sources, one display: live (`halemu run --monitor`, Server-Sent Events from
// /events) and replay (`halemu view DIR`, every frame embedded, a time slider). Read-only:
// the page never sends anything but GET requests.
import './style.css';
import { FAULT_NAMES } from './faults.js';

export { FAULT_NAMES };

const NS = 'http://www.w3.org/2000/svg';
const DEG = 180 / Math.PI;
const PHASE_NAMES = ['sitting', 'sit-to-stand', 'standing', 'stand-to-sit', 'seating'];
const PHASE_COLORS = ['#777', '#e69500', '#1b7f3b', '#2f6fd6', '#8e44ad'];
/** Names of the bits set in a fault word. */
export function faultList(bits) {
  const out = [];
  for (let b = 0; b < 32; b++) {
    if ((bits >>> b) & 1) out.push(FAULT_NAMES[b] || 'bit ' + b);
  }
  return out;
}

function el(tag, attrs, parent) {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.append(e);
  return e;
}

function html(tag, cls, parent, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  if (parent) parent.append(e);
  return e;
}

/**
 * Sagittal forward kinematics with the foot flat (docs/conventions.md): shank from the
 * vertical phi1 = ankle, thigh phi2 = ankle - knee, trunk phi3 = phi2 + hip. Returns the
 * points (x forward, z up, m) of ankle, knee, hip, shoulder, head centre.
 */
export function stickPoints(body, hip, knee, ankle, ankleX = 0) {
  const a = [ankleX, body.ankle_height_m];
  const p1 = ankle;
  const p2 = ankle - knee;
  const p3 = p2 + hip;
  const k = [a[0] + body.shank_length_m * Math.sin(p1), a[1] + body.shank_length_m * Math.cos(p1)];
  const h = [k[0] + body.thigh_length_m * Math.sin(p2), k[1] + body.thigh_length_m * Math.cos(p2)];
  const s = [h[0] + body.trunk_length_m * Math.sin(p3), h[1] + body.trunk_length_m * Math.cos(p3)];
  const r = body.head_radius_m * 1.4;
  const head = [s[0] + r * Math.sin(p3), s[1] + r * Math.cos(p3)];
  return { ankle: a, knee: k, hip: h, shoulder: s, head, trunk_rad: p3 };
}

class Display {
  constructor(root, config) {
    this.config = config;
    const body = config.body;
    const status = html('div', 'status', root);
    this.phaseEl = html('span', 'phase', status, '-');
    this.timeEl = html('span', 'time', status, 't = -');
    this.faultEl = html('span', 'faults none', status, 'faults: none');
    this.connEl = html('span', 'conn', status, '');
    const grid = html('div', 'monitor', root);

    // sagittal view: floor, chair, wearer (two legs), suit frame and power units
    const w = 1.5, hgt = 2.0;
    this.stick = el('svg', { id: 'stick', viewBox: `-0.85 ${-hgt + 0.05} ${w} ${hgt}`, width: 600, height: 800 }, grid);
    const g = el('g', { transform: 'scale(1,-1)' }, this.stick);
    el('line', { x1: -1, y1: 0, x2: 1, y2: 0, stroke: '#555', 'stroke-width': 0.01 }, g);
    const ch = config.chair;
    if (ch && ch.present) {
      el('rect', { x: ch.front_edge_x_m - ch.depth_m, y: ch.height_m - 0.06, width: ch.depth_m, height: 0.06, fill: '#c8a27a' }, g);
      el('rect', { x: ch.front_edge_x_m - ch.depth_m + 0.02, y: 0, width: 0.03, height: ch.height_m - 0.06, fill: '#a07850' }, g);
      el('rect', { x: ch.front_edge_x_m - 0.05, y: 0, width: 0.03, height: ch.height_m - 0.06, fill: '#a07850' }, g);
    }
    const heel = body.pad_x_m[2];
    el('polygon', { points: `${heel},0 ${heel + body.foot_length_m},0 ${heel + body.foot_length_m * 0.55},${body.ankle_height_m * 0.9} 0,${body.ankle_height_m * 1.2} ${heel},${body.ankle_height_m * 0.7}`, fill: '#666' }, g);
    this.legs = [0, 1].map((side) => {
      const color = side === 0 ? '#e8b48a' : '#d9a070';
      const sw = side === 0 ? 0.085 : 0.075;
      return {
        shank: el('line', { stroke: color, 'stroke-width': sw, 'stroke-linecap': 'round', opacity: side ? 0.6 : 1 }, g),
        thigh: el('line', { stroke: color, 'stroke-width': sw + 0.02, 'stroke-linecap': 'round', opacity: side ? 0.6 : 1 }, g),
        suitShank: el('line', { stroke: '#2f6fd6', 'stroke-width': 0.02, opacity: side ? 0.4 : 0.9 }, g),
        suitThigh: el('line', { stroke: '#2f6fd6', 'stroke-width': 0.02, opacity: side ? 0.4 : 0.9 }, g),
      };
    });
    this.trunk = el('line', { stroke: '#e8b48a', 'stroke-width': 0.16, 'stroke-linecap': 'round' }, g);
    this.head = el('circle', { r: body.head_radius_m, fill: '#e8b48a' }, g);
    this.units = [0, 1, 2].map(() => el('circle', { r: 0.035, fill: '#2f6fd6', stroke: '#fff', 'stroke-width': 0.008 }, g));
    this.box = el('rect', { width: 0.08, height: 0.16, fill: '#2f6fd6' }, g);
    this.comDot = el('circle', { r: 0.018, fill: 'none', stroke: '#d62728', 'stroke-width': 0.008 }, g);

    // top view: feet, support polygon, reference region, COP dots
    const side = html('div', '', grid);
    this.top = el('svg', { id: 'cop', viewBox: '-0.3 -0.24 0.6 0.34', width: 480, height: 272 }, side);
    const fy = body.foot_y_m, fw = body.foot_width_m / 2;
    const toe = body.pad_x_m[0];
    // screen x = -y (wearer's left on the left), screen y = -x (forward up)
    for (const s of [1, -1]) {
      const y = s * fy;
      const pts = [[y - fw, heel], [y + fw, heel], [y + fw * 1.15, heel + body.foot_length_m - 0.06], [y, heel + body.foot_length_m], [y - fw * 1.15, heel + body.foot_length_m - 0.06]];
      el('polygon', { points: pts.map(([yy, xx]) => `${-yy},${-xx}`).join(' '), fill: '#eee', stroke: '#888', 'stroke-width': 0.003 }, this.top);
    }
    if (config.cop_region_m) {
      const [a, b] = config.cop_region_m;
      el('rect', { id: 'cop-region', x: -fy - fw, y: -b, width: 2 * (fy + fw), height: b - a, fill: 'rgba(40,170,80,0.25)' }, this.top);
    }
    el('rect', { x: -fy, y: -toe, width: 2 * fy, height: toe - heel, fill: 'none', stroke: '#2ca02c', 'stroke-width': 0.003, 'stroke-dasharray': '0.01 0.006' }, this.top);
    this.copRef = el('line', { stroke: '#2ca02c', 'stroke-width': 0.003, x1: -fy - fw, x2: fy + fw, y1: 0, y2: 0, visibility: 'hidden' }, this.top);
    this.copTrue = el('circle', { id: 'cop-true', r: 0.012, fill: '#222' }, this.top);
    this.copMeas = el('circle', { id: 'cop-meas', r: 0.014, fill: 'none', stroke: '#d62728', 'stroke-width': 0.004, visibility: 'hidden' }, this.top);
    const legend = html('p', 'note', side);
    legend.textContent = 'Seen from above, forward up. Black dot: true COP; red ring: the firmware\'s COP; green band: reference region; dashed: support polygon (heel to toe pads).';
    this.readout = html('table', 'readout', side);
  }

  /** Shows one frame {t, phase, faults, theta[6], theta_meas[6], cop_x, cop_y, cop_x_meas, cop_y_meas, cop_pct, cop_pct_meas, cop_ref_x, seat, com_x, com_z}. */
  show(f) {
    const body = this.config.body;
    this.timeEl.textContent = 't = ' + f.t.toFixed(2) + ' s';
    const ph = f.phase === null || f.phase === undefined ? -1 : f.phase;
    this.phaseEl.textContent = ph >= 0 ? `${ph} ${PHASE_NAMES[ph] || '?'}` : 'no telemetry';
    this.phaseEl.style.color = ph >= 0 ? PHASE_COLORS[ph] : '#777';
    this.phaseEl.dataset.phase = String(ph);
    const faults = faultList(f.faults || 0);
    this.faultEl.className = 'faults ' + (faults.length ? 'active' : 'none');
    this.faultEl.textContent = faults.length ? 'FAULT: ' + faults.join(', ') : 'faults: none';

    // the stick figure from the true joint angles (right leg behind, paler)
    let left = null;
    for (const side of [1, 0]) {
      const o = side * 3;
      const p = stickPoints(body, f.theta[o], f.theta[o + 1], f.theta[o + 2]);
      const leg = this.legs[side];
      const set = (line, a, b) => { line.setAttribute('x1', a[0]); line.setAttribute('y1', a[1]); line.setAttribute('x2', b[0]); line.setAttribute('y2', b[1]); };
      set(leg.shank, p.ankle, p.knee);
      set(leg.thigh, p.knee, p.hip);
      const off = (a, b, d) => { const dx = b[0] - a[0], dz = b[1] - a[1], n = Math.hypot(dx, dz) || 1; return [[a[0] - dz / n * d, a[1] + dx / n * d], [b[0] - dz / n * d, b[1] + dx / n * d]]; };
      const [s0, s1] = off(p.ankle, p.knee, 0.05);
      set(leg.suitShank, s0, s1);
      const [t0, t1] = off(p.knee, p.hip, -0.06);
      set(leg.suitThigh, t0, t1);
      if (side === 0) left = p;
    }
    const p = left;
    const trunkRad = f.trunk !== null && f.trunk !== undefined ? f.trunk : p.trunk_rad;
    const sh = [p.hip[0] + body.trunk_length_m * Math.sin(trunkRad), p.hip[1] + body.trunk_length_m * Math.cos(trunkRad)];
    this.trunk.setAttribute('x1', p.hip[0]); this.trunk.setAttribute('y1', p.hip[1]);
    this.trunk.setAttribute('x2', sh[0]); this.trunk.setAttribute('y2', sh[1]);
    const r = body.head_radius_m * 1.4;
    this.head.setAttribute('cx', sh[0] + r * Math.sin(trunkRad));
    this.head.setAttribute('cy', sh[1] + r * Math.cos(trunkRad));
    [p.ankle, p.knee, p.hip].forEach((q, i) => { this.units[i].setAttribute('cx', q[0]); this.units[i].setAttribute('cy', q[1]); });
    this.box.setAttribute('transform', `translate(${p.hip[0]},${p.hip[1]}) rotate(${-trunkRad * DEG}) translate(-0.17,0.05)`);
    if (f.com_x !== null && f.com_x !== undefined) {
      this.comDot.setAttribute('cx', f.com_x); this.comDot.setAttribute('cy', f.com_z);
    }
    this.stick.dataset.kneeDeg = (f.theta[1] * DEG).toFixed(3);
    this.stick.dataset.t = f.t.toFixed(4);
    this.stick.dataset.kneeX = p.knee[0].toFixed(4);
    this.stick.dataset.kneeZ = p.knee[1].toFixed(4);

    // the COP dots
    const dot = (c, x, y) => {
      const ok = x !== null && x !== undefined && y !== null && y !== undefined;
      c.setAttribute('visibility', ok ? 'visible' : 'hidden');
      if (ok) { c.setAttribute('cx', -y); c.setAttribute('cy', -x); }
    };
    dot(this.copTrue, f.cop_x, f.cop_y);
    dot(this.copMeas, f.cop_x_meas, f.cop_y_meas);
    if (f.cop_ref_x !== null && f.cop_ref_x !== undefined) {
      this.copRef.setAttribute('visibility', 'visible');
      this.copRef.setAttribute('y1', -f.cop_ref_x); this.copRef.setAttribute('y2', -f.cop_ref_x);
    }
    const fmt = (v, s = 1, d = 1) => (v === null || v === undefined ? '-' : (v * s).toFixed(d));
    const rows = [
      ['hip L / R', fmt(f.theta[0], DEG) + ' / ' + fmt(f.theta[3], DEG) + ' deg'],
      ['knee L / R', fmt(f.theta[1], DEG) + ' / ' + fmt(f.theta[4], DEG) + ' deg'],
      ['ankle L / R', fmt(f.theta[2], DEG) + ' / ' + fmt(f.theta[5], DEG) + ' deg'],
      ['trunk', fmt(trunkRad, DEG) + ' deg'],
      ['COP (firmware / true)', fmt(f.cop_pct_meas) + ' / ' + fmt(f.cop_pct) + ' %'],
      ['seat force', fmt(f.seat, 1, 0) + ' N'],
    ];
    this.readout.innerHTML = '';
    for (const [k, v] of rows) {
      const tr = html('tr', '', this.readout);
      html('td', '', tr, k);
      html('td', '', tr, v);
    }
  }
}

/** Frame i of a replay data set (columns). */
export function frameAt(fr, i) {
  const g = (name) => (fr[name] ? fr[name][i] : null);
  return {
    t: fr.t[i], phase: g('phase'), faults: g('faults') || 0,
    theta: [0, 1, 2, 3, 4, 5].map((j) => fr.theta[j][i]),
    trunk: g('trunk'), cop_x: g('cop_x'), cop_y: g('cop_y'), cop_x_meas: g('cop_x_meas'),
    cop_y_meas: g('cop_y_meas'), cop_pct: g('cop_pct'), cop_pct_meas: g('cop_pct_meas'),
    cop_ref_x: g('cop_ref_x'), seat: g('seat'), com_x: g('com_x'), com_z: g('com_z'),
  };
}

/** Replay: every frame given, a time slider and play / pause. */
export function renderReplay(root, data) {
  html('h1', '', root, 'halemu view: ' + (data.config.scenario || ''));
  const controls = html('div', 'controls', root);
  const play = html('button', '', controls, 'play');
  play.id = 'play';
  const slider = html('input', '', controls);
  slider.type = 'range';
  slider.id = 'slider';
  slider.min = '0';
  slider.max = String(data.frames.t.length - 1);
  slider.value = '0';
  const speed = html('select', '', controls);
  for (const s of ['0.25', '0.5', '1', '2', '5']) {
    const o = html('option', '', speed, s + 'x');
    o.value = s;
    if (s === '1') o.selected = true;
  }
  const display = new Display(root, data.config);
  const show = () => display.show(frameAt(data.frames, Number(slider.value)));
  let timer = null;
  let last = 0;
  // the playback time, kept between animation frames (frames may be further apart than one
  // animation frame: restarting from the frame's own time each time would never reach the next)
  let tPlay = 0;
  slider.addEventListener('input', () => { tPlay = data.frames.t[Number(slider.value)]; show(); });
  const step = (now) => {
    if (timer === null) return;
    tPlay += (now - last) / 1000 * Number(speed.value);
    last = now;
    const t = tPlay;
    let i = Number(slider.value);
    while (i < data.frames.t.length - 1 && data.frames.t[i + 1] <= t) i++;
    slider.value = String(i);
    show();
    if (i >= data.frames.t.length - 1) { timer = null; play.textContent = 'play'; return; }
    timer = requestAnimationFrame(step);
  };
  play.addEventListener('click', () => {
    if (timer !== null) { cancelAnimationFrame(timer); timer = null; play.textContent = 'play'; return; }
    if (Number(slider.value) >= data.frames.t.length - 1) slider.value = '0';
    play.textContent = 'pause';
    tPlay = data.frames.t[Number(slider.value)];
    last = performance.now();
    timer = requestAnimationFrame(step);
  });
  show();
  window.halemuMonitor = { ready: true, mode: 'replay', frames: data.frames.t.length };
}

/** Live: frames pushed by the run over Server-Sent Events from `url`. */
export function renderLive(root, config, url = 'events') {
  html('h1', '', root, 'halemu patient monitor: ' + (config.scenario || ''));
  const display = new Display(root, config);
  const state = { ready: true, mode: 'live', frames: 0, last: null, finished: false };
  window.halemuMonitor = state;
  const source = new EventSource(url);
  display.connEl.textContent = 'connecting...';
  source.addEventListener('frame', (ev) => {
    const f = JSON.parse(ev.data);
    state.frames++;
    state.last = f;
    display.connEl.textContent = 'live';
    display.show(f);
  });
  source.addEventListener('end', () => {
    state.finished = true;
    display.connEl.textContent = 'run finished';
    source.close();
  });
  source.onerror = () => {
    if (!state.finished) display.connEl.textContent = 'disconnected (run over?)';
  };
}

// the page: replay data or live config embedded as JSON
const dataEl = document.getElementById('halemu-data');
if (dataEl) {
  const data = JSON.parse(dataEl.textContent);
  const root = document.getElementById('app') || document.body;
  if (data.frames) renderReplay(root, data); else renderLive(root, data.config);
}
