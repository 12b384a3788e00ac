// The report page in a real headless Chromium (Debian's chromium, driven by playwright-core):
//   node tests/report/report_page.test.mjs DIR
// DIR holds report.html and fixture.json (the data embedded in it), written by
// make_report_fixture. Fails loudly when chromium or playwright-core is missing. Leaves its
// screenshots in DIR: report-test.png (1400x900), report-1280x800.png, report-1920x1080.png.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { test, before, after } from 'node:test';
import { launchChromium, watch } from './chromium.mjs';

const dir = process.argv[2];
if (!dir) throw new Error('usage: report_page.test.mjs DIR (with report.html and fixture.json)');

const pageUrl = pathToFileURL(resolve(dir, 'report.html')).href;
const fixture = JSON.parse(readFileSync(join(dir, 'fixture.json'), 'utf8'));
const CLEAR = [0x10, 0x14, 0x1c];  // the 3-D view's background

let browser, page, log;

before(async () => {
  browser = await launchChromium();
  page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  log = watch(page);
  await page.goto(pageUrl, { waitUntil: 'load' });
  await page.waitForFunction(() => window.nbvReport?.ready === true, null, { timeout: 20000 });
  await page.waitForTimeout(300);  // one more frame after the resize observer
  await page.screenshot({ path: join(dir, 'report-test.png') });
});

after(async () => { await browser?.close(); });

/** Pixels of the WebGL canvas that differ from the background, as a fraction. */
async function litFraction() {
  return page.evaluate((clear) => {
    const gl = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = gl.width; c.height = gl.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(gl, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    let lit = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - clear[0]) + Math.abs(px[i + 1] - clear[1]) + Math.abs(px[i + 2] - clear[2]) > 24) ++lit;
    }
    return lit / (px.length / 4);
  }, CLEAR);
}

test('loads with no console error and no network request', () => {
  assert.deepEqual(log.errors, []);
  assert.deepEqual(log.requests, [pageUrl]);
});

test('the 3-D view is not blank, and hiding every layer blanks it', async () => {
  const lit = await litFraction();
  assert.ok(lit > 0.01, `only ${(100 * lit).toFixed(2)}% of the canvas is drawn`);
  for (const box of await page.locator('#layers input[type=checkbox]').all()) await box.uncheck();
  const none = await litFraction();
  assert.ok(none < 0.001, `${(100 * none).toFixed(2)}% drawn with every layer off`);
  for (const box of await page.locator('#layers input[type=checkbox]').all()) await box.check();
  assert.ok(await litFraction() > lit * 0.9, 'layers back on');
});

test('the NBVs shown are the NBVs of the data', async () => {
  const want = fixture.nbvs.map((n) => ({ rank: n.rank, gain: n.gain }));
  assert.ok(want.length > 0);
  assert.deepEqual(await page.evaluate(() => window.nbvReport.nbvs), want);
  assert.equal(await page.locator('.nbv-label').count(), want.length);
  assert.deepEqual(await page.locator('#nbv-table .nbv-row td:first-child').allTextContents(), want.map((n) => String(n.rank)));
  const first = await page.locator('.nbv-label').first().textContent();
  assert.match(first, /^#1 · 420$/);
});

test('the coverage chart has one series per planner', async () => {
  const names = await page.locator('#coverage-chart g.series').evaluateAll((gs) => gs.map((g) => g.dataset.name));
  assert.deepEqual(names, fixture.coverage.map((c) => c.planner));
});

test('the Fig. 8 chart has one series per backend', async () => {
  const names = await page.locator('#bench-chart g.series').evaluateAll((gs) => gs.map((g) => g.dataset.name));
  assert.deepEqual(names.sort(), [...new Set(fixture.bench.map((r) => r.backend))].sort());
});

test('text that looks like markup stays text', async () => {
  assert.equal(await page.locator('#title').textContent(), fixture.title);
  assert.ok(fixture.title.includes('</script>'));
});

test('the side panel lists the run figures and every layer', async () => {
  const keys = await page.locator('#figures dt').allTextContents();
  for (const k of ['planner', 't95_s', 'compute_ms.nbv']) assert.ok(keys.includes(k), `${k} missing from ${keys}`);
  const layers = await page.locator('#layers input').evaluateAll((xs) => xs.map((x) => x.dataset.layer));
  assert.deepEqual(layers, ['cloud', 'colliders', 'particles', 'gain', 'nbvs', 'route', 'trajectory', 'truth']);
});

/** The run figures' keys as the panel names them: summary.json flattened, series left out. */
function figureKeys(run, prefix = '') {
  return Object.entries(run).flatMap(([k, v]) => {
    if (Array.isArray(v)) return [];
    if (v !== null && typeof v === 'object') return figureKeys(v, `${prefix}${k}.`);
    return [`${prefix}${k}`];
  });
}

/**
 * The run table's geometry: per row its box and per cell its box, its text's line boxes and
 * the boxes that clip it: those of its ancestors up to the first that scrolls (the panel: its
 * visible width, its scroll area's height), that ancestor's own box, else the page's width.
 * Boxes are in page coordinates.
 */
async function runTableGeometry(p) {
  return p.evaluate(() => {
    const box = (r) => ({ left: r.left + scrollX, right: r.right + scrollX, top: r.top + scrollY, bottom: r.bottom + scrollY });
    const clips = (el) => {
      const out = [];
      for (let a = el.parentElement; a; a = a.parentElement) {
        const style = getComputedStyle(a);
        if (style.overflowX === 'visible' && style.overflowY === 'visible') continue;
        const r = a.getBoundingClientRect();
        const left = r.left + a.clientLeft + scrollX, top = r.top + a.clientTop + scrollY - a.scrollTop;
        const scrollsY = ['auto', 'scroll'].includes(style.overflowY);
        out.push({ name: a.id || a.tagName, left, right: left + a.clientWidth, top: top + (scrollsY ? 0 : a.scrollTop),
                   bottom: top + (scrollsY ? a.scrollHeight : a.scrollTop + a.clientHeight) });
        if (scrollsY) return out;
      }
      const page = document.documentElement;  // it does not scroll sideways
      out.push({ name: 'page', left: 0, right: page.clientWidth, top: 0, bottom: page.scrollHeight });
      return out;
    };
    const lines = (el) => {
      const range = document.createRange();
      range.selectNodeContents(el);
      return [...range.getClientRects()].map(box);
    };
    return [...document.querySelectorAll('#figures > div')].map((row) => ({
      box: box(row.getBoundingClientRect()),
      cells: [...row.children].map((c) => ({ tag: c.tagName, text: c.textContent, box: box(c.getBoundingClientRect()),
                                            lines: lines(c), clips: clips(c) })),
    }));
  });
}

const within = (inner, outer) => inner.left >= outer.left - 0.5 && inner.right <= outer.right + 0.5 &&
  inner.top >= outer.top - 0.5 && inner.bottom <= outer.bottom + 0.5;
const show = (b) => `[${[b.left, b.right, b.top, b.bottom].map((x) => x.toFixed(1)).join(', ')}]`;

for (const [width, height] of [[1280, 800], [1920, 1080]]) {
  test(`at ${width}x${height} every run figure is readable, and the view and charts keep their room`, async () => {
    const p = await browser.newPage({ viewport: { width, height } });
    const seen = watch(p);
    await p.goto(pageUrl, { waitUntil: 'load' });
    await p.waitForFunction(() => window.nbvReport?.ready === true, null, { timeout: 20000 });
    await p.waitForTimeout(300);
    await p.screenshot({ path: join(dir, `report-${width}x${height}.png`) });
    assert.deepEqual(seen.errors, []);
    assert.deepEqual(seen.requests, [pageUrl]);

    const panel = await p.locator('#panel').boundingBox();
    assert.ok(panel.x >= 0 && panel.y >= 0 && panel.x + panel.width <= width && panel.y + panel.height <= height,
      `the panel ${JSON.stringify(panel)} leaves the window`);
    const rows = await runTableGeometry(p);
    assert.deepEqual(rows.map((r) => r.cells[0].text), figureKeys(fixture.run));
    for (const row of rows) {
      assert.deepEqual(row.cells.map((c) => c.tag), ['DT', 'DD'], `${row.cells[0].text}: a key and a value`);
      for (const c of row.cells) {
        const what = `${row.cells[0].text}: ${c.tag === 'DT' ? 'key' : 'value'} "${c.text}" ${show(c.box)}`;
        assert.ok(c.text.length > 0 && c.lines.length > 0, `${what} shows no text`);
        assert.ok(within(c.box, row.box), `${what} leaves its row ${show(row.box)}`);
        for (const line of c.lines) assert.ok(within(line, c.box), `${what}: a line ${show(line)} leaves its cell`);
        for (const clip of c.clips) assert.ok(within(c.box, clip), `${what} is cut off by ${clip.name} ${show(clip)}`);
      }
    }
    for (let i = 1; i < rows.length; ++i) {
      assert.ok(rows[i].box.top >= rows[i - 1].box.bottom - 0.5,
        `row "${rows[i].cells[0].text}" ${show(rows[i].box)} overlaps "${rows[i - 1].cells[0].text}" ${show(rows[i - 1].box)}`);
    }

    // The 3-D view keeps most of the page, and both charts lie inside it, whole.
    const room = await p.evaluate(() => {
      const r = (el) => el.getBoundingClientRect();
      const view = document.getElementById('view'), canvas = view.querySelector('canvas');
      return { view: r(view), viewSize: [view.clientWidth, view.clientHeight], canvas: [canvas.clientWidth, canvas.clientHeight],
               charts: [...document.querySelectorAll('#charts svg')].map((s) => r(s)) };
    });
    assert.ok(room.view.width >= 0.6 * width && room.view.height >= 0.5 * height,
      `the 3-D view is ${room.view.width}x${room.view.height}`);
    assert.deepEqual(room.canvas, room.viewSize, 'the canvas fills the view');
    assert.equal(room.charts.length, 2);
    for (const c of room.charts) {
      assert.ok(c.width >= 300 && c.height >= 200 && c.right <= width && c.bottom <= height, `a chart at ${show(c)}`);
    }
    await p.close();
  });
}

test('a plan over two batteries shows each sortie in its own colour, its NBVs numbered in it', async () => {
  const sortiesUrl = pathToFileURL(resolve(dir, 'sorties', 'report.html')).href;
  const p = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const seen = watch(p);
  await p.goto(sortiesUrl, { waitUntil: 'load' });
  await p.waitForFunction(() => window.nbvReport?.ready === true, null, { timeout: 20000 });
  await p.waitForTimeout(300);
  await p.screenshot({ path: join(dir, 'report-sorties.png') });
  assert.deepEqual(seen.errors, []);
  const layers = await p.locator('#layers input').evaluateAll((xs) => xs.map((x) => x.dataset.layer));
  assert.deepEqual(layers, ['cloud', 'colliders', 'particles', 'gain', 'nbvs', 'sortie-1', 'sortie-2', 'trajectory', 'truth']);
  const colours = await p.locator('#layers .layer').evaluateAll((rows) => rows
    .filter((r) => r.querySelector('input').dataset.layer.startsWith('sortie-'))
    .map((r) => getComputedStyle(r.querySelector('.swatch')).backgroundColor));
  assert.equal(new Set(colours).size, 2, `sortie colours ${colours}`);
  assert.deepEqual(await p.locator('.route-label').allTextContents(), ['start', 'S1·1.', 'S2·1.', 'S2·2.']);
  await p.close();
});
