// The nbv report page: reads the run's data embedded in the page (or, in the live view,
// polls ./data.json on the local server), shows it in 3-D, in the side panel and in charts.
import { buildLayers, formatGain, View } from './scene.js';
import { drawBench, drawCoverage } from './charts.js';

const $ = (id) => document.getElementById(id);

function figureRows(run, prefix = '') {
  const rows = [];
  for (const [key, value] of Object.entries(run ?? {})) {
    if (Array.isArray(value)) continue;  // series go to the charts, not the table
    if (value !== null && typeof value === 'object') rows.push(...figureRows(value, `${prefix}${key}.`));
    else rows.push([`${prefix}${key}`, value]);
  }
  return rows;
}

function formatValue(v) {
  if (v === null || v === undefined) return '–';
  // Four significant digits, but whole numbers from 10 000 on (no "1.660e+4" for 16595 ms).
  if (typeof v === 'number') return Number.isInteger(v) || Math.abs(v) >= 1e4 ? v.toFixed(0) : v.toPrecision(4);
  return String(v);
}

function cell(row, text, className) {
  const td = row.insertCell();
  td.textContent = text;
  if (className) td.className = className;
}

function showPanel(data) {
  document.title = data.title ? `nbv report · ${data.title}` : 'nbv report';
  $('title').textContent = data.title || 'nbv report';
  $('view-title').textContent = data.title || '';
  const figures = $('figures');
  figures.replaceChildren();
  for (const [k, v] of figureRows(data.run)) {
    const row = document.createElement('div');
    const key = document.createElement('dt'), value = document.createElement('dd');
    key.textContent = k;
    value.textContent = formatValue(v);
    if (typeof v === 'number') value.className = 'num';
    row.append(key, value);
    figures.appendChild(row);
  }
  $('nbv-section').hidden = !(data.nbvs ?? []).length;
  $('figures-section').hidden = figures.children.length === 0;
  const body = $('nbv-table').tBodies[0];
  body.replaceChildren();
  for (const n of data.nbvs ?? []) {
    const row = body.insertRow();
    row.className = 'nbv-row';
    cell(row, String(n.rank), 'num');
    cell(row, formatGain(n.gain), 'num');
    cell(row, n.view.position.map((c) => c.toFixed(1)).join(', '));
    cell(row, ((n.view.yaw ?? 0) * 180 / Math.PI).toFixed(0) + '°', 'num');
  }
}

function showLayerToggles(layers, view, visibility) {
  const box = $('layers');
  box.replaceChildren();
  $('layers-section').hidden = layers.length === 0;
  for (const l of layers) {
    if (visibility.has(l.key)) l.object.visible = visibility.get(l.key);
    const row = document.createElement('label');
    row.className = 'layer';
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.checked = l.object.visible;
    input.dataset.layer = l.key;
    input.addEventListener('change', () => {
      l.object.visible = input.checked;
      visibility.set(l.key, input.checked);
      view.render();
    });
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = l.colour;
    const name = document.createElement('span');
    name.textContent = l.name;
    const count = document.createElement('span');
    count.className = 'count';
    count.textContent = Number(l.count).toLocaleString('en');
    row.append(input, swatch, name, count);
    box.appendChild(row);
  }
}

// A chart without data is left out, unless both are empty (a plan has neither).
function drawCharts(d) {
  const coverage = $('coverage-chart'), bench = $('bench-chart');
  for (const svg of [coverage, bench]) svg.closest('figure').hidden = false;
  $('charts').hidden = false;
  drawCoverage(coverage, d.coverage);
  drawBench(bench, d.bench);
  const empty = [coverage, bench].filter((svg) => svg.dataset.series === '0');
  if (empty.length === 2) $('charts').hidden = true;
  if (empty.length !== 1) return;
  empty[0].closest('figure').hidden = true;
  // The other chart now has the whole width: draw it again at its new size.
  if (empty[0] === coverage) drawBench(bench, d.bench);
  else drawCoverage(coverage, d.coverage);
}

function main() {
  const data = JSON.parse($('nbv-data').textContent);
  if (location.hash === '#figure') document.body.classList.add('figure');
  let view;
  try {
    view = new View($('view'));
  } catch (e) {
    $('error').style.display = 'flex';
    $('error').textContent = `The 3-D view needs WebGL: ${e.message}`;
    throw e;
  }
  const visibility = new Map();
  let current = data;
  const show = (d) => {
    current = d;
    const layers = buildLayers(d);
    document.body.classList.toggle('no-scene', layers.length === 0);
    view.setLayers(layers);
    showLayerToggles(layers, view, visibility);
    showPanel(d);
    drawCharts(d);
    window.nbvReport = {
      version: d.version ?? 0,
      nbvs: view.content.getObjectsByProperty('name', 'nbv').map((o) => o.userData),
      layers: layers.map((l) => ({ key: l.key, count: l.count, visible: l.object.visible })),
      ready: true,
    };
  };
  show(data);
  window.addEventListener('resize', () => {
    drawCharts(current);
  });
  if (data.live) poll(data.version ?? 0, show);
}

// The live view: the local server bumps `version` whenever the mission has news.
function poll(version, show) {
  const status = $('status');
  const tick = async () => {
    try {
      const response = await fetch('data.json', { cache: 'no-store' });
      const d = await response.json();
      if ((d.version ?? 0) !== version) {
        version = d.version ?? 0;
        show(d);
      }
      status.textContent = `live · update ${version}`;
    } catch {
      status.textContent = 'live · server gone';
    }
    setTimeout(tick, 1000);
  };
  setTimeout(tick, 1000);
}

main();
