// One job: parameters, provenance, state; φ per cycle growing live while it runs; when done,
// δφ with its error, the stress–strain loop and the snapshot.
import { api } from './api.js';
import { events } from './events.js';
import { el, badge, num, kvTable, formatTime, throttle, plot, download } from './dom.js';
import { formatDuration, splitSeries } from './sweepmath.js';
import { drawSnapshot } from './snapshot.js';

const view = { id: null, job: null, snapshotFor: null, live: null, fields: null };
const $ = (id) => document.getElementById(id);

// The final snapshot in the formats standard tools read (GET /api/jobs/{id}/snapshot?format=,
// server/API.md): a LAMMPS dump and its contacts as a dump local (OVITO, LAMMPS's read_dump),
// the disks and the contacts as VTU files (ParaView).
function snapshotDownloads(id) {
  const url = `/api/jobs/${id}/snapshot`;
  return [
    ['format=lammps', `snapshot-${id}.lammps`, 'LAMMPS dump', 'the disks as a LAMMPS dump custom (OVITO, read_dump)'],
    ['format=lammps&part=contacts', `snapshot-${id}.lammps.local`, 'LAMMPS contacts', 'the contacts as a LAMMPS dump local'],
    ['format=vtu', `snapshot-${id}.vtu`, 'VTU disks', 'the disks as a VTK UnstructuredGrid (ParaView)'],
    ['format=vtu&part=contacts', `snapshot-${id}.contacts.vtu`, 'VTU contacts', 'the contacts as VTK lines (ParaView)'],
  ].map(([query, file, label, title]) => el('a', { class: 'button small ghost', href: `${url}?${query}`, download: file, title }, label));
}

function renderSummary(j) {
  const children = (...xs) => xs.filter((x) => x !== null && x !== undefined && x !== false);
  $('job-title').replaceChildren(...children(`Job #${j.id} `, badge(j.state), j.reused ? el('span', { class: 'hint' }, ' reused result') : null));
  $('job-actions').replaceChildren(...children(
    el('a', { href: `#/sweeps/${j.sweep_id}`, class: 'button small ghost' }, `sweep #${j.sweep_id}`),
    el('button', { class: 'small ghost', type: 'button', onclick: () => download(`job-${j.id}.json`, JSON.stringify(view.job, null, 2)) }, 'job JSON'),
    j.state === 'done' ? el('a', { class: 'button small ghost', href: `/api/jobs/${j.id}/snapshot`, download: `snapshot-${j.id}.json` }, 'snapshot JSON') : null,
    ...(j.state === 'done' ? snapshotDownloads(j.id) : [])));
  $('job-summary').replaceChildren(kvTable([
    ['P̂', num(j.pressure, 6)], ['γ0,eff', num(j.gamma, 6)], ['μ', num(j.mu, 6)], ['seed', String(j.seed)],
    ['attempts', `${j.attempts} of ${j.max_attempts}`],
    ['worker', j.worker_id || '—'],
    ['host', j.host || '—'],
    j.slurm_job ? ['Slurm job', j.slurm_job] : null,
    j.estimated_s != null ? ['estimated', formatDuration(j.estimated_s)] : null,
    ['created', formatTime(j.created_at)],
    ['started', formatTime(j.started_at)],
    ['finished', formatTime(j.finished_at)],
    j.error ? ['error', el('span', { class: 'bad' }, j.error)] : null,
    ['identity', el('code', { class: 'wrap' }, String(j.identity ?? ''))],
  ]));
  $('job-params').replaceChildren(kvTable(Object.entries(j.params || {}).map(([k, v]) => [k, String(v)])));
  const pv = j.provenance;
  $('job-provenance').replaceChildren(pv ? kvTable([
    ['engine', `${pv.engine_version} (${pv.git_commit}, ${pv.build_type})`],
    ['host', pv.host], ['worker', pv.worker_id], ['seed', String(pv.seed)],
    ['started', formatTime(pv.started_at)], ['finished', formatTime(pv.finished_at)],
    ['wall time', formatDuration(pv.wall_time_s)],
  ]) : el('p', { class: 'hint' }, 'none yet: provenance comes with the result'));
}

function renderProgress(j) {
  const box = $('job-progress');
  const p = j.progress;
  if (j.state !== 'running' || !p) {
    box.replaceChildren();
    return;
  }
  const f = Math.max(0, Math.min(1, p.fraction || 0));
  box.replaceChildren(
    el('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 1, 'aria-valuenow': f },
      el('span', { class: 'seg seg-running', style: `width:${(100 * f).toFixed(2)}%` })),
    el('p', { class: 'hint' }, `${p.phase ?? ''}${p.cycles_total ? `, cycle ${p.cycle ?? 0} of ${p.cycles_total}` : ''} · ${(100 * f).toFixed(1)} %${p.phi !== undefined && p.phi !== null ? ` · φ = ${num(p.phi, 6)}` : ''}`));
}

// Every measured quantity of the server's table (GET /api/result-fields, issue 31) but δφ and
// its error, which head the box: a field the engine did not write (an older engine) shows —.
function measuredRows(r) {
  return (view.fields || [])
    .filter((f) => f.name !== 'delta_phi' && f.name !== 'delta_phi_err')
    .map((f) => [el('span', { title: f.meaning }, f.name),
      r[f.name] === undefined || r[f.name] === null ? '—' : `${num(r[f.name], 5)}${f.unit ? ` ${f.unit}` : ''}`]);
}

function renderResult(j) {
  const box = $('job-result');
  const r = j.result;
  if (!r) {
    box.replaceChildren();
    return;
  }
  box.dataset.fields = String(measuredRows(r).length);
  box.replaceChildren(
    el('p', { class: 'result-main', id: 'job-delta-phi' },
      'δφ = ', el('strong', {}, num(r.delta_phi, 5)), ' ± ', num(r.delta_phi_err, 3),
      el('span', { class: 'hint' }, r.delta_phi > 0 ? '  compaction' : r.delta_phi < 0 ? '  dilatancy' : '')),
    kvTable([
      ...measuredRows(r),
      ['relaxation', r.relaxation ? `${r.relaxation.steps} steps, ${r.relaxation.converged ? 'converged' : 'NOT converged'}` : '—'],
      ['steps', String(r.steps ?? '—')],
      ['L0, wall disks', `${num(r.l0)}, ${r.wall_disks ?? '—'}`],
      ['engine run', formatDuration(r.wall_time_s)],
    ]));
}

// φ(Ωt = 2nπ) per cycle: transient then measured, with φ0 once known and, while the job
// runs, the current φ at its fractional cycle.
function renderPhiCycles(j) {
  const div = $('plot-phi-cycles');
  const params = j.params || {};
  const nt = params.transient_cycles ?? 0;
  const total = nt + (params.measured_cycles ?? 0);
  let phis;
  if (j.result) phis = [...(j.result.transient_phi_cycles || []), ...(j.result.phi_cycles || [])];
  else if (j.progress && Array.isArray(j.progress.phi_cycles)) phis = j.progress.phi_cycles;
  else phis = [];
  div.dataset.points = String(phis.length);
  const x = phis.map((_, i) => i + 1);
  const traces = [
    { name: 'transient', x: x.slice(0, nt), y: phis.slice(0, nt), mode: 'lines+markers', marker: { color: '#888', size: 7 }, line: { color: '#bbb' } },
    { name: 'measured', x: x.slice(nt), y: phis.slice(nt), mode: 'lines+markers', marker: { color: '#1f6feb', size: 7 }, line: { color: '#1f6feb' } },
  ];
  const ys = [...phis];
  const phi0 = j.result?.phi0;
  if (Number.isFinite(phi0)) {
    traces.push({ name: 'φ0 (no shear)', x: [0.5, Math.max(1, total) + 0.5], y: [phi0, phi0], mode: 'lines', line: { dash: 'dash', color: '#444', width: 1 } });
    ys.push(phi0);
  }
  const p = j.progress;
  if (j.state === 'running' && p && p.phase === 'shear' && Number.isFinite(p.phi) && Number.isFinite(p.cycle)) {
    traces.push({ name: 'now', x: [p.cycle], y: [p.phi], mode: 'markers', marker: { symbol: 'circle-open', size: 10, color: '#d1495b', line: { width: 2 } } });
    ys.push(p.phi);
  }
  const lo = Math.min(...ys);
  const hi = Math.max(...ys);
  const pad = ys.length ? Math.max(2e-4, 0.12 * (hi - lo)) : 0;
  plot(div, traces, {
    xaxis: { title: { text: 'cycle' }, range: [0.5, Math.max(total, 1) + 0.5], dtick: total > 20 ? undefined : 1, zeroline: false },
    yaxis: ys.length ? { title: { text: 'φ' }, range: [lo - pad, hi + pad], zeroline: false } : { title: { text: 'φ' }, zeroline: false },
    margin: { l: 70, r: 12, t: 8, b: 44 },
    legend: { orientation: 'h', y: 1.14 },
    showlegend: true,
    annotations: phis.length || j.state === 'done' ? [] : [{ text: j.state === 'running' ? 'the first cycle is under way' : `job ${j.state}`, showarrow: false, xref: 'paper', yref: 'paper', x: 0.5, y: 0.5 }],
  });
}

function renderLoop(j) {
  const div = $('plot-loop');
  const s = j.result?.series;
  if (!s || !s.strain || !s.shear_stress) {
    plot(div, [], { xaxis: { visible: false }, yaxis: { visible: false },
      annotations: [{ text: j.state === 'done' ? 'no series in this result' : 'the loop comes with the result', showarrow: false, xref: 'paper', yref: 'paper', x: 0.5, y: 0.5 }] });
    return;
  }
  const { transient, measured } = splitSeries(s, j.params || {});
  plot(div, [
    { name: 'transient cycles', ...transient, mode: 'lines', line: { color: '#bbb', width: 1 } },
    { name: 'measured cycles', ...measured, mode: 'lines', line: { color: '#d1495b', width: 1.5 } },
  ], {
    xaxis: { title: { text: 'strain γ(t)' }, exponentformat: 'e' },
    yaxis: { title: { text: 'shear stress σ' }, exponentformat: 'e' },
    margin: { l: 70, r: 12, t: 8, b: 44 },
    legend: { orientation: 'h', y: 1.12 },
  });
}

async function loadSnapshot(j) {
  const canvas = $('snapshot');
  const info = $('snapshot-info');
  if (j.state !== 'done') {
    canvas.hidden = true;
    info.textContent = 'The snapshot is the final configuration: it comes when the job is done.';
    return;
  }
  if (view.snapshotFor === j.id) return;
  view.snapshotFor = j.id;
  info.textContent = 'loading the snapshot…';
  try {
    const snap = await api.snapshot(j.id);
    if (view.id !== j.id) return;
    canvas.hidden = false;
    const stats = drawSnapshot(canvas, snap);
    info.textContent = `${stats.disks} disks, ${stats.wallDisks} wall disks, ${stats.contacts} contacts ` +
      `(${stats.wallContacts} with walls, ${stats.sliding} sliding), Z = ${num(stats.z, 3)}, ` +
      `max normal force ${num(stats.maxForce, 3)}; line width ∝ normal force` +
      (stats.negative ? `; ${stats.negative} attractive (f_n < 0) in purple` : '');
  } catch (e) {
    view.snapshotFor = null;
    canvas.hidden = true;
    info.textContent = e.status === 404 ? `no snapshot: ${e.message}` : `cannot load the snapshot: ${e.message}`;
  }
}

function render(j) {
  view.job = j;
  renderSummary(j);
  renderProgress(j);
  renderResult(j);
  renderPhiCycles(j);
  renderLoop(j);
  loadSnapshot(j);
}

async function load() {
  const id = view.id;
  if (id === null) return;
  try {
    const j = await api.job(id);
    if (id === view.id) render(j);
  } catch (e) {
    $('job-summary').replaceChildren(el('p', { class: 'bad' }, e.message));
  }
}

const reload = throttle(load, 1000);

export function showJob(id) {
  if (view.id !== id) {
    view.id = id;
    view.job = null;
    view.snapshotFor = null;
    $('job-title').textContent = `Job #${id}`;
    for (const b of ['job-summary', 'job-progress', 'job-result', 'job-params', 'job-provenance', 'snapshot-info']) $(b).replaceChildren();
    $('snapshot').hidden = true;
  }
  load();
}

export function hideJob() {
  view.id = null;
}

export function initJobView() {
  // The measured quantities the result box lists: the server's table, once.
  api.resultFields().then((r) => {
    view.fields = r.fields || [];
    if (view.job) renderResult(view.job);
  }).catch(() => {});
  events.on('job', (e) => {
    if (view.id === null || e.id !== view.id || !view.job) return;
    const j = { ...view.job, state: e.state, progress: e.progress ?? view.job.progress };
    if (e.state === 'done' || e.state !== view.job.state) {
      // The result, provenance and attempts come with the job itself.
      view.job = j;
      renderProgress(j);
      reload();
      return;
    }
    view.job = j;
    renderProgress(j);
    if (e.progress && Array.isArray(e.progress.phi_cycles)) renderPhiCycles(j);
    else reload();
  });
  events.on('open', () => {
    if (view.id !== null) reload();
  });
}
