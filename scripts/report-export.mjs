// The campaign report as the page offers it, saved without clicking by hand (issue 14):
//   node scripts/report-export.mjs URL CAMPAIGN_ID OUT_PREFIX
// writes OUT_PREFIX.html (the page's self-contained HTML download: inline CSS, figures as SVG,
// the report JSON embedded), OUT_PREFIX.pdf (the page printed, as the browser's "print to PDF")
// and OUT_PREFIX.png (a full-page screenshot). Needs Debian's chromium and `npm ci`.
import { chromium } from 'playwright-core';

const [url, id, out] = process.argv.slice(2);
if (!url || !id || !out) {
  console.error('usage: node scripts/report-export.mjs URL CAMPAIGN_ID OUT_PREFIX');
  process.exit(2);
}
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--no-sandbox'] });
try {
  const page = await browser.newPage({ viewport: { width: 1300, height: 1000 }, acceptDownloads: true });
  await page.goto(`${url}/#/campaigns/${id}`);
  await page.waitForSelector('#report-download-html', { timeout: 30000 });
  await page.waitForFunction(() => document.querySelectorAll('#view-campaign .js-plotly-plot').length >= 5, null, { timeout: 60000 })
    .catch(() => {});
  await page.waitForTimeout(3000);  // the snapshot and the last plots
  const [html] = await Promise.all([page.waitForEvent('download', { timeout: 60000 }), page.click('#report-download-html')]);
  await html.saveAs(`${out}.html`);
  await page.screenshot({ path: `${out}.png`, fullPage: true });
  await page.emulateMedia({ media: 'print' });
  await page.pdf({ path: `${out}.pdf`, format: 'A4', printBackground: true });
  console.log(`report-export: ${out}.html, ${out}.pdf, ${out}.png`);
} finally {
  await browser.close();
}
