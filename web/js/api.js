// The sweep service's REST API (server/API.md), as the page uses it.

export class ApiError extends Error {
  // status: HTTP status; field: the offending field's path ("gamma[1]", "params.dt") or null.
  constructor(status, message, field) {
    super(message);
    this.status = status;
    this.field = field ?? null;
  }
}

async function request(method, url, body) {
  return (await requestText(method, url, body)).data;
}

// As request, also giving the response's text exactly as received.
async function requestText(method, url, body) {
  // Never a cached answer: the report and the summaries move while jobs run.
  const init = { method, headers: {}, cache: 'no-store' };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  const token = sessionStorage.getItem('dilatancy-token');
  // Sent with reads too: a private server (--private) asks for it on every /api/ route.
  if (token) init.headers.Authorization = `Bearer ${token}`;
  let res;
  try {
    res = await fetch(url, init);
  } catch (e) {
    throw new ApiError(0, `cannot reach the server (${e.message})`, null);
  }
  const text = await res.text();
  let data = null;
  if (text) {
    try {
      data = JSON.parse(text);
    } catch {
      data = null;
    }
  }
  if (!res.ok) {
    const message = data && typeof data.error === 'string' ? data.error : `${res.status} ${res.statusText}`;
    throw new ApiError(res.status, message, data ? data.field : null);
  }
  return { text, data };
}

// Builds "?a=1&b=2" from an object, leaving out null, undefined and "" values.
export function query(params) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params || {})) {
    if (v === null || v === undefined || v === '') continue;
    q.set(k, String(v));
  }
  const s = q.toString();
  return s ? `?${s}` : '';
}

export const api = {
  health: () => request('GET', '/api/health'),
  presets: () => request('GET', '/api/presets'),
  resultFields: () => request('GET', '/api/result-fields'),
  sweeps: (tag) => request('GET', `/api/sweeps${query({ tag })}`),
  setNotes: (id, notes) => request('PATCH', `/api/sweeps/${id}`, notes),
  sweep: (id) => request('GET', `/api/sweeps/${id}`),
  study: (id) => request('GET', `/api/sweeps/${id}/study`),
  // A sweep with a goal: its rounds, decisions and curves (404 for a sweep without one).
  refinement: (id) => request('GET', `/api/sweeps/${id}/refinement`),
  submit: (spec) => request('POST', '/api/sweeps', spec),
  cancel: (id) => request('POST', `/api/sweeps/${id}/cancel`),
  retry: (id) => request('POST', `/api/sweeps/${id}/retry`),
  setPriority: (id, priority) => request('PATCH', `/api/sweeps/${id}`, { priority }),
  sweepJobs: (id, { state, limit, offset } = {}) =>
    request('GET', `/api/sweeps/${id}/jobs${query({ state, limit, offset })}`),
  job: (id) => request('GET', `/api/jobs/${id}`),
  snapshot: (id) => request('GET', `/api/jobs/${id}/snapshot`),
  results: (filters, limit, offset) => request('GET', `/api/results${query({ ...filters, limit, offset })}`),
  aggregate: (filters) => request('GET', `/api/results/aggregate${query(filters)}`),
  campaigns: () => request('GET', '/api/campaigns'),
  campaign: (id) => request('GET', `/api/campaigns/${id}`),
  campaignDryRun: (body) => request('POST', '/api/campaigns', { ...body, dry_run: true }),
  submitCampaign: (body) => request('POST', '/api/campaigns', body),
  // The report as the server sent it: {text (byte for byte, for the JSON download), data}.
  campaignReport: (id, phi0 = 'relaxed') => requestText('GET', `/api/campaigns/${id}/report${phi0 === 'relaxed' ? '' : `?phi0=${encodeURIComponent(phi0)}`}`),
  resultsCsvUrl: (filters) => `/api/results.csv${query(filters)}`,
};
