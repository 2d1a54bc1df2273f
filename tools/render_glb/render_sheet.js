#!/usr/bin/env node
// Renders a GLB in headless Chromium with three.js, as a web or VR client would see it,
// at yaw -60, -30, 0, +30, +60 degrees (fixed camera and lights, the head turning), and
// writes the views side by side as one PNG. Prints one JSON report on stdout:
//   {"errors": [...], "meshes", "morphTargets", "materials": [...], "sheet": PATH,
//    "checks": {...}}   (checks only with --check)
// --check also measures, on the frontal view:
//   mouthChanged / browChanged: fraction of pixels in the mouth's (brows') landmark box
//     that jawOpen = 1 changes;
//   lashMask / lashOpaque: fraction of pixels in the eyes' box that differ from a render
//     without eyelashes, with the eyelashes as loaded (alphaMode MASK: only strands) and
//     drawn without their alpha (opaque cards).
// Exit code 0 when the page loaded and rendered without errors, 1 otherwise, 2 for bad usage.
//
// Needs Chromium (Debian's /usr/bin/chromium; --chromium PATH or $CHROMIUM) and the npm
// packages of web/ (three, puppeteer-core: `npm ci --prefix web`, as scripts/setup.sh does).
// WebGL runs on SwiftShader (CPU), so it needs no GPU or display.
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');

const repo = path.resolve(__dirname, '..', '..');
const webModules = path.join(repo, 'web', 'node_modules');

function usage(msg) {
  if (msg) console.error('render_sheet: ' + msg);
  console.error('usage: render_sheet.js MODEL.glb --out SHEET.png [--check] [--chromium PATH]');
  process.exit(2);
}

const args = process.argv.slice(2);
let glb = null, out = null, check = false, chromium = process.env.CHROMIUM || '/usr/bin/chromium';
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--out') out = args[++i];
  else if (args[i] === '--check') check = true;
  else if (args[i] === '--chromium') chromium = args[++i];
  else if (args[i].startsWith('--')) usage('unknown option ' + args[i]);
  else glb = args[i];
}
if (!glb || !out) usage();
if (!fs.existsSync(glb)) usage(`no such file: ${glb}`);
if (!fs.existsSync(chromium)) usage(`Chromium not found at ${chromium} (install it: scripts/setup.sh)`);
let puppeteer;
try {
  puppeteer = require(path.join(webModules, 'puppeteer-core'));
} catch (e) {
  usage('puppeteer-core is not installed in web/node_modules (run: npm ci --prefix web)');
}

// Only the page, three.js and the model, from 127.0.0.1 on a free port (ES modules do not
// load from file:// URLs).
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary' };
function serve(req, res) {
  const url = decodeURIComponent(req.url.split('?')[0]);
  let file = null;
  if (url === '/' || url === '/page.html') file = path.join(__dirname, 'page.html');
  else if (url === '/model.glb') file = path.resolve(glb);
  else if (url.startsWith('/three/')) {
    file = path.join(webModules, 'three', path.normalize(url.slice('/three/'.length)));
    if (!file.startsWith(path.join(webModules, 'three') + path.sep)) file = null;
  }
  if (!file || !fs.existsSync(file)) {
    res.writeHead(404);
    res.end();
    return;
  }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
}

async function main() {
  const server = http.createServer(serve);
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  const base = `http://127.0.0.1:${server.address().port}`;
  const report = { errors: [] };
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', '--window-size=400,500'],
  });
  try {
    const page = await browser.newPage();
    page.on('pageerror', (e) => report.errors.push('page error: ' + e.message));
    page.on('console', (m) => { if (m.type() === 'error') report.errors.push('console: ' + m.text()); });
    page.on('requestfailed', (r) => report.errors.push('request failed: ' + r.url()));
    page.on('response', (r) => { if (r.status() >= 400) report.errors.push(`HTTP ${r.status()}: ${r.url()}`); });
    await page.goto(base + '/page.html');
    await page.waitForFunction('window.headcastReady === true', { timeout: 20000 });
    Object.assign(report, await page.evaluate(() => window.headcast.load('/model.glb')));
    const png = await page.evaluate(() => window.headcast.sheet([-60, -30, 0, 30, 60]));
    fs.writeFileSync(out, Buffer.from(png.split(',')[1], 'base64'));
    report.sheet = out;
    if (check) {
      report.checks = await page.evaluate(() => {
        const h = window.headcast;
        h.setMorph('jawOpen', 0);
        const closed = h.render(0);
        h.setMorph('jawOpen', 1);
        const open = h.render(0);
        h.setMorph('jawOpen', 0);
        const eyes = h.box(36, 47, 8);
        h.lashes('hidden');
        const none = h.render(0);
        h.lashes('as-loaded');
        const mask = h.render(0);
        h.lashes('opaque');
        const opaque = h.render(0);
        h.lashes('as-loaded');
        return {
          mouthChanged: h.changed(closed, open, h.box(48, 67, 4), 12),
          browChanged: h.changed(closed, open, h.box(17, 26, 4), 12),
          lashMask: h.changed(none, mask, eyes, 12),
          lashOpaque: h.changed(none, opaque, eyes, 12),
        };
      });
    }
  } catch (e) {
    report.errors.push('render_sheet: ' + e.message);
  } finally {
    await browser.close();
    server.close();
  }
  console.log(JSON.stringify(report));
  process.exit(report.errors.length ? 1 : 0);
}

main();
