// What every page shares: the headcast.v1 messages (protobuf.js reading the very .proto
// the daemon is built from, served at /assets/headcast.proto), the token, and one
// WebSocket per call (service/http/web_api.h describes the transport).
/* global protobuf */

let rootPromise = null;
export function proto() {
  if (!rootPromise) {
    rootPromise = fetch('/assets/headcast.proto')
      .then((r) => { if (!r.ok) throw new Error(`cannot load headcast.proto: ${r.status}`); return r.text(); })
      .then((text) => {
        const root = protobuf.parse(text, { keepCase: true }).root;
        const t = (n) => root.lookupType(`headcast.v1.${n}`);
        return {
          root,
          SubscribeRequest: t('SubscribeRequest'), AvatarUpdate: t('AvatarUpdate'),
          WatchPoseRequest: t('WatchPoseRequest'), Pose: t('Pose'),
          PushedFrame: t('PushedFrame'), FrameAck: t('FrameAck'),
          SessionState: root.lookupEnum('headcast.v1.SessionState').values,
          GuidanceArrow: root.lookupEnum('headcast.v1.GuidanceArrow').values,
        };
      });
  }
  return rootPromise;
}

export function decode(type, data) {
  return type.toObject(type.decode(new Uint8Array(data)), { longs: Number, enums: Number, bytes: Uint8Array, defaults: true, arrays: true });
}

const TOKEN_KEY = 'headcast.token';
export function token() { return sessionStorage.getItem(TOKEN_KEY) || ''; }
export function setToken(t) { sessionStorage.setItem(TOKEN_KEY, t); }

function base64url(s) {
  const bytes = new TextEncoder().encode(s);
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

// Whether the daemon wants a token (--token-file); the page then shows the token form.
export async function tokenRequired() {
  const r = await fetch('/api/config');
  return (await r.json()).token_required;
}

// A readable sentence for a call's end (close code 4000 + gRPC code, service/http/web_api.h).
export function closeReason(ev) {
  if (ev.code === 1000) return 'finished';
  if (ev.code === 4016) return `not allowed: ${ev.reason || 'token required'}. Enter the daemon's token.`;
  if (ev.code >= 4000) return `headcastd refused: ${ev.reason} (gRPC code ${ev.code - 4000})`;
  if (ev.code === 1006) return 'the connection to headcastd was lost';
  return `closed (${ev.code}${ev.reason ? ': ' + ev.reason : ''})`;
}

// Opens /ws/headcast.v1.Headcast/<method>, sends `request` (bytes) once open, then calls
// onMessage(ArrayBuffer) for every message and onClose(event) at the end.
export function call(method, request, { onMessage, onClose, query = '' }) {
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const protocols = ['headcast.v1'];
  if (token()) protocols.push(`bearer.${base64url(token())}`);
  const ws = new WebSocket(`${scheme}://${location.host}/ws/headcast.v1.Headcast/${method}${query}`, protocols);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => { if (request) ws.send(request); };
  ws.onmessage = (ev) => onMessage(ev.data);
  ws.onclose = (ev) => onClose && onClose(ev);
  return ws;
}

// fetch() with the token as gRPC sends it.
export function authedFetch(url) {
  const headers = token() ? { Authorization: `Bearer ${token()}` } : {};
  return fetch(url, { headers });
}

// The token form (#token-form, #token-input) and error line (#error) every page has.
export async function ensureToken(onReady) {
  const form = document.getElementById('token-form');
  const needed = await tokenRequired();
  form.onsubmit = (e) => {
    e.preventDefault();
    setToken(document.getElementById('token-input').value.trim());
    form.hidden = true;
    showError('');
    onReady();
  };
  if (!needed || token()) { form.hidden = true; onReady(); return; }
  form.hidden = false;
  window.__hc.errors.push('token required');
}

export function showError(text) {
  const el = document.getElementById('error');
  el.textContent = text;
  el.hidden = !text;
  if (text) { window.__hc.errors.push(text); document.getElementById('token-form').hidden = !/token/.test(text); }
}

// What the browser tests read (tests/web/): counters and figures, never used by the pages.
window.__hc = window.__hc || { errors: [], latency: { camera_ms: [], mesh_ms: [] } };

export function nowUnixUs() { return (performance.timeOrigin + performance.now()) * 1000; }
