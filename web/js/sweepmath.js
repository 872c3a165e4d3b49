// Pure functions behind the page (no DOM): the sweep form's axes, the job count, the cost
// estimate, and the figures' data from GET /api/results/aggregate. tests/web/test_logic.mjs
// runs them in node.

export class FieldError extends Error {
  constructor(field, message) {
    super(`${field}: ${message}`);
    this.field = field;
  }
}

// "2e-3, 2e-4 1e-5" → [0.002, 0.0002, 0.00001]; throws FieldError naming the bad element.
export function parseList(field, text) {
  const parts = String(text).split(/[\s,;]+/).filter((s) => s !== '');
  return parts.map((s, i) => {
    const v = Number(s);
    if (!Number.isFinite(v)) throw new FieldError(`${field}[${i}]`, `not a number: "${s}"`);
    return v;
  });
}

function parseNumber(field, text) {
  const s = String(text).trim();
  if (s === '') throw new FieldError(field, 'missing');
  const v = Number(s);
  if (!Number.isFinite(v)) throw new FieldError(field, `not a number: "${s}"`);
  return v;
}

function parseCount(field, text) {
  const v = parseNumber(field, text);
  if (!Number.isInteger(v)) throw new FieldError(field, `not an integer: "${String(text).trim()}"`);
  return v;
}

// An axis as the form holds it: {mode: "list" | "linear" | "log", list: "…", from, to, n}.
// Returns the request's value (an array, {"log": [a, b, n]} or {"linear": [a, b, n]}) or
// undefined for an empty list (the preset's value). Only syntax is checked here: ranges are the
// server's to judge, and its errors come back naming the field.
export function axisSpec(name, axis) {
  if (axis.mode === 'list') {
    const values = parseList(name, axis.list ?? '');
    return values.length ? values : undefined;
  }
  if (axis.mode !== 'linear' && axis.mode !== 'log') throw new FieldError(name, `unknown mode ${axis.mode}`);
  const field = `${name}.${axis.mode}`;
  return { [axis.mode]: [parseNumber(`${field}[0]`, axis.from), parseNumber(`${field}[1]`, axis.to), parseCount(`${field}[2]`, axis.n)] };
}

// The values an axis spec expands to, as the server does (ends exact, the points between
// rounded to 12 significant digits, duplicates dropped).
export function axisValues(spec, fallback) {
  if (spec === undefined) return fallback === undefined ? [] : [fallback];
  if (Array.isArray(spec)) return [...new Set(spec)];
  const linear = 'linear' in spec;
  const [a, b, n] = linear ? spec.linear : spec.log;
  if (!(n >= 1)) return [];
  const out = [];
  for (let k = 0; k < n; ++k) {
    if (k === 0) out.push(a);
    else if (k === n - 1) out.push(b);
    else if (linear) out.push(Number((a + ((b - a) * k) / (n - 1)).toPrecision(12)));
    else out.push(Number(Math.exp(Math.log(a) + ((Math.log(b) - Math.log(a)) * k) / (n - 1)).toPrecision(12)));
  }
  return [...new Set(out)];
}

// Seeds as the form holds them: {mode: "count" | "list", text}.
export function seedsSpec(seeds) {
  if (seeds.mode === 'list') {
    const values = parseList('seeds', seeds.text ?? '');
    return values.length ? values : undefined;
  }
  if (String(seeds.text ?? '').trim() === '') return undefined;
  return parseCount('seeds', seeds.text);
}

export function seedCount(spec) {
  if (spec === undefined) return 1;
  if (Array.isArray(spec)) return new Set(spec).size;
  return Math.max(0, spec);
}

// Param overrides: {key: "text"} → {key: number} for the non-empty ones.
// Parameters that name one of a list (the engine's ParamSpec choices): given by name or value;
// the server checks the name and lists the allowed ones when it is none of them.
export const CHOICE_PARAMS = new Set(['normal_law']);

export function paramsSpec(texts) {
  const out = {};
  for (const [k, t] of Object.entries(texts)) {
    const text = String(t ?? '').trim();
    if (text === '') continue;
    out[k] = CHOICE_PARAMS.has(k) && /^[A-Za-z_]+$/.test(text) ? text : parseNumber(`params.${k}`, t);
  }
  return out;
}

// CPU ns per estimated particle-step on one core, with and without friction: the cost model's
// constants (engine/include/dilatancy/cost_model.hpp, fitted by the accuracy–cost study);
// keep the two equal.
export const NS_PER_PARTICLE_STEP = 12.5;
export const NS_PER_PARTICLE_STEP_FRICTIONLESS = 11;
// The relaxation under P runs windows of 1e4 steps until two agree; the engine's own progress
// estimate expects 20 windows (engine/src/protocol_run.cpp).
export const RELAXATION_STEPS_ESTIMATE = 2e5;

// Estimated steps and seconds of one job with these (complete) parameters: the model.
export function jobCost(p) {
  const relax = Math.min(p.relax_max_steps ?? Infinity, Math.max(RELAXATION_STEPS_ESTIMATE, p.relax_min_steps ?? 0));
  const shear = ((p.transient_cycles ?? 0) + (p.measured_cycles ?? 0)) / ((p.frequency ?? NaN) * (p.dt ?? NaN));
  const steps = 1.25 * (p.growth_steps ?? 0) + relax + shear;
  const particleSteps = (p.n ?? 0) * steps;
  const ns = (p.mu ?? 1) > 0 ? NS_PER_PARTICLE_STEP : NS_PER_PARTICLE_STEP_FRICTIONLESS;
  return { steps, particleSteps, seconds: particleSteps * ns * 1e-9, measured: false };
}

// The server's estimate_cost (cost_model.cpp): a preset's measured CPU seconds per job where
// every parameter but pressure, gamma, mu and seed is the preset's and μ > 0, else the model.
export function presetJobCost(preset, params) {
  const model = jobCost(params);
  if (!preset || !(preset.seconds_per_job > 0) || !((params.mu ?? 1) > 0)) return model;
  for (const [k, v] of Object.entries(preset.params || {})) {
    if (k === 'pressure' || k === 'gamma' || k === 'mu' || k === 'seed') continue;
    if (params[k] !== v) return model;
  }
  return { ...model, seconds: preset.seconds_per_job, measured: true };
}

// The whole estimate for a sweep: jobs × seconds per job ÷ workers (CPU seconds, and wall
// seconds on `workers` workers). `preset`: the chosen preset, whose measured cost is used when
// the sweep keeps its cost-relevant parameters.
export function sweepEstimate({ jobs, params, workers, preset }) {
  const one = presetJobCost(preset, params);
  const cpu = jobs * one.seconds;
  const w = Math.max(0, Math.floor(workers || 0));
  // A job runs on one core: wall time is at least one job's time.
  const wall = w > 0 ? Math.max(one.seconds, cpu / w) : null;
  return { jobs, perJob: one, cpuSeconds: cpu, wallSeconds: wall, workers: w };
}

// ---- the accuracy–cost study (GET /api/sweeps/{id}/study) ----------------------------------

const KNOB_LABELS = {
  dt: 'dt', frequency: 'Ω/2π', n: 'N', transient_cycles: 'transient cycles',
  measured_cycles: 'measured cycles', seeds: 'seeds',
};
export const knobLabel = (k) => KNOB_LABELS[k] ?? k;

// The accuracy–cost plot's data at one reference point: one curve per knob (error of δφ
// against CPU seconds of the setting, ordered by cost; the knob's reference, with no error,
// left out as log axes cannot show 0), error bars the combined standard error; and the
// presets as markers (the reference preset at its own standard error, marked so). The errors
// are the server's (server/study_analysis.cpp); nothing is recomputed here.
export function studyTraces(study, reference) {
  const pts = (study.points || []).filter((p) => p.reference === reference);
  const knobs = new Map();
  for (const p of pts) {
    if (p.knob === 'preset') continue;
    if (!knobs.has(p.knob)) knobs.set(p.knob, []);
    if (p.error !== null && p.error > 0 && p.cpu_s !== null && p.cpu_s > 0) knobs.get(p.knob).push(p);
  }
  const curves = [...knobs.entries()].map(([knob, ps]) => {
    ps.sort((a, b) => a.cpu_s - b.cpu_s);
    return {
      knob,
      label: knobLabel(knob),
      x: ps.map((p) => p.cpu_s),
      y: ps.map((p) => p.error),
      err: ps.map((p) => p.combined_se),
      values: ps.map((p) => p.value),
      significant: ps.map((p) => p.significant === true),
    };
  });
  const presets = pts
    .filter((p) => p.knob === 'preset' && p.cpu_s !== null && p.cpu_s > 0)
    .map((p) => ({
      name: p.preset,
      x: p.cpu_s,
      y: p.is_reference ? p.delta_phi_se : p.error,
      err: p.is_reference ? null : p.combined_se,
      isReference: p.is_reference,
    }))
    .filter((p) => p.y !== null && p.y > 0);
  return { curves, presets };
}

export function formatDuration(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return '—';
  if (s < 1) return `${(s * 1000).toFixed(0)} ms`;
  if (s < 90) return `${s.toFixed(s < 10 ? 1 : 0)} s`;
  if (s < 5400) return `${(s / 60).toFixed(1)} min`;
  if (s < 172800) return `${(s / 3600).toFixed(1)} h`;
  return `${(s / 86400).toFixed(1)} d`;
}

export function formatNumber(v, digits = 4) {
  if (v === null || v === undefined) return '—';
  if (typeof v !== 'number') return String(v);
  if (!Number.isFinite(v)) return String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e5) return String(Number(v.toPrecision(digits)));
  // 2e+5 → "2e5", 1.9390e-4 → "1.939e-4"
  const [m, e] = v.toExponential(digits - 1).split('e');
  return `${String(Number(m))}e${Number(e)}`;
}

// ---- figures from aggregate groups --------------------------------------------------------

// Groups whose values agree to 9 significant digits are one value (as the server groups them).
export const key9 = (v) => Number(Number(v).toPrecision(9));
export const same = (a, b) => key9(a) === key9(b);

export function distinct(groups, name) {
  return [...new Set(groups.map((g) => key9(g[name])))].sort((a, b) => a - b);
}

// Error bar of a group: between seeds where seeds repeat (n > 1); a single run's own error only
// when asked for.
export function errorOf(g, includeSingle) {
  if (g.n > 1) return g.delta_phi_sem ?? g.delta_phi_err ?? null;
  return includeSingle ? g.delta_phi_err ?? null : null;
}

// What sets a group apart besides (P̂, γ, μ): the server groups results by every parameter but
// the seed, and by engine version (API.md, aggregate), so without ?sweep= one point can come in
// several runs (another N, another frequency). Those are different curves, not one.
const kAxes = new Set(['pressure', 'gamma', 'mu', 'seed']);
export function variantOf(g) {
  const p = {};
  for (const [k, v] of Object.entries(g.params || {})) if (!kAxes.has(k)) p[k] = v;
  if (g.engine_version) p.engine_version = g.engine_version;
  return p;
}

// Series labels: only the parameters that differ between the variants present, "n 64 · frequency 0.01".
function variantLabels(groups) {
  const sigs = new Map(); // signature → variant
  for (const g of groups) {
    const v = variantOf(g);
    sigs.set(JSON.stringify(Object.entries(v).sort()), v);
  }
  const labels = new Map();
  if (sigs.size < 2) return { sig: () => '', labels };
  const keys = [...new Set([...sigs.values()].flatMap((v) => Object.keys(v)))].sort();
  const differ = keys.filter((k) => new Set([...sigs.values()].map((v) => JSON.stringify(v[k] ?? null))).size > 1);
  for (const [sig, v] of sigs) {
    labels.set(sig, differ.map((k) => `${k} ${typeof v[k] === 'number' ? formatNumber(v[k]) : v[k] ?? '–'}`).join(' · '));
  }
  return { sig: (g) => JSON.stringify(Object.entries(variantOf(g)).sort()), labels };
}

function seriesBy(groups, by, x, includeSingle) {
  const { sig, labels } = variantLabels(groups);
  const out = new Map();
  for (const g of groups) {
    const k = `${key9(g[by])}|${sig(g)}`;
    if (!out.has(k)) out.set(k, { value: key9(g[by]), variant: labels.get(sig(g)) || '', gs: [] });
    out.get(k).gs.push(g);
  }
  return [...out.values()]
    .sort((a, b) => a.value - b.value || a.variant.localeCompare(b.variant, 'en', { numeric: true }))
    .map(({ value, variant, gs }) => {
      gs.sort((a, b) => a[x] - b[x]);
      return {
        value,
        variant,
        x: gs.map((g) => g[x]),
        y: gs.map((g) => g.delta_phi),
        err: gs.map((g) => errorOf(g, includeSingle)),
        n: gs.map((g) => g.n),
        groups: gs,
      };
    });
}

// Fig. 2: δφ(γ) for each μ at one P̂.
export function fig2Series(groups, pressure, includeSingle = false) {
  return seriesBy(groups.filter((g) => same(g.pressure, pressure)), 'mu', 'gamma', includeSingle);
}

// Fig. 4: δφ(γ) for each P̂ at one μ.
export function fig4Series(groups, mu, includeSingle = false) {
  return seriesBy(groups.filter((g) => same(g.mu, mu)), 'pressure', 'gamma', includeSingle);
}

// Fig. 3: δφ_max(μ) for each P̂: the largest group mean over γ at each (P̂, μ), with that
// group's error and γ.
export function fig3Series(groups, includeSingle = false) {
  const best = new Map(); // "P|mu" → group
  for (const g of groups) {
    if (g.delta_phi === null || g.delta_phi === undefined) continue;
    const k = `${key9(g.pressure)}|${key9(g.mu)}|${JSON.stringify(Object.entries(variantOf(g)).sort())}`;
    const b = best.get(k);
    if (!b || g.delta_phi > b.delta_phi) best.set(k, g);
  }
  return seriesBy([...best.values()], 'pressure', 'mu', includeSingle).map((s) => ({
    ...s,
    gammaAtMax: s.groups.map((g) => g.gamma),
  }));
}

// The phase diagram at one P̂: points (γ, μ, δφ) and the symmetric colour range about 0.
export function phasePoints(groups, pressure) {
  const gs = groups.filter((g) => same(g.pressure, pressure) && g.delta_phi !== null && g.delta_phi !== undefined);
  const zmax = gs.reduce((m, g) => Math.max(m, Math.abs(g.delta_phi)), 0);
  return {
    gamma: gs.map((g) => g.gamma),
    mu: gs.map((g) => g.mu),
    delta_phi: gs.map((g) => g.delta_phi),
    err: gs.map((g) => g.delta_phi_err),
    n: gs.map((g) => g.n),
    zmax: zmax > 0 ? zmax : 1e-3,
  };
}

// Cycle index of each series sample (time × frequency), split into transient and measured.
export function splitSeries(series, params) {
  const t = series.time || [];
  const f = params.frequency;
  const nt = params.transient_cycles ?? 0;
  const transient = { x: [], y: [] };
  const measured = { x: [], y: [] };
  for (let i = 0; i < t.length; ++i) {
    const into = t[i] * f < nt - 1e-9 ? transient : measured;
    into.x.push(series.strain[i]);
    into.y.push(series.shear_stress[i]);
  }
  return { transient, measured };
}
