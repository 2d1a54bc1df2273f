// The kiosk page and the viewer in headless Chromium against headcastd on the bundled
// sample (a rendered head turning +-40 degrees): the camera shows with its landmarks, the
// three slot pictures fill, the avatar canvas shows a head, a new mesh version changes the
// rendered vertices, the GLB is offered at the session's end; a viewer that joins late gets
// the current avatar at once and follows the session to its end.
// The daemon runs with --token-file (one daemon for all, to keep the test short): the
// pages ask for the token and no data flows without it; a wrong one shows the daemon's
// "wrong token" and nothing arrives; the right one, typed into the form, lets it all through
// (so the check is not simply always refusing). The plain GET calls answer 401 likewise.
// Usage: node kiosk_viewer_test.mjs HEADCASTD WORK_DIR  (HEADCAST_SCREENSHOTS=DIR: page pictures;
// HEADCAST_WEB_METRICS=FILE: the latencies measured, as JSON)
import { closeBrowser, loadPuppeteer, startDaemon, stopDaemon, launch, waitFor, check, logPageErrors, summary } from './harness.mjs';
import { checkMorphTargets } from './morph_check.mjs';
import fs from 'node:fs';
import path from 'node:path';

const puppeteer = loadPuppeteer();
const [headcastd, work] = process.argv.slice(2);
fs.mkdirSync(work, { recursive: true });
const tokenFile = path.join(work, 'token');
const token = 'the-right-token';
fs.writeFileSync(tokenFile, `${token}\n`);
const shots = process.env.HEADCAST_SCREENSHOTS;
// Chromium draws WebGL in software here (SwiftShader, 2 shared cores): the turning head is
// redrawn 4 times a second, so that the daemon keeps its CPU; new versions draw at once.
// HEADCAST_WEB_RENDER_FPS=0 measures the pages' own default (10 in software WebGL).
const renderFps = Number(process.env.HEADCAST_WEB_RENDER_FPS ?? 4);
let daemon, browser;
try {
  // --gone-timeout 3 (default 2): a session survives tracking that stalls on a loaded
  // machine, and still ends in the sample's 4 s of empty room.
  // For measurements: HEADCAST_WEB_TEXTURE_SIZE (the booth's is the default 2048; 256 keeps
  // CI fast), HEADCAST_WEB_DAEMON_ARGS (more flags, space-separated) and
  // HEADCAST_WEB_PAGE_QUERY (added to both pages' query, e.g. render=gpu).
  const textureSize = process.env.HEADCAST_WEB_TEXTURE_SIZE || '256';
  const pageQuery = process.env.HEADCAST_WEB_PAGE_QUERY ? `&${process.env.HEADCAST_WEB_PAGE_QUERY}` : '';
  const extra = (process.env.HEADCAST_WEB_DAEMON_ARGS || '').split(' ').filter(Boolean);
  daemon = await startDaemon(headcastd, ['--texture-size', textureSize, '--token-file', tokenFile, '--gone-timeout', '3', ...extra]);
  browser = await launch(puppeteer);
  await checkMorphTargets(browser, daemon.url, 'gpu');
  await checkMorphTargets(browser, daemon.url, 'software');

  // A wrong token: the daemon's reason, and no update.
  const wrong = await browser.newPage();
  logPageErrors(wrong, 'wrong token');
  await wrong.evaluateOnNewDocument(() => sessionStorage.setItem('headcast.token', 'a-wrong-token'));
  await wrong.goto(`${daemon.url}/viewer`);
  const error = await waitFor(wrong, 'a wrong token shows an error', () => !document.getElementById('error').hidden && document.getElementById('error').textContent);
  check(/wrong token/.test(error), `a wrong token says so: "${error}"`);
  const received = await wrong.evaluate(() => ({ updates: window.__hc.updates || 0, mesh: window.__hc.view.state.meshVersion }));
  check(received.updates === 0 && received.mesh === 0, 'with a wrong token no avatar update arrives');
  await wrong.close();
  const glb = await fetch(`${daemon.url}/api/avatar.glb`);
  check(glb.status === 401 && /missing/.test(await glb.text()), 'GET /api/avatar.glb without a token is 401');
  const bad = await fetch(`${daemon.url}/api/slot.jpg?session=x&slot=0`, { headers: { Authorization: 'Bearer nope' } });
  check(bad.status === 401 && /wrong token/.test(await bad.text()), 'GET /api/slot.jpg with a wrong token is 401');

  // No token: the kiosk asks for it and receives nothing; then the right one is typed in.
  const kiosk = await browser.newPage();
  logPageErrors(kiosk, 'kiosk');
  await kiosk.setViewport({ width: 1280, height: 720 });
  await kiosk.goto(`${daemon.url}/?render_fps=${renderFps}${pageQuery}`);
  await waitFor(kiosk, 'the kiosk asks for the token', () => !document.getElementById('token-form').hidden);
  const nothing = await kiosk.evaluate(() => ({ frames: window.__hc.camera.frames, updates: window.__hc.updates || 0 }));
  check(nothing.frames === 0 && nothing.updates === 0, 'without a token the kiosk asks for it and receives nothing');
  await kiosk.type('#token-input', token);
  await kiosk.click('#token-form button');

  await waitFor(kiosk, 'the camera shows frames with landmarks', () => window.__hc.camera && window.__hc.camera.landmarkFrames >= 5);
  // What the screen shows, not what a context reads back: the camera canvas belongs to the
  // page's camera worker (an OffscreenCanvas) where the browser has one, so a screenshot of
  // the canvas is decoded in the page and its lit pixels counted. Read until it shows one
  // (once in ~15 runs a read came back blank while frames were being drawn; a camera that
  // shows nothing still fails here, after 45 s). The sample's room is lit nearly everywhere
  // (~100 %); the landmarks and the pose line over a black canvas light ~5 %.
  const cameraBox = await (await kiosk.$('#camera')).boundingBox();
  let lit = 0;
  for (const until = Date.now() + 45000; lit <= 0.5 && Date.now() < until;) {
    const png = await kiosk.screenshot({ clip: cameraBox, encoding: 'base64' });
    lit = await kiosk.evaluate(async (b64) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
      const c = new OffscreenCanvas(bitmap.width, bitmap.height), ctx = c.getContext('2d');
      ctx.drawImage(bitmap, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 60) ++n;
      return n / (c.width * c.height);
    }, png);
    if (lit <= 0.5) await new Promise((r) => setTimeout(r, 250));
  }
  const inWorker = await kiosk.evaluate(() => window.__hc.camera.worker);
  console.log(`the camera is drawn ${inWorker ? 'by its worker (OffscreenCanvas)' : 'on the page\'s thread'}`);
  check(lit > 0.5, `the camera canvas shows a picture (${(100 * lit).toFixed(1)} % lit pixels)`);

  check(inWorker, 'this Chromium draws the camera in its worker');
  // The page's-thread way (browsers without OffscreenCanvas), the same drawing code.
  const onPage = await browser.newPage();
  logPageErrors(onPage, 'kiosk, camera on the page');
  await onPage.evaluateOnNewDocument((t) => sessionStorage.setItem('headcast.token', t), token);
  await onPage.goto(`${daemon.url}/?camera_thread=page&render_fps=1${pageQuery}`);
  await waitFor(onPage, 'the page\'s-thread camera shows frames with landmarks', () => window.__hc.camera && window.__hc.camera.landmarkFrames >= 5);
  // Read until it shows one, as above (a read of a canvas being drawn can come back blank).
  const pageLit = await waitFor(onPage, 'the page\'s-thread camera canvas shows a picture', () => {
    const c = document.getElementById('camera');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 60) ++n;
    const lit = n / (c.width * c.height);
    return lit > 0.5 && { worker: window.__hc.camera.worker, lit };
  });
  check(!pageLit.worker, `?camera_thread=page draws the camera on the page's thread (${(100 * pageLit.lit).toFixed(1)} % lit)`);
  await onPage.close();
  await kiosk.bringToFront();

  const first = await waitFor(kiosk, 'a first mesh version is rendered', () => window.__hc.view.state.renderedMeshVersion >= 1 && window.__hc.view.state);
  const session = first.session, v1 = first.renderedMeshVersion;
  const coverage = await kiosk.evaluate(() => window.__hc.view.centreCoverage());
  check(coverage > 0.5, `the avatar canvas shows a head in its centre (${(100 * coverage).toFixed(0)} % of the centre differs from the background)`);
  const baseHash = await kiosk.evaluate(() => { const b = window.__hc.view.base; let h = 0; for (let i = 0; i < b.length; i += 97) h = (h * 31 + Math.round(b[i] * 1e5)) | 0; return h; });
  check(first.renderedVertexHash !== baseHash, 'the rendered vertices are the version\'s, not the neutral base head');
  if (Number(textureSize) > 0) {
    const shown = await waitFor(kiosk, 'a texture version is on the avatar\'s skin', () => {
      const v = window.__hc.view, skin = v.mesh && v.mesh.material.find((m) => m.name === 'skin');
      return v.state.textureVersion >= 1 && skin && skin.map && skin.map.image && { width: skin.map.image.width, software: v.software };
    });
    const expected = shown.software ? Math.min(Number(textureSize), 512) : Number(textureSize);
    check(shown.width === expected, `the skin shows the daemon's texture at ${shown.width} texels (expected ${expected}${shown.software ? ', software WebGL shows at most 512' : ''})`);
  }

  // The viewer joins late (pinned to this session): the current avatar at once, then
  // every update to the session's end.
  const viewer = await browser.newPage();
  logPageErrors(viewer, 'viewer');
  await viewer.setViewport({ width: 640, height: 480 });
  await viewer.evaluateOnNewDocument((t) => sessionStorage.setItem('headcast.token', t), token);
  await viewer.goto(`${daemon.url}/viewer?session=${encodeURIComponent(session)}&render_fps=${renderFps}${pageQuery}`);
  const joined = await waitFor(viewer, 'the late viewer shows the current avatar', () => window.__hc.view && window.__hc.view.state.renderedMeshVersion >= 1 && window.__hc.view.state);
  check(joined.session === session && joined.renderedMeshVersion >= v1, `the late viewer starts at the current version (${joined.renderedMeshVersion} >= ${v1})`);

  // Two versions of one session drawn one after the other on the kiosk (which follows the
  // kiosk through its sessions): the second changed the vertices drawn.
  await kiosk.bringToFront();  // a background tab gets no animation frames: nothing is drawn
  const pair = await waitFor(kiosk, 'a newer mesh version of a session is rendered', () => {
    const h = window.__hc.renderedHistory || [];
    for (let i = 1; i < h.length; ++i) if (h[i].session === h[i - 1].session && h[i].version > h[i - 1].version) return [h[i - 1], h[i]];
    return null;
  }, undefined, 90000);
  check(pair[1].hash !== pair[0].hash, `mesh version ${pair[1].version} changed the rendered vertices of version ${pair[0].version}`);

  const filledIn = await waitFor(kiosk, 'the three slot pictures fill', () => window.__hc.slotsFilledIn && window.__hc.slotsFilledIn[0], undefined, 60000);
  // The slot events arrive before the pictures have loaded: wait for all three images to
  // have decoded (naturalWidth > 0), then check their size.
  const slotsLoaded = await waitFor(kiosk, 'the three slot pictures load', () => {
    const w = [0, 1, 2].map((i) => { const img = document.querySelector(`#slot-${i} img`); return img && img.complete ? img.naturalWidth : 0; });
    return w.every((x) => x > 0) && w;
  }, undefined, 30000);
  check(slotsLoaded.every((w) => w === 160), `the slot pictures of session ${filledIn} are the daemon's 160 px slot frames (${slotsLoaded})`);
  if (shots) { fs.mkdirSync(shots, { recursive: true }); await kiosk.screenshot({ path: path.join(shots, 'kiosk.png') }); }

  const ended = await waitFor(viewer, 'the viewer follows the session to its end', () => window.__hc.ended && window.__hc.ended, undefined, 60000);
  check(ended.code === 1000, `the viewer's stream ended OK after the session (${ended.text})`);
  await viewer.bringToFront();  // drawn only in the front tab
  await waitFor(viewer, 'the viewer draws the final version', () => window.__hc.view.state.renderedMeshVersion === window.__hc.status.mesh_version);
  const final = await viewer.evaluate(() => ({ state: window.__hc.status.state, mesh: window.__hc.status.mesh_version, shown: window.__hc.view.state.renderedMeshVersion }));
  check(final.state === 2 && final.shown === final.mesh, `the viewer shows the finished session's final mesh (v${final.shown} of v${final.mesh})`);
  if (shots) await viewer.screenshot({ path: path.join(shots, 'viewer.png') });

  const ready = await waitFor(kiosk, 'the kiosk offers the finished avatar', (id) => (window.__hc.readyHistory || []).find((r) => r.session === id), session, 30000);
  check(ready.bytes > 100000, `"your avatar is ready" offered ${ready.bytes} bytes for session ${session}`);
  if (shots) await kiosk.screenshot({ path: path.join(shots, 'kiosk-ready.png') });
  const magic = await kiosk.evaluate(async () => {
    const a = document.getElementById('download');
    if (!a.href) return '';
    const b = await (await fetch(a.href)).arrayBuffer();
    return String.fromCharCode(...new Uint8Array(b, 0, 4));
  });
  check(magic === 'glTF', `the download is a GLB (magic '${magic}')`);

  const k = await kiosk.evaluate(() => window.__hc.latency);
  const v = await viewer.evaluate(() => window.__hc.latency);
  const metrics = {
    camera_to_kiosk: summary(k.camera_ms),
    // The same frames' messages arriving in the page (its camera worker): the rest is decoding and drawing.
    camera_to_kiosk_arrived: summary(k.camera_arrived_ms || []),
    mesh_ready_to_rendered_kiosk: summary(k.mesh_ms),
    // The viewer is a background tab while the session runs (no animation frames), so its
    // "rendered" is not measured here (bench/web/viewer_latency.mjs does); the message
    // arriving and its positions applied (decoded, normals) are.
    mesh_ready_to_arrived_viewer: summary(v.mesh_arrived_ms || []),
    mesh_ready_to_applied_viewer: summary(v.mesh_applied_ms || []),
  };
  console.log(`measured: ${JSON.stringify(metrics)}`);
  if (process.env.HEADCAST_WEB_METRICS) fs.writeFileSync(process.env.HEADCAST_WEB_METRICS, JSON.stringify(metrics, null, 2));

  // A camera worker that fails (here: a start message whose canvas is not one, so the
  // worker throws): the page says so, and the camera goes on, drawn on the page's thread.
  const broken = await browser.newPage();
  await broken.evaluateOnNewDocument((t) => sessionStorage.setItem('headcast.token', t), token);
  await broken.goto(`${daemon.url}/?render_fps=1${pageQuery}`);
  await waitFor(broken, 'a kiosk draws camera frames in its worker', () => window.__hc.camera && window.__hc.camera.worker && window.__hc.camera.frames >= 3);
  // First a call that ends (as on a daemon's restart): the page reconnects, in the worker.
  const callBefore = await broken.evaluate(() => { window.__hc.framesAtStop = window.__hc.camera.frames; window.__hc.cameraView.worker.postMessage({ type: 'stop' }); return window.__hc.cameraView.callId; });
  const resumed = await waitFor(broken, 'the worker\'s camera resumes after its call ended', (before) => {
    const v = window.__hc.cameraView, c = window.__hc.camera;
    return v.callId > before && c.worker && c.frames >= window.__hc.framesAtStop + 3 && { callId: v.callId };
  }, callBefore);
  check(resumed.callId === callBefore + 1, `after its call ended the kiosk's camera reconnected once, in its worker (call ${callBefore} -> ${resumed.callId})`);
  await broken.evaluate(() => window.__hc.cameraView.worker.postMessage({ type: 'start', id: -1, canvas: {} }));
  const recovered = await waitFor(broken, 'the camera goes on on the page\'s thread after its worker failed', () => {
    const c = window.__hc.camera;
    if (c.worker) return false;
    if (window.__hc.framesAtFailure === undefined) window.__hc.framesAtFailure = c.frames;
    return c.frames >= window.__hc.framesAtFailure + 3 && { errors: window.__hc.errors, onPage: Boolean(document.getElementById('camera').getContext('2d')) };  // a transferred canvas would throw
  });
  check(recovered.errors.some((e) => /camera worker failed/.test(e)) && recovered.onPage,
        `a failed camera worker is reported ("${recovered.errors.find((e) => /camera worker/.test(e))}") and the camera is drawn on the page from then on`);
  await broken.close();
} finally {
  if (browser) await closeBrowser(browser);
  await stopDaemon(daemon);
}
process.exit(process.exitCode ?? 0);
