// Subscribe (one WebSocket) feeding an AvatarView: status, topology, mesh and texture
// updates in the order the daemon sends them, each applied before the next (decoding is
// asynchronous), so a page never shows a mesh of one session on another's topology.
import { proto, call, decode, closeReason, nowUnixUs } from './headcast.js';

// session: '' follows the kiosk. onStatus(SessionStatus, session_id); onEnd(text, event).
export async function subscribeAvatar(view, { session = '', skipTexture = false, onStatus, onEnd, onError }) {
  const P = await proto();
  const subscribedUs = nowUnixUs();
  let chain = Promise.resolve();
  view.onError = onError;
  view.onRendered = ({ version, ready, hash }) => {
    // Versions made before this page joined measure its lateness, not delivery.
    if (ready >= subscribedUs) window.__hc.latency.mesh_ms.push((nowUnixUs() - ready) / 1000);
    window.__hc.rendered = { version, session: view.state.session };
    (window.__hc.renderedHistory = window.__hc.renderedHistory || []).push({ session: view.state.session, version, hash });
  };
  const request = P.SubscribeRequest.encode({ session_id: session, encoding: 3, skip_texture: skipTexture }).finish();
  return call('Subscribe', request, {
    onMessage: (data) => {
      // Where a mesh's delivery time goes (ready -> arrived -> applied -> rendered): the
      // browser test reports each stage (tests/web/kiosk_viewer_test.mjs).
      const arrivedUs = nowUnixUs();
      chain = chain.then(async () => {
        const u = decode(P.AvatarUpdate, data);
        window.__hc.updates = (window.__hc.updates || 0) + 1;
        if (u.status) onStatus && onStatus(u.status, u.session_id);
        else if (u.topology) view.setTopology(u.topology, u.session_id);
        else if (u.mesh) {
          await view.setMesh(u.mesh);
          const ready = u.mesh.ready_unix_us;
          if (ready >= subscribedUs) {
            const l = window.__hc.latency;
            (l.mesh_arrived_ms = l.mesh_arrived_ms || []).push((arrivedUs - ready) / 1000);
            (l.mesh_applied_ms = l.mesh_applied_ms || []).push((nowUnixUs() - ready) / 1000);
          }
        } else if (u.texture) view.addTextureChunk(u.texture);
      }).catch((e) => onError && onError(`a message from headcastd could not be shown: ${e.message}`));
    },
    onClose: (ev) => { chain.then(() => onEnd && onEnd(closeReason(ev), ev)); },
  });
}
