// Shared by the API test and the benchmarks: start a real `wheg serve` and talk wheg.v1 to
// it with the `ws` package. WHEG_BIN names the server binary (default: the release build).

import { spawn } from 'node:child_process';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import WebSocket from 'ws';

const here = path.dirname(fileURLToPath(import.meta.url));
export const repoRoot = path.resolve(here, '..', '..');
export const whegBin = process.env.WHEG_BIN ?? path.join(repoRoot, 'build', 'release', 'app', 'wheg');
export const webRoot = path.join(here, '..', 'dist');

// Debian's chromium, headless, with software WebGL (SwiftShader) and nothing that talks to
// the network: how the page tests and the benchmarks run it. CHROMIUM names another binary.
export const chromiumOptions = {
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
};

// Servers still running when this process exits (a test or bench that threw) are stopped
// with it, so that none is left behind.
const running = new Set();
process.on('exit', () => {
  for (const child of running) child.kill('SIGTERM');
});

// The token of each running server by port (from the URL it printed): Client.connect and
// httpRequest present it unless told otherwise ({ token: null } for none).
const tokens = new Map();
export const tokenOf = (port) => tokens.get(port);

// Resolves to { child, port, token, url, output() } once the server printed its URL
// (`http://127.0.0.1:PORT/?token=T`; no token with --no-token). `web`: the page's folder
// (default: the built page). `env`: more environment variables (WHEG_TOKEN).
export function startServer({ port = 0, scene = 'flat', data, args = [], web = webRoot, env = {} } = {}) {
  return new Promise((resolve, reject) => {
    const argv = ['serve', '--port', String(port), '--web', web, '--scene', scene, ...args];
    if (data) argv.push('--data', data);
    const child = spawn(whegBin, argv, { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...env } });
    running.add(child);
    child.once('exit', () => running.delete(child));
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 20000);
    const onExit = (code) => reject(new Error(`server exited ${code}: ${out}`));
    child.stdout.on('data', (d) => {
      out += d;
      const m = /(http:\/\/127\.0\.0\.1:(\d+)\/(?:\?token=([^\s]+))?)\s/.exec(out);
      if (m) {
        clearTimeout(timer);
        child.off('exit', onExit);
        const bound = Number(m[2]);
        const token = m[3] === undefined ? undefined : decodeURIComponent(m[3]);
        if (token !== undefined) tokens.set(bound, token);
        child.once('exit', () => { if (tokens.get(bound) === token) tokens.delete(bound); });
        resolve({ child, port: bound, token, url: m[1], output: () => out });
      }
    });
    child.stderr.on('data', (d) => { out += d; });
    child.on('exit', onExit);
    child.on('error', reject);
  });
}

export function stopServer(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null || child.signalCode !== null) {
      resolve(child.exitCode);
      return;
    }
    child.once('exit', (code) => resolve(code));
    child.kill('SIGTERM');
  });
}

// One GET (or another method) with the path sent as given (no URL normalisation, so that
// "/data/../x" reaches the server as it is).
// The server's token goes in an Authorization header (the target stays as given).
export function httpRequest(port, target, method = 'GET', headers = {}, { token = tokenOf(port) } = {}) {
  return new Promise((resolve, reject) => {
    const auth = token ? { Authorization: `Bearer ${token}` } : {};
    const req = http.request({ host: '127.0.0.1', port, path: target, method, headers: { ...auth, ...headers } }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks).toString() }));
    });
    req.on('error', reject);
    req.end();
  });
}

export async function until(predicate, timeoutMs, what) {
  const start = Date.now();
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() - start > timeoutMs) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 20));
  }
}

// A wheg.v1 client. Replies with an id resolve request(); everything else (telemetry,
// events, replies without an id) goes to the inbox, where waitFor() finds it.
export class Client {
  // The server's token goes in an Authorization header (the target stays as given).
  static connect(port, { protocol = 'wheg.v1', target = '/ws', token = tokenOf(port) } = {}) {
    return new Promise((resolve, reject) => {
      const options = token ? { headers: { Authorization: `Bearer ${token}` } } : {};
      const ws = protocol ? new WebSocket(`ws://127.0.0.1:${port}${target}`, protocol, options)
        : new WebSocket(`ws://127.0.0.1:${port}${target}`, options);
      ws.once('open', () => resolve(new Client(ws)));
      ws.once('error', reject);
    });
  }

  constructor(ws) {
    this.ws = ws;
    this.nextId = 1;
    this.pending = new Map();
    this.inbox = [];
    this.waiters = [];
    this.latest = {};
    this.counts = {};
    this.closed = new Promise((resolve) => ws.once('close', (code) => resolve(code)));
    ws.on('message', (data, isBinary) => this.onMessage(data, isBinary));
  }

  onMessage(data, isBinary) {
    const m = JSON.parse(isBinary ? Buffer.from(data).toString() : data.toString());
    m.receivedAt = performance.now();
    if (m.op === 'reply' && m.id !== undefined && this.pending.has(m.id)) {
      const resolve = this.pending.get(m.id);
      this.pending.delete(m.id);
      resolve(m);
      return;
    }
    this.latest[m.op] = m;
    this.counts[m.op] = (this.counts[m.op] ?? 0) + 1;
    for (let i = 0; i < this.waiters.length; i++) {
      if (this.waiters[i].match(m)) {
        const [w] = this.waiters.splice(i, 1);
        w.resolve(m);
        return;
      }
    }
    this.inbox.push(m);
    if (this.inbox.length > 5000) this.inbox.splice(0, 1000);
  }

  // The reply message ({op: 'reply', ok, result | error}); rejects on timeout.
  request(op, fields = {}, timeoutMs = 5000) {
    const id = this.nextId++;
    return this.send({ op, id, ...fields }, id, timeoutMs);
  }

  // Sends `message` as JSON (its own id, if any, is kept) and waits for the reply to `id`.
  send(message, id = message.id, timeoutMs = 5000) {
    return this.sendRaw(JSON.stringify(message), id, timeoutMs);
  }

  // Sends a text (or, with binary, a binary) frame. With an id, resolves to the reply to it.
  sendRaw(text, id, timeoutMs = 5000, { binary = false } = {}) {
    if (id === undefined) {
      this.ws.send(text, { binary });
      return Promise.resolve(null);
    }
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`no reply to id ${JSON.stringify(id)} within ${timeoutMs} ms: ${String(text).slice(0, 120)}`));
      }, timeoutMs);
      this.pending.set(id, (m) => { clearTimeout(timer); resolve(m); });
      this.ws.send(text, { binary });
    });
  }

  // Removes and returns the first inbox message (or the next to arrive) matching `match`.
  waitFor(match, timeoutMs = 5000, what = 'a message') {
    const i = this.inbox.findIndex(match);
    if (i >= 0) return Promise.resolve(this.inbox.splice(i, 1)[0]);
    return new Promise((resolve, reject) => {
      const waiter = { match, resolve };
      const timer = setTimeout(() => {
        this.waiters.splice(this.waiters.indexOf(waiter), 1);
        reject(new Error(`timed out after ${timeoutMs} ms waiting for ${what}`));
      }, timeoutMs);
      waiter.resolve = (m) => { clearTimeout(timer); resolve(m); };
      this.waiters.push(waiter);
    });
  }

  clear() {
    this.inbox.length = 0;
  }

  async close() {
    if (this.ws.readyState === WebSocket.OPEN) this.ws.close();
    await this.closed;
  }

  // Drops the TCP connection without a close handshake.
  async terminate() {
    this.ws.terminate();
    await this.closed;
  }
}
