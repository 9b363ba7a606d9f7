// Live plots over a ring buffer of telemetry samples. The view shows the last
// `windowS` seconds; pausing freezes the view while samples keep arriving, and the
// scroll-back slider moves the window into the kept history.

import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

const HISTORY = 3000; // samples kept per series (60 s at 50 Hz)

class Ring {
  constructor(size) {
    this.size = size;
    this.data = new Float64Array(size);
    this.count = 0;
    this.head = 0;
  }
  push(x) {
    this.data[this.head] = x;
    this.head = (this.head + 1) % this.size;
    this.count = Math.min(this.count + 1, this.size);
  }
  // Oldest to newest; with `from`, only the newest count - from samples.
  toArray(from = 0) {
    const n = Math.max(this.count - from, 0);
    const out = new Array(n);
    const start = (this.head - this.count + from + this.size) % this.size;
    for (let i = 0; i < n; i++) out[i] = this.data[(start + i) % this.size];
    return out;
  }
  // Sample i, 0 the oldest.
  at(i) {
    return this.data[(this.head - this.count + i + this.size) % this.size];
  }
  // Index of the first sample >= x in a ring of ascending values (count when none).
  lowerBound(x) {
    let lo = 0;
    let hi = this.count;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.at(mid) < x) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }
}

const COLOURS = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4', '#f032e6', '#9a6324'];

export class Plot {
  constructor(container, title, seriesNames, unit) {
    this.names = seriesNames;
    this.rings = [new Ring(HISTORY), ...seriesNames.map(() => new Ring(HISTORY))];
    const series = [{}, ...seriesNames.map((name, i) => ({
      label: name,
      stroke: COLOURS[i % COLOURS.length],
      width: 1.5,
      dash: name.endsWith('cmd') ? [4, 3] : undefined,
    }))];
    this.chart = new uPlot(
      {
        title: `${title} [${unit}]`,
        width: Math.max(container.clientWidth, 280),
        height: 150,
        series,
        scales: { x: { time: false } },
        axes: [{ label: 't [s]', size: 30 }, { size: 50 }],
        legend: { live: false },
        cursor: { drag: { x: false, y: false } },
      },
      [[], ...seriesNames.map(() => [])],
      container,
    );
    this.container = container;
    this.pushed = 0; // samples pushed, ever
    this.drawn = -1; // `pushed` at the last draw
    this.lastDraw = -Infinity;
    this.visible = true; // on screen (Plots keeps it current); hidden plots are not redrawn
  }

  push(t, values) {
    // Time runs backwards after a reset or a new scene: start the history again.
    if (this.rings[0].count > 0 && t < this.rings[0].at(this.rings[0].count - 1)) {
      for (const r of this.rings) r.count = 0;
    }
    this.rings[0].push(t);
    for (let i = 0; i < this.names.length; i++) this.rings[i + 1].push(values[i] ?? NaN);
    this.pushed++;
  }

  // `endOffsetS` >= 0 scrolls the window back from the newest sample. Only the samples in
  // the window (and one either side, so lines reach the edges) are handed to uPlot.
  draw(windowS, endOffsetS) {
    const times = this.rings[0];
    if (times.count < 2) return;
    const tEnd = times.at(times.count - 1) - endOffsetS;
    const from = Math.max(times.lowerBound(tEnd - windowS) - 1, 0);
    const to = Math.min(times.lowerBound(tEnd) + 1, times.count);
    const columns = this.rings.map((r) => r.toArray(from).slice(0, to - from));
    this.chart.batch(() => {
      this.chart.setData(columns, false);
      this.chart.setScale('x', { min: tEnd - windowS, max: tEnd });
    });
    this.drawn = this.pushed;
  }

  resize() {
    this.chart.setSize({ width: Math.max(this.container.clientWidth, 280), height: 150 });
  }

  history() {
    const t = this.rings[0].toArray();
    return t.length ? t[t.length - 1] - t[0] : 0;
  }
}

// The page's plots, fed from `state` and `controller` frames.
export class Plots {
  constructor(root) {
    this.root = root;
    this.windowS = 10;
    this.paused = false;
    this.scrollS = 0;
    this.plots = {};
    this.last = null;
    // Only plots on screen are redrawn: the side panel scrolls, and most plots are below
    // its fold most of the time. One scrolled into view is due at once (it has new samples).
    this.observer = typeof IntersectionObserver === 'undefined' ? null
      : new IntersectionObserver((entries) => {
        for (const e of entries) {
          const plot = this.plots[e.target.dataset.plot];
          if (plot) plot.visible = e.isIntersecting;
        }
      });
  }

  add(key, title, series, unit) {
    const div = document.createElement('div');
    div.className = 'plot';
    div.dataset.plot = key;
    this.root.appendChild(div);
    this.plots[key] = new Plot(div, title, series, unit);
    this.observer?.observe(div);
    return this.plots[key];
  }

  push(key, t, values) {
    if (!this.plots[key]) return;
    this.plots[key].push(t, values);
  }

  draw() {
    if (this.paused) return;
    for (const p of Object.values(this.plots)) p.draw(this.windowS, this.scrollS);
  }

  // Called every animation frame: redraws the one visible plot most overdue, if it has new
  // samples and its last redraw is at least periodMs old.
  drawDue(now, periodMs) {
    if (this.paused) return;
    let due = null;
    for (const p of Object.values(this.plots)) {
      if (!p.visible || p.pushed === p.drawn || now - p.lastDraw < periodMs) continue;
      if (!due || p.lastDraw < due.lastDraw) due = p;
    }
    if (!due) return;
    due.lastDraw = now;
    due.draw(this.windowS, this.scrollS);
  }

  drawFrozen() {
    for (const p of Object.values(this.plots)) p.draw(this.windowS, this.scrollS);
  }

  resize() {
    for (const p of Object.values(this.plots)) p.resize();
  }
}
