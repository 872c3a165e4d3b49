// The campaigns (#/campaigns): GET /api/campaigns, each a link to its report, live progress.
import { api } from './api.js';
import { events } from './events.js';
import { el, badge, progressBar, updateProgressBar, formatTime, throttle } from './dom.js';

const $ = (id) => document.getElementById(id);
const rows = new Map(); // id → {tr, summary}

function seedsText(d) {
  if (Array.isArray(d?.seeds)) return String(d.seeds.length);
  return d?.seeds === undefined ? '—' : String(d.seeds);
}

function row(s) {
  const d = s.spec?.campaign || {};
  return el('tr', { dataset: { campaignId: s.id } },
    el('td', {}, el('a', { href: `#/campaigns/${s.id}`, class: 'campaign-link' }, `#${s.id} ${s.name ?? s.spec?.name ?? ''}`)),
    el('td', { class: 'c-state' }, badge(s.state)),
    el('td', {}, d.preset ?? '—'),
    el('td', {}, seedsText(d)),
    el('td', { class: 'c-jobs' }, `${s.counts?.done ?? 0}/${s.total}${s.reused ? ` (${s.reused} reused)` : ''}`),
    el('td', { class: 'c-progress' }, progressBar(s.progress, s.counts, s.total)),
    el('td', {}, formatTime(s.created_at)),
    el('td', {}, el('a', { href: `#/campaigns/${s.id}`, class: 'button small ghost' }, 'report')));
}

async function load() {
  const body = $('campaigns-table').tBodies[0];
  const status = $('campaigns-status');
  try {
    const r = await api.campaigns();
    const list = r.campaigns || [];
    rows.clear();
    body.replaceChildren(...list.map((s) => {
      const tr = row(s);
      rows.set(s.id, { tr, summary: s });
      return tr;
    }));
    status.textContent = list.length ? '' : 'No campaigns yet: "Reproduce the paper" on the Sweeps page starts one.';
  } catch (e) {
    status.textContent = e.status === 404 ? `the server has no /api/campaigns (${e.message})` : `cannot load the campaigns: ${e.message}`;
    status.classList.add('bad');
  }
}

const refresh = throttle(load, 1000);

export function showCampaigns() {
  load();
}

export function initCampaigns() {
  events.on('sweep', (s) => {
    if ($('view-campaigns').hidden) return;
    const r = rows.get(s.id);
    if (!r) return; // a plain sweep, or a new campaign: the list is refetched on submission
    const merged = { ...r.summary, ...s };
    if (merged.state !== r.summary.state) {
      r.summary = merged;
      refresh();
      return;
    }
    r.summary = merged;
    updateProgressBar(r.tr.querySelector('.progress'), merged.progress, merged.counts, merged.total);
    r.tr.querySelector('.c-jobs').textContent = `${merged.counts?.done ?? 0}/${merged.total}${merged.reused ? ` (${merged.reused} reused)` : ''}`;
  });
  events.on('open', () => {
    if (!$('view-campaigns').hidden) refresh();
  });
  document.addEventListener('sweep-submitted', () => {
    if (!$('view-campaigns').hidden) refresh();
  });
}
