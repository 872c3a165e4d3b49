// The page's sweep view opened in Chromium against a running server (dilatancy-cluster-bench
// --page, issue 33): the time from navigation until the sweep's summary and its first page of
// jobs are drawn. Prints one JSON line {"open_ms", "jobs_rows", "jobs_total_text"}.
//
//   node server/bench/page_open.mjs PORT SWEEP_ID [CHROMIUM]
import { performance } from 'node:perf_hooks';

const [port, sweep, executablePath = '/usr/bin/chromium'] = process.argv.slice(2);
const { chromium } = await import('playwright-core');
const browser = await chromium.launch({
  executablePath, headless: true, args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking'], timeout: 60000,
});
try {
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
  const t0 = performance.now();
  await page.goto(`http://127.0.0.1:${port}/#/sweeps/${sweep}`, { timeout: 60000 });
  await page.waitForFunction(() => {
    const rows = document.querySelectorAll('#jobs-table tbody tr').length;
    return rows > 0 && document.getElementById('sweep-summary')?.textContent.length > 0;
  }, null, { timeout: 60000, polling: 20 });
  const openMs = performance.now() - t0;
  const out = await page.evaluate(() => ({
    jobs_rows: document.querySelectorAll('#jobs-table tbody tr').length,
    jobs_total_text: document.querySelector('#jobs-pager .hint, .pager .hint')?.textContent ?? null,
  }));
  console.log(JSON.stringify({ open_ms: openMs, ...out }));
} finally {
  await browser.close();
}
