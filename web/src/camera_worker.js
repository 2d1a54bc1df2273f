// The kiosk's camera off the page's thread: this worker owns the WatchPose call
// (?camera=1), decodes each Pose and draws its frame onto the camera canvas, transferred
// here as an OffscreenCanvas. What the page's thread does meanwhile (a texture version
// decoding, a new session's mesh, the avatar's software WebGL) no longer delays a camera
// frame; the page gets each pose's summary for its pose line and the avatar's expression.
//
// Messages in: { type: 'start', id, token, canvas? } (the canvas on the first), { type: 'stop' }.
// Out: { type: 'pose', pose } per message; { type: 'drawn', landmarks, sequence, latencyMs,
// arrivedMs } per frame drawn (from the daemon's tracking to drawn, and to its arrival
// here); { type: 'close', id, code, reason } when call `id` ends; { type: 'failed', message }
// when it cannot draw (the page then draws on its own thread).
import './protobuf.min.js';
import { proto } from './wire.js';
import { openCameraCall } from './camera_draw.js';

let canvas = null, ctx = null, ws = null;
let current = null;  // the call being started or running; null once stopped
let failures = 0;    // frames in a row that could not be drawn

async function start(id, token) {
  current = id;
  const P = await proto();
  if (current !== id) return;  // stopped, or started again, while the messages loaded
  if (ws) ws.close();
  const socket = openCameraCall(P, {
    token, canvas, ctx,
    onPose: (pose) => postMessage({ type: 'pose', pose }),
    onDrawn: (d) => { failures = 0; postMessage({ type: 'drawn', ...d }); },
    // A corrupt frame is skipped; a worker that cannot draw at all asks the page to.
    onDrawError: (e) => {
      if (++failures === 10) postMessage({ type: 'failed', message: `10 frames in a row could not be drawn: ${e && e.message}` });
    },
    onClose: (ev) => { if (ws === socket) ws = null; postMessage({ type: 'close', id, code: ev.code, reason: ev.reason }); },
  });
  ws = socket;
}

onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'start') {
    if (m.canvas) { canvas = m.canvas; ctx = canvas.getContext('2d'); }
    start(m.id, m.token).catch((e) => postMessage({ type: 'close', id: m.id, code: 1006, reason: `the camera worker: ${e.message}` }));
  } else if (m.type === 'stop') {
    current = null;
    if (!ws) return;
    const socket = ws;
    ws = null;
    socket.close();
  }
};
