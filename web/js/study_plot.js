// The accuracy–cost plot of a study sweep (GET /api/sweeps/{id}/study): error of δφ against
// CPU seconds per setting, log–log, one curve per knob at the chosen reference point, the
// presets marked. The numbers are the server's (server/study_analysis.cpp); sweepmath's
// studyTraces only arranges them.
import { api } from './api.js';
import { el, num, plot } from './dom.js';
import { studyTraces, knobLabel } from './sweepmath.js';

const $ = (id) => document.getElementById(id);
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b'];
const view = { study: null, seq: 0 };

function draw() {
  const div = $('fig-study');
  const study = view.study;
  if (!study) {
    plot(div, [], { xaxis: { type: 'log' }, yaxis: { type: 'log' } });
    return;
  }
  const reference = Number($('study-reference').value || 0);
  const { curves, presets } = studyTraces(study, reference);
  const traces = curves.map((c, i) => ({
    type: 'scatter', mode: 'lines+markers', name: c.label, x: c.x, y: c.y,
    error_y: { type: 'data', array: c.err, visible: true, thickness: 1, width: 3 },
    marker: { color: PALETTE[i % PALETTE.length], size: 7, symbol: c.significant.map((s) => (s ? 'circle' : 'circle-open')) },
    line: { color: PALETTE[i % PALETTE.length] },
    text: c.values.map((v) => `${c.label} = ${num(v)}`),
    hovertemplate: '%{text}<br>%{x:.3g} CPU s<br>error %{y:.3g}<extra></extra>',
  }));
  if (presets.length) {
    traces.push({
      type: 'scatter', mode: 'markers+text', name: 'presets', x: presets.map((p) => p.x), y: presets.map((p) => p.y),
      error_y: { type: 'data', array: presets.map((p) => p.err ?? 0), visible: true, thickness: 1, width: 3 },
      text: presets.map((p) => (p.isReference ? `${p.name} (its std. error)` : p.name)),
      textposition: presets.map((p) => (p.isReference ? 'top left' : 'top center')),
      marker: { color: '#000', size: 13, symbol: presets.map((p) => (p.isReference ? 'star-open' : 'star')) },
      hovertemplate: '%{text}<br>%{x:.3g} CPU s per job<br>%{y:.3g}<extra></extra>',
    });
  }
  plot(div, traces, {
    xaxis: { type: 'log', exponentformat: 'e', title: { text: 'CPU seconds per setting (one core; seeds: all its runs)' } },
    yaxis: { type: 'log', exponentformat: 'e', title: { text: 'error of δφ: |δφ − δφ_ref|' } },
  });
  const ref = (study.references || []).find((r) => r.index === reference);
  $('study-status').textContent =
    `${study.jobs_finished} of ${study.jobs} jobs finished` +
    (ref ? ` · P̂ = ${num(ref.pressure)}, γ0,eff = ${num(ref.gamma)}, μ = ${num(ref.mu)}` : '') +
    ` · each knob against its accurate end (${[...new Set(curves.map((c) => knobLabel(c.knob)))].join(', ')}), presets against ${study.reference_preset ?? '—'}` +
    ' · error bars: combined standard error; open circles: not significant (< 2 σ)';
}

async function loadStudy() {
  const id = $('study-sweep').value;
  const seq = ++view.seq;
  if (!id) {
    view.study = null;
    draw();
    return;
  }
  try {
    const study = await api.study(id);
    if (seq !== view.seq) return;
    view.study = study;
    const sel = $('study-reference');
    const kept = sel.value;
    sel.replaceChildren(...(study.references || []).map((r) =>
      el('option', { value: String(r.index) }, `P̂ ${num(r.pressure)} · γ ${num(r.gamma)} · μ ${num(r.mu)}`)));
    if ([...sel.options].some((o) => o.value === kept)) sel.value = kept;
    draw();
  } catch (e) {
    $('study-status').textContent = `cannot load the study: ${e.message}`;
  }
}

// Called when the figures view opens: lists the study sweeps, newest first.
export async function showStudyPlot() {
  try {
    const r = await api.sweeps();
    const studies = (r.sweeps || []).filter((s) => s.spec && s.spec.study);
    const sel = $('study-sweep');
    const kept = sel.value;
    sel.replaceChildren(...studies.map((s) => el('option', { value: String(s.id) }, `sweep #${s.id} ${s.name}`)));
    $('study-card').hidden = studies.length === 0;
    if (!studies.length) return;
    sel.value = [...sel.options].some((o) => o.value === kept) ? kept : String(studies[0].id);
    await loadStudy();
  } catch {
    // the other figures work without it
  }
}

export function initStudyPlot() {
  $('study-sweep').addEventListener('change', loadStudy);
  $('study-reference').addEventListener('change', draw);
}
