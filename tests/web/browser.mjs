// SPDX-License-Identifier: MIT
// Shared by the browser tests: Debian's headless Chromium through playwright-core (no
// browser download), with the flags this machine's closed network needs, and a page that
// records every console error and page error.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { spawn } from 'node:child_process';

// playwright-core from the build tree's web/node_modules (CMake's npm ci)
const modules = process.env.HALEMU_WEB_NODE_MODULES;
if (!modules) throw new Error('set HALEMU_WEB_NODE_MODULES to build/web/node_modules');
const { chromium } = createRequire(path.join(modules, 'x.js'))('playwright-core');

/** Launches headless Chromium ($HALEMU_CHROMIUM or /usr/bin/chromium). */
export async function launch() {
  const browser = await chromium.launch({
    executablePath: process.env.HALEMU_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  // (playwright gives every launch a new empty profile of its own)
  return { browser };
}

/** A new page whose console errors, page errors and failed requests land in `errors`. */
export async function openPage(browser, viewport = { width: 1400, height: 1000 }) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on('console', (msg) => { if (msg.type() === 'error') errors.push('console: ' + msg.text()); });
  page.on('pageerror', (err) => errors.push('pageerror: ' + err.message));
  page.on('requestfailed', (req) => errors.push('requestfailed: ' + req.url()));
  return { page, errors };
}

/** Minimal assertion helpers: a failed check throws with its message. */
export function check(cond, message) {
  if (!cond) throw new Error('check failed: ' + message);
}

/** trace.csv as {names, rows (arrays of numbers, NaN for empty)}. */
export function readTrace(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const names = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(',').map((f) => (f === '' ? NaN : Number(f))));
  return { names, rows, col: (n) => names.indexOf(n) };
}

/** Runs fn(); prints PASS / FAIL and sets the exit code. */
export async function main(name, fn) {
  try {
    await fn();
    console.log(`PASS ${name}`);
  } catch (e) {
    console.error(`FAIL ${name}: ${e.stack || e}`);
    process.exitCode = 1;
  }
}

/** Index of the trace row whose t is within 1e-6 s of t_s, or -1. */
export function rowAt(trace, t_s) {
  const ti = trace.col('t');
  let lo = 0, hi = trace.rows.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (trace.rows[mid][ti] < t_s - 1e-7) lo = mid + 1; else hi = mid;
  }
  return Math.abs(trace.rows[lo][ti] - t_s) < 1e-6 ? lo : -1;
}

/**
 * Starts a halemu subcommand; resolves with {child, match} once a stdout line matches `re`
 * (the URL it serves), rejects if it exits first or after timeout_ms.
 */
export function startHalemu(args, re, timeout_ms = 30000) {
  return new Promise((resolve, reject) => {
    const child = spawn(process.env.HALEMU, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    child.exited = new Promise((res) => child.on('exit', (code, signal) => res({ code, signal })));
    const timer = setTimeout(() => reject(new Error('no match for ' + re + ' in:\n' + out + err)), timeout_ms);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(re);
      if (m) { clearTimeout(timer); resolve({ child, match: m }); }
    });
    child.stderr.on('data', (d) => { err += d; });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`halemu ${args.join(' ')} exited ${code}:\n${out}${err}`)); });
  });
}

/**
 * A firmware wrapper for these tests: the real hal-firmware ($HALEMU_FIRMWARE) with the
 * e-stop panel's silence timeout relaxed (--estop-timeout-ms 10 s). The SYNC timeout and the
 * watchdog halemu itself sets for a lockstep run (10 s each, docs/running.md); passing them
 * here again would be a second value the firmware refuses. These tests are about the pages,
 * not that timing. Written into `dir`; returns its path.
 */
export function patientFirmware(dir) {
  const file = path.join(dir, 'hal-firmware-patient');
  fs.writeFileSync(file, `#!/bin/sh\nexec '${process.env.HALEMU_FIRMWARE}' "$@" --estop-timeout-ms 10000\n`);
  fs.chmodSync(file, 0o755);
  return file;
}
