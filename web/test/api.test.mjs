// The wheg.v1 API (docs/api.md) end to end against a real `wheg serve --port 0`, with the
// `ws` package: every op, every class of bad input, control hand-over and the deadman.
// WHEG_BIN names the server binary (default: the release build).

import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import WebSocket from 'ws';
import { Client as BaseClient, httpRequest, repoRoot, startServer, stopServer, tokenOf, until, whegBin } from '../support/wheg.mjs';

// Every client a test opens is closed after it, passed or failed, so that a failing test
// does not leave control held for the next ones.
const opened = new Set();
const Client = {
  async connect(...args) {
    const c = await BaseClient.connect(...args);
    opened.add(c);
    return c;
  },
};

afterEach(async () => {
  await Promise.all([...opened].map((c) => c.terminate()));
  opened.clear();
});

let server;
let port;
let dataDir;

before(async () => {
  dataDir = mkdtempSync(path.join(os.tmpdir(), 'wheg-api-'));
  ({ child: server, port } = await startServer({ data: dataDir }));
});

after(async () => {
  if (server) await stopServer(server);
  rmSync(dataDir, { recursive: true, force: true });
});

// A client that holds control; the test closes it (which gives control back).
async function controller(name = 'api-test') {
  const c = await Client.connect(port);
  const hello = await c.request('hello', { control: true, name });
  assert.equal(hello.ok, true, JSON.stringify(hello));
  assert.equal(hello.result.control, true);
  return c;
}

function assertError(reply, code, field, { id, re } = {}) {
  assert.ok(reply, 'a reply');
  assert.equal(reply.op, 'reply');
  assert.equal(reply.ok, false, JSON.stringify(reply));
  assert.equal(reply.error.code, code, JSON.stringify(reply));
  assert.equal(reply.error.field, field, JSON.stringify(reply));
  assert.equal(typeof reply.error.message, 'string');
  assert.ok(reply.error.message.length > 0);
  if (id !== undefined) assert.equal(reply.id, id);
  if (re !== undefined) assert.equal(reply.re, re);
}

async function status(c) {
  const reply = await c.request('get', { what: 'status' });
  assert.equal(reply.ok, true, JSON.stringify(reply));
  return reply.result;
}

test('hello introduces the server and its limits', async () => {
  const c = await Client.connect(port);
  const reply = await c.request('hello', { protocol: 1, name: 'watcher' });
  assert.equal(reply.ok, true);
  assert.equal(reply.re, 'hello');
  const r = reply.result;
  assert.equal(r.protocol, 1);
  assert.equal(r.server, 'wheg');
  assert.equal(r.control, false);
  assert.equal(r.token_required, true); // wheg serve makes one at start
  assert.deepEqual(r.ops, ['hello', 'subscribe', 'unsubscribe', 'drive', 'sim', 'controller', 'scene', 'spawn', 'remove', 'get', 'record']);
  assert.deepEqual(r.streams, ['state', 'controller', 'contacts', 'events']);
  assert.equal(r.limits.max_message_bytes, 1048576);
  assert.deepEqual(r.limits.rate_hz, [0.1, 100]);
  assert.equal(r.limits.lease_s, 5);
  assert.ok(r.drive.v_max > 0 && r.drive.w_max > 0 && r.drive.h_min < r.drive.h_max);
  assert.equal(r.period_s, 0.02);
  assertError(await c.request('hello', { protocol: 2 }), 'unsupported_protocol', 'protocol', { re: 'hello' });
  assertError(await c.request('hello', { name: 'x'.repeat(65) }), 'out_of_range', 'name');
  assertError(await c.request('hello', { control: 'yes' }), 'bad_type', 'control');
  await c.close();
});

test('the handshake needs /ws and the wheg.v1 subprotocol', async () => {
  await assert.rejects(Client.connect(port, { protocol: null }), /400/);
  await assert.rejects(Client.connect(port, { target: '/nope' }), /404/);
});

test('a page of another origin, or reached by another name, gets no websocket', async () => {
  const open = (headers, origin) => new Promise((resolve) => {
    const auth = { Authorization: `Bearer ${tokenOf(port)}` };
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`, 'wheg.v1', { headers: { ...auth, ...headers }, origin });
    ws.once('open', () => { ws.terminate(); resolve(101); });
    ws.once('unexpected-response', (req, res) => { res.resume(); resolve(res.statusCode); });
    ws.once('error', () => resolve(0));
  });
  assert.equal(await open({}, 'http://evil.example'), 403);
  assert.equal(await open({}, 'null'), 403);
  assert.equal(await open({ Host: `rebound.example:${port}` }, undefined), 403);
  assert.equal(await open({}, `http://127.0.0.1:${port}`), 101);
  assert.equal(await open({ Host: `localhost:${port}` }, `http://localhost:${port}`), 101);
  const page = await httpRequest(port, '/', 'GET', { Host: 'rebound.example' });
  assert.equal(page.status, 403);
  assert.match(page.body, /not served/);
});

test('subscribe and unsubscribe every stream', async () => {
  const c = await Client.connect(port);
  for (const [stream, op] of [['state', 'state'], ['controller', 'controller'], ['contacts', 'contacts']]) {
    const sub = await c.request('subscribe', { streams: [stream], rate_hz: 25 });
    assert.equal(sub.ok, true, JSON.stringify(sub));
    assert.deepEqual(sub.result.subscribed, { [stream]: 25 });
    const frame = await c.waitFor((m) => m.op === op, 3000, `a ${op} frame`);
    assert.ok(Number.isInteger(frame.seq) && frame.seq > 0, JSON.stringify(frame).slice(0, 200));
    assert.equal(typeof frame.t, 'number');
    if (op === 'state') {
      assert.equal(frame.hubs.length, 8);
      assert.equal(frame.targets.pos.length, 8);
      assert.equal(frame.pose.q.length, 4);
      assert.ok(frame.parts.length > 0);
      assert.equal(typeof frame.deadman, 'boolean');
    }
    if (op === 'controller') {
      assert.equal(frame.names.length, frame.values.length);
      assert.ok(frame.names.length > 0);
    }
    if (op === 'contacts') assert.ok(Array.isArray(frame.contacts));
    const unsub = await c.request('unsubscribe', { streams: [stream] });
    assert.deepEqual(unsub.result.subscribed, {});
    // Frames queued before the reply came before it: from here on none may arrive.
    c.clear();
    const before = c.counts[op];
    await new Promise((r) => setTimeout(r, 300));
    assert.equal(c.counts[op], before, `${op} frames after unsubscribe`);
  }

  // Events are sent as they happen: a control change is one.
  const events = await c.request('subscribe', { streams: ['events'] });
  assert.deepEqual(events.result.subscribed, { events: 30 });
  const other = await controller('event-maker');
  const event = await c.waitFor((m) => m.op === 'event' && m.kind === 'control', 3000, 'a control event');
  assert.match(event.message, /took control/);
  assert.ok(Number.isInteger(event.seq));
  await other.close();
  await c.waitFor((m) => m.op === 'event' && m.kind === 'control' && /released|left/.test(m.message), 3000, 'the release event');

  // The rate follows the subscription; no tick is sent twice.
  await c.request('subscribe', { streams: ['state'], rate_hz: 10 });
  await c.waitFor((m) => m.op === 'state', 3000, 'a state frame');
  const start = c.counts.state;
  await new Promise((r) => setTimeout(r, 2000));
  const per2s = c.counts.state - start;
  assert.ok(per2s >= 14 && per2s <= 24, `10 Hz gave ${per2s} frames in 2 s`);
  await c.request('subscribe', { streams: ['state', 'contacts'], rate_hz: 100 });
  c.clear();
  await until(() => c.inbox.filter((m) => m.op === 'state').length >= 20, 3000, '20 state frames');
  const seqs = c.inbox.filter((m) => m.op === 'state').map((m) => m.seq);
  for (let i = 1; i < seqs.length; i++) assert.ok(seqs[i] > seqs[i - 1], `seq ${seqs[i]} after ${seqs[i - 1]}`);

  assertError(await c.request('subscribe', { streams: ['state', 'video'] }), 'bad_value', 'streams[1]');
  assertError(await c.request('subscribe', { streams: ['state'], rate_hz: 1000 }), 'out_of_range', 'rate_hz');
  assertError(await c.request('subscribe', { streams: [] }), 'out_of_range', 'streams');
  assertError(await c.request('subscribe', { streams: 'state' }), 'bad_type', 'streams');
  const all = await c.request('unsubscribe');
  assert.deepEqual(all.result.subscribed, {});
  await c.close();
});

test('drive moves the robot, and needs control', async () => {
  const watcher = await Client.connect(port);
  assertError(await watcher.request('drive', { v: 0.2, w: 0 }), 'not_in_control', 'op', { re: 'drive' });
  await watcher.close();

  const c = await controller();
  await c.request('subscribe', { streams: ['state'], rate_hz: 50 });
  const first = await c.waitFor((m) => m.op === 'state', 3000, 'a state frame');
  const reply = await c.request('drive', { v: 0.3, w: 0, h: 0.1, mode: 'legged', deadman_s: 1 });
  assert.equal(reply.ok, true, JSON.stringify(reply));
  assert.deepEqual(reply.result, { command: { v: 0.3, w: 0, h: 0.1, mode: 'legged' }, deadman_s: 1 });
  // h and mode carry over when left out.
  const keep = await c.request('drive', { v: 0.3, w: 0.5 });
  assert.deepEqual(keep.result.command, { v: 0.3, w: 0.5, h: 0.1, mode: 'legged' });
  await until(() => c.latest.state.command.v === 0.3 && c.latest.state.command.w === 0.5, 2000, 'the command applied');
  const timer = setInterval(() => c.request('drive', { v: 0.3, w: 0 }).catch(() => {}), 100);
  try {
    await until(() => {
      const p = c.latest.state.pose.p;
      return Math.hypot(p[0] - first.pose.p[0], p[1] - first.pose.p[1]) > 0.05;
    }, 10000, 'the robot to move 5 cm');
  } finally {
    clearInterval(timer);
  }
  assert.equal((await c.request('drive', { v: 0, w: 0 })).ok, true);
  await until(() => c.latest.state.command.v === 0, 2000, 'the stop applied');
  await c.close();
});

test('sim pause, step, rate, resume and reset', async () => {
  const c = await controller();
  const paused = await c.request('sim', { action: 'pause' });
  assert.equal(paused.ok, true, JSON.stringify(paused));
  assert.equal(paused.result.paused, true);
  // A tick under way when the pause came may still finish; then nothing moves.
  const sa = await status(c);
  await new Promise((r) => setTimeout(r, 150));
  const s0 = await status(c);
  await new Promise((r) => setTimeout(r, 250));
  assert.ok(s0.seq - sa.seq <= 1, `ticks after the pause reply: ${sa.seq} -> ${s0.seq}`);
  assert.equal((await status(c)).seq, s0.seq, 'no ticks while paused');

  const stepped = await c.request('sim', { action: 'step', steps: 10 });
  assert.equal(stepped.ok, true, JSON.stringify(stepped));
  const s1 = await until(async () => { const s = await status(c); return s.seq === s0.seq + 10 && s; }, 3000, '10 ticks');
  assert.equal(s1.paused, true);
  assert.ok(Math.abs(s1.t - s0.t - 0.2) < 1e-6, `t ${s0.t} -> ${s1.t}`);

  const rated = await c.request('sim', { action: 'rate', rate: 2 });
  assert.equal(rated.result.rate, 2);
  const resumed = await c.request('sim', { action: 'resume' });
  assert.equal(resumed.result.paused, false);
  await until(async () => (await status(c)).seq > s1.seq + 20, 3000, 'ticks after resume');
  assert.equal((await c.request('sim', { action: 'rate', rate: 1 })).result.rate, 1);

  const before = await status(c);
  const reset = await c.request('sim', { action: 'reset', seed: 7 });
  assert.equal(reset.ok, true, JSON.stringify(reset));
  const after = await status(c);
  assert.ok(after.t < before.t, `reset: t ${before.t} -> ${after.t}`);

  assertError(await c.request('sim', { action: 'step', steps: 0 }), 'out_of_range', 'steps');
  assertError(await c.request('sim', { action: 'step', steps: 100001 }), 'out_of_range', 'steps');
  assertError(await c.request('sim', { action: 'rate', rate: 101 }), 'out_of_range', 'rate');
  assertError(await c.request('sim', { action: 'rate' }), 'missing_field', 'rate');
  assertError(await c.request('sim', { action: 'fly' }), 'bad_value', 'action');
  assertError(await c.request('sim', { action: 'reset', seed: -1 }), 'out_of_range', 'seed');
  assert.equal((await status(c)).paused, false);
  await c.close();
});

test('controller switch and parameters', async () => {
  const c = await controller();
  const list = (await c.request('get', { what: 'controllers' })).result;
  assert.equal(list.current, 'kuramoto');
  const hopf = list.available.find((x) => x.name === 'hopf');
  assert.ok(hopf, 'hopf is available');
  const mu = hopf.params.find((p) => p.name === 'mu');
  assert.ok(mu && mu.min < 1.5 && mu.max > 1.5);
  const switched = await c.request('controller', { name: 'hopf', params: { mu: 1.5 } });
  assert.equal(switched.ok, true, JSON.stringify(switched));
  assert.equal(switched.result.current, 'hopf');
  assert.equal(switched.result.values.mu, 1.5);
  const tuned = await c.request('controller', { params: { mu: 1.25 } });
  assert.equal(tuned.result.values.mu, 1.25);
  assert.equal((await c.request('get', { what: 'controllers' })).result.values.mu, 1.25);

  assertError(await c.request('controller', { params: { mu: mu.max * 10 } }), 'out_of_range', 'params.mu');
  assertError(await c.request('controller', { params: { mu: 'big' } }), 'bad_type', 'params.mu');
  assertError(await c.request('controller', { params: { no_such: 1 } }), 'unknown_name', 'params.no_such');
  assertError(await c.request('controller', { name: 'no-such-controller' }), 'unknown_name', 'name');
  assertError(await c.request('controller', {}), 'missing_field', 'name');
  assert.equal((await c.request('controller', { name: 'kuramoto' })).result.current, 'kuramoto');
  await c.close();
});

test('scene by name and inline, spawn and remove', async () => {
  const c = await controller();
  await c.request('subscribe', { streams: ['state'], rate_hz: 20 });
  const rev0 = (await c.waitFor((m) => m.op === 'state', 3000, 'a state frame')).scene_rev;
  const scenes = (await c.request('get', { what: 'scenes' })).result.scenes;
  assert.ok(scenes.includes('flat') && scenes.includes('uniform-2'), scenes.join(','));

  const loaded = await c.request('scene', { name: 'uniform-2' }, 20000);
  assert.equal(loaded.ok, true, JSON.stringify(loaded));
  assert.equal(loaded.result.scene, 'uniform-2');
  await until(() => c.latest.state.scene_rev > rev0, 3000, 'scene_rev to change');
  const terrain = (await c.request('get', { what: 'scene' })).result.terrain;
  assert.equal(terrain.kind, 'heightfield');

  const inline = await c.request('scene', { scene: { name: 'api-inline', terrain: { type: 'flat' } } }, 20000);
  assert.equal(inline.ok, true, JSON.stringify(inline));
  const rev1 = await until(() => c.latest.state.scene_rev, 3000, 'a state frame');
  assert.notEqual((await c.request('get', { what: 'scene' })).result.terrain.kind, 'heightfield');

  const spawned = await c.request('spawn', { kind: 'pipe', p: [1, 0, 0.05], radius: 0.05, length: 1 });
  assert.equal(spawned.ok, true, JSON.stringify(spawned));
  const id = spawned.result.obstacle;
  assert.equal(typeof id, 'string');
  const box = await c.request('spawn', { kind: 'box', p: [2, 0.5, 0], yaw: 0.3, size: [0.2, 0.2, 0.1] });
  assert.equal(box.ok, true, JSON.stringify(box));
  await until(() => c.latest.state.scene_rev > rev1, 3000, 'scene_rev after spawn');
  const withObstacles = (await c.request('get', { what: 'scene' })).result.obstacles.map((o) => o.id);
  assert.ok(withObstacles.includes(id) && withObstacles.includes(box.result.obstacle), withObstacles.join(','));
  const removed = await c.request('remove', { obstacle: id });
  assert.deepEqual(removed.result, { obstacle: id });
  const left = (await c.request('get', { what: 'scene' })).result.obstacles.map((o) => o.id);
  assert.ok(!left.includes(id) && left.includes(box.result.obstacle));
  assertError(await c.request('remove', { obstacle: id }), 'rejected', 'obstacle');

  assertError(await c.request('spawn', { kind: 'box', p: [1, 0, 0] }), 'missing_field', 'size');
  assertError(await c.request('spawn', { kind: 'box', p: [1, 0], size: [1, 1, 1] }), 'bad_type', 'p');
  assertError(await c.request('spawn', { kind: 'box', p: [1, 0, 0], size: [1, 1, 100] }), 'out_of_range', 'size[2]');
  assertError(await c.request('spawn', { kind: 'tree', p: [1, 0, 0] }), 'bad_value', 'kind');
  assertError(await c.request('scene', { name: 'flat', scene: { terrain: { type: 'flat' } } }), 'bad_request', 'name');
  assertError(await c.request('scene', {}), 'missing_field', 'name');
  const missing = await c.request('scene', { name: 'no-such-scene' }, 20000);
  assert.equal(missing.ok, false);
  assert.equal(missing.error.code, 'rejected', JSON.stringify(missing));

  assert.equal((await c.request('scene', { name: 'flat' }, 20000)).result.scene, 'flat');
  await c.close();
});

test('scenes over the API: names of the scenes folder only, inline meshes by name, and caps', async () => {
  const c = await controller();
  const refusedNames = ['/etc/passwd', '../../../etc/passwd', 'flat.json', path.join(repoRoot, 'assets', 'scenes', 'flat.json'), 'x'.repeat(65)];
  for (const name of refusedNames) {
    const r = await c.request('scene', { name }, 20000);
    assertError(r, 'bad_value', 'name');
    assert.match(r.error.message, /scene name/);
  }
  assertError(await c.request('scene', { name: 'no-such-scene' }, 20000), 'rejected', 'name');

  const meshScene = (file) => ({ name: 'api-mesh', terrain: { type: 'flat' }, obstacles: [{ type: 'mesh', file, position_m: [1, 0] }] });
  for (const file of ['/etc/passwd', '../meshes/ramp.obj', path.join(repoRoot, 'assets', 'meshes', 'ramp.obj'), 'x/ramp.obj', '..']) {
    const r = await c.request('scene', { scene: meshScene(file) }, 20000);
    assertError(r, 'rejected', 'scene.obstacles[0].file');
    assert.match(r.error.message, /meshes folder by name/);
  }
  const absentMesh = await c.request('scene', { scene: meshScene('passwd') }, 20000);
  assertError(absentMesh, 'rejected', 'scene.obstacles[0].file');
  assert.doesNotMatch(absentMesh.error.message, /\//, 'no path in the answer');
  const ramp = await c.request('scene', { scene: meshScene('ramp.obj') }, 20000);
  assert.equal(ramp.ok, true, JSON.stringify(ramp));

  const rocks = (count) => ({ type: 'rocks', count, area_min_m: [0.5, -0.5], area_max_m: [3, 0.5] });
  const tooManyRocks = await c.request('scene', { scene: { name: 'r', obstacles: [rocks(300), rocks(201)] } }, 20000);
  assertError(tooManyRocks, 'rejected', 'scene.obstacles');
  assert.match(tooManyRocks.error.message, /501 rocks.*at most 500/);
  const box = (i) => ({ type: 'box', position_m: [1 + 0.1 * (i % 20), -1 + 0.1 * Math.floor(i / 20)], size_m: [0.05, 0.05, 0.02] });
  const boxes = (n) => ({ name: 'boxes', obstacles: Array.from({ length: n }, (_, i) => box(i)) });
  const tooManyBoxes = await c.request('scene', { scene: boxes(257) }, 20000);
  assertError(tooManyBoxes, 'rejected', 'scene.obstacles');
  assert.match(tooManyBoxes.error.message, /0 to 256/);
  assert.equal((await c.request('scene', { scene: boxes(255) }, 20000)).ok, true);
  const last = await c.request('spawn', { kind: 'box', p: [4, 0, 0], size: [0.1, 0.1, 0.1] }, 20000);
  assert.equal(last.ok, true, JSON.stringify(last));
  const over = await c.request('spawn', { kind: 'box', p: [4, 1, 0], size: [0.1, 0.1, 0.1] }, 20000);
  assertError(over, 'rejected', 'kind');
  assert.match(over.error.message, /256/);
  assert.equal((await c.request('scene', { name: 'flat' }, 20000)).ok, true);
  await c.close();
});

test('a scene file over 1 MiB or a mesh over the triangle cap is refused on the command line too', () => {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'wheg-caps-'));
  try {
    const faces = Array.from({ length: 100001 }, () => 'f 1 2 3').join('\n');
    writeFileSync(path.join(dir, 'big.obj'), `v 0 0 0\nv 1 0 0\nv 0 1 0\n${faces}\n`);
    writeFileSync(path.join(dir, 'mesh.json'), JSON.stringify({ name: 'm', obstacles: [{ type: 'mesh', file: 'big.obj' }] }));
    const mesh = spawnSync(whegBin, ['sim', '--scene', path.join(dir, 'mesh.json'), '--duration', '0.1'], { encoding: 'utf8' });
    assert.notEqual(mesh.status, 0);
    assert.match(mesh.stderr, /obstacles\[0\]\.file: the scene's meshes have 100001 triangles; at most 100000/);
    writeFileSync(path.join(dir, 'huge.json'), JSON.stringify({ name: 'h', summary: 'x'.repeat(1 << 20) }));
    const huge = spawnSync(whegBin, ['sim', '--scene', path.join(dir, 'huge.json'), '--duration', '0.1'], { encoding: 'utf8' });
    assert.notEqual(huge.status, 0);
    assert.match(huge.stderr, /huge\.json: the scene file has \d+ bytes; at most 1048576/);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('get status, scene, robot, controllers and scenes', async () => {
  const c = await Client.connect(port);
  const s = await status(c);
  for (const key of ['t', 'seq', 'period_s', 'paused', 'rate', 'rtf', 'tick_periods', 'tick_period_error_p99_s',
    'tick_period_error_max_s', 'robot', 'scene', 'controller', 'recording', 'record_file', 'faulted', 'fault']) {
    assert.ok(key in s, `status has ${key}`);
  }
  assert.equal(s.robot, 'wheg5-paper');
  // The loop's timing is measured while it runs in real time: periods counted, errors sane.
  const timed = await until(async () => { const t = await status(c); return t.tick_periods >= 10 && t; }, 5000, 'timed ticks');
  assert.ok(timed.tick_period_error_p99_s >= 0 && timed.tick_period_error_p99_s <= timed.tick_period_error_max_s, JSON.stringify(timed));
  const scene = (await c.request('get', { what: 'scene' })).result;
  await c.request('subscribe', { streams: ['state'] });
  const state = await c.waitFor((m) => m.op === 'state', 3000, 'a state frame');
  assert.equal(scene.parts.length, state.parts.length, 'one pose per part');
  assert.ok(scene.parts.every((p) => typeof p.name === 'string'));
  const robot = (await c.request('get', { what: 'robot' })).result;
  assert.equal(robot.name, 'wheg5-paper');
  assert.equal(robot.wheels.length, 4);
  const controllers = (await c.request('get', { what: 'controllers' })).result;
  assert.ok(controllers.available.some((x) => x.name === controllers.current));
  for (const p of controllers.available.flatMap((x) => x.params)) {
    for (const key of ['name', 'unit', 'description', 'default', 'min', 'max']) assert.ok(key in p, `param has ${key}`);
  }
  assert.ok((await c.request('get', { what: 'scenes' })).result.scenes.length >= 2);
  assertError(await c.request('get', { what: 'weather' }), 'bad_value', 'what');
  assertError(await c.request('get', {}), 'missing_field', 'what');
  await c.close();
});

test('record start and stop, and the download of the CSV', async () => {
  const c = await controller();
  await c.request('subscribe', { streams: ['state'], rate_hz: 50 });
  const start = await c.request('record', { action: 'start', file: 'api-test.csv' });
  assert.equal(start.ok, true, JSON.stringify(start));
  assert.deepEqual(start.result, { recording: true, file: 'api-test.csv', rows: 0, url: '/data/api-test.csv' });
  assert.equal((await status(c)).recording, true);
  assertError(await c.request('record', { action: 'start', file: 'other.csv' }), 'rejected', 'action');
  const s0 = (await c.waitFor((m) => m.op === 'state', 3000, 'a state frame')).seq;
  await until(() => c.latest.state.seq >= s0 + 25, 5000, '25 ticks');
  const stop = await c.request('record', { action: 'stop' });
  assert.equal(stop.ok, true, JSON.stringify(stop));
  assert.equal(stop.result.recording, false);
  assert.equal(stop.result.url, '/data/api-test.csv');
  assert.ok(stop.result.rows >= 25, `rows ${stop.result.rows}`);
  assertError(await c.request('record', { action: 'stop' }), 'rejected', 'action');
  assertError(await c.request('record', { action: 'start', file: '../escape.csv' }), 'bad_value', 'file');
  assertError(await c.request('record', { action: 'start', file: 'x.txt' }), 'bad_value', 'file');
  assertError(await c.request('record', { action: 'rewind' }), 'bad_value', 'action');

  const res = await httpRequest(port, stop.result.url);
  assert.equal(res.status, 200, res.body);
  assert.equal(res.headers['content-type'], 'text/csv; charset=utf-8');
  assert.equal(res.headers['content-disposition'], 'attachment; filename="api-test.csv"');
  assert.equal(res.body, readFileSync(path.join(dataDir, 'api-test.csv'), 'utf8'));
  const lines = res.body.trimEnd().split('\n');
  const header = lines[0].split(',');
  assert.equal(header[0], 't_s');
  assert.ok(header.includes('x_m') && header.includes('cmd_v_m_s'), lines[0]);
  assert.equal(lines.length - 1, stop.result.rows);
  for (const line of lines.slice(1)) assert.equal(line.split(',').length, header.length);
  const times = lines.slice(1).map((l) => Number(l.split(',')[0]));
  for (let i = 1; i < times.length; i++) assert.ok(times[i] > times[i - 1]);

  const listing = await httpRequest(port, '/data/');
  assert.equal(listing.headers['content-type'], 'application/json');
  const entry = JSON.parse(listing.body).files.find((f) => f.name === 'api-test.csv');
  assert.deepEqual(entry, { name: 'api-test.csv', bytes: Buffer.byteLength(res.body), url: '/data/api-test.csv' });
  const missing = await httpRequest(port, '/data/never-recorded.csv');
  assert.equal(missing.status, 404);
  assert.match(missing.body, /no recording named 'never-recorded\.csv'/);
  for (const target of ['/data/../index.html', '/data/%2e%2e/index.html', '/data/..%2f..%2fetc%2fpasswd']) {
    assert.equal((await httpRequest(port, target)).status, 403, target);
  }
  await c.close();
});

test('bad input gets an error reply naming the field, and the connection keeps working', async () => {
  const c = await controller();
  await c.request('subscribe', { streams: ['state'], rate_hz: 20 });
  const noId = (m) => m.op === 'reply' && m.id === undefined;
  const cases = [
    // [text, code, field, id (undefined: the reply has none)]
    ['{"op":', 'bad_json', ''],
    ['not json', 'bad_json', ''],
    ['{"op":"drive","id":1,"v":NaN,"w":0}', 'bad_json', ''],
    ['{"op":"drive","id":1,"v":Infinity,"w":0}', 'bad_json', ''],
    ['{"op":"drive","id":1,"v":-Infinity,"w":0}', 'bad_json', ''],
    ['{"op":"drive","id":"big","v":1e400,"w":0}', 'out_of_range', ''],
    ['[1,2,3]', 'bad_request', ''],
    [`${'['.repeat(40)}${']'.repeat(40)}`, 'bad_json', ''],
    ['{"op":"teleport","id":"u"}', 'unknown_op', 'op', 'u'],
    ['{"id":"m"}', 'missing_field', 'op', 'm'],
    ['{"op":7,"id":"t"}', 'bad_type', 'op', 't'],
    ['{"op":"get","id":{"a":1},"what":"status"}', 'bad_type', 'id'],
    ['{"op":"drive","id":"a","v":"fast","w":0}', 'bad_type', 'v', 'a'],
    ['{"op":"drive","id":"b","v":null,"w":0}', 'bad_type', 'v', 'b'],
    ['{"op":"drive","id":"c","v":0.1}', 'missing_field', 'w', 'c'],
    ['{"op":"drive","id":"d","v":5,"w":0}', 'out_of_range', 'v', 'd'],
    ['{"op":"drive","id":"e","v":-5,"w":0}', 'out_of_range', 'v', 'e'],
    ['{"op":"drive","id":"f","v":0,"w":10}', 'out_of_range', 'w', 'f'],
    ['{"op":"drive","id":"g","v":0,"w":0,"h":0.5}', 'out_of_range', 'h', 'g'],
    ['{"op":"drive","id":"h","v":0,"w":0,"h":0.001}', 'out_of_range', 'h', 'h'],
    ['{"op":"drive","id":"i","v":0,"w":0,"deadman_s":10}', 'out_of_range', 'deadman_s', 'i'],
    ['{"op":"drive","id":"j","v":0,"w":0,"mode":"flying"}', 'bad_value', 'mode', 'j'],
    ['{"op":"drive","id":"k","v":0,"w":0,"speed":1}', 'bad_request', 'speed', 'k'],
    ['{"op":"get","id":"l","what":"status","wat":1}', 'bad_request', 'wat', 'l'],
  ];
  for (const [text, code, field, id] of cases) {
    const reply = id === undefined
      ? await c.sendRaw(text).then(() => c.waitFor(noId, 3000, `the reply to ${text.slice(0, 60)}`))
      : await c.sendRaw(text, id);
    assertError(reply, code, field);
    if (id === undefined) assert.equal(reply.re, undefined);
    else assert.equal(reply.id, id);
    assert.equal((await status(c)).faulted, false, `still answering after ${text.slice(0, 60)}`);
  }
  // Over 1 MiB: read, thrown away, answered; the connection stays.
  const big = JSON.stringify({ op: 'get', id: 'huge', what: 'status', pad: 'x'.repeat(1100 * 1024) });
  await c.sendRaw(big);
  assertError(await c.waitFor(noId, 5000, 'the too_large reply'), 'too_large', 'message');
  // A binary frame.
  await c.sendRaw(Buffer.from('{"op":"get","what":"status"}'), undefined, 5000, { binary: true });
  assertError(await c.waitFor(noId, 3000, 'the binary_frame reply'), 'binary_frame', '');

  // Nothing of it moved the robot or stopped the loop or the telemetry.
  const seq = c.latest.state.seq;
  await until(() => c.latest.state.seq > seq + 5, 3000, 'telemetry to go on');
  assert.equal(c.latest.state.command.v, 0);
  assert.equal(c.ws.readyState, 1, 'still open');
  assert.equal((await c.request('drive', { v: 0, w: 0 })).ok, true);
  await c.close();
});

test('control hand-over between two clients', async () => {
  const a = await Client.connect(port);
  const b = await Client.connect(port);
  const ha = await a.request('hello', { control: true, name: 'alice' });
  assert.equal(ha.result.control, true);
  const aId = ha.result.client;
  await b.request('subscribe', { streams: ['state', 'events'], rate_hz: 50 });
  const hb = await b.request('hello', { control: true, name: 'bob' });
  assertError(hb, 'control_held', 'control');
  assert.match(hb.error.message, /alice|client/);
  assertError(await b.request('drive', { v: 0.1, w: 0 }), 'not_in_control', 'op');
  assertError(await b.request('sim', { action: 'pause' }), 'not_in_control', 'op');
  assertError(await b.request('record', { action: 'start' }), 'not_in_control', 'op');
  assert.equal((await b.request('hello', {})).result.holder, aId);

  // Alice gives control back: Bob sees the event and takes it.
  b.clear();
  const released = await a.request('hello', { control: false });
  assert.equal(released.result.control, false);
  await b.waitFor((m) => m.op === 'event' && m.kind === 'control' && /released/.test(m.message), 3000, 'the release event');
  const hb2 = await b.request('hello', { control: true, name: 'bob' });
  assert.equal(hb2.result.control, true, JSON.stringify(hb2));
  assertError(await a.request('drive', { v: 0.1, w: 0 }), 'not_in_control', 'op');

  // Bob drives with a long deadman and vanishes: the robot is stopped at once.
  assert.equal((await b.request('drive', { v: 0.2, w: 0, deadman_s: 5 })).ok, true);
  await a.request('subscribe', { streams: ['state'], rate_hz: 50 });
  await until(() => a.latest.state?.command.v === 0.2, 3000, 'the command applied');
  const dropped = performance.now();
  await b.terminate();
  await until(() => a.latest.state.command.v === 0, 2000, 'the robot stopped after the holder left');
  assert.ok(performance.now() - dropped < 2000);
  const ha2 = await a.request('hello', { control: true });
  assert.equal(ha2.result.control, true, 'control is free again');
  await a.close();
});

test('the deadman stops the robot when drives stop coming', async () => {
  const c = await controller();
  await c.request('subscribe', { streams: ['state', 'events'], rate_hz: 50 });
  const sent = performance.now();
  assert.equal((await c.request('drive', { v: 0.2, w: 0.1, h: 0.1, deadman_s: 0.3 })).ok, true);
  await until(() => c.latest.state?.command.v === 0.2 && !c.latest.state.deadman, 2000, 'the command applied');
  const fired = await c.waitFor((m) => m.op === 'state' && m.deadman === true, 3000, 'deadman in the state frames');
  const elapsed = fired.receivedAt - sent;
  assert.ok(elapsed >= 250, `deadman after ${elapsed.toFixed(0)} ms (0.3 s asked)`);
  assert.ok(elapsed < 1500, `deadman after ${elapsed.toFixed(0)} ms (0.3 s asked)`);
  assert.equal(fired.command.v, 0);
  assert.equal(fired.command.w, 0);
  assert.equal(fired.command.h, 0.1, 'height kept');
  const event = await c.waitFor((m) => m.op === 'event' && m.kind === 'deadman', 3000, 'the deadman event');
  assert.match(event.message, /deadman|stopped/);
  // The next drive re-arms it.
  assert.equal((await c.request('drive', { v: 0.15, w: 0, deadman_s: 0.5 })).ok, true);
  await c.waitFor((m) => m.op === 'state' && m.deadman === false && m.command.v === 0.15, 2000, 're-armed');
  // A zero command is not a deadman case.
  assert.equal((await c.request('drive', { v: 0, w: 0, deadman_s: 0.1 })).ok, true);
  await c.waitFor((m) => m.op === 'state' && m.command.v === 0, 2000, 'stopped');
  c.clear();
  await new Promise((r) => setTimeout(r, 400));
  assert.ok(!c.inbox.some((m) => m.op === 'event' && m.kind === 'deadman'), 'no deadman event for a stopped robot');
  await c.close();
});
