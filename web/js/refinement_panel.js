// The "Refinement" card of an adaptive sweep's view (#/sweeps/ID, a sweep with a goal, issue
// 18): the goal, the state and why, CPU spent against the budget, the curves' γ_c and peak, and
// the rounds newest first with every decision's reason. Live: sweep_view calls
// refreshRefinement on this sweep's events (GET /api/sweeps/{id}/refinement at most every 2 s).
import { api } from './api.js';
import { el, badge, kvTable, num, formatTime, throttle } from './dom.js';
import { goalRows, spentSummary, outcomeText, roundItems, curveRows } from './refinement_math.js';

const $ = (id) => document.getElementById(id);
// open: round → the user's choice; poll: the safety net's timer while the sweep refines.
const panel = { id: null, data: null, seq: 0, open: new Map(), poll: null };
const kMaxDecisionsShown = 200;
// While refining, a look every 5 s besides the events: the planning between two rounds (or the
// stop) need not come with a job's change.
const kPollMs = 5000;

function spentBlock(r) {
  const s = spentSummary(r.spent_cpu_s, r.budget_cpu_s);
  const out = [el('span', { class: 'refinement-spent-text' }, s.text)];
  if (s.fraction !== null) {
    const bar = el('div', { class: 'progress refinement-budget', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 1,
      'aria-valuenow': String(s.fraction), title: s.text },
    el('span', { class: `seg ${s.over ? 'seg-failed' : 'seg-running'}`, style: `width: ${(100 * s.fraction).toFixed(2)}%` }));
    out.unshift(bar);
  }
  return el('div', { class: 'refinement-spent' }, ...out);
}

function curvesTable(r) {
  const rows = curveRows(r);
  if (!rows.length) return el('p', { class: 'hint' }, 'no curves yet');
  const flag = (ok) => el('span', { class: ok ? 'resolved' : 'hint' }, ok ? ' ✓' : ' (not resolved)');
  // A value with its bracket and whether it is resolved (the note as its tooltip), or the note.
  const cell = (cls, value, ok, note) => (value === null
    ? el('td', { class: `${cls} hint wrap-cell` }, note || '—')
    : el('td', { class: cls, title: note || null }, value, flag(ok)));
  return el('table', { class: 'table compact refinement-curves' },
    el('thead', {}, el('tr', {}, ...['P̂', 'μ', 'γ points', 'γ_c [bracket]', 'γ of δφ_max [bracket]', 'δφ_max'].map((h) => el('th', {}, h)))),
    el('tbody', {}, rows.map((c) => el('tr', { dataset: { pressure: c.pressure, mu: c.mu } },
      el('td', {}, num(c.pressure)), el('td', {}, num(c.mu)), el('td', {}, c.points === null ? '—' : String(c.points)),
      cell('curve-gamma-c', c.gammaC, c.gammaCResolved, c.gammaCNote),
      cell('curve-peak', c.peak, c.peakResolved, c.peakNote),
      el('td', {}, c.deltaPhiMax)))));
}

function roundsList(r) {
  const items = roundItems(r);
  if (!items.length) return el('p', { class: 'hint' }, 'no rounds yet');
  return el('ul', { class: 'refinement-rounds' }, items.map((it) => {
    const shown = it.decisions.slice(0, kMaxDecisionsShown);
    const details = el('details', { class: 'round-details' },
      el('summary', {},
        el('span', { class: 'round-head' }, it.head), ' ',
        it.outcome ? el('span', { class: `badge outcome-${it.outcome}` }, it.outcome) : null, ' ',
        el('span', { class: 'round-reason' }, it.reason),
        it.plannedAt !== null ? el('span', { class: 'hint' }, ` · planned ${formatTime(it.plannedAt)}`) : null),
      shown.length ? el('ul', { class: 'decisions' }, shown.map((d) => el('li', { class: 'decision', dataset: { kind: d.kind ?? '' } },
        d.kind ? el('span', { class: 'decision-kind' }, d.kind) : null, ' ', el('span', { class: 'decision-reason' }, d.text))))
        : it.outcome === 'batch' ? el('p', { class: 'hint' }, 'no decisions') : null,
      it.decisions.length > shown.length ? el('p', { class: 'hint' }, `… and ${it.decisions.length - shown.length} more`) : null);
    // Open as roundItems says unless the user chose otherwise (setting `open` here fires a
    // toggle too: only a change from the default is a choice).
    const byDefault = it.open;
    details.open = panel.open.has(it.round) ? panel.open.get(it.round) : byDefault;
    details.addEventListener('toggle', () => {
      if (details.open === byDefault) panel.open.delete(it.round);
      else panel.open.set(it.round, details.open);
    });
    return el('li', { class: 'round', dataset: { round: it.round, outcome: it.outcome ?? '' } }, details);
  }));
}

function render() {
  const r = panel.data;
  const box = $('refinement');
  if (!r) return;
  const rounds = Array.isArray(r.rounds) ? r.rounds : [];
  const latest = rounds.reduce((m, x) => Math.max(m, x.round ?? 0), 0);
  Object.assign(box.dataset, { state: r.state ?? '', outcome: r.outcome ?? '', rounds: String(rounds.length), round: String(latest) });
  $('refinement-state').replaceChildren(badge(r.state ?? 'unknown'), r.outcome ? el('span', { class: `badge outcome-${r.outcome}` }, r.outcome) : '');
  box.replaceChildren(
    el('p', { class: 'refinement-status' },
      el('strong', {}, r.state === 'stopped' ? `Stopped: ${outcomeText(r.outcome)}.` : `Refining (round ${latest}): ${outcomeText(r.outcome)}.`), ' ',
      el('span', { class: 'refinement-reason' }, r.reason || '')),
    el('div', { class: 'columns' },
      el('div', {}, el('h3', {}, 'Goal'), kvTable(goalRows(r.goal))),
      el('div', { class: 'grow' }, el('h3', {}, 'CPU spent'), spentBlock(r),
        el('h3', {}, 'Curves'), curvesTable(r))),
    el('h3', {}, `Rounds (${rounds.length}), newest first`),
    roundsList(r));
}

async function load() {
  const id = panel.id;
  if (id === null) return;
  const seq = ++panel.seq;
  try {
    const r = await api.refinement(id);
    if (seq !== panel.seq || id !== panel.id) return;
    panel.data = r;
    $('refinement-card').hidden = false;
    render();
    clearTimeout(panel.poll);
    panel.poll = r.state === 'stopped' ? null : setTimeout(() => {
      if (panel.id === id && !$('view-sweep').hidden) refreshRefinement();
    }, kPollMs);
  } catch (e) {
    if (seq !== panel.seq || id !== panel.id) return;
    if (e.status === 404) {
      $('refinement-card').hidden = true;
      return;
    }
    $('refinement-card').hidden = false;
    $('refinement').replaceChildren(el('p', { class: 'bad' }, `cannot load the refinement: ${e.message}`));
  }
}

// At most every 2 s, the last call winning.
export const refreshRefinement = throttle(load, 2000);

// Shows the card for sweep `id` (a sweep with a goal): at once for a new sweep, else throttled.
export function showRefinement(id) {
  if (panel.id !== id) {
    panel.id = id;
    panel.data = null;
    panel.open.clear();
    $('refinement').replaceChildren(el('p', { class: 'hint' }, 'loading…'));
    $('refinement-state').replaceChildren();
    delete $('refinement').dataset.state;
    load();
    return;
  }
  refreshRefinement();
}

export function hideRefinement() {
  clearTimeout(panel.poll);
  panel.poll = null;
  panel.id = null;
  panel.data = null;
  ++panel.seq;
  $('refinement-card').hidden = true;
}
