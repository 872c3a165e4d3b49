#!/usr/bin/env node
// An adaptive sweep (issue 18) in a real browser, against a real dilatancy-server and real
// workers on a temporary database (loopback only).
//
//   node tests/web/test_refinement.mjs [--bin BUILD/bin] [--web REPO/web] [--artifacts DIR]
//                                      [--chromium /usr/bin/chromium] [--keep]
//
// Submits a sweep of tiny jobs with a goal (γ resolution × 3, at most 4 rounds), opens its
// view before any job runs, then starts two workers: the "Refinement" card follows the rounds
// live (no reload) until the refinement stops, and then shows what GET
// /api/sweeps/{id}/refinement says: the state, the outcome and its reason, the goal, the CPU
// spent, every round newest first with its jobs, outcome and each decision's reason. The phase
// diagram of the sweep draws the boundary γ_c(μ) through the curves' γ_c with their brackets
// as horizontal bars. Screenshots under the artifacts folder; every wait is bounded; the server
// and the workers are stopped at the end, also on failure. Runs on node 18.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import {
  ARTIFACTS, BIN, KEEP, WEB, log, check, relClose, request, waitFor, startServer, waitForServer, stopServer,
  launch, openPage, shot, main, sleep,
} from './harness.mjs';

// The page's own formatting and data shaping, to compare what it shows against the API.
const rf = await import(pathToFileURL(path.join(WEB, 'js', 'refinement_math.js')).href);

const TOTAL_TIMEOUT_MS = 280000;
// About 0.2 s a job on one core; with three seeds δφ is significantly negative at γ0,eff = 1
// (−0.09 ± 0.003 at μ = 1, −0.03 ± 0.003 at μ = 0.1) and not at 1e-2, so each μ has a γ_c to
// bracket (the grid's 30 jobs, then two rounds of 12, about 13 s on two workers here).
const TINY = { n: 64, frequency: 0.003, transient_cycles: 1, measured_cycles: 2, samples_per_cycle: 10, growth_steps: 1000 };
const SPEC = {
  name: 'adaptive', preset: 'draft', params: TINY,
  pressure: [2e-3], mu: [0.1, 1], gamma: { log: [1e-4, 1, 5] }, seeds: 3,
  goal: { gamma_resolution: 3, max_rounds: 4 },
};

// Workers of our own, started once the page shows the sweep (the server has none).
const workers = [];
function startWorkers(base, n) {
  for (let i = 1; i <= n; ++i) {
    const out = fs.openSync(path.join(ARTIFACTS, `refinement-worker-${i}.log`), 'w');
    const w = spawn(path.join(BIN, 'dilatancy-worker'), ['--server', base, '--id', `web-${i}`, '--poll-s', '0.2'], { stdio: ['ignore', out, out] });
    w.exited = new Promise((resolve) => w.on('exit', resolve));
    workers.push(w);
  }
}
async function stopWorkers() {
  for (const w of workers) if (w.exitCode === null && w.signalCode === null) w.kill('SIGTERM');
  await Promise.race([Promise.all(workers.map((w) => w.exited)), sleep(8000)]);
  for (const w of workers) if (w.exitCode === null && w.signalCode === null) w.kill('SIGKILL');
}
process.on('exit', () => {
  for (const w of workers) if (w.exitCode === null && w.signalCode === null) w.kill('SIGKILL');
});

async function run() {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'dilatancy-web-refinement-'));
  const logFile = path.join(ARTIFACTS, 'refinement-server.log');
  let browser = null;
  try {
    startServer(tmp, { logFile, workers: 0 });
    const port = await waitForServer(tmp, logFile);
    const base = `http://127.0.0.1:${port}`;
    log(`server at ${base} (no workers yet)`);
    const api = (method, p, body) => request(port, method, p, body);

    // -- a goal the server refuses names its field --
    const bad = await api('POST', '/api/sweeps', { ...SPEC, goal: { gamma_resolution: 0.5 } });
    check(bad.status === 400 && bad.json?.field === 'goal.gamma_resolution', `a bad goal: ${bad.status} ${bad.text}`);

    // -- the sweep, and the answers without a goal --
    const plain = await api('POST', '/api/sweeps', { ...SPEC, name: 'plain', goal: undefined, gamma: [0.5], seeds: 1 });
    check(plain.status === 201, `plain sweep: ${plain.text}`);
    check(!('refinement' in (await api('GET', `/api/sweeps/${plain.json.id}`)).json), 'a sweep without a goal has a "refinement"');
    check((await api('GET', `/api/sweeps/${plain.json.id}/refinement`)).status === 404, 'a sweep without a goal has a refinement route');
    const sub = await api('POST', '/api/sweeps', SPEC);
    check(sub.status === 201, `goal sweep: ${sub.status} ${sub.text}`);
    const id = sub.json.id;
    const first = (await api('GET', `/api/sweeps/${id}/refinement`)).json;
    check(first && first.state === 'refining' && first.rounds.length === 1 && first.rounds[0].jobs === 30,
      `round 0 is the grid's 30 jobs: ${JSON.stringify(first)}`);
    log(`sweep #${id}: ${sub.json.jobs} jobs in round 0; "${first.rounds[0].reason}"`);

    // -- the sweep's view, before any job runs --
    browser = await launch();
    const { page, pageErrors, offsite } = await openPage(browser, port);
    await page.goto(`${base}/#/sweeps/${id}`, { waitUntil: 'load', timeout: 30000 });
    await page.waitForSelector('#refinement-card:not([hidden]) #refinement[data-state="refining"]', { timeout: 15000 });
    check(await page.$eval('#refinement', (b) => b.dataset.round) === '0', 'the card does not start at round 0');
    // A plain sweep's view has no card.
    await page.goto(`${base}/#/sweeps/${plain.json.id}`);
    await page.waitForFunction((pid) => /plain/.test(document.getElementById('sweep-title').textContent) && document.getElementById('sweep-title').textContent.includes(`#${pid}`), plain.json.id, { timeout: 10000 });
    await sleep(500);
    check(await page.$eval('#refinement-card', (c) => c.hidden), 'a sweep without a goal shows the refinement card');
    await page.goto(`${base}/#/sweeps/${id}`);
    await page.waitForSelector('#refinement-card:not([hidden]) #refinement[data-state="refining"]', { timeout: 15000 });
    await page.evaluate(() => {
      window.__noReload = true;
      // Every (round, state) the card shows, as they change.
      window.__seen = [];
      const box = document.getElementById('refinement');
      const record = () => {
        const v = `${box.dataset.round}|${box.dataset.state}`;
        if (window.__seen[window.__seen.length - 1] !== v) window.__seen.push(v);
      };
      record();
      new MutationObserver(record).observe(box, { attributes: true, attributeFilter: ['data-round', 'data-state'] });
    });

    // -- workers: the refinement runs, and the card follows it without a reload --
    startWorkers(base, 2);
    let last = null;
    await waitFor('the refinement to stop', async () => {
      last = (await api('GET', `/api/sweeps/${id}/refinement`)).json;
      return last?.state === 'stopped';
    }, 150000, 500).catch((e) => {
      // Bounded: a refinement still going after 150 s is checked as far as it got (round ≥ 1).
      log(`${e.message}: at round ${last?.rounds?.length - 1}, ${last?.state}`);
    });
    check(last && last.rounds.length >= 2, `the sweep never planned a round after the grid: ${JSON.stringify(last)}`);
    const want = last.state;
    await page.waitForFunction(([state, n]) => {
      const b = document.getElementById('refinement');
      return b.dataset.state === state && Number(b.dataset.rounds) === n;
    }, [want, last.rounds.length], { timeout: 20000, polling: 200 });
    const ref = (await api('GET', `/api/sweeps/${id}/refinement`)).json; // as the card shows it
    fs.writeFileSync(path.join(ARTIFACTS, 'refinement.json'), JSON.stringify(ref, null, 1));
    const summary = (await api('GET', `/api/sweeps/${id}`)).json;
    const seen = await page.evaluate(() => window.__seen);
    log(`refinement: ${ref.rounds.length} rounds, ${ref.state} (${ref.outcome}): "${ref.reason}"; the card showed ${seen.join(' → ')}`);
    check(await page.evaluate(() => window.__noReload === true), 'the page reloaded');
    check(seen[0] === '0|refining' && seen.length >= 2 && Number(seen[seen.length - 1].split('|')[0]) === ref.rounds.length - 1,
      `the card did not follow the rounds live: ${seen.join(' → ')}`);

    // The summary's "refinement" agrees with the route.
    check(summary.refinement && summary.refinement.state === ref.state && summary.refinement.outcome === ref.outcome &&
      summary.refinement.round === ref.rounds.length - 1, `the summary's refinement ${JSON.stringify(summary.refinement)} ≠ the route's`);
    check(JSON.stringify(summary.spec.goal) === JSON.stringify(SPEC.goal), `the spec's goal: ${JSON.stringify(summary.spec.goal)}`);

    // -- the card: state, outcome, reason, goal, CPU spent, rounds newest first with every reason --
    const card = await page.evaluate(() => {
      const b = document.getElementById('refinement');
      return {
        status: b.querySelector('.refinement-status').textContent,
        reason: b.querySelector('.refinement-reason').textContent,
        badges: [...document.querySelectorAll('#refinement-state .badge')].map((x) => x.textContent),
        goal: [...b.querySelectorAll('table.kv tr')].map((tr) => [tr.querySelector('th').textContent, tr.querySelector('td').textContent]),
        spent: b.querySelector('.refinement-spent-text').textContent,
        curves: b.querySelectorAll('.refinement-curves tbody tr').length,
        rounds: [...b.querySelectorAll('.refinement-rounds > li.round')].map((li) => ({
          round: Number(li.dataset.round),
          outcome: li.dataset.outcome,
          head: li.querySelector('.round-head').textContent,
          reason: li.querySelector('.round-reason').textContent,
          decisions: [...li.querySelectorAll('li.decision .decision-reason')].map((d) => d.textContent),
          open: li.querySelector('details').open,
        })),
        counts: document.querySelector('#sweep-summary .sweep-foot').textContent,
      };
    });
    check(card.reason === ref.reason && card.badges[0] === ref.state && (!ref.outcome || card.badges[1] === ref.outcome),
      `the card's state: ${JSON.stringify([card.status, card.badges])}, the API ${ref.state} ${ref.outcome} "${ref.reason}"`);
    check(JSON.stringify(card.goal.slice(0, 6)) === JSON.stringify(rf.goalRows(ref.goal)), `the card's goal ${JSON.stringify(card.goal)} ≠ ${JSON.stringify(ref.goal)}`);
    check(card.goal.some(([k, v]) => k === 'γ resolution' && v === '× 3 in γ0,eff'), `the goal's γ resolution: ${JSON.stringify(card.goal)}`);
    check(card.spent === rf.spentSummary(ref.spent_cpu_s, ref.budget_cpu_s).text && ref.spent_cpu_s > 0,
      `CPU spent: "${card.spent}", the API ${ref.spent_cpu_s} of ${ref.budget_cpu_s}`);
    check(card.curves === ref.curves.length && ref.curves.length === 2, `${card.curves} curve rows for ${ref.curves.length} curves`);
    const items = rf.roundItems(ref);
    check(card.rounds.length === ref.rounds.length && card.rounds.every((r, i) => r.round === items[i].round),
      `rounds shown ${card.rounds.map((r) => r.round)}, expected newest first ${items.map((r) => r.round)}`);
    check(card.rounds.every((r, i) => r.open === items[i].open) && card.rounds[0].open,
      `rounds open: ${card.rounds.map((r) => r.open)}, expected ${items.map((r) => r.open)}`);
    let decisions = 0;
    for (const [i, r] of card.rounds.entries()) {
      const it = items[i];
      check(r.head === it.head && r.reason === it.reason && r.outcome === (it.outcome ?? ''), `round ${r.round}: ${JSON.stringify(r)} ≠ ${JSON.stringify(it)}`);
      check(JSON.stringify(r.decisions) === JSON.stringify(it.decisions.slice(0, 200).map((d) => d.text)),
        `round ${r.round}'s decisions: ${JSON.stringify(r.decisions)}, the API ${JSON.stringify(it.decisions)}`);
      decisions += r.decisions.length;
    }
    const inserted = ref.rounds.slice(1).flatMap((r) => r.decisions || []).filter((d) => d.kind === 'gamma');
    check(inserted.length > 0 && inserted.every((d) => typeof d.reason === 'string' && d.reason.length > 0),
      `no γ inserted with a reason: ${JSON.stringify(ref.rounds)}`);
    log(`card: ${card.rounds.length} rounds, ${decisions} decisions with their reasons, e.g. "${inserted[0].reason}"; ${card.spent}`);
    // Every job of every round, counted live.
    const total = Object.values(summary.counts).reduce((a, v) => a + v, 0);
    check(total === summary.total && total === ref.rounds.reduce((a, r) => a + r.jobs, 0), `the sweep's ${summary.total} jobs against its rounds' ${JSON.stringify(ref.rounds.map((r) => r.jobs))}`);
    if (ref.state === 'stopped') {
      check(card.counts.includes(`${summary.counts.done} done`) && summary.counts.queued === 0 && summary.counts.running === 0,
        `the counts shown: "${card.counts}", the API ${JSON.stringify(summary.counts)}`);
      check(await page.$eval('#sweep-summary .progress', (b) => Number(b.getAttribute('aria-valuenow'))) === 1, 'the bar is not full');
    }
    await shot(page, 'refinement.png');
    await shot(page, 'refinement-card.png', { locator: '#refinement-card' });

    // -- the phase diagram: the boundary γ_c(μ) with its bracket --
    await page.goto(`${base}/#/figures?sweep=${id}`);
    await page.waitForFunction(() => document.getElementById('view-figures').dataset.loaded &&
      (document.getElementById('fig-phase').data || []).length > 0, null, { timeout: 20000 });
    await page.waitForFunction(() => document.getElementById('fig-phase').dataset.boundaryPoints !== undefined, null, { timeout: 20000 });
    const phase = await page.evaluate(() => ({
      pressure: Number(document.getElementById('fig-pressure').value),
      logMu: document.getElementById('fig-log-mu').checked,
      traces: document.getElementById('fig-phase').data.map((t) => ({
        type: t.type, name: t.name, meta: t.meta, x: Array.from(t.x || []), y: Array.from(t.y || []),
        errorX: t.error_x ? { plus: Array.from(t.error_x.array || []), minus: Array.from(t.error_x.arrayminus || []), visible: t.error_x.visible } : null,
      })),
      note: document.getElementById('phase-boundary-note').textContent,
      noteHidden: document.getElementById('phase-boundary-note').hidden,
    }));
    const now = (await api('GET', `/api/sweeps/${id}/refinement`)).json;
    const b = rf.boundarySeries(now.curves, phase.pressure, { logMu: phase.logMu });
    check(b.gammaC.x.length >= 1, `the server's curves have no γ_c at P̂ ${phase.pressure}: ${JSON.stringify(now.curves)}`);
    const line = phase.traces.find((t) => t.meta?.boundary === 'gamma_c');
    check(line, `no boundary trace on the phase diagram: ${JSON.stringify(phase.traces.map((t) => t.name))}`);
    check(line.x.length === b.gammaC.x.length && line.x.every((x, i) => relClose(x, b.gammaC.x[i], 1e-12) && relClose(line.y[i], b.gammaC.y[i], 1e-12)),
      `the boundary's points ${JSON.stringify([line.x, line.y])} ≠ the curves' γ_c ${JSON.stringify([b.gammaC.x, b.gammaC.y])}`);
    // Each point: γ_c the geometric mean of its bracket, the bracket its horizontal bar.
    for (let i = 0; i < line.x.length; ++i) {
      const c = now.curves.find((q) => relClose(q.mu, line.y[i], 1e-12));
      check(c && c.gamma_c_bracket && relClose(c.gamma_c, Math.sqrt(c.gamma_c_bracket[0] * c.gamma_c_bracket[1]), 1e-9) && c.gamma_c_bracket[0] < c.gamma_c_bracket[1],
        `γ_c ${c?.gamma_c} is not the geometric mean of its bracket ${JSON.stringify(c?.gamma_c_bracket)}`);
      check(line.errorX && line.errorX.visible && relClose(line.errorX.minus[i], c.gamma_c - c.gamma_c_bracket[0], 1e-12) &&
        relClose(line.errorX.plus[i], c.gamma_c_bracket[1] - c.gamma_c, 1e-12), `the boundary's bars ${JSON.stringify(line.errorX)} ≠ the bracket ${JSON.stringify(c.gamma_c_bracket)}`);
      // Resolved to × 3 when the refinement stopped at its goal.
      if (now.state === 'stopped' && now.outcome === 'goal') {
        check(c.gamma_c_resolved === true && c.gamma_c_bracket[1] / c.gamma_c_bracket[0] <= 3 * (1 + 1e-9),
          `stopped at the goal with γ_c's bracket ${JSON.stringify(c.gamma_c_bracket)} at μ = ${c.mu} (resolved: ${c.gamma_c_resolved})`);
      }
      log(`phase diagram: γ_c(μ = ${line.y[i]}) = ${line.x[i].toPrecision(3)} in [${c.gamma_c_bracket.map((v) => v.toPrecision(3)).join(', ')}], resolved: ${c.gamma_c_resolved}`);
    }
    // Two μ with a γ_c: the band between the brackets, a closed polygon (lo up in μ, hi back).
    const band = phase.traces.find((t) => t.meta?.boundary === 'band');
    check(b.band ? band && JSON.stringify([band.x, band.y]) === JSON.stringify([b.band.x, b.band.y]) : !band,
      `the band ${JSON.stringify(band && [band.x, band.y])}, expected ${JSON.stringify(b.band)}`);
    const peak = phase.traces.find((t) => t.meta?.boundary === 'peak');
    check(b.peak.x.length ? peak && JSON.stringify([peak.x, peak.y]) === JSON.stringify([b.peak.x, b.peak.y]) : !peak,
      `the γ of δφ_max ${JSON.stringify(peak && [peak.x, peak.y])}, expected ${JSON.stringify([b.peak.x, b.peak.y])}`);
    check(!phase.noteHidden && phase.note.includes(`sweep #${id}`), `the note under the phase diagram: "${phase.note}"`);
    await shot(page, 'refinement-phase.png', { locator: '#fig-phase' });

    check(offsite.length === 0, `the page asked for other hosts: ${offsite.join(', ')}`);
    check(pageErrors.length === 0, `errors in the page:\n  ${pageErrors.join('\n  ')}`);
  } finally {
    if (browser) await browser.close().catch(() => {});
    await stopWorkers();
    await stopServer();
    if (!KEEP) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

main(async () => {
  await run();
  return `screenshots in ${ARTIFACTS}`;
}, TOTAL_TIMEOUT_MS);
