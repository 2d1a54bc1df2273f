// What every page shares: the headcast.v1 wire (wire.js, which a worker shares too), the
// token, its form and the error line.
import { proto, decode, closeReason, openCall, nowUnixUs } from './wire.js';

export { proto, decode, closeReason, nowUnixUs };

const TOKEN_KEY = 'headcast.token';
export function token() { return sessionStorage.getItem(TOKEN_KEY) || ''; }
export function setToken(t) { sessionStorage.setItem(TOKEN_KEY, t); }

// Whether the daemon wants a token (--token-file); the page then shows the token form.
export async function tokenRequired() {
  const r = await fetch('/api/config');
  return (await r.json()).token_required;
}

// One WebSocket call with this page's token (wire.js: openCall).
export function call(method, request, { onMessage, onClose, query = '' }) {
  return openCall(method, request, { token: token(), onMessage, onClose, query });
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

