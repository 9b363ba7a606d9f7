// Finding 8 of issue 16 (docs/security.md): `wheg serve` makes a token at start, or takes one
// from --token-file or WHEG_TOKEN; without it no websocket and no recording; wrong tokens are
// slowed down and the connection closed after three; --no-token is refused where it is
// unsafe. Real `wheg serve` processes, raw HTTP over one kept-alive socket, the `ws` package.

import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { chmodSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { Client, httpRequest, startServer, stopServer, webRoot, whegBin } from '../support/wheg.mjs';

const dir = mkdtempSync(path.join(os.tmpdir(), 'wheg-token-'));
after(() => rmSync(dir, { recursive: true, force: true }));

// `wheg serve` that is expected to refuse its flags: exit code and what it printed.
function refusedServe(args, env = {}) {
  const r = spawnSync(whegBin, ['serve', '--port', '0', '--web', webRoot, ...args],
    { encoding: 'utf8', timeout: 10000, env: { ...process.env, ...env } });
  return { code: r.status, text: r.stdout + r.stderr };
}

// GETs on one kept-alive TCP connection, one after another: [{ status, ms }] for those
// answered, and whether the server closed the connection.
function keepAliveGets(port, targets) {
  return new Promise((resolve) => {
    const socket = net.connect(port, '127.0.0.1');
    const answers = [];
    let buffer = '';
    let sentAt = 0;
    const next = () => {
      if (answers.length === targets.length) { socket.destroy(); resolve({ answers, closed: false }); return; }
      sentAt = performance.now();
      socket.write(`GET ${targets[answers.length]} HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\n\r\n`);
    };
    socket.on('connect', next);
    socket.on('data', (d) => {
      buffer += d;
      const head = buffer.indexOf('\r\n\r\n');
      if (head < 0) return;
      const length = Number(/content-length: (\d+)/i.exec(buffer.slice(0, head))?.[1] ?? 0);
      if (buffer.length < head + 4 + length) return;
      answers.push({ status: Number(buffer.slice(9, 12)), ms: performance.now() - sentAt });
      buffer = buffer.slice(head + 4 + length);
      next();
    });
    socket.on('close', () => resolve({ answers, closed: true }));
    socket.on('error', () => {});
  });
}

test('the printed URL carries a fresh 256-bit URL-safe token; without it no websocket, no /data', async () => {
  const a = await startServer({ data: dir });
  const b = await startServer({ data: dir });
  try {
    assert.match(a.url, /^http:\/\/127\.0\.0\.1:\d+\/\?token=[A-Za-z0-9_-]{43}$/);
    assert.notEqual(a.token, b.token);
    await assert.rejects(Client.connect(a.port, { token: null }), /401/);
    await assert.rejects(Client.connect(a.port, { token: b.token }), /401/);
    for (const target of ['/data/', '/ws']) {
      assert.equal((await httpRequest(a.port, target, 'GET', {}, { token: null })).status, 401, target);
    }
    // The page itself is served without it: it asks for the token.
    assert.equal((await httpRequest(a.port, '/', 'GET', {}, { token: null })).status, 200);
    assert.equal((await httpRequest(a.port, `/data/?token=${a.token}`, 'GET', {}, { token: null })).status, 200);
    const c = await Client.connect(a.port, { target: `/ws?token=${a.token}`, token: null });
    const hello = await c.request('hello', { control: true, name: 'token-test' });
    assert.equal(hello.ok, true, JSON.stringify(hello));
    assert.equal(hello.result.token_required, true);
    await c.close();
  } finally {
    await stopServer(a.child);
    await stopServer(b.child);
  }
});

test('wrong tokens: a doubling delay, logged, and the connection closed after three', async () => {
  const s = await startServer({ data: dir });
  try {
    const wrong = await keepAliveGets(s.port, Array(6).fill('/data/?token=guess'));
    assert.equal(wrong.closed, true);
    assert.deepEqual(wrong.answers.map((a) => a.status), [401, 401, 401]);
    // 250, 500, 1000 ms (a little scheduling slack below).
    wrong.answers.forEach((a, i) => assert.ok(a.ms >= 240 * 2 ** i, `answer ${i} after ${a.ms} ms`));
    assert.match(s.output(), /wrong token from 127\.0\.0\.1:\d+ \(failure 3 on this connection, closing it\)/);
    const right = await keepAliveGets(s.port, Array(3).fill(`/data/?token=${s.token}`));
    assert.deepEqual(right.answers.map((a) => a.status), [200, 200, 200]);
    assert.ok(right.answers.every((a) => a.ms < 200), JSON.stringify(right.answers));
  } finally {
    await stopServer(s.child);
  }
});

test('--token-file (mode 600 only) and WHEG_TOKEN give the token', async () => {
  const file = path.join(dir, 'token');
  writeFileSync(file, '  from-the-file-0123456789\n');
  chmodSync(file, 0o644);
  const open = refusedServe(['--token-file', file]);
  assert.equal(open.code, 2, open.text);
  assert.ok(open.text.includes(file) && open.text.includes('0644'), open.text);
  chmodSync(file, 0o600);
  const fromFile = await startServer({ args: ['--token-file', file], env: { WHEG_TOKEN: 'ignored' } });
  const fromEnv = await startServer({ env: { WHEG_TOKEN: 'from the environment' } });
  try {
    assert.equal(fromFile.token, 'from-the-file-0123456789');
    assert.equal(fromEnv.token, 'from the environment');
    assert.match(fromEnv.url, /\?token=from%20the%20environment$/);
    for (const s of [fromFile, fromEnv]) {
      const c = await Client.connect(s.port);
      assert.equal((await c.request('hello', { control: true })).ok, true);
      await c.close();
      await assert.rejects(Client.connect(s.port, { token: 'nope' }), /401/);
    }
    assert.doesNotMatch(fromFile.output(), /visible to other local users/);
  } finally {
    await stopServer(fromFile.child);
    await stopServer(fromEnv.child);
  }
  const argv = await startServer({ args: ['--token', 'on-the-command-line'] });
  try {
    assert.equal(argv.token, 'on-the-command-line');
    assert.match(argv.output(), /--token is visible to other local users/);
  } finally {
    await stopServer(argv.child);
  }
  assert.equal(refusedServe(['--token', 'a', '--token-file', file]).code, 2);
});

test('--no-token: a warning; refused with --backend odrive and with a bind beyond loopback', async () => {
  const odrive = refusedServe(['--backend', 'odrive', '--can', 'slcan:/nonexistent', '--no-token']);
  assert.equal(odrive.code, 2, odrive.text);
  assert.match(odrive.text, /--no-token: .*--backend odrive/);
  const lan = refusedServe(['--bind', '0.0.0.0', '--no-token']);
  assert.equal(lan.code, 2, lan.text);
  assert.match(lan.text, /--no-token: .*--bind 0\.0\.0\.0/);
  const s = await startServer({ args: ['--no-token'] });
  try {
    assert.equal(s.token, undefined);
    assert.match(s.output(), /WARNING: --no-token/);
    const c = await Client.connect(s.port, { token: null });
    assert.equal((await c.request('hello', {})).result.token_required, false);
    await c.close();
  } finally {
    await stopServer(s.child);
  }
});
