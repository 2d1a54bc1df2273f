// The phone page `/phone`: the phone's camera (getUserMedia) as JPEG frames into the
// daemon's PushFrames, one frame in flight at a time (each FrameAck lets the next go, so
// the phone never queues frames), slower when the daemon says the rate is too high. It
// shows the guidance of the daemon's session state (Subscribe's statuses).
import { proto, call, decode, closeReason, ensureToken, showError } from './headcast.js';
import { arrowSymbol } from './guidance.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
let intervalMs = 1000 / Number(params.get('fps') || 10);
window.__hc.push = { sent: 0, ok: 0, refused: 0, lastRefusal: '' };

async function startCamera() {
  if (!window.isSecureContext || !navigator.mediaDevices) {
    throw new Error('the camera needs a secure page: start headcastd with --tls-cert/--tls-key ' +
                    '(scripts/make-cert.sh makes a LAN certificate) and open https://…/phone');
  }
  const stream = await navigator.mediaDevices.getUserMedia({ video: { facingMode: 'user', width: { ideal: 640 }, height: { ideal: 480 } }, audio: false });
  const video = $('video');
  video.srcObject = stream;
  await video.play();
  return video;
}

async function start() {
  const P = await proto();
  let video;
  try { video = await startCamera(); } catch (e) { showError(`no camera: ${e.message}`); return; }
  const canvas = document.createElement('canvas');
  let sequence = 0, inFlight = false, lastSent = 0, open = false;
  const push = call('PushFrames', null, {
    onMessage: (data) => {
      const ack = decode(P.FrameAck, data);
      inFlight = false;
      const st = window.__hc.push;
      if (ack.code === 0) st.ok++;
      else {
        st.refused++;
        st.lastRefusal = ack.message;
        if (ack.code === 8 && /fast|rate/i.test(ack.message)) intervalMs *= 1.25;  // PushFrames' rate limit
      }
      $('acks').textContent = `${st.ok} frames taken, ${st.refused} refused${st.lastRefusal ? ' (last: ' + st.lastRefusal + ')' : ''}`;
    },
    onClose: (ev) => { open = false; showError(closeReason(ev)); },
  });
  push.onopen = () => { open = true; };
  const tick = async () => {
    const now = performance.now();
    if (open && !inFlight && now - lastSent >= intervalMs && video.videoWidth > 0) {
      inFlight = true;
      lastSent = now;
      canvas.width = video.videoWidth;
      canvas.height = video.videoHeight;
      canvas.getContext('2d').drawImage(video, 0, 0);
      const blob = await new Promise((r) => canvas.toBlob(r, 'image/jpeg', 0.85));
      const jpeg = new Uint8Array(await blob.arrayBuffer());
      push.send(P.PushedFrame.encode({ jpeg, sequence: ++sequence, timestamp_us: 0 }).finish());
      window.__hc.push.sent++;
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
  // The guidance: statuses of the kiosk's session (the phone's frames are its camera now).
  call('Subscribe', P.SubscribeRequest.encode({ skip_texture: true }).finish(), {
    onMessage: (data) => {
      const u = decode(P.AvatarUpdate, data);
      if (!u.status) return;
      window.__hc.status = u.status;
      $('arrow').textContent = arrowSymbol(u.status.guidance_arrow);
      $('guidance-text').textContent = u.status.guidance;
      $('status').textContent = `session ${u.session_id} · mesh v${u.status.mesh_version}`;
    },
    onClose: (ev) => showError(closeReason(ev)),
  });
}

ensureToken(start).catch((e) => showError(`cannot reach headcastd: ${e.message}`));
