#!/usr/bin/env node
// "Reproduce the paper" in a real browser, against a real dilatancy-server with real workers on
// a temporary database (loopback only).
//
//   node tests/web/test_report.mjs [--bin BUILD/bin] [--web REPO/web] [--artifacts DIR]
//                                  [--chromium /usr/bin/chromium] [--keep]
//
// The campaign form's dry-run preview (its numbers are the server's dry run of the same request,
// shown before anything is submitted; a refused value's error beside its field, nothing written),
// then a tiny draft campaign submitted with the button (2 P̂ × 2 μ × 3 γ0,eff × 3 seeds = 36
// jobs of 64 disks), followed live to done on its report (#/campaigns/ID) without a reload:
// every figure drawn from the report's own numbers (Fig. 1's canvas, Figs. 2a/2b, 3, 4 and γ_c,
// γ_S against P̂ as plotly SVG), the claims table with its 7 verdicts, the fidelity and the cost;
// the JSON download byte for byte the text of GET /api/campaigns/ID/report; the HTML download
// self-contained (inline SVG figures, the snapshot as a data URL, no script but the report's
// JSON, which equals it too), shown with JavaScript off; printed to PDF; the campaigns list; the
// preview of the same campaign again: everything reused. Screenshots, the PDF and the downloads
// go to ARTIFACTS/report/. Every wait is bounded; the server is stopped at the end, also on
// failure. Runs on node 18.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  ARTIFACTS, KEEP, log, check, relClose, request, waitFor, startServer, waitForServer, stopServer,
  launch, openPage, shot, main,
} from './harness.mjs';

const TOTAL_TIMEOUT_MS = 280000;
const OUT = path.join(ARTIFACTS, 'report');
const VERDICTS = ['holds', 'fails', 'not enough data'];

// The tiny campaign: the draft preset made tinier (each job well under a second).
const TINY_PARAMS = { frequency: 0.01, transient_cycles: 1, measured_cycles: 2, samples_per_cycle: 10, growth_steps: 1000 };
const GAMMAS = [1e-4, 1e-2, 1];
const PARTS = [
  { figure: '2, 3', pressure: [2e-3, 2e-4], mu: [0.1, 1], gamma: GAMMAS },
  // Fig. 4's part lies inside the first: its jobs are the same identities, counted once.
  { figure: '4', pressure: [2e-3, 2e-4], mu: [1], gamma: GAMMAS },
];
const EXTRA = { params: TINY_PARAMS, parts: PARTS };
const BODY = { kind: 'paper', name: 'tiny paper', preset: 'draft', seeds: 3, params: { ...TINY_PARAMS, n: 64 }, parts: PARTS };
const JOBS = 2 * 2 * 3 * 3;

async function fillCampaign(page, { name = 'tiny paper', preset = 'draft', seeds = '3', n = '64', extra = EXTRA } = {}) {
  await page.fill('#c-name', name);
  await page.selectOption('#c-preset', preset);
  await page.fill('#c-seeds', seeds);
  await page.fill('#c-n', n);
  await page.fill('#c-gamma', '');
  if (!(await page.evaluate(() => document.getElementById('c-extra-details').open))) await page.click('#c-extra-details > summary');
  await page.fill('#c-extra', typeof extra === 'string' ? extra : JSON.stringify(extra));
}

// The preview once it answers for exactly this request.
async function previewFor(page, body) {
  await page.waitForFunction((want) => {
    // Equal as JSON values (the form orders its keys its own way).
    const canon = (v) => (Array.isArray(v) ? `[${v.map(canon).join(',')}]`
      : v && typeof v === 'object' ? `{${Object.keys(v).sort().map((k) => `${JSON.stringify(k)}:${canon(v[k])}`).join(',')}}` : JSON.stringify(v));
    const box = document.getElementById('c-preview');
    return box.dataset.jobs !== undefined && !box.classList.contains('stale') && box.dataset.body !== undefined &&
      canon(JSON.parse(box.dataset.body)) === canon(want);
  }, body, { timeout: 15000 });
  return page.evaluate(() => {
    const d = document.getElementById('c-preview').dataset;
    return {
      jobs: Number(d.jobs), reused: Number(d.reused), toRun: Number(d.toRun), cpu: Number(d.cpuS),
      wall: d.wallS === '' ? null : Number(d.wallS), workers: d.workers === '' ? null : Number(d.workers),
      previews: Number(d.previews), text: document.querySelector('#c-preview .estimate-main').innerText,
    };
  });
}

function samePreview(shown, dry, what) {
  check(dry.status === 200 && dry.json.dry_run === true && dry.json.id === undefined, `${what}: the dry run answered ${dry.status} ${dry.text}`);
  const d = dry.json;
  check(shown.jobs === d.jobs && shown.reused === d.reused && shown.toRun === d.to_run && relClose(shown.cpu, d.estimated_cpu_s, 1e-9),
    `${what}: the preview shows ${JSON.stringify(shown)}, the server's dry run ${dry.text}`);
  // The wall time follows the active workers, which may change between the two calls.
  const wall = d.estimated_wall_s ?? null;
  check(shown.workers !== d.workers || (shown.wall === null ? wall === null : wall !== null && relClose(shown.wall, wall, 1e-9)),
    `${what}: wall time ${shown.wall} on ${shown.workers} workers, the server's ${wall} on ${d.workers}`);
}

// What the page's plotly divs hold: traces, their points, and whether plotly drew its SVG.
async function plotted(page, id) {
  return page.evaluate((pid) => {
    const div = document.getElementById(pid);
    return {
      svg: !!div?.querySelector('svg.main-svg'),
      traces: (div?.data || []).map((t) => ({ name: t.name, x: Array.from(t.x || []), y: Array.from(t.y || []), meta: t.meta || null,
        err: t.error_y?.visible ? Array.from(t.error_y.array || []) : null, minus: t.error_y?.arrayminus ? Array.from(t.error_y.arrayminus) : null })),
      annotations: (div?.layout?.annotations || []).map((a) => a.text),
      xtype: div?.layout?.xaxis?.type, ytype: div?.layout?.yaxis?.type,
    };
  }, id);
}

// A figure's curve against the report's points: same x, y and between-seed error, in γ order.
function checkCurve(trace, points, what) {
  const want = points.filter((p) => p.delta_phi !== null && p.gamma > 0).sort((a, b) => a.gamma - b.gamma);
  check(trace.x.length === want.length, `${what}: ${trace.x.length} points, the report has ${want.length}`);
  want.forEach((p, i) => {
    check(relClose(trace.x[i], p.gamma) && relClose(trace.y[i], p.delta_phi),
      `${what} point ${i}: (${trace.x[i]}, ${trace.y[i]}), the report (${p.gamma}, ${p.delta_phi})`);
    if (trace.err) check(p.delta_phi_se === null ? Number.isNaN(trace.err[i]) : relClose(trace.err[i], p.delta_phi_se), `${what} point ${i}: error bar ${trace.err[i]} ≠ SE ${p.delta_phi_se}`);
  });
}

async function run() {
  fs.mkdirSync(OUT, { recursive: true });
  for (const f of fs.readdirSync(OUT)) if (/\.(png|pdf|json|html)$/.test(f)) fs.rmSync(path.join(OUT, f));
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'dilatancy-report-'));
  const logFile = path.join(OUT, 'server.log');
  let browser = null;
  try {
    startServer(tmp, { logFile });
    const port = await waitForServer(tmp, logFile);
    const base = `http://127.0.0.1:${port}`;
    log(`server at ${base}`);
    const api = (method, p, body) => request(port, method, p, body);
    await waitFor('two local workers', async () => (await api('GET', '/api/health')).json?.workers?.local === 2, 10000);
    const probe = await api('POST', '/api/campaigns', { ...BODY, dry_run: true });
    check(probe.status === 200, `the server has no campaigns: POST /api/campaigns (dry run) answers ${probe.status} ${probe.text}`);
    check(probe.json.jobs === JOBS && probe.json.to_run === JOBS && probe.json.reused === 0,
      `the tiny campaign expands to ${probe.text}, expected ${JOBS} jobs, none reused`);

    browser = await launch();
    log(`chromium ${browser.version()} started`);
    const { page, pageErrors, offsite } = await openPage(browser, port, { viewport: { width: 1400, height: 1000 } });

    // -- the form: the paper's campaign by default, previewed as the server's dry run --
    await page.goto(`${base}/`, { waitUntil: 'load', timeout: 30000 });
    await page.waitForSelector('#campaign-form[data-ready="true"]', { timeout: 15000 });
    await page.evaluate(() => {
      window.__noReload = true;
    });
    check(await page.inputValue('#c-preset') === 'paper' && await page.inputValue('#c-seeds') === '3', 'the form does not default to the paper preset with 3 seeds');
    const defaults = await previewFor(page, { kind: 'paper', preset: 'paper', seeds: 3 });
    samePreview(defaults, await api('POST', '/api/campaigns', { kind: 'paper', preset: 'paper', seeds: 3, dry_run: true }), 'the default campaign');
    check(defaults.jobs > 500 && defaults.cpu > 0, `the paper's campaign previews ${JSON.stringify(defaults)}`);
    log(`default preview: ${defaults.text}`);

    // -- refused values: the server's error beside its field, nothing written --
    await fillCampaign(page, { seeds: '0' });
    await page.waitForFunction(() => document.getElementById('c-err-seeds').textContent.trim() !== '', null, { timeout: 10000 });
    const seedsDirect = await api('POST', '/api/campaigns', { ...BODY, seeds: 0, dry_run: true });
    check(seedsDirect.status === 400 && seedsDirect.json.field === 'seeds', `seeds 0: the server answers ${seedsDirect.status} ${seedsDirect.text}`);
    const seedsErr = await page.evaluate(() => ({ text: document.getElementById('c-err-seeds').textContent, field: document.getElementById('c-err-seeds').dataset.field,
      invalid: document.getElementById('c-seeds').getAttribute('aria-invalid'), jobs: document.getElementById('c-preview').dataset.jobs }));
    check(seedsErr.field === 'seeds' && seedsErr.text.includes(seedsDirect.json.error) && seedsErr.invalid === 'true' && seedsErr.jobs === undefined,
      `seeds' slot shows ${JSON.stringify(seedsErr)}; the server said ${seedsDirect.text}`);
    log(`seeds 0: "${seedsErr.text}" beside the seeds field`);
    const badParts = [PARTS[0], { ...PARTS[1], gamma: [1e-4, 1e-2, 3] }];
    await fillCampaign(page, { extra: { ...EXTRA, parts: badParts } });
    await page.waitForFunction(() => document.getElementById('c-err-request').textContent.trim() !== '', null, { timeout: 10000 });
    const partsDirect = await api('POST', '/api/campaigns', { ...BODY, parts: badParts, dry_run: true });
    check(partsDirect.status === 400 && partsDirect.json.field === 'parts[1].gamma[2]', `a γ of 3: the server answers ${partsDirect.status} ${partsDirect.text}`);
    const partsErr = await page.evaluate(() => ({ text: document.getElementById('c-err-request').textContent, field: document.getElementById('c-err-request').dataset.field,
      seeds: document.getElementById('c-err-seeds').textContent }));
    check(partsErr.field === 'parts[1].gamma[2]' && partsErr.text.includes(partsDirect.json.error) && partsErr.text.includes('parts[1].gamma[2]') && partsErr.seeds === '',
      `the request box's slot shows ${JSON.stringify(partsErr)}; the server said ${partsDirect.text}`);
    log(`γ = 3 in part 1: "${partsErr.text}" beside the request box`);
    await shot(page, 'campaign-form-error.png', { locator: '#campaign-form', dir: OUT });
    check((await api('GET', '/api/campaigns')).json.campaigns.length === 0 && (await api('GET', '/api/sweeps')).json.sweeps.length === 0,
      'a dry run or a refused campaign was written');

    // -- the tiny campaign: its numbers before it is submitted --
    await fillCampaign(page);
    const before = await previewFor(page, BODY);
    samePreview(before, await api('POST', '/api/campaigns', { ...BODY, dry_run: true }), 'the tiny campaign');
    check(before.jobs === JOBS && before.toRun === JOBS && before.reused === 0 && before.cpu > 0, `the preview: ${JSON.stringify(before)}`);
    check(/36 jobs/.test(before.text) && /\b0 reused/.test(before.text) && /36 to run/.test(before.text) && /CPU/.test(before.text) && /wall|no active worker/.test(before.text),
      `the preview reads "${before.text}"`);
    log(`preview before submitting: ${before.text}`);
    await shot(page, 'campaign-form.png', { locator: '#campaign-form', dir: OUT });

    // -- submit: the report opens and follows the campaign live --
    await page.click('#c-submit');
    await page.waitForFunction(() => /^#\/campaigns\/\d+$/.test(location.hash), null, { timeout: 10000 });
    const id = Number(await page.evaluate(() => location.hash.split('/')[2]));
    log(`submitted campaign #${id}`);
    const summary = (await api('GET', `/api/campaigns/${id}`)).json;
    check(summary && summary.id === id && summary.total === JOBS && summary.spec?.campaign?.kind === 'paper', `GET /api/campaigns/${id}: ${JSON.stringify(summary)}`);
    await page.waitForFunction((cid) => document.getElementById('view-campaign').dataset.campaignId === String(cid) &&
      Number(document.getElementById('view-campaign').dataset.loaded) >= 1, id, { timeout: 15000 });
    const firstState = await page.getAttribute('#view-campaign', 'data-state');
    if (firstState !== 'done') {
      await page.waitForFunction(() => document.querySelector('#report-counts .count-done'), null, { timeout: 60000 }).catch(() => {});
      await shot(page, 'report-running.png', { dir: OUT, fullPage: false });
    }
    await waitFor(`campaign #${id} done`, async () => {
      const s = (await api('GET', `/api/campaigns/${id}`)).json;
      check(!['failed', 'cancelled'].includes(s.state), `campaign #${id} ended ${s.state}: ${JSON.stringify(s.counts)}`);
      return s.state === 'done';
    }, 150000, 500);
    log(`campaign #${id} done`);
    await page.waitForFunction(() => document.getElementById('view-campaign').dataset.state === 'done', null, { timeout: 20000 });
    const renders = Number(await page.getAttribute('#view-campaign', 'data-loaded'));
    check(firstState === 'done' || renders >= 2, `the report was drawn ${renders} time(s) while the campaign went from ${firstState} to done`);
    check(await page.evaluate(() => window.__noReload === true), 'the page reloaded');
    await page.waitForFunction(() => document.getElementById('view-campaign').dataset.svgs === document.getElementById('view-campaign').dataset.loaded, null, { timeout: 20000 });
    log(`the report followed the campaign live: ${renders} renders, first as ${firstState}`);

    const reportRes = await api('GET', `/api/campaigns/${id}/report`);
    check(reportRes.status === 200 && reportRes.json, `GET /api/campaigns/${id}/report: ${reportRes.status} ${reportRes.text.slice(0, 300)}`);
    const report = reportRes.json;
    check(report.campaign.id === id && report.campaign.state === 'done' && report.points.length === 12, `the report: campaign ${JSON.stringify(report.campaign)}, ${report.points.length} points`);
    const again = await api('GET', `/api/campaigns/${id}/report`);
    check(again.bytes.equals(reportRes.bytes), 'the same stored results gave different report bytes');

    // -- the claims table --
    const claims = await page.$$eval('#claims-table tbody tr.claim-row', (rs) => rs.map((r) => ({
      id: Number(r.dataset.claimId), verdict: r.querySelector('.claim-verdict .verdict')?.textContent,
      statement: r.querySelector('.claim-statement').textContent, test: r.querySelector('.claim-test').textContent,
    })));
    check(claims.length === 10, `the claims table has ${claims.length} rows`);
    claims.forEach((c, i) => {
      const want = report.claims.find((x) => x.id === c.id);
      check(c.id === i + 1 && VERDICTS.includes(c.verdict) && want && c.verdict === want.verdict && c.statement === want.statement && c.test === want.test,
        `claim row ${i}: ${JSON.stringify(c)}; the report's: ${JSON.stringify(want && { id: want.id, verdict: want.verdict })}`);
    });
    log(`claims: ${claims.map((c) => `${c.id} ${c.verdict}`).join(', ')}`);
    // Expandable evidence with links to the jobs.
    await page.click('#claims-table tr.claim-detail[data-claim-id="2"] summary');
    const evidence = await page.evaluate(() => {
      const d = document.querySelector('#claims-table tr.claim-detail[data-claim-id="2"] details');
      return { open: d.open, rows: d.querySelectorAll('table.evidence tbody tr').length, links: [...d.querySelectorAll('a[href^="#/jobs/"]')].map((a) => a.getAttribute('href')) };
    });
    const ev2 = report.claims.find((c) => c.id === 2).evidence;
    check(evidence.open && evidence.rows === ev2.length, `claim 2's evidence: ${JSON.stringify(evidence)}, the report has ${ev2.length} points`);
    const ids2 = ev2.flatMap((e) => e.job_ids || []);
    check(evidence.links.length === ids2.length && ids2.every((j, k) => evidence.links[k] === `#/jobs/${j}`), `claim 2's job links ${evidence.links.slice(0, 6)}…`);

    // -- the figures, each from the report's numbers --
    const at = (P, mu) => report.points.filter((p) => relClose(p.pressure, P, 1e-9) && relClose(p.mu, mu, 1e-9));
    for (const [key, P] of [['fig2a', 2e-3], ['fig2b', 2e-4]]) {
      const f = await plotted(page, `rf-${key}`);
      check(f.svg && f.traces.length === 2 && f.xtype === 'log', `${key}: ${JSON.stringify({ svg: f.svg, traces: f.traces.length, xtype: f.xtype })}`);
      for (const t of f.traces) checkCurve(t, at(P, t.meta.mu), `${key} μ = ${t.meta.mu}`);
      check(f.traces.map((t) => t.meta.mu).join() === '0.1,1', `${key}'s curves: μ = ${f.traces.map((t) => t.meta.mu)}`);
    }
    const f4 = await plotted(page, 'rf-fig4');
    check(f4.svg && f4.traces.length === 2, `Fig. 4: ${f4.traces.length} traces`);
    for (const t of f4.traces) checkCurve(t, at(t.meta.pressure, 1), `Fig. 4 P̂ = ${t.meta.pressure}`);
    const f3 = await plotted(page, 'rf-fig3');
    check(f3.svg && f3.traces.length === 2 && f3.xtype === 'log', `Fig. 3: ${f3.traces.length} traces`);
    for (const t of f3.traces) {
      const want = report.delta_phi_max.filter((r) => relClose(r.pressure, t.meta.pressure, 1e-9) && r.delta_phi !== null && r.mu > 0).sort((a, b) => a.mu - b.mu);
      check(t.x.length === want.length && want.every((r, i) => relClose(t.x[i], r.mu) && relClose(t.y[i], r.delta_phi)),
        `Fig. 3 P̂ = ${t.meta.pressure}: ${JSON.stringify([t.x, t.y])}, the report ${JSON.stringify(want.map((r) => [r.mu, r.delta_phi]))}`);
    }
    const fc = await plotted(page, 'rf-critical');
    const strains = report.critical_strains.filter((r) => relClose(r.mu, 1, 1e-9)).sort((a, b) => a.pressure - b.pressure);
    const wantC = strains.filter((r) => r.gamma_c > 0);
    const wantS = strains.filter((r) => r.gamma_s > 0);
    check(fc.svg && fc.xtype === 'log' && fc.ytype === 'log', `γ_c, γ_S: ${JSON.stringify(fc)}`);
    const traceC = fc.traces.find((t) => t.name.startsWith('γ_c'));
    const traceS = fc.traces.find((t) => t.name.startsWith('γ_S'));
    check(wantC.length ? traceC && wantC.every((r, i) => relClose(traceC.x[i], r.pressure) && relClose(traceC.y[i], r.gamma_c)) : !traceC, `γ_c against P̂: ${JSON.stringify(traceC)} for ${JSON.stringify(wantC)}`);
    check(wantS.length ? traceS && wantS.every((r, i) => relClose(traceS.x[i], r.pressure) && relClose(traceS.y[i], r.gamma_s)) : !traceS, `γ_S against P̂: ${JSON.stringify(traceS)} for ${JSON.stringify(wantS)}`);
    if (!fc.traces.length) check(fc.annotations.some((a) => /not defined/.test(a)), `the empty γ_c/γ_S plot says nothing: ${fc.annotations}`);
    const paperLine = fc.traces.find((t) => t.name.startsWith('the paper'));
    check(!fc.traces.length || (paperLine && paperLine.y.every((v) => v === 1e-4)), `no line at the paper's onset 1e-4: ${JSON.stringify(paperLine)}`);
    const critCaption = await page.textContent('#rc-critical');
    for (const r of strains) {
      if (!(r.gamma_c > 0) && r.gamma_c_note) check(critCaption.includes(r.gamma_c_note), `the γ_c note "${r.gamma_c_note}" is not in the caption`);
    }
    log(`figures: Fig. 2a/2b, 4 (2 curves each), 3 (2), γ_c at ${wantC.length} and γ_S at ${wantS.length} pressures: all equal to the report`);
    // The φ_ini dependence: one campaign, one φ_ini: no curves yet, and the figure says why.
    const lone = await plotted(page, 'rf-phiini');
    check(report.phi_ini_dependence?.campaigns?.length === 1 && lone.svg && lone.traces.length === 0 && lone.annotations.some((a) => /one φ_ini/.test(a)),
      `the φ_ini figure of a lone campaign: ${JSON.stringify(lone)}; the report's ${JSON.stringify(report.phi_ini_dependence?.campaigns)}`);

    // -- Fig. 1: the snapshot with its force network --
    check(Number.isInteger(report.snapshot_job_id), `the report has no snapshot job: ${report.snapshot_job_id}`);
    await page.waitForSelector('#report-snapshot[data-rendered="true"]', { timeout: 15000 });
    const snap = (await api('GET', `/api/jobs/${report.snapshot_job_id}/snapshot`)).json;
    const canvas = await page.evaluate(() => {
      const c = document.getElementById('report-snapshot');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let ink = 0;
      let forceInk = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ink++;
        if (d[i] > 110 && d[i] < 160 && d[i + 1] < 60 && d[i + 2] < 60) forceInk++;
      }
      return { job: Number(c.dataset.jobId), disks: Number(c.dataset.disks), contacts: Number(c.dataset.contacts), ink: ink / (d.length / 4), forceInk, caption: document.getElementById('rc-fig1').textContent };
    });
    check(canvas.job === report.snapshot_job_id && canvas.disks === 64 && canvas.disks === snap.particles.x.length && canvas.contacts === snap.contacts.length && canvas.contacts > 0,
      `Fig. 1 drew ${JSON.stringify(canvas)} for job ${report.snapshot_job_id}`);
    check(canvas.ink > 0.3 && canvas.forceInk > 100 && canvas.caption.includes(`job #${report.snapshot_job_id}`), `Fig. 1 looks empty: ${JSON.stringify(canvas)}`);
    log(`Fig. 1: job #${canvas.job}, ${canvas.disks} disks, ${canvas.contacts} contacts`);

    // -- the fidelity and the cost --
    const fidelity = await page.textContent('#report-fidelity');
    const f = report.fidelity;
    for (const v of [String(f.n), String(f.frequency), `${f.transient_cycles} transient + ${f.measured_cycles} measured`, String(f.seeds), f.preset]) {
      check(fidelity.includes(v), `the fidelity table lacks "${v}": ${fidelity}`);
    }
    const cost = await page.textContent('#report-cost');
    check(cost.includes(String(report.cost.results)) && /h|s/.test(cost), `the cost: ${cost}`);
    await shot(page, 'report.png', { dir: OUT });

    // -- downloads: the JSON as sent; the HTML self-contained, its JSON as sent --
    const [dlJson] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click('#report-download-json')]);
    const jsonFile = path.join(OUT, `campaign-${id}-report.json`);
    await dlJson.saveAs(jsonFile);
    check(fs.readFileSync(jsonFile).equals(reportRes.bytes), `the JSON download (${fs.statSync(jsonFile).size} bytes) is not GET /api/campaigns/${id}/report (${reportRes.bytes.length} bytes)`);
    const [dlHtml] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), page.click('#report-download-html')]);
    const htmlFile = path.join(OUT, `campaign-${id}-report.html`);
    await dlHtml.saveAs(htmlFile);
    const html = fs.readFileSync(htmlFile, 'utf8');
    const embedded = html.match(/<script type="application\/json" id="report-data"( data-escaped="true")?>([\s\S]*?)<\/script>/);
    check(embedded, 'the HTML has no <script type="application/json" id="report-data">');
    check(embedded[1] ? JSON.stringify(JSON.parse(embedded[2])) === JSON.stringify(report) : Buffer.from(embedded[2], 'utf8').equals(reportRes.bytes),
      'the HTML\'s embedded JSON is not the report');
    const scripts = html.match(/<script\b[^>]*>/g) || [];
    check(scripts.length === 1 && !/<link\b[^>]*stylesheet/i.test(html) && !/\ssrc="(?!data:)/.test(html), `the HTML needs outside resources: ${scripts.join(' ')}`);
    const svgs = (html.match(/<svg\b[^>]*class="main-svg"/g) || []).length;
    check(svgs >= 5 && /<style>[\s\S]*\.report-figures/.test(html) && /<img[^>]+src="data:image\/png;base64,/.test(html), `the HTML has ${svgs} plotly SVGs, its CSS or the snapshot missing`);
    check((html.match(/class="claim-row /g) || []).length === 10, 'the HTML\'s claims table does not have 10 rows');
    log(`downloads: JSON = the report (${reportRes.bytes.length} bytes); HTML ${html.length} chars, ${svgs} inline SVGs, the report embedded${embedded[1] ? ' (escaped)' : ' verbatim'}`);
    // The HTML on its own, no JavaScript: the figures are there and sized.
    const bare = await browser.newContext({ javaScriptEnabled: false, viewport: { width: 1200, height: 900 } });
    const exported = await bare.newPage();
    await exported.route('**/*', (route) => (route.request().url().startsWith('data:') ? route.continue() : route.abort()));
    await exported.setContent(html, { waitUntil: 'load', timeout: 20000 });
    const shown = await exported.evaluate(() => [...document.querySelectorAll('.figure-svg svg')].map((s) => {
      const b = s.getBoundingClientRect();
      return [Math.round(b.width), Math.round(b.height)];
    }));
    check(shown.length >= 5 && shown.every(([w, h]) => w > 200 && h > 120), `the exported figures show as ${JSON.stringify(shown)}`);
    await exported.screenshot({ path: path.join(OUT, 'report-export.png'), fullPage: true });
    log(`the exported HTML without JavaScript: figures ${shown.map((s) => s.join('×')).join(', ')}`);
    await bare.close();

    // -- printing: the document without the controls, to PDF --
    await page.emulateMedia({ media: 'print' });
    const printed = await page.evaluate(() => ({
      header: getComputedStyle(document.querySelector('header.top')).display,
      buttons: getComputedStyle(document.getElementById('report-actions')).display,
      svgs: [...document.querySelectorAll('#report-figures .figure-svg')].filter((b) => getComputedStyle(b).display !== 'none').length,
      plots: [...document.querySelectorAll('#report-figures .report-plot')].filter((b) => getComputedStyle(b).display !== 'none').length,
    }));
    check(printed.header === 'none' && printed.buttons === 'none' && printed.svgs >= 5 && printed.plots === 0, `print styles: ${JSON.stringify(printed)}`);
    const pdfFile = path.join(OUT, 'report.pdf');
    await page.pdf({ path: pdfFile, format: 'A4', printBackground: true, preferCSSPageSize: true, timeout: 30000 });
    const pdf = fs.readFileSync(pdfFile);
    // Page objects, where the PDF writes them uncompressed (chromium's does); 0 when it does not.
    const pages = (pdf.toString('latin1').match(/\/Type\s*\/Page(?![a-z])/g) || []).length;
    check(pdf.subarray(0, 5).toString() === '%PDF-' && pdf.length > 20000 && (pages === 0 || pages >= 2), `the PDF: ${pdf.length} bytes, ${pages} page objects`);
    log(`printed to PDF: ${pdfFile}, ${pages || 'some'} pages, ${pdf.length} bytes`);
    await page.setViewportSize({ width: 794, height: 1123 });
    await shot(page, 'report-print.png', { dir: OUT });
    await page.emulateMedia({ media: 'screen' });
    await page.setViewportSize({ width: 1400, height: 1000 });

    // -- the campaigns list --
    await page.click('nav a[data-nav="campaigns"]');
    await page.waitForSelector(`#campaigns-table tr[data-campaign-id="${id}"] a[href="#/campaigns/${id}"]`, { timeout: 10000 });
    const listed = await page.$$eval('#campaigns-table tbody tr', (rs) => rs.map((r) => ({ id: Number(r.dataset.campaignId), state: r.querySelector('.badge')?.textContent })));
    check(listed.length === 1 && listed[0].id === id && listed[0].state === 'done', `the campaigns list: ${JSON.stringify(listed)}`);
    await shot(page, 'campaigns.png', { dir: OUT, fullPage: false });

    // -- the campaign is a sweep too: its row and its page link to the report --
    await page.goto(`${base}/#/sweeps/${id}`);
    await page.waitForSelector(`#sweep-actions a[href="#/campaigns/${id}"]`, { timeout: 10000 });

    // -- the same campaign again: every result reused, nothing to run --
    await page.goto(`${base}/#/`);
    await page.waitForSelector('#campaign-form[data-ready="true"]', { timeout: 15000 });
    await page.waitForSelector(`.sweep[data-sweep-id="${id}"] a[data-action="report"][href="#/campaigns/${id}"]`, { timeout: 10000 });
    await fillCampaign(page);
    const resubmit = await previewFor(page, BODY);
    samePreview(resubmit, await api('POST', '/api/campaigns', { ...BODY, dry_run: true }), 'the campaign again');
    check(resubmit.jobs === JOBS && resubmit.reused === JOBS && resubmit.toRun === 0 && /36 reused/.test(resubmit.text) && /nothing to compute/.test(resubmit.text),
      `re-submitting previews ${JSON.stringify(resubmit)}`);
    log(`the same campaign again: ${resubmit.text}`);

    // -- a campaign alike but for φ_ini: the report draws δφ_max and φ0 against φ_ini --
    const sibling = await api('POST', '/api/campaigns', { ...BODY, name: 'tiny paper at phi_ini 0.8', params: { ...BODY.params, phi_ini: 0.8 } });
    check(sibling.status === 201 && sibling.json.to_run === JOBS, `the φ_ini sibling: ${sibling.status} ${sibling.text}`);
    await waitFor(`campaign #${sibling.json.id} done`, async () => (await api('GET', `/api/campaigns/${sibling.json.id}`)).json.state === 'done', 150000, 500);
    await page.goto(`${base}/#/campaigns/${id}`);
    await page.waitForFunction(() => document.getElementById('rf-phiini')?.dataset.traces === '4', null, { timeout: 20000 });
    const dep = (await api('GET', `/api/campaigns/${id}/report`)).json.phi_ini_dependence;
    check(dep.campaigns.map((c) => c.phi_ini).join() === '0.8,0.82' && dep.curves.length === 4, `the report's φ_ini dependence: ${JSON.stringify(dep.campaigns)}, ${dep.curves.length} curves`);
    for (const [div, key, errKey] of [['rf-phiini', 'delta_phi_max', 'delta_phi_max_se'], ['rf-phiini0', 'phi0', 'phi0_se']]) {
      const fig = await plotted(page, div);
      check(fig.svg && fig.traces.length === 4, `${div}: ${fig.traces.length} traces`);
      for (const t of fig.traces) {
        const curve = dep.curves.find((c) => relClose(c.pressure, t.meta.pressure, 1e-9) && relClose(c.mu, t.meta.mu, 1e-9));
        const pts = curve.points.slice().sort((a, b) => a.phi_ini - b.phi_ini);
        check(t.x.length === 2 && pts.every((p, i) => relClose(t.x[i], p.phi_ini) && (p[key] === null ? Number.isNaN(t.y[i]) || t.y[i] === null : relClose(t.y[i], p[key]))) &&
          (!t.err || pts.every((p, i) => (p[errKey] === null ? Number.isNaN(t.err[i]) : relClose(t.err[i], p[errKey])))),
          `${div} P̂ = ${t.meta.pressure}, μ = ${t.meta.mu}: ${JSON.stringify([t.x, t.y, t.err])}, the report ${JSON.stringify(pts)}`);
      }
    }
    const phiCaption = await page.textContent('#rc-phiini');
    check(phiCaption.includes(`campaign ${sibling.json.id}`) && phiCaption.includes(`campaign ${id}`), `the φ_ini caption: ${phiCaption}`);
    await shot(page, 'report-phi-ini.png', { locator: '[data-figure="phiini"]', dir: OUT });
    log(`φ_ini dependence: campaigns #${sibling.json.id} (0.8) and #${id} (0.82), 4 curves in δφ_max and φ0, equal to the report`);

    check(offsite.length === 0, `the page asked for other hosts: ${offsite.join(', ')}`);
    check(pageErrors.length === 0, `errors in the page:\n  ${pageErrors.join('\n  ')}`);
  } finally {
    if (browser) await browser.close().catch(() => {});
    await stopServer();
    if (!KEEP) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

main(async () => {
  await run();
  return `screenshots, the PDF and the downloads in ${OUT}`;
}, TOTAL_TIMEOUT_MS);
