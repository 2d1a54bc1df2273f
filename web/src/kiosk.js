// The kiosk page `/`: the camera with its landmarks, the guidance, the slot pictures, and
// the avatar turning as it improves; at the session's end, its GLB.
import { proto, closeReason, ensureToken, showError, authedFetch } from './headcast.js';
import { AvatarView, viewOptionsFromUrl } from './avatar_view.js';
import { CameraView } from './camera_view.js';
import { subscribeAvatar } from './avatar_stream.js';
import { arrowSymbol } from './guidance.js';

const $ = (id) => document.getElementById(id);
const view = new AvatarView($('avatar'), { spin: 0.35, ...viewOptionsFromUrl() });
// ?camera_thread=page draws the camera on the page's thread even where a worker could.
const cameraOnPage = new URLSearchParams(location.search).get('camera_thread') === 'page';
const camera = new CameraView($('camera'), $('pose'), cameraOnPage ? { worker: false } : {});
window.__hc.view = view;
window.__hc.cameraView = camera;
window.__hc.slots = [false, false, false];
let session = '', slotKeys = ['', '', ''], glbFor = '';

function resetSession(id) {
  session = id;
  slotKeys = ['', '', ''];
  window.__hc.slots = [false, false, false];
  for (let i = 0; i < 3; ++i) { $(`slot-${i}`).classList.remove('filled'); $(`slot-${i}`).querySelector('img').removeAttribute('src'); }
  $('ready').hidden = true;
  window.__hc.ready = null;
}

async function loadSlot(i, key) {
  const r = await authedFetch(`/api/slot.jpg?session=${encodeURIComponent(session)}&slot=${i}`);
  if (!r.ok || slotKeys[i] !== key) return;
  const img = $(`slot-${i}`).querySelector('img');
  if (img.src) URL.revokeObjectURL(img.src);
  img.src = URL.createObjectURL(await r.blob());
  // Shown (and its size known) before it counts as filled. A decode cut short by a newer
  // picture of the slot (its src replaced) rejects: that newer call fills it.
  try { await img.decode(); } catch { return; }
  if (slotKeys[i] !== key) return;
  $(`slot-${i}`).classList.add('filled');
  window.__hc.slots[i] = true;
  if (window.__hc.slots.every(Boolean)) (window.__hc.slotsFilledIn = window.__hc.slotsFilledIn || []).push(session);
}

async function offerGlb(id) {
  if (glbFor === id) return;
  glbFor = id;
  const r = await authedFetch(`/api/avatar.glb?session=${encodeURIComponent(id)}`);
  if (!r.ok) { showError(`the avatar could not be fetched: ${(await r.text()).trim()}`); return; }
  const blob = await r.blob();
  const a = $('download');
  if (a.href) URL.revokeObjectURL(a.href);
  a.href = URL.createObjectURL(blob);
  a.download = `${id}.glb`;
  $('ready').hidden = false;
  window.__hc.ready = { session: id, bytes: blob.size };
  (window.__hc.readyHistory = window.__hc.readyHistory || []).push(window.__hc.ready);
}

function onStatus(s, id) {
  if (id !== session) resetSession(id);
  window.__hc.status = s;
  $('status').textContent = `session ${id} · mesh v${s.mesh_version} · texture v${s.texture_version}`;
  $('arrow').textContent = arrowSymbol(s.guidance_arrow);
  $('guidance-text').textContent = s.guidance;
  s.slots.forEach((slot, i) => {
    const key = slot.filled ? `${slot.score}:${slot.yaw_deg}` : '';
    if (key && key !== slotKeys[i]) { slotKeys[i] = key; loadSlot(i, key); }
  });
  if (s.state === 2 && s.mesh_version > 0) offerGlb(id);  // FINISHED
}

async function start() {
  await proto();
  let stopped = false, sockets = [];
  const retry = (text, ev) => {
    if (stopped) return;
    stopped = true;
    for (const ws of sockets) ws.close();
    showError(`${text}${ev.code === 4016 ? '' : ' — reconnecting'}`);
    if (ev.code !== 4016) setTimeout(() => { stopped = false; showError(''); connect(); }, 2000);
  };
  const connect = async () => {
    sockets = [];
    sockets.push(await subscribeAvatar(view, { onStatus, onEnd: retry, onError: showError }));
    sockets.push(camera.connect({
      onPose: (pose) => { if (pose.session_id === session) view.setExpression(pose.expression_weights); },
      onClose: (ev) => retry(closeReason(ev), ev),
    }));
  };
  connect();
}

ensureToken(start).catch((e) => showError(`cannot reach headcastd: ${e.message}`));
