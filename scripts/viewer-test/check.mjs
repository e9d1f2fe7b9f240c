// Opens an mps viewer page (`mps assemble … -o PAGE.html`) from file:// in headless
// Chromium (Debian's /usr/bin/chromium, driven by puppeteer-core; nothing is downloaded)
// and checks it:
//
// - the page makes no request but for itself (every other request is blocked and
//   counted), and logs no console error and throws no page error;
// - window.mpsViewer becomes ready; at each frame of EXPECTED.json it seeks there and
//   compares every joint listed with the viewer's world position (metres), within
//   --tolerance-m (default 0.001);
// - a screenshot (saved to --screenshot PATH) is not blank: many colours, and a good
//   share of pixels that are not the background.
//
// It prints a JSON summary on stdout, with the joint the viewer follows (`hips`) and the
// number of bones it draws (`bones`).
//
// Usage: node check.mjs PAGE.html [--expect EXPECTED.json] [--screenshot OUT.png]
//        [--tolerance-m 0.001]
// EXPECTED.json: {"frames": [f, …], "joints": [{"Name": [x, y, z], …}, …]} (one map per
// frame). Prints one JSON summary line; exits 1 with `error:` lines on failure.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import puppeteer from 'puppeteer-core';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const v = args[i + 1];
  args.splice(i, 2);
  return v;
};
const expectPath = option('--expect', null);
const screenshotPath = option('--screenshot', null);
const tolerance = Number(option('--tolerance-m', '0.001'));
const browserPath = option('--browser', process.env.CHROMIUM || '/usr/bin/chromium');
if (args.length !== 1) {
  console.error('usage: node check.mjs PAGE.html [--expect EXPECTED.json] [--screenshot OUT.png] [--tolerance-m M]');
  process.exit(2);
}
const pageUrl = pathToFileURL(path.resolve(args[0])).href;
const expected = expectPath ? JSON.parse(fs.readFileSync(expectPath, 'utf8')) : { frames: [], joints: [] };

const errors = [];
const requests = [];
const browser = await puppeteer.launch({
  executablePath: browserPath,
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader', '--window-size=1200,800'],
});
const summary = { page: args[0], requests: 0, frames: null, fps: null, checked: [], max_error_m: 0 };
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1200, height: 800 });
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  await page.setRequestInterception(true);
  page.on('request', (r) => {
    requests.push(r.url());
    if (r.url() === pageUrl) r.continue();
    else r.abort('blockedbyclient');
  });
  await page.goto(pageUrl, { waitUntil: 'load' });
  await page.waitForFunction(() => window.mpsViewer && (window.mpsViewer.ready || window.mpsViewer.error), { timeout: 30000 });
  const state = await page.evaluate(() => ({ ready: mpsViewer.ready, error: mpsViewer.error, frames: mpsViewer.frames, fps: mpsViewer.fps }));
  if (!state.ready) throw new Error('the viewer did not start: ' + state.error);
  summary.frames = state.frames;
  summary.fps = state.fps;
  Object.assign(summary, await page.evaluate(() => mpsViewer.body()));
  for (const f of expected.frames) {
    if (!(f >= 0 && f < state.frames)) errors.push(`frame ${f} is outside the page's ${state.frames} frames`);
  }
  for (let k = 0; k < expected.frames.length; k++) {
    const f = expected.frames[k];
    const got = await page.evaluate(async (frame) => { await mpsViewer.seek(frame); return mpsViewer.joints(); }, f);
    let worst = 0, worstName = '';
    for (const [name, want] of Object.entries(expected.joints[k])) {
      const have = got[name];
      if (!have) { errors.push(`frame ${f}: the page has no joint ${name}`); continue; }
      const d = Math.hypot(have[0] - want[0], have[1] - want[1], have[2] - want[2]);
      if (d > worst) { worst = d; worstName = name; }
      if (!(d <= tolerance)) errors.push(`frame ${f}: ${name} is ${(d * 1000).toFixed(3)} mm from forward kinematics (page ${have.map((v) => v.toFixed(4))}, expected ${want.map((v) => v.toFixed(4))})`);
    }
    summary.checked.push({ frame: f, joints: Object.keys(expected.joints[k]).length, max_error_m: worst, worst_joint: worstName });
    summary.max_error_m = Math.max(summary.max_error_m, worst);
  }
  // The screenshot: a third of the way through, paused.
  await page.evaluate(async (frame) => { await mpsViewer.seek(frame); }, Math.floor(state.frames / 3));
  const png = await page.screenshot({ type: 'png' });
  if (screenshotPath) fs.writeFileSync(screenshotPath, png);
  summary.screenshot = await pixelStats(png);
  if (summary.screenshot.colours < 20 || summary.screenshot.foreground < 0.01) {
    errors.push(`the screenshot looks blank: ${JSON.stringify(summary.screenshot)}`);
  }
  await page.close();
} catch (e) {
  errors.push(e.message);
} finally {
  await browser.close();
}
const extra = requests.filter((u) => u !== pageUrl);
summary.requests = extra.length;
for (const u of extra) errors.push('network request: ' + u);
console.log(JSON.stringify(summary));
for (const e of errors) console.error('error: ' + e);
process.exit(errors.length ? 1 : 0);

// Distinct colours (quantised to 5 bits a channel) and the share of pixels more than a
// little away from the page background, decoded by the browser in a page of its own.
async function pixelStats(png) {
  const page = await browser.newPage();
  try {
    return await page.evaluate(async (b64) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width; c.height = img.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      const d = ctx.getImageData(0, 0, c.width, c.height).data;
      const colours = new Set();
      let fg = 0;
      const [br, bg, bb] = [0xfb, 0xfa, 0xf7];
      for (let i = 0; i < d.length; i += 4) {
        colours.add(((d[i] >> 3) << 10) | ((d[i + 1] >> 3) << 5) | (d[i + 2] >> 3));
        if (Math.abs(d[i] - br) + Math.abs(d[i + 1] - bg) + Math.abs(d[i + 2] - bb) > 30) fg++;
      }
      return { width: c.width, height: c.height, colours: colours.size, foreground: fg / (d.length / 4) };
    }, Buffer.from(png).toString('base64'));
  } finally {
    await page.close();
  }
}
