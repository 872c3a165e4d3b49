// Small DOM helpers shared by the views.
import { formatNumber } from './sweepmath.js';

// el('a', {href: '#', class: 'x', onclick: f, dataset: {id: 3}}, 'text', child, ...)
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') node.className = v;
    else if (k === 'dataset') Object.assign(node.dataset, v);
    else if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
    else if (k === 'text') node.textContent = v;
    else node.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return node;
}

export const num = (v, digits) => formatNumber(v, digits);

export function badge(state) {
  return el('span', { class: `badge state-${state}` }, state);
}

export function formatTime(t) {
  if (t === null || t === undefined) return '—';
  const d = new Date(t * 1000);
  return d.toLocaleString();
}

// A progress bar: segments for done / failed / cancelled jobs and the running fraction.
// role=progressbar with aria-valuenow = progress (0..1).
export function progressBar(progress, counts, total) {
  const bar = el('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': 0, 'aria-valuemax': 1 });
  updateProgressBar(bar, progress, counts, total);
  return bar;
}

export function updateProgressBar(bar, progress, counts, total) {
  const p = Math.max(0, Math.min(1, Number(progress) || 0));
  bar.setAttribute('aria-valuenow', String(p));
  bar.title = `${(100 * p).toFixed(1)} %`;
  const segs = [];
  if (counts && total > 0) {
    const done = (counts.done || 0) / total;
    const failed = (counts.failed || 0) / total;
    const cancelled = (counts.cancelled || 0) / total;
    const running = Math.max(0, p - done - failed - cancelled);
    segs.push(['done', done], ['failed', failed], ['cancelled', cancelled], ['running', running]);
  } else {
    segs.push(['running', p]);
  }
  let kids = bar.children;
  if (kids.length !== segs.length) {
    bar.replaceChildren(...segs.map(([k]) => el('span', { class: `seg seg-${k}` })));
    kids = bar.children;
  }
  segs.forEach(([, f], i) => {
    kids[i].style.width = `${(100 * f).toFixed(3)}%`;
  });
}

// A two-column table of key → value.
export function kvTable(rows) {
  return el('table', { class: 'kv' },
    el('tbody', {}, rows.filter(Boolean).map(([k, v]) => el('tr', {}, el('th', {}, k), el('td', {}, v)))));
}

export function download(filename, text, type = 'application/json') {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = el('a', { href: url, download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 5000);
}

// Calls f at most once per `ms`, the last call winning (trailing edge).
export function throttle(f, ms) {
  let timer = null;
  let last = 0;
  let pendingArgs = null;
  return (...args) => {
    pendingArgs = args;
    if (timer) return;
    const wait = Math.max(0, last + ms - Date.now());
    timer = setTimeout(() => {
      timer = null;
      last = Date.now();
      const a = pendingArgs;
      pendingArgs = null;
      f(...a);
    }, wait);
  };
}

export function plotly() {
  return window.Plotly || null;
}

// Plotly.react with the page's common layout; a no-op without plotly.
export function plot(div, traces, layout = {}, config = {}) {
  const P = plotly();
  if (!P) {
    div.textContent = 'plotly.js not loaded';
    return;
  }
  const base = {
    margin: { l: 64, r: 16, t: 12, b: 48 },
    font: { family: 'system-ui, -apple-system, "Segoe UI", sans-serif', size: 12 },
    paper_bgcolor: 'rgba(0,0,0,0)',
    plot_bgcolor: '#fff',
    legend: { orientation: 'v' },
    hovermode: 'closest',
  };
  P.react(div, traces, { ...base, ...layout }, { responsive: true, displaylogo: false, ...config });
}
