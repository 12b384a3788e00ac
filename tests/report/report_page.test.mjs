// The report page in a real headless Chromium (Debian's chromium, driven by playwright-core):
//   node tests/report/report_page.test.mjs DIR
// DIR holds report.html and fixture.json (the data embedded in it), written by
// make_report_fixture. Fails loudly when chromium or playwright-core is missing.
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
  const keys = await page.locator('#figures td:first-child').allTextContents();
  for (const k of ['planner', 't95_s', 'compute_ms.nbv']) assert.ok(keys.includes(k), `${k} missing from ${keys}`);
  const layers = await page.locator('#layers input').evaluateAll((xs) => xs.map((x) => x.dataset.layer));
  assert.deepEqual(layers, ['cloud', 'colliders', 'particles', 'gain', 'nbvs', 'route', 'trajectory', 'truth']);
});
