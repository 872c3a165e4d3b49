// The page: a hash router over six views, one EventSource for live updates, the health line.
import { api } from './api.js';
import { events } from './events.js';
import { initForm } from './form.js';
import { initSweeps } from './sweeps.js';
import { initSweepView, showSweep } from './sweep_view.js';
import { initJobView, showJob, hideJob } from './job_view.js';
import { initFigures, showFigures } from './figures.js';
import { initCampaignForm, refreshCampaignPreview } from './campaign_form.js';
import { initCampaigns, showCampaigns } from './campaigns.js';
import { initReportView, showCampaign, hideCampaign } from './report_view.js';
import { el } from './dom.js';

const views = ['home', 'sweep', 'job', 'figures', 'campaigns', 'campaign'];
// The nav entry each view lights up.
const NAV = { home: 'home', sweep: 'home', job: null, figures: 'figures', campaigns: 'campaigns', campaign: 'campaigns' };
const state = { health: null };

function parseHash() {
  const h = location.hash.replace(/^#\/?/, '');
  const [path, qs] = h.split('?');
  const parts = path.split('/').filter(Boolean);
  const params = new URLSearchParams(qs || '');
  if (parts[0] === 'sweeps' && parts[1]) return { view: 'sweep', id: Number(parts[1]), params };
  if (parts[0] === 'jobs' && parts[1]) return { view: 'job', id: Number(parts[1]), params };
  if (parts[0] === 'figures') return { view: 'figures', params };
  if (parts[0] === 'campaigns' && parts[1]) return { view: 'campaign', id: Number(parts[1]), params };
  if (parts[0] === 'campaigns') return { view: 'campaigns', params };
  return { view: 'home', params };
}

function route() {
  const r = parseHash();
  for (const v of views) document.getElementById(`view-${v}`).hidden = v !== r.view;
  for (const a of document.querySelectorAll('[data-nav]')) a.classList.toggle('active', a.dataset.nav === NAV[r.view]);
  if (r.view !== 'job') hideJob();
  if (r.view !== 'campaign') hideCampaign();
  if (r.view === 'sweep') showSweep(r.id);
  else if (r.view === 'job') showJob(r.id);
  else if (r.view === 'figures') showFigures(r.params);
  else if (r.view === 'campaigns') showCampaigns();
  else if (r.view === 'campaign') showCampaign(r.id, r.params);
  else if (r.view === 'home' && state.routed) refreshCampaignPreview();
  state.routed = true;
  document.body.dataset.view = r.view;
}

async function refreshHealth() {
  const box = document.getElementById('health');
  try {
    const h = await api.health();
    state.health = h;
    const w = h.workers || {};
    box.textContent = `engine ${h.engine?.version ?? '?'} · workers ${w.active ?? 0} active / ${w.local ?? 0} local`;
    box.title = `engine ${h.engine?.version} (${h.engine?.git_commit}, ${h.engine?.build_type})`;
    box.classList.remove('bad');
  } catch (e) {
    box.textContent = e.status === 401 ? 'this server is private: give its token (the token button)'
      : `server unreachable: ${e.message}`;
    box.classList.add('bad');
  }
  document.dispatchEvent(new CustomEvent('health', { detail: state.health }));
}

function initToken() {
  const b = document.getElementById('token-button');
  const show = () => {
    b.textContent = sessionStorage.getItem('dilatancy-token') ? 'token ✓' : 'token';
  };
  b.addEventListener('click', () => {
    const t = prompt('Bearer token for POST and PATCH, and for reads on a private server (empty: none). Kept for this tab only.',
      sessionStorage.getItem('dilatancy-token') || '');
    if (t === null) return;
    if (t) sessionStorage.setItem('dilatancy-token', t);
    else sessionStorage.removeItem('dilatancy-token');
    show();
  });
  show();
}

function checkPlotly() {
  if (window.Plotly) return;
  const banner = document.getElementById('banner');
  banner.hidden = false;
  banner.replaceChildren(el('span', {}, 'plotly.js did not load from /vendor/plotly/plotly.min.js: run ',
    el('code', {}, 'npm ci'), ' in the repository root and restart the server. Plots are off; everything else works.'));
}

function start() {
  checkPlotly();
  initToken();
  initForm();
  initSweeps();
  initSweepView();
  initJobView();
  initFigures();
  initCampaignForm();
  initCampaigns();
  initReportView();
  events.start();
  refreshHealth();
  setInterval(refreshHealth, 15000);
  window.addEventListener('hashchange', route);
  route();
}

// plotly's classic script is deferred, like this module: both have run by DOMContentLoaded.
if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
