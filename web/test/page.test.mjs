// The page against a real `wheg serve`, in Debian's Chromium driven by playwright-core.
// WHEG_BIN names the server binary (default: the release build).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, statSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { chromiumOptions, Client, startServer, stopServer, until } from '../support/wheg.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const artifacts = process.env.WHEG_ARTIFACTS ?? path.join(root, 'build', 'web-artifacts');

let server;
let port;
let browser;
let page;
// What the page sent over its websockets, parsed, in order (every connection it opened).
const sent = [];

// Records what `p` sends over its websockets into `into`.
function recordSent(p, into) {
  p.on('websocket', (ws) => ws.on('framesent', (frame) => {
    try {
      into.push(JSON.parse(frame.payload));
    } catch {
      into.push({ op: '(not JSON)' });
    }
  }));
}

// A restart keeps the token (WHEG_TOKEN), as an operator's --token-file would: the open page
// reconnects by itself.
let token;
const serve = (fixedPort = 0) => startServer({
  port: fixedPort, data: path.join(artifacts, 'data'), env: token ? { WHEG_TOKEN: token } : {},
});
// The page's URL as wheg serve prints it, with more query parameters.
const pageUrl = (query = '') => `http://127.0.0.1:${port}/?token=${encodeURIComponent(token)}${query ? `&${query}` : ''}`;
let printedUrl;

// A watching API client: get and state frames, never control.
async function apiClient() {
  const client = await Client.connect(port);
  await client.request('subscribe', { streams: ['state'], rate_hz: 20 });
  return client;
}

before(async () => {
  mkdirSync(artifacts, { recursive: true });
  ({ child: server, port, token, url: printedUrl } = await serve());
  browser = await chromium.launch(chromiumOptions);
  page = await browser.newPage({ viewport: { width: 1400, height: 850 }, acceptDownloads: true });
  recordSent(page, sent);
  await page.goto(printedUrl);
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

// Finding 8: the printed URL works; the token leaves the address bar at once and stays for
// the tab, so that a reload still connects.
test('the page at the printed URL hides the token and keeps working after a reload', async () => {
  assert.match(printedUrl, /\?token=[A-Za-z0-9_-]{43}$/);
  assert.equal(page.url(), `http://127.0.0.1:${port}/`);
  assert.equal(await page.evaluate(() => sessionStorage.getItem('wheg.token')), token);
  await page.reload();
  await page.waitForFunction(() => document.getElementById('conn').dataset.state === 'open', null, { timeout: 10000 });
  await page.waitForFunction(() => document.getElementById('control-holder').textContent === 'this page', null, { timeout: 10000 });
  assert.equal(page.url(), `http://127.0.0.1:${port}/`);
  assert.equal(await page.isHidden('#token-form'), true);
});

test('a page without the token asks for it, says when it is wrong, and connects with it', async () => {
  const p = await browser.newPage({ viewport: { width: 800, height: 600 } });
  await p.goto(`http://127.0.0.1:${port}/`);
  await p.waitForSelector('#token-form:not([hidden])', { timeout: 10000 });
  assert.equal(await p.textContent('#conn'), 'token needed');
  await p.fill('#token-input', 'not-the-token');
  await p.click('#token-form button');
  await p.waitForFunction(() => document.getElementById('conn').textContent === 'wrong token', null, { timeout: 10000 });
  assert.equal(await p.isHidden('#token-form'), false);
  await p.fill('#token-input', token);
  await p.click('#token-form button');
  await p.waitForFunction(() => document.getElementById('conn').dataset.state === 'open', null, { timeout: 10000 });
  assert.equal(await p.isHidden('#token-form'), true);
  await p.close();
});

test('holding W drives the robot forward and the plots move; releasing lets the deadman stop it', async () => {
  const api = await apiClient();
  await until(() => api.latest.state?.pose, 5000, 'a state frame');
  const x0 = api.latest.state.pose.p[0];
  const plotPoints0 = await page.evaluate(() => window.wheg.plots.plots.height.rings[0].count);
  await page.focus('body');
  await page.keyboard.down('w');
  await until(() => api.latest.state.command.v > 0 && api.latest.state.pose.p[0] > x0 + 0.05, 8000, 'x to grow');
  await page.keyboard.up('w');
  const plotPoints1 = await page.evaluate(() => window.wheg.plots.plots.height.rings[0].count);
  assert.ok(plotPoints1 > plotPoints0, 'plots received samples');
  await until(() => api.latest.state.command.v === 0, 3000, 'the robot to be stopped');
  // The legs bring the chassis to rest within a few centimetres (the gait settles); from
  // then on it stays.
  const xAtStop = api.latest.state.pose.p[0];
  let previous = xAtStop;
  await until(async () => {
    await new Promise((r) => setTimeout(r, 200));
    const x = api.latest.state.pose.p[0];
    const settled = Math.abs(x - previous) < 0.002;
    previous = x;
    return settled;
  }, 4000, 'the chassis to come to rest');
  const xStopped = api.latest.state.pose.p[0];
  assert.ok(Math.abs(xStopped - xAtStop) < 0.1, `coasted ${(xStopped - xAtStop).toFixed(3)} m after the stop`);
  await new Promise((r) => setTimeout(r, 1500));
  assert.ok(Math.abs(api.latest.state.pose.p[0] - xStopped) < 0.01, 'robot stays where it stopped');
  await api.close();
});

test('the on-screen joystick drives by touch', async () => {
  const api = await apiClient();
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: true, maxTouchPoints: 1 });
  const pad = await page.locator('#joystick').boundingBox();
  const x = pad.x + pad.width / 2;
  const touch = (type, y) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: y === undefined ? [] : [{ x, y }] });
  // A finger on the pad's centre, pushed up (forward): the robot is commanded forward.
  await touch('touchStart', pad.y + pad.height / 2);
  await touch('touchMove', pad.y + pad.height * 0.15);
  await until(() => api.latest.state?.command.v > 0.15, 3000, 'a forward command from the joystick');
  assert.ok(Math.abs(api.latest.state.command.w) < 0.05, `turn ${api.latest.state.command.w}`);
  // Lifted: the command goes back to zero.
  await touch('touchEnd');
  await until(() => api.latest.state.command.v === 0, 3000, 'the command to stop');
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: false });
  await cdp.detach();
  await api.close();
});

test('the height slider changes the commanded h', async () => {
  const api = await apiClient();
  const h = await page.$eval('#height', (el) => {
    el.value = '0.09';
    el.dispatchEvent(new Event('input', { bubbles: true }));
    return Number(el.value);
  });
  assert.ok(Math.abs(h - 0.09) < 1e-9, `slider holds ${h}`);
  await until(() => api.latest.state && Math.abs(api.latest.state.command.h - h) < 1e-9, 3000, `h = ${h}`);
  await api.close();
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
  await api.close();
});

test('a parameter change is one controller request, params only, and at most one fetch of the list', async () => {
  const api = await apiClient();
  const before = (await api.request('get', { what: 'controllers' })).result;
  const hopf = before.available.find((c) => c.name === 'hopf');
  const mu = hopf.params.find((p) => p.name === 'mu');
  if (before.current !== 'hopf') {
    await page.selectOption('#controller-select', 'hopf');
    await page.click('#controller-apply');
    await until(async () => (await api.request('get', { what: 'controllers' })).result.current === 'hopf', 5000, 'hopf');
  }
  await page.waitForSelector('#controller-form input[name=mu]');
  const current = (await api.request('get', { what: 'controllers' })).result.values.mu;
  const target = Math.abs(current - 1.75) > 1e-9 ? 1.75 : 2.0;
  assert.ok(target > mu.min && target < mu.max);
  const mark = sent.length;
  await page.fill('#controller-form input[name=mu]', String(target));
  await page.click('#controller-apply');
  await until(async () => (await api.request('get', { what: 'controllers' })).result.values.mu === target, 5000, `mu = ${target}`);
  // The page shows the new value, and whatever the server's event asks of it is done.
  await page.waitForFunction((v) => window.wheg.page.controllers?.values.mu === v, target, { timeout: 5000 });
  await new Promise((r) => setTimeout(r, 500));
  const frames = sent.slice(mark);
  const changes = frames.filter((m) => m.op === 'controller');
  assert.equal(changes.length, 1, JSON.stringify(changes));
  assert.deepEqual(Object.keys(changes[0]).sort(), ['id', 'op', 'params'], 'params only, no name');
  assert.equal(changes[0].params.mu, target);
  const fetches = frames.filter((m) => m.op === 'get' && m.what === 'controllers');
  // The reply carries the list; the server's `controller` event is worth one fetch (a change
  // made elsewhere looks the same), and a server that sends none for a tuning needs none.
  assert.ok(fetches.length <= 1, `${fetches.length} fetches of the controller list`);
  assert.equal(Number(await page.inputValue('#controller-form input[name=mu]')), target);
  await api.close();
});

// A second page watches while the first holds control; it takes control when a control
// event's code says that control was released, never on the message's words alone.
test('a page takes control when a control event says it was released', async () => {
  const other = await browser.newPage({ viewport: { width: 800, height: 600 } });
  const otherSent = [];
  recordSent(other, otherSent);
  await other.goto(pageUrl());
  await other.waitForFunction(() => window.wheg?.page.holder && window.wheg.page.holder !== '-', null, { timeout: 10000 });
  assert.notEqual(await other.textContent('#control-holder'), 'this page');
  const hellos = () => otherSent.filter((m) => m.op === 'hello' && m.control === true).length;
  const hellos0 = hellos();
  const inject = (event) => other.evaluate((e) => window.wheg.conn.receive(JSON.stringify(e)), event);
  await inject({ op: 'event', seq: 1e6, t: 0, kind: 'control', source: 'net', code: 'control_taken', message: 'someone released the brakes' });
  await new Promise((r) => setTimeout(r, 300));
  assert.equal(hellos(), hellos0, 'control_taken does not make the page ask for control');
  // The first page gives control back; the second takes it.
  await page.evaluate(() => window.wheg.conn.request('hello', { control: false }));
  await inject({ op: 'event', seq: 1e6 + 1, t: 0, kind: 'control', source: 'net', code: 'control_released', message: 'page released control' });
  await other.waitForFunction(() => document.getElementById('control-holder').textContent === 'this page', null, { timeout: 5000 });
  await other.close();
  // Back to the first page for the tests that follow.
  await page.click('#take-control');
  await until(async () => (await page.evaluate(() => window.wheg.conn.request('hello', { control: true }).catch(() => ({})))).control, 5000, 'the first page to hold control again');
  assert.equal(await page.textContent('#control-holder'), 'this page');
});

test('record start and stop offer the finished recording as a CSV download', async () => {
  const api = await apiClient();
  await until(() => api.latest.state, 5000, 'a state frame');
  await page.click('#record-start');
  const status = await until(async () => {
    const s = (await api.request('get', { what: 'status' })).result;
    return s.recording && s;
  }, 5000, 'the recording to start');
  assert.match(status.record_file, /^page-.*\.csv$/);
  assert.equal(await page.isHidden('#record-link'), true, 'no link while recording');
  const seq0 = api.latest.state.seq;
  await until(() => api.latest.state.seq >= seq0 + 25, 5000, '25 ticks recorded');
  await page.click('#record-stop');
  await page.waitForSelector('#record-link:not([hidden])', { timeout: 5000 });
  const link = await page.$eval('#record-link', (a) => ({ href: a.getAttribute('href'), download: a.download, text: a.textContent }));
  assert.equal(link.href, `/data/${status.record_file}?token=${encodeURIComponent(token)}`);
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
  await api.close();
});

test('shows a server restart and reconnects by itself', async () => {
  await stopServer(server);
  server = null;
  await page.waitForFunction(() => document.getElementById('conn').dataset.state !== 'open', null, { timeout: 5000 });
  assert.match(await page.textContent('#conn'), /disconnected|connecting/);
  ({ child: server } = await serve(port));
  await page.waitForFunction(() => document.getElementById('conn').dataset.state === 'open', null, { timeout: 10000 });
  assert.equal(await page.textContent('#control-holder'), 'this page');
});

test('screenshot while driving over uniform-2 (CI artifact)', async () => {
  await page.selectOption('#scene-select', 'uniform-2');
  await page.click('#scene-load');
  const api = await apiClient();
  await until(() => api.latest.state && api.latest.state.scene_rev > 1, 10000, 'the new scene');
  await page.focus('body');
  await page.keyboard.down('w');
  await until(() => api.latest.state.pose && api.latest.state.pose.p[0] > 0.3, 15000, 'driving on uniform-2');
  const file = path.join(artifacts, 'driving-uniform-2.png');
  await page.screenshot({ path: file });
  await page.keyboard.up('w');
  await api.close();
  // A PNG of the whole page with the view drawn in it, not an empty file.
  const png = readFileSync(file);
  assert.equal(png.subarray(1, 4).toString(), 'PNG');
  assert.ok(statSync(file).size > 50000, `${statSync(file).size} bytes`);
});

// The low quality mode draws the static world unlit, its lighting baked into the vertex
// colours: it must look like the Lambert-lit world it replaces (same lights, same units).
// uniform-2 is a smooth heightfield; pipe-rocks a plane, a cylinder and flat-shaded rocks.
for (const { scene, target, camera } of [
  { scene: 'uniform-2', target: [3, 0, 0], camera: [2.8, -0.4, 1.0] },
  { scene: 'pipe-rocks', target: [1.2, 0, 0], camera: [0.4, -0.5, 0.5] },
]) {
  test(`the baked world looks like the lit one (${scene})`, async () => {
    // The test page holds control: it loads the scene.
    await page.selectOption('#scene-select', scene);
    await page.click('#scene-load');
    const grab = async (baked) => {
      const p = await browser.newPage({ viewport: { width: 800, height: 600 } });
      await p.goto(pageUrl(`quality=low&adaptive=0&dpr=0.5&baked=${baked}`));
      await p.waitForFunction((name) => window.wheg?.view.parts.length > 0 && window.wheg.view.sceneName === name, scene, { timeout: 10000 });
      const pixels = await p.evaluate(([t, c]) => {
        const { view } = window.wheg;
        view.follow = false;
        view.robot.visible = false;
        view.path.visible = false;
        // Looking down at the world only, from a fixed place.
        view.controls.target.set(...t);
        view.camera.position.set(...c);
        view.controls.update();
        view.render(performance.now());
        const probe = document.createElement('canvas');
        probe.width = 48;
        probe.height = 48;
        const g = probe.getContext('2d');
        g.drawImage(document.getElementById('canvas3d'), 0, 0, 48, 48);
        return Array.from(g.getImageData(0, 0, 48, 48).data);
      }, [target, camera]);
      await p.close();
      return pixels;
    };
    const lit = await grab(0);
    const baked = await grab(1);
    let difference = 0;
    let brightest = 0;
    let darkest = Infinity;
    for (let i = 0; i < lit.length; i += 4) {
      for (let c = 0; c < 3; c++) difference += Math.abs(lit[i + c] - baked[i + c]);
      const luma = lit[i] + lit[i + 1] + lit[i + 2];
      brightest = Math.max(brightest, luma);
      darkest = Math.min(darkest, luma);
    }
    const meanDifference = difference / ((lit.length / 4) * 3);
    assert.ok(brightest - darkest > 40, `the view is shaded (luma span ${brightest - darkest})`);
    assert.ok(meanDifference < 1, `mean difference ${meanDifference.toFixed(2)} of 255`);
  });
}

test('a page opened on a running scene shows it as the current one', async () => {
  await page.selectOption('#scene-select', 'step-15cm');
  await page.click('#scene-load');
  const p = await browser.newPage({ viewport: { width: 800, height: 600 } });
  await p.goto(pageUrl());
  await p.waitForFunction(() => window.wheg?.view.sceneName === 'step-15cm', null, { timeout: 10000 });
  await p.waitForFunction(() => document.getElementById('scene-select').value === 'step-15cm', null, { timeout: 5000 });
  await p.close();
});
