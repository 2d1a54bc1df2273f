// The viewer `/viewer?session=ID` (no session: follow the kiosk): the avatar as a remote
// client embeds it. It joins late and gets the current state, follows every update, and
// with a headset browser enters VR (three.js VRButton).
import { VRButton } from '/assets/VRButton.js';
import { proto, call, decode, closeReason, ensureToken, showError } from './headcast.js';
import { AvatarView, viewOptionsFromUrl } from './avatar_view.js';
import { subscribeAvatar } from './avatar_stream.js';

const session = new URLSearchParams(location.search).get('session') || '';
const view = new AvatarView(document.getElementById('avatar'), { spin: 0, xr: true, ...viewOptionsFromUrl() });
window.__hc.view = view;
document.body.appendChild(VRButton.createButton(view.renderer));
let current = '';

async function start() {
  const P = await proto();
  await subscribeAvatar(view, {
    session,
    onStatus: (s, id) => {
      current = id;
      window.__hc.status = s;
      const state = { 1: 'live', 2: 'finished', 3: 'discarded' }[s.state] || '';
      document.getElementById('status').textContent = `session ${id} (${state}) · mesh v${s.mesh_version} · texture v${s.texture_version}`;
    },
    onEnd: (text, ev) => {
      window.__hc.ended = { code: ev.code, text };
      if (ev.code === 1000) document.getElementById('status').textContent += ' · the session has ended';
      else showError(text);
    },
    onError: showError,
  });
  // Live expression: the weights of every tracked frame of this session (latest-wins).
  call('WatchPose', P.WatchPoseRequest.encode({}).finish(), {
    onMessage: (data) => {
      const pose = decode(P.Pose, data);
      if (pose.session_id !== current || pose.expression_weights.length === 0) return;
      view.setExpression(pose.expression_weights);
      // What the page drew, by the frame's source time: the browser test of the mouth-open
      // clip reads it (tests/web/viewer_expression_test.mjs); the newest 2000 are kept.
      const log = window.__hc.expressionLog || (window.__hc.expressionLog = []);
      log.push({ t_us: pose.timestamp_us, jawOpen: view.influence('jawOpen') });
      if (log.length > 2000) log.shift();
    },
  });
}

ensureToken(start).catch((e) => showError(`cannot reach headcastd: ${e.message}`));
