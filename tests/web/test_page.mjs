#!/usr/bin/env node
// The web page in a real browser, against a real dilatancy-server with real workers on a
// temporary database (loopback only).
//
//   node tests/web/test_page.mjs [--bin BUILD/bin] [--web REPO/web] [--artifacts DIR]
//                                [--chromium /usr/bin/chromium] [--keep]
//
// Also from the environment: DILATANCY_BIN, DILATANCY_WEB, DILATANCY_WEB_ARTIFACTS, CHROMIUM.
// Submits a tiny sweep through the form, watches its progress bar move and reach done without
// a reload, checks the δφ–γ plot's points against /api/results (and the other figures against
// the same results), a bad value's server error beside its field, the snapshot canvas, φ per
// cycle growing live in a running job's view, cancel from the sweeps list; saves screenshots of
// the main views under the artifacts folder. Every wait is bounded; the server is stopped at
// the end, also on failure. Runs on node 18.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  ARTIFACTS, KEEP, log, Failure, check, relClose, request, waitFor, startServer, waitForServer, stopServer,
  launch, openPage, shot, main,
} from './harness.mjs';

const TOTAL_TIMEOUT_MS = 420000;

// ---- the test -----------------------------------------------------------------------------
// Short jobs. The live views are checked while the workers hold their runs half-way (the test
// hook DILATANCY_TEST_HOLD_AT: every run waits there until RELEASE exists), so what the page
// shows mid-run is seen however fast the engine is.
const HOLD_AT = 0.5;
const TINY = {
  n: '64', frequency: '0.003', transient_cycles: '1', measured_cycles: '2', samples_per_cycle: '10', growth_steps: '1000',
};

async function run() {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  for (const f of fs.readdirSync(ARTIFACTS)) if (f.endsWith('.png')) fs.rmSync(path.join(ARTIFACTS, f));
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'dilatancy-web-'));
  const release = path.join(tmp, 'release');
  const holdRuns = () => fs.rmSync(release, { force: true });
  const releaseRuns = () => fs.writeFileSync(release, 'go');
  let browser = null;
  try {
    startServer(tmp, { env: { DILATANCY_TEST_HOLD_AT: String(HOLD_AT), DILATANCY_TEST_HOLD_RELEASE: release } });
    const port = await waitForServer(tmp);
    const base = `http://127.0.0.1:${port}`;
    log(`server at ${base}`);
    const api = (method, p, body) => request(port, method, p, body);
    await waitFor('two active workers', async () => (await api('GET', '/api/health')).json?.workers?.local === 2, 10000);

    browser = await launch();
    log(`chromium ${browser.version()} started`);
    // Nothing but the server: a request anywhere else fails the test (and is refused).
    const { page, pageErrors, offsite } = await openPage(browser, port);

    // -- the page loads, with plotly from node_modules via /vendor/plotly --
    await page.goto(`${base}/`, { waitUntil: 'load', timeout: 30000 });
    await page.waitForSelector('#sweep-form[data-ready="true"]', { timeout: 15000 });
    log('the page is up');
    check(await page.evaluate(() => typeof window.Plotly?.react === 'function'), 'plotly did not load from /vendor/plotly/plotly.min.js');
    await page.evaluate(() => {
      window.__noReload = true;
    });
    const presets = (await api('GET', '/api/presets')).json.presets.map((p) => p.name);
    const shown = await page.$$eval('#f-preset option', (os) => os.map((o) => o.value));
    check(JSON.stringify(shown) === JSON.stringify(presets), `preset options ${shown} ≠ ${presets}`);

    // -- the form: the tiny sweep --
    await page.selectOption('#f-preset', 'draft');
    await page.fill('#f-name', 'browser test');
    await page.selectOption('#axis-gamma-mode', 'log');
    await page.fill('#axis-gamma-from', '1e-3');
    await page.fill('#axis-gamma-to', '1e-1');
    await page.fill('#axis-gamma-n', '3');
    await page.selectOption('#axis-mu-mode', 'list');
    await page.fill('#axis-mu-list', '0.1, 1');
    // The preset's measured cost before the sweep starts: jobs × seconds per job ÷ workers.
    const draftPreset = (await api('GET', '/api/presets')).json.presets.find((p) => p.name === 'draft');
    check(draftPreset.seconds_per_job > 0, `draft has no measured seconds per job: ${JSON.stringify(draftPreset)}`);
    await page.waitForFunction(() => document.getElementById('cost-estimate')?.dataset.measured === 'true', null, { timeout: 5000 });
    const presetCost = await page.evaluate(() => ({ ...document.getElementById('cost-estimate').dataset, basis: document.getElementById('cost-basis').textContent }));
    check(Number(presetCost.secondsPerJob) === draftPreset.seconds_per_job && Math.abs(Number(presetCost.cpuSeconds) - 6 * draftPreset.seconds_per_job) < 1e-9,
      `the form shows ${JSON.stringify(presetCost)}, expected 6 × ${draftPreset.seconds_per_job} s measured for draft`);
    check(/measured for preset draft/.test(presetCost.basis), `cost basis: ${presetCost.basis}`);
    log(`form: preset draft, 6 jobs × ${draftPreset.seconds_per_job} s measured`);
    await page.click('#params-details > summary');
    for (const [k, v] of Object.entries(TINY)) await page.fill(`#param-${k}`, v);
    check(await page.getAttribute('#cost-estimate', 'data-measured') === 'false', 'overridden parameters still show the preset\'s measured cost');
    const jobs = Number(await page.getAttribute('#job-count', 'data-jobs'));
    check(jobs === 6, `the form counts ${jobs} jobs, expected 3 × 2 = 6`);
    const cost = Number(await page.getAttribute('#cost-estimate', 'data-cpu-seconds'));
    check(cost > 0 && cost < 60, `cost estimate ${cost} CPU s for six tiny jobs`);
    log(`form: 6 jobs, estimated ${cost.toFixed(2)} CPU s`);

    // -- a bad value: the server's error beside its field, nothing written --
    await page.selectOption('#axis-gamma-mode', 'list');
    await page.fill('#axis-gamma-list', '1e-3, 3');
    await page.click('#submit');
    await page.waitForFunction(() => document.getElementById('err-gamma').textContent.trim() !== '', null, { timeout: 10000 });
    const gammaErr = await page.evaluate(() => ({
      text: document.getElementById('err-gamma').textContent,
      field: document.getElementById('err-gamma').dataset.field,
      general: document.getElementById('err-general').textContent,
      invalid: document.getElementById('axis-gamma-list').getAttribute('aria-invalid'),
    }));
    const direct = await api('POST', '/api/sweeps', {
      name: 'x', preset: 'draft', gamma: [1e-3, 3], mu: [0.1, 1], params: Object.fromEntries(Object.entries(TINY).map(([k, v]) => [k, Number(v)])),
    });
    check(direct.status === 400 && direct.json.field === 'gamma[1]', `the server answers ${direct.status} ${direct.text}`);
    check(gammaErr.text === direct.json.error && gammaErr.field === 'gamma[1]' && gammaErr.general === '' && gammaErr.invalid === 'true',
      `gamma's error slot shows ${JSON.stringify(gammaErr)}, the server said ${direct.text}`);
    log(`bad gamma: "${gammaErr.text}" beside the γ field`);
    await shot(page, 'form-error.png', { locator: '#sweep-form' });
    // A bad parameter goes beside that parameter's input.
    await page.fill('#axis-gamma-list', '1e-3');
    await page.fill('#param-dt', '5');
    await page.click('#submit');
    await page.waitForFunction(() => document.getElementById('err-param-dt').textContent.trim() !== '', null, { timeout: 10000 });
    const dtErr = await page.textContent('#err-param-dt');
    check(/dt/.test(dtErr) && (await page.textContent('#err-gamma')) === '', `dt's error: "${dtErr}"`);
    log(`bad dt: "${dtErr}" beside params.dt`);
    check((await api('GET', '/api/sweeps')).json.sweeps.length === 0, 'a refused sweep was written');
    await page.fill('#param-dt', '');
    await page.selectOption('#axis-gamma-mode', 'log');

    // -- submit; record every value the progress bar takes, live, without reloading --
    await page.evaluate(() => {
      window.__progress = [];
      const box = document.getElementById('sweeps');
      const record = () => {
        const bar = box.querySelector('.sweep[data-sweep-id] .progress');
        if (!bar) return;
        const v = Number(bar.getAttribute('aria-valuenow'));
        const seen = window.__progress;
        if (!seen.length || seen[seen.length - 1] !== v) seen.push(v);
      };
      new MutationObserver(record).observe(box, { subtree: true, childList: true, attributes: true, attributeFilter: ['aria-valuenow'] });
    });
    await page.click('#submit');
    await page.waitForSelector('#submitted-link', { timeout: 10000 });
    const sweepId = Number(await page.getAttribute('#submitted-link', 'data-sweep-id'));
    check(Number.isInteger(sweepId) && sweepId > 0, 'no sweep id after submitting');
    log(`submitted sweep #${sweepId}`);
    const row = `.sweep[data-sweep-id="${sweepId}"]`;
    await page.waitForSelector(row, { timeout: 10000 });
    // Held half-way, the sweep cannot end before the bar has shown where it is.
    await page.waitForFunction(() => window.__progress.some((v) => v > 0 && v < 1), null, { timeout: 60000, polling: 100 });
    releaseRuns();
    await page.waitForSelector(`${row} .badge.state-done`, { timeout: 120000 });
    const progress = await page.evaluate(() => window.__progress);
    log(`progress bar values: ${progress.map((v) => v.toFixed(3)).join(' → ')}`);
    check(progress.some((v) => v > 0 && v < 1), `the bar never showed a value between 0 and 1: ${progress}`);
    check(progress[progress.length - 1] === 1, `the bar ends at ${progress[progress.length - 1]}, not 1`);
    for (let i = 1; i < progress.length; ++i) check(progress[i] >= progress[i - 1] - 1e-9, `the bar went back: ${progress}`);
    check(await page.evaluate(() => window.__noReload === true), 'the page reloaded');
    const doneText = await page.textContent(`${row} .counts`);
    check(/6 done/.test(doneText), `counts "${doneText}"`);
    await shot(page, 'sweeps.png', { fullPage: false });

    // -- the sweep's job table shows where each job ran: the host (and the Slurm job, under Slurm) --
    await page.goto(`${base}/#/sweeps/${sweepId}`);
    await page.waitForFunction(() => document.querySelectorAll('#jobs-table tbody tr').length === 6, null, { timeout: 15000 });
    const apiJobs = (await api('GET', `/api/sweeps/${sweepId}/jobs`)).json.jobs;
    const placed = await page.$$eval('#jobs-table tbody tr', (rs) => rs.map((r) => ({
      id: Number(r.dataset.jobId), host: r.querySelector('.job-host').textContent, slurm: r.querySelector('.job-slurm').textContent,
    })));
    check(placed.length === 6, `the job table shows ${placed.length} rows`);
    for (const p of placed) {
      const j = apiJobs.find((x) => x.id === p.id);
      check(j && p.host !== '' && p.host === j.host && p.slurm === (j.slurm_job || ''),
        `job ${p.id}: the table shows host "${p.host}", Slurm job "${p.slurm}"; the API ${JSON.stringify(j && { host: j.host, slurm_job: j.slurm_job })}`);
    }
    log(`job table: ran on ${[...new Set(placed.map((p) => p.host))].join(', ')}`);

    // -- the figures against /api/results --
    const results = (await api('GET', `/api/results?sweep=${sweepId}&limit=10000`)).json;
    check(results.total === 6 && results.results.length === 6, `/api/results has ${results.total} rows`);
    await page.goto(`${base}/#/figures?sweep=${sweepId}`);
    await page.waitForFunction(() => document.getElementById('view-figures').dataset.loaded, null, { timeout: 20000 });
    await page.waitForFunction(() => (document.getElementById('fig2').data || []).length > 0, null, { timeout: 20000 });
    const figs = await page.evaluate(() => {
      const pick = (id) => (document.getElementById(id).data || []).map((t) => {
        if (t.type === 'heatmap') {
          // Flattened to points: (x[c], y[r]) coloured z[r][c].
          const x = [];
          const y = [];
          const color = [];
          t.z.forEach((row, r) => row.forEach((v, c) => {
            if (v === null) return;
            x.push(t.x[c]);
            y.push(t.y[r]);
            color.push(v);
          }));
          return { type: 'heatmap', x, y, color, cmin: t.zmin, cmax: t.zmax, zmid: t.zmid };
        }
        return {
          type: t.type, name: t.name, x: Array.from(t.x || []), y: Array.from(t.y || []), meta: t.meta, errorVisible: !!t.error_y?.visible,
          color: t.marker?.color ? Array.from(t.marker.color) : null, cmin: t.marker?.cmin, cmax: t.marker?.cmax,
        };
      });
      return {
        fig2: pick('fig2'), fig3: pick('fig3'), fig4: pick('fig4'), phase: pick('fig-phase'),
        xtype: document.getElementById('fig2').layout.xaxis.type,
        pressure: Number(document.getElementById('fig-pressure').value),
        mu: Number(document.getElementById('fig-mu').value),
        csv: document.getElementById('download-csv').getAttribute('href'),
      };
    });
    check(figs.xtype === 'log', `Fig. 2's γ axis is ${figs.xtype}, not log`);
    const rowsAtP = results.results.filter((r) => relClose(r.pressure, figs.pressure, 1e-9));
    check(rowsAtP.length === 6, `${rowsAtP.length} results at the chosen P̂ ${figs.pressure}`);
    let matched = 0;
    for (const r of rowsAtP) {
      const trace = figs.fig2.find((t) => relClose(t.meta.mu, r.mu, 1e-9));
      check(trace, `Fig. 2 has no trace for μ = ${r.mu}`);
      const i = trace.x.findIndex((x) => relClose(x, r.gamma, 1e-12));
      check(i >= 0, `Fig. 2's μ = ${r.mu} trace has no point at γ = ${r.gamma}`);
      check(relClose(trace.y[i], r.delta_phi, 1e-12), `Fig. 2 at μ = ${r.mu}, γ = ${r.gamma}: ${trace.y[i]} ≠ /api/results ${r.delta_phi}`);
      matched++;
    }
    const points2 = figs.fig2.reduce((a, t) => a + t.x.length, 0);
    check(points2 === rowsAtP.length && matched === rowsAtP.length, `Fig. 2 has ${points2} points for ${rowsAtP.length} results`);
    check(figs.fig2.every((t) => !t.errorVisible), 'error bars shown where no seed repeats');
    log(`Fig. 2: ${points2} points, each equal to /api/results to 1e-12`);
    // Fig. 3: δφ_max(μ) = the largest δφ over γ at each μ.
    const f3 = figs.fig3[0];
    check(figs.fig3.length === 1 && f3.x.length === 2, `Fig. 3: ${JSON.stringify(figs.fig3)}`);
    for (let i = 0; i < f3.x.length; ++i) {
      const best = Math.max(...rowsAtP.filter((r) => relClose(r.mu, f3.x[i], 1e-9)).map((r) => r.delta_phi));
      check(relClose(f3.y[i], best, 1e-12), `Fig. 3 at μ = ${f3.x[i]}: ${f3.y[i]} ≠ max ${best}`);
    }
    // Fig. 4: δφ(γ) at the chosen μ.
    const f4 = figs.fig4[0];
    const at4 = rowsAtP.filter((r) => relClose(r.mu, figs.mu, 1e-9)).sort((a, b) => a.gamma - b.gamma);
    check(figs.fig4.length === 1 && f4.y.length === 3 && at4.every((r, i) => relClose(f4.y[i], r.delta_phi, 1e-12)), `Fig. 4: ${JSON.stringify(f4)}`);
    // The field figure (issue 31): the chosen measured quantity of the server's table against
    // γ for each μ at P̂, each point the result's own (one seed a point here).
    const fields = (await api('GET', '/api/result-fields')).json.fields.map((f) => f.name);
    await page.waitForFunction(() => document.getElementById('fig-field').options.length > 0, null, { timeout: 20000 });
    const options = await page.evaluate(() => Array.from(document.getElementById('fig-field').options).map((o) => o.value));
    check(JSON.stringify(options) === JSON.stringify(fields), `the field figure offers ${options}, the table is ${fields}`);
    for (const name of ['stroboscopic_msd', 'phi0']) {
      await page.selectOption('#fig-field', name);
      await page.waitForFunction((n) => (document.getElementById('fig-field-plot').data || []).some((t) => t.meta.field === n), name, { timeout: 20000 });
      const traces = await page.evaluate(() => (document.getElementById('fig-field-plot').data || []).map((t) => ({ x: Array.from(t.x), y: Array.from(t.y), meta: t.meta })));
      let shown = 0;
      for (const r of rowsAtP) {
        const t = traces.find((tr) => relClose(tr.meta.mu, r.mu, 1e-9));
        check(t, `the ${name} figure has no trace for μ = ${r.mu}`);
        const i = t.x.findIndex((x) => relClose(x, r.gamma, 1e-12));
        check(i >= 0 && relClose(t.y[i], r[name], 1e-12), `the ${name} figure at μ = ${r.mu}, γ = ${r.gamma}: ${t.y[i]} ≠ /api/results ${r[name]}`);
        shown++;
      }
      log(`field figure, ${name}: ${shown} points, each equal to /api/results`);
    }
    // Phase diagram: every result, coloured by δφ on a scale centred at 0.
    const ph = figs.phase[0];
    check(ph.x.length === 6 && ph.color.length === 6 && relClose(ph.cmin, -ph.cmax, 1e-12), `phase diagram: ${JSON.stringify(ph)}`);
    for (let i = 0; i < ph.x.length; ++i) {
      const r = rowsAtP.find((q) => relClose(q.gamma, ph.x[i], 1e-12) && relClose(q.mu, ph.y[i], 1e-12));
      check(r && relClose(ph.color[i], r.delta_phi, 1e-12), `phase point ${i} does not match /api/results`);
    }
    log('Figs. 3, 4 and the phase diagram agree with /api/results');
    // Downloads: the CSV link carries the same filter.
    check(figs.csv === `/api/results.csv?sweep=${sweepId}`, `CSV link ${figs.csv}`);
    const csv = await api('GET', figs.csv);
    check(csv.status === 200 && csv.text.trim().split('\n').length === 7, `CSV: ${csv.status}, ${csv.text.split('\n').length} lines`);
    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click('#download-json')]);
    const saved = path.join(tmp, 'results.json');
    await download.saveAs(saved);
    const dl = JSON.parse(fs.readFileSync(saved, 'utf8'));
    check(dl.results.length === 6 && dl.results.every((r, i) => r.job_id === results.results[i].job_id), 'the JSON download is not /api/results');
    const tableRows = await page.$$eval('#results-table tbody tr', (rs) => rs.length);
    check(tableRows === 6, `results table has ${tableRows} rows`);
    // Its columns after the point are the server's table of result fields, in order (issue 31).
    await page.waitForFunction((n) => document.querySelectorAll('#results-table thead th').length === 6 + n, fields.length, { timeout: 20000 });
    const columns = await page.$$eval('#results-table thead th', (hs) => hs.slice(6).map((h) => h.dataset.field));
    check(JSON.stringify(columns) === JSON.stringify(fields), `the results table's columns ${columns} are not the table's ${fields}`);
    await shot(page, 'figures.png');

    // -- a done job: δφ, the loop, the snapshot --
    const jobId = results.results[results.results.length - 1].job_id;
    await page.click(`#results-table tbody tr[data-job-id="${jobId}"] a[href="#/jobs/${jobId}"]`);
    await page.waitForSelector('#snapshot[data-rendered="true"]', { timeout: 20000 });
    const snap = (await api('GET', `/api/jobs/${jobId}/snapshot`)).json;
    const job = (await api('GET', `/api/jobs/${jobId}`)).json;
    const canvas = await page.evaluate(() => {
      const c = document.getElementById('snapshot');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let ink = 0;
      let forceInk = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ink++;
        if (d[i] > 110 && d[i] < 160 && d[i + 1] < 60 && d[i + 2] < 60) forceInk++; // the force lines' dark red
      }
      return { disks: Number(c.dataset.disks), contacts: Number(c.dataset.contacts), wall: Number(c.dataset.wallDisks), ink: ink / (d.length / 4), forceInk, w: c.width, h: c.height };
    });
    check(canvas.disks === snap.particles.x.length && canvas.disks === 64, `snapshot drew ${canvas.disks} disks, the snapshot has ${snap.particles.x.length}`);
    check(canvas.contacts === snap.contacts.length && canvas.contacts > 0, `snapshot drew ${canvas.contacts} contacts of ${snap.contacts.length}`);
    check(canvas.wall === snap.walls.bottom.x.length + snap.walls.top.x.length, 'wall disks');
    check(canvas.ink > 0.3 && canvas.forceInk > 100, `the canvas looks empty: ${JSON.stringify(canvas)}`);
    log(`snapshot: ${canvas.disks} disks, ${canvas.wall} wall disks, ${canvas.contacts} contacts, ${(100 * canvas.ink).toFixed(0)} % of ${canvas.w}×${canvas.h} pixels drawn`);
    const jobView = await page.evaluate(() => ({
      delta: document.getElementById('job-delta-phi')?.textContent,
      phiPoints: Number(document.getElementById('plot-phi-cycles').dataset.points),
      loop: (document.getElementById('plot-loop').data || []).reduce((a, t) => a + (t.x?.length || 0), 0),
    }));
    check(jobView.phiPoints === 3, `φ per cycle shows ${jobView.phiPoints} cycles, expected 1 + 2`);
    check(jobView.loop === job.result.series.strain.length && jobView.loop > 0, `the loop has ${jobView.loop} points of ${job.result.series.strain.length}`);
    check(jobView.delta && jobView.delta.includes('δφ'), `no δφ in the job view: ${jobView.delta}`);
    // The result box lists every measured field of the server's table but δφ and its error.
    const tableFields = (await api('GET', '/api/result-fields')).json.fields.map((f) => f.name);
    await page.waitForFunction((n) => Number(document.getElementById('job-result')?.dataset.fields) === n,
      tableFields.length - 2, { timeout: 20000, polling: 100 });
    const listed = await page.evaluate(() => [...document.querySelectorAll('#job-result table.kv th span[title]')].map((s) => s.textContent));
    check(JSON.stringify(listed) === JSON.stringify(tableFields.filter((f) => f !== 'delta_phi' && f !== 'delta_phi_err')),
      `the job view lists ${listed.join(', ')}; the table has ${tableFields.join(', ')}`);
    await shot(page, 'job.png');
    await shot(page, 'snapshot.png', { locator: '#snapshot' });

    // -- a running sweep in the list, and a running job: φ per cycle grows live --
    holdRuns();  // the live job waits half-way, in its shear (cycle > 1), until released
    const live = await api('POST', '/api/sweeps', {
      name: 'live', preset: 'draft', gamma: [0.05], mu: [0.5],
      // relax_max_steps bounds the relaxation, so half-way by steps is in the shear (cycle ~3.7).
      params: { n: 1024, frequency: 5e-4, transient_cycles: 3, measured_cycles: 5, samples_per_cycle: 10, growth_steps: 1000, relax_max_steps: 20000 },
    });
    check(live.status === 201, `live sweep: ${live.text}`);
    await page.goto(`${base}/#/`);
    const liveRow = `.sweep[data-sweep-id="${live.json.id}"]`;
    await page.waitForFunction((sel) => {
      const v = Number(document.querySelector(`${sel} .progress`)?.getAttribute('aria-valuenow'));
      return document.querySelector(`${sel} .badge.state-running`) && v > 0 && v < 1;
    }, liveRow, { timeout: 60000, polling: 100 });
    await shot(page, 'sweeps-running.png', { fullPage: false });
    const liveJob = (await api('GET', `/api/sweeps/${live.json.id}/jobs`)).json.jobs[0].id;
    await page.goto(`${base}/#/jobs/${liveJob}`);
    await page.waitForSelector('#plot-phi-cycles[data-points]', { timeout: 10000 });
    await page.evaluate(() => {
      // Every count of cycles the plot shows while the job's badge says running.
      window.__cycles = [];
      const div = document.getElementById('plot-phi-cycles');
      const record = () => {
        const running = document.querySelector('#job-title .badge')?.textContent === 'running';
        const n = Number(div.dataset.points);
        const seen = window.__cycles;
        if (running && (!seen.length || seen[seen.length - 1] !== n)) seen.push(n);
      };
      record();
      new MutationObserver(record).observe(document.getElementById('view-job'), { subtree: true, childList: true, attributes: true, attributeFilter: ['data-points'] });
    });
    await page.waitForFunction(() => window.__cycles.some((n) => n >= 1), null, { timeout: 60000, polling: 200 });
    await shot(page, 'job-running.png', { fullPage: false });
    releaseRuns();
    await page.waitForSelector('#job-title .badge.state-done', { timeout: 120000 });
    await page.waitForFunction(() => Number(document.getElementById('plot-phi-cycles').dataset.points) === 8, null, { timeout: 15000 });
    const cycles = await page.evaluate(() => window.__cycles);
    log(`running job #${liveJob}: cycles shown while running ${cycles.join(' → ')}; 8 when done`);
    // Shown while it ran (held mid-shear: some cycles, not all), then all 8 in the same view.
    check(cycles.some((n) => n >= 1 && n < 8), `φ per cycle showed no cycle while the job ran: ${cycles}`);

    // -- cancel from the sweeps list --
    const slow = await api('POST', '/api/sweeps', { name: 'to cancel', preset: 'paper', gamma: [0.01], mu: [0.2], priority: -5 });
    check(slow.status === 201, `slow sweep: ${slow.text}`);
    await page.goto(`${base}/#/`);
    const slowRow = `.sweep[data-sweep-id="${slow.json.id}"]`;
    await page.click(`${slowRow} button[data-action="cancel"]`, { timeout: 15000 });
    await page.waitForSelector(`${slowRow} .badge.state-cancelled`, { timeout: 20000 });
    const slowState = (await api('GET', `/api/sweeps/${slow.json.id}`)).json.state;
    check(slowState === 'cancelled', `the cancelled sweep is ${slowState}`);
    log('cancel button: the sweep is cancelled');

    // -- description and tags: shown, edited in place, filtered by (issue 16) --
    await page.goto(`${base}/#/sweeps/${slow.json.id}`);
    await page.click('#sweep-notes button[data-action="edit-notes"]', { timeout: 15000 });
    await page.fill('#notes-description', 'the paper preset, cancelled on purpose');
    await page.fill('#notes-tags', 'ui-test, paper bad tag!');
    await page.click('#sweep-notes button[data-action="save-notes"]');
    await page.waitForFunction(() => /tags\[3\]/.test(document.querySelector('#sweep-notes .field-error')?.textContent || ''), null, { timeout: 10000 });
    check(((await api('GET', `/api/sweeps/${slow.json.id}`)).json.tags || []).length === 0, 'a refused edit changed the tags');
    await page.fill('#notes-tags', 'ui-test, paper');
    await page.click('#sweep-notes button[data-action="save-notes"]');
    await page.waitForFunction(() => /cancelled on purpose/.test(document.querySelector('#sweep-notes .description')?.textContent || ''), null, { timeout: 10000 });
    const notes = (await api('GET', `/api/sweeps/${slow.json.id}`)).json;
    check(JSON.stringify(notes.tags) === '["ui-test","paper"]' && notes.description === 'the paper preset, cancelled on purpose',
      `notes stored: ${JSON.stringify([notes.tags, notes.description])}`);
    await page.goto(`${base}/#/`);
    await page.fill('#sweeps-tag', 'ui-test');
    await page.waitForFunction((id) => {
      const rows = [...document.querySelectorAll('#sweeps .sweep[data-sweep-id]')];
      return rows.length === 1 && rows[0].dataset.sweepId === String(id) && rows[0].querySelector('.tag[data-tag="ui-test"]');
    }, slow.json.id, { timeout: 10000 });
    await page.fill('#sweeps-tag', '');
    log('notes: the description and tags edited in place; the list filtered by a tag');

    // -- thousands of jobs: the views page on the server and stay quick --
    const big = await api('POST', '/api/sweeps', {
      name: 'many', preset: 'draft', gamma: { log: [1e-4, 1e-1, 40] }, mu: { linear: [0, 1, 10] }, seeds: 10, priority: -10,
      params: Object.fromEntries(Object.entries(TINY).map(([k, v]) => [k, Number(v)])),
    });
    check(big.status === 201 && big.json.jobs === 4000, `big sweep: ${big.text}`);
    let t = Date.now();
    await page.goto(`${base}/#/sweeps/${big.json.id}`);
    await page.waitForFunction(() => document.querySelectorAll('#jobs-table tbody tr').length === 50 &&
      /of 4000/.test(document.getElementById('jobs-pager').textContent), null, { timeout: 15000 });
    const sweepMs = Date.now() - t;
    await shot(page, 'sweep-jobs.png', { fullPage: false });
    await page.click('#jobs-pager button:last-child');
    await page.waitForFunction(() => /^51–100 of 4000/.test(document.querySelector('#jobs-pager .hint').textContent), null, { timeout: 10000 });
    t = Date.now();
    await page.goto(`${base}/#/figures`);
    await page.waitForFunction((n) => Number(document.getElementById('view-figures').dataset.loaded) >= 1 &&
      /of \d+/.test(document.getElementById('results-pager').textContent), null, { timeout: 15000 });
    const figMs = Date.now() - t;
    const shownRows = await page.$$eval('#results-table tbody tr', (rs) => rs.length);
    check(shownRows <= 50, `the results table shows ${shownRows} rows: not paginated`);
    const c = await api('POST', `/api/sweeps/${big.json.id}/cancel`);
    check(c.status === 200, `cancel: ${c.text}`);
    t = Date.now();
    await page.evaluate(() => new Promise((r) => setTimeout(r, 0)));
    const tickMs = Date.now() - t;
    // Times are reported, not judged (speed belongs to benchmarks; a loaded machine must not
    // change the verdict): what is checked is that the views page on the server (50 rows "of
    // 4000", the results table paginated) and come up within the waits' bounds.
    log(`4000 jobs: sweep view ${sweepMs} ms (50 a page), figures ${figMs} ms, page answers in ${tickMs} ms after the cancel`);
    await shot(page, 'figures-all.png');

    // -- the accuracy–cost plot of a tiny study: one curve per knob, the preset marked --
    const tinyParams = Object.fromEntries(Object.entries(TINY).map(([k, v]) => [k, Number(v)]));
    const study = await api('POST', '/api/sweeps', {
      name: 'tiny study', preset: 'draft', params: tinyParams, pressure: [2e-3], gamma: [1e-2], mu: [1], priority: 10,
      study: { knobs: { dt: [0.02, 0.03, 0.05], n: [32, 48, 64] }, presets: ['draft'] },
    });
    check(study.status === 201, `study: ${study.text}`);
    await waitFor('the tiny study done', async () => (await api('GET', `/api/sweeps/${study.json.id}`)).json.state === 'done', 180000, 200);
    await page.goto(`${base}/#/figures`);
    await page.waitForFunction(() => !document.getElementById('study-card').hidden &&
      (document.getElementById('fig-study').data || []).length >= 2, null, { timeout: 15000 });
    const plotted = await page.evaluate(() => ({
      names: document.getElementById('fig-study').data.map((t) => t.name),
      xlog: document.getElementById('fig-study').layout.xaxis.type, ylog: document.getElementById('fig-study').layout.yaxis.type,
    }));
    check(plotted.names.includes('dt') && plotted.names.includes('N') && plotted.names.includes('presets') &&
      plotted.xlog === 'log' && plotted.ylog === 'log', `the accuracy–cost plot: ${JSON.stringify(plotted)}`);
    log(`accuracy–cost plot: ${plotted.names.join(', ')}, log–log`);
    await shot(page, 'study.png');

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
  return `screenshots in ${ARTIFACTS}`;
}, TOTAL_TIMEOUT_MS);
