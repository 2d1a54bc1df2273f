// One camera frame (a Pose with frame_jpeg) onto a 2D canvas, mirrored, with the 68
// landmarks over it; for the kiosk's camera worker and for its main-thread fallback alike.

// Resolves to { drawn, landmarks } once the frame is on the canvas (drawn: false for a pose
// without a picture).
export async function drawCameraFrame(canvas, ctx, pose) {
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
export function latestWins(draw, onError = () => {}) {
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
export function poseSummary(p) {
  return {
    found: p.found, yaw_deg: p.yaw_deg, pitch_deg: p.pitch_deg, roll_deg: p.roll_deg,
    session_id: p.session_id, sequence: p.sequence, expression_weights: p.expression_weights,
  };
}
