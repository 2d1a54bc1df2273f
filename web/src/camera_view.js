// The kiosk's camera: WatchPose with frame_jpeg -> the camera canvas, mirrored, with the 68
// landmarks over it, latest-wins. Where the browser can (OffscreenCanvas, module workers)
// the call and the drawing run in camera_worker.js, so that the page's own work (the
// avatar) never holds a camera frame back; otherwise on the page's thread, the same code.
import { proto, call, decode, token, nowUnixUs } from './headcast.js';
import { drawCameraFrame, latestWins, poseSummary } from './camera_draw.js';

// OffscreenCanvas, and module workers: a browser that does not know { type: 'module' } never
// reads the option (Firefox before 114 would load the worker as a classic script and fail).
function workerCanDraw() {
  if (typeof Worker === 'undefined' || typeof OffscreenCanvas === 'undefined' ||
      typeof HTMLCanvasElement.prototype.transferControlToOffscreen !== 'function') return false;
  let modules = false;
  const url = URL.createObjectURL(new Blob([''], { type: 'text/javascript' }));
  try {
    new Worker(url, { get type() { modules = true; return 'module'; } }).terminate();
  } catch (e) {
    modules = false;
  } finally {
    URL.revokeObjectURL(url);
  }
  return modules;
}

// The tests' figures, bounded: a kiosk page stays open for days.
function record(name, value) {
  const l = window.__hc.latency, a = l[name] || (l[name] = []);
  if (a.length >= 10000) a.splice(0, 5000);
  a.push(value);
}

export class CameraView {
  constructor(canvas, poseText, { worker = workerCanDraw() } = {}) {
    this.canvas = canvas;
    this.poseText = poseText;
    this.useWorker = worker;
    this.worker = null;
    window.__hc.camera = { frames: 0, landmarkFrames: 0, lastSequence: 0, worker };
  }

  // Opens the call; onPose(summary) for every pose, onClose(event) at its end. Returns
  // something with close(), like a WebSocket.
  connect({ onPose, onClose }) {
    if (this.useWorker && !this.worker) {
      try {
        this.worker = new Worker('/assets/camera_worker.js', { type: 'module' });
      } catch (e) {  // e.g. a SecurityError: the canvas is still the page's
        this.useWorker = false;
        window.__hc.camera.worker = false;
      }
    }
    return this.useWorker ? this.connectWorker(onPose, onClose) : this.connectHere(onPose, onClose);
  }

  connectWorker(onPose, onClose) {
    let transfer = null;
    if (!this.transferred) {
      transfer = this.canvas.transferControlToOffscreen();  // once: the worker keeps it
      this.transferred = true;
      this.worker.onerror = (e) => this.fallBackToPage(e.message);
    }
    this.handlers = { onPose, onClose };
    const id = (this.callId = (this.callId || 0) + 1);  // a stopped call's late end is not this one's
    this.worker.onmessage = (ev) => {
      const m = ev.data;
      if (m.type === 'pose') { this.showPose(m.pose); this.handlers.onPose(m.pose); }
      else if (m.type === 'drawn') this.counted(m.landmarks, m.sequence, m.latencyMs, m.arrivedMs);
      else if (m.type === 'close' && m.id === this.callId) this.handlers.onClose({ code: m.code, reason: m.reason });
      else if (m.type === 'failed') this.fallBackToPage(m.message);
    };
    const start = { type: 'start', id, token: token() };
    if (transfer) this.worker.postMessage({ ...start, canvas: transfer }, [transfer]);
    else this.worker.postMessage(start);
    return { close: () => this.worker && this.worker.postMessage({ type: 'stop' }) };
  }

  // The worker failed (it did not load, or threw): it goes, and the camera is drawn on the
  // page's thread from the next connect on, on a fresh canvas (the old one belongs to the
  // worker for good). The call ends with the reason, so the page says so and reconnects.
  fallBackToPage(message) {
    if (!this.worker) return;
    this.worker.terminate();
    this.worker = null;
    this.useWorker = false;
    this.transferred = false;
    const fresh = this.canvas.cloneNode(false);
    this.canvas.replaceWith(fresh);
    this.canvas = fresh;
    this.ctx = null;
    window.__hc.camera.worker = false;
    this.handlers.onClose({ code: 1006, reason: `the camera worker failed (${message || 'no reason given'}); the camera is drawn on the page from now on` });
  }

  connectHere(onPose, onClose) {
    const ctx = this.ctx || (this.ctx = this.canvas.getContext('2d'));
    const show = latestWins(async (pose) => {
      const { drawn, landmarks } = await drawCameraFrame(this.canvas, ctx, pose);
      const tracked = pose.tracked_unix_us;
      if (drawn) this.counted(landmarks, pose.sequence, tracked > 0 ? (nowUnixUs() - tracked) / 1000 : null, tracked > 0 ? (pose.arrivedUs - tracked) / 1000 : null);
    });
    let socket = null, stopped = false;
    const closed = { close: () => { stopped = true; if (socket) socket.close(); } };
    proto().then((P) => {
      if (stopped) return;
      socket = call('WatchPose', P.WatchPoseRequest.encode({}).finish(), {
        query: '?camera=1',
        onMessage: (data) => {
          const arrivedUs = nowUnixUs();
          const pose = decode(P.Pose, data);
          pose.arrivedUs = arrivedUs;
          const summary = poseSummary(pose);
          this.showPose(summary);
          onPose(summary);
          show(pose);
        },
        onClose: (ev) => { if (!stopped) onClose(ev); },  // not a call this page closed itself
      });
    });
    return closed;
  }

  showPose(p) {
    this.poseText.textContent = p.found
      ? `yaw ${p.yaw_deg.toFixed(0)}°  pitch ${p.pitch_deg.toFixed(0)}°  roll ${p.roll_deg.toFixed(0)}°`
      : 'no face';
  }

  // latencyMs: the daemon's tracking of the frame -> drawn; arrivedMs: -> its message arrived.
  counted(landmarks, sequence, latencyMs, arrivedMs) {
    const cam = window.__hc.camera;
    cam.frames++;
    if (landmarks) cam.landmarkFrames++;
    cam.lastSequence = sequence;
    if (latencyMs !== null) record('camera_ms', latencyMs);
    if (arrivedMs !== null) record('camera_arrived_ms', arrivedMs);
  }
}
