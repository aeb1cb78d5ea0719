// SPDX-License-Identifier: MIT
// A screenshot of one of halemu's pages for docs/ (not a test): node screenshot.mjs PAGE.html
// OUT.png [HEIGHT] [TOP]. Opens the page offline in headless Chromium (browser.mjs), waits for its
// ready flag, fails on any console or page error, and saves HEIGHT px (default: all) from TOP (default 0).
import path from 'node:path';
import { launch, openPage, check, main } from './browser.mjs';

const [file, png, height, top] = process.argv.slice(2);
main('screenshot of ' + file, async () => {
  const { browser } = await launch();
  try {
    const { page, errors } = await openPage(browser, { width: 1400, height: 1000 });
    await page.route(/^(?!file:)/, (route) => { errors.push('network: ' + route.request().url()); route.abort(); });
    await page.goto('file://' + path.resolve(file));
    await page.waitForFunction(() => window.halemuReport && window.halemuReport.ready, null, { timeout: 60000 });
    await page.waitForTimeout(500);
    check(errors.length === 0, 'console / page errors:\n' + errors.join('\n'));
    const full = await page.evaluate(() => document.documentElement.scrollHeight);
    await page.screenshot({ path: png, fullPage: true,
      clip: { x: 0, y: Number(top || 0), width: 1400, height: Math.min(full - Number(top || 0), Number(height || full)) } });
  } finally {
    await browser.close();
  }
});
