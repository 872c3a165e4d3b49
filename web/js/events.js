// One stream of /api/events for the whole page. Views subscribe to 'job' and 'sweep' events,
// and to 'open': the page (re)loads what it shows then — on the first connection, and when
// the server says 'resync' (it no longer holds the events this page missed, or it restarted).
// A reconnection names the last event seen (Last-Event-ID) and gets what it missed replayed,
// so nothing is refetched and no event is lost.
//
// Read with fetch, not EventSource: EventSource gives up for good on a 503 (the server's
// stream cap), cannot say when to retry (Retry-After), and cannot send the token a private
// server asks for.
const listeners = { job: new Set(), sweep: new Set(), open: new Set() };
let started = false;
let opened = false; // the first connection was made: later ones resume from lastEventId
let lastEventId = null;
let retryMs = 2000; // the server's "retry:" field overrides it
const kMaxBackoffMs = 30000;

function setStatus(text, ok) {
  const s = document.getElementById('events-status');
  if (!s) return;
  s.textContent = text;
  s.classList.toggle('bad', !ok);
}

// What this page has had from the stream, on #events-status for the curious (and the browser
// test): data-last-event-id, data-received (job and sweep events), data-resyncs.
const seen = { received: 0, resyncs: 0 };
function note() {
  const s = document.getElementById('events-status');
  if (!s) return;
  s.dataset.lastEventId = lastEventId ?? '';
  s.dataset.received = String(seen.received);
  s.dataset.resyncs = String(seen.resyncs);
}

function dispatch(kind, data) {
  for (const f of listeners[kind]) {
    try {
      f(data);
    } catch (e) {
      console.error(`events: ${kind} listener`, e);
    }
  }
}

// One SSE message (the lines before a blank line), as the HTML standard reads it.
function handleMessage(lines) {
  let event = 'message';
  let data = [];
  let id = null;
  for (const line of lines) {
    if (line === '' || line.startsWith(':')) continue;
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value.startsWith(' ')) value = value.slice(1);
    if (field === 'event') event = value;
    else if (field === 'data') data.push(value);
    else if (field === 'id') id = value;
    else if (field === 'retry' && /^\d+$/.test(value)) retryMs = Number(value);
  }
  if (id !== null) lastEventId = id;
  if (event === 'resync') {
    seen.resyncs += 1;
    note();
    return dispatch('open', null);
  }
  if (event !== 'job' && event !== 'sweep' || data.length === 0) return note();
  let parsed;
  try {
    parsed = JSON.parse(data.join('\n'));
  } catch {
    return note();
  }
  seen.received += 1;
  note();
  dispatch(event, parsed);
}

class Refused extends Error {
  constructor(status, retryAfterS) {
    super(`HTTP ${status}`);
    this.status = status;
    this.retryAfterS = retryAfterS;
  }
}

async function readStream() {
  const headers = { Accept: 'text/event-stream' };
  if (lastEventId) headers['Last-Event-ID'] = lastEventId;
  const token = sessionStorage.getItem('dilatancy-token');
  if (token) headers.Authorization = `Bearer ${token}`;
  const res = await fetch('/api/events', { headers, cache: 'no-store' });
  if (res.status !== 200) {
    const after = Number(res.headers.get('Retry-After'));
    throw new Refused(res.status, Number.isFinite(after) && after > 0 ? after : null);
  }
  setStatus('● live', true);
  if (!opened) {
    opened = true;
    dispatch('open', null);
  }
  const reader = res.body.getReader();
  const decoder = new TextDecoder();
  let text = '';
  let lines = [];
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    text += decoder.decode(value, { stream: true });
    let nl;
    while ((nl = text.indexOf('\n')) >= 0) {
      let line = text.slice(0, nl);
      text = text.slice(nl + 1);
      if (line.endsWith('\r')) line = line.slice(0, -1);
      if (line === '') {
        handleMessage(lines);
        lines = [];
      } else {
        lines.push(line);
      }
    }
  }
}

async function run() {
  let failures = 0;
  for (;;) {
    let waitMs;
    try {
      await readStream();
      failures = 0;
      waitMs = retryMs; // the server ended the stream (a restart): come back soon
    } catch (e) {
      failures += 1;
      // Jittered, growing waits: a hundred tabs must not come back in the same second.
      const backoff = Math.min(kMaxBackoffMs, retryMs * 2 ** Math.min(failures - 1, 4));
      waitMs = e instanceof Refused && e.retryAfterS ? e.retryAfterS * 1000 : backoff;
      waitMs = waitMs * (0.5 + Math.random());
      if (e instanceof Refused && e.status === 401) {
        setStatus('○ this server is private: set its token', false);
      } else {
        setStatus(`○ reconnecting in ${Math.round(waitMs / 1000)} s…`, false);
      }
    }
    await new Promise((r) => setTimeout(r, waitMs));
  }
}

export const events = {
  on(kind, f) {
    listeners[kind].add(f);
    return () => listeners[kind].delete(f);
  },
  start() {
    if (started || typeof fetch === 'undefined') return;
    started = true;
    run();
  },
};
