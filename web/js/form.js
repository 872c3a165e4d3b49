// The sweep form: axes (list / linear / log) for P̂, γ0,eff and μ, seeds, preset, parameter
// overrides; the job count and the estimated cost as you type; the server's validation errors
// beside the field they name.
import { api } from './api.js';
import { el, num } from './dom.js';
import {
  FieldError, axisSpec, axisValues, seedsSpec, seedCount, paramsSpec, sweepEstimate, formatDuration,
  NS_PER_PARTICLE_STEP, RELAXATION_STEPS_ESTIMATE,
} from './sweepmath.js';

const AXES = [
  { key: 'pressure', label: 'P̂', hint: 'P/kn (paper: 2e-5 … 2e-3)', example: { from: '2e-5', to: '2e-3', n: '3' } },
  { key: 'gamma', label: 'γ0,eff', hint: '2A/L0 in [0, 1]', example: { from: '1e-4', to: '1e-1', n: '4' } },
  { key: 'mu', label: 'μ', hint: 'Coulomb friction, 0 … 10', example: { from: '0.01', to: '1', n: '3' } },
];

// Short meanings of the parameters (docs/running.md, "dilatancy-run").
const PARAM_HINTS = {
  n: 'bulk disks, a multiple of 4 (4 … 10⁶)',
  frequency: 'Ω/2π (paper 1e-4)',
  dt: 'time step, below the packing stability limit (0.054 with friction, 0.107 without)',
  transient_cycles: 'N_ini, cycles before measuring',
  measured_cycles: 'cycles whose φ(Ωt = 2nπ) give δφ',
  phi_ini: 'area fraction reached by growth (0.3 … 0.9)',
  skin: 'Verlet skin (0.01 … 1)',
  samples_per_cycle: 'series resolution',
  growth_steps: 'duration of the growth',
  relax_max_steps: 'cap on the relaxation under P',
  max_overlap: 'overlap δ/d that stops a run as unstable',
  growth_friction: '1: μ acts while the disks grow; 0: frictionless growth',
  relax_friction: '1: μ acts in the relaxation under P; 0: frictionless (φ0 depends on P̂ alone)',
  relax_min_steps: 'fewest steps of the relaxation under P',
  phi_ini_region: 'what φ_ini counts: 0 eq. (10), bulk + wall disks; 1 bulk disks; 2 bulk over the strip they reach',
  damping_velocity: 'the velocity the dashpots see: 0 v + (Δt/2) a; 1 the stored v (plain symplectic Euler)',
  slip_rule: 'a sliding contact: 0 spring reset to the Coulomb limit; 1 force capped, spring kept (eq. (9) literally)',
  pressure_ramp_steps: 'how P is applied: 0 at once; K rising linearly over the relaxation\'s first K steps',
  wall_damping: 'ξ_d of eq. (2), the walls\' damping (paper: ξ_d = ξ_n = 1)',
  normal_law: 'the contact law, by name or value: linear_dashpot (0), the paper\'s eq. (8)–(9); hertz_material (1), Hertz–Mindlin',
  youngs_modulus: 'E of hertz_material, in kn/d0',
  poisson_ratio: 'ν of hertz_material',
  hertz_damping: 'η_n0 of hertz_material\'s damping −η_n0 m* a v_n',
  hertz_x_gamma: 'x_γ of Mindlin\'s damping x_γ η_n0 m* a',
};
const AXIS_KEYS = new Set(['pressure', 'gamma', 'mu', 'seed']);

const state = { presets: [], workers: null, paramKeys: [] };

const $ = (id) => document.getElementById(id);

function preset() {
  return state.presets.find((p) => p.name === $('f-preset').value) || null;
}

function buildAxes() {
  const box = $('axes');
  for (const a of AXES) {
    const mode = el('select', { id: `axis-${a.key}-mode`, 'aria-label': `${a.key} axis as` },
      el('option', { value: 'list' }, 'list'),
      el('option', { value: 'linear' }, 'linear'),
      el('option', { value: 'log' }, 'log'));
    const list = el('input', { id: `axis-${a.key}-list`, class: 'grow', 'aria-label': `${a.key} values` });
    const from = el('input', { id: `axis-${a.key}-from`, size: 6, 'aria-label': `${a.key} from`, placeholder: 'from', value: a.example.from });
    const to = el('input', { id: `axis-${a.key}-to`, size: 6, 'aria-label': `${a.key} to`, placeholder: 'to', value: a.example.to });
    const n = el('input', { id: `axis-${a.key}-n`, size: 3, 'aria-label': `${a.key} points`, placeholder: 'n', value: a.example.n });
    const range = el('span', { class: 'inline range', id: `axis-${a.key}-range`, hidden: true }, from, '…', to, el('span', { class: 'hint' }, 'points'), n);
    const sync = () => {
      const isList = mode.value === 'list';
      list.hidden = !isList;
      range.hidden = isList;
    };
    mode.addEventListener('change', () => {
      sync();
      update();
    });
    sync();
    box.append(el('div', { class: 'row axis', dataset: { axis: a.key } },
      el('label', { for: `axis-${a.key}-list` }, a.label),
      el('div', { class: 'control' },
        el('div', { class: 'inline' }, mode, list, range),
        el('span', { class: 'hint' }, a.hint),
        el('span', { class: 'field-error', id: `err-${a.key}`, 'data-field': a.key, role: 'alert' }))));
  }
}

function buildParams() {
  const p = preset();
  const grid = $('params-grid');
  const keys = p ? Object.keys(p.params).filter((k) => !AXIS_KEYS.has(k)) : [];
  if (keys.join() !== state.paramKeys.join()) {
    const old = currentParamTexts();
    grid.replaceChildren(...keys.map((k) => el('div', { class: 'param', dataset: { param: k } },
      el('label', { for: `param-${k}`, title: PARAM_HINTS[k] || '' }, k),
      el('input', { id: `param-${k}`, name: `params.${k}`, value: old[k] ?? '', title: PARAM_HINTS[k] || '' }),
      el('span', { class: 'field-error', id: `err-param-${k}`, 'data-field': `params.${k}`, role: 'alert' }))));
    state.paramKeys = keys;
  }
  for (const k of keys) $(`param-${k}`).placeholder = String(p.params[k]);
  $('preset-description').textContent = p ? p.description : '';
  for (const a of AXES) $(`axis-${a.key}-list`).placeholder = p ? `${p.params[a.key]} (preset)` : '';
}

function currentParamTexts() {
  const out = {};
  for (const k of state.paramKeys) out[k] = $(`param-${k}`).value;
  return out;
}

// "a, b c" → ["a", "b", "c"]: tags are split at commas and spaces (the server checks each).
export function splitTags(text) {
  return text.split(/[\s,]+/).map((t) => t.trim()).filter((t) => t);
}

// The request body from the form; throws FieldError on what cannot even be parsed.
export function readSpec() {
  const spec = { name: $('f-name').value, preset: $('f-preset').value };
  const description = $('f-description')?.value.trim();
  if (description) spec.description = description;
  const tags = splitTags($('f-tags')?.value ?? '');
  if (tags.length) spec.tags = tags;
  for (const a of AXES) {
    const v = axisSpec(a.key, {
      mode: $(`axis-${a.key}-mode`).value,
      list: $(`axis-${a.key}-list`).value,
      from: $(`axis-${a.key}-from`).value,
      to: $(`axis-${a.key}-to`).value,
      n: $(`axis-${a.key}-n`).value,
    });
    if (v !== undefined) spec[a.key] = v;
  }
  const seeds = seedsSpec({ mode: $('f-seeds-mode').value, text: $('f-seeds').value });
  if (seeds !== undefined) spec.seeds = seeds;
  const prio = $('f-priority').value.trim();
  if (prio !== '') {
    const v = Number(prio);
    if (!Number.isFinite(v)) throw new FieldError('priority', `not a number: "${prio}"`);
    spec.priority = v;
  }
  const params = paramsSpec(currentParamTexts());
  if (Object.keys(params).length) spec.params = params;
  return spec;
}

function update() {
  const box = $('estimate');
  const p = preset();
  const overrides = state.paramKeys.filter((k) => $(`param-${k}`).value.trim() !== '');
  $('params-summary').textContent = overrides.length ? `— ${overrides.length} overridden: ${overrides.join(', ')}` : '— the preset\'s';
  let spec;
  try {
    spec = readSpec();
  } catch (e) {
    box.replaceChildren(el('span', { class: 'bad' }, e.message));
    return;
  }
  if (!p) {
    box.textContent = '';
    return;
  }
  const params = { ...p.params, ...(spec.params || {}) };
  const sizes = AXES.map((a) => axisValues(spec[a.key], p.params[a.key]).length);
  const jobs = sizes.reduce((x, y) => x * y, 1) * seedCount(spec.seeds);
  const est = sweepEstimate({ jobs, params, workers: state.workers, preset: p });
  const workers = est.workers > 0
    ? `÷ ${est.workers} active worker${est.workers > 1 ? 's' : ''} ≈ ${formatDuration(est.wallSeconds)}`
    : '— no active worker yet: jobs wait in the queue';
  const basis = est.perJob.measured
    ? `measured for preset ${p.name} by the accuracy–cost study`
    : `the cost model: N × steps × ${NS_PER_PARTICLE_STEP} ns on one core, steps = 1.25 × growth + ~${num(RELAXATION_STEPS_ESTIMATE)} relaxation + cycles/(Ω/2π · dt) = ${num(est.perJob.steps, 3)} a job`;
  box.replaceChildren(
    el('div', { class: 'estimate-main' },
      el('strong', { id: 'job-count', dataset: { jobs } }, `${jobs.toLocaleString()} job${jobs === 1 ? '' : 's'}`),
      ` = ${sizes.join(' × ')} × ${seedCount(spec.seeds)} seed${seedCount(spec.seeds) === 1 ? '' : 's'}`,
      el('span', { class: 'sep' }, '·'),
      el('span', { id: 'cost-estimate', dataset: { cpuSeconds: est.cpuSeconds, secondsPerJob: est.perJob.seconds, measured: est.perJob.measured } },
        `× ${formatDuration(est.perJob.seconds)} a job = ${formatDuration(est.cpuSeconds)} CPU ${workers}`)),
    el('div', { class: 'hint', id: 'cost-basis' },
      `Seconds per job: ${basis}` +
      (p.measured_error !== null && p.measured_error !== undefined && est.perJob.measured ? `; its measured error of δφ: ${num(p.measured_error, 2)}` : '') +
      '. Results already stored are reused and cost nothing.'));
  if (jobs > 100000) box.append(el('div', { class: 'bad' }, 'over the server\'s cap of 100000 jobs a sweep'));
}

export function clearErrors() {
  for (const e of document.querySelectorAll('#sweep-form .field-error')) e.textContent = '';
  for (const i of document.querySelectorAll('#sweep-form [aria-invalid]')) i.removeAttribute('aria-invalid');
}

// Where an error's field goes: "gamma[1]", "gamma.log[2]" → the γ row; "params.dt" → dt's input.
export function showFieldError(field, message) {
  let slot = null;
  let input = null;
  if (field && field.startsWith('params.')) {
    const k = field.slice('params.'.length).split(/[.[]/)[0];
    slot = $(`err-param-${k}`);
    input = $(`param-${k}`);
    if (slot) $('params-details').open = true;
  } else if (field) {
    const head = field.match(/^[a-z_]+/)?.[0];
    const axis = AXES.find((a) => a.key === head);
    if (axis) {
      slot = $(`err-${axis.key}`);
      const mode = $(`axis-${axis.key}-mode`).value;
      const idx = field.match(/\[(\d+)\]$/);
      if (mode === 'list') input = $(`axis-${axis.key}-list`);
      else input = $(`axis-${axis.key}-${['from', 'to', 'n'][idx ? Number(idx[1]) : 0] || 'from'}`);
    } else if (head === 'seeds') {
      slot = $('err-seeds');
      input = $('f-seeds');
    } else if (head === 'name' || head === 'preset' || head === 'priority' || head === 'description' || head === 'tags') {
      slot = $(`err-${head}`);
      input = $(`f-${head}`);
    }
  }
  if (!slot) slot = $('err-general');
  slot.textContent = message;
  slot.dataset.field = field ?? '';
  if (input) input.setAttribute('aria-invalid', 'true');
  (input || slot).scrollIntoView({ block: 'nearest' });
}

async function submit(ev) {
  ev.preventDefault();
  clearErrors();
  const status = $('submit-status');
  let spec;
  try {
    spec = readSpec();
  } catch (e) {
    if (e instanceof FieldError) showFieldError(e.field, e.message);
    else showFieldError(null, e.message);
    return;
  }
  const button = $('submit');
  button.disabled = true;
  status.textContent = 'submitting…';
  try {
    const r = await api.submit(spec);
    status.replaceChildren('submitted ', el('a', { href: `#/sweeps/${r.id}`, id: 'submitted-link', dataset: { sweepId: r.id } }, `sweep #${r.id}`),
      `: ${r.jobs} job${r.jobs === 1 ? '' : 's'}${r.reused ? `, ${r.reused} reused from stored results` : ''}`);
    document.dispatchEvent(new CustomEvent('sweep-submitted', { detail: r }));
  } catch (e) {
    status.textContent = '';
    showFieldError(e.field ?? null, e.message);
  } finally {
    button.disabled = false;
  }
}

export async function initForm() {
  buildAxes();
  const form = $('sweep-form');
  form.addEventListener('input', (e) => {
    if (e.target.id === 'f-preset') buildParams();
    update();
  });
  form.addEventListener('change', (e) => {
    if (e.target.id === 'f-preset') buildParams();
    update();
  });
  form.addEventListener('submit', submit);
  document.addEventListener('health', (e) => {
    state.workers = e.detail?.workers?.active ?? null;
    update();
  });
  try {
    const r = await api.presets();
    state.presets = r.presets || [];
    $('f-preset').replaceChildren(...state.presets.map((p) => el('option', { value: p.name }, p.name)));
    if (state.presets.some((p) => p.name === 'draft')) $('f-preset').value = 'draft';
    buildParams();
    update();
    form.dataset.ready = 'true';
  } catch (e) {
    showFieldError('preset', `cannot load the presets: ${e.message}`);
  }
}
