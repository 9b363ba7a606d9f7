// Where the page's frame time goes in headless Chromium (SwiftShader) while the robot
// drives and `state` arrives at 50 Hz: for the page as shipped and with parts of its work
// switched off, the frame rate, the missed frames and the CPU each process used (the GPU
// process runs SwiftShader and the compositor; on two cores their sum decides whether 60
// fps hold). Prints figures; never fails on them. WHEG_BIN names the server binary; QUERY is
// appended to the page URL (e.g. "?quality=high"); PROFILE_SECONDS is the window per variant.

import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { chromium } from 'playwright-core';
import { chromiumOptions, startServer, stopServer } from '../support/wheg.mjs';

const seconds = Number(process.env.PROFILE_SECONDS ?? 6);
const query = process.env.QUERY ?? '';

// Each variant: extra URL parameters, then code run in the page before measuring.
const variants = {
  'as shipped': ['', ''],
  'terrain lit per pixel (?baked=0)': ['baked=0', ''],
  'plots not redrawn': ['', 'window.wheg.plots.paused = true'],
  'robot hidden': ['', 'window.wheg.view.robot.visible = false'],
  'terrain hidden': ['', 'window.wheg.view.world.visible = false'],
  'robot and terrain hidden': ['', 'window.wheg.view.robot.visible = false; window.wheg.view.world.visible = false'],
  'no 3D render': ['', 'window.wheg.view.render = () => {}'],
};

// CPU seconds used so far by the server and by each kind of Chromium process.
function cpuSeconds(serverPid) {
  const out = {};
  const ticks = (pid) => {
    const fields = readFileSync(`/proc/${pid}/stat`, 'utf8').split(') ')[1].split(' ');
    return (Number(fields[11]) + Number(fields[12])) / 100; // utime + stime, USER_HZ = 100
  };
  for (const line of execFileSync('ps', ['-eo', 'pid=,args=']).toString().split('\n')) {
    const m = /^\s*(\d+)\s+(\S+)(.*)$/.exec(line);
    if (!m || !m[2].includes('chromium')) continue;
    const kind = /--type=(\S+)/.exec(m[3])?.[1] ?? 'browser';
    try {
      out[kind] = (out[kind] ?? 0) + ticks(m[1]);
    } catch {
      // the process ended between ps and the read
    }
  }
  out.server = ticks(serverPid);
  return out;
}

const { child, port } = await startServer({ scene: process.env.SCENE ?? 'uniform-2' });
const browser = await chromium.launch(chromiumOptions);
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
for (const [name, [extra, code]] of Object.entries(variants)) {
  const params = [query.replace(/^\?/, ''), extra].filter(Boolean).join('&');
  await page.goto(`http://127.0.0.1:${port}/${params ? `?${params}` : ''}`);
  await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
  // Each variant drives the same stretch: from the start, on a reset world.
  await page.waitForFunction(() => document.getElementById('control-holder').textContent === 'this page', null, { timeout: 5000 });
  await page.click('#sim-reset');
  await page.focus('body');
  await page.keyboard.down('w');
  if (code) await page.evaluate(code);
  await page.waitForTimeout(1000); // warm-up: shaders, the adaptive resolution
  const before = cpuSeconds(child.pid);
  const wallStart = performance.now();
  const frames = await page.evaluate((s) => new Promise((resolve) => {
    let count = 0;
    let missed = 0;
    const start = performance.now();
    let last = start;
    function frame(now) {
      count++;
      if (now - last > 25) missed++; // over 1.5 periods of a 60 Hz display
      last = now;
      if (now - start < s * 1000) requestAnimationFrame(frame);
      else resolve({ count, missed, elapsed: (now - start) / 1000 });
    }
    requestAnimationFrame(frame);
  }), seconds);
  const wall = (performance.now() - wallStart) / 1000;
  const after = cpuSeconds(child.pid);
  await page.keyboard.up('w');
  const cpu = Object.keys(after)
    .map((k) => [k, (after[k] - (before[k] ?? 0)) / wall])
    .filter(([, share]) => share >= 0.005)
    .sort((a, b) => b[1] - a[1])
    .map(([k, share]) => `${k} ${(100 * share).toFixed(0)}%`);
  console.log(`${name}: ${(frames.count / frames.elapsed).toFixed(1)} fps, ${frames.missed} missed; CPU ${cpu.join(', ')}`);
}
await browser.close();
await stopServer(child);
