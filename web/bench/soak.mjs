// Soak of a real `wheg serve` (default scene, real time): CLIENTS clients (default 10)
// subscribed to `state` at 50 Hz for SOAK_SECONDS (default 60; argv[2] too), one of them
// driving. Prints the telemetry inter-arrival p50/p99/max (every client, pooled), ticks
// missed (seq gaps), the real-time factor from `get status`, the server's resident memory
// (VmRSS) at the start and the end, and clients dropped. Prints figures; exits 1 only when
// a client was disconnected or the server died. WHEG_BIN names the server binary.
//
//   node bench/soak.mjs 600        # the 10-minute soak

import { readFileSync } from 'node:fs';
import { Client, startServer, stopServer } from '../support/wheg.mjs';

const seconds = Number(process.argv[2] ?? process.env.SOAK_SECONDS ?? 60);
const clientCount = Number(process.env.CLIENTS ?? 10);
const rateHz = 50;
const warmupS = 3;

function vmRssKb(pid) {
  const m = /VmRSS:\s+(\d+) kB/.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
  return m ? Number(m[1]) : NaN;
}

function percentile(sorted, p) {
  return sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))] : NaN;
}

const { child, port } = await startServer();
const exited = new Promise((resolve) => child.once('exit', (code, signal) => resolve(signal ?? code)));
let serverDied = false;
exited.then(() => { serverDied = true; });

const clients = [];
const stats = [];
for (let i = 0; i < clientCount; i++) {
  const c = await Client.connect(port);
  const s = { gaps: [], missed: 0, frames: 0, lastAt: 0, lastSeq: 0, closed: false, recording: false };
  stats.push(s);
  const original = c.onMessage.bind(c);
  c.onMessage = (data, isBinary) => {
    original(data, isBinary);
    const m = c.latest.state;
    if (!m || m.seq === s.lastSeq) return;
    if (s.recording) {
      s.frames++;
      if (s.lastAt) s.gaps.push(m.receivedAt - s.lastAt);
      if (s.lastSeq && m.seq > s.lastSeq + 1) s.missed += m.seq - s.lastSeq - 1;
    }
    s.lastAt = m.receivedAt;
    s.lastSeq = m.seq;
    c.inbox.length = 0; // keep memory flat on our side too
  };
  c.closed.then(() => { s.closed = true; });
  await c.request('hello', { control: i === 0, name: `soak-${i}` });
  await c.request('subscribe', { streams: ['state'], rate_hz: rateHz });
  clients.push(c);
}

// Client 0 drives a slow figure of eight (a drive every 100 ms keeps the deadman armed).
const driver = clients[0];
const started = performance.now();
const driveTimer = setInterval(() => {
  const t = (performance.now() - started) / 1000;
  driver.request('drive', { v: 0.2, w: 0.6 * Math.sin(t / 5), deadman_s: 0.5 }).catch(() => {});
}, 100);

await new Promise((r) => setTimeout(r, warmupS * 1000));
const rssStart = vmRssKb(child.pid);
const rssSamples = [rssStart];
const rtfs = [];
for (const s of stats) {
  s.recording = true;
  s.lastAt = 0;
}
const status0 = (await driver.request('get', { what: 'status' })).result;
const wall0 = performance.now();
console.log(`soak: ${clientCount} clients, state at ${rateHz} Hz, ${seconds} s, server pid ${child.pid}, RSS ${rssStart} kB`);

const sampleEvery = Math.max(1, Math.min(10, seconds / 10));
for (let elapsed = 0; elapsed < seconds && !serverDied;) {
  const step = Math.min(sampleEvery, seconds - elapsed);
  await new Promise((r) => setTimeout(r, step * 1000));
  elapsed += step;
  if (serverDied) break;
  const status = (await driver.request('get', { what: 'status' }).catch(() => ({ result: {} }))).result;
  if (typeof status.rtf === 'number') rtfs.push(status.rtf);
  rssSamples.push(vmRssKb(child.pid));
  if (seconds >= 120 && Math.round(elapsed) % 60 === 0) {
    console.log(`  ${elapsed.toFixed(0)} s: rtf ${status.rtf}, RSS ${rssSamples.at(-1)} kB`);
  }
}
const status1 = serverDied ? null : (await driver.request('get', { what: 'status' })).result;
const wall1 = performance.now();
for (const s of stats) s.recording = false;
const rssEnd = serverDied ? NaN : vmRssKb(child.pid);
clearInterval(driveTimer);

const all = stats.flatMap((s) => s.gaps).sort((a, b) => a - b);
const frames = stats.reduce((n, s) => n + s.frames, 0);
const missed = stats.reduce((n, s) => n + s.missed, 0);
const disconnected = stats.filter((s) => s.closed).length;
const simRtf = status1 ? (status1.t - status0.t) / ((wall1 - wall0) / 1000) : NaN;
console.log(`telemetry inter-arrival ms (${all.length} gaps): p50 ${percentile(all, 0.5).toFixed(2)}, `
  + `p99 ${percentile(all, 0.99).toFixed(2)}, p99.9 ${percentile(all, 0.999).toFixed(2)}, max ${all.at(-1)?.toFixed(2)}`);
console.log(`frames ${frames} (${(frames / clientCount / seconds).toFixed(2)} per client per s), ticks missed ${missed}`);
console.log(`real-time factor: status rtf min ${Math.min(...rtfs).toFixed(4)}, mean ${(rtfs.reduce((a, b) => a + b, 0) / rtfs.length).toFixed(4)}; `
  + `sim time / wall time ${simRtf.toFixed(4)}`);
if (status1) {
  console.log(`loop tick period error over the last ${status1.tick_periods} periods: `
    + `p99 ${(status1.tick_period_error_p99_s * 1e3).toFixed(3)} ms, max ${(status1.tick_period_error_max_s * 1e3).toFixed(3)} ms`);
}
console.log(`server RSS kB: start ${rssStart}, end ${rssEnd}, growth ${rssEnd - rssStart} `
  + `(${(((rssEnd - rssStart) / rssStart) * 100).toFixed(1)} %), max ${Math.max(...rssSamples)}`);
console.log(`clients disconnected: ${disconnected} of ${clientCount}; server ${serverDied ? 'DIED' : 'alive'}`);

const failed = disconnected > 0 || serverDied;
await Promise.all(clients.map((c) => c.close()));
if (!serverDied) await stopServer(child);
process.exit(failed ? 1 : 0);
