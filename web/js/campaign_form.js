// "Reproduce the paper" on the home view: preset, seeds, N, an optional γ0,eff axis and more of
// the request as JSON; POST /api/campaigns with "dry_run": true after every change (debounced)
// shows the job count, the reused results and the CPU and wall time before anything is
// written; the button submits and opens the report (#/campaigns/ID). The server's errors go
// beside the field they name.
import { api } from './api.js';
import { events } from './events.js';
import { el, throttle } from './dom.js';
import { FieldError, formatDuration } from './sweepmath.js';
import { campaignBody, campaignFieldSlot } from './report_math.js';

const $ = (id) => document.getElementById(id);
const SLOTS = ['name', 'preset', 'seeds', 'n', 'gamma', 'request', 'general'];
const INPUTS = { name: 'c-name', preset: 'c-preset', seeds: 'c-seeds', n: 'c-n', gamma: 'c-gamma', request: 'c-extra' };
const state = { presets: [], seq: 0, timer: null, workers: null, previews: 0 };

function readForm() {
  return {
    name: $('c-name').value,
    preset: $('c-preset').value,
    seeds: $('c-seeds').value,
    n: $('c-n').value,
    gamma: $('c-gamma').value,
    extra: $('c-extra').value,
  };
}

function clearErrors() {
  for (const s of SLOTS) {
    const slot = $(`c-err-${s}`);
    slot.textContent = '';
    delete slot.dataset.field;
  }
  for (const id of Object.values(INPUTS)) $(id).removeAttribute('aria-invalid');
}

function showError(field, message) {
  const slot = campaignFieldSlot(field);
  const box = $(`c-err-${slot}`);
  // The message names its field already when the server wrote it so; else say which.
  box.textContent = field && !String(message).includes(field) ? `${field}: ${message}` : message;
  box.dataset.field = field ?? '';
  if (INPUTS[slot]) $(INPUTS[slot]).setAttribute('aria-invalid', 'true');
  if (slot === 'request') $('c-extra-details').open = true;
}

function presetHint() {
  const p = state.presets.find((x) => x.name === $('c-preset').value);
  $('c-n').placeholder = p?.params?.n !== undefined ? `${p.params.n} (preset)` : '';
}

function renderPreview(r, body) {
  state.previews++;
  const workers = r.workers ?? null;
  const wall = r.estimated_wall_s;
  const box = $('c-preview');
  box.dataset.jobs = String(r.jobs);
  box.dataset.reused = String(r.reused);
  box.dataset.toRun = String(r.to_run);
  box.dataset.cpuS = String(r.estimated_cpu_s);
  box.dataset.wallS = wall === null || wall === undefined ? '' : String(wall);
  box.dataset.workers = workers === null ? '' : String(workers);
  box.dataset.previews = String(state.previews);
  box.dataset.body = JSON.stringify(body);
  box.replaceChildren(
    el('div', { class: 'estimate-main' },
      el('strong', { id: 'c-jobs' }, `${Number(r.jobs).toLocaleString()} job${r.jobs === 1 ? '' : 's'}`),
      el('span', { class: 'sep' }, '·'),
      el('span', { id: 'c-reused' }, `${Number(r.reused).toLocaleString()} reused from stored results`),
      el('span', { class: 'sep' }, '·'),
      el('span', { id: 'c-to-run' }, `${Number(r.to_run).toLocaleString()} to run`),
      el('span', { class: 'sep' }, '·'),
      ...(r.to_run > 0 ? [
        el('span', { id: 'c-cpu' }, `${formatDuration(r.estimated_cpu_s)} CPU (one core)`),
        el('span', { class: 'sep' }, '·'),
        el('span', { id: 'c-wall' }, workers > 0
          ? `≈ ${formatDuration(wall)} wall on ${workers} active worker${workers === 1 ? '' : 's'}`
          : 'no active worker: the jobs wait in the queue'),
      ] : [el('span', { id: 'c-cpu' }, 'nothing to compute: every result is stored')])),
    el('div', { class: 'hint' },
      `Dry run (nothing written): ${r.estimate_measured ? 'every job\'s cost as measured for its preset by the accuracy–cost study' : 'a preset\'s measured cost where a job keeps its settings (and μ > 0), else the cost model'}${r.estimate_scale && r.estimate_scale !== 1 ? ` — ${r.estimate_basis}` : ''}; stored results are reused by identity and cost nothing. `,
      el('details', { class: 'inline-details' }, el('summary', {}, 'the request'), el('code', { class: 'wrap' }, JSON.stringify(body)))));
}

async function preview() {
  const seq = ++state.seq;
  clearErrors();
  let body;
  try {
    body = campaignBody(readForm());
  } catch (e) {
    showError(e instanceof FieldError ? e.field : null, e.message);
    $('c-preview').replaceChildren(el('span', { class: 'hint' }, 'no preview until the request parses'));
    delete $('c-preview').dataset.jobs;
    return;
  }
  $('c-preview').classList.add('stale');
  try {
    const r = await api.campaignDryRun(body);
    if (seq !== state.seq) return;
    renderPreview(r, body);
  } catch (e) {
    if (seq !== state.seq) return;
    showError(e.field ?? null, e.status === 404 && !e.field ? `the server has no /api/campaigns yet (${e.message})` : e.message);
    $('c-preview').replaceChildren(el('span', { class: 'hint' }, 'no preview: the server refused the request'));
    delete $('c-preview').dataset.jobs;
  } finally {
    if (seq === state.seq) $('c-preview').classList.remove('stale');
  }
}

function schedule(ms = 350) {
  clearTimeout(state.timer);
  state.timer = setTimeout(preview, ms);
}

async function submit(ev) {
  ev.preventDefault();
  clearTimeout(state.timer);
  clearErrors();
  let body;
  try {
    body = campaignBody(readForm());
  } catch (e) {
    showError(e instanceof FieldError ? e.field : null, e.message);
    return;
  }
  const button = $('c-submit');
  button.disabled = true;
  $('c-status').textContent = 'submitting…';
  try {
    const r = await api.submitCampaign(body);
    $('c-status').replaceChildren('submitted ', el('a', { href: `#/campaigns/${r.id}`, id: 'c-submitted', dataset: { campaignId: r.id } }, `campaign #${r.id}`),
      `: ${r.jobs} jobs, ${r.reused} reused, ${r.to_run} to run`);
    document.dispatchEvent(new CustomEvent('sweep-submitted', { detail: r }));
    location.hash = `#/campaigns/${r.id}`;
  } catch (e) {
    $('c-status').textContent = '';
    showError(e.field ?? null, e.message);
  } finally {
    button.disabled = false;
  }
}

// The home view is shown again: stored results may have changed what would be reused.
export function refreshCampaignPreview() {
  if ($('campaign-form').dataset.ready === 'true') schedule(0);
}

const previewLater = throttle(() => schedule(0), 5000);

export async function initCampaignForm() {
  const form = $('campaign-form');
  form.addEventListener('input', (e) => {
    if (e.target.id === 'c-preset') presetHint();
    schedule();
  });
  form.addEventListener('change', (e) => {
    if (e.target.id === 'c-preset') presetHint();
    schedule();
  });
  form.addEventListener('submit', submit);
  // Jobs finishing change the reused count: preview again now and then while the form shows.
  events.on('sweep', (sw) => {
    if (!$('view-home').hidden && form.dataset.ready === 'true' && (sw.state === 'done' || sw.counts?.done)) previewLater();
  });
  // The wall time depends on the active workers: preview again when their number changes.
  document.addEventListener('health', (e) => {
    const w = e.detail?.workers?.active ?? null;
    if (w !== state.workers) {
      state.workers = w;
      if (form.dataset.ready === 'true') schedule(0);
    }
  });
  try {
    const r = await api.presets();
    state.presets = r.presets || [];
    const sel = $('c-preset');
    sel.replaceChildren(...state.presets.map((p) => el('option', { value: p.name, title: p.description || '' }, p.name)));
    sel.value = state.presets.some((p) => p.name === 'paper') ? 'paper' : (state.presets[0]?.name ?? '');
  } catch (e) {
    showError('preset', `cannot load the presets: ${e.message}`);
  }
  presetHint();
  form.dataset.ready = 'true';
  schedule(0);
}
