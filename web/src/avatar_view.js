// The avatar in three.js from the Subscribe stream: the Topology builds the mesh once per
// session (export vertices, UVs, sub-meshes, and the rig's morph targets when the daemon
// sends Topology.expression_basis), every MeshUpdate replaces its positions in place,
// TextureChunks become the materials' maps, Pose.expression_weights drive the morphs.
//
// Without a GPU (a kiosk PC, or headless Chromium in the tests: WebGL through SwiftShader)
// the same frame costs several times what it does on one, so the view renders for that
// ("software" mode, picked from the WebGL renderer's name; `render: 'gpu' | 'software'`
// overrides): no multisampling, and the expression applied on the CPU to the few morph
// targets whose weight is not 0, instead of three.js's vertex shader, which reads all 53
// per vertex (docs/PERFORMANCE.md, "The page in software WebGL": 2.5x cheaper frames).
import * as THREE from 'three';
import { decodePositions } from './positions.js';
import { imageSize } from './image_size.js';

// The WebGL implementation renders on the CPU (SwiftShader, Mesa's llvmpipe/softpipe).
export function isSoftwareWebGL() {
  const c = document.createElement('canvas');
  const gl = c.getContext('webgl2') || c.getContext('webgl');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  const lose = gl.getExtension('WEBGL_lose_context');
  if (lose) lose.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}

// The view options a page's URL picks: '?render=gpu|software' (else auto) and
// '?render_fps=N' (else 0: the view's default).
export function viewOptionsFromUrl() {
  const q = new URLSearchParams(location.search);
  const r = q.get('render');
  return { render: r === 'gpu' || r === 'software' ? r : 'auto', renderFps: Number(q.get('render_fps') || 0) };
}

// A material's texture off the GPU, its decoded image closed.
function disposeMap(m) {
  if (!m.map) return;
  if (m.map.image && m.map.image.close) m.map.image.close();
  m.map.dispose();
}

export class AvatarView {
  // canvas: where to draw; spin: radians per second about the vertical axis (0: still).
  // renderFps caps idle redraws (the turning head; a software-rendered kiosk would spend
  // its CPU there): a new mesh version is drawn at once regardless; by default 30 per
  // second, 10 in software mode. render: 'auto', 'gpu' or 'software' (above).
  constructor(canvas, { spin = 0, background = 0x20242c, xr = false, renderFps = 0, render = 'auto' } = {}) {
    this.software = render === 'software' || (render === 'auto' && isSoftwareWebGL());
    this.renderInterval = 1000 / (renderFps > 0 ? renderFps : this.software ? 10 : 30);
    this.lastRender = 0;
    this.canvas = canvas;
    this.spin = spin;
    this.background = new THREE.Color(background);
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !this.software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 1.5));
    this.renderer.xr.enabled = xr;
    this.scene = new THREE.Scene();
    this.scene.background = this.background;
    this.camera = new THREE.PerspectiveCamera(30, 1, 0.01, 100);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.8);
    key.position.set(0.5, 0.6, 1);
    this.scene.add(key);
    this.turntable = new THREE.Group();  // turns; the lights stay put
    this.pivot = new THREE.Group();      // centres the head on the turntable's axis
    this.turntable.add(this.pivot);
    this.scene.add(this.turntable);
    this.mesh = null;
    this.topology = null;
    this.textures = {};       // material name -> { version, parts: [] }
    this.pendingTextures = new Map();  // material -> { version, bitmap }, decoded, not yet shown
    this.onError = null;
    this.onRendered = null;   // ({ version, ready, hash }) once the first frame that shows a version is done
    this.state = { meshVersion: 0, renderedMeshVersion: 0, renderedVertexHash: 0, textureVersion: 0, vertexHash: 0, morphTargets: 0, render: this.software ? 'software' : 'gpu' };
    this.cpuMorph = null;     // software mode: { targets: [{ position, delta }], weights, dirty }
    this.lastTime = performance.now();
    this.renderer.setAnimationLoop(() => this.frame());
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (w === 0 || h === 0) return;
    if (this.canvas.width !== Math.round(w * this.renderer.getPixelRatio())) this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // A new session's Topology: a new mesh, neutral until its first MeshUpdate.
  setTopology(t, session = '') {
    this.generation = (this.generation || 0) + 1;
    this.state.session = session;
    this.state.renderedMeshVersion = 0;
    if (this.mesh) {
      // Everything of the last session goes, its textures too: three.js frees GPU memory only
      // when told, and a kiosk serves hundreds of sessions a day (3 textures each).
      this.pivot.remove(this.mesh);
      this.mesh.geometry.dispose();
      for (const m of this.mesh.material) {
        disposeMap(m);
        m.dispose();
      }
    }
    this.topology = t;
    this.textures = {};
    for (const p of this.pendingTextures.values()) p.bitmap.close();
    this.pendingTextures.clear();
    this.state.textureVersion = 0;
    const nv = t.position_index.length;
    const base = Float32Array.from(t.base_positions);
    this.base = base;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * nv), 3));
    g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * nv), 3));
    g.setAttribute('uv', new THREE.BufferAttribute(Float32Array.from(t.uvs), 2));
    const indices = [];
    const materials = [];
    for (const sm of t.sub_meshes) {
      g.addGroup(indices.length, sm.indices.length, materials.length);
      for (const i of sm.indices) indices.push(i);
      const c = sm.base_color.length >= 3 ? sm.base_color : [0.8, 0.7, 0.6, 1];
      const m = new THREE.MeshStandardMaterial({ roughness: 0.75, metalness: 0, side: sm.double_sided ? THREE.DoubleSide : THREE.FrontSide });
      m.color.setRGB(c[0], c[1], c[2]);  // linear RGBA, as glTF's baseColorFactor
      if (c.length > 3 && c[3] < 1) { m.transparent = true; m.opacity = c[3]; }
      m.name = sm.material;
      materials.push(m);
    }
    g.setIndex(indices);
    this.cornerPositions = Uint32Array.from(indices, (i) => t.position_index[i]);
    this.addMorphTargets(g, t);
    this.mesh = new THREE.Mesh(g, materials);
    this.mesh.frustumCulled = false;
    this.pivot.add(this.mesh);
    this.applyPositions(base);  // the neutral head until the first version
    this.state.meshVersion = 0;
    // Frame the head: the camera looks down -z at the base head's centre (three.js's own
    // bounding sphere would include every morph target's full extent).
    const s = new THREE.Sphere();
    s.setFromPoints(Array.from({ length: t.num_positions }, (_, i) => new THREE.Vector3(base[3 * i], base[3 * i + 1], base[3 * i + 2])));
    this.pivot.position.set(-s.center.x, -s.center.y, -s.center.z);
    this.camera.position.set(0, 0, s.radius / Math.sin(THREE.MathUtils.degToRad(15)) * 1.1);
    this.camera.lookAt(0, 0, 0);
  }

  // Topology.expression_basis: one sparse int16 MorphDelta per morph target name.
  // Software mode keeps each target sparse, per position, for the CPU (setExpression).
  addMorphTargets(g, t) {
    const basis = t.expression_basis && t.expression_basis.targets;
    this.state.morphTargets = 0;
    this.cpuMorph = null;
    this.morphDictionary = null;
    if (!basis || basis.length === 0) return;
    const pi = t.position_index, n = t.num_positions, nv = pi.length;
    const morphs = [];
    const sparse = [];
    const dict = {};
    basis.forEach((d, k) => {
      const view = new DataView(d.deltas.buffer, d.deltas.byteOffset, d.deltas.byteLength);
      if (d.deltas.byteLength !== 6 * d.position.length) throw new Error(`morph target ${k}: ${d.deltas.byteLength} bytes for ${d.position.length} positions`);
      dict[t.morph_target_names[k] || `target${k}`] = k;
      if (this.software) {
        const position = Uint32Array.from(d.position), delta = new Float32Array(3 * position.length);
        position.forEach((p, j) => {
          if (p >= n) throw new Error(`morph target ${k}: position ${p} out of range`);
          for (let a = 0; a < 3; ++a) delta[3 * j + a] = view.getInt16(6 * j + 2 * a, true) * d.scale_m;
        });
        sparse.push({ position, delta });
        return;
      }
      const per = new Float32Array(3 * n);
      d.position.forEach((p, j) => {
        if (p >= n) throw new Error(`morph target ${k}: position ${p} out of range`);
        for (let a = 0; a < 3; ++a) per[3 * p + a] = view.getInt16(6 * j + 2 * a, true) * d.scale_m;
      });
      const out = new Float32Array(3 * nv);
      for (let v = 0; v < nv; ++v) { const q = 3 * pi[v]; out[3 * v] = per[q]; out[3 * v + 1] = per[q + 1]; out[3 * v + 2] = per[q + 2]; }
      morphs.push(new THREE.BufferAttribute(out, 3));
    });
    this.morphDictionary = dict;
    this.state.morphTargets = basis.length;
    if (this.software) {
      this.cpuMorph = { targets: sparse, weights: new Float32Array(basis.length), dirty: false };
      return;
    }
    g.morphAttributes.position = morphs;
    g.morphTargetsRelative = true;
  }

  async setMesh(mesh) {
    if (!this.topology) return;
    const p = await decodePositions(mesh, this.base, this.topology.num_positions);
    this.applyPositions(p);
    this.state.meshVersion = mesh.version;
    // What was drawn, kept with it: the GPU reports the frame done later (whenDrawn), when
    // newer versions may have replaced the positions and their hash.
    this.pendingRender = { version: mesh.version, ready: mesh.ready_unix_us, hash: this.state.vertexHash, generation: this.generation };
  }

  // Per-position smooth normals (seams share them), then scattered to export vertices.
  // Plain indexed loops over typed arrays: the version's ~51 k triangles in a few ms (an
  // array literal per corner made it 70 ms in software WebGL's busy page).
  applyPositions(p) {
    const g = this.mesh.geometry, pi = this.topology.position_index, n = this.topology.num_positions;
    const nor = g.attributes.normal.array;
    this.current = p;
    this.scatterPositions(p);
    let hash = 0;
    for (let i = 0; i < p.length; i += 97) hash = (hash * 31 + Math.round(p[i] * 1e5)) | 0;
    const acc = new Float32Array(3 * n);
    const tr = this.cornerPositions;
    for (let i = 0; i < tr.length; i += 3) {
      const a = 3 * tr[i], b = 3 * tr[i + 1], c = 3 * tr[i + 2];
      const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
      const wx = p[c] - p[a], wy = p[c + 1] - p[a + 1], wz = p[c + 2] - p[a + 2];
      const nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
      acc[a] += nx; acc[a + 1] += ny; acc[a + 2] += nz;
      acc[b] += nx; acc[b + 1] += ny; acc[b + 2] += nz;
      acc[c] += nx; acc[c + 1] += ny; acc[c + 2] += nz;
    }
    for (let q = 0; q < acc.length; q += 3) {
      const l = Math.hypot(acc[q], acc[q + 1], acc[q + 2]) || 1;
      acc[q] /= l; acc[q + 1] /= l; acc[q + 2] /= l;
    }
    for (let v = 0; v < pi.length; ++v) {
      const q = 3 * pi[v];
      nor[3 * v] = acc[q]; nor[3 * v + 1] = acc[q + 1]; nor[3 * v + 2] = acc[q + 2];
    }
    g.attributes.normal.needsUpdate = true;
    // No computeBoundingSphere(): with morph targets three.js walks all 53 of them (20 ms a
    // version); the head is always in view, so the mesh is not frustum-culled instead.
    this.state.vertexHash = hash;
    if (this.cpuMorph) this.cpuMorph.dirty = true;  // the expression on the new shape
  }

  // Positions (3 per position) -> the export vertices' position attribute.
  scatterPositions(p) {
    const g = this.mesh.geometry, pi = this.topology.position_index;
    const pos = g.attributes.position.array;
    for (let v = 0; v < pi.length; ++v) {
      const q = 3 * pi[v];
      pos[3 * v] = p[q]; pos[3 * v + 1] = p[q + 1]; pos[3 * v + 2] = p[q + 2];
    }
    g.attributes.position.needsUpdate = true;
  }

  // Software mode: the version's positions plus the weighted deltas of the targets in use.
  // The normals stay the version's (an expression moves few of them far).
  applyCpuMorph() {
    const m = this.cpuMorph;
    m.dirty = false;
    // One buffer per topology, not a fresh copy per pose (15 a second).
    if (!m.buffer || m.buffer.length !== this.current.length) m.buffer = new Float32Array(this.current.length);
    const p = m.buffer;
    p.set(this.current);
    m.targets.forEach((t, k) => {
      const w = m.weights[k];
      if (w === 0) return;
      const pos = t.position, d = t.delta;
      for (let j = 0; j < pos.length; ++j) {
        const q = 3 * pos[j];
        p[q] += w * d[3 * j]; p[q + 1] += w * d[3 * j + 1]; p[q + 2] += w * d[3 * j + 2];
      }
    });
    this.scatterPositions(p);
  }

  // One TextureChunk; a material's texture is shown when its run reaches `last`. Its image
  // decodes beside the stream, not in it: a mesh version that arrives meanwhile is applied
  // and drawn first (a 2048^2 image takes SwiftShader's page ~100 ms to decode and upload).
  // onError(text) hears of an image that does not decode.
  addTextureChunk(c) {
    let t = this.textures[c.material];
    if (!t || t.version !== c.version || c.offset === 0) t = this.textures[c.material] = { version: c.version, parts: [], size: 0 };
    t.parts.push(c.data);
    t.size += c.data.length;
    if (!c.last) return;
    if (t.size !== c.total_size) throw new Error(`texture ${c.material}: ${t.size} of ${c.total_size} bytes`);
    const session = this.state.session, parts = t.parts;
    this.textures[c.material] = null;
    this.decodeTexture(c, parts).then((bitmap) => {
      if (!bitmap) return;
      if (this.state.session !== session) { bitmap.close(); return; }  // a texture of a session gone
      const older = this.pendingTextures.get(c.material);
      if (older && older.version > c.version) { bitmap.close(); return; }
      if (older) older.bitmap.close();
      this.pendingTextures.set(c.material, { version: c.version, bitmap });
    }).catch((e) => this.onError && this.onError(`texture ${c.material} v${c.version} could not be shown: ${e.message}`));
  }

  // Software mode shows at most 512 texels a side, about 2 per screen pixel of a face a few
  // hundred pixels tall: SwiftShader's upload of a 1024^2 texture and its mipmaps blocks
  // the page ~70 ms, of a 512^2 one ~10 (bench/web/frame_cost.mjs). The size
  // comes from the image's header, so that the browser decodes straight to the smaller
  // size (off the page's thread; resizing a decoded 2048^2 bitmap blocked it for 100s of ms).
  async decodeTexture(c, parts) {
    const blob = new Blob(parts, { type: c.mime });
    const cap = this.software ? 512 : Infinity;
    const size = parts.length > 0 ? imageSize(parts[0]) : null;
    if (size && (size.width > cap || size.height > cap)) {
      const f = cap / Math.max(size.width, size.height);
      return createImageBitmap(blob, { resizeWidth: Math.round(size.width * f), resizeHeight: Math.round(size.height * f), resizeQuality: 'medium' });
    }
    return createImageBitmap(blob);
  }

  // A decoded texture onto its materials (in frame(), between the mesh versions' frames).
  applyTexture(material, { version, bitmap }) {
    if (!this.mesh) { bitmap.close(); return; }
    for (const m of this.mesh.material) {
      if (m.name !== material) continue;
      const old = m.map && m.map.image;
      if (old && old.width === bitmap.width && old.height === bitmap.height) {
        // The same texture object with a new image of its size (three.js keeps the storage):
        // no new shader program, one upload.
        if (old.close) old.close();
        m.map.image = bitmap;
        m.map.needsUpdate = true;
        continue;
      }
      disposeMap(m);
      const tex = new THREE.Texture(bitmap);
      tex.flipY = false;  // glTF's UV convention, as the daemon's GLB
      tex.colorSpace = THREE.SRGBColorSpace;
      tex.needsUpdate = true;
      m.map = tex;
      m.color.setRGB(1, 1, 1);
      m.needsUpdate = true;
    }
    this.state.textureVersion = Math.max(this.state.textureVersion, version);
  }

  // The weight the mesh is drawn with for one morph target (undefined without a rig).
  influence(name) {
    const d = this.morphDictionary;
    const inf = this.cpuMorph ? this.cpuMorph.weights : this.mesh && this.mesh.morphTargetInfluences;
    return d && inf && name in d ? inf[d[name]] : undefined;
  }

  // Pose.expression_weights, in morph_target_names order; ignored without a rig.
  setExpression(weights) {
    if (!this.mesh || !weights || weights.length === 0) return;
    const inf = this.cpuMorph ? this.cpuMorph.weights : this.mesh.morphTargetInfluences;
    if (!inf) return;
    for (let i = 0; i < inf.length && i < weights.length; ++i) inf[i] = weights[i];
    if (this.cpuMorph) this.cpuMorph.dirty = true;
    this.state.expression = weights.slice();
  }

  frame() {
    const now = performance.now();
    // A new mesh version is drawn on its own; waiting textures go up in the next frame.
    const textures = !this.pendingRender && this.pendingTextures.size > 0;
    if (!this.pendingRender && !textures && !this.renderer.xr.isPresenting && now - this.lastRender < this.renderInterval) return;
    if (textures) {
      for (const [material, p] of this.pendingTextures) this.applyTexture(material, p);
      this.pendingTextures.clear();
    }
    this.lastRender = now;
    const dt = (now - this.lastTime) / 1000;
    this.lastTime = now;
    this.resize();
    if (this.spin) this.turntable.rotation.y += this.spin * dt;
    if (this.cpuMorph && this.cpuMorph.dirty) this.applyCpuMorph();
    this.renderer.render(this.scene, this.camera);
    this.state.framesDrawn = (this.state.framesDrawn || 0) + 1;
    if (this.pendingRender) {
      const r = this.pendingRender;
      this.pendingRender = null;
      this.state.drawnPending = (this.state.drawnPending || 0) + 1;
      this.whenDrawn(() => {
        this.state.drawnPending--;
        if (r.generation !== this.generation) return;  // a frame of the topology before
        // The GPU finishes frames in order, but their polls may see them out of order (a
        // newer version's poll runs first, the older one's a throttled second later): an
        // older version done later must not move the state back (a viewer showed v14 and
        // reported v13 for good). Its frame is done already, so it reports nothing.
        if (r.version <= this.state.renderedMeshVersion) return;
        this.state.renderedMeshVersion = r.version;
        this.state.renderedVertexHash = r.hash;
        if (this.onRendered) this.onRendered(r);
      });
    }
  }

  // Calls done() once the GPU has finished the frame just drawn. WebGL2: a fence, polled
  // from the event loop, so the page's thread stays free for the camera (a 1-pixel
  // readPixels waited for SwiftShader's whole queue there, 70 ms per mesh version, and
  // every camera frame arriving meanwhile waited too). WebGL1: that readPixels.
  whenDrawn(done) {
    const gl = this.renderer.getContext();
    if (typeof WebGL2RenderingContext === 'undefined' || !(gl instanceof WebGL2RenderingContext)) {
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
      done();
      return;
    }
    // Never stuck: a fence that is invalid (its context was lost and restored), or not
    // signalled within a second (a loaded machine, a hidden tab), ends in the readPixels.
    const fence = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.flush();
    const started = performance.now();
    const poll = () => {
      let status = null;
      try {
        status = fence && !gl.isContextLost() ? gl.getSyncParameter(fence, gl.SYNC_STATUS) : null;
      } catch (e) {
        status = null;
      }
      if (status === gl.SIGNALED || status === null || performance.now() - started > 1000) {
        if (status !== gl.SIGNALED && !gl.isContextLost()) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
        if (fence && !gl.isContextLost()) gl.deleteSync(fence);
        done();
      } else {
        setTimeout(poll, 1);
      }
    };
    setTimeout(poll, 0);
  }

  // Fraction of the centre region's pixels that differ from the background (a head is there).
  centreCoverage() { return this.regionCoverage(0.4, 0.4, 0.2, 0.2); }

  // The same for a region given in fractions of the canvas (x, y from the top left).
  regionCoverage(fx, fy, fw, fh) {
    const w = this.canvas.width, h = this.canvas.height;
    const c = document.createElement('canvas');
    c.width = w; c.height = h;
    const ctx = c.getContext('2d');
    ctx.drawImage(this.canvas, 0, 0);
    const x0 = Math.floor(w * fx), y0 = Math.floor(h * fy), cw = Math.max(1, Math.floor(w * fw)), ch = Math.max(1, Math.floor(h * fh));
    const d = ctx.getImageData(x0, y0, cw, ch).data;
    const bg = this.background.clone().convertLinearToSRGB();
    const br = bg.r * 255, bgg = bg.g * 255, bb = bg.b * 255;
    let differ = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - br) + Math.abs(d[i + 1] - bgg) + Math.abs(d[i + 2] - bb) > 30) ++differ;
    return differ / (cw * ch);
  }
}
