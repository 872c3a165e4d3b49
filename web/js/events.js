// One EventSource on /api/events for the whole page. Views subscribe to 'job' and 'sweep'
// events; 'open' fires on every (re)connection, after which views refetch what they show
// (events sent while disconnected are not replayed).
const listeners = { job: new Set(), sweep: new Set(), open: new Set() };
let source = null;

function setStatus(text, ok) {
  const s = document.getElementById('events-status');
  if (!s) return;
  s.textContent = text;
  s.classList.toggle('bad', !ok);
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

export const events = {
  on(kind, f) {
    listeners[kind].add(f);
    return () => listeners[kind].delete(f);
  },
  start() {
    if (source || typeof EventSource === 'undefined') return;
    source = new EventSource('/api/events');
    source.addEventListener('open', () => {
      setStatus('● live', true);
      dispatch('open', null);
    });
    source.addEventListener('error', () => setStatus('○ reconnecting…', false));
    for (const kind of ['job', 'sweep']) {
      source.addEventListener(kind, (ev) => {
        let data;
        try {
          data = JSON.parse(ev.data);
        } catch {
          return;
        }
        dispatch(kind, data);
      });
    }
  },
};
