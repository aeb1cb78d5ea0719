// SPDX-License-Identifier: MIT
// Bundles the report and the monitor pages (esbuild): node build.mjs [--out DIR]
// [--node-modules DIR]. CMake runs it at build time with node_modules in the build tree;
// halemu embeds the outputs (report, monitor, compare, campaign: a .js and a .css each); the
// MCAP writer (mcap-writer.cjs + wasm-zstd.wasm) stays a file halemu export mcap runs.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : dflt;
};
const out = path.resolve(arg('--out', path.join(here, 'dist')));
const nodeModules = path.resolve(arg('--node-modules', path.join(here, 'node_modules')));
// esbuild from that node_modules (the build tree's, not the source tree's)
const esbuild = createRequire(path.join(nodeModules, 'x.js'))('esbuild');

// one IIFE per page; its exports as a global (HalemuReport.renderRunReport, HalemuReport.plots,
// HalemuMonitor.renderReplay ...) so other pages (halemu compare, campaign) can reuse them
for (const [entry, globalName] of [['report', 'HalemuReport'], ['monitor', 'HalemuMonitor'],
  ['compare', 'HalemuCompare'], ['campaign', 'HalemuCampaign']]) {
  await esbuild.build({
    entryPoints: { [entry]: path.join(here, `src/${entry}.js`) },
    bundle: true,
    minify: true,
    format: 'iife',
    globalName,
    target: ['chrome100', 'firefox100', 'safari15'],
    outdir: out,
    nodePaths: [nodeModules],
    legalComments: 'eof',  // ECharts' Apache-2.0 notice stays in the page
    logLevel: 'warning',
  });
}
// the MCAP writer of `halemu export mcap` (node, not a page): @mcap/core, @foxglove/schemas
// and the zstd WebAssembly bundled into one script; the .wasm next to it (the emscripten
// loader reads it from the script's folder under node)
await esbuild.build({
  entryPoints: { 'mcap-writer': path.join(here, 'src/mcap_writer.mjs') },
  bundle: true,
  platform: 'node',
  format: 'cjs',
  target: ['node18'],
  outExtension: { '.js': '.cjs' },
  outdir: out,
  nodePaths: [nodeModules],
  loader: { '.wasm': 'empty' },
  legalComments: 'eof',
  logLevel: 'warning',
});
fs.copyFileSync(path.join(nodeModules, '@foxglove/wasm-zstd/dist/wasm-zstd.wasm'),
                path.join(out, 'wasm-zstd.wasm'));
console.log('web: bundled into ' + out);
