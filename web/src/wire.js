// The headcast.v1 wire, for a page and for a worker alike (no window, no document): the
// messages (protobuf.js reading the very .proto the daemon is built from, served at
// /assets/headcast.proto) and one WebSocket per call (service/http/web_api.h describes the
// transport). protobuf.min.js must have run first (a page's <script>, a worker's import).

let rootPromise = null;
export function proto() {
  if (!rootPromise) {
    rootPromise = fetch('/assets/headcast.proto')
      .then((r) => { if (!r.ok) throw new Error(`cannot load headcast.proto: ${r.status}`); return r.text(); })
      .then((text) => {
        const root = globalThis.protobuf.parse(text, { keepCase: true }).root;
        const t = (n) => root.lookupType(`headcast.v1.${n}`);
        return {
          root,
          SubscribeRequest: t('SubscribeRequest'), AvatarUpdate: t('AvatarUpdate'),
          WatchPoseRequest: t('WatchPoseRequest'), Pose: t('Pose'),
          PushedFrame: t('PushedFrame'), FrameAck: t('FrameAck'),
          SessionState: root.lookupEnum('headcast.v1.SessionState').values,
          GuidanceArrow: root.lookupEnum('headcast.v1.GuidanceArrow').values,
        };
      })
      .catch((e) => { rootPromise = null; throw e; });  // the next call tries again
  }
  return rootPromise;
}

export function decode(type, data) {
  return type.toObject(type.decode(new Uint8Array(data)), { longs: Number, enums: Number, bytes: Uint8Array, defaults: true, arrays: true });
}

function base64url(s) {
  const bytes = new TextEncoder().encode(s);
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

// A readable sentence for a call's end (close code 4000 + gRPC code, service/http/web_api.h).
export function closeReason(ev) {
  if (ev.code === 1000) return 'finished';
  if (ev.code === 4016) return `not allowed: ${ev.reason || 'token required'}. Enter the daemon's token.`;
  if (ev.code >= 4000) return `headcastd refused: ${ev.reason} (gRPC code ${ev.code - 4000})`;
  if (ev.code === 1006) return ev.reason || 'the connection to headcastd was lost';  // a browser's 1006 has none
  return `closed (${ev.code}${ev.reason ? ': ' + ev.reason : ''})`;
}

// Opens /ws/headcast.v1.Headcast/<method> on this page's (or worker's) daemon with the
// token as a subprotocol, sends `request` (bytes) once open, then calls
// onMessage(ArrayBuffer) for every message and onClose(event) at the end.
export function openCall(method, request, { token = '', onMessage, onClose, query = '' }) {
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const protocols = ['headcast.v1'];
  if (token) protocols.push(`bearer.${base64url(token)}`);
  const ws = new WebSocket(`${scheme}://${location.host}/ws/headcast.v1.Headcast/${method}${query}`, protocols);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => { if (request) ws.send(request); };
  ws.onmessage = (ev) => onMessage(ev.data);
  ws.onclose = (ev) => onClose && onClose(ev);
  return ws;
}

export function nowUnixUs() { return (performance.timeOrigin + performance.now()) * 1000; }
