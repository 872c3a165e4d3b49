// Pure functions behind the campaign views (no DOM): the "Reproduce the paper" request from the
// form, and the figures, tables and downloads of a campaign's report (GET
// /api/campaigns/{id}/report, server/API.md "Campaigns") arranged for plotting. Nothing is
// recomputed here: the means, between-seed standard errors, maxima, critical strains and
// verdicts are the server's (server/analysis/paper_claims.cpp); these functions only pick and order them.
// tests/web/test_logic.mjs runs them in node.
import { FieldError, key9, same, formatNumber } from './sweepmath.js';

// ---- the request ----------------------------------------------------------------------------

// An axis typed as text: "" → undefined (the campaign's own); "1e-3, 1e-2" → a list;
// "log 1e-6 1 13" / "linear 0 1 5" → {"log"|"linear": [a, b, n]}. Only syntax is checked here.
export function parseAxisText(field, text) {
  const s = String(text ?? '').trim();
  if (s === '') return undefined;
  const m = s.match(/^(log|linear)\b[\s:(]*(.*?)[\s)]*$/i);
  if (m) {
    const mode = m[1].toLowerCase();
    const parts = m[2].split(/[\s,;]+/).filter(Boolean);
    if (parts.length !== 3) throw new FieldError(`${field}.${mode}`, `"${mode} FROM TO POINTS" needs three numbers, got ${parts.length}`);
    const v = parts.map((p, i) => {
      const x = Number(p);
      if (!Number.isFinite(x)) throw new FieldError(`${field}.${mode}[${i}]`, `not a number: "${p}"`);
      return x;
    });
    if (!Number.isInteger(v[2])) throw new FieldError(`${field}.${mode}[2]`, `not an integer: "${parts[2]}"`);
    return { [mode]: v };
  }
  return s.split(/[\s,;]+/).filter(Boolean).map((p, i) => {
    const x = Number(p);
    if (!Number.isFinite(x)) throw new FieldError(`${field}[${i}]`, `not a number: "${p}"`);
    return x;
  });
}

// The POST /api/campaigns body from the form's texts:
//   {name, preset, seeds, n, gamma, extra}   (all strings; extra: a JSON object of further
//   request keys — parts, params, priority … — under the form's own fields)
// The form's fields win over `extra`; params merge (N from the form over extra.params.n).
// Throws FieldError naming the form's field ("seeds", "params.n", "gamma[1]", "request").
export function campaignBody(form) {
  let body = {};
  const extraText = String(form.extra ?? '').trim();
  if (extraText !== '') {
    let extra;
    try {
      extra = JSON.parse(extraText);
    } catch (e) {
      throw new FieldError('request', `not JSON: ${e.message}`);
    }
    if (extra === null || typeof extra !== 'object' || Array.isArray(extra)) throw new FieldError('request', 'must be a JSON object, e.g. {"parts": [...]}');
    body = { ...extra };
  }
  body.kind = 'paper';
  const name = String(form.name ?? '').trim();
  if (name !== '') body.name = name;
  if (form.preset) body.preset = form.preset;
  const seeds = String(form.seeds ?? '').trim();
  if (seeds !== '') {
    const k = Number(seeds);
    if (!Number.isInteger(k)) throw new FieldError('seeds', `not an integer: "${seeds}"`);
    body.seeds = k;
  }
  const n = String(form.n ?? '').trim();
  if (n !== '') {
    const v = Number(n);
    if (!Number.isFinite(v)) throw new FieldError('params.n', `not a number: "${n}"`);
    const params = body.params && typeof body.params === 'object' && !Array.isArray(body.params) ? body.params : {};
    body.params = { ...params, n: v };
  }
  const gamma = parseAxisText('gamma', form.gamma);
  if (gamma !== undefined) body.gamma = gamma;
  delete body.dry_run;
  return body;
}

// Where a server error's field goes in the campaign form: one of "name", "preset", "seeds",
// "n", "gamma", "request" (the JSON box: parts, other params, priority …) or "general".
export function campaignFieldSlot(field) {
  if (!field) return 'general';
  if (field === 'params.n' || field.startsWith('params.n.') || field.startsWith('params.n[')) return 'n';
  const head = field.match(/^[a-z_]+/i)?.[0] ?? '';
  if (head === 'name' || head === 'preset' || head === 'seeds' || head === 'gamma') return head;
  if (head === 'params' || head === 'parts' || head === 'priority' || head === 'request') return 'request';
  return 'general';
}

// ---- the report's figures -------------------------------------------------------------------

// The paper's pressures of Fig. 2 (a) and (b), in its order, and μ of Fig. 4.
export const PAPER_FIG2_PRESSURES = [2e-3, 2e-4];
export const PAPER_FIG4_MU = 1;

// "2, 3" → ["2", "3"]; "2a/2b" → ["2a", "2b"].
export function figureTokens(figure) {
  return String(figure ?? '').toLowerCase().split(/[^0-9a-z]+/).filter(Boolean);
}
const showsFigure = (part, n) => figureTokens(part.figure).some((t) => t.replace(/[a-z]+$/, '') === String(n));

const numbersOf = (v) => (Array.isArray(v) ? v.filter((x) => typeof x === 'number') : typeof v === 'number' ? [v] : []);
const uniq9 = (values) => [...new Set(values.map(key9))];
const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

export function reportPoints(report) {
  return Array.isArray(report?.points) ? report.points : [];
}

// Which pressures each figure shows, and μ of Fig. 4, from the campaign's definition (its parts'
// "figure" labels, else the parts' shapes), falling back on the paper's values and the data:
//   {fig2: [P̂ …] (descending: the paper's (a) 2e-3, (b) 2e-4), fig3: [P̂ …] (ascending), fig4Mu}
export function figureChoices(report) {
  const parts = report?.campaign?.definition?.parts;
  const points = reportPoints(report);
  const dataPressures = uniq9(points.map((p) => p.pressure).filter(isNum));
  const dataMus = uniq9(points.map((p) => p.mu).filter(isNum));
  let fig2 = [];
  let fig3 = [];
  let fig4Mu = null;
  if (Array.isArray(parts) && parts.length) {
    const labelled = parts.some((p) => figureTokens(p.figure).length);
    const pick = (n, shape) => uniq9(parts.filter((p) => (labelled ? showsFigure(p, n) : shape(p))).flatMap((p) => numbersOf(p.pressure)));
    fig2 = pick(2, (p) => numbersOf(p.mu).length > 1);
    fig3 = pick(3, (p) => numbersOf(p.mu).length > 1);
    const mus4 = uniq9(parts.filter((p) => (labelled ? showsFigure(p, 4) : numbersOf(p.pressure).length > 1)).flatMap((p) => numbersOf(p.mu)));
    if (mus4.length) fig4Mu = mus4.some((m) => same(m, PAPER_FIG4_MU)) ? PAPER_FIG4_MU : Math.max(...mus4);
  }
  if (!fig2.length) {
    fig2 = PAPER_FIG2_PRESSURES.filter((P) => dataPressures.some((q) => same(q, P)));
    if (!fig2.length) fig2 = dataPressures.length ? dataPressures : [...PAPER_FIG2_PRESSURES];
  }
  if (!fig3.length) fig3 = dataPressures;
  if (fig4Mu === null) fig4Mu = dataMus.some((m) => same(m, PAPER_FIG4_MU)) || !dataMus.length ? PAPER_FIG4_MU : Math.max(...dataMus);
  fig2.sort((a, b) => b - a);
  fig3.sort((a, b) => a - b);
  return { fig2, fig3, fig4Mu };
}

// Curves of δφ against γ0,eff from the report's points at `fix` ({pressure} or {mu}), one per
// distinct value of `by` ("mu" or "pressure"), ascending; each sorted by γ. Points without δφ,
// and with γ ≤ 0 on a log axis, are left out (counted in `dropped`). err: the between-seed
// standard error (null with fewer than two seeds: no bar).
export function deltaPhiCurves(report, fix, by, { logX = true } = {}) {
  const [fixKey, fixValue] = Object.entries(fix)[0];
  const groups = new Map();
  for (const p of reportPoints(report)) {
    if (!isNum(p[fixKey]) || !same(p[fixKey], fixValue) || !isNum(p[by])) continue;
    const k = key9(p[by]);
    if (!groups.has(k)) groups.set(k, []);
    groups.get(k).push(p);
  }
  return [...groups.entries()].sort((a, b) => a[0] - b[0]).map(([value, ps]) => {
    ps.sort((a, b) => a.gamma - b.gamma);
    const kept = ps.filter((p) => isNum(p.delta_phi) && isNum(p.gamma) && (!logX || p.gamma > 0));
    return {
      value,
      x: kept.map((p) => p.gamma),
      y: kept.map((p) => p.delta_phi),
      err: kept.map((p) => (isNum(p.delta_phi_se) ? p.delta_phi_se : null)),
      seeds: kept.map((p) => p.seeds ?? null),
      jobIds: kept.map((p) => p.job_ids || []),
      points: kept,
      dropped: ps.length - kept.length,
    };
  });
}

// Fig. 2: one panel per pressure ((a), (b), …), each with one curve per μ.
export function fig2Panels(report) {
  const { fig2 } = figureChoices(report);
  return fig2.map((pressure, i) => ({
    pressure,
    label: String.fromCharCode(97 + i),
    curves: deltaPhiCurves(report, { pressure }, 'mu'),
  }));
}

// Fig. 4: δφ(γ0,eff) at μ (1 in the paper), one curve per P̂.
export function fig4Curves(report) {
  const { fig4Mu } = figureChoices(report);
  return { mu: fig4Mu, curves: deltaPhiCurves(report, { mu: fig4Mu }, 'pressure') };
}

// Fig. 3: δφ_max(μ) from the report's delta_phi_max, one curve per P̂ of the figure. μ ≤ 0
// cannot sit on the log μ axis: those maxima are listed in `offAxis` instead.
export function fig3Curves(report, { logX = true } = {}) {
  const { fig3 } = figureChoices(report);
  const rows = Array.isArray(report?.delta_phi_max) ? report.delta_phi_max : [];
  return fig3.map((pressure) => {
    const rs = rows.filter((r) => isNum(r.pressure) && same(r.pressure, pressure) && isNum(r.mu) && isNum(r.delta_phi))
      .sort((a, b) => a.mu - b.mu);
    const on = rs.filter((r) => !logX || r.mu > 0);
    return {
      value: pressure,
      x: on.map((r) => r.mu),
      y: on.map((r) => r.delta_phi),
      err: on.map((r) => (isNum(r.delta_phi_se) ? r.delta_phi_se : null)),
      gamma: on.map((r) => r.gamma ?? null),
      complete: on.map((r) => r.complete !== false),
      seeds: on.map((r) => r.seeds ?? null),
      jobIds: on.map((r) => r.job_ids || []),
      offAxis: rs.filter((r) => logX && !(r.mu > 0)),
    };
  }).filter((c) => c.x.length || c.offAxis.length);
}

// γ_c, γ_S and γ_Y against P̂ at μ (claims 7 and 10's μ = 1 by default): {mu, gammaC, gammaS,
// gammaY, notes, slopes}.
// Each series: x = P̂, y = the strain, minus/plus = the bracket around it on the grid (γ_c's
// bracket is [the previous grid γ0,eff, γ_c]; γ_S's the two grid points around it). notes: the
// server's reason where a strain is undefined, per pressure.
// What φ_ini counts (the engine's phi_ini_region).
const PHI_INI_REGIONS = ['eq. (10): bulk + wall disks over L0 L_y', 'bulk disks over L0 L_y', 'bulk disks over the strip they reach'];

// Fig. 4: at μ = 1, δφ "takes finite value for γ0,eff > 10^-4" (claims 1 and 9).
export const PAPER_ONSET_GAMMA = 1e-4;

export function criticalStrainSeries(report, mu = PAPER_FIG4_MU) {
  const rows = (Array.isArray(report?.critical_strains) ? report.critical_strains : [])
    .filter((r) => isNum(r.mu) && same(r.mu, mu) && isNum(r.pressure) && r.pressure > 0)
    .sort((a, b) => a.pressure - b.pressure);
  const series = (value, bracket) => {
    const out = { x: [], y: [], minus: [], plus: [] };
    for (const r of rows) {
      const v = r[value];
      if (!isNum(v) || !(v > 0)) continue;
      const b = Array.isArray(r[bracket]) && r[bracket].length === 2 && r[bracket].every(isNum) ? r[bracket] : null;
      out.x.push(r.pressure);
      out.y.push(v);
      out.minus.push(b ? Math.max(0, v - Math.min(b[0], b[1])) : 0);
      out.plus.push(b ? Math.max(0, Math.max(b[0], b[1]) - v) : 0);
    }
    return out;
  };
  const notes = [];
  for (const r of rows) {
    if (!(isNum(r.gamma_c) && r.gamma_c > 0) && r.gamma_c_note) notes.push({ pressure: r.pressure, which: 'γ_c', note: r.gamma_c_note });
    if (!(isNum(r.gamma_s) && r.gamma_s > 0) && r.gamma_s_note) notes.push({ pressure: r.pressure, which: 'γ_S', note: r.gamma_s_note });
    if (!(isNum(r.gamma_y) && r.gamma_y > 0) && r.gamma_y_note) notes.push({ pressure: r.pressure, which: 'γ_Y', note: r.gamma_y_note });
  }
  const claim7 = (report?.claims || []).find((c) => c.id === 7);
  const claim9 = (report?.claims || []).find((c) => c.id === 9);
  return {
    mu, rows, gammaC: series('gamma_c', 'gamma_c_bracket'), gammaS: series('gamma_s', 'gamma_s_bracket'),
    // γ_Y, the yielding strain from the stroboscopic displacement (claim 10, issue 31).
    gammaY: series('gamma_y', 'gamma_y_bracket'), notes,
    slopes: claim7?.slopes ?? null,
    // Claim 9: where γ_c stands against the paper's onset of dilatancy at μ = 1, 1e-4 (Fig. 4).
    paperOnset: PAPER_ONSET_GAMMA, onsets: Array.isArray(claim9?.onsets) ? claim9.onsets : [],
  };
}

// The φ_ini dependence (issue 29; the report's phi_ini_dependence: the stored campaigns alike
// but for φ_ini): per (P̂, μ), δφ_max and φ0 against φ_ini with their between-seed errors
// (null where undefined), sorted by P̂ then μ; `phiInis` the φ_ini values the campaigns span.
export function phiIniCurves(report) {
  const dep = report?.phi_ini_dependence;
  const campaigns = Array.isArray(dep?.campaigns) ? dep.campaigns : [];
  const curves = (Array.isArray(dep?.curves) ? dep.curves : [])
    .filter((c) => isNum(c.pressure) && isNum(c.mu) && Array.isArray(c.points))
    .map((c) => {
      const pts = c.points.filter((p) => isNum(p.phi_ini)).slice().sort((a, b) => a.phi_ini - b.phi_ini);
      const or = (v) => (isNum(v) ? v : null);
      return {
        pressure: c.pressure, mu: c.mu, x: pts.map((p) => p.phi_ini),
        dmax: pts.map((p) => or(p.delta_phi_max)), dmaxErr: pts.map((p) => or(p.delta_phi_max_se)),
        phi0: pts.map((p) => or(p.phi0)), phi0Err: pts.map((p) => or(p.phi0_se)),
        gamma: pts.map((p) => or(p.gamma)), campaignIds: pts.map((p) => p.campaign_id), seeds: pts.map((p) => p.seeds ?? 0),
      };
    })
    .sort((a, b) => a.pressure - b.pressure || a.mu - b.mu);
  return { phiInis: uniq9(campaigns.map((c) => c.phi_ini).filter(isNum)).sort((a, b) => a - b), campaigns, curves };
}

// Every value of an axis ("pressure", "mu", "gamma") in the campaign's definition, else in its
// points: the grid the figures' axes span, so they hold still while results arrive.
export function gridValues(report, key) {
  const parts = report?.campaign?.definition?.parts;
  const fromParts = Array.isArray(parts) ? parts.flatMap((p) => numbersOf(p[key])) : [];
  const values = fromParts.length ? fromParts : reportPoints(report).map((p) => p[key]).filter(isNum);
  return uniq9(values).sort((a, b) => a - b);
}

// A plotly log axis range (log10 units) around the positive values, padded; null without any.
export function logRange(values) {
  const v = values.filter((x) => isNum(x) && x > 0);
  if (!v.length) return null;
  const lo = Math.log10(Math.min(...v));
  const hi = Math.log10(Math.max(...v));
  const pad = Math.max(0.15 * (hi - lo), 0.2);
  return [lo - pad, hi + pad];
}

// A stable colour index per value over every value the report has (so μ = 0.4 is the same
// colour in both panels of Fig. 2).
export function colourIndex(values) {
  const sorted = uniq9(values.filter(isNum)).sort((a, b) => a - b);
  return (v) => Math.max(0, sorted.findIndex((x) => same(x, v)));
}

// ---- the claims table, the fidelity, the cost ----------------------------------------------

export const VERDICTS = ['holds', 'fails', 'not enough data'];
export const verdictClass = (v) => (v === 'holds' ? 'verdict-holds' : v === 'fails' ? 'verdict-fails' : 'verdict-undecided');

// The claims in id order, with the fields the table shows.
export function claimRows(report) {
  const claims = Array.isArray(report?.claims) ? [...report.claims] : [];
  claims.sort((a, b) => (a.id ?? 0) - (b.id ?? 0));
  return claims.map((c) => ({
    id: c.id,
    statement: c.statement ?? '',
    verdict: c.verdict ?? 'not enough data',
    verdictClass: verdictClass(c.verdict),
    test: c.test ?? '',
    reason: c.reason ?? '',
    checks: Array.isArray(c.checks) ? c.checks : [],
    evidence: Array.isArray(c.evidence) ? c.evidence : [],
    parts: Array.isArray(c.parts) ? c.parts : [],
    slopes: c.slopes ?? null,
  }));
}

export function verdictCounts(report) {
  const out = { holds: 0, fails: 0, 'not enough data': 0 };
  for (const c of claimRows(report)) out[VERDICTS.includes(c.verdict) ? c.verdict : 'not enough data']++;
  return out;
}

const friction = (v) => (v === 0 ? 'frictionless (0)' : v === 1 ? 'with the contacts\' μ (1)' : formatNumber(v));

// [label, text] rows of the fidelity the campaign ran at.
export function fidelityRows(report) {
  const f = report?.fidelity || {};
  const fmt = (v) => (v === null || v === undefined ? '—' : typeof v === 'number' ? formatNumber(v, 6) : String(v));
  const cycles = f.transient_cycles === undefined && f.measured_cycles === undefined
    ? '—' : `${fmt(f.transient_cycles)} transient + ${fmt(f.measured_cycles)} measured`;
  return [
    ['preset', fmt(f.preset)],
    ['N (bulk disks)', fmt(f.n)],
    ['Ω/2π', fmt(f.frequency)],
    ['Δt', fmt(f.dt)],
    ['cycles', cycles],
    ['seeds', fmt(f.seeds)],
    ['φ_ini', fmt(f.phi_ini) + (isNum(f.phi_ini_region) ? ` (${PHI_INI_REGIONS[f.phi_ini_region] ?? f.phi_ini_region})` : '')],
    ['friction while growing', f.growth_friction === undefined ? '—' : friction(f.growth_friction)],
    ['friction while relaxing under P', f.relax_friction === undefined ? '—' : friction(f.relax_friction)],
    ['relaxation, at least', f.relax_min_steps === undefined ? '—' : `${fmt(f.relax_min_steps)} steps`],
    ['dashpots see', f.damping_velocity === undefined ? '—' : f.damping_velocity === 1 ? 'the stored v (plain symplectic Euler)' : 'v + (Δt/2) a'],
    ['a sliding contact', f.slip_rule === undefined ? '—' : f.slip_rule === 1 ? 'force capped, spring kept (eq. (9) literally)' : 'spring reset to the Coulomb limit'],
    ['pressure applied', f.pressure_ramp_steps === undefined ? '—' : f.pressure_ramp_steps > 0 ? `rising linearly over ${fmt(f.pressure_ramp_steps)} steps` : 'in full at once'],
    ['the walls\' damping ξ_d', fmt(f.wall_damping)],
    ['contact law', f.normal_law === undefined || f.normal_law === null ? '—' : f.normal_law === 1
      ? `Hertz–Mindlin (E ${fmt(f.youngs_modulus)}, ν ${fmt(f.poisson_ratio)}, η_n0 ${fmt(f.hertz_damping)}, x_γ ${fmt(f.hertz_x_gamma)})`
      : 'linear spring-dashpot, eq. (8)–(9)'],
  ];
}

// What the campaign cost: results, CPU hours (one core) and wall hours.
export function costSummary(report) {
  const c = report?.cost || {};
  const hours = (s) => (isNum(s) ? s / 3600 : null);
  return { results: c.results ?? null, cpuHours: hours(c.cpu_s), wallHours: hours(c.wall_s), cpuSeconds: c.cpu_s ?? null, wallSeconds: c.wall_s ?? null };
}

export function formatHours(h) {
  if (!isNum(h)) return '—';
  if (h < 0.01) return `${(h * 3600).toFixed(h * 3600 < 10 ? 1 : 0)} s`;
  return `${h < 10 ? h.toFixed(2) : h.toFixed(1)} h`;
}

// ---- the HTML download -------------------------------------------------------------------

// Text for <script type="application/json">: the report verbatim unless it holds a sequence that
// would end or re-open the script element ("</script", "<script", "<!--"); then only the "<" of
// those becomes \u003c (JSON strings are the only place "<" can be, so the JSON is equal).
export function scriptSafeJson(text) {
  const re = /<(?=\/script|script|!--)/gi;
  if (!re.test(text)) return { text, escaped: false };
  return { text: text.replace(re, '\\u003c'), escaped: true };
}

export function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
}

// Plotly.toImage's SVG data URL → the SVG markup, scalable: a viewBox of its size, width 100 %.
export function scalableSvg(dataUrl) {
  const comma = dataUrl.indexOf(',');
  const head = dataUrl.slice(0, comma);
  const body = dataUrl.slice(comma + 1);
  let svg = /;base64$/.test(head) ? atobUtf8(body) : decodeURIComponent(body);
  const open = svg.match(/<svg\b[^>]*>/);
  if (!open) return svg;
  let tag = open[0];
  const w = Number(tag.match(/\swidth="([\d.]+)"/)?.[1]);
  const h = Number(tag.match(/\sheight="([\d.]+)"/)?.[1]);
  if (w > 0 && h > 0) {
    if (!/\sviewBox=/.test(tag)) tag = tag.replace(/^<svg\b/, `<svg viewBox="0 0 ${w} ${h}"`);
    tag = tag.replace(/\swidth="[\d.]+"/, ' width="100%"').replace(/\sheight="[\d.]+"/, '');
    tag = tag.replace(/^<svg\b/, '<svg preserveAspectRatio="xMidYMid meet"');
  }
  svg = svg.replace(open[0], tag);
  return svg;
}

function atobUtf8(b64) {
  const bin = typeof atob === 'function' ? atob(b64) : Buffer.from(b64, 'base64').toString('binary');
  const bytes = Uint8Array.from(bin, (c) => c.charCodeAt(0));
  return new TextDecoder().decode(bytes);
}

export { formatNumber };
