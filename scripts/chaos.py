#!/usr/bin/env python3
"""Chaos run of the sweep service (issue 15, "Many faults at once"). Python 3 standard library only.

One sweep of short jobs runs twice, each time on a fresh database:

  1. clean: dilatancy-server --workers 0 and W standalone dilatancy-worker processes, no faults;
  2. chaos: the same, while
       - a worker is SIGKILLed every 1-5 s (seeded) and a new one started in its place,
       - the server is SIGKILLed and restarted K times (same --db, same --port),
       - a worker busy with a job is SIGSTOPped until its lease ran out and another worker took
         the job over, then SIGCONTinued (S times).

The faults are due at fractions of the jobs done, so the chaos run's workers are gated: every
run holds once past half its job (at the engine's first safe point there; the test hooks
DILATANCY_TEST_HOLD_AT and _RELEASE, engine/include/dilatancy/test_hooks.hpp; a release file
per worker) until this script lets it on, one run per worker at a time, between two looks at
the sweep. However fast the engine, the sweep then moves by a few jobs between looks, every
fault comes due while jobs are left, and a worker stopped or killed is mid-job as often as not.
While the server is down every gate is open (no job can be done then, and the runs that end
retry their deliveries); once the last fault is over they all stay open. A hold only waits: it
changes no bit of a result (the comparison with the clean run, which has no gates, shows that
too).

At the end of the chaos run it checks, and exits 1 on any violation:
  - the sweep is done, every job done, nothing failed, queued, running or cancelled;
  - every job has exactly one result: /api/results?sweep= has one row per job (no job id and no
    parameter point twice), /api/results holds one stored result per job, and the database file
    (PRAGMA integrity_check, the results table, each job's result_id, the counts kept per sweep
    and state against a full count) agrees;
  - the results are bit-identical to the clean run's: the result rows' numbers and each job's
    full engine result (GET /api/jobs/{id}, less its wall time) compared as exact JSON tokens;
  - attempts are accounted for: every claim the workers logged ("claimed job J (attempt A)")
    is an attempt the server counted (A <= the job's attempts, no (job, attempt) claimed twice),
    and a job's attempts exceed the claims the workers saw only by claims whose answer a server
    SIGKILL cut off (a bound is checked); the stored result was computed by a worker that
    claimed that job;
  - no process is left over: every process started here (each in its own process group) is
    reaped, no live process is left in any of those groups or names the run's folder, and a
    killed worker leaves nothing behind (the engine runs in the worker's own process, as a
    thread: worker/job_runner.cpp);
  - no process exited on its own (a crash), the server stops with exit 0 on SIGTERM at the end.

It prints a summary (kills of workers and of the server, stops, jobs, attempts, lost, duplicated,
wall time). Every wait has a timeout, the whole run has a deadline (--deadline-s), and on any exit
(a failure, Ctrl-C, SIGTERM) everything started here is SIGKILLed and reaped; the children also
get PDEATHSIG SIGKILL, so even a SIGKILLed script leaves nothing behind.

    scripts/chaos.py                 # full: 300 jobs, 3 workers, 5 server kills, 2 stops
    scripts/chaos.py --short         # test suite: 40 jobs, 2 workers, 2 server kills, 1 stop
    scripts/chaos.py --seed 7 --summary examples/chaos/full-run.txt

Exit status: 0 all checks passed, 1 a violation, 2 a bad command line or a setup failure
(binary missing, server never ready), 3 the deadline passed, 130 interrupted.
"""

import argparse
import ctypes
import json
import math
import os
import random
import re
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


# ---- errors and bookkeeping ---------------------------------------------------------------------

class SetupError(Exception):
    """Something needed to run at all failed (exit 2)."""


class DeadlineExceeded(Exception):
    """The whole run's deadline passed (exit 3)."""


class Interrupted(Exception):
    """SIGINT / SIGTERM / SIGHUP (exit 130)."""


T0 = time.monotonic()
DEADLINE = [math.inf]  # monotonic seconds; set from --deadline-s
VERBOSE = [True]
URLS = []  # every service's http://127.0.0.1:PORT (the orphan check looks for it in command lines)


def log(msg):
    if VERBOSE[0]:
        print(f"[chaos {time.monotonic() - T0:7.2f}s] {msg}", flush=True)


def check_deadline(what=""):
    if time.monotonic() > DEADLINE[0]:
        raise DeadlineExceeded(f"the run's deadline passed{' while ' + what if what else ''}")


def bounded_sleep(s):
    check_deadline()
    time.sleep(max(0.0, min(s, DEADLINE[0] - time.monotonic())))


class Violations:
    def __init__(self):
        self.items = []

    def add(self, msg):
        self.items.append(msg)
        log("VIOLATION: " + msg)

    def __len__(self):
        return len(self.items)


# ---- processes ----------------------------------------------------------------------------------

_libc = None
try:
    _libc = ctypes.CDLL(None, use_errno=True)
except OSError:
    _libc = None
PR_SET_PDEATHSIG = 1


def _child_setup():
    # Runs in the child between fork and exec (subprocess's preexec_fn; start_new_session has
    # already made it a process group leader). PDEATHSIG: should this script be SIGKILLed, the
    # child goes with it.
    if _libc is not None:
        _libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


class Proc:
    """A child in its own session and process group (pgid = pid), output to a log file."""

    def __init__(self, registry, name, argv, log_path, env=None):
        self.name = name
        self.argv = argv
        self.log_path = log_path
        self.killed_by_us = False  # SIGKILL / SIGTERM sent here: an exit is expected
        self.stopped = False
        self.status = None  # the returncode once reaped
        with open(log_path, "ab") as out:
            self.popen = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                                          start_new_session=True, preexec_fn=_child_setup, env=env,
                                          close_fds=True)
        self.pid = self.popen.pid
        self.pgid = self.pid
        registry.append(self)

    def poll(self):
        if self.status is None:
            self.status = self.popen.poll()
        return self.status

    def alive(self):
        return self.poll() is None

    def signal(self, sig):
        if self.alive():
            try:
                os.kill(self.pid, sig)
            except ProcessLookupError:
                pass

    def kill(self, timeout=10.0):
        """SIGKILL and reap (bounded). True when reaped."""
        if self.alive():
            self.killed_by_us = True
            self.signal(signal.SIGKILL)
        return self.wait(timeout)

    def wait(self, timeout):
        if self.status is not None:
            return True
        try:
            self.status = self.popen.wait(timeout=timeout)
            return True
        except subprocess.TimeoutExpired:
            return False

    def log_text(self):
        try:
            with open(self.log_path, "r", errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def log_tail(self, lines=15):
        return "\n".join(self.log_text().splitlines()[-lines:])

    def describe_status(self):
        s = self.poll()
        if s is None:
            return "running"
        return f"killed by signal {-s}" if s < 0 else f"exited {s}"


def proc_table():
    """{pid: (pgid, state, cmdline)} of every process on the machine."""
    out = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        pid = int(entry)
        try:
            with open(f"/proc/{pid}/stat", "r") as f:
                stat = f.read()
            rest = stat[stat.rindex(")") + 2:].split()
            state, pgid = rest[0], int(rest[2])
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace").strip()
        except (OSError, ValueError, IndexError):
            continue
        out[pid] = (pgid, state, cmd)
    return out


def ancestors():
    """This process and the ones above it (a `timeout` or ctest whose command line names the
    run's folder is no leftover)."""
    out, pid = set(), os.getpid()
    while pid > 1 and pid not in out:
        out.add(pid)
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
            pid = int(stat[stat.rindex(")") + 2:].split()[1])
        except (OSError, ValueError, IndexError):
            break
    return out


def leftovers(procs, needles):
    """Live (non-zombie) processes in any of `procs`' process groups, or whose command line
    names one of `needles` (the run's folder, the servers' URLs): [(pid, pgid, state, cmdline)]."""
    pgids = {p.pgid for p in procs}
    mine = ancestors()
    found = []
    for pid, (pgid, state, cmd) in proc_table().items():
        if pid in mine or state == "Z":
            continue
        if pgid in pgids or any(n in cmd for n in needles):
            found.append((pid, pgid, state, cmd))
    return found


def group_empty(pgid, timeout=5.0):
    """Waits (bounded) until no live process is left in process group `pgid`."""
    end = time.monotonic() + timeout
    while True:
        live = [pid for pid, (g, st, _) in proc_table().items() if g == pgid and st != "Z"]
        if not live or time.monotonic() > end:
            return live
        time.sleep(0.05)


# ---- HTTP ---------------------------------------------------------------------------------------

def http(method, url, body=None, timeout=5.0):
    """(status, raw body bytes); status -1 when there was no answer."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        try:
            return e.code, e.read()
        except Exception:
            return e.code, b""
    except Exception:  # refused, reset, timed out: the server is down or busy
        return -1, b""


def raw_json(text):
    """JSON with every number kept as its exact token (for bit-for-bit comparisons)."""
    return json.loads(text, parse_float=lambda s: ("num", s), parse_int=lambda s: ("num", s))


class Api:
    def __init__(self, port):
        self.base = f"http://127.0.0.1:{port}"

    def get(self, path, timeout=5.0):
        return http("GET", self.base + path, timeout=timeout)

    def post(self, path, body, timeout=5.0):
        return http("POST", self.base + path, body, timeout=timeout)

    def get_json(self, path, timeout=10.0, tries=1):
        """Parsed JSON of a 200, else raises RuntimeError (after `tries` tries)."""
        last = None
        for i in range(tries):
            status, body = self.get(path, timeout=timeout)
            if status == 200:
                return json.loads(body), body
            last = f"GET {path}: {'no answer' if status < 0 else 'HTTP %d %s' % (status, body[:300])}"
            if i + 1 < tries:
                bounded_sleep(0.3)
        raise RuntimeError(last)

    def healthy(self):
        status, _ = self.get("/api/health", timeout=2.0)
        return status == 200


def pick_port():
    """A free loopback port below the kernel's ephemeral range (so no outgoing connection can
    take it while the server is down between kills), else whatever bind(0) gives."""
    lo = 32768
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            lo = int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        pass
    candidates = list(range(20000, lo)) if lo > 20500 else []
    random.SystemRandom().shuffle(candidates)
    for port in candidates[:200] + [0]:
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            s.bind(("127.0.0.1", port))
            return s.getsockname()[1]
        except OSError:
            continue
        finally:
            s.close()
    raise SetupError("no free port")


# ---- the service ----------------------------------------------------------------------------

class Service:
    """One database and port; the server (restartable) and the standalone workers."""

    def __init__(self, args, folder, registry, tag):
        self.args = args
        self.folder = folder
        self.registry = registry
        self.tag = tag
        os.makedirs(folder, exist_ok=True)
        self.db = os.path.join(folder, "db.sqlite")
        self.port_file = os.path.join(folder, "port")
        self.port = args.port or pick_port()
        self.api = Api(self.port)
        URLS.append(self.api.base)
        self.server = None
        self.servers = []  # every server process, in order
        self.workers = {}  # slot -> Proc
        self.all_workers = []  # every worker process, in order
        self.worker_ids = {}  # Proc -> --id
        self.generation = 0
        self.gates = None  # the chaos run's Gates: its workers' runs hold past half their job

    @property
    def url(self):
        return self.api.base

    def start_server(self):
        try:
            os.unlink(self.port_file)
        except FileNotFoundError:
            pass
        n = len(self.servers) + 1
        argv = [self.args.server_bin, "--db", self.db, "--host", "127.0.0.1", "--port", str(self.port),
                "--workers", "0", "--lease-s", str(self.args.lease_s), "--max-attempts", str(self.args.max_attempts),
                "--port-file", self.port_file]
        p = Proc(self.registry, f"{self.tag}-server-{n}", argv, os.path.join(self.folder, f"server-{n}.log"))
        self.server = p
        self.servers.append(p)
        return p

    def server_ready(self):
        return self.server is not None and self.server.alive() and os.path.exists(self.port_file) and self.api.healthy()

    def wait_server_ready(self, timeout):
        end = time.monotonic() + timeout
        while not self.server_ready():
            check_deadline("waiting for the server")
            if not self.server.alive():
                raise SetupError(f"{self.server.name} exited ({self.server.describe_status()}) before it answered:\n"
                                 + self.server.log_tail())
            if time.monotonic() > end:
                raise SetupError(f"{self.server.name} did not answer within {timeout:.0f} s:\n" + self.server.log_tail())
            time.sleep(0.05)

    def start_worker(self, slot):
        self.generation += 1
        wid = f"{self.tag}-w{slot}-{self.generation}"
        # No checkpoints (in either run): a gated run would write one at every gate (a hold
        # checkpoints first) and a killed job would go on from it; without gates a job of a
        # fraction of a second never reaches the default period (300 s) either.
        argv = [self.args.worker_bin, "--server", self.url, "--id", wid, "--poll-s", "0.2",
                "--max-backoff-s", str(self.args.max_backoff_s), "--checkpoint-every-s", "0"]
        os.makedirs(os.path.join(self.folder, "workers"), exist_ok=True)
        env = {k: v for k, v in os.environ.items() if k not in HOLD_VARIABLES}
        if self.gates is not None:
            env.update(self.gates.env(wid))
        p = Proc(self.registry, wid, argv, os.path.join(self.folder, "workers", wid + ".log"), env=env)
        self.workers[slot] = p
        self.all_workers.append(p)
        self.worker_ids[p] = wid
        return p

    def stop_all(self):
        """SIGKILL every worker, then SIGTERM the server (exit 0 expected), bounded."""
        for p in self.all_workers:
            p.kill()
        status = None
        if self.server is not None and self.server.alive():
            self.server.killed_by_us = True
            self.server.signal(signal.SIGTERM)
            if self.server.wait(15.0):
                status = self.server.status
            else:
                self.server.kill()
                status = "timeout"
        return status


HOLD_AT = 0.5  # a gated run waits at its first safe point past half its job
HOLD_VARIABLES = ("DILATANCY_TEST_HOLD_AT", "DILATANCY_TEST_HOLD_RELEASE")


class Gates:
    """The chaos run's gates: a release file per worker (DILATANCY_TEST_HOLD_RELEASE), which lets
    that worker's runs on past HOLD_AT while it exists. Open for good (every file there, and
    made before a new worker starts) or shut (each opened only by pulse())."""

    def __init__(self, folder):
        self.dir = os.path.join(folder, "gates")
        os.makedirs(self.dir, exist_ok=True)
        self.all_open = False
        self.let_on = 0  # runs let on by pulses
        self.openings = 0  # times every gate was opened (a server down, the schedule over)

    def path(self, wid):
        return os.path.join(self.dir, wid)

    def env(self, wid):
        if self.all_open:
            self.set(wid, True)
        return {"DILATANCY_TEST_HOLD_AT": str(HOLD_AT), "DILATANCY_TEST_HOLD_RELEASE": self.path(wid)}

    def set(self, wid, open_):
        if open_:
            with open(self.path(wid), "w"):
                pass
        else:
            try:
                os.unlink(self.path(wid))
            except FileNotFoundError:
                pass

    def open_all(self, svc):
        if not self.all_open:
            self.openings += 1
        self.all_open = True
        for wid in svc.worker_ids.values():
            self.set(wid, True)

    def shut_all(self, svc):
        self.all_open = False
        for wid in svc.worker_ids.values():
            self.set(wid, False)

    def pulse(self, svc, workers):
        """Lets the run each of `workers` holds at its gate go on, and shuts the gate again as
        soon as its log says so (within milliseconds: before that worker could end the job,
        deliver it, claim another and bring that one past half). The runs let on."""
        waiting = {}
        for p in workers:
            held, passed = gate_state(p)
            if held:
                waiting[p] = passed
                self.set(svc.worker_ids[p], True)
        let_on = 0
        end = time.monotonic() + 5.0  # the engine looks for the file every 10 ms
        while waiting:
            for p, before in list(waiting.items()):
                held, passed = gate_state(p) if p.alive() else (False, before)
                if passed > before or not held:
                    self.set(svc.worker_ids[p], False)
                    let_on += passed > before
                    del waiting[p]
            if waiting and time.monotonic() > end:
                for p in waiting:  # still held: the next pulse tries again
                    self.set(svc.worker_ids[p], False)
                break
            time.sleep(0.002)
        self.let_on += let_on
        return let_on


def sweep_body(args, name):
    n_gamma = max(1, math.ceil(args.jobs / 4))
    return {"name": name, "preset": "draft", "pressure": [2e-3],
            "gamma": {"log": [1e-3, 1e-1, n_gamma]} if n_gamma > 1 else [1e-2],
            "mu": [0.2, 1.0], "seeds": 2, "params": dict(JOB_PARAMS)}


# Small and short: about 0.1-0.3 s a job on one core (64 disks, 3 cycles).
JOB_PARAMS = {"n": 64, "frequency": 0.005, "transient_cycles": 1, "measured_cycles": 2,
              "samples_per_cycle": 10, "growth_steps": 1000}


def submit(svc, body):
    status, raw = svc.api.post("/api/sweeps", body, timeout=30.0)
    if status != 201:
        raise SetupError(f"POST /api/sweeps: HTTP {status} {raw[:500]!r}")
    return json.loads(raw)


def paged(api, path, key, limit):
    rows = []
    offset = 0
    sep = "&" if "?" in path else "?"
    while True:
        check_deadline("reading " + path)
        page, raw = api.get_json(f"{path}{sep}limit={limit}&offset={offset}", timeout=30.0, tries=5)
        raw_page = raw_json(raw)
        rows.extend(zip(page[key], raw_page[key]))
        offset += len(page[key])
        if not page[key] or offset >= page.get("total", 0):
            return rows


def collect(svc, sweep_id):
    """Everything the checks compare: the summary, the jobs, the result rows, each full job."""
    api = svc.api
    summary, _ = api.get_json(f"/api/sweeps/{sweep_id}", tries=5)
    jobs = paged(api, f"/api/sweeps/{sweep_id}/jobs", "jobs", 1000)
    rows = paged(api, f"/api/results?sweep={sweep_id}", "results", 10000)
    all_results, _ = api.get_json("/api/results?limit=1", tries=5)
    full = {}
    for j, _ in jobs:
        check_deadline("reading the jobs")
        parsed, raw = api.get_json(f"/api/jobs/{j['id']}", timeout=30.0, tries=5)
        full[j["id"]] = (parsed, raw_json(raw))
    return {"summary": summary, "jobs": jobs, "rows": rows, "stored_total": all_results.get("total"), "full": full}


def wait_sweep_done(svc, sweep_id, timeout, on_tick=None):
    end = time.monotonic() + timeout
    last = None
    while True:
        check_deadline("waiting for the sweep")
        status, raw = svc.api.get(f"/api/sweeps/{sweep_id}", timeout=5.0)
        if status == 200:
            last = json.loads(raw)
            if last.get("state") in ("done", "failed", "cancelled"):
                return last
        if on_tick:
            on_tick()
        if time.monotonic() > end:
            raise SetupError(f"sweep {sweep_id} not finished within {timeout:.0f} s; last: {json.dumps(last)[:500]}")
        time.sleep(0.25)


# ---- worker logs --------------------------------------------------------------------------------

RE_CLAIM = re.compile(r"claimed job (\d+) \(attempt (\d+)\)")
RE_DONE = re.compile(r"done job (\d+) in ")
RE_STOPPED = re.compile(r"job (\d+) stopped by the server \(([^)]*)\)")
RE_FAILED = re.compile(r"job (\d+) failed: ")
RE_RELEASED = re.compile(r"released job (\d+)")
RE_DROPPED = re.compile(r"(result|failure) of job (\d+) refused and dropped")
RE_RETRIED = re.compile(r"(result|failure) of job (\d+) delivered after (\d+) tries")
# The engine's own lines of a gated run (test_hooks.hpp): held at the gate, let on.
RE_HOLD = re.compile(r"^test hold: held at ")
RE_UNHOLD = re.compile(r"^test hold: released")


def parse_worker_log(text):
    """[(kind, job, extra)] in order: ('claim', J, A), ('done', J), ('stopped', J, reason), ...;
    a gated run's ('hold', None, None) and ('unhold', None, None) (they name no job: they belong
    to the claim before them)."""
    events = []
    for line in text.splitlines():
        if RE_HOLD.search(line):
            events.append(("hold", None, None))
            continue
        if RE_UNHOLD.search(line):
            events.append(("unhold", None, None))
            continue
        m = RE_CLAIM.search(line)
        if m:
            events.append(("claim", int(m.group(1)), int(m.group(2))))
            continue
        m = RE_DONE.search(line)
        if m:
            events.append(("done", int(m.group(1)), None))
            continue
        m = RE_STOPPED.search(line)
        if m:
            events.append(("stopped", int(m.group(1)), m.group(2)))
            continue
        m = RE_FAILED.search(line)
        if m:
            events.append(("failed", int(m.group(1)), None))
            continue
        m = RE_RELEASED.search(line)
        if m:
            events.append(("released", int(m.group(1)), None))
            continue
        m = RE_DROPPED.search(line)
        if m:
            events.append(("dropped", int(m.group(2)), m.group(1)))
            continue
        m = RE_RETRIED.search(line)
        if m:
            events.append(("retried", int(m.group(2)), int(m.group(3))))
    return events


def gate_state(proc):
    """(held, passed) by the worker's log: whether its current run waits at its gate now, and
    how many of its runs went on past their gate so far."""
    held, passed = False, 0
    for kind, _, _ in parse_worker_log(proc.log_text()):
        if kind == "hold":
            held = True
        elif kind == "unhold":
            held = False
            passed += 1
        elif kind in ("claim", "done", "stopped", "failed", "released"):
            held = False  # a run told to stop while held ends without a release line
    return held, passed


def busy_with(proc):
    """(job, attempt) the worker is computing now according to its log, else None."""
    current = None
    for kind, job, extra in parse_worker_log(proc.log_text()):
        if kind == "claim":
            current = (job, extra)
        elif kind in ("done", "stopped", "failed", "released") and current and current[0] == job:
            current = None
    return current


# ---- the runs -----------------------------------------------------------------------------------

def clean_run(args, folder, registry, violations):
    svc = Service(args, folder, registry, "clean")
    t0 = time.monotonic()
    svc.start_server()
    svc.wait_server_ready(30)
    health, _ = svc.api.get_json("/api/health", tries=3)
    args.engine = health.get("engine", {})
    for slot in range(args.workers):
        svc.start_worker(slot)
    answer = submit(svc, sweep_body(args, "chaos"))
    log(f"clean: sweep {answer['id']} of {answer['jobs']} jobs on port {svc.port}, {args.workers} workers")

    def tick():
        for p in svc.all_workers + [svc.server]:
            if not p.alive() and not p.killed_by_us:
                raise SetupError(f"clean run: {p.name} {p.describe_status()}:\n{p.log_tail()}")

    summary = wait_sweep_done(svc, answer["id"], args.clean_timeout_s, tick)
    wall = time.monotonic() - t0
    if summary.get("state") != "done":
        raise SetupError(f"the clean run's sweep ended {summary.get('state')}: {json.dumps(summary)[:500]}")
    data = collect(svc, answer["id"])
    status = svc.stop_all()
    if status != 0:
        violations.add(f"clean run: the server's exit on SIGTERM was {status!r}, not 0:\n{svc.server.log_tail()}")
    log(f"clean: done in {wall:.1f} s")
    return answer, data, wall


class Chaos:
    def __init__(self, args, folder, registry, violations):
        self.args = args
        # One stream per kind of draw, so that how many draws one kind made (which depends on
        # timing) never shifts another's: the schedule is the same for the same --seed.
        self.rng = random.Random(f"{args.seed}:schedule")
        self.rng_gap = random.Random(f"{args.seed}:worker-kill-gaps")
        self.rng_victim = random.Random(f"{args.seed}:victims")
        self.rng_restart = random.Random(f"{args.seed}:restart-delays")
        self.rng_stop = random.Random(f"{args.seed}:stopped-workers")
        self.svc = Service(args, folder, registry, "chaos")
        self.gates = self.svc.gates = Gates(folder)
        self.violations = violations
        self.registry = registry
        self.worker_kills = 0
        self.worker_kills_mid_job = 0
        self.server_kills = 0
        self.stops = []  # dicts: worker, job, attempt, stopped_at, resumed_at, taken_over
        self.stop = None  # the stop in progress
        self.voided_stops = []  # stops whose job an earlier attempt's late result finished
        self.server_down_since = None
        self.server_restart_at = None
        self.server_starting_since = None
        self.restarts = []  # (slot, at)
        self.max_server_down = 0.0
        self.leftover_after_kill = []
        self.done = 0
        self.total = 0
        self.sweep_id = None
        n = args.server_kills
        # The fault schedule, from the seed: the fractions of jobs done at which the server is
        # killed and a worker stopped (one in each equal slice of [5 %, 85 %] / [10 %, 70 %]),
        # the server's down times, the gaps between worker kills and the victims.
        self.kill_at = [0.05 + 0.8 * (i + self.rng.random()) / n for i in range(n)]
        m = args.stops
        self.stop_at = [0.10 + 0.6 * (i + self.rng.random()) / m for i in range(m)] if m else []
        self.down_s = [self.rng.uniform(0.2, 2.0) for _ in range(n)]
        self.next_worker_kill = None

    # -- helpers --

    def live_workers(self):
        return {slot: p for slot, p in self.svc.workers.items() if p.alive() and not p.stopped}

    def check_unexpected_exits(self):
        for p in self.svc.all_workers:
            if not p.alive() and not p.killed_by_us and not getattr(p, "reported", False):
                p.reported = True
                self.violations.add(f"worker {p.name} {p.describe_status()} by itself:\n{p.log_tail()}")
                # Replace it, so the run can go on and show what else breaks.
                for slot, q in list(self.svc.workers.items()):
                    if q is p:
                        self.svc.start_worker(slot)
        s = self.svc.server
        if s is not None and not s.alive() and not s.killed_by_us and not getattr(s, "reported", False):
            s.reported = True
            self.violations.add(f"{s.name} {s.describe_status()} by itself (a crash):\n{s.log_tail(30)}")
            self.server_down_since = time.monotonic()
            self.server_restart_at = time.monotonic() + 0.5
            self.server_starting_since = None

    def kill_and_check(self, p, what):
        p.killed_by_us = True
        p.signal(signal.SIGKILL)
        if not p.wait(10.0):
            self.violations.add(f"{what} {p.name} (pid {p.pid}) still not gone 10 s after SIGKILL")
            return
        live = group_empty(p.pgid, 5.0)
        if live:
            self.violations.add(f"{what} {p.name} left processes behind in its group: {live}")
            self.leftover_after_kill.extend(live)

    # -- faults --

    def kill_a_worker(self, now):
        live = self.live_workers()
        if live:
            slot = sorted(live)[int(self.rng_victim.random() * len(live))]
            p = live[slot]
            job = busy_with(p)
            self.kill_and_check(p, "worker")
            self.worker_kills += 1
            if job:
                self.worker_kills_mid_job += 1
            log(f"SIGKILL worker {p.name}" + (f" (running job {job[0]}, attempt {job[1]})" if job else " (idle)"))
            self.restarts.append((slot, now + self.rng_restart.uniform(0.0, 0.5)))
        self.next_worker_kill = now + self.rng_gap.uniform(self.args.worker_kill_min_s, self.args.worker_kill_max_s)

    def kill_the_server(self, now):
        s = self.svc.server
        self.kill_and_check(s, "server")
        self.server_kills += 1
        down = self.down_s[self.server_kills - 1]
        log(f"SIGKILL server #{self.server_kills} ({self.done}/{self.total} done); restart in {down:.2f} s")
        self.server_down_since = now
        self.server_restart_at = now + down
        # No job can be done while the server is down, and no new one claimed: let the held
        # runs end (their results wait for the server), until the restart shuts the gates.
        if not self.schedule_over():
            self.gates.open_all(self.svc)

    def holds_now(self, p, job, attempt):
        """Whether the server has `job` running under worker `p`'s claim `attempt` (not done
        already: after a server restart, the result of an earlier attempt whose lease ran out
        while the server was down may still be on its way)."""
        status, raw = self.svc.api.get(f"/api/jobs/{job}", timeout=3.0)
        if status != 200:
            return False
        j = json.loads(raw)
        return j.get("state") == "running" and j.get("worker_id") == p.name and j.get("attempts") == attempt

    def start_stop(self, now):
        # A worker in the middle of a job (its log says so, and the server), not the one the
        # next kill may pick.
        busy = [(slot, p, busy_with(p)) for slot, p in sorted(self.live_workers().items())]
        busy = [b for b in busy if b[2] and self.holds_now(b[1], *b[2])]
        if len(self.live_workers()) < 2 or not busy:
            return False
        slot, p, (job, attempt) = busy[int(self.rng_stop.random() * len(busy))]
        p.signal(signal.SIGSTOP)
        p.stopped = True
        self.stop = {"worker": p.name, "proc": p, "job": job, "attempt": attempt, "stopped_at": now,
                     "resumed_at": None, "taken_over": None}
        self.stops.append(self.stop)
        log(f"SIGSTOP worker {p.name} (running job {job}, attempt {attempt})")
        return True

    def tick_stop(self, now):
        st = self.stop
        held = now - st["stopped_at"]
        if held < self.args.lease_s + 0.5:
            return
        if st["taken_over"] is None and self.server_ready_now:
            status, raw = self.svc.api.get(f"/api/jobs/{st['job']}", timeout=3.0)
            if status == 200:
                j = json.loads(raw)
                # Its lease ran out and another worker claimed it (a requeued job is not enough:
                # hold the worker until someone else runs its job).
                if j.get("attempts", 0) > st["attempt"] and j.get("worker_id") != st["worker"]:
                    st["taken_over"] = {"after_s": round(held, 2), "state": j.get("state"),
                                        "attempts": j.get("attempts"), "worker_id": j.get("worker_id")}
                elif j.get("state") == "done" and j.get("attempts", 0) == st["attempt"]:
                    # Done with no attempt after the stopped one: an earlier attempt's result
                    # came late (its server was down) and nobody will take the job over. Not the
                    # fault meant: the worker goes on, and another stop takes its place.
                    st["proc"].signal(signal.SIGCONT)
                    st["proc"].stopped = False
                    st["resumed_at"] = now
                    self.stops.remove(st)
                    self.voided_stops.append(st)
                    log(f"SIGCONT worker {st['worker']}: its job {st['job']} was done meanwhile by an earlier "
                        "attempt's late result; another stop follows")
                    self.stop = None
                    return
        limit = self.args.lease_s * 3 + 20
        if st["taken_over"] is not None or held > limit:
            if st["taken_over"] is None:
                self.violations.add(f"the job {st['job']} of SIGSTOPped worker {st['worker']} was not given to "
                                    f"anyone else within {limit:.0f} s (lease {self.args.lease_s} s)")
            st["proc"].signal(signal.SIGCONT)
            st["proc"].stopped = False
            st["resumed_at"] = now
            log(f"SIGCONT {describe_stop(st)}")
            self.stop = None

    def schedule_over(self):
        return (self.server_kills >= self.args.server_kills and len(self.stops) >= self.args.stops
                and self.stop is None)

    def may_let_on(self, now):
        """Whether held runs may go on now: not while a worker is SIGSTOPped and its job's lease
        has not run out yet (only then can another worker take that job, and until then the
        sweep must not move on without it)."""
        st = self.stop
        return st is None or now - st["stopped_at"] >= self.args.lease_s + 0.5

    # -- the loop --

    def run(self):
        args = self.args
        svc = self.svc
        t0 = time.monotonic()
        svc.start_server()
        svc.wait_server_ready(30)
        for slot in range(args.workers):
            svc.start_worker(slot)
        answer = submit(svc, sweep_body(args, "chaos"))
        self.sweep_id = answer["id"]
        self.total = answer["jobs"]
        log(f"chaos: sweep {self.sweep_id} of {self.total} jobs on port {svc.port}, {args.workers} workers, seed {args.seed}; "
            f"server kills at {[round(f, 2) for f in self.kill_at]} of the jobs done, stops at "
            f"{[round(f, 2) for f in self.stop_at]}")
        self.next_worker_kill = time.monotonic() + self.rng_gap.uniform(args.worker_kill_min_s, args.worker_kill_max_s)
        next_poll = 0.0
        state = None
        finished_at = None
        self.server_ready_now = True
        while True:
            check_deadline(f"the chaos run ({self.done}/{self.total} done, state {state})")
            now = time.monotonic()
            self.check_unexpected_exits()

            # The server: down, starting or up.
            if self.server_restart_at is not None and now >= self.server_restart_at:
                if not self.schedule_over():
                    self.gates.shut_all(svc)  # before the server can answer a claim
                svc.start_server()
                self.server_restart_at = None
                self.server_starting_since = now
                self.server_ready_now = False
            if self.server_starting_since is not None:
                if svc.server_ready():
                    self.max_server_down = max(self.max_server_down, now - self.server_down_since)
                    log(f"server back after {now - self.server_down_since:.2f} s down")
                    self.server_starting_since = None
                    self.server_down_since = None
                    self.server_ready_now = True
                elif now - self.server_starting_since > 30:
                    raise SetupError(f"{svc.server.name} did not answer within 30 s of its restart:\n"
                                     + svc.server.log_tail())

            # Workers: kill one every 1-5 s, start the replacements.
            if now >= self.next_worker_kill:
                self.kill_a_worker(now)
            for slot, at in list(self.restarts):
                if now >= at:
                    self.restarts.remove((slot, at))
                    svc.start_worker(slot)

            if self.stop is not None:
                self.tick_stop(now)

            # Progress, and the faults tied to it. The gates let each held run on after a look
            # at the sweep that found no fault due, so the sweep moves by at most about one job
            # per worker from one look to the next.
            if self.schedule_over() and not self.gates.all_open:
                self.gates.open_all(svc)
                log("fault schedule over: every gate open")
            if self.server_ready_now and now >= next_poll:
                next_poll = now + 0.1
                status, raw = svc.api.get(f"/api/sweeps/{self.sweep_id}", timeout=3.0)
                if status == 200:
                    s = json.loads(raw)
                    state = s.get("state")
                    self.done = s["counts"].get("done", 0)
                    if s["counts"].get("failed", 0) or state in ("failed", "cancelled"):
                        self.violations.add(f"jobs failed or cancelled during the run: {json.dumps(s['counts'])}")
                        break
                    frac = self.done / max(1, self.total)
                    if self.server_kills < args.server_kills and frac >= self.kill_at[self.server_kills]:
                        self.kill_the_server(now)
                        self.server_ready_now = False
                        continue
                    stop_due = (self.stop is None and len(self.stops) < args.stops
                                and frac >= self.stop_at[len(self.stops)])
                    if stop_due:
                        stop_due = not self.start_stop(now)  # tried again next look when no worker fits
                    if (state != "done" and not stop_due and not self.gates.all_open
                            and self.may_let_on(now)):
                        self.gates.pulse(svc, [p for p in self.live_workers().values()])
                    if state == "done":
                        if (self.server_kills >= args.server_kills and len(self.stops) >= args.stops
                                and self.stop is None):
                            finished_at = now
                            break
                        if self.stop is None:
                            self.violations.add(
                                f"the sweep finished before the fault schedule did ({self.server_kills} of "
                                f"{args.server_kills} server kills, {len(self.stops)} of {args.stops} stops): "
                                "more jobs (--jobs) or a wider schedule are needed")
                            finished_at = now
                            break
            time.sleep(0.05)

        chaos_wall = (finished_at or time.monotonic()) - t0
        log(f"chaos: sweep {state} after {chaos_wall:.1f} s; collecting")
        # A moment for late deliveries (a resumed worker's duplicate result), then everything.
        bounded_sleep(1.0)
        data = collect(svc, self.sweep_id)
        # Logs first parsed with the workers still alive would race with their last lines:
        # stop them all, then read.
        status = svc.stop_all()
        if status != 0:
            self.violations.add(f"the server's exit on SIGTERM at the end was {status!r}, not 0:\n"
                                f"{svc.server.log_tail()}")
        return answer, data, chaos_wall


def describe_stop(st):
    held = (st["resumed_at"] or time.monotonic()) - st["stopped_at"]
    t = st["taken_over"]
    then = (f"taken over after {t['after_s']:.2f} s: attempt {t['attempts']}, worker {t['worker_id']}, {t['state']}"
            if t else "never taken over")
    return f"worker {st['worker']} stopped {held:.1f} s in job {st['job']} (attempt {st['attempt']}); {then}"


# ---- the checks ---------------------------------------------------------------------------------

ROW_FIELDS = ["pressure", "gamma", "mu", "seed", "delta_phi", "delta_phi_err", "phi0", "storage_modulus",
              "loss_modulus", "engine_version"]


def token(raw):
    """The exact JSON text of a raw_json value."""
    if isinstance(raw, tuple) and len(raw) == 2 and raw[0] == "num":
        return raw[1]
    return json.dumps(raw, sort_keys=True)


def point_key(raw_row):
    """(pressure, gamma, mu, seed) as the exact tokens the server wrote."""
    return tuple(token(raw_row.get(k)) for k in ("pressure", "gamma", "mu", "seed"))


def point_name(key):
    return "P {} gamma {} mu {} seed {}".format(*key)


def strip_timing(raw_result):
    if isinstance(raw_result, dict):
        return {k: v for k, v in raw_result.items() if k != "wall_time_s"}
    return raw_result


def check_exactly_once(tag, data, total, violations):
    s = data["summary"]
    counts = s.get("counts", {})
    if s.get("state") != "done":
        violations.add(f"{tag}: sweep state {s.get('state')}, not done")
    if counts.get("done") != total or any(counts.get(k, 0) for k in ("queued", "running", "failed", "cancelled")):
        violations.add(f"{tag}: sweep counts {json.dumps(counts)} (total {total})")
    jobs = data["jobs"]
    if len(jobs) != total:
        violations.add(f"{tag}: {len(jobs)} jobs listed, {total} submitted")
    not_done = [j["id"] for j, _ in jobs if j.get("state") != "done"]
    if not_done:
        violations.add(f"{tag}: jobs not done: {not_done[:20]}")
    reused = [j["id"] for j, _ in jobs if j.get("reused")]
    if reused:
        violations.add(f"{tag}: jobs marked reused on a fresh database: {reused[:20]}")
    rows = data["rows"]
    job_ids = [r["job_id"] for r, _ in rows]
    points = [point_key(raw) for _, raw in rows]
    dup_jobs = sorted({j for j in job_ids if job_ids.count(j) > 1})
    dup_points = sorted({p for p in points if points.count(p) > 1})
    lost = sorted({j["id"] for j, _ in jobs} - set(job_ids))
    if dup_jobs:
        violations.add(f"{tag}: job ids with more than one result row: {dup_jobs[:20]}")
    if dup_points:
        violations.add(f"{tag}: parameter points with more than one result row: {[point_name(k) for k in dup_points[:10]]}")
    if lost:
        violations.add(f"{tag}: jobs without a result row: {lost[:20]}")
    if len(rows) != total:
        violations.add(f"{tag}: {len(rows)} result rows for {total} jobs")
    if data["stored_total"] != total:
        violations.add(f"{tag}: /api/results holds {data['stored_total']} stored results for {total} jobs")
    no_result = [jid for jid, (j, _) in data["full"].items() if not isinstance(j.get("result"), dict)]
    if no_result:
        violations.add(f"{tag}: done jobs without a result: {no_result[:20]}")
    duplicated = max(0, len(rows) - len(set(points))) + max(0, (data["stored_total"] or 0) - total)
    return {"lost": len(lost), "duplicated": duplicated}


def check_identical(clean, chaos, violations):
    c_rows = {point_key(raw): raw for _, raw in clean["rows"]}
    x_rows = {point_key(raw): raw for _, raw in chaos["rows"]}
    mismatches = []
    if set(c_rows) != set(x_rows):
        violations.add(f"the chaos run's parameter points differ from the clean run's: "
                       f"{len(set(c_rows) ^ set(x_rows))} differ")
    compared = 0
    for key in sorted(set(c_rows) & set(x_rows)):
        a, b = c_rows[key], x_rows[key]
        for f in ROW_FIELDS:
            if a.get(f) != b.get(f):
                mismatches.append(f"{point_name(key)}: {f} clean {token(a.get(f))}, chaos {token(b.get(f))}")
        compared += 1
    # The full engine results (less their wall time), by parameter point.
    def by_point(data):
        out = {}
        for jid, (_, raw) in data["full"].items():
            out[point_key(raw)] = raw
        return out
    c_full, x_full = by_point(clean), by_point(chaos)
    full_compared = 0
    for key in sorted(set(c_full) & set(x_full)):
        a, b = c_full[key], x_full[key]
        if json.dumps(a.get("params")) != json.dumps(b.get("params")):
            mismatches.append(f"{point_name(key)}: the job's params differ")
        if json.dumps(strip_timing(a.get("result")), sort_keys=True) != json.dumps(strip_timing(b.get("result")), sort_keys=True):
            mismatches.append(f"{point_name(key)}: the full engine result differs (job {token(a.get('id'))} clean, "
                              f"{token(b.get('id'))} chaos)")
        full_compared += 1
    for m in mismatches[:10]:
        violations.add("results differ from the clean run: " + m)
    if len(mismatches) > 10:
        violations.add(f"... and {len(mismatches) - 10} more differences")
    return {"rows_compared": compared, "full_compared": full_compared, "mismatches": len(mismatches)}


def check_attempts(chaos, svc, server_kills, worker_kills, violations):
    """Claims the workers logged against the attempts the server recorded."""
    claims = {}  # job -> [(attempt, worker)]
    done_by = {}  # job -> {workers that finished computing it}
    dropped, stopped, retried, released = [], [], 0, []
    for p in svc.all_workers:
        wid = svc.worker_ids[p]
        for kind, job, extra in parse_worker_log(p.log_text()):
            if kind == "claim":
                claims.setdefault(job, []).append((extra, wid))
            elif kind == "done":
                done_by.setdefault(job, set()).add(wid)
            elif kind == "dropped":
                dropped.append((job, wid, extra))
            elif kind == "stopped":
                stopped.append((job, wid, extra))
            elif kind == "retried":
                retried += 1
            elif kind == "released":
                released.append((job, wid))
    attempts = {j["id"]: j.get("attempts", 0) for j, _ in chaos["jobs"]}
    total_attempts = sum(attempts.values())
    total_claims = sum(len(v) for v in claims.values())
    if total_claims == 0 and attempts:
        violations.add("no claim found in the worker logs (was the line \"claimed job J (attempt A)\" reworded?); "
                       "attempts cannot be accounted for")
    unknown = sorted(set(claims) - set(attempts))
    if unknown:
        violations.add(f"workers claimed jobs that are not in the sweep: {unknown[:10]}")
    released_jobs = {j for j, _ in released}
    for job, cl in sorted(claims.items()):
        if job not in attempts:
            continue
        a = attempts[job]
        nums = [n for n, _ in cl]
        if max(nums) > a:
            violations.add(f"job {job}: a worker claimed attempt {max(nums)} but the server recorded {a} attempts")
        if len(set(nums)) != len(nums) and job not in released_jobs:
            twice = sorted({n for n in nums if nums.count(n) > 1})
            violations.add(f"job {job}: attempt(s) {twice} handed out twice: {cl}")
        if len(nums) > a and job not in released_jobs:
            violations.add(f"job {job}: {len(nums)} claims logged but {a} attempts recorded")
    never_claimed = sorted(j for j, a in attempts.items() if a >= 1 and j not in claims)
    zero = sorted(j for j, a in attempts.items() if a < 1)
    if zero:
        violations.add(f"done jobs with no attempt recorded: {zero[:20]}")
    # Claims the server counted but no worker saw: only a SIGKILL of the server between the
    # claim's commit and its answer (or of a worker between its claim's answer and its log
    # line) does that; each server kill cuts off at most one claim per worker.
    unseen = total_attempts - total_claims
    bound = server_kills * svc.args.workers + worker_kills
    if unseen < 0:
        violations.add(f"the workers logged {total_claims} claims, more than the {total_attempts} attempts recorded")
    elif unseen > bound:
        violations.add(f"{unseen} attempts recorded that no worker saw, more than the {bound} that {server_kills} "
                       f"server kills ({svc.args.workers} workers each) and {worker_kills} worker kills can explain")
    # Whoever's result was stored finished computing that job.
    wrong_author = []
    for jid, (j, _) in chaos["full"].items():
        prov = j.get("provenance") or {}
        w = prov.get("worker_id")
        if w not in done_by.get(jid, set()):
            wrong_author.append((jid, w))
    if wrong_author:
        violations.add(f"results stored under a worker that never finished that job: {wrong_author[:10]}")
    if dropped:
        violations.add(f"workers dropped results or failures the server refused: {dropped[:10]}")
    if never_claimed:
        violations.add(f"done jobs no worker logged a claim of: {never_claimed[:10]}")
    over = [(j, a) for j, a in attempts.items() if a > svc.args.max_attempts]
    if over:
        violations.add(f"jobs over --max-attempts: {over[:10]}")
    return {"attempts": total_attempts, "claims_logged": total_claims, "claims_unseen": unseen,
            "unseen_bound": bound, "jobs_retried": sum(1 for a in attempts.values() if a > 1),
            "max_attempts_of_a_job": max(attempts.values()) if attempts else 0,
            "never_claimed_in_logs": len(never_claimed), "abandoned_by_worker": len(stopped),
            "lease_lost_reasons": sorted({r for _, _, r in stopped}), "deliveries_retried": retried,
            "released": len(released)}


def check_database(db, jobs, violations):
    """The database file itself, read from a copy once the server is gone."""
    copy_dir = tempfile.mkdtemp(prefix="chaos-dbcopy-", dir=os.path.dirname(db))
    try:
        for suffix in ("", "-wal"):
            if os.path.exists(db + suffix):
                shutil.copy2(db + suffix, os.path.join(copy_dir, "db.sqlite" + suffix))
        con = sqlite3.connect(os.path.join(copy_dir, "db.sqlite"))
        try:
            ic = con.execute("PRAGMA integrity_check").fetchall()
            if ic != [("ok",)]:
                violations.add(f"PRAGMA integrity_check: {ic[:5]}")
            n_results = con.execute("SELECT COUNT(*) FROM results").fetchone()[0]
            n_ident = con.execute("SELECT COUNT(DISTINCT identity) FROM results").fetchone()[0]
            rows = con.execute("SELECT id, state, result_id, attempts FROM jobs").fetchall()
            result_ids = [r[2] for r in rows]
            if n_results != jobs or n_ident != jobs:
                violations.add(f"database: {n_results} results ({n_ident} identities) for {jobs} jobs")
            if len(set(result_ids)) != len(result_ids) or None in result_ids:
                violations.add("database: jobs share a result or lack one")
            orphan_results = con.execute(
                "SELECT COUNT(*) FROM results r WHERE NOT EXISTS (SELECT 1 FROM jobs j WHERE j.result_id = r.id)"
            ).fetchone()[0]
            if orphan_results:
                violations.add(f"database: {orphan_results} results no job points to")
            # The counts kept incrementally (migration 008's triggers, issue 33) against a full
            # count: after server kills mid-transaction they must still agree to the job.
            full = {(r[0], r[1]): (r[2], r[3], r[4]) for r in con.execute(
                "SELECT sweep_id, state, COUNT(*), SUM(reused), COUNT(estimated_s) FROM jobs GROUP BY sweep_id, state")}
            kept = {(r[0], r[1]): (r[2], r[3], r[4]) for r in con.execute(
                "SELECT sweep_id, state, jobs, reused, estimated FROM sweep_counts WHERE jobs <> 0")}
            if full != kept:
                violations.add(f"database: sweep_counts {kept} differ from the full count {full}")
            return {"integrity": ic[0][0] if ic else None, "results": n_results}
        finally:
            con.close()
    finally:
        shutil.rmtree(copy_dir, ignore_errors=True)


# ---- main ---------------------------------------------------------------------------------------

def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("--short", action="store_true",
                    help="the test suite's run: 40 jobs, 2 workers, 2 server kills, 1 stop, deadline 150 s")
    ap.add_argument("--seed", type=int, default=1, help="seeds the fault schedule (default 1)")
    ap.add_argument("--jobs", type=int, help="jobs in the sweep, rounded up to a multiple of 4 (300; short 40)")
    ap.add_argument("--workers", type=int, help="standalone workers at a time (3; short 2)")
    ap.add_argument("--server-kills", type=int, help="server SIGKILLs and restarts (5; short 2)")
    ap.add_argument("--stops", type=int, help="workers SIGSTOPped past their lease (2; short 1)")
    ap.add_argument("--worker-kill-min-s", type=float, default=1.0,
                    help="the shortest gap between two worker SIGKILLs (default 1)")
    ap.add_argument("--worker-kill-max-s", type=float, default=5.0,
                    help="the longest gap between two worker SIGKILLs (default 5)")
    ap.add_argument("--lease-s", type=float, default=2.0, help="the server's --lease-s (default 2)")
    ap.add_argument("--max-attempts", type=int, default=100, help="the server's --max-attempts (default 100)")
    ap.add_argument("--max-backoff-s", type=float, default=2.0, help="the workers' --max-backoff-s (default 2)")
    ap.add_argument("--deadline-s", type=float, help="the whole run's deadline (900; short 150)")
    ap.add_argument("--clean-timeout-s", type=float, help="the clean run's sweep must finish within (300; short 60)")
    ap.add_argument("--port", type=int, default=0, help="the chaos server's port (default: a free one)")
    ap.add_argument("--bin-dir", default=os.path.join(ROOT, "build", "bin"),
                    help="where dilatancy-server and dilatancy-worker are (default: build/bin)")
    ap.add_argument("--server-bin", help="the dilatancy-server to run (default: BIN_DIR/dilatancy-server)")
    ap.add_argument("--worker-bin", help="the dilatancy-worker to run (default: BIN_DIR/dilatancy-worker)")
    ap.add_argument("--dir", help="work folder, new or empty, kept (default: a new one under $TMPDIR, "
                                  "removed after a pass unless --keep)")
    ap.add_argument("--keep", action="store_true", help="keep the work folder (logs, databases)")
    ap.add_argument("--summary", help="also write the summary to this file")
    ap.add_argument("--quiet", action="store_true", help="only the summary")
    a = ap.parse_args(argv)
    defaults = {"jobs": (300, 40), "workers": (3, 2), "server_kills": (5, 2), "stops": (2, 1),
                "deadline_s": (900.0, 150.0), "clean_timeout_s": (300.0, 60.0)}
    for k, (full, short) in defaults.items():
        if getattr(a, k) is None:
            setattr(a, k, short if a.short else full)
    a.engine = {}
    a.server_bin = a.server_bin or os.path.join(a.bin_dir, "dilatancy-server")
    a.worker_bin = a.worker_bin or os.path.join(a.bin_dir, "dilatancy-worker")
    if a.jobs < 4 or a.workers < 2 or a.server_kills < 0 or a.stops < 0:
        ap.error("need --jobs >= 4, --workers >= 2 (one is stopped at a time), --server-kills >= 0, --stops >= 0")
    if not (0 < a.worker_kill_min_s <= a.worker_kill_max_s):
        ap.error("need 0 < --worker-kill-min-s <= --worker-kill-max-s")
    if not 1 <= a.max_attempts <= 100 or a.lease_s < 1:
        ap.error("--max-attempts in [1, 100], --lease-s >= 1 (the server's ranges)")
    return a


def main(argv):
    args = parse_args(argv)
    VERBOSE[0] = not args.quiet
    for b in (args.server_bin, args.worker_bin):
        if not os.access(b, os.X_OK):
            print(f"chaos: {b} is not an executable (build it: scripts/build.sh, or pass --bin-dir)", file=sys.stderr)
            return 2
    DEADLINE[0] = T0 + args.deadline_s

    def on_signal(signum, _frame):
        raise Interrupted(signal.Signals(signum).name)

    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, on_signal)

    if args.dir:
        folder = os.path.abspath(args.dir)
        if os.path.exists(folder) and (not os.path.isdir(folder) or os.listdir(folder)):
            print(f"chaos: --dir {args.dir} must be a new or empty folder (the databases must be fresh)", file=sys.stderr)
            return 2
        os.makedirs(folder, exist_ok=True)
        args.keep = True
    else:
        folder = tempfile.mkdtemp(prefix="dilatancy-chaos-")
    registry = []
    def needles():  # the run's folder, and each service's URL as its workers were told it
        return [os.path.join(folder, "")] + [u + " " for u in URLS]

    violations = Violations()
    code = 0
    summary = None
    try:
        try:
            _, clean, clean_wall = clean_run(args, os.path.join(folder, "clean"), registry, violations)
            chaos = Chaos(args, os.path.join(folder, "chaos"), registry, violations)
            answer, data, chaos_wall = chaos.run()
            total = answer["jobs"]
            once = check_exactly_once("chaos", data, total, violations)
            check_exactly_once("clean", clean, total, violations)
            same = check_identical(clean, data, violations)
            acc = check_attempts(data, chaos.svc, chaos.server_kills, chaos.worker_kills, violations)
            db = check_database(chaos.svc.db, total, violations)
            for p in registry:  # everything is stopped by now; reap what is left
                p.kill()
            left = leftovers(registry, needles())
            not_reaped = [p.name for p in registry if p.poll() is None]
            if left:
                violations.add(f"processes left over: {left[:10]}")
            if not_reaped:
                violations.add(f"processes not reaped: {not_reaped[:10]}")
            stops_ok = sum(1 for s in chaos.stops if s["taken_over"] is not None)
            lines = [
                f"chaos run (scripts/chaos.py{' --short' if args.short else ''} --seed {args.seed}): "
                + ("PASS" if not violations else f"FAIL ({len(violations)} violations)"),
                f"  jobs                {total} (sweep {answer['id']}: preset draft, n {JOB_PARAMS['n']}, "
                f"{JOB_PARAMS['transient_cycles']}+{JOB_PARAMS['measured_cycles']} cycles)",
                f"  binaries            engine {args.engine.get('version')}, git {args.engine.get('git_commit')}, "
                f"{args.engine.get('build_type')}; {os.cpu_count()} cores",
                f"  workers             {args.workers} at a time, {len(chaos.svc.all_workers)} processes in all",
                f"  worker kills        {chaos.worker_kills} SIGKILL ({chaos.worker_kills_mid_job} in the middle of a job), "
                f"every {args.worker_kill_min_s:g}-{args.worker_kill_max_s:g} s",
                f"  server kills        {chaos.server_kills} SIGKILL + restart (same --db, port {chaos.svc.port}); "
                f"longest down {chaos.max_server_down:.2f} s",
                f"  stops               {len(chaos.stops)} SIGSTOP past the {args.lease_s:g} s lease, "
                f"{stops_ok} taken over by another worker, then SIGCONT"
                + (f" ({len(chaos.voided_stops)} more voided: the job done meanwhile by an earlier attempt)"
                   if chaos.voided_stops else "")
                + "".join(f"\n                        {describe_stop(s)}" for s in chaos.stops),
                f"  gates               the chaos run's runs held at {HOLD_AT:g} of their job: {chaos.gates.let_on} let on "
                f"one at a time while faults were due; every gate opened {chaos.gates.openings} times "
                f"(server down, schedule over)",
                f"  attempts            {acc['attempts']} for {total} jobs ({acc['jobs_retried']} jobs ran more than once, "
                f"most attempts of one job {acc['max_attempts_of_a_job']}, --max-attempts {args.max_attempts})",
                f"  claims logged       {acc['claims_logged']} by the workers; {acc['claims_unseen']} counted by the server "
                f"but answered to no worker (cut off by a kill)",
                f"  abandoned           {acc['abandoned_by_worker']} times a worker was told to drop {acc['lease_lost_reasons']}; "
                f"{acc['deliveries_retried']} deliveries retried",
                f"  lost                {once['lost']}",
                f"  duplicated          {once['duplicated']}",
                f"  results             {same['rows_compared']} rows and {same['full_compared']} full results compared "
                f"with the clean run: {same['mismatches']} differ",
                f"  database            integrity {db['integrity']}, {db['results']} stored results",
                f"  orphans             {len(left) + len(not_reaped) + len(chaos.leftover_after_kill)}",
                f"  wall time           chaos {chaos_wall:.1f} s, clean {clean_wall:.1f} s, "
                f"whole run {time.monotonic() - T0:.1f} s",
            ]
            summary = "\n".join(lines)
            code = 1 if violations else 0
        except SetupError as e:
            violations.add(f"setup: {e}")
            code = 2
        except DeadlineExceeded as e:
            violations.add(str(e))
            code = 3
        except Interrupted as e:
            violations.add(f"interrupted by {e}")
            code = 130
        except Exception as e:  # a bug here, or an answer of an unexpected shape
            import traceback
            traceback.print_exc()
            violations.add(f"{type(e).__name__}: {e}")
            code = 1
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_IGN)
        for p in registry:
            p.kill(5.0)
        left = leftovers(registry, needles())
        for pid, *_ in left:  # should never happen; and then: take them down too
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        if left and code == 0:
            code = 1
    if summary is None:
        summary = "chaos run: FAIL\n" + "\n".join("  " + v.replace("\n", "\n    ") for v in violations.items)
    elif violations:
        summary += "\nviolations:\n" + "\n".join("  - " + v.replace("\n", "\n    ") for v in violations.items)
    print(summary, flush=True)
    if args.summary:
        os.makedirs(os.path.dirname(os.path.abspath(args.summary)), exist_ok=True)
        with open(args.summary, "w") as f:
            f.write(summary + "\n")
    if args.keep or code != 0:
        print(f"chaos: logs and databases in {folder}", flush=True)
    else:
        shutil.rmtree(folder, ignore_errors=True)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
