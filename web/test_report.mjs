// test_report.mjs DIR - loads DIR/report.html in Debian's headless Chromium (playwright-core,
// no browser download) twice: served from localhost, and from file:// with every request that
// is not file:, data: or blob: refused (the page must need nothing from outside). Asserts:
//   - no console errors and no page errors, and the 3D view reports ready;
//   - the 3D canvas is not blank: the luminance variance of a screenshot of it;
//   - switching to AO only changes the picture (mean absolute difference of two screenshots);
//   - every figure on the page (data-key, data-value) equals report.json's value at that path,
//     the text shown agrees with it, and the key figures are all there.
// Exit 0 when every check passes; prints one line per check. MB_CHROMIUM overrides the browser.
import { chromium } from 'playwright-core';
import { createServer } from 'node:http';
import { readFileSync, existsSync } from 'node:fs';
import { join, resolve, extname } from 'node:path';

const dir = resolve(process.argv[2] || '.');
const executablePath = process.env.MB_CHROMIUM || '/usr/bin/chromium';
const report = JSON.parse(readFileSync(join(dir, 'report.json'), 'utf8'));
let failures = 0;
function check(ok, what) {
  console.log((ok ? 'ok   ' : 'FAIL ') + what);
  if (!ok) failures++;
}
if (!existsSync(executablePath)) {
  console.error(`test_report: ${executablePath}: no Chromium (scripts/setup.sh installs Debian's chromium)`);
  process.exit(1);
}

function lookup(obj, path) {
  return path.split('.').reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), obj);
}

// Statistics of PNG screenshots, decoded by the page itself (no image library in node).
async function pixelStats(page, pngs) {
  return page.evaluate(async (list) => {
    const decode = async (b64) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, c.width, c.height).data;
    };
    const images = await Promise.all(list.map(decode));
    const lum = (d, i) => 0.2126 * d[i] + 0.7152 * d[i + 1] + 0.0722 * d[i + 2];
    const out = images.map((d) => {
      let s = 0, s2 = 0, n = d.length / 4;
      for (let i = 0; i < d.length; i += 4) { const l = lum(d, i); s += l; s2 += l * l; }
      const mean = s / n;
      return { mean, variance: s2 / n - mean * mean };
    });
    if (images.length === 2 && images[0].length === images[1].length) {
      let diff = 0;
      for (let i = 0; i < images[0].length; i += 4) diff += Math.abs(lum(images[0], i) - lum(images[1], i));
      out.meanAbsDiff = diff / (images[0].length / 4);
    }
    return { stats: out, meanAbsDiff: out.meanAbsDiff };
  }, pngs.map((b) => b.toString('base64')));
}

async function exercise(browser, url, label, offline) {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  const outside = [];
  if (offline)
    await context.route('**/*', (route) => {
      const u = route.request().url();
      if (/^(file|data|blob):/.test(u)) return route.continue();
      outside.push(u);
      return route.abort();
    });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.mbView && (window.mbView.ready || window.mbView.error), null,
                             { timeout: 30000 });
  const state = await page.evaluate(() => ({ ready: window.mbView.ready, error: window.mbView.error }));
  check(state.ready && !state.error, `${label}: the 3D view is ready (${Date.now() - t0} ms)` +
        (state.error ? `: ${state.error}` : ''));
  const canvas = page.locator('#mb-canvas');
  const full = await canvas.screenshot();
  await page.click('#modes button[data-mode="ao"]');
  const mode = await page.evaluate(() => window.mbView.mode);
  const ao = await canvas.screenshot();
  const { stats, meanAbsDiff } = await pixelStats(page, [full, ao]);
  check(stats[0].variance > 20, `${label}: the canvas is not blank (luminance variance ${stats[0].variance.toFixed(1)}, mean ${stats[0].mean.toFixed(1)})`);
  check(mode === 'ao' && meanAbsDiff > 2, `${label}: AO only changes the picture (mode ${mode}, mean |difference| ${meanAbsDiff.toFixed(2)} of 255)`);
  await page.click('#modes button[data-mode="full"]');
  const back = await canvas.screenshot();
  const again = await pixelStats(page, [full, back]);
  check(again.meanAbsDiff < 0.5, `${label}: back to full material gives the first picture again (mean |difference| ${again.meanAbsDiff.toFixed(3)})`);
  for (const other of ['roughness', 'metallic']) {
    await page.click(`#modes button[data-mode="${other}"]`);
    check(await page.evaluate(() => window.mbView.mode) === other, `${label}: the ${other} only toggle switches the view`);
  }
  if (offline) check(outside.length === 0, `${label}: nothing requested from outside (${outside.length}: ${outside.slice(0, 3).join(' ')})`);
  check(errors.length === 0, `${label}: no console errors (${errors.length}${errors.length ? ': ' + errors.slice(0, 3).join(' | ') : ''})`);
  await context.close();
  return page;
}

async function figures(browser, url) {
  const page = await browser.newPage();
  await page.goto(url, { waitUntil: 'load' });
  const shown = await page.$$eval('[data-key]', (els) => els.map((e) => ({ key: e.dataset.key, value: e.dataset.value, text: e.textContent })));
  let bad = [];
  for (const f of shown) {
    const want = lookup(report, f.key);
    const got = JSON.parse(f.value);
    if (JSON.stringify(got) !== JSON.stringify(want)) { bad.push(`${f.key}: page ${f.value}, report ${JSON.stringify(want)}`); continue; }
    if (typeof want === 'number') {
      const number = parseFloat(f.text.replace(/,/g, ''));
      const close = Number.isInteger(want) ? number === want : Math.abs(number - want) <= 5e-4 * Math.abs(want) + 1e-12;
      if (!close) bad.push(`${f.key}: shows '${f.text}', report ${want}`);
    } else if (typeof want === 'string' && !f.text.includes(want)) {
      bad.push(`${f.key}: shows '${f.text}', report '${want}'`);
    }
  }
  check(bad.length === 0, `figures: ${shown.length} on the page equal report.json's${bad.length ? ': ' + bad.slice(0, 5).join('; ') : ''}`);
  const keys = new Set(shown.map((f) => f.key));
  const needed = ['texels', 'covered_texels', 'miss_texels', 'backface_hits', 'rays.ao', 'rays.projection', 'seconds.total',
    'options.width', 'options.samples', 'options.sampler'];
  report.passes.forEach((p, i) => needed.push(`passes.${i}.name`, `passes.${i}.rays`, `passes.${i}.seconds`));
  const missing = needed.filter((k) => lookup(report, k) !== undefined && !keys.has(k));
  check(missing.length === 0, `figures: the key figures and every pass are shown${missing.length ? ' (missing ' + missing.join(', ') + ')' : ''}`);
  const needed_by = await page.$$eval('#passes td.needed', (els) => els.map((e) => e.textContent));
  const expect = report.passes.map((p) => (p.needed_by || []).join(', '));
  check(JSON.stringify(needed_by) === JSON.stringify(expect), `passes: the channels that need each pass (${needed_by.join(' / ')})`);
  const tiles = await page.$$eval('#channels figure', (els) => els.length);
  check(tiles > 0, `channels: ${tiles} tiles of the preview sheet`);
  await page.close();
}

const mime = { '.html': 'text/html', '.json': 'application/json', '.png': 'image/png' };
const server = createServer((req, res) => {
  const name = decodeURIComponent(new URL(req.url, 'http://x').pathname).replace(/^\/+/, '');
  const path = join(dir, name);
  if (name.includes('..') || !existsSync(path)) { res.writeHead(404); res.end(); return; }
  res.writeHead(200, { 'content-type': mime[extname(path)] || 'application/octet-stream' });
  res.end(readFileSync(path));
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const base = `http://127.0.0.1:${server.address().port}/`;

// WebGL without a GPU: ANGLE over SwiftShader (the software Vulkan/GL that Chromium ships).
const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
try {
  await exercise(browser, base + 'report.html', 'localhost', false);
  await exercise(browser, 'file://' + join(dir, 'report.html'), 'file://', true);
  await figures(browser, base + 'report.html');
} finally {
  await browser.close();
  server.close();
}
process.exit(failures ? 1 : 0);
