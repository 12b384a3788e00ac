// Plain SVG line charts: coverage over mission time and the paper's Fig. 8 (ms per step
// against particles, log axes). No chart library: the page must work offline.

const SVG_NS = 'http://www.w3.org/2000/svg';
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#17becf'];
const MARGIN = { left: 52, right: 20, top: 10, bottom: 34 };

function el(name, attrs = {}, parent = null) {
  const node = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (parent) parent.appendChild(node);
  return node;
}

function linearScale(lo, hi, a, b) {
  const span = hi - lo || 1;
  const f = (v) => a + ((v - lo) / span) * (b - a);
  f.ticks = (n) => niceTicks(lo, hi, n);
  return f;
}

function logScale(lo, hi, a, b) {
  const l0 = Math.log10(lo), l1 = Math.log10(hi);
  const span = l1 - l0 || 1;
  const f = (v) => a + ((Math.log10(v) - l0) / span) * (b - a);
  f.ticks = () => {
    const out = [];
    for (let e = Math.floor(l0); e <= Math.ceil(l1); ++e) {
      const v = 10 ** e;
      if (v >= lo * 0.999 && v <= hi * 1.001) out.push(v);
    }
    return out.length >= 2 ? out : [lo, hi];
  };
  return f;
}

function niceTicks(lo, hi, n) {
  const span = hi - lo;
  if (!(span > 0)) return [lo];
  const raw = span / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => span / s <= n) ?? 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}

function formatTick(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e6) return `${+(v / 1e6).toPrecision(3)}M`;
  if (a >= 1e3) return `${+(v / 1e3).toPrecision(3)}k`;
  return `${+v.toPrecision(3)}`;
}

function frame(svg) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const box = svg.getBoundingClientRect();
  const width = Math.max(box.width, 320), height = Math.max(box.height, 180);
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  return { width, height, x0: MARGIN.left, x1: width - MARGIN.right, y0: height - MARGIN.bottom, y1: MARGIN.top };
}

function axes(svg, f, x, y, xLabel, yLabel, yFormat = formatTick) {
  const grid = el('g', { class: 'grid' }, svg);
  const ax = el('g', { class: 'axis' }, svg);
  for (const t of x.ticks(6)) {
    const px = x(t);
    el('line', { x1: px, x2: px, y1: f.y0, y2: f.y1 }, grid);
    el('text', { x: px, y: f.y0 + 13, 'text-anchor': 'middle' }, ax).textContent = formatTick(t);
  }
  for (const t of y.ticks(5)) {
    const py = y(t);
    el('line', { x1: f.x0, x2: f.x1, y1: py, y2: py }, grid);
    el('text', { x: f.x0 - 5, y: py + 3, 'text-anchor': 'end' }, ax).textContent = yFormat(t);
  }
  el('path', { d: `M${f.x0},${f.y1}V${f.y0}H${f.x1}`, fill: 'none' }, ax);
  el('text', { x: (f.x0 + f.x1) / 2, y: f.height - 4, 'text-anchor': 'middle' }, ax).textContent = xLabel;
  el('text', { transform: `translate(11,${(f.y0 + f.y1) / 2}) rotate(-90)`, 'text-anchor': 'middle' }, ax).textContent = yLabel;
}

function emptyChart(svg, message) {
  const f = frame(svg);
  el('text', { x: f.width / 2, y: f.height / 2, 'text-anchor': 'middle', class: 'empty' }, svg).textContent = message;
  svg.dataset.series = '0';
}

// Draws each series as a polyline with markers; `series` = [{name, points: [[x, y], ...]}].
// The legend goes in the corner the curves leave free: bottom right for rising coverage,
// top left for timings that grow with the particles.
function drawSeries(svg, f, x, y, series, corner) {
  const legend = el('g', { class: 'legend' }, svg);
  series.forEach((s, i) => {
    const colour = PALETTE[i % PALETTE.length];
    const g = el('g', { class: 'series', 'data-name': s.name }, svg);
    const d = s.points.map(([px, py], j) => `${j ? 'L' : 'M'}${x(px).toFixed(1)},${y(py).toFixed(1)}`).join('');
    el('path', { d, fill: 'none', stroke: colour, 'stroke-width': 2 }, g);
    if (s.points.length <= 40) {
      for (const [px, py] of s.points) el('circle', { cx: x(px), cy: y(py), r: 2.5, fill: colour }, g);
    }
    const lx = corner === 'top-left' ? f.x0 + 12 : f.x1 - 150;
    const ly = corner === 'top-left' ? f.y1 + 10 + i * 14 : f.y0 - 10 - (series.length - 1 - i) * 14;
    el('line', { x1: lx, x2: lx + 16, y1: ly, y2: ly, stroke: colour, 'stroke-width': 2 }, legend);
    el('text', { x: lx + 20, y: ly + 4 }, legend).textContent = s.name;
  });
  svg.dataset.series = String(series.length);
}

/** Coverage (surface fraction) over mission time, one series per planner. */
export function drawCoverage(svg, coverage) {
  const series = (coverage ?? [])
    .map((c) => ({ name: String(c.planner ?? '?'), points: (c.points ?? []).filter((p) => Number.isFinite(p.t) && Number.isFinite(p.surface)).map((p) => [p.t, 100 * p.surface]) }))
    .filter((s) => s.points.length > 0);
  if (series.length === 0) return emptyChart(svg, 'no coverage data in this run');
  const f = frame(svg);
  const tMax = Math.max(1e-9, ...series.flatMap((s) => s.points.map((p) => p[0])));
  const x = linearScale(0, tMax, f.x0, f.x1);
  const y = linearScale(0, 100, f.y0, f.y1);
  axes(svg, f, x, y, 'mission time [s]', 'surface coverage [%]');
  drawSeries(svg, f, x, y, series, 'bottom-right');
}

/** ms per step against particles on log-log axes, one series per backend (and collider count). */
export function drawBench(svg, runs) {
  const valid = (runs ?? []).filter((r) => r.particles > 0 && r.ms_per_step > 0);
  if (valid.length === 0) return emptyChart(svg, 'no benchmark data in this run');
  const colliderCounts = new Set(valid.map((r) => r.colliders));
  const byName = new Map();
  for (const r of valid) {
    const name = colliderCounts.size > 1 ? `${r.backend}, ${formatTick(r.colliders)} colliders` : String(r.backend);
    if (!byName.has(name)) byName.set(name, []);
    byName.get(name).push([r.particles, r.ms_per_step]);
  }
  const series = [...byName].map(([name, points]) => ({ name, points: points.sort((a, b) => a[0] - b[0]) }));
  const f = frame(svg);
  const xs = valid.map((r) => r.particles), ys = valid.map((r) => r.ms_per_step);
  const pad = (lo, hi) => (lo === hi ? [lo / 2, hi * 2] : [lo, hi]);
  const [xl, xh] = pad(Math.min(...xs), Math.max(...xs));
  const [yl, yh] = pad(Math.min(...ys), Math.max(...ys));
  const x = logScale(xl, xh, f.x0, f.x1);
  const y = logScale(yl / 1.5, yh * 1.5, f.y0, f.y1);
  axes(svg, f, x, y, 'particles', 'ms per step');
  drawSeries(svg, f, x, y, series, 'top-left');
}
