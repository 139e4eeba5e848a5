// Opens an itasc report in a real headless Chromium and checks what a user relies on.
// usage: node browser_test.mjs <report.html> <log.jsonl> <screenshot.png> [max_ready_ms]
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import { fileURLToPath, pathToFileURL } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../web/report/package.json'));
const { chromium } = require('playwright-core');

const [html, log, shot, maxReadyArg] = process.argv.slice(2);
const maxReadyMs = Number(maxReadyArg || 0);
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); else console.log(`ok: ${what}`); };

// What the log says, read independently of the report generator.
const lines = readFileSync(log, 'utf8').split('\n').filter(l => l.length > 0);
const header = JSON.parse(lines[0]);
let lastRecord = null;
for (let i = lines.length - 1; i > 0; --i) {
  const r = JSON.parse(lines[i]);
  if (!('itasc_outcome' in r)) { lastRecord = r; break; }
}
const urdfLinks = header.scene.flatMap(e =>
  [...e.urdf.matchAll(/<link\s+name="([^"]+)"/g)].map(m => `${e.name}/${m[1]}`));

const browser = await chromium.launch({
  executablePath: process.env.ITASC_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1400 } });
  const errors = [];
  const requests = [];
  page.on('console', m => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', e => errors.push(String(e)));
  page.on('request', r => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) requests.push(r.url()); });
  const t0 = Date.now();
  await page.goto(pathToFileURL(path.resolve(html)).href);
  await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 30000 });
  const readyMs = Date.now() - t0;
  const ready = await page.evaluate(() => document.body.dataset.ready);
  check(ready === '1', `the page reports ready (got ${ready}: ${await page.evaluate(() => document.getElementById('report-error')?.textContent || '')})`);
  if (maxReadyMs > 0) {
    // The page's own clock from navigation to ready (the browser's start-up is not the page's).
    // The page's own work once the document is there: reading the data, the scene, the plots,
    // the first frame (the browser's start-up and HTML parsing are the machine's, not the page's).
    const t = await page.evaluate(() => window.itascReport ? window.itascReport.timings : null);
    console.log('page timings (ms since navigation):', JSON.stringify(t));
    const work = t ? t.ready - t.start : Infinity;
    check(work < maxReadyMs, `ready within ${maxReadyMs} ms (the page's work took ${Math.round(work)} ms; ${Math.round(t ? t.ready : NaN)} ms from navigation, ${readyMs} ms with the browser's start)`);
  }
  check(errors.length === 0, `no console errors (${errors.join(' | ')})`);
  check(requests.length === 0, `no network requests (${requests.join(' ')})`);

  if (ready === '1') {
    const links = await page.evaluate(() => window.itascReport.links());
    const missing = urdfLinks.filter(l => !links.includes(l));
    check(missing.length === 0 && urdfLinks.length > 0,
          `the scene holds every link of every URDF (${urdfLinks.length}; missing: ${missing.join(', ')})`);

    const end = await page.evaluate(() => window.itascReport.seek(window.itascReport.end()));
    const names = header.object_joints.names;
    for (let j = 0; j < names.length; ++j) {
      const shown = await page.evaluate(n => window.itascReport.objectJoint(n), names[j]);
      const logged = lastRecord.objects[j];
      check(shown !== null && Math.abs(shown - logged) <= 1e-5 * Math.max(1, Math.abs(logged)),
            `at the end (t = ${end}) ${names[j]} is the log's last value ${logged} (shown ${shown})`);
    }
    const plots = await page.evaluate(() => window.itascReport.plotSeries());
    const taskPlot = plots.find(p => p.title.startsWith('Task errors'));
    const taskNames = header.tasks.map(t => t.name);
    check(taskPlot && JSON.stringify(taskPlot.series) === JSON.stringify(taskNames),
          `the task error plot has one series per task (${taskPlot ? taskPlot.series.join(', ') : 'no plot'})`);
    const states = await page.evaluate(() => window.itascReport.chartStates());
    const lastApp = lastRecord.states.find(s => s.startsWith('application: '));
    check(states.application && lastApp && lastApp.endsWith(states.application),
          `the application chart's timeline ends in the log's last state (${states.application})`);

    // Hovering a state names the transition that entered it and the line it is written at: in
    // the drawer run, the itasc chart enters `opening` by its supervisor's grasping -> opening.
    if (shot) {
      const title = await page.evaluate(() => {
        const seg = document.querySelector('.chart-row[data-chart="itasc"] .segment[data-state$=".opening"]');
        return seg ? seg.title : null;
      });
      check(title && /entered from \S+\.grasping \(after \S+\.reaching\)/.test(title) &&
            /itasc_supervisor\.lua:\d+\)/.test(title),
            `hovering the itasc chart's opening state names its transition and line (${title})`);
    }

    // A fixed time, then the 3D view must show something other than its background.
    await page.evaluate(() => window.itascReport.seek(5.0));
    const painted = await page.evaluate(() => {
      const c = document.querySelector('#view canvas');
      const probe = document.createElement('canvas');
      probe.width = c.width; probe.height = c.height;
      const g = probe.getContext('2d');
      g.drawImage(c, 0, 0);
      const px = g.getImageData(0, 0, probe.width, probe.height).data;
      const bg = [px[0], px[1], px[2]];
      let differ = 0;
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 30) ++differ;
      }
      return differ / (px.length / 4);
    });
    check(painted > 0.01, `the 3D view at t = 5 s is not blank (${(100 * painted).toFixed(1)}% of pixels drawn)`);
    if (shot) await page.screenshot({ path: shot, fullPage: false });
  }
} finally {
  await browser.close();
}
if (failures.length > 0) {
  for (const f of failures) console.error(`FAILED: ${f}`);
  process.exit(1);
}
