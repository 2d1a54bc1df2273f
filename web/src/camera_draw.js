// The kiosk's camera call and its drawing: a Pose with frame_jpeg onto a 2D canvas,
// mirrored, with the 68 landmarks over it; for the kiosk's camera worker and for its
// page's-thread fallback alike (no window, no document).
import { decode, openCall, nowUnixUs } from './wire.js';

// Opens WatchPose?camera=1 and draws its frames onto canvas/ctx, latest-wins. onPose(summary)
// for every message, onDrawn({ landmarks, sequence, latencyMs, arrivedMs }) for every frame
// drawn (from the daemon's tracking of it to drawn, and to its message's arrival; null
// without a tracking time), onDrawError(error) for one that could not be drawn, onClose(event)
// at the call's end. Returns the WebSocket.
export function openCameraCall(P, { token, canvas, ctx, onPose, onDrawn, onDrawError, onClose }) {
  const show = latestWins(async (pose) => {
    const { drawn, landmarks } = await drawCameraFrame(canvas, ctx, pose);
    if (!drawn) return;
    const tracked = pose.tracked_unix_us;
    onDrawn({
      landmarks, sequence: pose.sequence,
      latencyMs: tracked > 0 ? (nowUnixUs() - tracked) / 1000 : null,
      arrivedMs: tracked > 0 ? (pose.arrivedUs - tracked) / 1000 : null,
    });
  }, onDrawError);
  return openCall('WatchPose', P.WatchPoseRequest.encode({}).finish(), {
    token,
    query: '?camera=1',
    onMessage: (data) => {
      const arrivedUs = nowUnixUs();
      const pose = decode(P.Pose, data);
      pose.arrivedUs = arrivedUs;
      onPose(poseSummary(pose));
      show(pose);
    },
    onClose,
  });
}

// Resolves to { drawn, landmarks } once the frame is on the canvas (drawn: false for a pose
// without a picture).
async function drawCameraFrame(canvas, ctx, pose) {
  if (!pose.frame_jpeg || pose.frame_jpeg.length === 0) return { drawn: false, landmarks: false };
  const bitmap = await createImageBitmap(new Blob([pose.frame_jpeg], { type: 'image/jpeg' }));
  const lm = pose.landmarks_px;
  const landmarks = Boolean(lm && lm.length === 136);
  try {
    if (canvas.width !== bitmap.width || canvas.height !== bitmap.height) { canvas.width = bitmap.width; canvas.height = bitmap.height; }
    ctx.save();
    try {
      ctx.setTransform(-1, 0, 0, 1, canvas.width, 0);  // a mirror: the person's left on the left
      ctx.drawImage(bitmap, 0, 0);
      if (landmarks) {
        ctx.fillStyle = '#4fc3f7';
        for (let i = 0; i < 136; i += 2) { ctx.beginPath(); ctx.arc(lm[i], lm[i + 1], 2.5, 0, 2 * Math.PI); ctx.fill(); }
      }
    } finally {
      ctx.restore();
    }
  } finally {
    bitmap.close();
  }
  return { drawn: true, landmarks };
}

// Latest-wins like the daemon's slots: while one frame draws, only the newest waiting pose
// is kept, so a slow page skips frames instead of falling behind. draw(pose) -> Promise;
// onError(error) for a frame that could not be drawn (one bad frame must not stop the rest).
function latestWins(draw, onError = () => {}) {
  let busy = false, waiting = null;
  const show = (pose) => {
    if (busy) { waiting = pose; return; }
    busy = true;
    draw(pose).catch(onError).finally(() => {
      busy = false;
      const next = waiting;
      waiting = null;
      if (next) show(next);
    });
  };
  return show;
}

// What the page needs of a pose besides its picture (the worker posts only this).
function poseSummary(p) {
  return {
    found: p.found, yaw_deg: p.yaw_deg, pitch_deg: p.pitch_deg, roll_deg: p.roll_deg,
    session_id: p.session_id, sequence: p.sequence, expression_weights: p.expression_weights,
  };
}
