// The telemetry and teleoperation page. Uses only the documented websocket API
// (docs/api.md): hello, get, subscribe, drive, controller, sim, scene, spawn, record.

import './style.css';
import { Connection } from './connection.js';
import { Teleop } from './teleop.js';
import { Plots } from './plots.js';
import { View3D, renderSettings } from './view3d.js';

const $ = (id) => document.getElementById(id);

// The token (docs/api.md): read once from the URL wheg serve printed, kept for this tab
// (sessionStorage survives a reload, not the tab), and taken out of the address bar so that
// it is not bookmarked, shared or shown. It goes with the websocket and recording URLs.
const TOKEN_KEY = 'wheg.token';
function takeTokenFromUrl() {
  const url = new URL(location.href);
  if (!url.searchParams.has('token')) return;
  sessionStorage.setItem(TOKEN_KEY, url.searchParams.get('token'));
  url.searchParams.delete('token');
  history.replaceState(history.state, '', url.pathname + url.search + url.hash);
}
takeTokenFromUrl();
const token = () => sessionStorage.getItem(TOKEN_KEY) ?? '';
const withToken = (path) => (token()
  ? `${path}${path.includes('?') ? '&' : '?'}token=${encodeURIComponent(token())}` : path);
const wsUrl = () => `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${withToken('/ws')}`;

const conn = new Connection(wsUrl);
const teleop = new Teleop();
// ?quality=low|high|auto (default auto: low on software WebGL), and for profiling
// ?aa=0|1, ?shadows=0|1, ?lambert=0|1, ?coarse=0|1, ?adaptive=0|1, ?baked=0|1, ?dpr=N, ?terrain_tris=N,
// ?plot_hz=N.
const query = new URLSearchParams(location.search);
const flag = (name) => (query.has(name) ? query.get(name) !== '0' : undefined);
const view = new View3D($('canvas3d'), renderSettings(query.get('quality') ?? 'auto', {
  aa: flag('aa'),
  shadows: flag('shadows'),
  lambert: flag('lambert'),
  coarse: flag('coarse'),
  dpr: query.has('dpr') ? Number(query.get('dpr')) : undefined,
  terrainTriangles: query.has('terrain_tris') ? Number(query.get('terrain_tris')) : undefined,
  adaptive: flag('adaptive'),
  baked: flag('baked'),
}));
const plots = new Plots($('plots'));
const page = { sceneRevision: -1, lastState: null, controllers: null, holder: '-' };
// Exposed for tests and benchmarks (read-only use).
window.wheg = { conn, teleop, view, plots, page };

plots.add('height', 'chassis height', ['z'], 'm');
plots.add('speed', 'forward speed', ['v', 'v cmd'], 'm/s');
plots.add('yaw', 'yaw rate', ['w', 'w cmd'], 'rad/s');
plots.add('offset', 'hub offset e (wheel 0..3)', ['e0', 'e0 cmd', 'e1', 'e1 cmd', 'e2', 'e2 cmd', 'e3', 'e3 cmd'], 'rad');
plots.add('phase', 'oscillator phases (mod 2π)', ['φ0', 'φ1', 'φ2', 'φ3'], 'rad');

function showError(error) {
  if (!error) return;
  const text = error.field ? `${error.field}: ${error.message}` : error.message;
  $('last-error').textContent = text;
  $('last-error').title = `${error.code ?? ''} ${text}`;
}

conn.addEventListener('state', (e) => {
  $('conn').dataset.state = e.detail;
  $('conn').textContent = e.detail === 'open' ? 'connected' : e.detail === 'closed' ? 'disconnected, retrying' : 'connecting';
});
conn.addEventListener('error-reply', (e) => showError(e.detail));

// A websocket refused for its token only shows as a failed connection: a plain GET of /ws
// tells (401), and then the page asks for the token instead of retrying.
conn.addEventListener('open', () => { $('token-form').hidden = true; });
conn.addEventListener('close', async () => {
  try {
    const answer = await fetch(withToken('/ws'), { cache: 'no-store' });
    if (answer.status !== 401) return;
  } catch {
    return;
  }
  conn.close();
  $('conn').textContent = token() ? 'wrong token' : 'token needed';
  $('token-form').hidden = false;
  $('token-input').focus();
});
$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  sessionStorage.setItem(TOKEN_KEY, $('token-input').value.trim());
  $('token-input').value = '';
  $('token-form').hidden = true;
  conn.open();
});

// The scene list shows the scene the server runs (whichever of the list and the scene
// arrives first).
function selectCurrentScene() {
  const select = $('scene-select');
  if ([...select.options].some((o) => o.value === view.sceneName)) select.value = view.sceneName;
}

async function refreshScene() {
  const scene = await conn.request('get', { what: 'scene' });
  view.setScene(scene);
  page.sceneRevision = scene.revision ?? page.sceneRevision;
  selectCurrentScene();
}

// The controller panel from a controller list: `get controllers`, or the reply to a
// `controller` request, which is the same list (docs/api.md).
function showControllers(list) {
  page.controllers = list;
  const select = $('controller-select');
  select.replaceChildren(...list.available.map((c) => new Option(c.name, c.name, false, c.name === list.current)));
  buildControllerForm(list.current);
}

// Fetches the list for a change made elsewhere (a `controller` event). One fetch at a time:
// asked again while one is on its way, it fetches once more after it, never more.
let controllersFetch = null;
let controllersStale = false;
function refreshControllers() {
  if (controllersFetch) {
    controllersStale = true;
    return controllersFetch;
  }
  controllersFetch = (async () => {
    try {
      do {
        controllersStale = false;
        showControllers(await conn.request('get', { what: 'controllers' }));
      } while (controllersStale);
    } finally {
      controllersFetch = null;
    }
  })();
  return controllersFetch;
}

function buildControllerForm(name) {
  const form = $('controller-form');
  const info = page.controllers?.available.find((c) => c.name === name);
  form.replaceChildren();
  if (!info) return;
  const values = page.controllers.current === name ? page.controllers.values ?? {} : {};
  const current = new Map(Object.entries(values));
  for (const p of info.params) {
    const label = document.createElement('label');
    label.title = p.description ?? '';
    const text = document.createElement('span');
    text.innerHTML = `${p.name} <span class="unit">[${p.unit}] ${p.min}…${p.max}</span>`;
    const input = document.createElement('input');
    Object.assign(input, { type: 'number', name: p.name, min: p.min, max: p.max, step: 'any' });
    input.value = current.get(p.name) ?? p.default;
    label.append(text, input);
    form.appendChild(label);
  }
}

async function refreshScenes() {
  const scenes = await conn.request('get', { what: 'scenes' });
  const names = scenes.scenes ?? scenes;
  $('scene-select').replaceChildren(...names.map((s) => new Option(s.name ?? s, s.name ?? s)));
  selectCurrentScene();
}

async function takeControl() {
  try {
    const reply = await conn.request('hello', { protocol: 1, control: true, name: 'page' });
    page.holder = reply.control ? 'this page' : `client ${reply.holder ?? '?'}`;
    page.limits = reply.drive;
    if (reply.drive) {
      // Whole millimetres, so that the slider's steps land on round heights.
      $('height').min = Math.ceil(reply.drive.h_min * 1000) / 1000;
      $('height').max = Math.floor(reply.drive.h_max * 1000) / 1000;
    }
  } catch (error) {
    page.holder = 'another client';
    showError(error);
  }
  $('control-holder').textContent = page.holder;
}

conn.addEventListener('open', async () => {
  try {
    await takeControl();
    await conn.request('subscribe', { streams: ['state', 'controller', 'events'], rate_hz: 50 });
    await Promise.all([refreshScene(), refreshControllers(), refreshScenes()]);
  } catch (error) {
    showError(error);
  }
});

function yawOf(q) {
  const [w, x, y, z] = q;
  return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));

// Status texts change with every state frame (50 Hz): write only what differs, and the time
// to a tenth of a second, so that the page does not lay itself out 50 times a second.
const shownText = new Map();
function setText(id, text) {
  if (shownText.get(id) === text) return;
  shownText.set(id, text);
  $(id).textContent = text;
}

conn.onStream('state', (s) => {
  const prev = page.lastState;
  page.lastState = s;
  setText('sim-time', s.t.toFixed(1));
  setText('rtf', s.rtf?.toFixed(2) ?? '-');
  if (s.scene_rev !== undefined && s.scene_rev !== page.sceneRevision) {
    page.sceneRevision = s.scene_rev;
    refreshScene().catch(showError);
  }
  if (!s.pose) return;
  // The chassis' centre sits about h - 32 mm above the ground (docs/robots.md).
  view.pushState(s.t, s.parts, s.pose.p, s.pose.p[2] - (s.command.h - 0.032));
  let v = 0;
  let w = 0;
  if (prev && prev.pose && s.t > prev.t) {
    const dt = s.t - prev.t;
    const yaw = yawOf(s.pose.q);
    v = ((s.pose.p[0] - prev.pose.p[0]) * Math.cos(yaw) + (s.pose.p[1] - prev.pose.p[1]) * Math.sin(yaw)) / dt;
    w = wrap(yaw - yawOf(prev.pose.q)) / dt;
  }
  plots.push('height', s.t, [s.pose.p[2]]);
  plots.push('speed', s.t, [v, s.command.v]);
  plots.push('yaw', s.t, [w, s.command.w]);
  const offsets = [];
  for (let i = 0; i < 4; i++) {
    offsets.push(s.hubs[2 * i + 1].pos - s.hubs[2 * i].pos, s.targets.pos[2 * i + 1] - s.targets.pos[2 * i]);
  }
  plots.push('offset', s.t, offsets);
  setText('hud-v', s.command.v.toFixed(2));
  setText('hud-w', s.command.w.toFixed(2));
  setText('hud-h', s.command.h.toFixed(3));
});

conn.onStream('controller', (c) => {
  const phases = [];
  c.names.forEach((name, i) => {
    if (/phase/.test(name)) phases.push(((c.values[i] % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI));
  });
  plots.push('phase', c.t, phases.slice(0, 4));
});

conn.onStream('event', (e) => {
  if (e.kind === 'control') takeControlIfFree(e);
  if (e.kind === 'fault') showError({ code: 'fault', message: `${e.source}: ${e.message}` });
  // Whoever changed it (this page too: the event may come before or after the reply), the
  // list is fetched once for the change.
  if (e.kind === 'controller') refreshControllers().catch(showError);
});

// Control events say what happened in `code` ("control_released", "control_taken"); the
// message is for people and its words may change.
function takeControlIfFree(event) {
  if (event.code === 'control_released' && page.holder !== 'this page') takeControl();
}

// Control is released when its holder sends nothing for the lease (docs/api.md, 5 s by
// default): while the page holds it, it says something every second.
setInterval(() => {
  if (page.holder === 'this page' && conn.socket?.readyState === WebSocket.OPEN) {
    conn.request('get', { what: 'status' }).catch(() => {});
  }
}, 1000);

// Teleoperation.
teleop.attachKeys(window);
teleop.attachJoystick($('joystick'), $('knob'));
teleop.addEventListener('drive', (e) => conn.send('drive', e.detail));
teleop.addEventListener('estop', () => {
  conn.send('drive', { v: 0, w: 0, h: teleop.height, mode: teleop.mode });
  conn.request('sim', { action: 'pause' }).catch(showError);
  showError({ code: 'estop', message: 'emergency stop: robot stopped and simulation paused' });
});
$('estop').addEventListener('click', () => teleop.emergencyStop());
$('height').addEventListener('input', (e) => {
  const h = Number(e.target.value);
  $('height-out').textContent = h.toFixed(3);
  teleop.setHeight(h);
});
for (const radio of document.querySelectorAll('input[name=mode]')) {
  radio.addEventListener('change', (e) => teleop.setMode(e.target.value));
}
$('take-control').addEventListener('click', takeControl);
$('follow').addEventListener('change', (e) => { view.follow = e.target.checked; });

// Controller panel.
$('controller-select').addEventListener('change', (e) => buildControllerForm(e.target.value));
// One `controller` request per change: params alone to tune the running controller (the
// server keeps its oscillators going), name and params to switch. Its reply is the new list.
$('controller-apply').addEventListener('click', async () => {
  const name = $('controller-select').value;
  const params = {};
  for (const input of $('controller-form').querySelectorAll('input')) params[input.name] = Number(input.value);
  try {
    const change = name === page.controllers?.current ? { params } : { name, params };
    showControllers(await conn.request('controller', change));
  } catch (error) {
    showError(error);
  }
});

// Simulation panel.
const sim = (fields) => conn.request('sim', fields).catch(showError);
$('sim-pause').addEventListener('click', () => sim({ action: 'pause' }));
$('sim-resume').addEventListener('click', () => sim({ action: 'resume' }));
$('sim-step').addEventListener('click', () => sim({ action: 'step', steps: 1 }));
$('sim-reset').addEventListener('click', () => { view.resetPath(); sim({ action: 'reset' }); });
$('sim-rate').addEventListener('change', (e) => sim({ action: 'rate', rate: Number(e.target.value) }));
$('scene-load').addEventListener('click', () => {
  view.resetPath();
  conn.request('scene', { name: $('scene-select').value }).catch(showError);
});
$('spawn').addEventListener('click', () => {
  const s = page.lastState;
  if (!s || !s.pose) return;
  const yaw = yawOf(s.pose.q);
  const ahead = 0.6;
  const p = [s.pose.p[0] + ahead * Math.cos(yaw), s.pose.p[1] + ahead * Math.sin(yaw), 0];
  const kind = $('spawn-kind').value;
  const obstacle = { kind, p, yaw };
  if (kind === 'step') obstacle.size = [0.3, 0.8, 0.05];
  if (kind === 'pipe') Object.assign(obstacle, { radius: 0.05, length: 1.0 });
  if (kind === 'rock') Object.assign(obstacle, { size: [0.12, 0.12, 0.06], seed: Math.floor(Math.random() * 1e9) });
  conn.request('spawn', obstacle).catch(showError);
});
let recordingFile = null;
$('record-start').addEventListener('click', async () => {
  recordingFile = `page-${new Date().toISOString().replace(/[:.]/g, '-')}.csv`;
  try {
    await conn.request('record', { action: 'start', file: recordingFile });
    $('record-link').hidden = true;
  } catch (error) {
    showError(error);
  }
});
$('record-stop').addEventListener('click', async () => {
  try {
    const result = await conn.request('record', { action: 'stop' });
    const file = result.file ?? recordingFile;
    // The server gives the download's URL (docs/api.md, record); /data/ is its default.
    $('record-link').href = withToken(result.url ?? `/data/${encodeURIComponent(file)}`);
    $('record-link').download = file;
    $('record-link').textContent = `download ${file} (${result.rows} rows)`;
    $('record-link').title = `recording of ${result.rows} control ticks, CSV`;
    $('record-link').hidden = false;
  } catch (error) {
    showError(error);
  }
});

// Plot controls.
$('plots-pause').addEventListener('click', (e) => {
  plots.paused = !plots.paused;
  e.target.textContent = plots.paused ? 'resume' : 'pause';
});
$('plots-window').addEventListener('change', (e) => { plots.windowS = Number(e.target.value); plots.drawFrozen(); });
$('plots-scroll').addEventListener('input', (e) => { plots.scrollS = Number(e.target.value); plots.drawFrozen(); });

// Rendering: the 3D view every frame; the plots at plot_hz (default 15) each, and at most one
// plot per frame, so that a slow frame rate does not add five plot redraws to each frame.
const plotPeriodMs = 1000 / Number(query.get('plot_hz') ?? 15);
function frame(now) {
  view.render(now);
  plots.drawDue(now, plotPeriodMs);
  requestAnimationFrame(frame);
}
const resize = () => { view.resize(); plots.resize(); };
window.addEventListener('resize', resize);
resize();
requestAnimationFrame(frame);
conn.open();
