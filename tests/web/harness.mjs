// What the browser tests share (test_page.mjs, test_report.mjs): the command line, loopback
// HTTP to the server, bounded waits, a real dilatancy-server with real workers on a temporary
// database (stopped at the end, also on failure, killed if the runner dies), Debian's chromium
// through npm playwright-core, screenshots, and a watchdog. Runs on node 18.
//
// Options (and their environment variables): --bin BUILD/bin (DILATANCY_BIN), --web REPO/web
// (DILATANCY_WEB), --artifacts DIR (DILATANCY_WEB_ARTIFACTS), --chromium /usr/bin/chromium
// (CHROMIUM), --keep (keep the temporary database).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const repo = path.resolve(here, '..', '..');

function option(name, env, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  if (i >= 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  if (env && process.env[env]) return process.env[env];
  return fallback;
}
export const BIN = path.resolve(option('bin', 'DILATANCY_BIN', path.join(repo, 'build', 'bin')));
export const WEB = path.resolve(option('web', 'DILATANCY_WEB', path.join(repo, 'web')));
export const ARTIFACTS = path.resolve(option('artifacts', 'DILATANCY_WEB_ARTIFACTS', path.join(repo, 'build', 'web-artifacts')));
export const CHROMIUM = option('chromium', 'CHROMIUM', '/usr/bin/chromium');
export const KEEP = process.argv.includes('--keep');

const t0 = Date.now();
export const log = (...a) => console.log(`[${((Date.now() - t0) / 1000).toFixed(1).padStart(5)} s]`, ...a);
export class Failure extends Error {}
export function check(cond, message) {
  if (!cond) throw new Failure(message);
}
export const relClose = (a, b, tol = 1e-12) => a === b || Math.abs(a - b) <= tol * Math.max(Math.abs(a), Math.abs(b));
export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// ---- loopback HTTP to the server (node's http: no global fetch needed) --------------------
// Resolves {status, text, json, headers, bytes} (bytes: the body as received, a Buffer).
// A connection per request (agent: false): node 20's global agent keeps sockets alive, and one
// reused just as the server closes it after its 2 s idle limit fails with "socket hang up" — a
// race of the test's client with the clock, not a failure of the server.
export function request(port, method, urlPath, body) {
  return new Promise((resolve, reject) => {
    const data = body === undefined ? null : Buffer.from(JSON.stringify(body));
    const req = http.request({
      host: '127.0.0.1', port, method, path: urlPath, timeout: 10000, agent: false,
      headers: data ? { 'Content-Type': 'application/json', 'Content-Length': data.length } : {},
    }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => {
        const bytes = Buffer.concat(chunks);
        const text = bytes.toString('utf8');
        let json = null;
        try {
          json = JSON.parse(text);
        } catch {
          json = null;
        }
        resolve({ status: res.statusCode, text, json, headers: res.headers, bytes });
      });
    });
    req.on('timeout', () => req.destroy(new Error(`${method} ${urlPath}: timed out`)));
    req.on('error', reject);
    if (data) req.write(data);
    req.end();
  });
}

export async function waitFor(what, f, timeoutMs, everyMs = 100) {
  const end = Date.now() + timeoutMs;
  let last;
  while (Date.now() < end) {
    try {
      last = await f();
      if (last) return last;
    } catch (e) {
      last = e;
    }
    await sleep(everyMs);
  }
  throw new Failure(`timed out after ${timeoutMs} ms waiting for ${what}${last instanceof Error ? ` (${last.message})` : ''}`);
}

// ---- the server ---------------------------------------------------------------------------
let server = null;
let serverExited = null;
export const serverRunning = () => server !== null;

// Starts dilatancy-server on a free loopback port with `workers` local workers; its output goes
// to `logFile`. `env`: variables added to its environment and so its local workers' (the test
// hooks, engine/include/dilatancy/test_hooks.hpp). Returns nothing: waitForServer gives the port.
export function startServer(tmp, { logFile = path.join(ARTIFACTS, 'server.log'), workers = 2, leaseS = 3, env = {} } = {}) {
  const exe = path.join(BIN, 'dilatancy-server');
  check(fs.existsSync(exe), `no ${exe}: build first, or pass --bin DIR`);
  const out = fs.openSync(logFile, 'w');
  server = spawn(exe, [
    '--db', path.join(tmp, 'db.sqlite'), '--host', '127.0.0.1', '--port', '0',
    '--port-file', path.join(tmp, 'port'), '--workers', String(workers), '--web', WEB,
    // Workers heartbeat every lease/3 s: 1 s, so a running job's progress shows within seconds.
    '--lease-s', String(leaseS),
  ], { stdio: ['ignore', out, out], env: { ...process.env, ...env } });
  serverExited = new Promise((resolve) => server.on('exit', (code, signal) => resolve({ code, signal })));
  server.on('exit', () => {
    server = null;
  });
}

// The port from --port-file, once the server has written it.
export async function waitForServer(tmp, logFile = path.join(ARTIFACTS, 'server.log')) {
  const portFile = path.join(tmp, 'port');
  return waitFor('the server\'s port file', async () => {
    if (!server) throw new Failure(`the server exited at start; see ${logFile}`);
    return fs.existsSync(portFile) ? Number(fs.readFileSync(portFile, 'utf8').trim()) : 0;
  }, 20000);
}

export async function stopServer() {
  if (!server) return;
  const s = server;
  s.kill('SIGTERM');
  const done = await Promise.race([serverExited, sleep(8000).then(() => null)]);
  if (!done && server === s) {
    log('server did not stop within 8 s of SIGTERM: SIGKILL');
    s.kill('SIGKILL');
    await Promise.race([serverExited, sleep(3000)]);
  }
}

// A dead test runner must not leave a server behind.
export function killNow() {
  if (server) server.kill('SIGKILL');
}
process.on('exit', killNow);
for (const sig of ['SIGINT', 'SIGTERM', 'SIGHUP']) {
  process.on(sig, () => {
    killNow();
    process.exit(1);
  });
}

// ---- the browser --------------------------------------------------------------------------
export async function launch() {
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch (e) {
    throw new Failure(`cannot load playwright-core (run "npm ci" in ${repo}): ${e.message}`);
  }
  check(fs.existsSync(CHROMIUM), `no browser at ${CHROMIUM} (apt-get install -y chromium)`);
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking'],
    timeout: 60000,
  });
}

// A page that records its errors and may reach nothing but the server (anything else is
// refused and recorded in `offsite`). Console errors for refused requests (400) are expected.
export async function openPage(browser, port, { viewport = { width: 1400, height: 900 }, acceptDownloads = true } = {}) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1, acceptDownloads });
  const page = await context.newPage();
  page.setDefaultTimeout(20000);
  const pageErrors = [];
  const offsite = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of 400 \(Bad Request\)/.test(m.text())) pageErrors.push(`console: ${m.text()}`);
  });
  page.on('dialog', (d) => d.accept());
  await page.route('**/*', (route) => {
    const u = new URL(route.request().url());
    if (u.protocol === 'blob:' || u.protocol === 'data:' || (u.hostname === '127.0.0.1' && Number(u.port) === port)) return route.continue();
    offsite.push(u.href);
    return route.abort();
  });
  return { context, page, pageErrors, offsite };
}

export async function shot(page, name, opts = {}) {
  const file = path.join(opts.dir ?? ARTIFACTS, name);
  if (opts.locator) await page.locator(opts.locator).screenshot({ path: file, timeout: 15000 });
  else await page.screenshot({ path: file, fullPage: opts.fullPage ?? true, timeout: 15000 });
  log(`screenshot ${file}`);
  return file;
}

// Runs the test under a watchdog; exit 0 on success, 1 on failure or past `timeoutMs`.
export function main(run, timeoutMs) {
  const watchdog = setTimeout(() => {
    console.error(`FAIL: the test ran past ${timeoutMs / 1000} s`);
    killNow();
    process.exit(1);
  }, timeoutMs);
  run().then((where) => {
    clearTimeout(watchdog);
    log(`PASS${where ? ` (${where})` : ''}`);
    process.exit(0);
  }, (e) => {
    clearTimeout(watchdog);
    console.error(`FAIL: ${e instanceof Failure ? e.message : e.stack || e}`);
    process.exit(1);
  });
}
