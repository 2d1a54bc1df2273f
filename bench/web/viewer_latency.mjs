// Mesh version ready -> rendered in the viewer, one client on loopback (issue 12's target:
// <= 150 ms): headcastd on the bundled sample, ONE viewer page in the browser's front tab
// (a background tab gets no animation frames, so the kiosk browser test cannot measure
// its viewer; docs/PERFORMANCE.md), following the kiosk from before the first face, for
// one pass of the sample. Prints the stages (the daemon's ready stamp -> the message
// arrived -> its positions applied -> the first frame drawn with them, after a 1-pixel
// readPixels) as JSON. A measurement, not a test: it asserts nothing.
// Usage: node bench/web/viewer_latency.mjs HEADCASTD [SECONDS=40] [headcastd flags...]
// (e.g. --texture-size 2048, the booth's default; the default here is 256 like the tests).
// HEADCAST_VIEWER_QUERY adds to the page's query, e.g. render=gpu to measure the page's
// GPU way of drawing in software WebGL (web/src/avatar_view.js).
import { closeBrowser, loadPuppeteer, startDaemon, stopDaemon, launch, logPageErrors, summary } from '../../tests/web/harness.mjs';

const puppeteer = loadPuppeteer();
const [headcastd, seconds = '40', ...flags] = process.argv.slice(2);
if (!headcastd) {
  console.error('usage: node bench/web/viewer_latency.mjs HEADCASTD [SECONDS] [headcastd flags...]');
  process.exit(2);
}
const args = flags.length ? flags : ['--texture-size', '256'];
let daemon, browser;
try {
  daemon = await startDaemon(headcastd, ['--gone-timeout', '3', ...args]);
  browser = await launch(puppeteer);
  const viewer = await browser.newPage();
  logPageErrors(viewer, 'viewer');
  await viewer.setViewport({ width: 640, height: 480 });
  // Main-thread tasks over 50 ms (the browser's long tasks): what delays a message.
  await viewer.evaluateOnNewDocument(() => {
    window.__longTasks = [];
    new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__longTasks.push(e.duration); }).observe({ entryTypes: ['longtask'] });
  });
  const query = process.env.HEADCAST_VIEWER_QUERY || '';
  await viewer.goto(`${daemon.url}/viewer${query ? '?' + query : ''}`);
  await new Promise((r) => setTimeout(r, Number(seconds) * 1000));
  const l = await viewer.evaluate(() => window.__hc.latency);
  const result = {
    seconds: Number(seconds),
    daemon_flags: args.join(' '),
    render: await viewer.evaluate(() => window.__hc.view.state.render),
    mesh_ready_to_arrived: summary(l.mesh_arrived_ms || []),
    mesh_ready_to_applied: summary(l.mesh_applied_ms || []),
    mesh_ready_to_rendered: summary(l.mesh_ms || []),
    long_tasks: summary(await viewer.evaluate(() => window.__longTasks)),
  };
  console.log(JSON.stringify(result, null, 2));
} finally {
  if (browser) await closeBrowser(browser);
  await stopDaemon(daemon);
}
