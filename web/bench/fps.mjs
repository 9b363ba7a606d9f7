// Frame rate of the page in headless Chromium while it receives `state` at 50 Hz and the
// robot drives: requestAnimationFrame intervals over a few seconds. Prints figures; never
// fails on them. WHEG_BIN names the server binary (default: the release build); QUERY is
// appended to the page URL ("?quality=high", "?aa=0", see src/main.js); WEB_DIST serves
// another build of the page.

import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumOptions, startServer, stopServer } from '../support/wheg.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const seconds = Number(process.env.FPS_SECONDS ?? 8);

const { child: server, port } = await startServer({
  scene: process.env.SCENE ?? 'uniform-2',
  web: process.env.WEB_DIST ?? path.join(here, '..', 'dist'),
});
const browser = await chromium.launch(chromiumOptions);
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.goto(`http://127.0.0.1:${port}/${process.env.QUERY ?? ''}`);
await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
await page.keyboard.down('w');
// The first second after the robot starts moving is warm-up (shader compilation, the
// adaptive resolution settling) and is reported apart from the steady figures.
const warmupS = Number(process.env.FPS_WARMUP_SECONDS ?? 1);
const result = await page.evaluate(([s, w]) => new Promise((resolve) => {
  const gaps = [];
  let warmupFrames = 0;
  let states = 0;
  const original = window.wheg.conn.streamHandlers.get('state');
  window.wheg.conn.onStream('state', (m) => { states++; original(m); });
  const begin = performance.now();
  let last = begin;
  let start = null;
  function frame(now) {
    if (start === null) {
      warmupFrames++;
      if (now - begin >= w * 1000) start = now;
    } else {
      gaps.push(now - last);
    }
    last = now;
    if (start === null || now - start < s * 1000) requestAnimationFrame(frame);
    else resolve({ gaps, states, warmupFrames, warmup: (start - begin) / 1000, elapsed: (now - start) / 1000 });
  }
  requestAnimationFrame(frame);
}), [seconds, warmupS]);
await page.keyboard.up('w');
const gaps = result.gaps.slice().sort((a, b) => a - b);
const pct = (p) => gaps[Math.min(gaps.length - 1, Math.floor(p * gaps.length))];
// A missed frame: an interval longer than 1.5 display periods (the median interval).
const missed = gaps.filter((g) => g > 1.5 * pct(0.5)).length;
const settings = await page.evaluate(() => JSON.stringify(window.wheg.view.settings ?? 'n/a'));
const scale = await page.evaluate(() => window.wheg.view.adaptive?.scale);
console.log(`render settings ${settings}, query '${process.env.QUERY ?? ''}'`);
if (scale !== undefined) console.log(`adaptive resolution: drawing buffer at ${scale.toFixed(2)} x the CSS size at the end`);
console.log(`warm-up: ${result.warmupFrames} frames in the first ${result.warmup.toFixed(1)} s`);
console.log(`frames ${gaps.length} in ${result.elapsed.toFixed(1)} s: ${(gaps.length / result.elapsed).toFixed(1)} fps, `
  + `${missed} intervals over 1.5 display periods`);
console.log(`frame interval ms: median ${pct(0.5).toFixed(2)}, p95 ${pct(0.95).toFixed(2)}, p99 ${pct(0.99).toFixed(2)}, max ${gaps[gaps.length - 1].toFixed(2)}`);
console.log(`state frames received: ${(result.states / result.elapsed).toFixed(1)} per s`);
await browser.close();
await stopServer(server);
