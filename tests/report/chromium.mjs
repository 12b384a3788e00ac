// Debian's chromium through playwright-core (from web/node_modules), with no network of its
// own: no first-run, sync, component or background requests.
import { existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const webDir = resolve(dirname(fileURLToPath(import.meta.url)), '../../web');
export const chromiumPath = process.env.NBV_CHROMIUM || '/usr/bin/chromium';

export async function launchChromium() {
  if (!existsSync(chromiumPath)) throw new Error(`${chromiumPath} not found: run scripts/install-deps.sh`);
  const { chromium } = createRequire(join(webDir, 'package.json'))('playwright-core');
  return chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    // Scrollbars take their width as in a desktop browser (the side panel scrolls).
    ignoreDefaultArgs: ['--hide-scrollbars'],
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
}

/** Records console errors, uncaught exceptions and every request the page makes. */
export function watch(page) {
  const log = { errors: [], requests: [] };
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(m.text()); });
  page.on('pageerror', (e) => log.errors.push(String(e)));
  page.on('request', (r) => log.requests.push(r.url()));
  return log;
}
