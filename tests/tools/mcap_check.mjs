// SPDX-License-Identifier: MIT
// `halemu run --mcap` and `halemu export mcap` (docs/tools.md), read back with @mcap/core's
// own indexed reader (zstd chunks through @foxglove/wasm-zstd), against the run's files:
// - the topics and their schemas (Foxglove's well-known ones are @foxglove/schemas' own text),
//   one message per trace row on each trace topic, one per can.log line on /can, the URDF
//   once, the verdicts once;
// - the time range: the rows' first and last t, the bus's last frame;
// - values: joint angles and torques, pad forces, the firmware's phase against trace.csv;
//   CAN bytes against can.log, TORQUE_CMD_L's decoded knee torque against tau_knee_l_cmd;
// - the poses: world -> pelvis is (x, pelvis_z, trunk_angle), and, independently of how the
//   exporter computed them, each loaded pad of the left foot composed through /tf sits on the floor (a
//   compliant contact: within a few mm of its radius) while it carries load;
// - /log has the phases and the fault; `halemu export mcap` writes the same bytes again; a
//   missing run is refused with exit 2 naming it, leaving no file.
// Env: HALEMU, HALEMU_FIRMWARE, HALEMU_WORLDS, HALEMU_WEB_NODE_MODULES.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import { open } from 'node:fs/promises';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';

const require = createRequire(path.join(process.env.HALEMU_WEB_NODE_MODULES, 'x.js'));
const { McapIndexedReader } = require('@mcap/core');
const { FileHandleReadable } = require('@mcap/nodejs');
const zstd = require('@foxglove/wasm-zstd');
const foxglove = require('@foxglove/schemas/jsonschema');

const failures = [];
const check = (cond, what) => { if (!cond) { failures.push(what); console.log('FAIL: ' + what); } };

const root = fs.mkdtempSync(path.join(os.tmpdir(), 'halemu-mcap-'));
const worlds = process.env.HALEMU_WORLDS;
const scenario = path.join(root, 'seated.yaml');
const src = fs.readFileSync(path.join(worlds, 'faults/seated.yaml'), 'utf8');
fs.writeFileSync(scenario, src.replace(/^duration_s: .*$/m, 'duration_s: 1.5')
  .replace(/params_file: .*$/m, `params_file: ${path.join(worlds, 'firmware/trial-patient.yaml')}`));
const env = { ...process.env };
delete env.HALEMU_MCAP_WRITER;
const halemu = (...args) => spawnSync(process.env.HALEMU, args, { encoding: 'utf8', env, timeout: 300000 });

// ---- the run, with --mcap ----
const dir = path.join(root, 'run');
const r = halemu('run', scenario, '--firmware', process.env.HALEMU_FIRMWARE, '--out', dir, '--mcap',
  '--fault', 'id=S2,target=knee_l,at_s=0.8,offset_deg=15', '--answer-timeout-ms', '20000',
  '--firmware-arg=--sync-timeout-ms=20000', '--firmware-arg=--watchdog-ms=20000', '--no-progress');
check(r.status === 0 || r.status === 1, `halemu run --mcap exit ${r.status}: ${r.stderr}`);
const mcapPath = path.join(dir, 'run.mcap');
check(fs.existsSync(mcapPath), `halemu run --mcap wrote run.mcap (${r.stderr})`);

// trace.csv, can.log, summary.json: what the MCAP must hold
const traceLines = fs.readFileSync(path.join(dir, 'trace.csv'), 'utf8').trim().split('\n');
const header = traceLines[0].split(',');
const rows = traceLines.slice(1).map((l) => l.split(',').map((v) => (v === '' ? null : Number(v))));
const col = (name) => rows.map((row) => row[header.indexOf(name)]);
const canLines = fs.readFileSync(path.join(dir, 'can.log'), 'utf8').trim().split('\n');
const summary = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8'));
const ns = (t) => BigInt(Math.round(t * 1e9));

await zstd.isLoaded;
const handle = await open(mcapPath, 'r');
const reader = await McapIndexedReader.Initialize({
  readable: new FileHandleReadable(handle),
  decompressHandlers: { zstd: (data, size) => zstd.decompress(data, Number(size)) },
});
const decoder = new TextDecoder();
const topics = new Map();  // topic -> [{t, m}]
const schemaOf = new Map();
for (const ch of reader.channelsById.values()) {
  topics.set(ch.topic, []);
  const s = reader.schemasById.get(ch.schemaId);
  schemaOf.set(ch.topic, { name: s.name, encoding: s.encoding, data: JSON.parse(decoder.decode(s.data)) });
  check(ch.messageEncoding === 'json', `${ch.topic}: json messages`);
}
for await (const msg of reader.readMessages()) {
  const ch = reader.channelsById.get(msg.channelId);
  topics.get(ch.topic).push({ t: msg.logTime, m: JSON.parse(decoder.decode(msg.data)) });
}
await handle.close();

// ---- topics, schemas, counts ----
const expectTopics = ['/robot_description', '/tf', '/joint_states', '/log', '/verdicts', '/can',
  '/halemu/joints', '/halemu/cop', '/halemu/pads', '/halemu/loads', '/halemu/body',
  '/halemu/firmware', '/halemu/bus'];
for (const t of expectTopics) check(topics.has(t), `topic ${t} present (have ${[...topics.keys()]})`);
for (const [topic, name] of [['/tf', 'FrameTransforms'], ['/joint_states', 'JointStates'], ['/log', 'Log']]) {
  const s = schemaOf.get(topic);
  check(s && s.name === `foxglove.${name}` && s.encoding === 'jsonschema' &&
        JSON.stringify(s.data) === JSON.stringify(foxglove[name]),
        `${topic}: @foxglove/schemas' foxglove.${name}`);
}
const fields = new Set();
for (const [topic, msgs] of topics) {
  if (!topic.startsWith('/halemu/')) continue;
  check(msgs.length === rows.length, `${topic}: ${msgs.length} messages, one per trace row (${rows.length})`);
  for (const k of Object.keys(schemaOf.get(topic).data.properties)) fields.add(k);
}
const missing = header.filter((c) => c !== 't' && !fields.has(c));
check(missing.length === 0, `every trace column on a /halemu/ topic (missing ${missing})`);
check(topics.get('/joint_states').length === rows.length, '/joint_states: one per row');
check(topics.get('/can').length === canLines.length, `/can: ${topics.get('/can').length} frames = can.log's ${canLines.length}`);
check(topics.get('/robot_description').length === 1 && topics.get('/verdicts').length === 1, 'URDF and verdicts once');
const urdf = topics.get('/robot_description')[0].m.data;
check(urdf.includes('<visual') && urdf.includes('<robot name="halemu_body"'), '/robot_description: the URDF with visuals');

// ---- the time range ----
const js = topics.get('/joint_states');
check(js[0].t === ns(rows[0][0]) && js[js.length - 1].t === ns(rows[rows.length - 1][0]),
      `/joint_states from ${js[0].t} to ${js[js.length - 1].t} ns = trace ${rows[0][0]}..${rows[rows.length - 1][0]} s`);
const lastCan = Number(canLines[canLines.length - 1].match(/^\((\d+\.\d+)\)/)[1]);
const can = topics.get('/can');
check(can[can.length - 1].t === ns(lastCan), `/can ends at can.log's last stamp ${lastCan} s`);
check(reader.statistics.messageEndTime >= ns(rows[rows.length - 1][0]), 'statistics: end time covers the run');

// ---- values against trace.csv ----
const joints = ['hip_l', 'knee_l', 'ankle_l', 'hip_r', 'knee_r', 'ankle_r'];
const close = (a, b, tol = 1e-9) => a !== null && b !== null && Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));
for (const i of [0, Math.floor(rows.length / 2), rows.length - 1]) {
  for (const [k, j] of joints.entries()) {
    const m = js[i].m.joints[k];
    check(m.name === j && close(m.position, col(`theta_${j}_true`)[i]) && close(m.effort, col(`tau_${j}_applied`)[i]),
          `/joint_states row ${i} ${j}: ${m.position}, ${m.effort}`);
  }
  const pads = topics.get('/halemu/pads')[i].m;
  check(close(pads.frf_heel_l_true, col('frf_heel_l_true')[i]), `/halemu/pads row ${i}: frf_heel_l_true`);
  const fw = topics.get('/halemu/firmware')[i].m;
  check(fw.phase === col('phase')[i], `/halemu/firmware row ${i}: phase ${fw.phase}`);
}
// CAN: bytes as can.log has them; the decoded knee command as the power unit received it
for (const i of [0, 100, can.length - 1]) {
  const hex = canLines[i].split(' ')[2].split('#').pop().replace(/^#?1/, '');
  const bytes = can[i].m.data.map((b) => b.toString(16).padStart(2, '0').toUpperCase()).join('');
  check(canLines[i].includes(can[i].m.id.toString(16).toUpperCase().padStart(3, '0')) && hex.endsWith(bytes),
        `/can ${i}: id ${can[i].m.id} data ${bytes} vs ${canLines[i]}`);
}
check(can.some((f) => f.m.name === 'SYNC' && f.m.status === 'ok' && f.m.is_fd && f.m.brs), '/can: SYNC decoded, FD with BRS');
const cmd = can.filter((f) => f.m.name === 'TORQUE_CMD_L' && f.m.status === 'ok');
const tauCmd = col('tau_knee_l_cmd');
let compared = 0, worst = 0;
for (let i = 10; i < rows.length; i += 50) {
  const t = ns(rows[i][0]);
  let last = null;
  for (const f of cmd) { if (f.t <= t) last = f; else break; }
  if (last && tauCmd[i] !== null) { ++compared; worst = Math.max(worst, Math.abs(last.m.signals.TORQUE_KNEE - tauCmd[i])); }
}
check(compared > 10 && worst <= 0.011, `TORQUE_CMD_L.TORQUE_KNEE against tau_knee_l_cmd: ${compared} rows, worst ${worst} N m`);

// ---- the poses ----
const qmul = (a, b) => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});
const rotate = (q, v) => { const p = qmul(qmul(q, { w: 0, ...v }), { w: q.w, x: -q.x, y: -q.y, z: -q.z }); return { x: p.x, y: p.y, z: p.z }; };
const compose = (a, b) => { const t = rotate(a.rotation, b.translation); return { translation: { x: a.translation.x + t.x, y: a.translation.y + t.y, z: a.translation.z + t.z }, rotation: qmul(a.rotation, b.rotation) }; };
const tf = topics.get('/tf');
const pelvisZ = col('pelvis_z'), trunk = col('trunk_angle');
// the left foot's three pads (heel, ball, toe): each one that carries load sits on the floor
// (seated with the held start his weight is on the ball and toe, the heel mostly unloaded)
const pads = ['heel', 'ball', 'toe'].map((name) => {
  const m = urdf.match(new RegExp(`<collision name="pad_${name}_l">\\s*<origin xyz="([^"]+)"[\\s\\S]*?<sphere radius="([^"]+)"`));
  check(m !== null, `the URDF names the ${name} pad collision`);
  return { name, load: col(`frf_${name}_l_true`), at: m ? m[1].split(' ').map(Number) : [0, 0, 0], radius: m ? Number(m[2]) : 0 };
});
const kLoadedPad_N = 10;  // the plant's "carries load" (kLoadedFoot_N)
let loaded = 0;
for (const msg of tf) {
  const i = rows.findIndex((row) => ns(row[0]) === msg.t);
  check(i >= 0, `/tf at ${msg.t} is a trace row's time`);
  if (i < 0) continue;
  const byChild = new Map(msg.m.transforms.map((x) => [x.child_frame_id, x]));
  const pelvis = byChild.get('pelvis');
  check(pelvis && pelvis.parent_frame_id === 'world' && close(pelvis.translation.z, pelvisZ[i], 1e-7) &&
        close(2 * Math.atan2(pelvis.rotation.y, pelvis.rotation.w), trunk[i], 1e-7),
        `/tf row ${i}: world -> pelvis at pelvis_z ${pelvisZ[i]}, pitch trunk_angle ${trunk[i]}`);
  check(msg.m.transforms.length >= 21, `/tf row ${i}: every link (${msg.m.transforms.length})`);
  // world -> pelvis -> thigh_l -> shank_l -> foot_l, then each pad's centre in the foot
  let foot = pelvis;
  for (const link of ['thigh_l', 'shank_l', 'foot_l']) foot = compose(foot, byChild.get(link));
  for (const pad of pads) {
    if (!(pad.load[i] > kLoadedPad_N)) continue;
    const padWorld = compose(foot, { translation: { x: pad.at[0], y: pad.at[1], z: pad.at[2] }, rotation: { w: 1, x: 0, y: 0, z: 0 } });
    ++loaded;
    check(Math.abs(padWorld.translation.z - pad.radius) < 0.005,
          `/tf row ${i}: the loaded ${pad.name} pad's centre ${padWorld.translation.z} m above the floor, radius ${pad.radius}`);
  }
}
check(loaded > 10, `the loaded pads checked on the floor in ${loaded} pad poses`);

// ---- log and verdicts ----
const log = topics.get('/log').map((x) => x.m.message);
check(log.some((l) => l.startsWith('phase 0')), '/log: the phases');
check(log.some((l) => l.startsWith('fault S2@knee_l applied')), '/log: the fault applied');
check(topics.get('/verdicts')[0].m.pass === summary.pass &&
      topics.get('/verdicts')[0].m.verdicts.length === summary.verdicts.length, '/verdicts as summary.json');

// ---- export again: the same bytes; bad input ----
const again = path.join(root, 'again.mcap');
const e = halemu('export', 'mcap', dir, '--out', again, '--quiet');
check(e.status === 0 && e.stderr === '', `halemu export mcap exit ${e.status}: ${e.stderr}`);
check(fs.existsSync(again) && Buffer.compare(fs.readFileSync(again), fs.readFileSync(mcapPath)) === 0,
      'halemu export mcap writes the same bytes as run --mcap');
const bad = halemu('export', 'mcap', path.join(root, 'nope'), '--out', path.join(root, 'nope.mcap'));
check(bad.status === 2 && bad.stderr.includes(path.join(root, 'nope')) && !fs.existsSync(path.join(root, 'nope.mcap')) &&
      !fs.existsSync(path.join(root, 'nope.mcap.part')), `export of a missing run: exit ${bad.status}, ${bad.stderr}`);

console.log(`${failures.length ? 'FAIL' : 'PASS'} mcap export (${[...topics.values()].reduce((n, m) => n + m.length, 0)} messages read back; knee command ${compared} rows, worst ${worst} N m; loaded pads on the floor in ${loaded} poses; ${failures.length} failed checks)`);
if (!failures.length) fs.rmSync(root, { recursive: true, force: true });
process.exit(failures.length ? 1 : 0);
