// Frame rate of the page in headless Chromium while it receives `state` at 50 Hz and the
// robot drives: requestAnimationFrame intervals over a few seconds. Prints figures; never
// fails on them. WHEG_BIN names the server binary (default: the release build); QUERY is
// appended to the page URL ("?quality=high", "?aa=0", see src/main.js); WEB_DIST serves
// another build of the page.

import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumOptions } from '../support/wheg.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const wheg = process.env.WHEG_BIN ?? path.join(root, 'build', 'release', 'app', 'wheg');
const seconds = Number(process.env.FPS_SECONDS ?? 8);

const server = spawn(wheg, ['serve', '--port', '0', '--web', process.env.WEB_DIST ?? path.join(here, '..', 'dist'), '--scene', process.env.SCENE ?? 'uniform-2'],
  { stdio: ['ignore', 'pipe', 'inherit'] });
const port = await new Promise((resolve) => {
  let out = '';
  server.stdout.on('data', (d) => {
    out += d;
    const m = /:(\d+)\//.exec(out);
    if (m) resolve(Number(m[1]));
  });
});

const browser = await chromium.launch(chromiumOptions);
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.goto(`http://127.0.0.1:${port}/${process.env.QUERY ?? ''}`);
await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
await page.keyboard.down('w');
const result = await page.evaluate((s) => new Promise((resolve) => {
  const gaps = [];
  let states = 0;
  const original = window.wheg.conn.streamHandlers.get('state');
  window.wheg.conn.onStream('state', (m) => { states++; original(m); });
  let last = performance.now();
  const start = last;
  function frame(now) {
    gaps.push(now - last);
    last = now;
    if (now - start < s * 1000) requestAnimationFrame(frame);
    else resolve({ gaps, states, elapsed: (now - start) / 1000 });
  }
  requestAnimationFrame(frame);
}), seconds);
await page.keyboard.up('w');
const gaps = result.gaps.slice(5).sort((a, b) => a - b);
const pct = (p) => gaps[Math.min(gaps.length - 1, Math.floor(p * gaps.length))];
const settings = await page.evaluate(() => JSON.stringify(window.wheg.view.settings ?? 'n/a'));
const scale = await page.evaluate(() => window.wheg.view.adaptive?.scale);
console.log(`render settings ${settings}, query '${process.env.QUERY ?? ''}'`);
if (scale !== undefined) console.log(`adaptive resolution: drawing buffer at ${scale.toFixed(2)} x the CSS size at the end`);
console.log(`frames ${gaps.length} in ${result.elapsed.toFixed(1)} s: ${(gaps.length / result.elapsed).toFixed(1)} fps`);
console.log(`frame interval ms: median ${pct(0.5).toFixed(2)}, p95 ${pct(0.95).toFixed(2)}, p99 ${pct(0.99).toFixed(2)}, max ${gaps[gaps.length - 1].toFixed(2)}`);
console.log(`state frames received: ${(result.states / result.elapsed).toFixed(1)} per s`);
await browser.close();
server.kill('SIGTERM');
