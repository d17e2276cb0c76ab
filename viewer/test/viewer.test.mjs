// Browser test of foliate's viewer.html: opens the file from disk in Debian's headless Chromium (driven by
// playwright-core, never a downloaded browser), checks that the canvas drew the foliation, then moves the
// leaf slider and the clipping plane as a person would and checks that the picture changes.
//   node viewer/test/viewer.test.mjs path/to/viewer.html [screenshot-prefix]
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const CHROMIUM = '/usr/bin/chromium';
const [htmlArg, shotPrefix] = process.argv.slice(2);
let passed = 0;
let failed = 0;

function fail(message) {
  console.error(`viewer test: ${message}`);
  console.log(`${passed} passed, ${failed + 1} failed`);
  process.exit(1);
}
function check(name, ok, detail) {
  if (ok) {
    passed += 1;
    console.log(`ok   ${name}${detail ? ` (${detail})` : ''}`);
  } else {
    failed += 1;
    console.log(`FAIL ${name}${detail ? ` (${detail})` : ''}`);
  }
}

if (!htmlArg) fail('usage: node viewer/test/viewer.test.mjs VIEWER.html [SCREENSHOT_PREFIX]');
const html = resolve(htmlArg);
if (!existsSync(html)) fail(`${html} does not exist`);
if (!existsSync(CHROMIUM)) fail(`${CHROMIUM} not found: install Debian's chromium (apt-get install chromium; scripts/setup does)`);
let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (e) {
  fail(`playwright-core is not installed in viewer/node_modules (run scripts/setup, or 'npm ci' in viewer/): ${e.message}`);
}

// As root Chromium needs --no-sandbox; WebGL without a GPU runs on SwiftShader; the networking flags keep
// it from reaching out of this machine's closed network. playwright gives it a fresh empty profile.
const browser = await chromium.launch({
  executablePath: CHROMIUM,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  // Self-contained: the page may load nothing but itself (and its data: modules).
  const fetched = [];
  page.on('request', (r) => { if (r.url() !== pathToFileURL(html).href && !r.url().startsWith('data:')) fetched.push(r.url()); });
  await page.goto(pathToFileURL(html).href);
  await page.waitForFunction(() => window.foliateViewer && window.foliateViewer.frames > 0, null, { timeout: 30000 })
    .catch(() => fail(`the viewer did not draw a frame; page errors: ${errors.join(' | ') || 'none'}`));

  // Snapshots of the WebGL canvas (drawn with preserveDrawingBuffer) stay in the page under a name;
  // only pixel counts cross over to node.
  const grab = (name) => page.evaluate((key) => {
    const canvas = document.querySelector('#view canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const px = ctx.getImageData(0, 0, copy.width, copy.height).data;
    (window.testShots ||= {})[key] = px;
    let drawn = 0;
    for (let i = 0; i < px.length; i += 4) if (px[i] < 245 || px[i + 1] < 245 || px[i + 2] < 245) drawn += 1;
    return { total: px.length / 4, drawn };
  }, name);
  const changed = (a, b) => page.evaluate(([ka, kb]) => {
    const pa = window.testShots[ka], pb = window.testShots[kb];
    if (pa.length !== pb.length) return pa.length / 4;
    let n = 0;
    for (let i = 0; i < pa.length; i += 4)
      if (Math.abs(pa[i] - pb[i]) + Math.abs(pa[i + 1] - pb[i + 1]) + Math.abs(pa[i + 2] - pb[i + 2]) > 30) n += 1;
    return n;
  }, [a, b]);
  // Does what a person does, then waits until the viewer has drawn a new frame.
  const act = async (action) => {
    const before = await page.evaluate(() => window.foliateViewer.frames);
    await action();
    await page.waitForFunction((n) => window.foliateViewer.frames > n, before, { timeout: 10000 });
  };
  const shot = async (name) => { if (shotPrefix) await page.screenshot({ path: `${shotPrefix}${name}.png` }); };

  const leafCount = await page.evaluate(() => window.foliateViewer.leafCount);
  check('the page reports its leaves', leafCount >= 2, `${leafCount} leaves`);
  const { total, drawn } = await grab('first');
  check('the canvas drew the foliation', drawn > 0.02 * total, `${drawn} of ${total} pixels not background`);
  await shot('first');

  // A person drags the slider to its end: focus it and press End.
  await act(() => page.locator('#leaf').press('End'));
  await grab('last');
  const sliderChange = await changed('first', 'last');
  check('moving the leaf slider changes the picture', sliderChange > 0.01 * total, `${sliderChange} pixels changed`);
  const readout = await page.locator('#leaf-readout').textContent();
  check('the readout names the innermost leaf', readout.startsWith(`${leafCount} of ${leafCount}`), readout);
  await shot('last');

  // Show the inner leaves too, then cut them open with the clipping plane.
  await act(async () => {
    await page.locator('#leaf').press('Home');
    await page.locator('#nested').check();
  });
  await grab('nested');
  await act(() => page.locator('#clip').check());
  await grab('clipped');
  const clipChange = await changed('nested', 'clipped');
  check('the clipping plane cuts the leaves open', clipChange > 0.01 * total, `${clipChange} pixels changed`);
  await shot('clipped');

  await act(() => page.locator('#show-input').uncheck());
  await grab('no-input');
  const inputChange = await changed('clipped', 'no-input');
  check('hiding the input changes the picture', inputChange > 0, `${inputChange} pixels changed`);
  check('no page errors', errors.length === 0, errors.join(' | '));
  check('nothing loaded from outside the file', fetched.length === 0, fetched.join(' '));
} catch (e) {
  failed += 1;
  console.log(`FAIL the test could not go on: ${e.message.split('\n')[0]}`);
} finally {
  await browser.close();
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
