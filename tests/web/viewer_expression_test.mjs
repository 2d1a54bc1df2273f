// Live expression in the browser (issue 12): headcastd plays the synthetic mouth-open clip
// (tools/make_mouth_open_video: an ICT head whose jaw opens and closes, with each frame's
// true jawOpen in a JSON sidecar) as its camera; the viewer page applies every tracked
// frame's Pose.expression_weights to the avatar's 53 morph targets. Checked against the
// clip's script, by each frame's source time: while the mouth is held open, the median
// jawOpen the page draws with is above 0.5; once it has closed again, every frame is below
// 0.2. The first pass of the clip is left out (the session starts and the tracker finds the
// face in it). A page that drew no weights, or another target's, shows ~0 and fails.
// The daemon solves against the session's reconstructed shape, calibrated on the frontal
// frame it was made from (ExpressionSolver::calibrate_neutral). Uncalibrated, the held-open
// median was 0.49-0.71 over six runs and whole held-open phases read 0.44-0.47; calibrated,
// every held-open frame was above 0.5 in six runs on a loaded machine (median 0.62-0.71,
// lowest 0.51-0.55, closed again at most 0.13). The bound stays on the median: a frame
// that dlib refits in a new box (re-detection) can still dip.
// Usage: node viewer_expression_test.mjs HEADCASTD CLIP.avi   (CLIP.json beside it)
import { closeBrowser, loadPuppeteer, startDaemon, stopDaemon, launch, waitFor, check, logPageErrors, skip } from './harness.mjs';
import fs from 'node:fs';
import path from 'node:path';

const puppeteer = loadPuppeteer();
const [headcastd, clip] = process.argv.slice(2).map((a) => path.resolve(a));
const sidecarPath = clip.replace(/\.avi$/, '.json');
if (!fs.existsSync(clip) || !fs.existsSync(sidecarPath)) skip(`no mouth-open clip at ${clip}`);
const sidecar = JSON.parse(fs.readFileSync(sidecarPath, 'utf8'));
const clipUs = sidecar.clip_s * 1e6;  // the script repeats every clip_s (also within a file of several loops)
const [openFrom, openTo] = sidecar.held_open_s;
const [closedFrom, closedTo] = sidecar.closed_again_s;
let daemon, browser;
try {
  daemon = await startDaemon(headcastd, ['--source', `file:${clip}?loop=1&realtime=1`, '--texture-size', '256']);
  browser = await launch(puppeteer);
  const viewer = await browser.newPage();
  logPageErrors(viewer, 'viewer');
  await viewer.setViewport({ width: 640, height: 480 });
  await viewer.goto(`${daemon.url}/viewer?render_fps=4`);
  await waitFor(viewer, 'the avatar has its 53 morph targets', () => window.__hc.view.state.morphTargets === 53, undefined, 60000);
  // Three more passes of the clip after the first.
  const enough = (log, us) => log.length > 0 && log[log.length - 1].t_us >= us;
  await waitFor(viewer, 'expression weights of four passes of the clip',
                (us) => { const l = window.__hc.expressionLog || []; return l.length > 0 && l[l.length - 1].t_us >= us; },
                4 * clipUs, 120000);
  const log = await viewer.evaluate(() => window.__hc.expressionLog);
  check(enough(log, 4 * clipUs), `${log.length} tracked frames drawn with expression weights (the last: ${JSON.stringify(log[log.length - 1])})`);
  const open = [], closed = [], lowOpen = [];
  for (const { t_us, jawOpen } of log) {
    if (t_us < clipUs || typeof jawOpen !== 'number') continue;  // the first pass
    const t = (t_us % clipUs) / 1e6;
    if (t >= openFrom && t <= openTo) {
      open.push(jawOpen);
      if (jawOpen <= 0.5) lowOpen.push(`${(t_us / 1e6).toFixed(2)} s: ${jawOpen.toFixed(2)}`);
    }
    if (t >= closedFrom && t <= closedTo) closed.push(jawOpen);
  }
  check(open.length >= 15 && closed.length >= 15, `${open.length} frames held open, ${closed.length} closed again`);
  open.sort((a, b) => a - b);
  const above = open.filter((w) => w > 0.5).length;
  check(open[open.length >> 1] > 0.5,
        `while the mouth is held open the page draws jawOpen above 0.5 at the median (${above} of ${open.length} frames above, median ${open[open.length >> 1].toFixed(2)}, lowest ${open[0].toFixed(2)}${lowOpen.length ? '; at or below 0.5: ' + lowOpen.join(', ') : ''})`);
  const highest = Math.max(...closed);
  check(highest < 0.2, `once the mouth has closed again the page draws jawOpen below 0.2 (highest ${highest.toFixed(2)})`);
} finally {
  if (browser) await closeBrowser(browser);
  await stopDaemon(daemon);
}
process.exit(process.exitCode ?? 0);
