// Browser test of `kinema preview` in Debian's chromium, driven by playwright-core (pinned in
// .ci/package-lock.json). Run by tests/preview_browser.rs with KINEMA_BIN, WORK (a folder
// holding copies of walk.kin and humanoid.kin) and SHOT (where the screenshot goes).
import { createRequire } from 'node:module';
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';

const require = createRequire(new URL('../../.ci/package.json', import.meta.url));
const { chromium } = require('playwright-core');
const BIN = process.env.KINEMA_BIN, WORK = process.env.WORK, SHOT = process.env.SHOT;
const script = path.join(WORK, 'walk.kin');
const TOL = 1e-5;
let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) { passed++; console.log(`ok - ${name}`); } else { failed++; console.log(`not ok - ${name} ${detail}`); }
}
const evalJson = () => JSON.parse(execFileSync(BIN, ['eval', '--json', script], { encoding: 'utf8' }));
function frameAt(doc, t) { return doc.animations.walk.frames.find((f) => Math.abs(f.t - t) < 1e-9).joints; }
function worst(page, expected) {
  let w = 0, missing = [];
  for (const [name, j] of Object.entries(expected)) {
    const p = page[name];
    if (!p) { missing.push(name); continue; }
    for (let i = 0; i < 3; i++) w = Math.max(w, Math.abs(p[i] - j.position[i]));
  }
  return { w, missing };
}

const server = spawn(BIN, ['preview', script, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let out = '';
  server.stdout.on('data', (d) => { out += d; process.stdout.write('preview: ' + d); const m = out.match(/at (http:\/\/\S+)/); if (m) resolve(m[1]); });
  server.on('exit', (c) => reject(new Error('preview exited ' + c)));
});
const port = Number(new URL(url).port);
const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'kinema-chromium-'));
const context = await chromium.launchPersistentContext(userDir, {
  executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1100, height: 700 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = context.pages()[0] ?? await context.newPage();
  const foreign = [];
  page.on('request', (r) => { if (!r.url().startsWith(url)) foreign.push(r.url()); });
  page.on('console', (m) => { if (m.type() === 'error') console.log('page error:', m.text()); });
  await page.goto(url);
  await page.waitForFunction(() => window.kinema && window.kinema.view.root && window.kinema.view.doc, null, { timeout: 30000 });

  // World positions at t = 0, 0.25, 0.5 s against `kinema eval --json`.
  let doc = evalJson();
  for (const t of [0, 0.25, 0.5]) {
    const got = await page.evaluate((t) => window.kinema.jointWorldPositions(t), t);
    const { w, missing } = worst(got, frameAt(doc, t));
    check(`joints at t=${t} s match eval --json within 1e-5 m (worst ${w.toExponential(2)} m)`, w <= TOL && missing.length === 0, `missing ${missing}`);
  }

  // Scrubbing the timeline to 0.5 s shows that pose.
  await page.evaluate(() => window.kinema.jointWorldPositions(0));
  await page.locator('#scrub').fill('0.5');
  const scrubbed = await page.evaluate(() => window.kinema.jointWorldPositions());
  const clock = await page.locator('#clock').textContent();
  const s = worst(scrubbed, frameAt(doc, 0.5));
  check(`scrubbing to 0.5 s shows that pose (worst ${s.w.toExponential(2)} m; "${clock}")`, s.w <= TOL && clock.includes('frame 30'));

  // An edit to a key reaches the page: contact_l's hips go from y = 0.94 to 1.04.
  const text = fs.readFileSync(script, 'utf8');
  const camBefore = await page.evaluate(() => window.kinema.view.root && [window.kinema.view.choice, window.kinema.view.time]);
  const v0 = await page.evaluate(() => window.kinema.view.modelVersion);
  const edited = text.replace('hips.position = (0, 0.94, 0)', 'hips.position = (0, 1.04, 0)');
  const wrote = Date.now();
  fs.writeFileSync(script, edited);
  await page.waitForFunction((v0) => window.kinema.view.modelVersion > v0, v0, { timeout: 10000 });
  const swappedAt = await page.evaluate(() => window.kinema.view.swappedAt);
  const latency = swappedAt - wrote;
  console.log(`latency: file write to new model on the page: ${latency} ms`);
  const kept = await page.evaluate(() => [window.kinema.view.choice, window.kinema.view.time]);
  check('the swap keeps the animation and the time', JSON.stringify(kept) === JSON.stringify(camBefore), `${kept} vs ${camBefore}`);
  const hips = (await page.evaluate(() => window.kinema.jointWorldPositions(0))).hips;
  check(`the edit moves the hips to y = 1.04 at t = 0 (got ${hips[1]})`, Math.abs(hips[1] - 1.04) <= TOL);
  check(`the edit reaches the page within 300 ms (${latency} ms)`, latency <= 300);

  // Breaking the script shows an overlay with the code and line; the model stays.
  const broken = edited.replace('l_knee = 22.02deg', 'l_kneee = 22.02deg');
  const line = broken.slice(0, broken.indexOf('l_kneee')).split('\n').length;
  let code = '';
  fs.writeFileSync(path.join(WORK, 'probe', 'walk.kin'), broken);
  try { execFileSync(BIN, ['check', path.join(WORK, 'probe', 'walk.kin')], { stdio: 'pipe' }); } catch (e) { code = (String(e.stderr).match(/kinema::[a-z_]+/) || [''])[0]; }
  fs.writeFileSync(script, broken);
  await page.waitForFunction(() => window.kinema.overlay() !== null, null, { timeout: 10000 });
  const overlay = await page.evaluate(() => window.kinema.overlay());
  check(`breaking shows an overlay with ${code} at line ${line}`, code !== '' && overlay.includes(code) && overlay.includes(`walk.kin:${line}:`), overlay);
  check('the last good model stays', await page.evaluate(() => window.kinema.view.root !== null));

  // Fixing it removes the overlay and shows the new pose.
  const fixed = edited.replace('hips.position = (0, 1.04, 0)', 'hips.position = (0, 1.14, 0)');
  fs.writeFileSync(script, fixed);
  await page.waitForFunction(() => window.kinema.overlay() === null, null, { timeout: 10000 });
  doc = evalJson();
  const now = await page.evaluate(() => window.kinema.jointWorldPositions(0));
  const f = worst(now, frameAt(doc, 0));
  check(`fixing removes the overlay and shows the new pose (hips y ${now.hips[1]}, worst ${f.w.toExponential(2)} m)`, f.w <= TOL && Math.abs(now.hips[1] - 1.14) <= TOL);

  // A screenshot that is not blank.
  await page.evaluate(() => window.kinema.jointWorldPositions(0.25));
  await page.waitForTimeout(200);
  fs.mkdirSync(path.dirname(SHOT), { recursive: true });
  await page.screenshot({ path: SHOT });
  const variance = await page.evaluate(() => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0, sum = 0, sq = 0;
    for (let i = 0; i < d.length; i += 4) { const l = (d[i] + d[i + 1] + d[i + 2]) / 3; n++; sum += l; sq += l * l; }
    return sq / n - (sum / n) ** 2;
  });
  check(`the view is not blank (luminance variance ${variance.toFixed(1)}), screenshot at ${SHOT}`, variance > 20);
  check('the page loaded nothing from elsewhere', foreign.length === 0, foreign.join(' '));
} finally {
  await context.close();
}

// A request with a foreign Host is refused.
const status = await new Promise((resolve) => {
  http.get({ host: '127.0.0.1', port, path: '/', headers: { Host: `attacker.example:${port}` } }, (r) => resolve(r.statusCode)).on('error', () => resolve(0));
});
check(`a foreign Host header is refused (${status})`, status === 403);
server.kill();
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
