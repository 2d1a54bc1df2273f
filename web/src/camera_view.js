// Pose messages with frame_jpeg -> the camera canvas, mirrored, with the 68 landmarks over
// it. Latest-wins like the daemon's slots: while one frame decodes, only the newest waiting
// pose is kept, so a slow page skips frames instead of falling behind.
import { nowUnixUs } from './headcast.js';

export class CameraView {
  constructor(canvas, poseText) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.poseText = poseText;
    this.busy = false;
    this.waiting = null;
    window.__hc.camera = { frames: 0, landmarkFrames: 0, lastSequence: 0 };
  }

  show(pose) {
    if (this.busy) { this.waiting = pose; return; }
    this.busy = true;
    this.draw(pose).catch(() => {}).finally(() => {
      this.busy = false;
      const next = this.waiting;
      this.waiting = null;
      if (next) this.show(next);
    });
  }

  async draw(pose) {
    const p = pose;
    this.poseText.textContent = p.found
      ? `yaw ${p.yaw_deg.toFixed(0)}°  pitch ${p.pitch_deg.toFixed(0)}°  roll ${p.roll_deg.toFixed(0)}°`
      : 'no face';
    if (!p.frame_jpeg || p.frame_jpeg.length === 0) return;
    const bitmap = await createImageBitmap(new Blob([p.frame_jpeg], { type: 'image/jpeg' }));
    const c = this.canvas, ctx = this.ctx;
    if (c.width !== bitmap.width || c.height !== bitmap.height) { c.width = bitmap.width; c.height = bitmap.height; }
    ctx.save();
    ctx.setTransform(-1, 0, 0, 1, c.width, 0);  // a mirror: the person's left on the left
    ctx.drawImage(bitmap, 0, 0);
    bitmap.close();
    const lm = p.landmarks_px;
    if (lm && lm.length === 136) {
      ctx.fillStyle = '#4fc3f7';
      for (let i = 0; i < 136; i += 2) { ctx.beginPath(); ctx.arc(lm[i], lm[i + 1], 2.5, 0, 2 * Math.PI); ctx.fill(); }
      window.__hc.camera.landmarkFrames++;
    }
    ctx.restore();
    const cam = window.__hc.camera;
    cam.frames++;
    cam.lastSequence = p.sequence;
    if (p.tracked_unix_us > 0) window.__hc.latency.camera_ms.push((nowUnixUs() - p.tracked_unix_us) / 1000);
  }
}
