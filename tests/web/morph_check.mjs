// The page's rig path (web/src/avatar_view.js) on a hand-made Topology: a square of 4
// positions facing the camera and one morph target whose sparse int16 deltas
// (MorphDelta: 2000 units x 1e-4 m = +0.2 m in x) move the whole square out of the centre
// to the right. Weight 0 shows it in the centre, weight 1 moves it right (the canvas's right
// strip covered, the left one not: a flipped delta would cover the left), 0 brings it back: the deltas are
// read (little-endian int16 times scale_m), scattered to the export vertices and driven by
// Pose.expression_weights' order. Both ways the page renders are checked: three.js's
// morph targets (render 'gpu') and the CPU's sparse deltas (render 'software', which
// headless Chromium would pick by itself).
import { check } from './harness.mjs';

export async function checkMorphTargets(browser, url, render) {
  const page = await browser.newPage();
  await page.setViewport({ width: 320, height: 240 });
  await page.goto(`${url}/api/config`);  // any page of the daemon's origin, for the imports
  await page.setContent(`<!doctype html><script type="importmap">{ "imports": { "three": "/assets/three.module.js" } }</script>
    <canvas id="c" style="width:320px;height:240px"></canvas>
    <script type="module">
      import { AvatarView } from '/assets/avatar_view.js';
      window.__hc = { errors: [], latency: { camera_ms: [], mesh_ms: [] } };
      const view = new AvatarView(document.getElementById('c'), { renderFps: 60, render: '${render}' });
      const s = 0.1;  // a 20 cm square at z = 0
      const deltas = new Uint8Array(4 * 6);
      const dv = new DataView(deltas.buffer);
      for (let p = 0; p < 4; ++p) dv.setInt16(6 * p, 2000, true);  // +0.2 m in x each
      view.setTopology({
        num_positions: 4, position_index: [0, 1, 2, 3], uvs: [0, 0, 1, 0, 1, 1, 0, 1],
        sub_meshes: [{ material: 'm', indices: [0, 1, 2, 0, 2, 3], textured: false, base_color: [1, 1, 1, 1], double_sided: true }],
        morph_target_names: ['jawOpen'], landmark_positions: [],
        base_positions: [-s, -s, 0, s, -s, 0, s, s, 0, -s, s, 0],
        expression_basis: { targets: [{ position: [0, 1, 2, 3], deltas, scale_m: 1e-4 }] },
      }, 'synthetic');
      window.view = view;
    </script>`);
  await page.waitForFunction(() => window.view && window.view.state.morphTargets === 1, { timeout: 30000 });
  check(await page.evaluate(() => window.view.state.render) === render, `the view renders the '${render}' way when asked to`);
  const coverageAt = (w) => page.evaluate(async (weight) => {
    const before = window.view.lastRender;
    window.view.setExpression([weight]);
    // Until the page has drawn a frame since (the drawing buffer is kept for reading).
    while (window.view.lastRender === before) await new Promise((r) => requestAnimationFrame(r));
    const v = window.view;
    return { centre: v.centreCoverage(), left: v.regionCoverage(0.05, 0.4, 0.2, 0.2), right: v.regionCoverage(0.75, 0.4, 0.2, 0.2) };
  }, w);
  const neutral = await coverageAt(0);
  const moved = await coverageAt(1);
  const back = await coverageAt(0);
  const pc = (f) => `${(100 * f).toFixed(0)} %`;
  check(neutral.centre > 0.9 && moved.centre < 0.05 && back.centre > 0.9,
        `${render}: a morph target's int16 deltas move the mesh (centre covered ${pc(neutral.centre)} -> ${pc(moved.centre)} at weight 1 -> ${pc(back.centre)} at 0)`);
  check(moved.right > 0.9 && moved.left < 0.05 && neutral.right < 0.05,
        `${render}: ... to the right, by the delta's sign (right strip ${pc(neutral.right)} -> ${pc(moved.right)}, left strip ${pc(moved.left)} at weight 1)`);
  // Two mesh versions whose frames the GPU reports done in the opposite order (polls of
  // fences can see them so): the view keeps reporting the newer one.
  const reported = await page.evaluate(async () => {
    const v = window.view, done = [], real = v.whenDrawn;
    v.whenDrawn = (f) => done.push(f);
    const positions = (dx) => { const p = new Float32Array(v.base); for (let i = 0; i < p.length; i += 3) p[i] += dx; return new Uint8Array(p.buffer); };
    const drawn = async (n) => { while (done.length < n) await new Promise((r) => requestAnimationFrame(r)); };
    await v.setMesh({ version: 2, encoding: 1, positions: positions(0.01), ready_unix_us: 0 });
    await drawn(1);
    await v.setMesh({ version: 3, encoding: 1, positions: positions(0.02), ready_unix_us: 0 });
    await drawn(2);
    v.whenDrawn = real;
    done[1]();
    done[0]();
    return { rendered: v.state.renderedMeshVersion, applied: v.state.meshVersion };
  });
  check(reported.rendered === 3 && reported.applied === 3,
        `${render}: a version's frame reported done after a newer one's leaves the newer shown (rendered v${reported.rendered} of v${reported.applied})`);
  // A texture of the session, then the next session's topology: the first session's
  // texture leaves the GPU (three.js frees nothing by itself; a kiosk has hundreds a day).
  const textures = await page.evaluate(async () => {
    const v = window.view;
    const c = new OffscreenCanvas(8, 8);
    c.getContext('2d').fillRect(0, 0, 8, 8);
    const png = new Uint8Array(await (await c.convertToBlob({ type: 'image/png' })).arrayBuffer());
    v.addTextureChunk({ material: 'm', version: 1, offset: 0, data: png, last: true, total_size: png.length, mime: 'image/png' });
    const drawn = async (f) => { while (!f()) await new Promise((r) => requestAnimationFrame(r)); };
    await drawn(() => v.state.textureVersion === 1);
    await drawn(() => v.renderer.info.memory.textures >= 1);
    const withTexture = v.renderer.info.memory.textures;
    v.setTopology(v.topology, 'the next session');
    const before = v.lastRender;
    await drawn(() => v.lastRender !== before);
    return { withTexture, after: v.renderer.info.memory.textures };
  });
  check(textures.withTexture >= 1 && textures.after === textures.withTexture - 1,
        `${render}: a new session frees the last one's texture (GPU textures ${textures.withTexture} -> ${textures.after})`);
  await page.close();
}
