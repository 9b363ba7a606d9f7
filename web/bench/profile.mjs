// Where the page's frame time goes in headless Chromium (SwiftShader): the frame rate while
// state arrives at 50 Hz with parts of the work switched off, and the 3D render alone
// (synchronised with gl.finish). Prints figures; never fails on them. WHEG_BIN names the
// server binary; QUERY is appended to the page URL (e.g. "?quality=high").

import { chromium } from 'playwright-core';
import { chromiumOptions, startServer, stopServer } from '../support/wheg.mjs';

const { child, port } = await startServer({ scene: process.env.SCENE ?? 'uniform-2' });
const browser = await chromium.launch(chromiumOptions);
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.goto(`http://127.0.0.1:${port}/${process.env.QUERY ?? ''}`);
await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
await page.waitForTimeout(1500);
await page.keyboard.down('w');
const seconds = Number(process.env.PROFILE_SECONDS ?? 4);
// Frame rate (requestAnimationFrame intervals) with parts of the work switched off at run time.
const variants = {
  'as shipped': () => {},
  'plots not redrawn': () => { window.wheg.plots.paused = true; },
  'no 3D render': () => { window.wheg.view.renderSaved = window.wheg.view.render; window.wheg.view.render = () => {}; },
  'no shadows': () => {
    const { view } = window.wheg;
    view.renderer.shadowMap.enabled = false;
    view.scene.traverse((o) => { if (o.material) o.material.needsUpdate = true; });
  },
  'no shadows, plots not redrawn': () => {
    const { view, plots } = window.wheg;
    plots.paused = true;
    view.renderer.shadowMap.enabled = false;
    view.scene.traverse((o) => { if (o.material) o.material.needsUpdate = true; });
  },
  'neither 3D nor plots': () => { window.wheg.plots.paused = true; window.wheg.view.render = () => {}; },
  'terrain hidden': () => { window.wheg.view.world.visible = false; },
  'robot hidden': () => { window.wheg.view.robot.visible = false; },
};
const fps = {};
for (const [name, apply] of Object.entries(variants)) {
  await page.reload();
  await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
  await page.waitForTimeout(1000);
  await page.evaluate(apply);
  fps[name] = await page.evaluate((s) => new Promise((resolve) => {
    let frames = 0;
    const start = performance.now();
    function frame(now) {
      frames++;
      if (now - start < s * 1000) requestAnimationFrame(frame);
      else resolve(frames / ((now - start) / 1000));
    }
    requestAnimationFrame(frame);
  }), seconds);
}
await page.keyboard.up('w');
await page.reload();
await page.waitForFunction(() => window.wheg?.view.parts.length > 0, null, { timeout: 10000 });
await page.waitForTimeout(1000);
const result = await page.evaluate(async () => {
  const { view } = window.wheg;
  const r = view.renderer;
  const gl = r.getContext();
  const n = 8;
  const time = (fn) => {
    fn();
    gl.finish();
    const t0 = performance.now();
    for (let i = 0; i < n; i++) {
      fn();
      gl.finish();
    }
    return (performance.now() - t0) / n;
  };
  const render = () => r.render(view.scene, view.camera);
  const out = {};
  out.canvas = `${gl.drawingBufferWidth}x${gl.drawingBufferHeight}`;
  out.antialias = gl.getContextAttributes().antialias;
  out.pixelRatio = r.getPixelRatio();
  out.shadows = r.shadowMap.enabled;
  out.full = time(render);
  out.calls = r.info.render.calls;
  out.triangles = r.info.render.triangles;
  const setShadows = (on) => {
    r.shadowMap.enabled = on;
    view.scene.traverse((o) => {
      if (o.material) o.material.needsUpdate = true;
    });
  };
  const shadowsWere = r.shadowMap.enabled;
  setShadows(false);
  render();
  out.noShadows = time(render);
  setShadows(shadowsWere);
  render();
  view.robot.visible = false;
  out.noRobot = time(render);
  view.robot.visible = true;
  view.world.visible = false;
  out.noWorld = time(render);
  view.world.visible = true;
  return out;
});
await browser.close();
await stopServer(child);
const ms = (x) => `${x.toFixed(1)} ms`;
console.log(`canvas ${result.canvas}, antialias ${result.antialias}, pixel ratio ${result.pixelRatio}, shadows ${result.shadows}`);
console.log(`3D render alone (gl.finish): ${ms(result.full)} (${result.calls} draw calls, ${result.triangles} triangles); `
  + `without shadows ${ms(result.noShadows)}, without robot ${ms(result.noRobot)}, without terrain ${ms(result.noWorld)}`);
for (const [name, value] of Object.entries(fps)) console.log(`fps, ${name}: ${value.toFixed(1)}`);
