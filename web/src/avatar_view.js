// The avatar in three.js from the Subscribe stream: the Topology builds the mesh once per
// session (export vertices, UVs, sub-meshes, and the rig's morph targets when the daemon
// sends Topology.expression_basis), every MeshUpdate replaces its positions in place,
// TextureChunks become the materials' maps, Pose.expression_weights drive the morphs.
import * as THREE from 'three';
import { decodePositions } from './positions.js';

export class AvatarView {
  // canvas: where to draw; spin: radians per second about the vertical axis (0: still).
  // renderFps caps idle redraws (the turning head; a software-rendered kiosk would spend
  // its CPU there): a new mesh version is drawn at once regardless.
  constructor(canvas, { spin = 0, background = 0x20242c, xr = false, renderFps = 30 } = {}) {
    this.renderInterval = 1000 / renderFps;
    this.lastRender = 0;
    this.canvas = canvas;
    this.spin = spin;
    this.background = new THREE.Color(background);
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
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
    this.pendingPositions = null;
    this.onRendered = null;   // (meshVersion) after the first frame that shows a version
    this.state = { meshVersion: 0, renderedMeshVersion: 0, textureVersion: 0, vertexHash: 0, morphTargets: 0 };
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
    this.state.session = session;
    this.state.renderedMeshVersion = 0;
    if (this.mesh) { this.pivot.remove(this.mesh); this.mesh.geometry.dispose(); }
    this.topology = t;
    this.textures = {};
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
    this.triangles = Uint32Array.from(indices);
    this.addMorphTargets(g, t);
    this.mesh = new THREE.Mesh(g, materials);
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
  addMorphTargets(g, t) {
    const basis = t.expression_basis && t.expression_basis.targets;
    this.state.morphTargets = 0;
    if (!basis || basis.length === 0) return;
    const pi = t.position_index, n = t.num_positions, nv = pi.length;
    const morphs = [];
    const dict = {};
    basis.forEach((d, k) => {
      const per = new Float32Array(3 * n);
      const view = new DataView(d.deltas.buffer, d.deltas.byteOffset, d.deltas.byteLength);
      if (d.deltas.byteLength !== 6 * d.position.length) throw new Error(`morph target ${k}: ${d.deltas.byteLength} bytes for ${d.position.length} positions`);
      d.position.forEach((p, j) => {
        if (p >= n) throw new Error(`morph target ${k}: position ${p} out of range`);
        for (let a = 0; a < 3; ++a) per[3 * p + a] = view.getInt16(6 * j + 2 * a, true) * d.scale_m;
      });
      const out = new Float32Array(3 * nv);
      for (let v = 0; v < nv; ++v) { const q = 3 * pi[v]; out[3 * v] = per[q]; out[3 * v + 1] = per[q + 1]; out[3 * v + 2] = per[q + 2]; }
      morphs.push(new THREE.BufferAttribute(out, 3));
      dict[t.morph_target_names[k] || `target${k}`] = k;
    });
    g.morphAttributes.position = morphs;
    g.morphTargetsRelative = true;
    this.morphDictionary = dict;
    this.state.morphTargets = morphs.length;
  }

  async setMesh(mesh) {
    if (!this.topology) return;
    const p = await decodePositions(mesh, this.base, this.topology.num_positions);
    this.applyPositions(p);
    this.state.meshVersion = mesh.version;
    this.pendingRender = { version: mesh.version, ready: mesh.ready_unix_us };
  }

  // Per-position smooth normals (seams share them), then scattered to export vertices.
  applyPositions(p) {
    const g = this.mesh.geometry, pi = this.topology.position_index, n = this.topology.num_positions;
    const pos = g.attributes.position.array, nor = g.attributes.normal.array;
    let hash = 0;
    for (let v = 0; v < pi.length; ++v) {
      const q = 3 * pi[v];
      pos[3 * v] = p[q]; pos[3 * v + 1] = p[q + 1]; pos[3 * v + 2] = p[q + 2];
    }
    for (let i = 0; i < p.length; i += 97) hash = (hash * 31 + Math.round(p[i] * 1e5)) | 0;
    const acc = new Float32Array(3 * n);
    const tr = this.triangles;
    for (let i = 0; i < tr.length; i += 3) {
      const a = 3 * pi[tr[i]], b = 3 * pi[tr[i + 1]], c = 3 * pi[tr[i + 2]];
      const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
      const wx = p[c] - p[a], wy = p[c + 1] - p[a + 1], wz = p[c + 2] - p[a + 2];
      const nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
      for (const k of [a, b, c]) { acc[k] += nx; acc[k + 1] += ny; acc[k + 2] += nz; }
    }
    for (let v = 0; v < pi.length; ++v) {
      const q = 3 * pi[v];
      const l = Math.hypot(acc[q], acc[q + 1], acc[q + 2]) || 1;
      nor[3 * v] = acc[q] / l; nor[3 * v + 1] = acc[q + 1] / l; nor[3 * v + 2] = acc[q + 2] / l;
    }
    g.attributes.position.needsUpdate = true;
    g.attributes.normal.needsUpdate = true;
    g.computeBoundingSphere();
    this.state.vertexHash = hash;
  }

  // One TextureChunk; a material's texture is shown when its run reaches `last`.
  async addTextureChunk(c) {
    let t = this.textures[c.material];
    if (!t || t.version !== c.version || c.offset === 0) t = this.textures[c.material] = { version: c.version, parts: [], size: 0 };
    t.parts.push(c.data);
    t.size += c.data.length;
    if (!c.last) return;
    if (t.size !== c.total_size) throw new Error(`texture ${c.material}: ${t.size} of ${c.total_size} bytes`);
    const bitmap = await createImageBitmap(new Blob(t.parts, { type: c.mime }));
    const tex = new THREE.Texture(bitmap);
    tex.flipY = false;  // glTF's UV convention, as the daemon's GLB
    tex.colorSpace = THREE.SRGBColorSpace;
    tex.needsUpdate = true;
    if (!this.mesh) return;
    for (const m of this.mesh.material) {
      if (m.name !== c.material) continue;
      if (m.map) m.map.dispose();
      m.map = tex;
      m.color.setRGB(1, 1, 1);
      m.needsUpdate = true;
    }
    this.state.textureVersion = c.version;
  }

  // The weight the mesh is drawn with for one morph target (undefined without a rig).
  influence(name) {
    const d = this.morphDictionary, inf = this.mesh && this.mesh.morphTargetInfluences;
    return d && inf && name in d ? inf[d[name]] : undefined;
  }

  // Pose.expression_weights, in morph_target_names order; ignored without a rig.
  setExpression(weights) {
    if (!this.mesh || !this.mesh.morphTargetInfluences || !weights || weights.length === 0) return;
    const inf = this.mesh.morphTargetInfluences;
    for (let i = 0; i < inf.length && i < weights.length; ++i) inf[i] = weights[i];
    this.state.expression = weights.slice();
  }

  frame() {
    const now = performance.now();
    if (!this.pendingRender && !this.renderer.xr.isPresenting && now - this.lastRender < this.renderInterval) return;
    this.lastRender = now;
    const dt = (now - this.lastTime) / 1000;
    this.lastTime = now;
    this.resize();
    if (this.spin) this.turntable.rotation.y += this.spin * dt;
    this.renderer.render(this.scene, this.camera);
    if (this.pendingRender) {
      const r = this.pendingRender;
      this.pendingRender = null;
      // Wait for the GPU to finish this frame before calling it shown.
      const gl = this.renderer.getContext();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
      this.state.renderedMeshVersion = r.version;
      if (this.onRendered) this.onRendered(r);
    }
  }

  // Fraction of the centre region's pixels that differ from the background (a head is there).
  centreCoverage() {
    const w = this.canvas.width, h = this.canvas.height;
    const c = document.createElement('canvas');
    c.width = w; c.height = h;
    const ctx = c.getContext('2d');
    ctx.drawImage(this.canvas, 0, 0);
    const x0 = Math.floor(w * 0.4), y0 = Math.floor(h * 0.4), cw = Math.max(1, Math.floor(w * 0.2)), ch = Math.max(1, Math.floor(h * 0.2));
    const d = ctx.getImageData(x0, y0, cw, ch).data;
    const bg = this.background.clone().convertLinearToSRGB();
    const br = bg.r * 255, bgg = bg.g * 255, bb = bg.b * 255;
    let differ = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - br) + Math.abs(d[i + 1] - bgg) + Math.abs(d[i + 2] - bb) > 30) ++differ;
    return differ / (cw * ch);
  }
}
