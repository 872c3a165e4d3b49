// The paper's figures from GET /api/results/aggregate (grouped over seeds on the server), the
// phase diagram, a paginated results table, and downloads of the shown results.
import { api } from './api.js';
import { events } from './events.js';
import { initStudyPlot, showStudyPlot } from './study_plot.js';
import { el, num, plot, download, throttle } from './dom.js';
import {
  distinct, fig2Series, fig3Series, fig4Series, phasePoints, same, formatNumber,
} from './sweepmath.js';
import { boundarySeries, hasGoal, countsTotal, outcomeText } from './refinement_math.js';

const PAGE = 50;
// refinement: GET /api/sweeps/{id}/refinement of the chosen sweep when it has a goal (its
// curves give the phase diagram's boundary); goalSweeps: the ids of the sweeps with one.
const view = {
  fields: [],  // GET /api/result-fields: what the field figure can show
  groups: [], filters: {}, offset: 0, loaded: false, doneCounts: new Map(), seq: 0,
  refinement: null, goalSweeps: new Set(),
};
const $ = (id) => document.getElementById(id);

// Diverging, centred at 0: dilatancy (δφ < 0) blue, no change white, compaction (δφ > 0) red.
const DIVERGING = [[0, '#2166ac'], [0.25, '#92c5de'], [0.5, '#f7f7f7'], [0.75, '#f4a582'], [1, '#b2182b']];
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22'];

function filtersFromControls() {
  const f = {};
  const sweep = $('fig-sweep').value;
  if (sweep) f.sweep = sweep;
  for (const [id, key] of [['fig-gamma-min', 'gamma_min'], ['fig-gamma-max', 'gamma_max']]) {
    const t = $(id).value.trim();
    if (t === '') continue;
    if (!Number.isFinite(Number(t))) throw new Error(`${key}: not a number: "${t}"`);
    f[key] = t;
  }
  return f;
}

function writeHash() {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(view.filters)) q.set(k, v);
  if ($('fig-pressure').value) q.set('pressure', $('fig-pressure').value);
  if ($('fig-mu').value) q.set('mu', $('fig-mu').value);
  const h = `#/figures${q.toString() ? `?${q}` : ''}`;
  if (location.hash !== h) history.replaceState(null, '', h);
}

function fillSelect(select, values, wanted, label) {
  const keep = wanted !== undefined && wanted !== null && wanted !== '' ? Number(wanted) : null;
  select.replaceChildren(...values.map((v) => el('option', { value: String(v) }, label(v))));
  if (!values.length) return null;
  const pick = values.find((v) => keep !== null && same(v, keep)) ?? null;
  select.value = String(pick ?? values[values.length - 1]);
  return Number(select.value);
}

function errorBars(err) {
  const any = err.some((e) => e !== null && e !== undefined);
  return any ? { type: 'data', array: err.map((e) => (e === null || e === undefined ? NaN : e)), visible: true, thickness: 1.2, width: 4 } : { visible: false };
}

function hover(groups, extra) {
  return groups.map((g) => `P̂ ${formatNumber(g.pressure)} · γ ${formatNumber(g.gamma)} · μ ${formatNumber(g.mu)}<br>δφ ${formatNumber(g.delta_phi, 5)} ± ${formatNumber(g.delta_phi_err, 3)}<br>${g.n} seed${g.n === 1 ? '' : 's'}${extra ? extra(g) : ''}`);
}

const axisTitle = (text) => ({ title: { text } });

const uniqueSorted = (values) => [...new Set(values.map((x) => Number(x.toPrecision(9))))].sort((a, b) => a - b);

// The smallest distance in pixels between neighbouring values on an axis of `px` pixels.
function pixelGap(sorted, px, log) {
  if (sorted.length < 2) return Infinity;
  const t = sorted.map((v) => (log ? Math.log10(v) : v));
  const span = t[t.length - 1] - t[0];
  if (!(span > 0)) return Infinity;
  let gap = Infinity;
  for (let i = 1; i < t.length; ++i) gap = Math.min(gap, t[i] - t[i - 1]);
  return (px * gap) / (span * 1.1);
}

// Ticks at the grid's own values, when they are few and far enough apart to be read.
function gridTicks(sorted, px, log) {
  if (!sorted.length || sorted.length > 10 || pixelGap(sorted, px, log) < 34) return {};
  return { tickmode: 'array', tickvals: sorted, ticktext: sorted.map((x) => formatNumber(x)) };
}

function logFriendly(s, key) {
  // Log axes cannot show values ≤ 0: leave them out (and say so).
  const keep = s.x.map((x) => x > 0);
  let dropped = 0;
  const pick = (arr) => arr.filter((_, i) => keep[i]);
  for (const k of keep) if (!k) dropped++;
  return { ...s, x: pick(s.x), y: pick(s.y), err: pick(s.err), groups: pick(s.groups), dropped, key };
}

function drawFigures() {
  const groups = view.groups;
  const single = $('fig-single-err').checked;
  const P = Number($('fig-pressure').value);
  const MU = Number($('fig-mu').value);
  const notes = [];
  $('fig2-p').textContent = groups.length ? num(P) : '…';
  $('fig4-mu').textContent = groups.length ? num(MU) : '…';
  $('phase-p').textContent = groups.length ? num(P) : '…';

  const yDelta = { ...axisTitle('δφ'), zeroline: true, zerolinecolor: '#444', exponentformat: 'e' };
  const xGamma = { ...axisTitle('γ0,eff'), type: 'log', exponentformat: 'power' };

  // Fig. 2
  const f2 = groups.length ? fig2Series(groups, P, single).map((s) => logFriendly(s)) : [];
  const d2 = f2.reduce((a, s) => a + s.dropped, 0);
  if (d2) notes.push(`${d2} point${d2 > 1 ? 's' : ''} at γ0,eff = 0 not shown on the log axes`);
  plot($('fig2'), f2.map((s, i) => ({
    name: `μ = ${num(s.value)}${s.variant ? ` · ${s.variant}` : ''}`, x: s.x, y: s.y, error_y: errorBars(s.err), mode: 'lines+markers',
    marker: { color: PALETTE[i % PALETTE.length], size: 7 }, line: { color: PALETTE[i % PALETTE.length], width: 1.5 },
    text: hover(s.groups), hoverinfo: 'text', meta: { mu: s.value, pressure: P },
  })), { xaxis: xGamma, yaxis: yDelta, showlegend: true, legend: { title: { text: 'μ' } } });

  // Fig. 3
  const logMu = $('fig-log-mu').checked;
  const f3 = groups.length ? fig3Series(groups, single).map((s) => (logMu ? logFriendly(s) : s)) : [];
  const d3 = f3.reduce((a, s) => a + (s.dropped || 0), 0);
  if (d3) notes.push('μ = 0 not shown on the log μ axes of Fig. 3 and the phase diagram (untick "log μ axis")');
  plot($('fig3'), f3.map((s, i) => ({
    name: `P̂ = ${num(s.value)}${s.variant ? ` · ${s.variant}` : ''}`, x: s.x, y: s.y, error_y: errorBars(s.err), mode: 'lines+markers',
    marker: { color: PALETTE[i % PALETTE.length], size: 7, symbol: 'diamond' }, line: { color: PALETTE[i % PALETTE.length], width: 1.5 },
    text: hover(s.groups, (g) => `<br>max over γ at γ0,eff = ${formatNumber(g.gamma)}`), hoverinfo: 'text', meta: { pressure: s.value },
  })), { xaxis: { ...axisTitle('μ'), type: logMu ? 'log' : 'linear', exponentformat: 'power' }, yaxis: { ...yDelta, title: { text: 'δφ_max' } }, showlegend: true, legend: { title: { text: 'P̂' } } });

  // Fig. 4
  const f4 = groups.length ? fig4Series(groups, MU, single).map((s) => logFriendly(s)) : [];
  plot($('fig4'), f4.map((s, i) => ({
    name: `P̂ = ${num(s.value)}${s.variant ? ` · ${s.variant}` : ''}`, x: s.x, y: s.y, error_y: errorBars(s.err), mode: 'lines+markers',
    marker: { color: PALETTE[i % PALETTE.length], size: 7, symbol: 'square' }, line: { color: PALETTE[i % PALETTE.length], width: 1.5 },
    text: hover(s.groups), hoverinfo: 'text', meta: { pressure: s.value, mu: MU },
  })), { xaxis: xGamma, yaxis: yDelta, showlegend: true, legend: { title: { text: 'P̂' } } });

  drawFieldFigure(groups, P);

  // Phase diagram
  const ph = groups.length ? phasePoints(groups, P) : { gamma: [], mu: [], delta_phi: [], err: [], n: [], zmax: 1e-3 };
  const keep = ph.gamma.map((g, i) => g > 0 && (!logMu || ph.mu[i] > 0));
  const pick = (arr) => arr.filter((_, i) => keep[i]);
  const gx = pick(ph.gamma);
  const my = pick(ph.mu);
  const z = pick(ph.delta_phi);
  const ez = pick(ph.err);
  const flat = z.map((v, i) => ez[i] !== null && ez[i] !== undefined && Math.abs(v) <= ez[i]);
  const phaseGroups = groups.filter((g) => same(g.pressure, P) && g.delta_phi !== null && g.gamma > 0 && (!logMu || g.mu > 0));
  const xs = uniqueSorted(gx);
  const ys = uniqueSorted(my);
  const colour = { colorscale: DIVERGING, zmin: -ph.zmax, zmax: ph.zmax, zmid: 0 };
  const colorbar = { title: { text: 'δφ', side: 'right' }, exponentformat: 'e', thickness: 14 };
  let main;
  if (xs.length >= 2 && ys.length >= 2 && xs.length * ys.length === gx.length) {
    // A full grid (a sweep's product): a heatmap, one cell per (γ, μ).
    const zz = ys.map(() => xs.map(() => null));
    const tt = ys.map(() => xs.map(() => ''));
    const hv = hover(phaseGroups);
    gx.forEach((g, i) => {
      const r = ys.findIndex((v) => same(v, my[i]));
      const c = xs.findIndex((v) => same(v, g));
      zz[r][c] = z[i];
      tt[r][c] = hv[i];
    });
    main = { type: 'heatmap', name: 'δφ', x: xs, y: ys, z: zz, text: tt, hoverinfo: 'text', xgap: 1, ygap: 1, ...colour, colorbar };
  } else {
    // Scattered points: squares as large as the closest neighbours allow.
    const size = Math.max(9, Math.min(40, 0.9 * Math.min(pixelGap(xs, 470, true), pixelGap(ys, 290, logMu))));
    main = {
      name: 'δφ', x: gx, y: my, mode: 'markers', type: 'scatter',
      marker: { symbol: 'square', size, color: z, colorscale: DIVERGING, cmin: -ph.zmax, cmax: ph.zmax, cmid: 0, line: { color: '#999', width: 0.5 }, colorbar },
      text: hover(phaseGroups), hoverinfo: 'text', showlegend: false,
    };
  }
  plot($('fig-phase'), [
    main,
    {
      name: '|δφ| ≤ its error', x: gx.filter((_, i) => flat[i]), y: my.filter((_, i) => flat[i]), mode: 'markers', type: 'scatter',
      marker: { symbol: 'circle-open', size: 9, color: '#333', line: { width: 1 } }, hoverinfo: 'skip',
      showlegend: flat.some(Boolean),
    },
    ...boundaryTraces(P, logMu),
  ], {
    // A sweep's grid: ticks at its values when there are few of them.
    xaxis: { ...xGamma, ...gridTicks(xs, 470, true) },
    yaxis: { ...axisTitle('μ'), type: logMu ? 'log' : 'linear', exponentformat: 'power', ...gridTicks(ys, 290, logMu) },
    legend: { orientation: 'h', y: -0.22 },
  });

  $('figures-status').textContent = groups.length
    ? `${groups.length} (P̂, γ0,eff, μ) groups from ${groups.reduce((a, g) => a + g.n, 0)} results; means over seeds, error bars where seeds repeat (standard error between seeds)${single ? ' and each single run\'s own error' : ''}.${notes.length ? ` ${notes.join('; ')}.` : ''}`
    : 'No stored results match: submit a sweep and wait for its jobs.';
}

// An adaptive sweep's boundary at P̂: γ_c(μ) through its points sorted by μ, the brackets as a
// shaded band (two μ or more) and as horizontal bars; the γ of δφ_max dotted. Open markers: not
// yet resolved to the goal's γ resolution. Says what it drew under the plot.
// Any measured field of the server's table (GET /api/result-fields, issue 31) against γ0,eff for
// each μ at P̂: the groups' means over seeds, as the server aggregates them.
function drawFieldFigure(groups, P) {
  const name = $('fig-field').value;
  const field = view.fields.find((f) => f.name === name);
  $('field-p').textContent = groups.length ? num(P) : '…';
  $('field-meaning').textContent = field ? `${field.meaning}${field.unit ? ` (${field.unit})` : ''}` : '';
  const byMu = new Map();
  for (const g of groups) {
    if (!same(g.pressure, P) || !(g.gamma > 0) || g[name] === null || g[name] === undefined) continue;
    if (!byMu.has(g.mu)) byMu.set(g.mu, []);
    byMu.get(g.mu).push(g);
  }
  const series = [...byMu.entries()].sort((a, b) => a[0] - b[0]);
  plot($('fig-field-plot'), series.map(([mu, gs], i) => {
    gs.sort((a, b) => a.gamma - b.gamma);
    return {
      name: `μ = ${num(mu)}`, x: gs.map((g) => g.gamma), y: gs.map((g) => g[name]), mode: 'lines+markers',
      marker: { color: PALETTE[i % PALETTE.length], size: 7 }, line: { color: PALETTE[i % PALETTE.length], width: 1.5 },
      text: gs.map((g) => `P̂ ${formatNumber(g.pressure)} · γ ${formatNumber(g.gamma)} · μ ${formatNumber(g.mu)}<br>${name} ${formatNumber(g[name], 5)}<br>${g.n} seed${g.n === 1 ? '' : 's'}`),
      hoverinfo: 'text', meta: { mu, pressure: P, field: name },
    };
  }), { xaxis: { ...axisTitle('γ0,eff'), type: 'log', exponentformat: 'power' }, yaxis: { ...axisTitle(name), exponentformat: 'e' }, showlegend: true, legend: { title: { text: 'μ' } } });
}

function boundaryTraces(P, logMu) {
  const note = $('phase-boundary-note');
  const div = $('fig-phase');
  const r = view.refinement;
  if (!r || !view.groups.length) {
    note.hidden = true;
    div.dataset.boundaryPoints = '0';
    return [];
  }
  const b = boundarySeries(r.curves, P, { logMu });
  const bars = (s, color) => ({
    type: 'data', symmetric: false, array: s.plus, arrayminus: s.minus, visible: s.plus.some((v) => v > 0) || s.minus.some((v) => v > 0),
    thickness: 1.5, width: 5, color,
  });
  const out = [];
  if (b.band) {
    out.push({
      name: 'γ_c bracket', x: b.band.x, y: b.band.y, type: 'scatter', mode: 'lines', fill: 'toself',
      fillcolor: 'rgba(20,20,20,0.14)', line: { color: 'rgba(20,20,20,0.35)', width: 0.5 }, hoverinfo: 'skip', meta: { boundary: 'band' },
    });
  }
  if (b.gammaC.x.length) {
    out.push({
      name: 'γ_c(μ): dilatancy sets in', x: b.gammaC.x, y: b.gammaC.y, type: 'scatter', mode: 'lines+markers',
      line: { color: '#111', width: 2 }, error_x: bars(b.gammaC, '#111'),
      marker: { color: '#111', size: 8, symbol: b.gammaC.resolved.map((ok) => (ok ? 'circle' : 'circle-open')), line: { width: 1.5, color: '#111' } },
      text: b.gammaC.text, hoverinfo: 'text', meta: { boundary: 'gamma_c', pressure: P, lo: b.gammaC.lo, hi: b.gammaC.hi },
    });
  }
  if (b.peak.x.length) {
    out.push({
      name: 'γ of δφ_max', x: b.peak.x, y: b.peak.y, type: 'scatter', mode: 'lines+markers',
      line: { color: '#7a3b00', width: 1.5, dash: 'dot' }, error_x: bars(b.peak, '#7a3b00'),
      marker: { color: '#7a3b00', size: 8, symbol: b.peak.resolved.map((ok) => (ok ? 'diamond' : 'diamond-open')), line: { width: 1.5, color: '#7a3b00' } },
      text: b.peak.text, hoverinfo: 'text', meta: { boundary: 'peak', pressure: P },
    });
  }
  div.dataset.boundaryPoints = String(b.gammaC.x.length);
  const rounds = Array.isArray(r.rounds) ? r.rounds.length : 0;
  note.hidden = false;
  note.textContent = `Boundary from the refinement of sweep #${r.sweep_id} (${rounds} round${rounds === 1 ? '' : 's'}, ` +
    `${r.state === 'stopped' ? `stopped: ${outcomeText(r.outcome)}` : 'refining'}): γ_c(μ), the γ0,eff from which δφ is significantly negative, ` +
    'between the grid point below and the first significantly negative one (band and bars); dotted: the γ of δφ_max; ' +
    `open markers: not yet resolved${r.goal?.gamma_resolution ? ` to × ${formatNumber(r.goal.gamma_resolution)}` : ''}.` +
    (b.notes.length ? ` ${b.notes.join('; ')}.` : '');
  return out;
}

async function loadTable() {
  const filters = view.filters;
  try {
    const r = await api.results(filters, PAGE, view.offset);
    if (filters !== view.filters) return;
    // The point, then every measured field of the server's table (GET /api/result-fields), in
    // its order; δφ coloured by its sign.
    const fields = view.fields.length ? view.fields.map((f) => f.name) : ['delta_phi', 'delta_phi_err', 'phi0', 'storage_modulus', 'loss_modulus'];
    const head = $('results-table').tHead.rows[0];
    const shown = Array.from(head.cells).slice(6).map((c) => c.dataset.field);
    if (shown.join() !== fields.join()) {
      while (head.cells.length > 6) head.deleteCell(6);
      for (const f of fields) head.appendChild(el('th', { dataset: { field: f }, title: view.fields.find((x) => x.name === f)?.meaning || '' }, f));
    }
    const body = $('results-table').tBodies[0];
    body.replaceChildren(...r.results.map((x) => el('tr', { dataset: { jobId: x.job_id } },
      el('td', {}, el('a', { href: `#/jobs/${x.job_id}` }, `#${x.job_id}`)),
      el('td', {}, el('a', { href: `#/sweeps/${x.sweep_id}` }, `#${x.sweep_id}`)),
      el('td', {}, num(x.pressure)), el('td', {}, num(x.gamma)), el('td', {}, num(x.mu)), el('td', {}, String(x.seed)),
      ...fields.map((f) => el('td', f === 'delta_phi' ? { class: x[f] > 0 ? 'pos' : x[f] < 0 ? 'neg' : '' } : {}, num(x[f], 5))))));
    $('results-count').textContent = `${r.total} result${r.total === 1 ? '' : 's'}`;
    const last = view.offset + r.results.length;
    $('results-pager').replaceChildren(
      el('button', { class: 'small', type: 'button', disabled: view.offset === 0, onclick: () => { view.offset = Math.max(0, view.offset - PAGE); loadTable(); } }, '‹ previous'),
      el('span', { class: 'hint' }, r.total ? `${view.offset + 1}–${last} of ${r.total}` : 'none'),
      el('button', { class: 'small', type: 'button', disabled: r.next_offset === null || r.next_offset === undefined, onclick: () => { view.offset = r.next_offset; loadTable(); } }, 'next ›'));
  } catch (e) {
    $('results-pager').replaceChildren(el('span', { class: 'bad' }, e.message));
  }
}

async function load({ keepPage } = {}) {
  $('figures-error').textContent = '';
  let filters;
  try {
    filters = filtersFromControls();
  } catch (e) {
    $('figures-error').textContent = e.message;
    return;
  }
  const seq = ++view.seq;
  const wantedP = $('fig-pressure').value || view.wantedP;
  const wantedMu = $('fig-mu').value || view.wantedMu;
  view.filters = filters;
  if (!keepPage) view.offset = 0;
  $('download-csv').href = api.resultsCsvUrl(filters);
  $('download-csv').setAttribute('download', filters.sweep ? `sweep-${filters.sweep}-results.csv` : 'results.csv');
  $('figures-status').textContent = 'loading…';
  loadTable();
  const refinement = filters.sweep && view.goalSweeps.has(String(filters.sweep))
    ? api.refinement(filters.sweep).catch(() => null) : Promise.resolve(null);
  try {
    const r = await api.aggregate(filters);
    const ref = await refinement;
    if (seq !== view.seq) return;
    view.groups = r.groups || [];
    view.refinement = ref;
    fillSelect($('fig-pressure'), distinct(view.groups, 'pressure'), wantedP, (v) => num(v));
    const mus = distinct(view.groups, 'mu');
    fillSelect($('fig-mu'), mus, wantedMu, (v) => num(v));
    // μ = 0 cannot sit on a log axis: linear when the results have it, unless chosen by hand.
    if (!view.logMuChosen) $('fig-log-mu').checked = !mus.some((m) => m <= 0);
    view.loaded = true;
    drawFigures();
    writeHash();
    $('view-figures').dataset.loaded = String(view.seq);
  } catch (e) {
    if (seq !== view.seq) return;
    view.groups = [];
    view.refinement = null;
    drawFigures();
    $('figures-status').textContent = '';
    $('figures-error').textContent = e.status === 404 && !e.field
      ? `the server has no /api/results/aggregate yet (${e.message})`
      : e.message;
    if (e.field === 'gamma_min' || e.field === 'gamma_max') $(`fig-${e.field.replace('_', '-')}`).setAttribute('aria-invalid', 'true');
  }
}

const reload = throttle(() => load({ keepPage: true }), 3000);

async function fillSweeps(wanted) {
  try {
    const r = await api.sweeps();
    const sel = $('fig-sweep');
    view.goalSweeps = new Set((r.sweeps || []).filter(hasGoal).map((s) => String(s.id)));
    sel.replaceChildren(el('option', { value: '' }, 'every stored result'),
      ...(r.sweeps || []).map((s) => el('option', { value: String(s.id) }, `sweep #${s.id} ${s.name} (${s.counts?.done ?? 0}/${s.total} done)`)));
    if (wanted && [...sel.options].some((o) => o.value === String(wanted))) sel.value = String(wanted);
  } catch {
    // the figures work without the list
  }
}

export async function showFigures(params) {
  const sweep = params.get('sweep') || '';
  view.wantedP = params.get('pressure');
  view.wantedMu = params.get('mu');
  $('fig-gamma-min').value = params.get('gamma_min') || '';
  $('fig-gamma-max').value = params.get('gamma_max') || '';
  await fillSweeps(sweep);
  $('fig-sweep').value = sweep && [...$('fig-sweep').options].some((o) => o.value === sweep) ? sweep : '';
  $('fig-pressure').value = '';
  $('fig-mu').value = '';
  load();
  showStudyPlot();
}

function visible() {
  return !$('view-figures').hidden;
}

async function allResults(filters) {
  const out = [];
  let offset = 0;
  for (let guard = 0; guard < 1000; ++guard) {
    const r = await api.results(filters, 10000, offset);
    out.push(...r.results);
    if (r.next_offset === null || r.next_offset === undefined) break;
    offset = r.next_offset;
  }
  return out;
}

export function initFigures() {
  initStudyPlot();
  // The measured quantities the field figure can show: the server's table, δφ first.
  api.resultFields().then((r) => {
    view.fields = r.fields || [];
    const select = $('fig-field');
    const wanted = select.value || 'stroboscopic_msd';
    select.replaceChildren(...view.fields.map((f) => el('option', { value: f.name }, f.name)));
    select.value = view.fields.some((f) => f.name === wanted) ? wanted : view.fields[0]?.name ?? '';
    drawFigures();
    if (view.loaded) loadTable();  // its columns follow the table too
  }).catch(() => {});
  $('fig-field').addEventListener('change', () => drawFigures());
  for (const id of ['fig-sweep', 'fig-gamma-min', 'fig-gamma-max'])
    $(id).addEventListener('change', () => load());
  $('figure-filters').addEventListener('submit', (e) => {
    e.preventDefault();
    load();
  });
  $('fig-log-mu').addEventListener('change', () => {
    view.logMuChosen = true;
  });
  for (const id of ['fig-pressure', 'fig-mu', 'fig-single-err', 'fig-log-mu']) {
    $(id).addEventListener('change', () => {
      drawFigures();
      writeHash();
    });
  }
  $('download-json').addEventListener('click', async (e) => {
    const b = e.currentTarget;
    b.disabled = true;
    try {
      const results = await allResults(view.filters);
      download(view.filters.sweep ? `sweep-${view.filters.sweep}-results.json` : 'results.json',
        JSON.stringify({ filters: view.filters, total: results.length, results }, null, 1));
    } catch (err) {
      $('figures-error').textContent = err.message;
    } finally {
      b.disabled = false;
    }
  });
  $('download-aggregate').addEventListener('click', () => {
    download(view.filters.sweep ? `sweep-${view.filters.sweep}-groups.json` : 'groups.json',
      JSON.stringify({ filters: view.filters, total: view.groups.length, groups: view.groups }, null, 1));
  });
  // New results: refresh the figures (at most every 3 s) when a shown sweep finishes jobs; an
  // adaptive sweep's also when a round is planned or it stops (its boundary moves).
  events.on('sweep', (s) => {
    if (s.refinement) view.goalSweeps.add(String(s.id)); // the events of a sweep with a goal say so
    const goal = view.goalSweeps.has(String(s.id));
    const done = goal ? `${s.counts?.done ?? 0}|${countsTotal(s.counts)}|${s.state}` : s.counts?.done ?? 0;
    const before = view.doneCounts.get(s.id);
    view.doneCounts.set(s.id, done);
    if (!visible() || !view.loaded || before === done) return;
    if (view.filters.sweep && String(view.filters.sweep) !== String(s.id)) return;
    reload();
  });
}
