#!/usr/bin/env node
// The page's live updates across a dropped network and a server restart, in a real browser,
// against a real dilatancy-server (issue 15). The page reaches the server through a TCP proxy
// in this process, which the test cuts (every connection closed, new ones refused) as a flaky
// network would.
//
//   node tests/web/test_events.mjs [--bin BUILD/bin] [--web REPO/web] [--artifacts DIR]
//                                  [--chromium /usr/bin/chromium] [--keep]
//
// 1. Network drop: the page is live on a running job; the proxy is cut; while it is cut a fake
//    worker heartbeats and finishes the job (events the page cannot see); the proxy comes back.
//    The page reconnects naming its last event (Last-Event-ID, seen in the proxied bytes) and
//    receives exactly the events it missed, the ones a reader naming that id gets from the
//    server — no resync, the job shown done.
// 2. Server restart: the server is stopped and started again on the same database (another
//    port: the proxy follows); a second job changes while the page is away. Its old id is from
//    another server run, so the server says "resync" and the page reloads: the job shown done.
// Every wait is bounded; the server is stopped at the end, also on failure.
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import {
  ARTIFACTS, KEEP, log, check, request, waitFor, sleep, startServer, waitForServer, stopServer, launch, openPage, shot,
  main,
} from './harness.mjs';

const TOTAL_TIMEOUT_MS = 150000;
const TINY = { n: 64, frequency: 0.01, transient_cycles: 1, measured_cycles: 2, samples_per_cycle: 10, growth_steps: 1000 };

// A TCP proxy on a loopback port to `target.port`, that can be cut and restored; it keeps what
// clients sent, for the test to read their request heads.
function startProxy(target) {
  const sockets = new Set();
  let cut = false;
  const sent = [];
  const server = net.createServer((client) => {
    if (cut) return client.destroy();
    const upstream = net.connect(target.port, '127.0.0.1');
    sockets.add(client);
    sockets.add(upstream);
    client.on('data', (d) => {
      sent.push(d.toString('latin1'));
      upstream.write(d);
    });
    upstream.on('data', (d) => client.write(d));
    const end = () => {
      client.destroy();
      upstream.destroy();
      sockets.delete(client);
      sockets.delete(upstream);
    };
    client.on('error', end);
    upstream.on('error', end);
    client.on('close', end);
    upstream.on('close', end);
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({
    port: server.address().port,
    sent,
    cut() {
      cut = true;
      for (const s of sockets) s.destroy();
      sockets.clear();
    },
    restore() {
      cut = false;
    },
    close() {
      this.cut();
      server.close();
    },
  })));
}

// The job and sweep events a reader naming `lastId` gets at once (the replay): read until the
// stream has been quiet for `quietMs` after its first event (the replay is written in one go;
// nothing else happens meanwhile), at most `maxMs` — not for a fixed time a loaded machine
// could cut short.
function replayAfter(port, lastId, quietMs = 1000, maxMs = 15000) {
  return new Promise((resolve) => {
    const sock = net.connect(port, '127.0.0.1', () => {
      sock.write(`GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\nLast-Event-ID: ${lastId}\r\n\r\n`);
    });
    let text = '';
    let quiet = null;
    const finish = () => {
      clearTimeout(quiet);
      clearTimeout(bound);
      sock.destroy();
      const ids = [];
      let resync = false;
      for (const block of text.split('\n\n')) {
        const id = /^id: (.*)$/m.exec(block);
        const ev = /^event: (.*)$/m.exec(block);
        if (ev && ev[1] === 'resync') resync = true;
        if (id && ev && (ev[1] === 'job' || ev[1] === 'sweep')) ids.push(id[1]);
      }
      resolve({ ids, resync });
    };
    const bound = setTimeout(finish, maxMs);
    sock.on('data', (d) => {
      text += d.toString('utf8');
      if (/^id: /m.test(text)) {
        clearTimeout(quiet);
        quiet = setTimeout(finish, quietMs);
      }
    });
    sock.on('error', () => {});
  });
}

async function statusOf(page) {
  return page.evaluate(() => {
    const s = document.getElementById('events-status');
    return { text: s.textContent, lastId: s.dataset.lastEventId || '', received: Number(s.dataset.received || 0),
      resyncs: Number(s.dataset.resyncs || 0) };
  });
}

async function run() {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'dilatancy-web-events-'));
  const logFile = path.join(ARTIFACTS, 'events-server.log');
  const target = { port: 0 };
  let proxy = null;
  let browser = null;
  try {
    startServer(tmp, { logFile, workers: 0, leaseS: 30 });
    target.port = await waitForServer(tmp, logFile);
    const version = (await request(target.port, 'GET', '/api/health')).json.engine.version;
    const worker = { worker_id: 'fake', host: 'test', engine_version: version };
    proxy = await startProxy(target);

    const sub = await request(target.port, 'POST', '/api/sweeps',
      { name: 'live', preset: 'draft', gamma: [0.01, 0.02], mu: [0.5], params: TINY });
    check(sub.status === 201, `submit: ${sub.text}`);
    const claim = (await request(target.port, 'POST', '/api/worker/claim', worker)).json.job;
    const beat = (job, fraction) => request(target.port, 'POST', `/api/worker/jobs/${job.id}/heartbeat`,
      { worker_id: 'fake', attempt: job.attempt, progress: { fraction } });
    check((await beat(claim, 0.1)).status === 200, 'heartbeat');

    browser = await launch();
    const { page, pageErrors } = await openPage(browser, proxy.port);
    await page.goto(`http://127.0.0.1:${proxy.port}/#/jobs/${claim.id}`);
    await waitFor('the page live', async () => (await statusOf(page)).text.includes('live'), 20000);
    check((await beat(claim, 0.2)).status === 200, 'heartbeat');
    await waitFor('the page to see an event', async () => (await statusOf(page)).received >= 1, 10000);

    // -- 1. the network drops; the job moves on and ends meanwhile --
    proxy.cut();
    await waitFor('the page to notice', async () => (await statusOf(page)).text.includes('reconnecting'), 10000);
    const before = await statusOf(page); // what it had when the network went
    log(`cut: the page had ${before.received} events, the last ${before.lastId}`);
    for (const f of [0.4, 0.6, 0.8]) check((await beat(claim, f)).status === 200, 'heartbeat while cut');
    const fake = { kind: 'stand-in', delta_phi: 1e-3, delta_phi_err: 1e-4, phi0: 0.84, storage_modulus: 0.01, loss_modulus: 0.001 };
    const prov = { host: 'test', started_at: 1.7e9, finished_at: 1.7e9 + 1, wall_time_s: 1,
      engine: { version, git_commit: 'test', build_type: 'test' } };
    const res = await request(target.port, 'POST', `/api/worker/jobs/${claim.id}/result`,
      { worker_id: 'fake', attempt: claim.attempt, result: fake, provenance: prov });
    check(res.status === 200, `result: ${res.text}`);
    const missed = await replayAfter(target.port, before.lastId);
    check(!missed.resync && missed.ids.length >= 4, `the server holds the missed events: ${JSON.stringify(missed)}`);
    const sentBefore = proxy.sent.length;
    proxy.restore();
    await waitFor('the page live again', async () => (await statusOf(page)).text.includes('live'), 40000);
    await waitFor('the missed events', async () => (await statusOf(page)).received >= before.received + missed.ids.length, 10000);
    const after = await statusOf(page);
    log(`back: ${after.received} events (${after.received - before.received} after the drop, ${missed.ids.length} missed), last ${after.lastId}, resyncs ${after.resyncs}`);
    check(after.resyncs === 0, 'a reconnection within the ring resyncs nothing');
    check(after.received === before.received + missed.ids.length, 'each missed event exactly once');
    check(after.lastId === missed.ids[missed.ids.length - 1], `the page's last event is the server's: ${after.lastId}`);
    const reconnect = proxy.sent.slice(sentBefore).join('').split('\r\n\r\n').find((h) => h.startsWith('GET /api/events'));
    check(reconnect && reconnect.includes(`Last-Event-ID: ${before.lastId}`), `the reconnection names the last event: ${reconnect}`);
    await waitFor('the job shown done', async () => (await page.textContent('#job-title')).includes('done'), 10000);
    await shot(page, 'events-after-drop.png');

    // -- 2. the server restarts; a job changes while the page is away --
    // The other job of the sweep, shown queued (a hash route: the page is not reloaded).
    const secondId = (await request(target.port, 'GET', `/api/sweeps/${sub.json.id}/jobs?state=queued`)).json.jobs[0].id;
    await page.evaluate((id) => { window.location.hash = `#/jobs/${id}`; }, secondId);
    await waitFor('the second job shown queued', async () => (await page.textContent('#job-title')).includes('queued'), 10000);
    proxy.cut();
    await stopServer();
    fs.rmSync(path.join(tmp, 'port'), { force: true });
    startServer(tmp, { logFile, workers: 0, leaseS: 30 });
    target.port = await waitForServer(tmp, logFile);
    const second = (await request(target.port, 'POST', '/api/worker/claim', worker)).json.job;
    check(second.id === secondId, `the second job claimed: ${JSON.stringify(second)}`);
    const res2 = await request(target.port, 'POST', `/api/worker/jobs/${second.id}/result`,
      { worker_id: 'fake', attempt: second.attempt, result: fake, provenance: prov });
    check(res2.status === 200, `second result: ${res2.text}`);
    proxy.restore();
    await waitFor('the page back after the restart', async () => (await statusOf(page)).text.includes('live'), 40000);
    await waitFor('the second job shown done', async () => (await page.textContent('#job-title')).includes('done'), 20000);
    const restarted = await statusOf(page);
    log(`after the restart: ${JSON.stringify(restarted)}`);
    check(restarted.resyncs === 1, 'an id from the previous server run asks for one resync');
    await shot(page, 'events-after-restart.png');
    check(pageErrors.filter((e) => !/ERR_|Failed to load|network/i.test(e)).length === 0, `page errors: ${pageErrors.join('; ')}`);
    return 'events';
  } finally {
    if (browser) await browser.close().catch(() => {});
    if (proxy) proxy.close();
    await stopServer();
    if (!KEEP) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

main(run, TOTAL_TIMEOUT_MS);
