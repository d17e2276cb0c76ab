// Browser test of foliate's viewer.html: opens the file from disk in Debian's headless Chromium (driven by
// playwright-core, never a downloaded browser), checks that the first view is cut open with the innermost
// leaf in sight, then turns the clipping plane off, moves it and the leaf slider as a person would and checks
// that the picture changes. The page must be one whose innermost leaf has parameter 1 (write_test_viewer.cpp).
//   node viewer/test/viewer.test.mjs path/to/viewer.html [screenshot-prefix]
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { viridis } from '../src/viewer.js';

const CHROMIUM = '/usr/bin/chromium';
// A pixel's hue in degrees, or NaN when it is too dark or too grey to have one; shading scales a colour and
// keeps its hue. The page gets the same function.
function hueOf(r, g, b) {
  const hi = Math.max(r, g, b), d = hi - Math.min(r, g, b);
  if (hi < 0.08 * 255 || d < 0.4 * hi) return NaN;
  const h = hi === r ? ((g - b) / d + 6) % 6 : hi === g ? (b - r) / d + 2 : (r - g) / d + 4;
  return 60 * h;
}
// The innermost leaf's colour (parameter 1); its neighbour in the test page (6/7) is 27 degrees away.
const innermostHue = hueOf(...viridis(1).map((c) => 255 * c));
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
  await page.evaluate(`window.hueOf = ${hueOf.toString()}`);

  // Snapshots of the WebGL canvas (drawn with preserveDrawingBuffer) stay in the page under a name;
  // only pixel counts cross over to node: those not background, and those of the innermost leaf's hue (lit
  // or in shadow).
  const grab = (name) => page.evaluate(([key, hue]) => {
    const canvas = document.querySelector('#view canvas');
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const px = ctx.getImageData(0, 0, copy.width, copy.height).data;
    (window.testShots ||= {})[key] = px;
    let drawn = 0;
    let innermost = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [r, g, b] = [px[i], px[i + 1], px[i + 2]];
      if (r < 245 || g < 245 || b < 245) drawn += 1;
      if (Math.abs(window.hueOf(r, g, b) - hue) < 12) innermost += 1;
    }
    return { total: px.length / 4, drawn, innermost };
  }, [name, innermostHue]);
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
  // The first view, as the paper's Figure 1: every leaf, cut open by the plane through the injection point.
  const first = await grab('first');
  const { total } = first;
  check('the canvas drew the foliation', first.drawn > 0.02 * total,
        `${first.drawn} of ${total} pixels not background`);
  check('the first view is clipped and shows every leaf',
        await page.locator('#clip').isChecked() && await page.locator('#nested').isChecked());
  check('the innermost leaf shows through the cut', first.innermost > 0.002 * total, `${first.innermost} pixels`);
  await shot('first');

  await act(() => page.locator('#clip').uncheck());
  const closed = await grab('closed');
  check('without the plane the outer leaf hides the innermost', closed.innermost < 0.1 * first.innermost,
        `${closed.innermost} pixels`);
  check('turning the plane off changes the picture', (await changed('first', 'closed')) > 0.01 * total);
  await shot('closed');

  // Back on, then moved to the top of the box: nothing is cut away there, so the leaves close again.
  await act(() => page.locator('#clip').check());
  await act(() => page.locator('#clip-position').press('End'));
  const top = await grab('top');
  check('the plane moved past the leaves cuts nothing', top.innermost < 0.1 * first.innermost &&
        (await changed('closed', 'top')) < 0.001 * total, `${top.innermost} innermost pixels`);
  const plane = await page.locator('#clip-readout').textContent();
  await act(() => page.locator('#clip-position').press('Home'));
  check('the readout follows the plane', (await page.locator('#clip-readout').textContent()) !== plane, plane);
  await act(() => page.locator('#clip').uncheck());

  // A person drags the leaf slider to its end: focus it and press End. With the inner leaves shown, only
  // the innermost is left.
  await act(() => page.locator('#leaf').press('End'));
  await grab('last');
  const sliderChange = await changed('closed', 'last');
  check('moving the leaf slider changes the picture', sliderChange > 0.01 * total, `${sliderChange} pixels changed`);
  const readout = await page.locator('#leaf-readout').textContent();
  check('the readout names the innermost leaf', readout.startsWith(`${leafCount} of ${leafCount}`), readout);
  await shot('last');
  await act(() => page.locator('#leaf').press('Home'));
  await grab('clipped');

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
