// CesiumJS loads pivot's CZML (docs/exports.md, "Opening the files") in headless Chromium, offline.
//
//     node cesium_load.mjs OUT.json A.czml [B.czml ...]
//
// PIVOT_CHROMIUM (the browser), PIVOT_PLAYWRIGHT (node_modules/playwright-core) and PIVOT_CESIUM
// (node_modules/cesium) say where the tools are. The page and Cesium's built files are served by
// Playwright from disk under an origin of their own (http://pivot.test, a name that resolves
// nowhere); every other request is aborted and fails the run, as does any page error. Per file,
// OUT.json gets the viewer's clock, and per entity its position at the clock's start and stop:
// the inertial values the file holds, and the Earth-fixed ones the viewer draws.

import { createRequire } from 'node:module';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';

// recipe: begin
async function showManeuver(url) {
  Cesium.Ion.defaultAccessToken = 'offline'; // no Cesium ion: no imagery, terrain or geocoder
  const viewer = new Cesium.Viewer('cesiumContainer', {
    baseLayer: false,
    baseLayerPicker: false,
    geocoder: false,
  });
  const dataSource = await viewer.dataSources.add(Cesium.CzmlDataSource.load(url));
  // INERTIAL to Earth-fixed by the IAU 2006 tables (Build/Cesium/Assets), not the TEME fallback.
  const clock = dataSource.clock;
  await Cesium.Transforms.preloadIcrfFixed(
    new Cesium.TimeInterval({ start: clock.startTime, stop: clock.stopTime }),
  );
  return { viewer, dataSource };
}
// recipe: end

/// In the page: the recipe, one frame drawn at the stop, and what Cesium holds.
async function inspect(url) {
  const { viewer, dataSource } = await showManeuver(url);
  const iso = (t) => Cesium.JulianDate.toIso8601(t, 6);
  const v = (p) => (p ? [p.x, p.y, p.z] : null);
  const times = { start: viewer.clock.startTime, stop: viewer.clock.stopTime };
  viewer.clock.currentTime = times.stop;
  viewer.render();
  const entities = {};
  for (const e of dataSource.entities.values) {
    const row = { name: e.name ?? null };
    for (const [key, t] of Object.entries(times)) {
      if (e.position) {
        row[key] = v(e.position.getValueInReferenceFrame(t, Cesium.ReferenceFrame.INERTIAL));
        row[`${key}_fixed`] = v(e.position.getValue(t));
        const m = Cesium.Transforms.computeIcrfToFixedMatrix(t);
        const inertial = e.position.getValueInReferenceFrame(t, Cesium.ReferenceFrame.INERTIAL);
        row[`${key}_icrf_to_fixed`] = m && inertial
          ? v(Cesium.Matrix3.multiplyByVector(m, inertial, new Cesium.Cartesian3())) : null;
      }
      if (e.polyline) row[`${key}_polyline`] = e.polyline.positions.getValue(t).map(v);
    }
    entities[e.id] = row;
  }
  return {
    cesium: Cesium.VERSION,
    clock: [iso(times.start), iso(times.stop)],
    data_clock: [iso(dataSource.clock.startTime), iso(dataSource.clock.stopTime)],
    entities,
  };
}

const env = (k) => {
  const v = process.env[k];
  if (!v) {
    console.error(`${k} is not set`);
    process.exit(2);
  }
  return v;
};

const [out, ...czmls] = process.argv.slice(2);
if (!out || czmls.length === 0) {
  console.error('usage: node cesium_load.mjs OUT.json A.czml [B.czml ...]');
  process.exit(2);
}
const { chromium } = createRequire(import.meta.url)(env('PIVOT_PLAYWRIGHT'));
const built = join(env('PIVOT_CESIUM'), 'Build', 'Cesium');
const ORIGIN = 'http://pivot.test';
const PAGE = `<!doctype html><html><head><meta charset="utf-8">
<script>window.CESIUM_BASE_URL = '/cesium/';</script>
<script src="/cesium/Cesium.js"></script>
<link rel="stylesheet" href="/cesium/Widgets/widgets.css">
</head><body style="margin:0"><div id="cesiumContainer" style="width:480px;height:320px"></div>
<script>${showManeuver}\n${inspect}</script></body></html>`;

const browser = await chromium.launch({
  executablePath: env('PIVOT_CHROMIUM'),
  args: [
    '--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-background-networking', '--disable-component-update', '--no-first-run',
  ],
});
const left = [];
const errors = [];
const results = [];
try {
  const context = await browser.newContext();
  let czml = null;
  await context.route('**/*', (route) => {
    const url = new URL(route.request().url());
    if (url.origin !== ORIGIN) {
      left.push(url.href);
      return route.abort();
    }
    const path = decodeURIComponent(url.pathname);
    if (path === '/') return route.fulfill({ contentType: 'text/html', body: PAGE });
    if (path === '/maneuver.czml') return route.fulfill({ contentType: 'application/json', path: czml });
    if (path.startsWith('/cesium/') && !path.includes('..')) {
      return route.fulfill({ path: join(built, path.slice('/cesium/'.length)) });
    }
    errors.push(`not served: ${url.href}`);
    return route.fulfill({ status: 404, body: '' });
  });
  for (const file of czmls) {
    czml = file;
    const page = await context.newPage();
    page.on('pageerror', (e) => errors.push(`${file}: ${e}`));
    page.on('console', (m) => {
      if (m.type() === 'error') errors.push(`${file}: console: ${m.text()}`);
    });
    page.on('requestfailed', (r) => {
      if (!left.includes(r.url())) errors.push(`${file}: failed: ${r.url()}`);
    });
    await page.goto(`${ORIGIN}/`);
    results.push({ file, ...(await page.evaluate((u) => inspect(u), '/maneuver.czml')) });
    await page.close();
  }
} catch (e) {
  errors.push(String(e));
} finally {
  await browser.close();
}
writeFileSync(out, JSON.stringify({ results, left, errors }));
for (const u of left) console.error(`request leaving the page aborted: ${u}`);
for (const e of errors) console.error(e);
process.exit(left.length || errors.length ? 1 : 0);
