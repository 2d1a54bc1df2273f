// What the browser tests share: headcastd started as a user starts it (on the bundled
// sample unless told otherwise, --http on a free port), Debian's Chromium headless with
// WebGL through SwiftShader, driven by puppeteer-core from web/node_modules, and waits on
// conditions with generous deadlines (never fixed sleeps).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import fs from 'node:fs';

const here = path.dirname(new URL(import.meta.url).pathname);
const require = createRequire(path.join(here, '../../web/package.json'));

export function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
  throw new Error(message);
}
export function check(ok, message) { if (!ok) fail(message); console.log(`ok: ${message}`); }

// Exit code 77 is CTest's SKIP_RETURN_CODE here: the tool is missing, not the feature broken.
export function skip(why) { console.log(`SKIP: ${why}`); process.exit(77); }

export function loadPuppeteer() {
  try { return require('puppeteer-core'); } catch { skip('puppeteer-core is not installed: run `PUPPETEER_SKIP_DOWNLOAD=1 npm ci --prefix web`'); }
}

export const chromium = process.env.HEADCAST_CHROMIUM || '/usr/bin/chromium';

// Starts headcastd; resolves once its pages are served, with { url, proc, log() }.
export function startDaemon(headcastd, args, { timeoutMs = 60000 } = {}) {
  return new Promise((resolve, reject) => {
    const proc = spawn(headcastd, ['--listen', '127.0.0.1:0', '--http', '127.0.0.1:0', ...args], { stdio: ['ignore', 'ignore', 'pipe'] });
    let log = '';
    const timer = setTimeout(() => reject(new Error(`headcastd did not serve pages within ${timeoutMs / 1000} s:\n${log}`)), timeoutMs);
    proc.stderr.on('data', (d) => {
      log += d.toString();
      const m = /pages on (https?):\/\/[^:]+:(\d+)\//.exec(log);
      if (m && !proc.url) {
        proc.url = `${m[1]}://127.0.0.1:${m[2]}`;
        clearTimeout(timer);
        resolve({ url: proc.url, proc, log: () => log });
      }
    });
    proc.on('exit', (code) => { clearTimeout(timer); if (!proc.url) reject(new Error(`headcastd exited (${code}):\n${log}`)); });
  });
}

export function stopDaemon(d) {
  if (!d) return Promise.resolve();
  if (d.proc.exitCode !== null || d.proc.signalCode !== null)
    fail(`headcastd died during the test (${d.proc.signalCode || 'exit ' + d.proc.exitCode})`);
  return new Promise((resolve) => {
    const hard = setTimeout(() => d.proc.kill('SIGKILL'), 15000);  // SIGTERM finishes the live session first
    d.proc.on('exit', () => { clearTimeout(hard); resolve(); });
    d.proc.kill('SIGTERM');
  });
}

export async function launch(puppeteer, extraArgs = []) {
  if (!fs.existsSync(chromium)) skip(`no Chromium at ${chromium} (scripts/setup.sh installs Debian's chromium)`);
  return puppeteer.launch({
    executablePath: chromium,
    headless: true,
    protocolTimeout: 90000,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
           '--disable-dev-shm-usage', '--autoplay-policy=no-user-gesture-required', ...extraArgs],
  });
}

// Chromium with a fake camera sometimes never answers the close; give it 10 s, then kill it.
export async function closeBrowser(browser) {
  const proc = browser.process();
  const timer = new Promise((r) => setTimeout(() => r('timeout'), 10000));
  if ((await Promise.race([browser.close().then(() => 'closed'), timer])) !== 'closed' && proc) proc.kill('SIGKILL');
}

// Waits until fn (run in the page) returns a truthy value; fails naming `what`.
export async function waitFor(page, what, fn, arg, timeoutMs = 45000) {
  try {
    const h = await page.waitForFunction(fn, { timeout: timeoutMs, polling: 100 }, arg);
    return await h.jsonValue();
  } catch (e) {
    const state = await page.evaluate(() => JSON.stringify({ errors: window.__hc && window.__hc.errors, camera: window.__hc && window.__hc.camera,
      view: window.__hc && window.__hc.view && window.__hc.view.state, slots: window.__hc && window.__hc.slots, push: window.__hc && window.__hc.push,
      visibility: document.visibilityState, status: window.__hc && window.__hc.status && { state: window.__hc.status.state, mesh: window.__hc.status.mesh_version },
      waitingToDraw: Boolean(window.__hc && window.__hc.view && window.__hc.view.pendingRender) })).catch(() => '?');
    fail(`${what}: not within ${timeoutMs / 1000} s (${e.message.split('\n')[0]}); page state ${state}`);
  }
}

export function logPageErrors(page, name) {
  page.on('pageerror', (e) => console.error(`${name} page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') console.error(`${name} console: ${m.text()}`); });
}

export function summary(values) {
  if (!values || values.length === 0) return null;
  const v = [...values].sort((a, b) => a - b);
  const q = (p) => v[Math.min(v.length - 1, Math.floor(p * v.length))];
  return { n: v.length, p50_ms: +q(0.5).toFixed(1), p95_ms: +q(0.95).toFixed(1), max_ms: +v[v.length - 1].toFixed(1) };
}
