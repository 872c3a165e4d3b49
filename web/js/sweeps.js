// The sweeps list on the home view: live progress bars, counts and ETA from /api/events,
// cancel and retry buttons.
import { api } from './api.js';
import { events } from './events.js';
import { el, badge, progressBar, updateProgressBar, formatTime, throttle } from './dom.js';
import { formatDuration } from './sweepmath.js';
import { countsTotal, hasGoal } from './refinement_math.js';

const rows = new Map(); // sweep id → {node, summary}
const pending = new Map(); // sweep id → latest event, applied in batches every 60 ms
let frame = null;

const COUNT_KEYS = ['queued', 'running', 'done', 'failed', 'cancelled'];

function countsText(c) {
  return COUNT_KEYS.filter((k) => c[k]).map((k) => el('span', { class: `count count-${k}`, dataset: { state: k } }, `${c[k]} ${k}`));
}

function etaText(s) {
  if (s.state === 'done' || s.state === 'failed' || s.state === 'cancelled') return '';
  if (s.eta_s === null || s.eta_s === undefined) return 'ETA —';
  return `ETA ${formatDuration(s.eta_s)}`;
}

async function act(button, f) {
  button.disabled = true;
  try {
    await f();
  } catch (e) {
    alert(e.message);
  } finally {
    button.disabled = false;
  }
}

export function sweepActions(s, after) {
  const out = [];
  const c = s.counts || {};
  if ((c.queued || 0) + (c.running || 0) > 0) {
    const b = el('button', { class: 'small danger', type: 'button', dataset: { action: 'cancel' } }, 'cancel');
    b.addEventListener('click', () => act(b, async () => {
      if (!confirm(`Cancel the queued and running jobs of sweep #${s.id} “${s.name}”?`)) return;
      await api.cancel(s.id);
      after?.();
    }));
    out.push(b);
  }
  if ((c.failed || 0) > 0) {
    const b = el('button', { class: 'small', type: 'button', dataset: { action: 'retry' } }, `retry ${c.failed} failed`);
    b.addEventListener('click', () => act(b, async () => {
      await api.retry(s.id);
      after?.();
    }));
    out.push(b);
  }
  return out;
}

function render(s) {
  const bar = progressBar(s.progress, s.counts, s.total);
  const node = el('div', { class: `sweep state-${s.state}`, dataset: { sweepId: s.id } },
    el('div', { class: 'sweep-head' },
      el('a', { href: `#/sweeps/${s.id}`, class: 'sweep-name' }, `#${s.id} ${s.name}`),
      badge(s.state),
      el('span', { class: 'hint' }, `${s.total} job${s.total === 1 ? '' : 's'}${s.reused ? ` (${s.reused} reused)` : ''} · ${s.spec?.preset ?? s.spec?.campaign?.preset ?? 'standard'}${s.spec?.campaign ? ' · campaign' : ''}${hasGoal(s) ? ' · adaptive' : ''} · ${formatTime(s.created_at)}`),
      el('span', { class: 'actions' },
        s.spec?.campaign ? el('a', { href: `#/campaigns/${s.id}`, class: 'button small ghost', dataset: { action: 'report' } }, 'report') : null,
        el('a', { href: `#/figures?sweep=${s.id}`, class: 'button small ghost' }, 'figures'),
        el('span', { class: 'sweep-buttons' }, sweepActions(s, refresh)))),
    (s.description || (s.tags || []).length) ? el('div', { class: 'sweep-notes' },
      ...(s.tags || []).map((t) => el('button', { class: 'tag small ghost', type: 'button', dataset: { tag: t }, title: `only sweeps tagged ${t}`,
        onclick: () => { document.getElementById('sweeps-tag').value = t; refresh(); } }, t)),
      s.description ? el('span', { class: 'hint description', title: s.description }, s.description.split('\n')[0].slice(0, 160)) : null) : null,
    bar,
    el('div', { class: 'sweep-foot' },
      el('span', { class: 'counts' }, countsText(s.counts || {})),
      el('span', { class: 'eta' }, etaText(s)),
      el('span', { class: 'pct' }, `${(100 * (s.progress || 0)).toFixed(1)} %`)));
  return node;
}

function apply(s) {
  const row = rows.get(s.id);
  if (!row) return false;
  const merged = { ...row.summary, ...s };
  // The events carry the counts, not the total: a refining sweep's total grows each round.
  if (s.counts) merged.total = countsTotal(s.counts);
  const stateChanged = merged.state !== row.summary.state ||
    COUNT_KEYS.some((k) => ((merged.counts || {})[k] > 0) !== ((row.summary.counts || {})[k] > 0));
  row.summary = merged;
  const n = row.node;
  if (stateChanged) {
    // The badge and the buttons depend on the state: rebuild the row (rare).
    const fresh = render(merged);
    n.replaceWith(fresh);
    row.node = fresh;
    return true;
  }
  updateProgressBar(n.querySelector('.progress'), merged.progress, merged.counts, merged.total);
  n.querySelector('.counts').replaceChildren(...countsText(merged.counts || {}));
  n.querySelector('.eta').textContent = etaText(merged);
  n.querySelector('.pct').textContent = `${(100 * (merged.progress || 0)).toFixed(1)} %`;
  return true;
}

async function load() {
  const box = document.getElementById('sweeps');
  try {
    const tag = document.getElementById('sweeps-tag')?.value.trim() || null;
    const r = await api.sweeps(tag);
    const list = r.sweeps || [];
    rows.clear();
    if (!list.length) {
      box.replaceChildren(el('p', { class: 'hint' }, tag ? `No sweep is tagged “${tag}”.` : 'No sweeps yet: submit one with the form.'));
      return;
    }
    box.replaceChildren(...list.map((s) => {
      const node = render(s);
      rows.set(s.id, { node, summary: s });
      return node;
    }));
  } catch (e) {
    box.replaceChildren(el('p', { class: 'bad' }, `cannot load the sweeps: ${e.message}`));
  }
}

const refresh = throttle(load, 500);

function flush() {
  frame = null;
  let unknown = false;
  for (const s of pending.values()) if (!apply(s)) unknown = true;
  pending.clear();
  if (unknown) refresh();
}

export function initSweeps() {
  events.on('sweep', (s) => {
    pending.set(s.id, { ...(pending.get(s.id) || {}), ...s });
    if (!frame) frame = setTimeout(flush, 60);
  });
  events.on('open', refresh);
  document.addEventListener('sweep-submitted', refresh);
  document.getElementById('sweeps-tag')?.addEventListener('input', refresh);
  // A slow safety net for the ETA (measured throughput moves without events) and for missed events.
  setInterval(() => {
    if (!document.getElementById('view-home').hidden) refresh();
  }, 20000);
  load();
}
