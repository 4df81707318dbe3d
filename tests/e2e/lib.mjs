// Shared by the dasray serve tests: arguments, skipping, starting and stopping the server.
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

export const SKIP = 77;  // ctest SKIP_RETURN_CODE

export function args() {
  const a = process.argv.slice(2);
  const get = (name, fallback) => { const i = a.indexOf(name); return i >= 0 ? a[i + 1] : fallback; };
  const out = get('--out', path.resolve('e2e-output'));
  mkdirSync(out, { recursive: true });
  return { dasray: get('--dasray', 'dasray'), out, chromium: get('--chromium', '/usr/bin/chromium') };
}

export function skip(why) {
  console.log(`SKIP: ${why}`);
  process.exit(SKIP);
}

// Imports an npm test dependency, or skips the test when `npm ci` has not been run here.
export async function need(name) {
  const require = createRequire(import.meta.url);
  try {
    return await import(require.resolve(name));
  } catch {
    return skip(`${name} is not installed: run 'npm ci' in tests/e2e (scripts/install-e2e-deps.sh does)`);
  }
}

export function needChromium(executable) {
  if (!existsSync(executable)) skip(`${executable} not found: apt-get install chromium (scripts/install-e2e-deps.sh)`);
}

// Starts `dasray serve ARGS --port 0` and resolves once it prints its URL.
export function startServer(dasray, serveArgs) {
  return new Promise((resolve, reject) => {
    const proc = spawn(dasray, ['serve', ...serveArgs, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${err}`)), 60000);
    proc.stderr.on('data', (d) => { err += d; });
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/dasray serve: (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ proc, url: m[1], stderr: () => err }); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`server exited with ${code}: ${err}`)); });
  });
}

// SIGTERM, then the exit code (or throws when it does not exit within `ms`).
export function stopServer(server, ms = 10000) {
  return new Promise((resolve, reject) => {
    if (server.proc.exitCode !== null) return resolve(server.proc.exitCode);
    const timer = setTimeout(() => { server.proc.kill('SIGKILL'); reject(new Error('server ignored SIGTERM')); }, ms);
    server.proc.removeAllListeners('exit');
    server.proc.on('exit', (code) => { clearTimeout(timer); resolve(code); });
    server.proc.kill('SIGTERM');
  });
}

// Debian's chromium, headless, as every browser test launches it.
export function launchChromium(chromium, executablePath) {
  return chromium.launch({
    executablePath, headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--no-first-run'],
  });
}

// Closes the browser, stops the server (checking it exits cleanly) and exits with `code`.
export async function finish(browser, server, code) {
  await browser.close();
  const exit = await stopServer(server);
  check(exit === 0, `the server exits cleanly on SIGTERM (code ${exit})`);
  process.exit(exit === 0 ? code : 1);
}

let failures = 0;
export function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
export const failed = () => failures;
