// One sweep: its summary (live), and its jobs a page at a time (server pagination).
import { api } from './api.js';
import { events } from './events.js';
import { el, badge, num, progressBar, updateProgressBar, kvTable, formatTime, throttle } from './dom.js';
import { formatDuration } from './sweepmath.js';
import { splitTags } from './form.js';
import { sweepActions } from './sweeps.js';
import { hasGoal, countsTotal } from './refinement_math.js';
import { showRefinement, hideRefinement, refreshRefinement } from './refinement_panel.js';

const PAGE = 50;
const view = { id: null, offset: 0, summary: null, jobRows: new Map() };
const $ = (id) => document.getElementById(id);

function describeAxis(v) {
  if (v === undefined) return 'preset';
  if (Array.isArray(v)) return v.map((x) => num(x)).join(', ');
  if (v.log) return `log ${num(v.log[0])} … ${num(v.log[1])}, ${v.log[2]} points`;
  if (v.linear) return `linear ${num(v.linear[0])} … ${num(v.linear[1])}, ${v.linear[2]} points`;
  return JSON.stringify(v);
}

// The sweep's description and tags, shown and edited in place (PATCH /api/sweeps/{id}).
function notesEditor(s) {
  const box = el('div', { class: 'sweep-notes', id: 'sweep-notes' });
  const show = () => box.replaceChildren(
    el('p', { class: 'description' }, s.description || el('span', { class: 'hint' }, 'no description')),
    el('p', {}, ...(s.tags || []).map((t) => el('a', { class: 'tag', href: '#/', title: `sweeps tagged ${t}`,
      onclick: () => { document.getElementById('sweeps-tag').value = t; } }, t)),
    el('button', { class: 'small ghost', type: 'button', dataset: { action: 'edit-notes' }, onclick: edit }, 'edit description and tags')));
  const edit = () => {
    const d = el('textarea', { id: 'notes-description', rows: 3, cols: 60, maxlength: 10000 }, s.description || '');
    const t = el('input', { id: 'notes-tags', size: 40, value: (s.tags || []).join(', ') });
    const error = el('span', { class: 'field-error', role: 'alert' });
    const save = el('button', { class: 'small', type: 'button', dataset: { action: 'save-notes' } }, 'save');
    save.addEventListener('click', async () => {
      save.disabled = true;
      try {
        const updated = await api.setNotes(s.id, { description: d.value, tags: splitTags(t.value) });
        view.summary = updated;
        renderSummary();
      } catch (e) {
        error.textContent = e.field ? `${e.field}: ${e.message}` : e.message;
        save.disabled = false;
      }
    });
    box.replaceChildren(el('label', {}, 'Description ', d), el('label', {}, ' Tags ', t), save,
      el('button', { class: 'small ghost', type: 'button', onclick: show }, 'cancel'), error);
  };
  show();
  return box;
}

function renderSummary() {
  const s = view.summary;
  if (!s) return;
  $('sweep-title').replaceChildren(`Sweep #${s.id} ${s.name} `, badge(s.state));
  $('sweep-actions').replaceChildren(
    el('a', { href: `#/figures?sweep=${s.id}`, class: 'button small ghost' }, 'figures'),
    el('a', { href: `/api/results.csv?sweep=${s.id}`, class: 'button small ghost', download: `sweep-${s.id}.csv` }, 'CSV'),
    ...sweepActions(s, reloadSummary));
  const spec = s.spec || {};
  const campaign = spec.campaign;
  if (campaign) $('sweep-actions').prepend(el('a', { href: `#/campaigns/${s.id}`, class: 'button small' }, 'report'));
  $('sweep-summary').replaceChildren(
    progressBar(s.progress, s.counts, s.total),
    el('p', { class: 'sweep-foot' }),
    campaign ? kvTable([
      ['jobs', `${s.total}${s.reused ? ` (${s.reused} reused)` : ''}`],
      ['campaign', el('a', { href: `#/campaigns/${s.id}` }, `reproduce the paper (${campaign.kind ?? 'paper'}): the report`)],
      ['preset', campaign.preset ?? '—'],
      ['parts', (campaign.parts || []).map((p) => `Fig. ${p.figure ?? '?'}: ${(p.pressure || []).length} P̂ × ${(p.mu || []).length} μ × ${(p.gamma || []).length} γ0,eff`).join('; ')],
      ['seeds', Array.isArray(campaign.seeds) ? campaign.seeds.join(', ') : String(campaign.seeds ?? '—')],
      campaign.params && Object.keys(campaign.params).length
        ? ['params', Object.entries(campaign.params).map(([k, v]) => `${k} = ${v}`).join(', ')] : null,
      ['priority', priorityEditor(s)],
      ['created', formatTime(s.created_at)],
    ]) : kvTable([
      ['jobs', `${s.total}${s.reused ? ` (${s.reused} reused)` : ''}`],
      ['preset', spec.preset ?? 'standard'],
      ['P̂', describeAxis(spec.pressure)],
      ['γ0,eff', describeAxis(spec.gamma)],
      ['μ', describeAxis(spec.mu)],
      ['seeds', Array.isArray(spec.seeds) ? spec.seeds.join(', ') : `1 … ${spec.seeds ?? 1}`],
      spec.params && Object.keys(spec.params).length
        ? ['params', Object.entries(spec.params).map(([k, v]) => `${k} = ${v}`).join(', ')] : null,
      ['priority', priorityEditor(s)],
      ['created', formatTime(s.created_at)],
    ]), notesEditor(s));
  renderLive();
  // An adaptive sweep (a goal): its refinement, live.
  if (hasGoal(s)) showRefinement(s.id);
  else hideRefinement();
}

// The parts that move with every event: the bar, the counts, the ETA.
function renderLive() {
  const s = view.summary;
  const box = $('sweep-summary');
  const bar = box.querySelector('.progress');
  if (!s || !bar) return;
  const c = s.counts || {};
  updateProgressBar(bar, s.progress, s.counts, s.total);
  const done = s.state === 'done' || s.state === 'failed' || s.state === 'cancelled';
  box.querySelector('.sweep-foot').replaceChildren(
    ...['queued', 'running', 'done', 'failed', 'cancelled'].map((k) => el('span', { class: `count count-${k}` }, `${c[k] || 0} ${k}`)),
    el('span', { class: 'eta' }, done ? '' : s.eta_s !== null && s.eta_s !== undefined ? `ETA ${formatDuration(s.eta_s)}` : 'ETA —'),
    el('span', { class: 'pct' }, `${(100 * (s.progress || 0)).toFixed(1)} %`));
}

// PATCH /api/sweeps/{id} {"priority": P}: higher runs first.
function priorityEditor(s) {
  const input = el('input', { id: 'sweep-priority', value: String(s.priority ?? 0), size: 8, inputmode: 'numeric', 'aria-label': 'priority' });
  const error = el('span', { class: 'field-error', id: 'err-sweep-priority', role: 'alert' });
  const button = el('button', { class: 'small ghost', type: 'button' }, 'set');
  button.addEventListener('click', async () => {
    error.textContent = '';
    const v = Number(input.value.trim());
    if (input.value.trim() === '' || !Number.isFinite(v)) {
      error.textContent = 'priority: not a number';
      return;
    }
    button.disabled = true;
    try {
      view.summary = await api.setPriority(s.id, v);
      renderSummary();
    } catch (e) {
      error.textContent = e.message;
    } finally {
      button.disabled = false;
    }
  });
  return el('span', { class: 'inline' }, input, button, el('span', { class: 'hint' }, 'higher runs first'), error);
}

async function reloadSummary() {
  if (view.id === null) return;
  try {
    view.summary = await api.sweep(view.id);
    renderSummary();
  } catch (e) {
    $('sweep-summary').replaceChildren(el('p', { class: 'bad' }, e.message));
  }
  loadJobs();
}

function jobProgress(j) {
  if (j.state !== 'running' || !j.progress) return '';
  const p = j.progress;
  const cyc = p.cycles_total ? ` ${p.cycle ?? 0}/${p.cycles_total}` : '';
  return `${p.phase ?? ''}${cyc} · ${(100 * (p.fraction || 0)).toFixed(0)} %`;
}

function jobRow(j) {
  return el('tr', { dataset: { jobId: j.id } },
    el('td', {}, el('a', { href: `#/jobs/${j.id}` }, `#${j.id}`)),
    el('td', { class: 'job-state' }, badge(j.state), j.reused ? el('span', { class: 'hint' }, ' reused') : null),
    el('td', {}, num(j.pressure)), el('td', {}, num(j.gamma)), el('td', {}, num(j.mu)), el('td', {}, String(j.seed)),
    el('td', { class: 'job-progress' }, jobProgress(j)),
    el('td', {}, `${j.attempts}/${j.max_attempts}`),
    el('td', {}, j.worker_id || ''),
    // Where the latest claim ran: the host, and the pilot's Slurm job (array_task) under Slurm.
    el('td', { class: 'job-host' }, j.host || ''),
    el('td', { class: 'job-slurm' }, j.slurm_job || ''));
}

async function loadJobs() {
  if (view.id === null) return;
  const id = view.id;
  const state = $('jobs-state').value || undefined;
  try {
    const r = await api.sweepJobs(id, { state, limit: PAGE, offset: view.offset });
    if (id !== view.id) return;
    view.jobRows.clear();
    const body = $('jobs-table').tBodies[0];
    body.replaceChildren(...r.jobs.map((j) => {
      const tr = jobRow(j);
      view.jobRows.set(j.id, tr);
      return tr;
    }));
    const pager = $('jobs-pager');
    const last = Math.min(r.total, view.offset + r.jobs.length);
    pager.replaceChildren(
      el('button', { class: 'small', type: 'button', disabled: view.offset === 0, onclick: () => { view.offset = Math.max(0, view.offset - PAGE); loadJobs(); } }, '‹ previous'),
      el('span', { class: 'hint' }, r.total ? `${view.offset + 1}–${last} of ${r.total}` : 'no jobs'),
      el('button', { class: 'small', type: 'button', disabled: last >= r.total, onclick: () => { view.offset += PAGE; loadJobs(); } }, 'next ›'));
  } catch (e) {
    $('jobs-pager').replaceChildren(el('span', { class: 'bad' }, e.message));
  }
}

const reloadJobs = throttle(loadJobs, 1000);

export function showSweep(id) {
  if (view.id !== id) {
    view.id = id;
    view.offset = 0;
    view.summary = null;
    $('sweep-title').textContent = `Sweep #${id}`;
    $('sweep-summary').replaceChildren();
    $('jobs-table').tBodies[0].replaceChildren();
    hideRefinement();
  }
  reloadSummary();
}

function visible() {
  return !$('view-sweep').hidden && view.id !== null;
}

export function initSweepView() {
  $('jobs-state').addEventListener('change', () => {
    view.offset = 0;
    loadJobs();
  });
  events.on('sweep', (s) => {
    if (!visible() || s.id !== view.id || !view.summary) return;
    const before = view.summary;
    view.summary = { ...before, ...s };
    // The events carry the counts, not the total: a refining sweep's total grows each round.
    if (s.counts) view.summary.total = countsTotal(s.counts);
    if (hasGoal(view.summary)) refreshRefinement();
    const keys = ['queued', 'running', 'done', 'failed', 'cancelled'];
    const shapeChanged = before.state !== view.summary.state ||
      keys.some((k) => ((before.counts || {})[k] > 0) !== ((view.summary.counts || {})[k] > 0));
    if (shapeChanged) renderSummary();
    else renderLive();
  });
  events.on('job', (j) => {
    if (!visible() || j.sweep_id !== view.id) return;
    const tr = view.jobRows.get(j.id);
    if (!tr) {
      // A job of this sweep changed state outside the shown page or filter, or a new one (a
      // refining sweep's next round) would fit on a page not yet full: refetch the page.
      if ($('jobs-state').value || view.jobRows.size < PAGE) reloadJobs();
      return;
    }
    tr.querySelector('.job-state').replaceChildren(badge(j.state));
    tr.querySelector('.job-progress').textContent = jobProgress(j);
    tr.querySelector('.job-host').textContent = j.host || '';
    tr.querySelector('.job-slurm').textContent = j.slurm_job || '';
    if ($('jobs-state').value && $('jobs-state').value !== j.state) reloadJobs();
  });
  events.on('open', () => {
    if (visible()) reloadSummary();
  });
}
