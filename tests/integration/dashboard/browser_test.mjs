// The dashboard in headless chromium (playwright-core), started by
// browser_test.py with a server and two submitted jobs. Every wait is on the
// page's DOM; the timeouts only bound a failure.
import { chromium } from 'playwright-core';
import path from 'node:path';

const url = process.env.DASHBOARD_URL;
import readline from 'node:readline';
const artifacts = process.env.ARTIFACTS;
const generationsRun = Number(process.env.GENERATIONS);
const WAIT = { timeout: 90_000 };

function check(condition, message) {
  if (!condition) throw new Error('check failed: ' + message);
  console.log('ok: ' + message);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
let page;
let failed = false;
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('response', (r) => { if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`); });
  // Record every value the plots' counters take, the job-list row states
  // (the server's view, from /events/jobs) and the selected row's state
  // whenever a front is drawn.
  await page.addInitScript(() => {
    window.__seen = { th: [], generations: [], frontStates: [], frontDelays: [], rows: {} };
    new MutationObserver((mutations) => {
      for (const m of mutations) {
        if (m.type === 'childList') {
          for (const node of m.addedNodes) {
            if (node.nodeName === 'TR' && node.dataset.jobId) {
              (window.__seen.rows[node.dataset.jobId] ||= new Set()).add(node.dataset.state);
            }
          }
        } else if (m.attributeName === 'data-points' && m.target.id === 'th-plot') {
          window.__seen.th.push(Number(m.target.dataset.points));
        } else if (m.attributeName === 'data-generations') {
          window.__seen.generations.push(Number(m.target.dataset.generations));
          const row = document.querySelector('#jobs tr.selected');
          window.__seen.frontStates.push(row ? row.dataset.state : '');
          window.__seen.frontDelays.push(Number(document.querySelector('#job-latency').dataset.ms));
        }
      }
    }).observe(document, { attributes: true, childList: true, subtree: true,
      attributeFilter: ['data-points', 'data-generations'] });
  });

  // 1. The page is open and its job list live before the jobs exist; then
  // browser_test.py submits them and sends their ids on stdin.
  await page.goto(url + '/');
  await page.waitForSelector('#connection[data-state="open"]', WAIT);
  console.log('READY');
  const lines = readline.createInterface({ input: process.stdin });
  const ids = JSON.parse(await new Promise((resolve) => lines.once('line', resolve)));
  lines.close();
  const linearId = ids.linear;
  const optimisationId = ids.optimisation;
  await page.waitForSelector(`#jobs tr[data-job-id="${linearId}"]`, WAIT);
  await page.waitForSelector(`#jobs tr[data-job-id="${optimisationId}"]`, WAIT);
  check(await page.getAttribute('body', 'data-plot-library') === 'uplot', 'uPlot loaded');
  check(await page.textContent(`#jobs tr[data-job-id="${linearId}"] td:nth-child(3)`) ===
        'linear_simulation', 'the list shows the kind');

  // 2. The optimisation (still running when the page opens): the Pareto front over more than one generation,
  // and the hypervolume curve.
  await page.click(`#jobs tr[data-job-id="${optimisationId}"]`);
  await page.waitForFunction(() => Number(document.querySelector('#front-plot').dataset.generations) > 1, null, WAIT);
  await page.waitForFunction(() => Number(document.querySelector('#hv-plot').dataset.points) > 1, null, WAIT);
  await page.waitForSelector('#front-plot canvas', WAIT);
  await page.waitForSelector('#hv-plot canvas', WAIT);
  const generations = await page.evaluate(() => window.__seen.generations.filter((n) => n > 0));
  check(generations.length >= 2 && generations.every((n, i) => i === 0 || n > generations[i - 1]),
        `front generations grew: ${generations.join(' -> ')}`);
  const frontSeries = await page.$$eval('#front-plot .u-legend .u-series', (s) => s.length - 1);
  check(frontSeries >= 2, `the front plot draws ${frontSeries} generations`);
  const live = await page.evaluate(() => window.__seen.frontDelays.filter(
    (_, i) => window.__seen.frontStates[i] === 'RUNNING'));
  // The first live ones may still be history read at selection: the last half.
  const delays = live.slice(Math.floor(live.length / 2)).sort((a, b) => a - b);
  console.log(`(${live.length} fronts were drawn while the job list showed the optimisation RUNNING;` +
    (delays.length ? ` update latency of the later ones: median ${delays[Math.floor(delays.length / 2)]} ms,` +
      ` max ${delays[delays.length - 1]} ms)` : ')'));
  const points = Number(await page.getAttribute('#front-plot', 'data-last-points'));
  check(points > 0, `the newest front has ${points} points`);
  await page.screenshot({ path: path.join(artifacts, 'dashboard-optimisation-running.png'), fullPage: true });
  await page.waitForFunction(() => document.querySelector('#job-state').dataset.state === 'SUCCEEDED', null, WAIT);
  await page.waitForFunction(() => Number(document.querySelector('#files').dataset.count) > 0, null, WAIT);
  await page.waitForSelector(`#jobs tr[data-job-id="${optimisationId}"][data-state="SUCCEEDED"]`, WAIT);
  const rowStates = await page.evaluate((id) => [...window.__seen.rows[id]], optimisationId);
  check(rowStates.includes('RUNNING') && rowStates.includes('SUCCEEDED'),
        `the job list followed the optimisation live: ${rowStates.join(', ')}`);
  const finalGenerations = Number(await page.getAttribute('#front-plot', 'data-generations'));
  check(finalGenerations === generationsRun + 1,
        `all ${generationsRun + 1} fronts (generations 0-${generationsRun}) arrived: ${finalGenerations}`);
  await page.screenshot({ path: path.join(artifacts, 'dashboard-optimisation.png'), fullPage: true });
  // 3. The linear simulation: the time-history plot grows chunk by chunk.
  await page.click(`#jobs tr[data-job-id="${linearId}"]`);
  await page.waitForFunction(() => Number(document.querySelector('#th-plot').dataset.chunks) >= 2, null, WAIT);
  await page.waitForSelector('#th-plot canvas', WAIT);
  await page.waitForFunction(() => document.querySelector('#job-state').dataset.state === 'SUCCEEDED', null, WAIT);
  await page.waitForFunction(() => Number(document.querySelector('#files').dataset.count) > 0, null, WAIT);
  const th = await page.evaluate(() => window.__seen.th.filter((n) => n > 0));
  check(th.length >= 2 && th.every((n, i) => i === 0 || n > th[i - 1]),
        `time-history points grew: ${th.join(' -> ')}`);
  const series = await page.$$eval('#th-plot .u-legend .u-series', (s) => s.length);
  check(series >= 2, `time-history plot has t and ${series - 1} signal(s)`);
  const rows = Number(await page.getAttribute('#summary', 'data-rows'));
  check(rows > 0, `summary has ${rows} rows`);
  const files = await page.$$eval('#files a', (links) => links.map((a) => a.href));
  check(files.some((f) => f.includes('/files/timeseries.csv')), 'timeseries.csv is listed');
  const download = await page.evaluate(async (href) => {
    const r = await fetch(href);
    return { status: r.status, head: (await r.text()).slice(0, 40) };
  }, files.find((f) => f.includes('timeseries.csv')));
  check(download.status === 200 && download.head.startsWith('t'), `the download link works (${download.head.split('\n')[0]})`);
  await page.screenshot({ path: path.join(artifacts, 'dashboard-linear.png'), fullPage: true });

  check(errors.length === 0, 'no errors in the page' + (errors.length ? ': ' + errors.join('; ') : ''));
} catch (error) {
  failed = true;
  console.error(error);
  if (page) {
    await page.screenshot({ path: path.join(artifacts, 'dashboard-failure.png'), fullPage: true }).catch(() => {});
  }
} finally {
  await browser.close();
}
console.log(failed ? 'FAILED' : `passed; screenshots in ${artifacts}`);
process.exit(failed ? 1 : 0);
