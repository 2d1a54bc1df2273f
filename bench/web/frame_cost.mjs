// What one frame of the avatar costs the page in each way it can draw (web/src/avatar_view.js:
// 'gpu', three.js's morph targets and multisampling; 'software', what the page picks in
// software WebGL), twice each, alternating: headcastd on the bundled sample, one viewer
// page in front; once it shows a mesh and a texture, its animation loop stops and the
// page times (median of 9, each ending in a 1-pixel readPixels so SwiftShader has drawn):
// a frame as it is, a frame with a new mesh version applied (positions and normals), a
// frame with new expression weights; and the JavaScript alone of applying a version and
// (software) the CPU's morph. A measurement, not a test: it asserts nothing.
// Usage: node bench/web/frame_cost.mjs HEADCASTD [TEXTURE_SIZE=256]
import { closeBrowser, loadPuppeteer, startDaemon, stopDaemon, launch, logPageErrors } from '../../tests/web/harness.mjs';
const puppeteer = loadPuppeteer();
const [headcastd, tex = '256'] = process.argv.slice(2);
let daemon, browser;
try {
  daemon = await startDaemon(headcastd, ['--gone-timeout', '3', '--texture-size', tex]);
  browser = await launch(puppeteer);
  for (const mode of ['gpu', 'software', 'gpu', 'software']) {
    const page = await browser.newPage();
    logPageErrors(page, 'viewer');
    await page.setViewport({ width: 640, height: 480 });
    await page.goto(`${daemon.url}/viewer?render_fps=1&render=${mode}`);
    await page.waitForFunction(() => window.__hc.view && window.__hc.view.state.textureVersion > 0 && window.__hc.view.state.meshVersion > 0, { timeout: 90000, polling: 200 });
    const r = await page.evaluate(async () => {
      const THREE = await import('three');
      const v = window.__hc.view;
      v.renderer.setAnimationLoop(null);
      const gl = v.renderer.getContext();
      const once = (f) => { const t0 = performance.now(); f(); v.renderer.render(v.scene, v.camera); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4)); return performance.now() - t0; };
      const med = (f, n = 9) => { const t = []; for (let i = 0; i < n; ++i) t.push(once(f)); t.sort((a, b) => a - b); return +t[n >> 1].toFixed(1); };
      // Weights like a live face's: a few large, most small but not 0.
      const w = new Array(53).fill(0).map((_, i) => (i % 5 === 0 ? 0.3 : 0.02));
      const out = { render: v.state.render };
      out.frame = med(() => {});
      out.newVersion = med(() => v.applyPositions(v.current));
      out.newExpression = med(() => { w[0] += 0.01; v.setExpression(w); if (v.cpuMorph) v.applyCpuMorph(); });
      // A texture version going up: the skin's image uploaded again (and its mipmaps made).
      const skin = v.mesh.material.find((m) => m.name === 'skin');
      if (skin && skin.map) {
        out.textureSide = skin.map.image.width;
        out.newTexture = med(() => { skin.map.needsUpdate = true; }, 5);
        skin.map.generateMipmaps = false; skin.map.minFilter = THREE.LinearFilter; skin.map.needsUpdate = true;
        once(() => {});
        out.newTextureNoMips = med(() => { skin.map.needsUpdate = true; }, 5);
        const half = await createImageBitmap(skin.map.image, { resizeWidth: skin.map.image.width / 2, resizeHeight: skin.map.image.height / 2 });
        const t512 = new THREE.Texture(half); t512.flipY = false; t512.colorSpace = THREE.SRGBColorSpace; t512.needsUpdate = true;
        const old = skin.map; skin.map = t512; skin.needsUpdate = true; once(() => {});
        out.newTextureHalf = med(() => { t512.needsUpdate = true; }, 5);
        t512.generateMipmaps = false; t512.minFilter = THREE.LinearFilter; t512.needsUpdate = true; once(() => {});
        out.newTextureHalfNoMips = med(() => { t512.needsUpdate = true; }, 5);
        skin.map = old; skin.needsUpdate = true;
      }
      const t0 = performance.now(); for (let i = 0; i < 10; ++i) v.applyPositions(v.current); out.applyPositionsJs = +((performance.now() - t0) / 10).toFixed(1);
      if (v.cpuMorph) { const t1 = performance.now(); for (let i = 0; i < 10; ++i) v.applyCpuMorph(); out.cpuMorphJs = +((performance.now() - t1) / 10).toFixed(1); }
      return out;
    });
    console.log(JSON.stringify(r));
    await page.close();
  }
} finally {
  if (browser) await closeBrowser(browser);
  await stopDaemon(daemon);
}
