// What the viewer's benchmarks and screenshot scripts share: `dasray serve ARGS --port 0` and a
// headless Debian chromium (playwright-core from tests/e2e, where `npm ci` installs it).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

// Resolves {server, url, browser} once the server printed its URL.
export async function startSession(dasray, serveArgs) {
  const require = createRequire(path.join(here, '..', 'tests', 'e2e', 'package.json'));
  const { chromium } = require('playwright-core');
  const server = spawn(dasray, ['serve', ...serveArgs, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => { out += d; const m = out.match(/(http:\/\/\S+)/); if (m) resolve(m[1]); });
    server.on('exit', (c) => reject(new Error(`server exited ${c}`)));
  });
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update'] });
  return { server, url, browser };
}

export async function endSession({ server, browser }) {
  await browser.close();
  server.kill('SIGTERM');
}
