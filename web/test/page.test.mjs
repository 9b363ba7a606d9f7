// The page against a real `wheg serve`, in Debian's Chromium driven by playwright-core.
// WHEG_BIN names the server binary (default: the release build).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumOptions } from '../support/wheg.mjs';
import WebSocket from 'ws';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const wheg = process.env.WHEG_BIN ?? path.join(root, 'build', 'release', 'app', 'wheg');
const artifacts = process.env.WHEG_ARTIFACTS ?? path.join(root, 'build', 'web-artifacts');
const webRoot = path.join(here, '..', 'dist');

let server;
let port;
let browser;
let page;

function startServer(fixedPort = 0, scene = 'flat') {
  return new Promise((resolve, reject) => {
    const child = spawn(wheg, ['serve', '--port', String(fixedPort), '--web', webRoot, '--scene', scene,
      '--data', path.join(artifacts, 'data')], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = /http:\/\/127\.0\.0\.1:(\d+)\//.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({ child, port: Number(m[1]) });
      }
    });
    child.stderr.on('data', (d) => { out += d; });
    child.on('exit', (code) => reject(new Error(`server exited ${code}: ${out}`)));
  });
}

function stopServer(child) {
  return new Promise((resolve) => {
    child.removeAllListeners('exit');
    child.on('exit', resolve);
    child.kill('SIGTERM');
  });
}

// A watching API client: get and state frames, never control.
async function apiClient() {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, 'wheg.v1');
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  let nextId = 1;
  const pending = new Map();
  const client = { ws, state: null };
  ws.on('message', (data) => {
    const m = JSON.parse(data);
    if (m.op === 'state') client.state = m;
    if (m.op === 'reply' && pending.has(m.id)) {
      pending.get(m.id)(m);
      pending.delete(m.id);
    }
  });
  client.request = (op, fields = {}) => new Promise((resolve) => {
    const id = nextId++;
    pending.set(id, resolve);
    ws.send(JSON.stringify({ op, id, ...fields }));
  });
  await client.request('subscribe', { streams: ['state'], rate_hz: 20 });
  return client;
}

async function until(predicate, timeoutMs, what) {
  const start = Date.now();
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() - start > timeoutMs) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 100));
  }
}

before(async () => {
  mkdirSync(artifacts, { recursive: true });
  ({ child: server, port } = await startServer());
  browser = await chromium.launch(chromiumOptions);
  page = await browser.newPage({ viewport: { width: 1400, height: 850 }, acceptDownloads: true });
  await page.goto(`http://127.0.0.1:${port}/`);
});

after(async () => {
  await browser?.close();
  if (server) await stopServer(server);
});

test('connects and draws a non-blank 3D view within 5 s', async () => {
  await page.waitForFunction(() => document.getElementById('conn').dataset.state === 'open', null, { timeout: 5000 });
  const colours = await page.waitForFunction(() => {
    const c = document.getElementById('canvas3d');
    // The drawing buffer is not preserved after compositing: draw a frame and read it at once.
    window.wheg.view.render(performance.now());
    const probe = document.createElement('canvas');
    probe.width = 64;
    probe.height = 64;
    const g = probe.getContext('2d');
    g.drawImage(c, 0, 0, 64, 64);
    const px = g.getImageData(0, 0, 64, 64).data;
    const seen = new Set();
    for (let i = 0; i < px.length; i += 4) seen.add((px[i] >> 4) * 256 + (px[i + 1] >> 4) * 16 + (px[i + 2] >> 4));
    // Sky, ground and the robot's parts: a blank canvas has one colour.
    return window.wheg.view.parts.length > 0 && seen.size >= 8 ? seen.size : false;
  }, null, { timeout: 5000 });
  assert.ok((await colours.jsonValue()) >= 8);
});

test('holding W drives the robot forward and the plots move; releasing lets the deadman stop it', async () => {
  const api = await apiClient();
  await until(() => api.state?.pose, 5000, 'a state frame');
  const x0 = api.state.pose.p[0];
  const plotPoints0 = await page.evaluate(() => window.wheg.plots.plots.height.rings[0].count);
  await page.focus('body');
  await page.keyboard.down('w');
  await until(() => api.state.command.v > 0 && api.state.pose.p[0] > x0 + 0.05, 8000, 'x to grow');
  await page.keyboard.up('w');
  const plotPoints1 = await page.evaluate(() => window.wheg.plots.plots.height.rings[0].count);
  assert.ok(plotPoints1 > plotPoints0, 'plots received samples');
  await until(() => api.state.command.v === 0, 3000, 'the robot to be stopped');
  // The legs bring the chassis to rest within a few centimetres (the gait settles); from
  // then on it stays.
  const xAtStop = api.state.pose.p[0];
  let previous = xAtStop;
  await until(async () => {
    await new Promise((r) => setTimeout(r, 200));
    const x = api.state.pose.p[0];
    const settled = Math.abs(x - previous) < 0.002;
    previous = x;
    return settled;
  }, 4000, 'the chassis to come to rest');
  const xStopped = api.state.pose.p[0];
  assert.ok(Math.abs(xStopped - xAtStop) < 0.1, `coasted ${(xStopped - xAtStop).toFixed(3)} m after the stop`);
  await new Promise((r) => setTimeout(r, 1500));
  assert.ok(Math.abs(api.state.pose.p[0] - xStopped) < 0.01, 'robot stays where it stopped');
  api.ws.close();
});

test('the height slider changes the commanded h', async () => {
  const api = await apiClient();
  const h = await page.$eval('#height', (el) => {
    el.value = '0.09';
    el.dispatchEvent(new Event('input', { bubbles: true }));
    return Number(el.value);
  });
  assert.ok(Math.abs(h - 0.09) < 1e-9, `slider holds ${h}`);
  await until(() => api.state && Math.abs(api.state.command.h - h) < 1e-9, 3000, `h = ${h}`);
  api.ws.close();
});

test('switching controller and editing a parameter reach the server', async () => {
  const api = await apiClient();
  await page.selectOption('#controller-select', 'hopf');
  await page.click('#controller-apply');
  await until(async () => (await api.request('get', { what: 'controllers' })).result.current === 'hopf', 5000, 'hopf');
  await page.waitForSelector('#controller-form input[name=mu]');
  await page.fill('#controller-form input[name=mu]', '1.5');
  await page.click('#controller-apply');
  await until(async () => (await api.request('get', { what: 'controllers' })).result.values.mu === 1.5, 5000, 'mu = 1.5');
  api.ws.close();
});

test('record start and stop offer the finished recording as a CSV download', async () => {
  const api = await apiClient();
  await until(() => api.state, 5000, 'a state frame');
  await page.click('#record-start');
  const status = await until(async () => {
    const s = (await api.request('get', { what: 'status' })).result;
    return s.recording && s;
  }, 5000, 'the recording to start');
  assert.match(status.record_file, /^page-.*\.csv$/);
  assert.equal(await page.isHidden('#record-link'), true, 'no link while recording');
  const seq0 = api.state.seq;
  await until(() => api.state.seq >= seq0 + 25, 5000, '25 ticks recorded');
  await page.click('#record-stop');
  await page.waitForSelector('#record-link:not([hidden])', { timeout: 5000 });
  const link = await page.$eval('#record-link', (a) => ({ href: a.getAttribute('href'), download: a.download, text: a.textContent }));
  assert.equal(link.href, `/data/${status.record_file}`);
  assert.equal(link.download, status.record_file);
  assert.match(link.text, new RegExp(`${status.record_file.replace(/\./g, '\\.')}.*\\d+ rows`));

  // Clicking it downloads the file (Content-Disposition: attachment).
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 5000 }), page.click('#record-link')]);
  assert.equal(download.suggestedFilename(), status.record_file);
  const csv = readFileSync(await download.path(), 'utf8');
  const lines = csv.trimEnd().split('\n');
  const header = lines[0].split(',');
  assert.equal(header[0], 't_s');
  assert.ok(header.includes('x_m') && header.includes('cmd_v_m_s'), lines[0]);
  const rows = Number(/(\d+) rows/.exec(link.text)[1]);
  assert.ok(rows >= 25, `${rows} rows`);
  assert.equal(lines.length - 1, rows);
  for (const line of lines.slice(1)) assert.equal(line.split(',').length, header.length);
  // The same bytes over fetch, with the CSV content type.
  const fetched = await page.evaluate(async (href) => {
    const r = await fetch(href);
    return { status: r.status, type: r.headers.get('content-type'), disposition: r.headers.get('content-disposition'), text: await r.text() };
  }, link.href);
  assert.equal(fetched.status, 200);
  assert.equal(fetched.type, 'text/csv; charset=utf-8');
  assert.equal(fetched.disposition, `attachment; filename="${status.record_file}"`);
  assert.equal(fetched.text, csv);
  api.ws.close();
});

test('shows a server restart and reconnects by itself', async () => {
  await stopServer(server);
  server = null;
  await page.waitForFunction(() => document.getElementById('conn').dataset.state !== 'open', null, { timeout: 5000 });
  assert.match(await page.textContent('#conn'), /disconnected|connecting/);
  ({ child: server } = await startServer(port));
  await page.waitForFunction(() => document.getElementById('conn').dataset.state === 'open', null, { timeout: 10000 });
  assert.equal(await page.textContent('#control-holder'), 'this page');
});

test('screenshot while driving over uniform-2 (CI artifact)', async () => {
  await page.selectOption('#scene-select', 'uniform-2');
  await page.click('#scene-load');
  const api = await apiClient();
  await until(() => api.state && api.state.scene_rev > 1, 10000, 'the new scene');
  await page.focus('body');
  await page.keyboard.down('w');
  await until(() => api.state.pose && api.state.pose.p[0] > 0.3, 15000, 'driving on uniform-2');
  const file = path.join(artifacts, 'driving-uniform-2.png');
  await page.screenshot({ path: file });
  await page.keyboard.up('w');
  api.ws.close();
  assert.ok(file);
});
