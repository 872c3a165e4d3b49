#!/usr/bin/env node
// The page's pure functions (web/js/sweepmath.js, web/js/report_math.js) in node, no browser:
// the form's axes and job count, the cost estimate, the figures' grouping (Fig. 2, 3, 4, phase
// diagram), and the campaign's request and report: its figures' data, claims, fidelity, cost and
// the HTML download's embedded JSON; an adaptive sweep's refinement panel and phase-diagram
// boundary (web/js/refinement_math.js).
//   node tests/web/test_logic.mjs
import assert from 'node:assert/strict';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const m = await import(pathToFileURL(path.join(here, '..', '..', 'web', 'js', 'sweepmath.js')).href);
const r = await import(pathToFileURL(path.join(here, '..', '..', 'web', 'js', 'report_math.js')).href);
const rf = await import(pathToFileURL(path.join(here, '..', '..', 'web', 'js', 'refinement_math.js')).href);

let failures = 0;
let count = 0;
function test(name, f) {
  count++;
  try {
    f();
    console.log(`ok   ${name}`);
  } catch (e) {
    failures++;
    console.log(`FAIL ${name}\n     ${e.message.split('\n').join('\n     ')}`);
  }
}

test('lists parse with commas, spaces and semicolons; a bad element names its index', () => {
  assert.deepEqual(m.parseList('mu', '0.1, 1;2  3e-1'), [0.1, 1, 2, 0.3]);
  assert.deepEqual(m.parseList('mu', '  '), []);
  assert.throws(() => m.parseList('gamma', '1e-3, x'), (e) => e.field === 'gamma[1]');
});

test('axes become the request forms the server takes', () => {
  assert.deepEqual(m.axisSpec('gamma', { mode: 'log', from: '1e-3', to: '1e-1', n: '3' }), { log: [1e-3, 1e-1, 3] });
  assert.deepEqual(m.axisSpec('mu', { mode: 'linear', from: '0', to: '1', n: '5' }), { linear: [0, 1, 5] });
  assert.deepEqual(m.axisSpec('mu', { mode: 'list', list: '0.1, 1' }), [0.1, 1]);
  assert.equal(m.axisSpec('pressure', { mode: 'list', list: '' }), undefined);
  assert.throws(() => m.axisSpec('gamma', { mode: 'log', from: '1e-3', to: '', n: '3' }), (e) => e.field === 'gamma.log[1]');
  assert.throws(() => m.axisSpec('gamma', { mode: 'log', from: '1e-3', to: '1', n: '2.5' }), (e) => e.field === 'gamma.log[2]');
  // Ranges are the server's to judge: 3 passes here and is refused there.
  assert.deepEqual(m.axisSpec('gamma', { mode: 'list', list: '3' }), [3]);
});

test('axis values: ends exact, log and linear spacing, duplicates dropped', () => {
  const g = m.axisValues({ log: [1e-3, 1e-1, 3] });
  assert.equal(g.length, 3);
  assert.equal(g[0], 1e-3);
  assert.equal(g[2], 1e-1);
  assert.ok(Math.abs(g[1] - 1e-2) < 1e-15);
  assert.deepEqual(m.axisValues({ linear: [0, 1, 5] }), [0, 0.25, 0.5, 0.75, 1]);
  assert.deepEqual(m.axisValues({ log: [2e-3, 2e-3, 1] }), [2e-3]);
  assert.deepEqual(m.axisValues([0.1, 1, 0.1]), [0.1, 1]);
  assert.deepEqual(m.axisValues(undefined, 2e-3), [2e-3]);
});

test('seeds: a count or a list', () => {
  assert.equal(m.seedsSpec({ mode: 'count', text: '3' }), 3);
  assert.deepEqual(m.seedsSpec({ mode: 'list', text: '1, 7, 9' }), [1, 7, 9]);
  assert.equal(m.seedsSpec({ mode: 'count', text: '' }), undefined);
  assert.equal(m.seedCount(undefined), 1);
  assert.equal(m.seedCount(4), 4);
  assert.equal(m.seedCount([1, 7, 7]), 2);
  assert.throws(() => m.seedsSpec({ mode: 'count', text: 'two' }), (e) => e.field === 'seeds');
});

test('parameter overrides: only the filled ones, bad ones named params.KEY', () => {
  assert.deepEqual(m.paramsSpec({ n: '64', dt: '', frequency: ' 0.01 ' }), { n: 64, frequency: 0.01 });
  assert.throws(() => m.paramsSpec({ dt: 'fast' }), (e) => e.field === 'params.dt');
  // A choice by its name, passed on for the server to check; by its value, a number.
  assert.deepEqual(m.paramsSpec({ normal_law: ' hertz_material ' }), { normal_law: 'hertz_material' });
  assert.deepEqual(m.paramsSpec({ normal_law: '1' }), { normal_law: 1 });
});

test('cost: N × (1.25 growth + relaxation estimate + cycles/(f dt)) × ns per particle-step, over the workers', () => {
  const draft = { n: 400, frequency: 2e-3, dt: 0.05, transient_cycles: 2, measured_cycles: 3, growth_steps: 5000, relax_max_steps: 2e6 };
  const one = m.jobCost(draft);
  assert.equal(one.steps, 1.25 * 5000 + 2e5 + 5 / (2e-3 * 0.05));
  assert.ok(Math.abs(one.seconds - 400 * one.steps * m.NS_PER_PARTICLE_STEP * 1e-9) < 1e-12);
  assert.ok(m.jobCost({ ...draft, mu: 0 }).seconds < one.seconds);  // frictionless: cheaper
  const est = m.sweepEstimate({ jobs: 8, params: draft, workers: 2 });
  assert.ok(Math.abs(est.cpuSeconds - 8 * one.seconds) < 1e-12);
  assert.ok(Math.abs(est.wallSeconds - 4 * one.seconds) < 1e-12);
  // One job cannot go faster than one core; no workers: no wall time.
  assert.equal(m.sweepEstimate({ jobs: 1, params: draft, workers: 16 }).wallSeconds, one.seconds);
  assert.equal(m.sweepEstimate({ jobs: 1, params: draft, workers: 0 }).wallSeconds, null);
  // A low relaxation cap bounds the estimate.
  assert.equal(m.jobCost({ ...draft, relax_max_steps: 1000 }).steps, 1.25 * 5000 + 1000 + 5 / (2e-3 * 0.05));
  // The paper's job: N = 4000, 20 cycles at 1e-4: 4e6 shear steps, minutes on one core.
  const paper = m.jobCost({ n: 4000, frequency: 1e-4, dt: 0.05, transient_cycles: 10, measured_cycles: 10, growth_steps: 20000, relax_max_steps: 2e6 });
  assert.ok(paper.seconds > 120 && paper.seconds < 600, `${paper.seconds}`);
});

test('cost of a preset: its measured seconds per job while the sweep keeps its settings', () => {
  const preset = { name: 'draft', seconds_per_job: 0.9,
    params: { n: 400, frequency: 2e-3, dt: 0.05, transient_cycles: 2, measured_cycles: 3, growth_steps: 5000, relax_max_steps: 2e6, pressure: 2e-3, gamma: 1e-2, mu: 1, seed: 1 } };
  const params = { ...preset.params, gamma: 0.1, mu: 0.5 };  // the swept axes do not matter
  const c = m.presetJobCost(preset, params);
  assert.equal(c.seconds, 0.9);
  assert.equal(c.measured, true);
  // jobs × seconds per job ÷ workers
  const est = m.sweepEstimate({ jobs: 10, params, workers: 2, preset });
  assert.equal(est.cpuSeconds, 9);
  assert.equal(est.wallSeconds, 4.5);
  assert.equal(est.perJob.measured, true);
  // An override of a cost-relevant parameter, no friction, or no measurement: the model.
  assert.equal(m.presetJobCost(preset, { ...params, n: 800 }).measured, false);
  assert.equal(m.presetJobCost(preset, { ...params, mu: 0 }).measured, false);
  assert.equal(m.presetJobCost({ ...preset, seconds_per_job: null }, params).measured, false);
  assert.equal(m.presetJobCost(preset, { ...params, n: 800 }).seconds, m.jobCost({ ...params, n: 800 }).seconds);
});

test('accuracy–cost plot: one curve per knob at a reference point, by cost; presets marked', () => {
  const P = (reference, knob, value, cpu_s, error, extra = {}) => ({
    reference, knob, value, preset: null, cpu_s, error, combined_se: error === null ? null : error / 2,
    significant: error === null ? null : true, is_reference: error === null, delta_phi_se: 1e-4, ...extra,
  });
  const study = { points: [
    P(0, 'dt', 0.05, 2, 3e-3), P(0, 'dt', 0.01, 9, null), P(0, 'dt', 0.02, 5, 1e-3),
    P(0, 'n', 500, 1, 4e-3), P(0, 'n', 1000, 2, 2e-3), P(0, 'n', 2000, 4, null),
    P(1, 'dt', 0.05, 2, 7e-3),
    P(0, 'preset', null, 1, 5e-3, { preset: 'draft' }),
    P(0, 'preset', null, 300, null, { preset: 'paper', is_reference: true, delta_phi_se: 2e-4 }),
  ] };
  const t = m.studyTraces(study, 0);
  assert.deepEqual(t.curves.map((c) => c.knob), ['dt', 'n']);
  const dt = t.curves[0];
  assert.deepEqual(dt.x, [2, 5]);           // by cost; the reference (no error) left out
  assert.deepEqual(dt.y, [3e-3, 1e-3]);
  assert.deepEqual(dt.values, [0.05, 0.02]);
  assert.deepEqual(dt.err, [1.5e-3, 5e-4]);
  assert.equal(t.curves[1].label, 'N');
  assert.deepEqual(t.presets.map((p) => [p.name, p.x, p.y, p.isReference]), [['draft', 1, 5e-3, false], ['paper', 300, 2e-4, true]]);
  assert.deepEqual(m.studyTraces(study, 1).curves[0].y, [7e-3]);
  assert.deepEqual(m.studyTraces({ points: [] }, 0), { curves: [], presets: [] });
});

const G = (pressure, mu, gamma, delta_phi, n = 1, err = 1e-4, sem = null) => ({
  pressure, mu, gamma, delta_phi, n, delta_phi_err: err, delta_phi_sem: sem, phi0: 0.82,
});
const groups = [
  G(2e-4, 0.1, 1e-3, 0.001), G(2e-4, 0.1, 1e-2, 0.004), G(2e-4, 0.1, 1e-1, -0.01),
  G(2e-4, 1, 1e-3, 0.0), G(2e-4, 1, 1e-2, -0.002), G(2e-4, 1, 1e-1, -0.02),
  G(2e-3, 0.1, 1e-3, 0.0005, 3, 2e-4, 2e-4), G(2e-3, 0.1, 1e-2, 0.002, 3, 3e-4, 3e-4), G(2e-3, 0.1, 1e-1, -0.012, 3, 1e-3, 1e-3),
  G(2e-3, 1, 1e-3, -0.0001), G(2e-3, 1, 1e-2, -0.003), G(2e-3, 1, 1e-1, -0.021),
];

test('Fig. 2: one series per μ at the chosen P̂, sorted by γ; error bars only where seeds repeat', () => {
  const s = m.fig2Series(groups, 2e-3);
  assert.deepEqual(s.map((t) => t.value), [0.1, 1]);
  assert.deepEqual(s[0].x, [1e-3, 1e-2, 1e-1]);
  assert.deepEqual(s[0].y, [0.0005, 0.002, -0.012]);
  assert.deepEqual(s[0].err, [2e-4, 3e-4, 1e-3]);
  assert.deepEqual(s[1].err, [null, null, null]);
  assert.deepEqual(m.fig2Series(groups, 2e-3, true)[1].err, [1e-4, 1e-4, 1e-4]);
  // 9 significant digits make one value.
  assert.equal(m.fig2Series(groups, 2.0000000001e-3).length, 2);
});

test('figures: runs of other parameters at one (P̂, γ, μ) are curves of their own, labelled by what differs', () => {
  const V = (n, freq, gamma, dphi) => ({ ...G(2e-3, 0.5, gamma, dphi, 2, 1e-4, 1e-4),
    params: { n, frequency: freq, pressure: 2e-3, gamma, mu: 0.5, preset: 'draft' }, engine_version: '0.1.0' });
  const mixed = [V(64, 0.01, 1e-3, 0.001), V(64, 0.01, 1e-2, 0.002), V(128, 0.01, 1e-3, 0.003), V(128, 0.01, 1e-2, 0.004)];
  const s = m.fig2Series(mixed, 2e-3);
  assert.equal(s.length, 2);
  assert.deepEqual(s.map((t) => t.variant), ['n 64', 'n 128']);
  assert.deepEqual(s[1].y, [0.003, 0.004]);
  assert.equal(m.fig3Series(mixed)[0].x.length, 1);
  assert.equal(m.fig3Series(mixed).length, 2);
  // One parameter set: no label, as before.
  assert.deepEqual(m.fig2Series(mixed.slice(0, 2), 2e-3).map((t) => t.variant), ['']);
});

test('Fig. 3: δφ_max over γ for each (P̂, μ)', () => {
  const s = m.fig3Series(groups);
  assert.deepEqual(s.map((t) => t.value), [2e-4, 2e-3]);
  assert.deepEqual(s[0].x, [0.1, 1]);
  assert.deepEqual(s[0].y, [0.004, 0.0]);
  assert.deepEqual(s[0].gammaAtMax, [1e-2, 1e-3]);
  assert.deepEqual(s[1].y, [0.002, -0.0001]);
  assert.deepEqual(s[1].err, [3e-4, null]);
});

test('Fig. 4: one series per P̂ at the chosen μ', () => {
  const s = m.fig4Series(groups, 1);
  assert.deepEqual(s.map((t) => t.value), [2e-4, 2e-3]);
  assert.deepEqual(s[1].y, [-0.0001, -0.003, -0.021]);
});

test('phase diagram: the (γ, μ) points at P̂ with a colour range symmetric about 0', () => {
  const p = m.phasePoints(groups, 2e-4);
  assert.equal(p.gamma.length, 6);
  assert.equal(p.zmax, 0.02);
  assert.deepEqual(p.delta_phi, [0.001, 0.004, -0.01, 0.0, -0.002, -0.02]);
  assert.equal(m.phasePoints([], 2e-4).zmax > 0, true);
});

test('the stress–strain series splits into transient and measured cycles', () => {
  const series = { time: [0, 100, 200, 300, 400], strain: [0, 1, 2, 3, 4], shear_stress: [5, 6, 7, 8, 9] };
  const { transient, measured } = m.splitSeries(series, { frequency: 0.005, transient_cycles: 1 });
  assert.deepEqual(transient.x, [0, 1]);
  assert.deepEqual(measured.x, [2, 3, 4]);
  assert.deepEqual(measured.y, [7, 8, 9]);
});

test('numbers and durations for people', () => {
  assert.equal(m.formatNumber(2e5), '2e5');
  assert.equal(m.formatNumber(1.93888e-4), '1.939e-4');
  assert.equal(m.formatNumber(0.012427341), '0.01243');
  assert.equal(m.formatNumber(0), '0');
  assert.equal(m.formatNumber(null), '—');
  assert.equal(m.formatDuration(0.2), '200 ms');
  assert.equal(m.formatDuration(42), '42 s');
  assert.equal(m.formatDuration(600), '10.0 min');
  assert.equal(m.formatDuration(7200), '2.0 h');
  assert.equal(m.formatDuration(null), '—');
});

// ---- the campaign: its request and its report ------------------------------------------

test('campaign request: the form\'s fields over the JSON box, params merged, bad fields named', () => {
  assert.deepEqual(r.campaignBody({ preset: 'paper', seeds: '3', n: '', name: '', gamma: '', extra: '' }), { kind: 'paper', preset: 'paper', seeds: 3 });
  const b = r.campaignBody({
    preset: 'draft', seeds: '2', n: '64', name: ' tiny ', gamma: 'log 1e-4 1 5',
    extra: '{"params": {"frequency": 0.01, "n": 400}, "parts": [{"pressure": [2e-3], "mu": [1], "gamma": [1e-2]}], "seeds": 9, "dry_run": true, "kind": "x"}',
  });
  assert.deepEqual(b, {
    kind: 'paper', name: 'tiny', preset: 'draft', seeds: 2, params: { frequency: 0.01, n: 64 },
    parts: [{ pressure: [2e-3], mu: [1], gamma: [1e-2] }], gamma: { log: [1e-4, 1, 5] },
  });
  assert.deepEqual(r.campaignBody({ seeds: '', gamma: '1e-3, 1e-1', extra: '' }), { kind: 'paper', gamma: [1e-3, 1e-1] });
  assert.throws(() => r.campaignBody({ seeds: 'three' }), (e) => e.field === 'seeds');
  assert.throws(() => r.campaignBody({ n: 'big' }), (e) => e.field === 'params.n');
  assert.throws(() => r.campaignBody({ gamma: '1e-3, x' }), (e) => e.field === 'gamma[1]');
  assert.throws(() => r.campaignBody({ gamma: 'log 1e-3 1' }), (e) => e.field === 'gamma.log');
  assert.throws(() => r.campaignBody({ gamma: 'linear 0 1 2.5' }), (e) => e.field === 'gamma.linear[2]');
  assert.throws(() => r.campaignBody({ extra: '{"parts": [' }), (e) => e.field === 'request');
  assert.throws(() => r.campaignBody({ extra: '[1]' }), (e) => e.field === 'request');
  // Where the server's errors go in the form.
  assert.equal(r.campaignFieldSlot('params.n'), 'n');
  assert.equal(r.campaignFieldSlot('params.dt'), 'request');
  assert.equal(r.campaignFieldSlot('parts[1].gamma[2]'), 'request');
  assert.equal(r.campaignFieldSlot('gamma.log[2]'), 'gamma');
  assert.equal(r.campaignFieldSlot('seeds'), 'seeds');
  assert.equal(r.campaignFieldSlot('kind'), 'general');
  assert.equal(r.campaignFieldSlot(null), 'general');
});

// A report as GET /api/campaigns/{id}/report sends it: two pressures × two μ × three γ at seeds
// 1..3 (one point short of seeds, one with no δφ), Fig. 4's part at μ = 1 over three pressures.
const PT = (pressure, mu, gamma, delta_phi, se, seeds = 3, extra = {}) => ({
  pressure, mu, gamma, seeds, delta_phi, delta_phi_se: se, delta_phi_sd: se === null ? null : se * Math.sqrt(seeds),
  delta_phi_err: 1e-5, storage_modulus: 0.1 / (1 + gamma * 1e3), storage_modulus_se: 1e-3, storage_modulus_seeds: seeds,
  phi0: 0.83, job_ids: [1, 2, 3].slice(0, seeds).map((s) => Math.round(pressure * 1e6) * 100 + mu * 10 + s), ...extra,
});
const REPORT = {
  campaign: {
    id: 4, name: 'tiny', state: 'running', counts: { done: 30, running: 2, queued: 4 }, total: 36, reused: 0, progress: 0.85, eta_s: 12,
    definition: {
      kind: 'paper', preset: 'draft', params: { n: 64 }, seeds: [1, 2, 3],
      parts: [
        { figure: '2, 3', pressure: [2e-3, 2e-4], mu: [0, 0.1, 1], gamma: [1e-4, 1e-2, 1] },
        { figure: '4', pressure: [2e-5, 2e-4, 2e-3], mu: [1], gamma: [1e-4, 1e-2, 1] },
      ],
    },
  },
  fidelity: { preset: 'draft', n: 64, frequency: 0.01, dt: 0.05, transient_cycles: 1, measured_cycles: 2, seeds: 3, phi_ini: 0.82, growth_friction: 0, relax_friction: 1, relax_min_steps: 0 },
  cost: { results: 34, cpu_s: 7200, wall_s: 3700 },
  snapshot_job_id: 17,
  engine: { version: '0.1.0', git_commit: 'abc', build_type: 'Release' },
  z: 2, min_seeds: 3, method: 'between-seed standard errors.',
  points: [
    PT(2e-5, 1, 1e-2, -0.001, 2e-4), PT(2e-5, 1, 1, -0.02, 1e-3),
    PT(2e-4, 0, 1e-4, 0.0, 1e-5), PT(2e-4, 0, 1e-2, 0.003, 2e-4), PT(2e-4, 0, 1, -0.01, 1e-3),
    PT(2e-4, 0.1, 1e-4, 1e-5, null, 1), PT(2e-4, 0.1, 1, -0.015, 1e-3), PT(2e-4, 0.1, 1e-2, 0.002, 3e-4),
    PT(2e-4, 1, 1e-4, 0.0, 1e-5), PT(2e-4, 1, 1e-2, -0.002, 2e-4), PT(2e-4, 1, 1, -0.03, 1e-3),
    PT(2e-3, 0, 1e-2, 0.004, 2e-4), PT(2e-3, 0.1, 1e-2, null, null, 0),
    PT(2e-3, 1, 1e-4, 0.0, 1e-5), PT(2e-3, 1, 1e-2, -0.001, 2e-4), PT(2e-3, 1, 1, -0.025, 2e-3),
  ],
  delta_phi_max: [
    { pressure: 2e-4, mu: 0, gamma: 1e-2, delta_phi: 0.003, delta_phi_se: 2e-4, seeds: 3, complete: true, job_ids: [1] },
    { pressure: 2e-4, mu: 0.1, gamma: 1e-2, delta_phi: 0.002, delta_phi_se: 3e-4, seeds: 3, complete: true, job_ids: [2] },
    { pressure: 2e-4, mu: 1, gamma: 1e-4, delta_phi: 0.0, delta_phi_se: 1e-5, seeds: 3, complete: true, job_ids: [3] },
    { pressure: 2e-3, mu: 0, gamma: 1e-2, delta_phi: 0.004, delta_phi_se: 2e-4, seeds: 3, complete: false, job_ids: [4] },
    { pressure: 2e-3, mu: 0.1, gamma: null, delta_phi: null, delta_phi_se: null, seeds: 0, complete: false, job_ids: [] },
    { pressure: 2e-3, mu: 1, gamma: 1e-4, delta_phi: 0.0, delta_phi_se: null, seeds: 1, complete: true, job_ids: [5] },
    { pressure: 2e-5, mu: 1, gamma: 1e-2, delta_phi: -0.001, delta_phi_se: 2e-4, seeds: 3, complete: false, job_ids: [6] },
  ],
  critical_strains: [
    { pressure: 2e-3, mu: 1, gamma_c: 1e-2, gamma_c_bracket: [1e-4, 1e-2], gamma_c_note: null, gamma_s: 3e-3, gamma_s_bracket: [1e-4, 1e-2], gamma_s_note: null, storage_modulus_plateau: 0.1, gamma_y: 5e-3, gamma_y_bracket: [1e-4, 1e-2], gamma_y_note: null },
    { pressure: 2e-4, mu: 1, gamma_c: 1e-2, gamma_c_bracket: [1e-4, 1e-2], gamma_c_note: null, gamma_s: null, gamma_s_bracket: null, gamma_s_note: 'fewer than 3 points with G′', storage_modulus_plateau: null },
    { pressure: 2e-5, mu: 1, gamma_c: null, gamma_c_bracket: null, gamma_c_note: 'at the smallest γ0,eff of the grid', gamma_s: null, gamma_s_bracket: null, gamma_s_note: null, storage_modulus_plateau: null },
    { pressure: 2e-4, mu: 0.1, gamma_c: 1, gamma_c_bracket: [1e-2, 1], gamma_c_note: null, gamma_s: null, gamma_s_bracket: null, gamma_s_note: 'x', storage_modulus_plateau: null },
  ],
  claims: [3, 1, 2, 4, 5, 6, 7].map((id) => ({
    id, statement: `claim ${id} (δφ < 0)`, verdict: id === 1 ? 'holds' : id === 2 ? 'fails' : 'not enough data', test: 'one-sided, 2σ', reason: `r${id}`,
    checks: [{ verdict: 'holds', text: 'c' }], evidence: [],
    ...(id === 5 ? { parts: [{ part: 'a', statement: 's', verdict: 'holds', reason: '', checks: [] }] } : {}),
    ...(id === 7 ? { slopes: { gamma_s: 1.1, gamma_c: 0.05, pressures: [2e-4, 2e-3] } } : {}),
  })),
};

test('report: which pressures each figure shows, from the parts\' figure labels', () => {
  assert.deepEqual(r.figureTokens('2, 3'), ['2', '3']);
  assert.deepEqual(r.figureTokens('2a/2b'), ['2a', '2b']);
  const c = r.figureChoices(REPORT);
  assert.deepEqual(c.fig2, [2e-3, 2e-4]);            // (a) 2e-3, (b) 2e-4, as the paper
  assert.deepEqual(c.fig3, [2e-4, 2e-3]);
  assert.equal(c.fig4Mu, 1);
  // Unlabelled parts: by shape (several μ: Figs. 2, 3; several P̂: Fig. 4).
  const unlabelled = { ...REPORT, campaign: { definition: { parts: REPORT.campaign.definition.parts.map(({ figure, ...p }) => p) } } };
  assert.deepEqual(r.figureChoices(unlabelled), c);
  // No definition: the paper's pressures where the data has them, μ = 1.
  const bare = { points: REPORT.points };
  assert.deepEqual(r.figureChoices(bare).fig2, [2e-3, 2e-4]);
  assert.equal(r.figureChoices(bare).fig4Mu, 1);
  assert.deepEqual(r.figureChoices({ points: [PT(5e-4, 0.2, 1e-2, 0.001, 1e-4)] }), { fig2: [5e-4], fig3: [5e-4], fig4Mu: 0.2 });
  assert.deepEqual(r.figureChoices({}), { fig2: [2e-3, 2e-4], fig3: [], fig4Mu: 1 });
});

test('report: the φ_ini dependence, one curve per (P̂, μ) sorted by φ_ini, nulls kept in place', () => {
  const report = {
    phi_ini_dependence: {
      campaigns: [{ id: 4, phi_ini: 0.82 }, { id: 7, phi_ini: 0.85 }, { id: 9, phi_ini: 0.835 }],
      curves: [
        { pressure: 2e-3, mu: 1, points: [
          { phi_ini: 0.85, campaign_id: 7, delta_phi_max: -1e-4, delta_phi_max_se: 2e-5, gamma: 1e-3, seeds: 3, phi0: 0.839, phi0_se: 1e-4 },
          { phi_ini: 0.82, campaign_id: 4, delta_phi_max: 2e-3, delta_phi_max_se: null, gamma: 1e-2, seeds: 1, phi0: 0.826, phi0_se: null }] },
        { pressure: 2e-4, mu: 0.4, points: [{ phi_ini: 0.835, campaign_id: 9, delta_phi_max: null, delta_phi_max_se: null, gamma: null, seeds: 0, phi0: 0.834, phi0_se: 3e-4 }] },
      ],
    },
  };
  const d = r.phiIniCurves(report);
  assert.deepEqual(d.phiInis, [0.82, 0.835, 0.85]);
  assert.deepEqual(d.curves.map((c) => [c.pressure, c.mu]), [[2e-4, 0.4], [2e-3, 1]]);
  const high = d.curves[1];
  assert.deepEqual(high.x, [0.82, 0.85]);
  assert.deepEqual(high.dmax, [2e-3, -1e-4]);
  assert.deepEqual(high.dmaxErr, [null, 2e-5]);
  assert.deepEqual(high.phi0, [0.826, 0.839]);
  assert.deepEqual(high.phi0Err, [null, 1e-4]);
  assert.deepEqual(high.campaignIds, [4, 7]);
  assert.deepEqual(d.curves[0].dmax, [null]);
  assert.deepEqual(r.phiIniCurves({}), { phiInis: [], campaigns: [], curves: [] });
});

test('report: Fig. 2 panels, one curve per μ sorted by γ, between-seed SE bars, no-δφ points left out', () => {
  const panels = r.fig2Panels(REPORT);
  assert.deepEqual(panels.map((p) => [p.label, p.pressure]), [['a', 2e-3], ['b', 2e-4]]);
  const b = panels[1];
  assert.deepEqual(b.curves.map((c) => c.value), [0, 0.1, 1]);
  const mu01 = b.curves[1];
  assert.deepEqual(mu01.x, [1e-4, 1e-2, 1]);
  assert.deepEqual(mu01.y, [1e-5, 0.002, -0.015]);
  assert.deepEqual(mu01.err, [null, 3e-4, 1e-3]);     // one seed: no bar
  assert.deepEqual(mu01.seeds, [1, 3, 3]);
  assert.equal(mu01.jobIds[1].length, 3);
  const a = panels[0];
  const aMu01 = a.curves.find((c) => c.value === 0.1);
  assert.deepEqual([aMu01.x.length, aMu01.dropped], [0, 1]);  // its only point has no δφ yet
  // Every point of the panel is one of the report's, unchanged.
  const n = b.curves.reduce((s, c) => s + c.x.length, 0);
  assert.equal(n, REPORT.points.filter((p) => p.pressure === 2e-4 && p.delta_phi !== null).length);
  // A pressure with no points at all: no curves, nothing thrown.
  assert.deepEqual(r.deltaPhiCurves(REPORT, { pressure: 7e-3 }, 'mu'), []);
  // γ = 0 cannot sit on the log axis.
  const z = r.deltaPhiCurves({ points: [PT(2e-3, 1, 0, 0.0, 1e-5), PT(2e-3, 1, 1e-3, 0.001, 1e-5)] }, { pressure: 2e-3 }, 'mu');
  assert.deepEqual([z[0].x, z[0].dropped], [[1e-3], 1]);
});

test('report: Fig. 3 from delta_phi_max, μ = 0 off the log axis, incomplete grids flagged', () => {
  const f3 = r.fig3Curves(REPORT);
  assert.deepEqual(f3.map((c) => c.value), [2e-4, 2e-3]);
  const low = f3[0];
  assert.deepEqual(low.x, [0.1, 1]);
  assert.deepEqual(low.y, [0.002, 0.0]);
  assert.deepEqual(low.err, [3e-4, 1e-5]);
  assert.deepEqual(low.gamma, [1e-2, 1e-4]);
  assert.deepEqual(low.offAxis.map((x) => [x.mu, x.delta_phi]), [[0, 0.003]]);
  const high = f3[1];
  assert.deepEqual(high.x, [1]);                      // μ = 0.1 has no maximum yet
  assert.deepEqual(high.err, [null]);
  assert.deepEqual(high.offAxis.map((x) => x.complete), [false]);
  // On a linear axis μ = 0 is a point like the others.
  assert.deepEqual(r.fig3Curves(REPORT, { logX: false })[0].x, [0, 0.1, 1]);
  assert.deepEqual(r.fig3Curves({}), []);
});

test('report: Fig. 4 at μ = 1, one curve per P̂', () => {
  const f4 = r.fig4Curves(REPORT);
  assert.equal(f4.mu, 1);
  assert.deepEqual(f4.curves.map((c) => c.value), [2e-5, 2e-4, 2e-3]);
  assert.deepEqual(f4.curves[0].x, [1e-2, 1]);
  assert.deepEqual(f4.curves[2].y, [0.0, -0.001, -0.025]);
  assert.deepEqual(f4.curves[2].err, [1e-5, 2e-4, 2e-3]);
});

test('report: γ_c and γ_S against P̂ at μ = 1 with their grid brackets; undefined ones noted', () => {
  const cs = r.criticalStrainSeries(REPORT);
  assert.deepEqual(cs.gammaC.x, [2e-4, 2e-3]);
  assert.deepEqual(cs.gammaC.y, [1e-2, 1e-2]);
  assert.deepEqual(cs.gammaC.minus, [1e-2 - 1e-4, 1e-2 - 1e-4]);
  assert.deepEqual(cs.gammaC.plus, [0, 0]);
  assert.deepEqual(cs.gammaS.x, [2e-3]);
  assert.ok(Math.abs(cs.gammaS.minus[0] - (3e-3 - 1e-4)) < 1e-15 && Math.abs(cs.gammaS.plus[0] - (1e-2 - 3e-3)) < 1e-15);
  assert.deepEqual(cs.notes.map((n) => [n.pressure, n.which]), [[2e-5, 'γ_c'], [2e-4, 'γ_S']]);
  // γ_Y (claim 10) where the report has it; an older report without it has none.
  assert.deepEqual(cs.gammaY.x, [2e-3]);
  assert.deepEqual(cs.gammaY.y, [5e-3]);
  assert.ok(Math.abs(cs.gammaY.minus[0] - (5e-3 - 1e-4)) < 1e-15 && Math.abs(cs.gammaY.plus[0] - (1e-2 - 5e-3)) < 1e-15);
  assert.deepEqual(cs.slopes, { gamma_s: 1.1, gamma_c: 0.05, pressures: [2e-4, 2e-3] });
  assert.deepEqual(r.criticalStrainSeries(REPORT, 0.1).gammaC.x, [2e-4]);
  assert.deepEqual(r.criticalStrainSeries({}).gammaC, { x: [], y: [], minus: [], plus: [] });
});

test('report: the claims in id order with their verdict classes; counts', () => {
  const rows = r.claimRows(REPORT);
  assert.deepEqual(rows.map((c) => c.id), [1, 2, 3, 4, 5, 6, 7]);
  assert.deepEqual(rows.slice(0, 3).map((c) => c.verdictClass), ['verdict-holds', 'verdict-fails', 'verdict-undecided']);
  assert.equal(rows[4].parts.length, 1);
  assert.equal(rows[6].slopes.gamma_s, 1.1);
  assert.equal(rows[0].test, 'one-sided, 2σ');
  assert.deepEqual(r.verdictCounts(REPORT), { holds: 1, fails: 1, 'not enough data': 5 });
  assert.deepEqual(r.claimRows({}), []);
});

test('report: the fidelity rows and the cost in hours', () => {
  const f = Object.fromEntries(r.fidelityRows(REPORT));
  assert.equal(f['N (bulk disks)'], '64');
  assert.equal(f['Ω/2π'], '0.01');
  assert.equal(f.cycles, '1 transient + 2 measured');
  assert.equal(f.seeds, '3');
  assert.equal(f['friction while growing'], 'frictionless (0)');
  assert.equal(f['friction while relaxing under P'], 'with the contacts\' μ (1)');
  assert.equal(f['relaxation, at least'], '0 steps');
  assert.equal(Object.fromEntries(r.fidelityRows({}))['N (bulk disks)'], '—');
  assert.equal(Object.fromEntries(r.fidelityRows({}))['contact law'], '—');
  const hertz = { fidelity: { normal_law: 1, youngs_modulus: 50, poisson_ratio: 0.3, hertz_damping: 110, hertz_x_gamma: 1 } };
  assert.equal(Object.fromEntries(r.fidelityRows(hertz))['contact law'], 'Hertz–Mindlin (E 50, ν 0.3, η_n0 110, x_γ 1)');
  assert.match(Object.fromEntries(r.fidelityRows({ fidelity: { normal_law: 0 } }))['contact law'], /linear/);
  const c = r.costSummary(REPORT);
  assert.deepEqual([c.results, c.cpuHours], [34, 2]);
  assert.equal(r.formatHours(2), '2.00 h');
  assert.equal(r.formatHours(1 / 3600), '1.0 s');
  assert.equal(r.formatHours(null), '—');
});

test('report: the axes span the campaign\'s grid, padded in log units', () => {
  assert.deepEqual(r.gridValues(REPORT, 'gamma'), [1e-4, 1e-2, 1]);
  assert.deepEqual(r.gridValues(REPORT, 'pressure'), [2e-5, 2e-4, 2e-3]);
  assert.deepEqual(r.gridValues({ points: REPORT.points }, 'mu'), [0, 0.1, 1]);
  const [lo, hi] = r.logRange([1e-4, 1e-2, 1, 0]);
  assert.ok(Math.abs(lo - (-4.6)) < 1e-12 && Math.abs(hi - 0.6) < 1e-12, `${lo} ${hi}`);
  assert.deepEqual(r.logRange([1e-2]), [-2.2, -1.8]);
  assert.equal(r.logRange([0]), null);
});

test('report: colours per value are stable across panels', () => {
  const c = r.colourIndex([1, 0.1, 0, 0.1, 1.0000000001]);
  assert.deepEqual([c(0), c(0.1), c(1)], [0, 1, 2]);
});

test('HTML download: the JSON goes in verbatim unless it could close the script; Plotly SVG made scalable', () => {
  const text = JSON.stringify(REPORT);
  assert.deepEqual(r.scriptSafeJson(text), { text, escaped: false });   // "δφ < 0" is harmless
  const bad = '{"a": "x </script><script>alert(1)</script> <!-- y", "b": "</SCRIPT"}';
  const safe = r.scriptSafeJson(bad);
  assert.equal(safe.escaped, true);
  assert.ok(!/<\/script|<script|<!--/i.test(safe.text));
  assert.deepEqual(JSON.parse(safe.text), JSON.parse(bad));
  const url = 'data:image/svg+xml,' + encodeURIComponent('<svg class="main-svg" xmlns="http://www.w3.org/2000/svg" width="620" height="430" style=""><g/></svg>');
  const svg = r.scalableSvg(url);
  assert.match(svg, /^<svg preserveAspectRatio="xMidYMid meet" viewBox="0 0 620 430" class="main-svg"/);
  assert.match(svg, / width="100%"/);
  assert.doesNotMatch(svg, / height="430"/);
  assert.equal(r.escapeHtml('<a href="x">&'), '&lt;a href=&quot;x&quot;&gt;&amp;');
});

// ---- an adaptive sweep (issue 18): GET /api/sweeps/{id}/refinement as the server answers it --
const REFINEMENT = {
  sweep_id: 3,
  goal: { delta_phi_error: 2e-4, gamma_resolution: 1.26, budget_cpu_s: 20000, max_seeds: 12, z: 2, max_rounds: 20 },
  state: 'refining', outcome: 'batch', reason: 'round 2: 9 jobs', round: 2, spent_cpu_s: 812.5, budget_cpu_s: 20000,
  rounds: [
    { round: 0, planned_at: 1766000000.5, jobs: 21, estimated_cpu_s: 70.2, spent_cpu_s: 0, outcome: 'batch', reason: 'the initial grid: 21 jobs',
      decisions: [{ kind: 'grid', pressure: 2e-4, mu: 1, gamma: null, seeds: [1, 2, 3], jobs: 21, reason: 'the initial grid: 7 γ × 3 seeds' }] },
    { round: 2, planned_at: 1766000100, jobs: 9, estimated_cpu_s: 30, spent_cpu_s: 89.5, outcome: 'batch', reason: 'round 2: 9 jobs',
      decisions: [
        { kind: 'gamma', pressure: 2e-4, mu: 1, gamma: 0.00316, seeds: [1, 2, 3], jobs: 3, reason: 'γ = 3.16e-3 inserted: δφ changes sign between 1e-3 and 1e-2 beyond 2σ' },
        { kind: 'seeds', pressure: 2e-4, mu: 0.1, gamma: 0.01, seeds: [4, 5], jobs: 2 },
      ] },
    { round: 1, planned_at: 1766000050, jobs: 6, estimated_cpu_s: 20, spent_cpu_s: 70, outcome: 'batch', reason: 'round 1: 6 jobs', decisions: [] },
  ],
  curves: [
    // Out of μ order on purpose; a μ with no γ_c; another P̂; μ = 0 (off a log μ axis).
    { pressure: 2e-4, mu: 1, points: 9, gamma_c: 0.42, gamma_c_bracket: [0.316, 0.562], gamma_c_resolved: false, gamma_c_note: '',
      peak_gamma: 0.0316, peak_bracket: [0.0178, 0.0562], delta_phi_max: 0.004, delta_phi_max_se: 0.0003, peak_resolved: true },
    { pressure: 2e-4, mu: 0.1, points: 7, gamma_c: 0.1, gamma_c_bracket: [0.0794, 0.126], gamma_c_resolved: true, gamma_c_note: '',
      peak_gamma: null, peak_bracket: null, delta_phi_max: null, delta_phi_max_se: null, peak_resolved: false,
      peak_note: 'no compaction: the largest δφ is not significantly positive' },
    { pressure: 2e-4, mu: 0.3, points: 7, gamma_c: null, gamma_c_bracket: null, gamma_c_resolved: false, gamma_c_note: 'δφ never significantly negative',
      peak_gamma: 0.01, peak_bracket: null, delta_phi_max: 0.002, delta_phi_max_se: null, peak_resolved: false },
    { pressure: 2e-3, mu: 1, points: 5, gamma_c: 0.05, gamma_c_bracket: [0.02, 0.1], gamma_c_resolved: false, gamma_c_note: '' },
    { pressure: 2.00000000001e-4, mu: 0, points: 5, gamma_c: 0.2, gamma_c_bracket: [0.1, 0.4], gamma_c_resolved: true, gamma_c_note: '' },
  ],
};

test('refinement: which sweeps have a goal; a total from the counts an event carries', () => {
  assert.equal(rf.hasGoal({ id: 1, spec: {} }), false);
  assert.equal(rf.hasGoal({ id: 1, refinement: { round: 0 } }), true);
  assert.equal(rf.hasGoal({ id: 1, spec: { goal: { gamma_resolution: 2 } } }), true);
  assert.equal(rf.hasGoal(null), false);
  assert.equal(rf.countsTotal({ queued: 3, running: 1, done: 10, failed: 0, cancelled: 2 }), 16);
  assert.equal(rf.countsTotal(undefined), 0);
});

test('refinement: the goal\'s rows, unset targets said so; spent against the budget', () => {
  const rows = Object.fromEntries(rf.goalRows(REFINEMENT.goal));
  assert.match(rows['δφ error target'], /^2e-4 /);
  assert.equal(rows['γ resolution'], '× 1.26 in γ0,eff');
  assert.equal(rows.budget, '20000 CPU s');
  assert.equal(rows['seeds at most'], '12');
  assert.equal(rows.significance, '2 σ');
  assert.equal(rows['rounds at most'], '20');
  const bare = Object.fromEntries(rf.goalRows({ gamma_resolution: 3, delta_phi_error: null, budget_cpu_s: null }));
  assert.match(bare['δφ error target'], /^none/);
  assert.equal(bare.budget, 'none');
  const s = rf.spentSummary(812.5, 20000);
  assert.equal(s.text, '812.5 of 20000 CPU s (4.1 %)');
  assert.ok(Math.abs(s.fraction - 812.5 / 20000) < 1e-15);
  assert.equal(s.over, false);
  const over = rf.spentSummary(25000, 20000);
  assert.equal(over.fraction, 1);
  assert.equal(over.over, true);
  assert.deepEqual(rf.spentSummary(3.14159, null), { text: '3.14 CPU s (no budget)', fraction: null });
  assert.equal(rf.spentSummary(undefined, 0).text, '0 CPU s (no budget)');
  assert.equal(rf.outcomeText('budget'), 'the budget is spent');
  assert.equal(rf.outcomeText('something new'), 'something new');
});

test('refinement: rounds newest first, each with its jobs, outcome, reason and its decisions\' reasons', () => {
  const items = rf.roundItems(REFINEMENT);
  assert.deepEqual(items.map((i) => i.round), [2, 1, 0]);
  // A round's spent_cpu_s: the sweep's when it was planned (0 for the grid).
  assert.equal(items[0].head, 'Round 2 · 9 jobs · estimated 30 CPU s · planned after 89.5 CPU s spent');
  assert.equal(items[1].head, 'Round 1 · 6 jobs · estimated 20 CPU s · planned after 70 CPU s spent');
  assert.equal(items[2].head, 'Round 0 · 21 jobs · estimated 70.2 CPU s');
  assert.deepEqual(items.map((i) => i.open), [true, false, false]);
  assert.equal(items[0].outcome, 'batch');
  assert.equal(items[0].reason, 'round 2: 9 jobs');
  assert.equal(items[0].plannedAt, 1766000100);
  assert.deepEqual(items[0].decisions.map((d) => d.kind), ['gamma', 'seeds']);
  assert.equal(items[0].decisions[0].text, 'γ = 3.16e-3 inserted: δφ changes sign between 1e-3 and 1e-2 beyond 2σ');
  // Without a reason: what it did, where.
  assert.equal(items[0].decisions[1].text, 'seeds at P̂ 2e-4, μ 0.1, γ 0.01: 2 jobs');
  assert.deepEqual(items[1].decisions, []);
  assert.deepEqual(rf.roundItems({}), []);
  // A stopped refinement's last round adds no jobs: it is open, and so is the newest that decided something.
  const stopped = rf.roundItems({ rounds: [...REFINEMENT.rounds,
    { round: 3, jobs: 0, estimated_cpu_s: 0, spent_cpu_s: 900, outcome: 'goal', reason: 'goal met', decisions: [] }] });
  assert.equal(stopped[0].head, 'Round 3 · no jobs · planned after 900 CPU s spent');
  assert.deepEqual(stopped.map((i) => [i.round, i.open]), [[3, true], [2, true], [1, false], [0, false]]);
  assert.equal(REFINEMENT.rounds[0].round, 0, 'the answer itself is left in its order');
});

test('refinement: the curves\' table rows by P̂ then μ, brackets and resolution shown', () => {
  const rows = rf.curveRows(REFINEMENT);
  assert.deepEqual(rows.map((c) => [c.pressure, c.mu]), [[2e-4, 0.1], [2e-4, 0.3], [2e-4, 1], [2.00000000001e-4, 0], [2e-3, 1]]);
  const mu1 = rows[2];
  assert.equal(mu1.gammaC, '0.42 [0.316, 0.562]');
  assert.equal(mu1.peakNote, '');
  assert.equal(mu1.gammaCResolved, false);
  assert.equal(mu1.peak, '0.0316 [0.0178, 0.0562]');
  assert.equal(mu1.peakResolved, true);
  assert.equal(mu1.deltaPhiMax, '0.004 ± 3e-4');
  assert.equal(rows[1].gammaC, null);
  assert.equal(rows[1].gammaCNote, 'δφ never significantly negative');
  assert.equal(rows[1].peak, '0.01');
  assert.equal(rows[0].peak, null);
  assert.equal(rows[0].peakNote, 'no compaction: the largest δφ is not significantly positive');
  assert.equal(rows[0].deltaPhiMax, '—');
});

test('phase diagram boundary: γ_c(μ) at the chosen P̂, sorted by μ, brackets as bars and a closed band', () => {
  const b = rf.boundarySeries(REFINEMENT.curves, 2e-4, { logMu: true });
  // μ = 0.3 has no γ_c; μ = 0 (P̂ equal to 9 digits) cannot sit on a log μ axis; P̂ 2e-3 is another panel.
  assert.deepEqual(b.gammaC.y, [0.1, 1]);
  assert.deepEqual(b.gammaC.x, [0.1, 0.42]);
  assert.deepEqual(b.gammaC.lo, [0.0794, 0.316]);
  assert.deepEqual(b.gammaC.hi, [0.126, 0.562]);
  assert.ok(Math.abs(b.gammaC.minus[1] - (0.42 - 0.316)) < 1e-15 && Math.abs(b.gammaC.plus[1] - (0.562 - 0.42)) < 1e-15);
  assert.deepEqual(b.gammaC.resolved, [true, false]);
  assert.match(b.gammaC.text[1], /γ_c 0\.42 at μ 1<br>between 0\.316 and 0\.562<br>not yet resolved/);
  // The band: lo up in μ, hi back down: a closed region plotly fills with fill: 'toself'.
  assert.deepEqual(b.band, { x: [0.0794, 0.316, 0.562, 0.126], y: [0.1, 1, 1, 0.1] });
  // The γ of δφ_max: where there is one; no bracket, no bar.
  assert.deepEqual(b.peak.y, [0.3, 1]);
  assert.deepEqual(b.peak.x, [0.01, 0.0316]);
  assert.deepEqual(b.peak.minus, [0, 0.0316 - 0.0178]);
  assert.deepEqual(b.peak.resolved, [false, true]);
  assert.deepEqual(b.notes, ['μ = 0 not on the log μ axis', 'no γ_c at μ = 0.3 (δφ never significantly negative)']);
  // On a linear μ axis μ = 0 is drawn.
  const lin = rf.boundarySeries(REFINEMENT.curves, 2e-4, { logMu: false });
  assert.deepEqual(lin.gammaC.y, [0, 0.1, 1]);
  assert.deepEqual(lin.band.y, [0, 0.1, 1, 1, 0.1, 0]);
  // One μ: a point with its bars, no band.
  const one = rf.boundarySeries(REFINEMENT.curves, 2e-3);
  assert.deepEqual(one.gammaC.x, [0.05]);
  assert.equal(one.band, null);
  assert.deepEqual([one.gammaC.minus[0], one.gammaC.plus[0]], [0.05 - 0.02, 0.1 - 0.05]);
  // A bracket given high first is still lo, hi; a missing or bad bracket: no bar.
  const odd = rf.boundarySeries([{ pressure: 1e-3, mu: 1, gamma_c: 0.3, gamma_c_bracket: [0.5, 0.2] },
    { pressure: 1e-3, mu: 2, gamma_c: 0.3, gamma_c_bracket: [0, 0.5] }], 1e-3);
  assert.deepEqual(odd.gammaC.lo, [0.2, 0.3]);
  assert.deepEqual(odd.gammaC.hi, [0.5, 0.3]);
  assert.deepEqual(odd.gammaC.minus, [0.3 - 0.2, 0]);
  assert.deepEqual(rf.boundarySeries(undefined, 1e-3), { gammaC: { x: [], y: [], minus: [], plus: [], lo: [], hi: [], resolved: [], text: [] },
    band: null, peak: { x: [], y: [], minus: [], plus: [], lo: [], hi: [], resolved: [], text: [] }, notes: [] });
});

console.log(`${count - failures}/${count} passed`);
process.exit(failures ? 1 : 0);
