// One campaign's report (#/campaigns/ID), laid out as the paper: Fig. 1 (a final snapshot with
// its force network), Fig. 2 (a)/(b), Fig. 3, Fig. 4, γ_c and γ_S against P̂, the claims with
// their verdicts and evidence, the fidelity and the cost. Live while the campaign runs (sweep
// events, throttled); prints as a document (style.css @media print: each figure also as a
// static SVG, which prints and scales); downloads as the report's JSON, byte for byte, and as
// one self-contained HTML file.
import { api } from './api.js';
import { events } from './events.js';
import { el, num, badge, progressBar, updateProgressBar, kvTable, formatTime, download, throttle, plot, plotly } from './dom.js';
import { drawSnapshot } from './snapshot.js';
import { formatDuration } from './sweepmath.js';
import {
  fig2Panels, fig3Curves, fig4Curves, criticalStrainSeries, phiIniCurves, claimRows, verdictCounts, fidelityRows,
  costSummary, formatHours, colourIndex, gridValues, logRange, scriptSafeJson, scalableSvg, escapeHtml, reportPoints, VERDICTS, verdictClass,
} from './report_math.js';

const $ = (id) => document.getElementById(id);
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22'];
// The static figures' size in CSS pixels, and their font: a column of an A4 page (~85 mm, as
// the paper's 8.5 cm figures) then reads at about 8 pt.
const SVG_SIZE = { width: 520, height: 380 };
const SVG_FONT = 14;
const view = {
  id: null, text: null, report: null, seq: 0, renders: 0, snapshotFor: null, snapshotJob: null,
  svgTimer: null, svgPromise: Promise.resolve(), figureKeys: '', css: null, doneCount: null, phi0: 'relaxed',
};

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

// ---- layout ------------------------------------------------------------------------------

function figureCard(key, title, extraClass = '') {
  return el('figure', { class: `card report-figure ${extraClass}`, dataset: { figure: key } },
    el('h3', {}, title),
    key === 'fig1'
      ? el('div', { class: 'snapshot-wrap' }, el('canvas', { id: 'report-snapshot', width: 600, height: 400, hidden: true }))
      : el('div', { class: 'plot report-plot screen-only', id: `rf-${key}` }),
    key === 'fig1' ? null : el('div', { class: 'figure-svg print-only', id: `rs-${key}` }),
    el('figcaption', { id: `rc-${key}` }));
}

// The figure cards, rebuilt only when the set of panels changes (more pressures in Fig. 2).
function layout(panels) {
  const keys = ['fig1', ...panels.map((p) => `fig2${p.label}`), 'fig3', 'fig4', 'critical', 'phiini', 'phiini0', 'strains'].join();
  if (keys === view.figureKeys) return;
  view.figureKeys = keys;
  const box = $('report-figures');
  box.replaceChildren(
    figureCard('fig1', 'Fig. 1 — a snapshot of the system', 'wide'),
    ...panels.map((p) => figureCard(`fig2${p.label}`, `Fig. 2(${p.label}) — δφ against γ0,eff for various μ at P̂ = ${num(p.pressure)}`)),
    figureCard('fig3', 'Fig. 3 — δφ_max against μ for various P̂'),
    figureCard('fig4', 'Fig. 4 — δφ against γ0,eff for various P̂ at μ = 1'),
    figureCard('critical', 'γ_c and γ_S against P̂ — the critical strain of dilatancy and the softening strain'),
    figureCard('phiini', 'δφ_max against φ_ini — the dependence the paper defers ("will be reported elsewhere")'),
    figureCard('phiini0', 'φ0 against φ_ini — the prepared density under P̂'),
    el('div', { class: 'card report-figure strains-card', dataset: { figure: 'strains' } },
      el('h3', {}, 'Critical strains for every (P̂, μ)'), el('div', { id: 'report-strains' })));
}

// ---- figures -------------------------------------------------------------------------------

const yDelta = (text = 'δφ') => ({ title: { text }, zeroline: true, zerolinecolor: '#444', exponentformat: 'e' });
const xGamma = { title: { text: 'γ0,eff' }, type: 'log', exponentformat: 'power' };

function bars(err) {
  return err.some((e) => e !== null) ? { type: 'data', array: err.map((e) => (e === null ? NaN : e)), visible: true, thickness: 1.2, width: 4 } : { visible: false };
}

function hoverText(c, label) {
  return c.points.map((p) => `${label}<br>γ0,eff ${num(p.gamma)}<br>δφ ${num(p.delta_phi, 5)}${isNum(p.delta_phi_se) ? ` ± ${num(p.delta_phi_se, 3)}` : ''}` +
    `<br>${p.seeds ?? 0} seed${p.seeds === 1 ? '' : 's'} · jobs ${(p.job_ids || []).join(', ')}`);
}

function emptyNote(text) {
  return {
    annotations: [{ text, showarrow: false, xref: 'paper', yref: 'paper', x: 0.5, y: 0.5, font: { color: '#667080' } }],
  };
}

// Axes over the campaign's grid (they hold still while results arrive); no y ticks when empty.
function logAxis(base, values) {
  const range = logRange(values);
  return range ? { ...base, range, autorange: false } : base;
}
const emptyY = (yaxis, traces) => (traces.length ? yaxis : { ...yaxis, showticklabels: false, zeroline: false, range: [-1, 1] });

function deltaPhiPlot(div, curves, { by, colour, symbol, gammas }) {
  const traces = curves.filter((c) => c.x.length).map((c) => {
    const colourOf = PALETTE[colour(c.value) % PALETTE.length];
    const label = by === 'mu' ? `μ = ${num(c.value)}` : `P̂ = ${num(c.value)}`;
    return {
      type: 'scatter', name: label, x: c.x, y: c.y, error_y: bars(c.err), mode: 'lines+markers',
      marker: { color: colourOf, size: 7, symbol }, line: { color: colourOf, width: 1.5 },
      text: hoverText(c, label), hoverinfo: 'text', meta: { [by]: c.value },
    };
  });
  plot(div, traces, {
    xaxis: logAxis(xGamma, gammas), yaxis: emptyY(yDelta(), traces), showlegend: true,
    legend: { title: { text: by === 'mu' ? 'μ' : 'P̂' } },
    ...(traces.length ? {} : emptyNote('no results here yet')),
  });
  div.dataset.traces = String(traces.length);
  div.dataset.points = String(traces.reduce((a, t) => a + t.x.length, 0));
  return traces;
}

function drawFigures(report) {
  const panels = fig2Panels(report);
  layout(panels);
  const points = reportPoints(report);
  const muColour = colourIndex(points.map((p) => p.mu));
  const pColour = colourIndex([...points.map((p) => p.pressure), ...(report.delta_phi_max || []).map((r) => r.pressure)]);
  const gammas = gridValues(report, 'gamma');
  const seedsOf = (cs) => {
    const all = cs.flatMap((c) => c.seeds).filter((s) => s !== null);
    if (!all.length) return 'no results yet';
    const k = Math.min(...all) === Math.max(...all) ? `${all[0]}` : `${Math.min(...all)}–${Math.max(...all)}`;
    return `means over ${k} seed${k === '1' ? '' : 's'}`;
  };
  const errNote = 'error bars: the standard error between seeds (none with fewer than two seeds)';

  for (const p of panels) {
    const div = $(`rf-fig2${p.label}`);
    deltaPhiPlot(div, p.curves, { by: 'mu', colour: muColour, symbol: 'circle', gammas });
    const dropped = p.curves.reduce((a, c) => a + c.dropped, 0);
    $(`rc-fig2${p.label}`).textContent = `Fig. 2(${p.label}). δφ against γ0,eff for various μ at P̂ = ${num(p.pressure)}: ${seedsOf(p.curves)}; ${errNote}.` +
      (dropped ? ` ${dropped} point${dropped === 1 ? '' : 's'} without a δφ (or at γ0,eff = 0) not shown.` : '');
  }

  // Fig. 3
  const f3 = fig3Curves(report);
  const t3 = f3.filter((c) => c.x.length).map((c) => {
    const colourOf = PALETTE[pColour(c.value) % PALETTE.length];
    return {
      type: 'scatter', name: `P̂ = ${num(c.value)}`, x: c.x, y: c.y, error_y: bars(c.err), mode: 'lines+markers',
      marker: { color: colourOf, size: 8, symbol: c.complete.map((k) => (k ? 'diamond' : 'diamond-open')) },
      line: { color: colourOf, width: 1.5 },
      text: c.x.map((m, i) => `P̂ = ${num(c.value)} · μ = ${num(m)}<br>δφ_max ${num(c.y[i], 5)}${c.err[i] !== null ? ` ± ${num(c.err[i], 3)}` : ''} at γ0,eff ${num(c.gamma[i])}` +
        `<br>${c.seeds[i] ?? 0} seeds${c.complete[i] ? '' : ' · the γ grid is not complete yet'}<br>jobs ${c.jobIds[i].join(', ')}`),
      hoverinfo: 'text', meta: { pressure: c.value },
    };
  });
  plot($('rf-fig3'), t3, {
    xaxis: logAxis({ title: { text: 'μ' }, type: 'log', exponentformat: 'power' }, gridValues(report, 'mu')), yaxis: emptyY(yDelta('δφ_max'), t3), showlegend: true,
    legend: { title: { text: 'P̂' } }, ...(t3.length ? {} : emptyNote('no maxima yet')),
  });
  $('rf-fig3').dataset.traces = String(t3.length);
  const off = f3.flatMap((c) => c.offAxis.map((r) => `P̂ = ${num(r.pressure)}: δφ_max = ${num(r.delta_phi, 4)}${isNum(r.delta_phi_se) ? ` ± ${num(r.delta_phi_se, 2)}` : ''}`));
  $('rc-fig3').textContent = `Fig. 3. δφ_max, the largest δφ over γ0,eff at fixed P̂ and μ, against μ; ${errNote}; open markers: the γ grid of that (P̂, μ) is not complete yet.` +
    (off.length ? ` At μ = 0 (not on the log axis): ${off.join('; ')}.` : '');

  // Fig. 4
  const f4 = fig4Curves(report);
  $('report-figures').querySelector('[data-figure="fig4"] h3').textContent = `Fig. 4 — δφ against γ0,eff for various P̂ at μ = ${num(f4.mu)}`;
  deltaPhiPlot($('rf-fig4'), f4.curves, { by: 'pressure', colour: pColour, symbol: 'square', gammas });
  $('rc-fig4').textContent = `Fig. 4. δφ against γ0,eff for various P̂ at μ = ${num(f4.mu)}: ${seedsOf(f4.curves)}; ${errNote}.`;

  // γ_c and γ_S against P̂
  const cs = criticalStrainSeries(report, f4.mu);
  const tc = [];
  const series = (s, name, symbol, colourOf) => ({
    type: 'scatter', name, x: s.x, y: s.y, mode: 'lines+markers', marker: { size: 9, symbol, color: colourOf }, line: { color: colourOf, width: 1.5 },
    error_y: { type: 'data', symmetric: false, array: s.plus, arrayminus: s.minus, visible: s.plus.some((v) => v > 0) || s.minus.some((v) => v > 0), thickness: 1.2, width: 4 },
    hovertemplate: `${name} %{y:.3g} at P̂ %{x:.3g}<extra></extra>`,
  });
  if (cs.gammaC.x.length) tc.push(series(cs.gammaC, 'γ_c (dilatancy sets in)', 'circle', '#2166ac'));
  if (cs.gammaS.x.length) tc.push(series(cs.gammaS, 'γ_S (G′ softens)', 'square-open', '#b2182b'));
  if (cs.gammaY.x.length) tc.push(series(cs.gammaY, 'γ_Y (disks stop coming back)', 'diamond', '#1b7837'));
  const pressures = gridValues(report, 'pressure').filter((v) => v > 0);
  if (tc.length && pressures.length) {
    tc.push({
      type: 'scatter', mode: 'lines', name: 'the paper: dilatancy from 1e-4 (claim 9)',
      x: [Math.min(...pressures), Math.max(...pressures)], y: [cs.paperOnset, cs.paperOnset],
      line: { color: '#2166ac', dash: 'dash', width: 1 }, hoverinfo: 'skip',
    });
  }
  plot($('rf-critical'), tc, {
    xaxis: logAxis({ title: { text: 'P̂' }, type: 'log', exponentformat: 'power' }, gridValues(report, 'pressure')),
    yaxis: tc.length ? { title: { text: 'γ0,eff' }, type: 'log', exponentformat: 'power' } : logAxis({ title: { text: 'γ0,eff' }, type: 'log', exponentformat: 'power' }, gammas),
    showlegend: true, legend: { orientation: 'h', y: -0.25 },
    ...(tc.length ? {} : emptyNote(`γ_c and γ_S not defined at μ = ${num(cs.mu)} yet`)),
  });
  $('rf-critical').dataset.traces = String(tc.length);
  const slopes = cs.slopes
    ? ` Slopes d log γ / d log P̂: γ_S ${num(cs.slopes.gamma_s, 3)}, γ_c ${num(cs.slopes.gamma_c, 3)} (claim 7).` : '';
  const onsets = cs.onsets.filter((o) => isNum(o.decades_from_paper));
  const late = onsets.length
    ? ` γ_c against the paper's 1e-4 (claim 9): ${onsets.map((o) => `${num(o.decades_from_paper, 2)} decades at P̂ = ${num(o.pressure)}`).join(', ')}.` : '';
  const notes = cs.notes.length ? ` Not defined: ${cs.notes.map((n) => `${n.which} at P̂ = ${num(n.pressure)} (${n.note})`).join('; ')}.` : '';
  $('rc-critical').textContent = `γ_c: the smallest γ0,eff beyond which δφ stays negative beyond its error; γ_S: where G′ falls below half its plateau (the companion paper's softening point); γ_Y: where the stroboscopic displacement first exceeds 10× its floor (the yielding point, claim 10), at μ = ${num(cs.mu)}. ` +
    `Bars: the grid points that bracket each.${slopes}${late}${notes}`;

  drawPhiIni(report, muColour);

  // Every (P̂, μ)'s strains, as a table.
  const rows = (report.critical_strains || []).slice().sort((a, b) => a.pressure - b.pressure || a.mu - b.mu);
  const strain = (v, b, note) => (isNum(v)
    ? [num(v, 3), Array.isArray(b) ? el('span', { class: 'hint' }, ` in [${num(b[0])}, ${num(b[1])}]`) : null]
    : el('span', { class: 'hint' }, note || '—'));
  $('report-strains').replaceChildren(rows.length ? el('table', { class: 'table compact' },
    el('thead', {}, el('tr', {}, ['P̂', 'μ', 'γ_c', 'γ_S', 'γ_Y', 'G′ plateau'].map((h) => el('th', {}, h)))),
    el('tbody', {}, rows.map((r) => el('tr', {},
      el('td', {}, num(r.pressure)), el('td', {}, num(r.mu)),
      el('td', { class: 'wrap-cell' }, strain(r.gamma_c, r.gamma_c_bracket, r.gamma_c_note)),
      el('td', { class: 'wrap-cell' }, strain(r.gamma_s, r.gamma_s_bracket, r.gamma_s_note)),
      el('td', { class: 'wrap-cell' }, strain(r.gamma_y, r.gamma_y_bracket, r.gamma_y_note)),
      el('td', {}, num(r.storage_modulus_plateau, 3))))))
    : el('p', { class: 'hint' }, 'none yet'));

  scheduleSvgs();
}

// δφ_max and φ0 against φ_ini (report.phi_ini_dependence): a curve per (P̂, μ), coloured by μ,
// dashed by P̂, once stored campaigns alike but for φ_ini span two values or more.
function drawPhiIni(report, muColour) {
  const { phiInis, campaigns, curves } = phiIniCurves(report);
  const dashes = ['solid', 'dash', 'dot', 'dashdot', 'longdash'];
  const pressures = [...new Set(curves.map((c) => c.pressure))].sort((a, b) => a - b);
  const enough = phiInis.length >= 2;
  const traces = (y, err, what) => (enough ? curves : []).filter((c) => c.x.length).map((c) => {
    const colourOf = PALETTE[muColour(c.mu) % PALETTE.length];
    const label = `P̂ = ${num(c.pressure)}, μ = ${num(c.mu)}`;
    return {
      type: 'scatter', mode: 'lines+markers', name: label, x: c.x, y: c[y], error_y: bars(c[err]),
      marker: { color: colourOf, size: 7, symbol: pressures.indexOf(c.pressure) % 2 ? 'square' : 'circle' },
      line: { color: colourOf, width: 1.5, dash: dashes[pressures.indexOf(c.pressure) % dashes.length] },
      text: c.x.map((v, i) => `${label}<br>φ_ini ${num(v)} (campaign ${c.campaignIds[i]})<br>${what} ${num(c[y][i], 5)}` +
        `${c[err][i] !== null ? ` ± ${num(c[err][i], 3)}` : ''}${y === 'dmax' && c.gamma[i] !== null ? ` at γ0,eff ${num(c.gamma[i])}` : ''}`),
      hoverinfo: 'text', meta: { pressure: c.pressure, mu: c.mu },
    };
  });
  const note = enough ? null : emptyNote(campaigns.length <= 1
    ? 'one φ_ini: a campaign alike but for φ_ini draws the curves' : 'one φ_ini among the campaigns alike');
  const xaxis = { title: { text: 'φ_ini' } };
  const td = traces('dmax', 'dmaxErr', 'δφ_max');
  plot($('rf-phiini'), td, { xaxis, yaxis: emptyY(yDelta('δφ_max'), td), showlegend: true, ...(note || {}) });
  $('rf-phiini').dataset.traces = String(td.length);
  const t0 = traces('phi0', 'phi0Err', 'φ0');
  plot($('rf-phiini0'), t0, { xaxis, yaxis: t0.length ? { title: { text: 'φ0' } } : emptyY({ title: { text: 'φ0' } }, t0), showlegend: true, ...(note || {}) });
  $('rf-phiini0').dataset.traces = String(t0.length);
  const which = campaigns.map((c) => `φ_ini ${num(c.phi_ini)}: campaign ${c.id}`).join('; ');
  const caption = `The stored campaigns alike but for φ_ini (the same fidelity otherwise, seeds and grid): ${which || 'none'}.`;
  $('rc-phiini').textContent = `δφ_max, the largest δφ over γ0,eff, against φ_ini for each (P̂, μ); colour: μ, dash: P̂; error bars: the standard error between seeds. ${caption}`;
  $('rc-phiini0').textContent = `φ0, the area fraction relaxed under P̂ before the shear (mean over seeds), against φ_ini; error bars: the standard error between seeds. ${caption}`;
}

// The static SVG of each plot: what prints (scales to the page) and what the HTML download holds.
function scheduleSvgs() {
  clearTimeout(view.svgTimer);
  let resolve;
  view.svgPromise = new Promise((r) => {
    resolve = r;
  });
  view.svgTimer = setTimeout(() => makeSvgs().then(resolve, resolve), 300);
}

async function makeSvgs() {
  const P = plotly();
  const boxes = [...document.querySelectorAll('#report-figures .figure-svg')];
  if (!P) return;
  const renders = view.renders;
  for (const box of boxes) {
    const div = $(box.id.replace(/^rs-/, 'rf-'));
    if (!div || !div.data) continue;
    try {
      const layout = { ...div.layout, width: SVG_SIZE.width, height: SVG_SIZE.height, font: { ...(div.layout.font || {}), size: SVG_FONT } };
      const url = await P.toImage({ data: div.data, layout, config: { displayModeBar: false } }, { format: 'svg', ...SVG_SIZE });
      if (renders !== view.renders) return; // a newer render will make its own
      box.innerHTML = scalableSvg(url);
    } catch (e) {
      box.textContent = `no SVG: ${e.message}`;
    }
  }
  $('view-campaign').dataset.svgs = String(renders);
}

// ---- Fig. 1 --------------------------------------------------------------------------------

async function drawFig1(report) {
  const id = report.snapshot_job_id;
  const canvas = $('report-snapshot');
  const caption = $('rc-fig1');
  if (id === null || id === undefined) {
    canvas.hidden = true;
    view.snapshotFor = null;
    caption.textContent = 'Fig. 1. A snapshot of the system: it comes with the campaign\'s first done job.';
    return;
  }
  if (view.snapshotFor === id && canvas.dataset.rendered === 'true') {
    // Redrawn at the current width (the layout may have changed).
    return;
  }
  view.snapshotFor = id;
  try {
    const [snap, job] = await Promise.all([api.snapshot(id), api.job(id)]);
    if (view.snapshotFor !== id) return;
    canvas.hidden = false;
    const s = drawSnapshot(canvas, snap, { maxHeight: 460 });
    view.snapshotJob = job;
    canvas.dataset.jobId = String(id);
    caption.replaceChildren(
      `Fig. 1. A snapshot of the simulated system at the end of `, el('a', { href: `#/jobs/${id}` }, `job #${id}`),
      ` (P̂ = ${num(job.pressure)}, γ0,eff = ${num(job.gamma)}, μ = ${num(job.mu)}, seed ${job.seed}): ${s.disks} disks between the walls' ${s.wallDisks} (dark); ` +
      `the lines are the contact network, each line's thickness proportional to the normal force (${s.contacts} contacts, Z = ${num(s.z, 3)}). ` +
      'The walls oscillate as x = ±A sin(Ωt) under the pressure P.');
  } catch (e) {
    view.snapshotFor = null;
    canvas.hidden = true;
    caption.textContent = `Fig. 1. no snapshot: ${e.message}`;
  }
}

// ---- claims, fidelity, cost -----------------------------------------------------------------

function jobLinks(ids) {
  const list = ids || [];
  return el('span', { class: 'job-links' }, list.flatMap((id, i) => [i ? ' ' : null, el('a', { href: `#/jobs/${id}` }, `#${id}`)]));
}

function verdictBadge(v) {
  const known = VERDICTS.includes(v) ? v : 'not enough data';
  return el('span', { class: `verdict ${verdictClass(known)}` }, known);
}

function checksList(checks) {
  return el('ul', { class: 'checks' }, checks.map((c) => el('li', {}, verdictBadge(c.verdict), ' ', c.text ?? '')));
}

function evidenceTable(evidence) {
  if (!evidence.length) return el('p', { class: 'hint' }, 'no evidence points');
  return el('table', { class: 'table compact evidence' },
    el('thead', {}, el('tr', {}, ['P̂', 'μ', 'γ0,eff', 'δφ', '± SE (seeds)', 'seeds', 'G′', '± SE', 'role', 'jobs'].map((h) => el('th', {}, h)))),
    el('tbody', {}, evidence.map((e) => el('tr', {},
      el('td', {}, num(e.pressure)), el('td', {}, num(e.mu)), el('td', {}, num(e.gamma)),
      el('td', { class: e.delta_phi > 0 ? 'pos' : e.delta_phi < 0 ? 'neg' : '' }, num(e.delta_phi, 4)),
      el('td', {}, num(e.delta_phi_se, 2)), el('td', {}, String(e.seeds ?? '—')),
      el('td', {}, num(e.storage_modulus, 4)), el('td', {}, num(e.storage_modulus_se, 2)),
      el('td', { class: 'wrap-cell' }, e.role ?? ''), el('td', { class: 'wrap-cell' }, jobLinks(e.job_ids))))));
}

function drawClaims(report) {
  const rows = claimRows(report);
  const body = $('claims-table').tBodies[0];
  const counts = verdictCounts(report);
  // A live refresh keeps the evidence that was opened open.
  const opened = new Set([...body.querySelectorAll('tr.claim-detail')].filter((tr) => tr.querySelector('details')?.open).map((tr) => tr.dataset.claimId));
  $('report-method').textContent = `${report.method ?? ''}${report.method ? ' ' : ''}Significance: ${report.z ?? '—'} standard errors between seeds; a point needs at least ${report.min_seeds ?? '—'} seeds to decide. ` +
    `${counts.holds} hold, ${counts.fails} fail, ${counts['not enough data']} without enough data.`;
  body.replaceChildren(...rows.flatMap((c) => {
    const detail = el('details', { class: 'claim-details', open: opened.has(String(c.id)) },
      el('summary', {}, `checks (${c.checks.length}) and evidence (${c.evidence.length} point${c.evidence.length === 1 ? '' : 's'})`),
      c.parts.length ? el('table', { class: 'table compact parts' },
        el('thead', {}, el('tr', {}, ['part', 'statement', 'verdict', 'reason'].map((h) => el('th', {}, h)))),
        el('tbody', {}, c.parts.map((p) => el('tr', { dataset: { part: p.part } },
          el('td', {}, p.part), el('td', { class: 'wrap-cell' }, p.statement ?? ''), el('td', {}, verdictBadge(p.verdict)),
          el('td', { class: 'wrap-cell' }, p.reason ?? ''))))) : null,
      c.slopes ? el('p', {}, `slopes d log γ / d log P̂: γ_S ${num(c.slopes.gamma_s, 3)}, γ_c ${num(c.slopes.gamma_c, 3)} over P̂ = ${(c.slopes.pressures || []).map((x) => num(x)).join(', ')}`) : null,
      checksList(c.checks),
      evidenceTable(c.evidence));
    return [
      el('tr', { class: `claim-row row-${c.verdictClass}`, dataset: { claimId: c.id, verdict: c.verdict } },
        el('td', { class: 'claim-id' }, String(c.id)),
        el('td', { class: 'wrap-cell claim-statement' }, c.statement),
        el('td', { class: 'claim-verdict' }, verdictBadge(c.verdict)),
        el('td', { class: 'wrap-cell claim-test' }, c.test),
        el('td', { class: 'wrap-cell claim-reason' }, c.reason)),
      el('tr', { class: 'claim-detail', dataset: { claimId: c.id } }, el('td', {}), el('td', { colspan: 4 }, detail)),
    ];
  }));
}

function drawFidelity(report) {
  const e = report.engine || {};
  $('report-fidelity').replaceChildren(kvTable([
    ...fidelityRows(report),
    ['engine', `${e.version ?? '?'} (${e.git_commit ?? '?'}, ${e.build_type ?? '?'})`],
  ]));
  const c = costSummary(report);
  const k = report.campaign || {};
  $('report-cost').replaceChildren(kvTable([
    ['results', c.results === null ? '—' : String(c.results)],
    ['CPU time (one core)', `${formatHours(c.cpuHours)}${isNum(c.cpuSeconds) ? ` (${num(c.cpuSeconds, 4)} s)` : ''}`],
    ['wall time of the jobs', formatHours(c.wallHours)],
    ['jobs', `${k.total ?? '—'}${k.reused ? `, ${k.reused} reused from stored results` : ''}`],
  ]));
}

// ---- the head ------------------------------------------------------------------------------

function drawHead(report) {
  const k = report.campaign || {};
  const d = k.definition || {};
  $('report-title').replaceChildren(`Campaign #${k.id ?? view.id} ${k.name ?? ''} `, badge(k.state ?? 'queued'));
  document.title = `campaign #${k.id ?? view.id} ${k.name ?? ''} — dilatancy`;
  const parts = Array.isArray(d.parts) ? d.parts : [];
  const bar = progressBar(k.progress, k.counts, k.total);
  $('report-status').replaceChildren(
    el('div', { class: 'no-print' }, bar),
    el('p', { class: 'sweep-foot', id: 'report-counts' }),
    el('p', { class: 'hint' },
      `${k.total ?? 0} jobs: ${parts.length} part${parts.length === 1 ? '' : 's'} (${parts.map((p) => `Fig. ${p.figure ?? '?'}: ${(p.pressure || []).length} P̂ × ${(p.mu || []).length} μ × ${(p.gamma || []).length} γ0,eff`).join('; ')}) × ${Array.isArray(d.seeds) ? d.seeds.length : d.seeds ?? '?'} seeds, preset ${d.preset ?? '—'} · created ${formatTime(k.created_at)} · `,
      el('a', { href: `#/sweeps/${k.id ?? view.id}`, class: 'no-print' }, 'its jobs'),
      ' · ', el('a', { href: `/api/campaigns/${k.id ?? view.id}/report${view.phi0 === 'unsheared' ? '?phi0=unsheared' : ''}`, class: 'no-print' }, 'report JSON')),
    phi0Line(report));
  drawCounts(k);
}

// Which φ0 the δφ are measured from: the relaxed packing's (the engine's), or the same packing
// run unsheared (the γ0,eff = 0 controls of the same P̂, μ, seed); the choice is offered when the
// campaign has controls.
function phi0Line(report) {
  const r = report.phi0_reading || {};
  const controls = Array.isArray(r.controls) ? r.controls.length : 0;
  const id = report.campaign?.id ?? view.id;
  const unsheared = r.phi0 === 'unsheared';
  const what = unsheared
    ? `δφ from φ0 of the unsheared run (each result less its γ0,eff = 0 control; ${r.results_without_control ?? 0} results without one left out)`
    : 'δφ from φ0 at the end of the relaxation under P̂';
  return el('p', { class: 'hint', id: 'report-phi0' }, `${what}. `,
    controls > 0
      ? el('a', { href: `#/campaigns/${id}${unsheared ? '' : '?phi0=unsheared'}`, class: 'no-print' },
        unsheared ? 'measure from the relaxed φ0' : `measure from the unsheared run's φ (${controls} control points)`)
      : '');
}

function drawCounts(k) {
  const c = k.counts || {};
  const done = k.state === 'done' || k.state === 'failed' || k.state === 'cancelled';
  const bar = $('report-status').querySelector('.progress');
  if (bar) updateProgressBar(bar, k.progress, k.counts, k.total);
  const foot = $('report-counts');
  if (!foot) return;
  foot.replaceChildren(
    ...['queued', 'running', 'done', 'failed', 'cancelled'].filter((s) => c[s]).map((s) => el('span', { class: `count count-${s}` }, `${c[s]} ${s}`)),
    el('span', { class: 'eta' }, done ? '' : isNum(k.eta_s) ? `ETA ${formatDuration(k.eta_s)}` : 'ETA —'),
    el('span', { class: 'pct' }, `${(100 * (k.progress || 0)).toFixed(1)} %`));
}

// ---- loading ---------------------------------------------------------------------------------

function render() {
  const report = view.report;
  view.renders++;
  drawHead(report);
  drawFigures(report);
  drawFig1(report);
  drawClaims(report);
  drawFidelity(report);
  $('report-download-json').disabled = false;
  $('report-download-html').disabled = false;
  const v = $('view-campaign');
  v.dataset.loaded = String(view.renders);
  v.dataset.campaignId = String(view.id);
  v.dataset.state = report.campaign?.state ?? '';
}

async function load() {
  const id = view.id;
  if (id === null) return;
  const seq = ++view.seq;
  try {
    const { text, data } = await api.campaignReport(id, view.phi0);
    if (seq !== view.seq || id !== view.id) return;
    $('report-error').textContent = '';
    view.doneCount = data?.campaign?.counts?.done ?? null;
    if (text === view.text) return; // the same stored results: the same bytes, nothing to redraw
    view.text = text;
    view.report = data || {};
    render();
  } catch (e) {
    if (seq !== view.seq) return;
    $('report-error').textContent = e.status === 404
      ? `no campaign #${id}: ${e.message}`
      : `cannot load the report: ${e.message}`;
  }
}

const reload = throttle(load, 4000);

export function showCampaign(id, params) {
  const phi0 = params?.get?.('phi0') === 'unsheared' ? 'unsheared' : 'relaxed';
  if (view.id !== id || view.phi0 !== phi0) {
    view.phi0 = phi0;
    view.id = id;
    view.text = null;
    view.report = null;
    view.snapshotFor = null;
    view.figureKeys = '';
    $('report-title').textContent = `Campaign #${id}`;
    for (const b of ['report-status', 'report-figures', 'report-fidelity', 'report-cost', 'report-method']) $(b).replaceChildren();
    $('claims-table').tBodies[0].replaceChildren();
    $('report-download-json').disabled = true;
    $('report-download-html').disabled = true;
    const v = $('view-campaign');
    delete v.dataset.loaded;
    delete v.dataset.svgs;
  }
  load();
}

export function hideCampaign() {
  view.id = null;
}

function visible() {
  return view.id !== null && !$('view-campaign').hidden;
}

// ---- downloads -----------------------------------------------------------------------------

async function stylesheet() {
  if (view.css === null) {
    const r = await fetch('style.css', { cache: 'no-store' });
    view.css = r.ok ? await r.text() : '';
  }
  return view.css;
}

// The report as one self-contained HTML document: the page's CSS inline, every figure as inline
// SVG, Fig. 1 as a PNG data URL, the claims table, and the report's JSON verbatim in
// <script type="application/json" id="report-data"> (the only script; nothing runs).
export async function reportHtml() {
  await view.svgPromise;
  const css = await stylesheet();
  const live = $('view-campaign');
  const clone = live.cloneNode(true);
  clone.removeAttribute('hidden');
  for (const n of clone.querySelectorAll('.no-print, .no-export, .screen-only, button')) n.remove();
  const canvas = $('report-snapshot');
  const copy = clone.querySelector('#report-snapshot');
  if (copy) {
    if (!canvas.hidden && canvas.dataset.rendered === 'true') {
      copy.replaceWith(el('img', { id: 'report-snapshot', class: 'snapshot-image', alt: 'Fig. 1: the final snapshot with its contact network', src: canvas.toDataURL('image/png') }));
    } else copy.remove();
  }
  for (const d of clone.querySelectorAll('details.claim-details')) d.removeAttribute('open');
  // Links into the page go back to this server.
  for (const a of clone.querySelectorAll('a[href]')) {
    const h = a.getAttribute('href');
    if (h.startsWith('#') || h.startsWith('/')) a.setAttribute('href', new URL(h, location.href).href);
  }
  for (const n of [clone, ...clone.querySelectorAll('[id]')]) if (n.id && n.id !== 'report-snapshot') n.removeAttribute('id');
  const k = view.report?.campaign || {};
  const title = `Campaign #${k.id ?? view.id} ${k.name ?? ''} — a reproduction of Ishima & Hayakawa (2021)`;
  const json = scriptSafeJson(view.text);
  const source = new URL(`#/campaigns/${view.id}`, location.href).href;
  return '<!doctype html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n' +
    '<meta name="viewport" content="width=device-width, initial-scale=1">\n' +
    `<title>${escapeHtml(title)}</title>\n<style>\n${css}\n</style>\n</head>\n<body class="exported">\n<main>\n` +
    `${clone.outerHTML}\n<p class="hint export-source">Exported from <a href="${escapeHtml(source)}">${escapeHtml(source)}</a>; ` +
    'the report\'s JSON, as the server sent it, is in this file\'s &lt;script id="report-data"&gt;.</p>\n</main>\n' +
    `<script type="application/json" id="report-data"${json.escaped ? ' data-escaped="true"' : ''}>${json.text}</script>\n</body>\n</html>\n`;
}

export function initReportView() {
  $('report-print').addEventListener('click', () => window.print());
  $('report-download-json').addEventListener('click', () => {
    if (view.text !== null) download(`campaign-${view.id}-report.json`, view.text);
  });
  $('report-download-html').addEventListener('click', async (e) => {
    const b = e.currentTarget;
    b.disabled = true;
    try {
      download(`campaign-${view.id}-report.html`, await reportHtml(), 'text/html');
    } catch (err) {
      $('report-error').textContent = `cannot build the HTML: ${err.message}`;
    } finally {
      b.disabled = false;
    }
  });
  events.on('sweep', (s) => {
    if (!visible() || s.id !== view.id || !view.report) return;
    const k = { ...(view.report.campaign || {}), ...s };
    drawCounts(k);
    // New results (or a new state): the report, at most every 4 s.
    if ((s.counts?.done ?? null) !== view.doneCount || s.state !== view.report.campaign?.state) reload();
  });
  events.on('open', () => {
    if (visible()) reload();
  });
}
