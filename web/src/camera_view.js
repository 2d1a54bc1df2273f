// The kiosk's camera: WatchPose with frame_jpeg -> the camera canvas, mirrored, with the 68
// landmarks over it, latest-wins. Where the browser can (OffscreenCanvas, module workers)
// the call and the drawing run in camera_worker.js, so that the page's own work (the
// avatar) never holds a camera frame back; otherwise on the page's thread, the same code.
import { proto, token } from './headcast.js';
import { openCameraCall } from './camera_draw.js';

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
    const transfer = this.useWorker && !this.worker ? this.startWorker() : null;
    return this.useWorker ? this.connectWorker(onPose, onClose, transfer) : this.connectHere(onPose, onClose);
  }

  // A new worker and the canvas it is to own (handed over with the first start), or null
  // with the camera left on the page's thread (e.g. a SecurityError: the canvas is still the page's).
  startWorker() {
    try {
      this.worker = new Worker('/assets/camera_worker.js', { type: 'module' });
    } catch (e) {
      this.useWorker = false;
      window.__hc.camera.worker = false;
      return null;
    }
    this.worker.onerror = (e) => this.fallBackToPage(e.message);
    return this.canvas.transferControlToOffscreen();  // once: the worker keeps it
  }

  // transfer: the canvas, on a new worker's first call.
  connectWorker(onPose, onClose, transfer) {
    this.handlers = { onPose, onClose };
    const id = (this.callId = (this.callId || 0) + 1);  // a stopped call's late end is not this one's
    this.worker.onmessage = (ev) => {
      const m = ev.data;
      if (m.type === 'pose') { this.showPose(m.pose); this.handlers.onPose(m.pose); }
      else if (m.type === 'drawn') this.counted(m);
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
    const fresh = this.canvas.cloneNode(false);
    this.canvas.replaceWith(fresh);
    this.canvas = fresh;
    this.ctx = null;
    window.__hc.camera.worker = false;
    this.handlers.onClose({ code: 1006, reason: `the camera worker failed (${message || 'no reason given'}); the camera is drawn on the page from now on` });
  }

  connectHere(onPose, onClose) {
    const ctx = this.ctx || (this.ctx = this.canvas.getContext('2d'));
    let socket = null, stopped = false;
    proto().then((P) => {
      if (stopped) return;
      socket = openCameraCall(P, {
        token: token(), canvas: this.canvas, ctx,
        onPose: (summary) => { this.showPose(summary); onPose(summary); },
        onDrawn: (d) => this.counted(d),
        onClose: (ev) => { if (!stopped) onClose(ev); },  // not a call this page closed itself
      });
    });
    return { close: () => { stopped = true; if (socket) socket.close(); } };
  }

  showPose(p) {
    this.poseText.textContent = p.found
      ? `yaw ${p.yaw_deg.toFixed(0)}°  pitch ${p.pitch_deg.toFixed(0)}°  roll ${p.roll_deg.toFixed(0)}°`
      : 'no face';
  }

  // openCameraCall's onDrawn: latencyMs from the daemon's tracking of the frame to drawn,
  // arrivedMs to its message's arrival.
  counted({ landmarks, sequence, latencyMs, arrivedMs }) {
    const cam = window.__hc.camera;
    cam.frames++;
    if (landmarks) cam.landmarkFrames++;
    cam.lastSequence = sequence;
    if (latencyMs !== null) record('camera_ms', latencyMs);
    if (arrivedMs !== null) record('camera_arrived_ms', arrivedMs);
  }
}
