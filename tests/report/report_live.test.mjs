// The live view in headless Chromium: the page served on 127.0.0.1 picks up new data.
//   node tests/report/report_live.test.mjs path/to/make_report_fixture
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { test, after } from 'node:test';
import { launchChromium, watch } from './chromium.mjs';

const fixture = process.argv[2];
if (!fixture) throw new Error('usage: report_live.test.mjs path/to/make_report_fixture');

const server = spawn(fixture, ['--serve', '30'], { stdio: ['pipe', 'pipe', 'inherit'] });
let browser;
after(async () => {
  await browser?.close();
  server.kill();
});

test('the live page follows the mission, talking to loopback only', async () => {
  let url;
  for await (const line of createInterface({ input: server.stdout })) {  // past the log lines
    if (/^http:\/\/127\.0\.0\.1:\d+\/$/.test(line)) { url = line; break; }
  }
  assert.ok(url, 'the fixture printed no loopback URL');
  browser = await launchChromium();
  const page = await browser.newPage({ viewport: { width: 1200, height: 800 } });
  const log = watch(page);
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.nbvReport?.ready === true, null, { timeout: 20000 });
  assert.equal(await page.evaluate(() => window.nbvReport.nbvs.length), 0);
  // Now the server adds one NBV a second; the page polls every second.
  server.stdin.write('go\n');
  await page.waitForFunction(() => window.nbvReport.nbvs.length === 3, null, { timeout: 15000 });
  assert.equal(await page.locator('.nbv-label').count(), 3);
  assert.equal(await page.locator('#nbv-table .nbv-row').count(), 3);
  assert.match(await page.locator('#status').textContent(), /^live · update \d+$/);
  assert.deepEqual(log.errors, []);
  const elsewhere = log.requests.filter((r) => !r.startsWith(url));
  assert.deepEqual(elsewhere, []);
  assert.ok(log.requests.filter((r) => r.endsWith('/data.json')).length >= 2);
});
