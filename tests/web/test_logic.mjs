#!/usr/bin/env node
// The page's pure functions (web/js/sweepmath.js) in node, no browser: the form's axes and
// job count, the cost estimate, and the figures' grouping (Fig. 2, 3, 4, phase diagram).
//   node tests/web/test_logic.mjs
import assert from 'node:assert/strict';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const m = await import(pathToFileURL(path.join(here, '..', '..', 'web', 'js', 'sweepmath.js')).href);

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

console.log(`${count - failures}/${count} passed`);
process.exit(failures ? 1 : 0);
