// Pure functions behind an adaptive sweep's page parts (issue 18; no DOM): the refinement
// panel's text (GET /api/sweeps/{id}/refinement) and the phase diagram's boundary γ_c(μ) from
// its curves. Every number is the server's (server/refinement.*); nothing is recomputed here.
// tests/web/test_logic.mjs runs them in node.
import { formatNumber, same } from './sweepmath.js';

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
const validBracket = (b) => Array.isArray(b) && b.length === 2 && b.every((v) => isNum(v) && v > 0);

// Whether a sweep summary (GET /api/sweeps/{id}, or an entry of GET /api/sweeps) has a goal.
export const hasGoal = (s) => !!(s && (s.refinement || s.spec?.goal));

// A sweep's job total from its counts: the "sweep" events carry the counts but not the total,
// and a refining sweep's total grows with each round.
export function countsTotal(counts) {
  return Object.values(counts || {}).reduce((a, v) => a + (isNum(v) ? v : 0), 0);
}

// The goal as [label, text] rows, the unset ones said so.
export function goalRows(goal) {
  const g = goal || {};
  const unset = (v) => v === null || v === undefined;
  return [
    ['δφ error target', unset(g.delta_phi_error) ? 'none (no seeds added)' : `${formatNumber(g.delta_phi_error)} (between-seed standard error)`],
    ['γ resolution', unset(g.gamma_resolution) ? 'none (no γ inserted)' : `× ${formatNumber(g.gamma_resolution)} in γ0,eff`],
    ['budget', unset(g.budget_cpu_s) ? 'none' : `${formatNumber(g.budget_cpu_s)} CPU s`],
    ['seeds at most', unset(g.max_seeds) ? '—' : String(g.max_seeds)],
    ['significance', unset(g.z) ? '—' : `${formatNumber(g.z)} σ`],
    ['rounds at most', unset(g.max_rounds) ? '—' : String(g.max_rounds)],
  ];
}

// "812 of 20000 CPU s (4.1 %)", or "812 CPU s (no budget)"; fraction: spent/budget in [0, 1],
// null without a budget.
export function spentSummary(spent, budget) {
  const s = isNum(spent) ? spent : 0;
  const shown = formatNumber(Number(s.toFixed(s < 10 ? 2 : s < 1000 ? 1 : 0)));
  if (!(isNum(budget) && budget > 0)) return { text: `${shown} CPU s (no budget)`, fraction: null };
  const f = s / budget;
  return { text: `${shown} of ${formatNumber(budget)} CPU s (${(100 * f).toFixed(1)} %)`, fraction: Math.max(0, Math.min(1, f)), over: f > 1 };
}

// What a stopped refinement's outcome means, for people.
const OUTCOMES = {
  batch: 'a batch is running',
  goal: 'the goal is reached',
  budget: 'the budget is spent',
  cap: 'a cap was reached (rounds or seeds)',
  cancelled: 'the sweep was cancelled',
};
export const outcomeText = (o) => OUTCOMES[o] ?? (o ? String(o) : '—');

// One decision's line: the server's reason, else what it did.
export function decisionText(d) {
  if (d && typeof d.reason === 'string' && d.reason) return d.reason;
  const where = [isNum(d?.pressure) ? `P̂ ${formatNumber(d.pressure)}` : null, isNum(d?.mu) ? `μ ${formatNumber(d.mu)}` : null,
    isNum(d?.gamma) ? `γ ${formatNumber(d.gamma)}` : null].filter(Boolean).join(', ');
  return `${d?.kind ?? 'decision'}${where ? ` at ${where}` : ''}${isNum(d?.jobs) ? `: ${d.jobs} job${d.jobs === 1 ? '' : 's'}` : ''}`;
}

// The rounds, newest first, each with its head line and its decisions' lines. A round's
// spent_cpu_s is the sweep's spending when it was planned (so 0 for the grid); the last round
// of a stopped refinement adds no jobs, its outcome says why. open: shown unfolded at first —
// the newest round, and the newest that decided something when that is another.
export function roundItems(refinement) {
  const rounds = Array.isArray(refinement?.rounds) ? refinement.rounds.slice() : [];
  rounds.sort((a, b) => (b.round ?? 0) - (a.round ?? 0));
  const withDecisions = rounds.find((r) => Array.isArray(r.decisions) && r.decisions.length);
  return rounds.map((r, i) => {
    const decisions = Array.isArray(r.decisions) ? r.decisions : [];
    const parts = [];
    if (r.jobs > 0) {
      parts.push(`${r.jobs} job${r.jobs === 1 ? '' : 's'}`);
      if (isNum(r.estimated_cpu_s)) parts.push(`estimated ${formatNumber(r.estimated_cpu_s, 3)} CPU s`);
    } else {
      parts.push('no jobs');
    }
    if (isNum(r.spent_cpu_s) && r.spent_cpu_s > 0) parts.push(`planned after ${formatNumber(r.spent_cpu_s, 3)} CPU s spent`);
    return {
      round: r.round ?? 0,
      head: `Round ${r.round ?? 0} · ${parts.join(' · ')}`,
      outcome: r.outcome ?? null,
      reason: r.reason ?? '',
      plannedAt: isNum(r.planned_at) ? r.planned_at : null,
      decisions: decisions.map((d) => ({ kind: d.kind ?? null, text: decisionText(d) })),
      open: i === 0 || r === withDecisions,
    };
  });
}

const bracketText = (b) => (validBracket(b) ? `[${formatNumber(b[0], 3)}, ${formatNumber(b[1], 3)}]` : '');

// The curves as table rows, by P̂ then μ: γ_c with its bracket and whether it is resolved, the
// γ of δφ_max likewise, δφ_max ± its standard error; where one is undefined, the server's note
// says why (gammaC / peak: null then).
export function curveRows(refinement) {
  const curves = Array.isArray(refinement?.curves) ? refinement.curves.slice() : [];
  curves.sort((a, b) => a.pressure - b.pressure || a.mu - b.mu);
  return curves.map((c) => ({
    pressure: c.pressure,
    mu: c.mu,
    points: c.points ?? null,
    gammaC: isNum(c.gamma_c) ? `${formatNumber(c.gamma_c, 3)} ${bracketText(c.gamma_c_bracket)}`.trim() : null,
    gammaCResolved: c.gamma_c_resolved === true,
    gammaCNote: c.gamma_c_note || '',
    peak: isNum(c.peak_gamma) ? `${formatNumber(c.peak_gamma, 3)} ${bracketText(c.peak_bracket)}`.trim() : null,
    peakResolved: c.peak_resolved === true,
    peakNote: c.peak_note || '',
    deltaPhiMax: isNum(c.delta_phi_max)
      ? `${formatNumber(c.delta_phi_max, 3)}${isNum(c.delta_phi_max_se) ? ` ± ${formatNumber(c.delta_phi_max_se, 2)}` : ''}` : '—',
  }));
}

// The phase diagram's boundary at one P̂ (x = γ0,eff, y = μ, sorted by μ), from the curves:
//   gammaC: {x, y, minus, plus, resolved, text} — γ_c and its bracket as asymmetric horizontal
//     error bars (minus = γ_c − lo, plus = hi − γ_c);
//   band: {x, y} — the closed polygon between the brackets' lo and hi lines (lo in μ order,
//     then hi back), for a filled region; null with fewer than two μ;
//   peak: {x, y, minus, plus, resolved, text} — the γ of δφ_max likewise;
//   notes: why a μ has no γ_c (the server's gamma_c_note), and μ ≤ 0 left off a log μ axis.
export function boundarySeries(curves, pressure, { logMu = false } = {}) {
  const at = (Array.isArray(curves) ? curves : [])
    .filter((c) => isNum(c.pressure) && same(c.pressure, pressure) && isNum(c.mu))
    .sort((a, b) => a.mu - b.mu);
  const notes = [];
  const series = (value, bracket, resolvedKey, label) => {
    const out = { x: [], y: [], minus: [], plus: [], lo: [], hi: [], resolved: [], text: [] };
    for (const c of at) {
      const v = c[value];
      if (!isNum(v) || !(v > 0)) continue;
      if (logMu && !(c.mu > 0)) continue;
      const b = validBracket(c[bracket]) ? [Math.min(...c[bracket]), Math.max(...c[bracket])] : null;
      out.x.push(v);
      out.y.push(c.mu);
      out.lo.push(b ? b[0] : v);
      out.hi.push(b ? b[1] : v);
      out.minus.push(b ? Math.max(0, v - b[0]) : 0);
      out.plus.push(b ? Math.max(0, b[1] - v) : 0);
      out.resolved.push(c[resolvedKey] === true);
      out.text.push(`${label} ${formatNumber(v, 3)} at μ ${formatNumber(c.mu)}${b ? `<br>between ${formatNumber(b[0], 3)} and ${formatNumber(b[1], 3)}` : ''}` +
        `<br>${c[resolvedKey] === true ? 'resolved to the goal' : 'not yet resolved'}`);
    }
    return out;
  };
  const gammaC = series('gamma_c', 'gamma_c_bracket', 'gamma_c_resolved', 'γ_c');
  const peak = series('peak_gamma', 'peak_bracket', 'peak_resolved', 'γ of δφ_max');
  for (const c of at) {
    if (logMu && !(c.mu > 0)) {
      notes.push(`μ = ${formatNumber(c.mu)} not on the log μ axis`);
      continue;
    }
    if (!(isNum(c.gamma_c) && c.gamma_c > 0)) notes.push(`no γ_c at μ = ${formatNumber(c.mu)}${c.gamma_c_note ? ` (${c.gamma_c_note})` : ''}`);
  }
  const band = gammaC.x.length >= 2
    ? { x: [...gammaC.lo, ...gammaC.hi.slice().reverse()], y: [...gammaC.y, ...gammaC.y.slice().reverse()] }
    : null;
  return { gammaC, band, peak, notes };
}
