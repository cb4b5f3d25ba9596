// Drives an HTML replay in a real Chromium (playwright-core, the system's browser) for
// tests/web_replay.rs: every request that leaves the page is aborted and reported; for each
// time given it seeks there and reads window.pivot.state(); it reports console errors, whether
// the WebGL canvas shows anything, and keeps a screenshot.
//
// node replay.mjs PLAYWRIGHT_CORE CHROMIUM PAGE.html SCREENSHOT.png SHOT_T T...
// prints one JSON object on stdout.
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';

const [playwrightPath, chromiumPath, pagePath, shotPath, shotT, ...ts] = process.argv.slice(2);
const require = createRequire(import.meta.url);
const { chromium } = require(playwrightPath);

const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const out = { errors: [], requests: [], states: [], version: browser.version() };
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const url = pathToFileURL(pagePath).href;
  await page.route('**/*', (route) => {
    const u = route.request().url();
    if (u === url) return route.continue();
    out.requests.push(u);
    return route.abort();
  });
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') out.errors.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => out.errors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => { if (r.url() !== url && !out.requests.includes(r.url())) out.requests.push(r.url()); });
  await page.goto(url, { waitUntil: 'load' });
  // A notebook's output holds the replay in a sandboxed frame: drive the frame.
  const frame = await page.$('iframe.pivot-replay');
  const target = frame ? await frame.contentFrame() : page;
  out.framed = !!frame;
  await target.waitForFunction(() => window.pivot !== undefined, null, { timeout: 30000 });
  out.duration = await target.evaluate(() => window.pivot.duration);
  out.times = await target.evaluate(() => window.pivot.times.length);
  for (const t of ts) {
    const state = await target.evaluate(async (t) => { await window.pivot.seek(t); return window.pivot.state(); }, Number(t));
    out.states.push(state);
  }
  await target.evaluate(async (t) => { await window.pivot.seek(t); }, Number(shotT));
  // What the WebGL canvas shows: its distinct colours (a blank canvas has one).
  out.canvas_colors = await target.evaluate(() => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 16) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return seen.size;
  });
  out.title = await target.title();
  out.caption = await target.evaluate(() => document.getElementById('cap-title').textContent);
  out.scripts = await target.evaluate(() => document.scripts.length);
  out.injected = await target.evaluate(() => window.__pwned !== undefined || document.querySelector('b') !== null);
  // The page plays: a second of play moves time on.
  out.played = await target.evaluate(async () => {
    const t0 = window.pivot.state().t;
    await window.pivot.seek(0);
    window.pivot.play();
    await new Promise((r) => setTimeout(r, 600));
    window.pivot.pause();
    return window.pivot.state().t > t0 || window.pivot.state().t > 0;
  });
  await target.evaluate(async (t) => { await window.pivot.seek(t); }, Number(shotT));
  await page.screenshot({ path: shotPath });
} catch (e) {
  out.errors.push(`driver: ${e.message}`);
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(out) + '\n');
