// The phone page in headless Chromium whose fake camera plays the bundled sample (a Y4M
// made by tools/make_fake_camera): its frames go into PushFrames, are acknowledged, and
// the daemon, whose own camera is absent, reconstructs the clip's person from them. The
// page shows the daemon's guidance. Runs over HTTPS (a phone's browser allows the camera
// only in a secure context) with a certificate made by scripts/make-cert.sh.
// Usage: node phone_test.mjs HEADCASTD FAKE_CAMERA.y4m CERT_DIR
import { closeBrowser, loadPuppeteer, startDaemon, stopDaemon, launch, waitFor, check, logPageErrors, skip } from './harness.mjs';
import fs from 'node:fs';
import { execFileSync } from 'node:child_process';
import path from 'node:path';

const puppeteer = loadPuppeteer();
const [headcastd, y4m, certDir] = process.argv.slice(2).map((a) => path.resolve(a));  // Chromium wants an absolute clip path
if (!fs.existsSync(y4m)) skip(`no fake camera clip at ${y4m}`);
const here = path.dirname(new URL(import.meta.url).pathname);
if (!fs.existsSync(path.join(certDir, 'cert.pem')))
  execFileSync('bash', [path.join(here, '../../scripts/make-cert.sh'), '--out', certDir], { stdio: 'inherit' });
let daemon, browser;
try {
  // No camera of its own (a V4L2 device that does not exist is waited for): every face
  // the daemon sees comes from the phone page.
  daemon = await startDaemon(headcastd, ['--source', 'v4l2:/dev/video-none-here', '--texture-size', '0',
    '--tls-cert', path.join(certDir, 'cert.pem'), '--tls-key', path.join(certDir, 'key.pem')]);
  check(daemon.url.startsWith('https://'), `the pages are served over HTTPS with the daemon's TLS options (${daemon.url})`);
  browser = await launch(puppeteer, ['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream',
    `--use-file-for-fake-video-capture=${y4m}`, '--ignore-certificate-errors']);
  const phone = await browser.newPage();
  logPageErrors(phone, 'phone');
  await phone.goto(`${daemon.url}/phone?fps=8`);
  await waitFor(phone, 'the daemon acknowledges pushed frames', () => window.__hc.push && window.__hc.push.ok >= 10);
  const status = await waitFor(phone, 'the daemon reconstructs the person the phone films', () => window.__hc.status && window.__hc.status.mesh_version >= 1 && window.__hc.status, undefined, 60000);
  check(status.slots[0].filled, `the frontal slot is filled from the phone's frames (mesh v${status.mesh_version})`);
  // The shown text and the latest status in one read: a status that arrives in between
  // (the guidance moves on as the slots fill) changes both at once.
  const [guidance, latest] = await phone.evaluate(() => [document.getElementById('guidance-text').textContent, window.__hc.status.guidance]);
  check(guidance.length > 0 && guidance === latest, `the phone shows the daemon's guidance ("${guidance}")`);
  const push = await phone.evaluate(() => window.__hc.push);
  check(push.ok >= 10, `${push.ok} of ${push.sent} frames taken, ${push.refused} refused${push.lastRefusal ? ' (' + push.lastRefusal + ')' : ''}`);
  if (process.env.HEADCAST_SCREENSHOTS) await phone.screenshot({ path: path.join(process.env.HEADCAST_SCREENSHOTS, 'phone.png') });
} finally {
  if (browser) await closeBrowser(browser);
  await stopDaemon(daemon);
}
process.exit(process.exitCode ?? 0);
