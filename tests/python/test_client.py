#!/usr/bin/env python3
"""The Python client (clients/python, issue 16) against real dilatancy-server and
dilatancy-worker processes: submit, wait, results (paged, CSV, aggregate, pandas), events
(replay after a dropped connection, resync after a restart), bad input with the server's field,
a --private server with a token, a server SIGKILLed and restarted on the same port and database
in the middle of wait(), an adaptive sweep (goal=, refinement(), wait() until the refinement
stops, bad goals naming their field), the command line, and `pip install` of the package into a
venv.

    tests/python/test_client.py --server build/bin/dilatancy-server --worker build/bin/dilatancy-worker [unittest args]

ctest runs it as python.client (label service). Plain unittest; tiny jobs (64 disks, the draft
preset: about half a second each); every wait bounded; every process started here is killed at
the end, also on failure (and gets PDEATHSIG through setpriv, should this process die first).
"""

import argparse
import csv
import io
import json
import math
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import types
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLIENT_DIR = os.path.join(ROOT, "clients", "python")
sys.path.insert(0, CLIENT_DIR)

import dilatancy_client  # noqa: E402
from dilatancy_client import Client, DilatancyError, ServerUnreachable, WaitTimeout, linear, log  # noqa: E402
from dilatancy_client import client as client_module  # noqa: E402

# tests/service/harness.cpp tiny_params(), with the draft preset.
TINY = {"n": 64, "frequency": 0.01, "transient_cycles": 1, "measured_cycles": 2,
        "samples_per_cycle": 10, "growth_steps": 1000}

BINS = {"server": None, "worker": None}
TMP = None
PROCS = []  # every process started here: killed at the end
LOGS = []  # (name, path) of their logs, shown when a test failed
SETPRIV = shutil.which("setpriv")


def deadline_loop(seconds, what, step=0.1):
    """Yields until `seconds` have passed, then fails naming `what`."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        yield
        time.sleep(step)
    raise AssertionError("timed out after %g s waiting for %s" % (seconds, what))


def spawn(name, argv, env=None):
    """Starts argv with its output in TMP/NAME.log; `env`: variables added to this process's."""
    # PDEATHSIG fires when the thread that forked ends: start processes from the main thread.
    assert threading.current_thread() is threading.main_thread(), "spawn() from the main thread only"
    log_path = os.path.join(TMP, "%s.log" % name)
    LOGS.append((name, log_path))
    out = open(log_path, "ab")
    # setpriv --pdeathsig KILL: the process dies with this one, even if this one is SIGKILLed.
    prefix = [SETPRIV, "--pdeathsig", "KILL", "--"] if SETPRIV else []
    env = dict(os.environ, **(env or {}))
    env.pop("DILATANCY_TOKEN", None)
    p = subprocess.Popen(prefix + argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env)
    out.close()
    PROCS.append(p)
    return p


def kill(p):
    if p.poll() is None:
        try:
            p.send_signal(signal.SIGKILL)
        except ProcessLookupError:
            pass
    try:
        p.wait(timeout=10)
    except subprocess.TimeoutExpired:
        pass


def free_port():
    """A port on 127.0.0.1 that nothing holds, below the ephemeral range when there is room (so
    no outgoing connection takes it while its server is down for a restart)."""
    low = 32768
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            low = int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        pass
    candidates = [random.randint(15000, low - 1) for _ in range(100)] if low - 15000 >= 1000 else []
    for port in candidates + [0]:
        s = socket.socket()
        try:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind(("127.0.0.1", port))
            return s.getsockname()[1]
        except OSError:
            continue
        finally:
            s.close()
    raise RuntimeError("no free port on 127.0.0.1")


class Server:
    """dilatancy-server on a database in TMP; ready once its port file is written and
    /api/health answers."""

    def __init__(self, name, port=0, workers=1, token=None, private=False, extra=()):
        self.name, self.port, self.workers, self.token, self.private = name, port, workers, token, private
        self.extra = list(extra)
        self.db = os.path.join(TMP, name, "db.sqlite")
        os.makedirs(os.path.dirname(self.db), exist_ok=True)
        self.proc = None
        self.starts = 0

    def start(self):
        self.starts += 1
        port_file = os.path.join(TMP, self.name, "port")
        if os.path.exists(port_file):
            os.unlink(port_file)
        argv = [BINS["server"], "--db", self.db, "--port", str(self.port), "--port-file", port_file,
                "--workers", str(self.workers), "--worker-bin", BINS["worker"]] + self.extra
        if self.token:
            argv += ["--token", self.token]
        if self.private:
            argv.append("--private")
        self.proc = spawn("%s-%d" % (self.name, self.starts), argv)
        for _ in deadline_loop(20, "server %s to write %s" % (self.name, port_file), 0.05):
            if self.proc.poll() is not None:
                raise AssertionError("server %s exited %s at start:\n%s" % (self.name, self.proc.returncode, tail(self.name)))
            try:
                with open(port_file) as f:
                    text = f.read().strip()
                if text:
                    self.port = int(text)
                    break
            except OSError:
                pass
        c = self.client(token=self.token)
        for _ in deadline_loop(20, "server %s to answer /api/health" % self.name, 0.05):
            try:
                if c.health().get("ok"):
                    return self
            except DilatancyError:
                pass

    @property
    def url(self):
        return "http://127.0.0.1:%d" % self.port

    def client(self, token=None, timeout=10.0):
        return Client(self.url, token=token, timeout=timeout)

    def kill(self):
        if self.proc:
            kill(self.proc)


def tail(name, lines=40):
    out = []
    for n, path in LOGS:
        if n.startswith(name):
            try:
                with open(path, errors="replace") as f:
                    out.append("--- %s (%s)\n%s" % (n, path, "".join(f.readlines()[-lines:])))
            except OSError:
                pass
    return "\n".join(out)


class CutProxy:
    """A TCP relay to the server whose connections can be cut, as a network drop would: the
    server stays up (so a reader coming back gets a replay, not a resync)."""

    def __init__(self, port):
        self.upstream = port
        self.listener = socket.socket()
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(16)
        self.port = self.listener.getsockname()[1]
        self.lock = threading.Lock()
        self.conns = []
        self.accepted = 0
        self.closed = False
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while not self.closed:
            try:
                a, _ = self.listener.accept()
            except OSError:
                return
            try:
                b = socket.create_connection(("127.0.0.1", self.upstream), timeout=5)
                b.settimeout(None)
            except OSError:
                a.close()
                continue
            with self.lock:
                self.conns += [a, b]
                self.accepted += 1
            for src, dst in ((a, b), (b, a)):
                threading.Thread(target=self._pump, args=(src, dst), daemon=True).start()

    @staticmethod
    def _pump(src, dst):
        try:
            while True:
                data = src.recv(65536)
                if not data:
                    break
                dst.sendall(data)
        except OSError:
            pass
        for s in (src, dst):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()

    def cut(self):
        with self.lock:
            conns, self.conns = self.conns, []
        for s in conns:
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()

    def close(self):
        self.closed = True
        self.listener.close()
        self.cut()


def seq(event_id):
    run, _, n = event_id.rpartition("-")
    return run, int(n)


class Collector(threading.Thread):
    """Reads client.events(...) on a thread of its own into a list."""

    def __init__(self, client, **kw):
        super().__init__(daemon=True)
        self.client, self.kw = client, kw
        self.events, self.error = [], None
        self.lock = threading.Lock()
        self.start()

    def run(self):
        try:
            for e in self.client.events(**self.kw):
                with self.lock:
                    self.events.append(e)
        except Exception as e:  # noqa: BLE001 - reported by the test
            self.error = e

    def snapshot(self):
        with self.lock:
            return list(self.events)

    def wait_for(self, pred, seconds, what):
        for _ in deadline_loop(seconds, what, 0.05):
            if self.error:
                raise AssertionError("the event reader failed: %r" % self.error)
            if any(pred(e) for e in self.snapshot()):
                return


def current_event_id(client):
    """The id of the newest event: what a resync names. A reader started from it gets every
    event after it, however late its stream opens."""
    g = client.events(last_event_id="nonesuch-1", timeout=10)
    try:
        e = next(g)
    finally:
        g.close()
    assert e.event == "resync", e
    return e.id


def sweep_done_event(sweep_id):
    return lambda e: e.event == "sweep" and isinstance(e.data, dict) and e.data.get("id") == sweep_id \
        and e.data.get("state") == "done"


MAIN = None  # one local worker: most tests' jobs
QUIET = None  # --token --private, no workers: jobs stay queued


def setUpModule():
    global TMP, MAIN, QUIET
    TMP = tempfile.mkdtemp(prefix="dilatancy-pyclient-")
    MAIN = Server("main", workers=1).start()
    QUIET = Server("private", workers=0, token="s3cret-token", private=True).start()


def tearDownModule():
    for p in PROCS:
        kill(p)


# ---- no server needed ------------------------------------------------------------------------

class Offline(unittest.TestCase):
    def test_sse_parser(self):
        stream = io.BytesIO(b"retry: 1500\n: a comment\n\nid: r-1\nevent: job\ndata: {\"id\": 3}\n\n"
                            b"data: line one\ndata: line two\n\nid: r-2\nevent: resync\r\ndata: {}\r\n\r\n"
                            b"event: partial\ndata: cut off\n")
        got = list(client_module._sse(stream))
        self.assertEqual(got[0], ("retry", 1.5))
        self.assertEqual(got[1], ("event", ("job", {"id": 3}, "r-1")))
        # an event without its own id keeps the last one seen (the SSE rule)
        self.assertEqual(got[2], ("event", ("message", "line one\nline two", "r-1")))
        self.assertEqual(got[3], ("event", ("resync", {}, "r-2")))
        self.assertEqual(len(got), 4)  # an event without its blank line is not dispatched

    def test_axes_and_errors(self):
        self.assertEqual(log(1e-4, 1e-1, 4), {"log": [1e-4, 1e-1, 4]})
        self.assertEqual(linear(0, 1, 3), {"linear": [0, 1, 3]})
        self.assertEqual(client_module._axis(2e-3), [2e-3])
        self.assertEqual(client_module._axis((0.1, 1)), [0.1, 1])
        self.assertEqual(client_module._seeds(range(1, 4)), [1, 2, 3])
        e = DilatancyError(400, "gamma[0]: must be in [0, 1], got 3", "gamma[0]")
        self.assertEqual(str(e), "HTTP 400: gamma[0]: must be in [0, 1], got 3 (field gamma[0])")
        self.assertFalse(e.transient)
        self.assertTrue(DilatancyError(503, "full", "storage").transient)
        self.assertTrue(ServerUnreachable("no").transient)

    def test_unreachable(self):
        port = free_port()  # nothing listens there
        c = Client("http://127.0.0.1:%d" % port, timeout=2)
        with self.assertRaises(ServerUnreachable) as cm:
            c.health()
        self.assertIsNone(cm.exception.status)
        t0 = time.monotonic()
        with self.assertRaises(WaitTimeout):
            c.wait(1, timeout=1.0, progress=False)
        self.assertLess(time.monotonic() - t0, 5)
        # a server that takes the connection and never answers: still bounded by the timeout
        silent = socket.socket()
        try:
            silent.bind(("127.0.0.1", 0))
            silent.listen(8)
            c = Client("http://127.0.0.1:%d" % silent.getsockname()[1], timeout=30)
            t0 = time.monotonic()
            with self.assertRaises(WaitTimeout):
                c.wait(1, timeout=1.0, progress=False)
            self.assertLess(time.monotonic() - t0, 5)
            t0 = time.monotonic()
            self.assertEqual(list(c.events(timeout=1.0)), [])
            self.assertLess(time.monotonic() - t0, 5)
        finally:
            silent.close()


    def test_goal_bodies_and_wait_while_refining(self):
        # submit() and submit_campaign() send goal= as it is, and nothing when it is None.
        c = Client("http://127.0.0.1:9", timeout=1)
        sent = []
        c.post = lambda path, body=None: sent.append((path, body)) or {"id": 1}
        goal = {"gamma_resolution": 3, "max_rounds": 3, "budget_cpu_s": None}
        c.submit("adaptive", gamma=[0.01, 1], goal=goal)
        c.submit("plain", gamma=[0.01, 1])
        c.submit_campaign(seeds=2, goal=goal, dry_run=True)
        c.submit_campaign(seeds=2)
        self.assertEqual(sent[0], ("/api/sweeps", {"name": "adaptive", "gamma": [0.01, 1], "goal": goal}))
        self.assertNotIn("goal", sent[1][1])
        self.assertEqual(sent[2], ("/api/campaigns", {"kind": "paper", "seeds": 2, "dry_run": True, "goal": goal}))
        self.assertNotIn("goal", sent[3][1])

        # wait() returns only once the refinement stopped, even past a terminal state (the
        # server says "running" between rounds; this is the client's own guard).
        def summary(state, refinement=None):
            s = {"id": 7, "name": "adaptive", "state": state, "progress": 1.0, "total": 2,
                 "counts": {"done": 2}, "eta_s": None}
            if refinement:
                s["refinement"] = dict(refinement, reason="...", spent_cpu_s=1.5, budget_cpu_s=None)
            return s

        answers = [summary("running", {"round": 0, "state": "refining", "outcome": "batch"}),
                   summary("done", {"round": 1, "state": "refining", "outcome": "batch"}),
                   summary("done", {"round": 2, "state": "stopped", "outcome": "goal"})]
        asked = []
        c._request = lambda method, path, *a, **kw: asked.append(path) or answers[min(len(asked), 3) - 1]
        out = io.StringIO()
        done = c.wait(7, timeout=10, poll_s=0.01, file=out)
        self.assertEqual(len(asked), 3)
        self.assertEqual(asked[0], "/api/sweeps/7")
        self.assertEqual(done["refinement"]["state"], "stopped")
        self.assertIn("refinement round 2 stopped: goal", out.getvalue().splitlines()[-1])
        # a refinement that never stops: WaitTimeout, naming it
        answers[2] = answers[1]
        asked.clear()
        with self.assertRaises(WaitTimeout) as cm:
            c.wait(7, timeout=0.3, poll_s=0.01, progress=False)
        self.assertIn("refining", str(cm.exception))
        self.assertEqual(cm.exception.sweep["refinement"]["state"], "refining")
        # a sweep without a goal: done is done
        answers[:] = [summary("done")] * 3
        asked.clear()
        self.assertEqual(c.wait(7, timeout=5, progress=False)["state"], "done")
        self.assertEqual(len(asked), 1)


# ---- against the servers ---------------------------------------------------------------------

class Sweeps(unittest.TestCase):
    def test_submit_wait_results(self):
        c = MAIN.client()
        self.assertTrue(c.health()["ok"])
        self.assertIn("draft", [p["name"] for p in c.presets()])
        s = c.submit("py submit", pressure=2e-3, gamma=log(1e-3, 1e-1, 2), mu=[0.1, 1.0], seeds=[101],
                     preset="draft", params=TINY)
        self.assertEqual(s["jobs"], 4)
        out = io.StringIO()
        done = c.wait(s, timeout=40, poll_s=0.2, file=out)
        self.assertEqual(done["state"], "done", done)
        self.assertEqual(done["counts"]["done"], 4)
        lines = out.getvalue().splitlines()
        self.assertTrue(lines and lines[-1].startswith("sweep %d py submit: done 100 %%" % s["id"]), out.getvalue())
        self.assertIn("4/4 jobs finished", lines[-1])
        spec = c.sweep(s["id"])["spec"]
        self.assertEqual(spec["gamma"], {"log": [1e-3, 1e-1, 2]})
        self.assertEqual(spec["pressure"], [2e-3])
        self.assertIn(s["id"], [x["id"] for x in c.sweeps()])

        rows = c.results(sweep=s["id"])
        self.assertEqual(len(rows), 4)
        self.assertEqual(rows.total, 4)
        self.assertEqual(sorted({r["gamma"] for r in rows}), [1e-3, 1e-1])
        self.assertTrue(all(r["sweep_id"] == s["id"] and r["seed"] == 101 for r in rows))
        self.assertTrue(all(math.isfinite(r["delta_phi"]) for r in rows))
        # paged one row at a time, and a slice
        self.assertEqual(c.results(sweep=s["id"], page_size=1), rows)
        self.assertEqual(c.results(sweep=s), rows)  # the submit answer names its sweep
        self.assertEqual(c.results(sweep=s["id"], limit=2, offset=1, page_size=1), rows[1:3])
        self.assertEqual(c.results(sweep=s["id"], mu=1.0, gamma=0.1)[0]["mu"], 1.0)
        # The measured fields are the server's table (issue 31), and the rows' columns follow it.
        names = [f["name"] for f in c.result_fields()]
        self.assertEqual(names[:5], ["delta_phi", "delta_phi_err", "phi0", "storage_modulus", "loss_modulus"])
        self.assertIn("stroboscopic_msd", names)
        self.assertEqual(list(rows.columns[6:6 + len(names)]), names)
        self.assertTrue(all(n in r for r in rows for n in names))
        self.assertTrue(all(r["stroboscopic_msd"] is not None and r["stroboscopic_msd"] >= 0 for r in rows))

        text = c.results_csv(sweep=s["id"], path=os.path.join(TMP, "rows.csv"))
        with open(os.path.join(TMP, "rows.csv")) as f:
            self.assertEqual(f.read(), text)
        table = list(csv.DictReader(io.StringIO(text)))
        self.assertEqual(len(table), 4)
        for r, t in zip(rows, table):
            self.assertEqual(int(t["job_id"]), r["job_id"])
            self.assertAlmostEqual(float(t["delta_phi"]), r["delta_phi"], delta=1e-9 * abs(r["delta_phi"]) + 1e-300)

        groups = c.aggregate(sweep=s["id"])
        self.assertEqual(len(groups), 4)
        self.assertEqual(groups.grouped_by[:3], ["pressure", "mu", "gamma"])
        self.assertEqual(groups[0]["seeds"], [101])
        self.assertEqual(groups[0]["params"]["n"], 64)

        jobs = c.jobs(s["id"])
        self.assertEqual(jobs.total, 4)
        self.assertEqual(len(c.jobs(s["id"], state="done", page_size=1)), 4)
        self.assertEqual(c.jobs(s["id"], state="failed"), [])
        self.assertEqual(c.job(jobs[0]["id"])["state"], "done")

        try:
            import pandas  # noqa: F401
        except ImportError:
            with self.assertRaisesRegex(ImportError, "python3-pandas"):
                rows.to_pandas()
        else:
            df = rows.to_pandas()
            self.assertEqual(df.shape[0], 4)
            self.assertEqual(list(df.columns[:6]), ["job_id", "sweep_id", "pressure", "gamma", "mu", "seed"])
            self.assertAlmostEqual(df["delta_phi"].sum(), sum(r["delta_phi"] for r in rows))
            g = groups.to_pandas()
            self.assertIn("params.n", g.columns)
            # no rows, the columns: the point, the table's fields, the engine version and time
            self.assertEqual(c.results(sweep=s["id"], gamma=0.5).to_pandas().shape, (0, 8 + len(c.result_fields())))

    def test_bad_input(self):
        c = MAIN.client()
        cases = [
            (dict(gamma=[3]), "gamma[0]"),
            (dict(gamma=[0.1, 3]), "gamma[1]"),
            (dict(gamma={"log": [0, 1, 3]}), "gamma.log"),
            (dict(params={"bogus": 1}), "params.bogus"),
            (dict(preset="nonesuch"), "preset"),
            (dict(seeds=[1, -2]), "seeds[1]"),
        ]
        for kw, field in cases:
            with self.subTest(field=field):
                with self.assertRaises(DilatancyError) as cm:
                    c.submit("bad", **kw)
                self.assertEqual(cm.exception.status, 400)
                self.assertEqual(cm.exception.field, field, str(cm.exception))
                self.assertIn(field, cm.exception.message)
        with self.assertRaises(DilatancyError) as cm:
            c.results(bogus=1)
        self.assertEqual((cm.exception.status, cm.exception.field), (400, "bogus"))
        with self.assertRaises(DilatancyError) as cm:
            c.sweep(10 ** 6)
        self.assertEqual(cm.exception.status, 404)
        with self.assertRaises(DilatancyError) as cm:
            c.wait(10 ** 6, timeout=5, progress=False)  # not transient: raised at once
        self.assertEqual(cm.exception.status, 404)
        with self.assertRaises(DilatancyError) as cm:
            c.submit_campaign(seeds=0, dry_run=True)
        self.assertEqual((cm.exception.status, cm.exception.field), (400, "seeds"))

    def test_campaign_dry_run_and_report(self):
        c = MAIN.client()
        parts = [{"figure": "2", "pressure": [2e-3], "mu": [1.0], "gamma": [0.0, 0.01]}]
        dry = c.submit_campaign(name="py campaign", preset="draft", params=TINY, seeds=1, parts=parts, dry_run=True)
        self.assertNotIn("id", dry)
        self.assertEqual(dry["jobs"], 2)
        camp = c.submit_campaign(name="py campaign", preset="draft", params=TINY, seeds=1, parts=parts)
        self.assertEqual(camp["jobs"], 2)
        self.assertEqual(c.wait(camp["id"], timeout=40, poll_s=0.2, progress=False)["state"], "done")
        self.assertIn(camp["id"], [x["id"] for x in c.campaigns()])
        self.assertEqual(c.campaign(camp["id"])["id"], camp["id"])
        for phi0 in (None, "unsheared"):
            report = c.campaign_report(camp["id"], phi0=phi0)
            self.assertEqual(report["campaign"]["id"], camp["id"])
            self.assertEqual(len(report["claims"]), 10)  # claims 1-10 (server/analysis/paper_claims.cpp)
        with self.assertRaises(DilatancyError) as cm:
            c.campaign_report(camp["id"], phi0="sideways")
        self.assertEqual(cm.exception.field, "phi0")

    def test_progress_with_tqdm(self):
        # tqdm is used when importable: a stand-in records what wait() asks of it.
        calls = []

        class FakeBar:
            def __init__(self, **kw):
                calls.append(("new", kw))
                self.n = 0

            def set_postfix_str(self, s, refresh=True):
                calls.append(("postfix", s))

            def refresh(self):
                calls.append(("n", self.n))

            def write(self, s, file=None):
                calls.append(("write", s))

            def close(self):
                calls.append(("close",))

        fake = types.ModuleType("tqdm")
        fake_auto = types.ModuleType("tqdm.auto")
        fake_auto.tqdm = FakeBar
        fake.auto = fake_auto
        saved = {k: sys.modules.get(k) for k in ("tqdm", "tqdm.auto")}
        sys.modules.update({"tqdm": fake, "tqdm.auto": fake_auto})
        try:
            c = MAIN.client()
            s = c.submit("py tqdm", gamma=[0.02], mu=[0.3], seeds=[102], preset="draft", params=TINY)
            tty = io.StringIO()
            tty.isatty = lambda: True  # the bar is for a terminal; a log or pipe gets lines
            self.assertEqual(c.wait(s, timeout=40, poll_s=0.2, file=tty)["state"], "done")
            piped = io.StringIO()
            self.assertEqual(c.wait(s, timeout=10, file=piped)["state"], "done")
            self.assertIn("done 100 %", piped.getvalue())
            n = len(calls)
        finally:
            for k, v in saved.items():
                if v is None:
                    sys.modules.pop(k, None)
                else:
                    sys.modules[k] = v
        self.assertEqual(calls[0][0], "new")
        self.assertEqual(calls[0][1]["total"], 1)
        self.assertEqual(calls[0][1]["unit"], "job")
        self.assertIn(("n", 1.0), calls)
        self.assertEqual(calls[n - 1], ("close",))
        self.assertEqual(len(calls), n, "no bar for a pipe")


class Adaptive(unittest.TestCase):
    """Sweeps with a goal (issue 18; API.md, "Adaptive sweeps"): goal=, refinement(id), wait()."""

    def test_adaptive_sweep(self):
        c = MAIN.client()
        start = current_event_id(c)
        reader = Collector(c, last_event_id=start, timeout=60)
        goal = {"gamma_resolution": 3, "max_rounds": 3}
        # One seed: round 1 is sure to add a seed at both points (fewer than 2 seeds decide nothing).
        s = c.submit("py adaptive", pressure=2e-3, gamma=[0.01, 1.0], mu=[1.0], seeds=[107], preset="draft",
                     params=TINY, goal=goal)
        self.assertEqual(s["jobs"], 2)
        first = c.refinement(s)
        self.assertEqual((first["sweep_id"], first["round"], first["state"], first["outcome"]),
                         (s["id"], 0, "refining", "batch"))
        self.assertEqual(first["goal"], {"delta_phi_error": None, "gamma_resolution": 3, "budget_cpu_s": None,
                                         "max_seeds": 12, "z": 2, "max_rounds": 3})
        self.assertEqual([d["kind"] for d in first["rounds"][0]["decisions"]], ["grid"])
        self.assertEqual(first["rounds"][0]["jobs"], 2)

        out = io.StringIO()
        done = c.wait(s, timeout=90, poll_s=0.2, file=out)
        r = c.refinement(s["id"])
        self.assertEqual(done["state"], "done", done)
        self.assertEqual(done["refinement"]["state"], "stopped", done)
        self.assertIn(done["refinement"]["outcome"], ("goal", "cap"), done["refinement"])
        self.assertEqual(r["state"], "stopped")
        self.assertEqual(set(r), {"sweep_id", "goal", "round", "state", "outcome", "reason", "spent_cpu_s",
                                  "budget_cpu_s", "rounds", "curves"})
        self.assertEqual({k: r[k] for k in done["refinement"]}, done["refinement"])
        self.assertEqual(done["spec"]["goal"], goal)
        self.assertEqual([x["round"] for x in r["rounds"]], list(range(r["round"] + 1)))
        self.assertGreaterEqual(r["round"], 2)  # the grid, a round of seeds, the stop (at the latest round 4)
        self.assertLessEqual(r["round"], goal["max_rounds"] + 1)
        seeds_round = r["rounds"][1]
        self.assertEqual((seeds_round["outcome"], seeds_round["jobs"]), ("batch", 2), seeds_round)
        self.assertEqual([(d["kind"], d["gamma"], d["seeds"]) for d in seeds_round["decisions"]],
                         [("seeds", 0.01, [1]), ("seeds", 1.0, [1])])
        last = r["rounds"][-1]
        self.assertEqual((last["outcome"], last["jobs"], last["decisions"]), (r["outcome"], 0, []))
        self.assertEqual(sum(x["jobs"] for x in r["rounds"]), done["total"])
        self.assertTrue(all(x["outcome"] == "batch" for x in r["rounds"][:-1]))
        self.assertGreater(r["spent_cpu_s"], 0)
        self.assertEqual(len(r["curves"]), 1)
        curve = r["curves"][0]
        self.assertEqual((curve["pressure"], curve["mu"]), (2e-3, 1.0))
        self.assertGreaterEqual(curve["points"], 2)
        if curve["gamma_c_bracket"] is not None:
            lo, hi = curve["gamma_c_bracket"]
            self.assertAlmostEqual(curve["gamma_c"], math.sqrt(lo * hi), delta=1e-12)
        self.assertIn("refinement round %d stopped: %s" % (r["round"], r["outcome"]), out.getvalue().splitlines()[-1])
        # the sweep events carry the refinement, up to its stop
        reader.wait_for(lambda e: e.event == "sweep" and e.data.get("id") == s["id"]
                        and (e.data.get("refinement") or {}).get("state") == "stopped", 20,
                        "sweep %d's event with its refinement stopped" % s["id"])
        mine = [e.data for e in reader.snapshot() if e.event == "sweep" and e.data.get("id") == s["id"]]
        self.assertTrue(all(set(e["refinement"]) == {"round", "state", "outcome"} for e in mine), mine)
        self.assertEqual(max(e["refinement"]["round"] for e in mine), r["round"])
        # the command line's status shows it too
        env = dict(os.environ, PYTHONPATH=CLIENT_DIR, PYTHONDONTWRITEBYTECODE="1")
        env.pop("DILATANCY_TOKEN", None)
        p = subprocess.run([sys.executable, "-m", "dilatancy_client", "--url", MAIN.url, "status", str(s["id"])],
                           capture_output=True, text=True, env=env, cwd=TMP, timeout=60)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("refinement: round %d, stopped (%s)" % (r["round"], r["outcome"]), p.stdout)

    def test_goal_refusals(self):
        c = MAIN.client()
        base = dict(pressure=2e-3, gamma=[0.01, 1.0], mu=[1.0], preset="draft", params=TINY)
        cases = [
            (dict(base, goal={"gamma_resolution": 0.5}), "goal.gamma_resolution"),
            (dict(base, goal={"max_rounds": 3}), "goal"),
            (dict(base, goal={"gamma_resolution": 3, "bogus": 1}), "goal.bogus"),
            (dict(base, goal={"delta_phi_error": 1e-3}, seeds=1), "seeds"),
            (dict(base, goal={"gamma_resolution": 3}, gamma=[0.01]), "gamma"),
            # a pressure no other test ran: the budget covers only jobs without a stored result
            (dict(base, pressure=1.23e-3, goal={"gamma_resolution": 3, "budget_cpu_s": 1e-6}), "goal.budget_cpu_s"),
        ]
        before = len(c.sweeps())
        for kw, field in cases:
            with self.subTest(field=field):
                with self.assertRaises(DilatancyError) as cm:
                    c.submit("bad goal", **kw)
                self.assertEqual((cm.exception.status, cm.exception.field), (400, field), str(cm.exception))
        self.assertEqual(len(c.sweeps()), before, "a refused goal wrote a sweep")
        parts = [{"figure": "2", "pressure": [2e-3], "mu": [1.0], "gamma": [0.01, 1.0]}]
        with self.assertRaises(DilatancyError) as cm:
            c.submit_campaign(preset="draft", params=TINY, seeds=1, parts=parts,
                              goal={"delta_phi_error": 1e-3}, dry_run=True)
        self.assertEqual((cm.exception.status, cm.exception.field), (400, "seeds"))
        with self.assertRaises(DilatancyError) as cm:
            c.submit_campaign(preset="draft", params=TINY, seeds=2, parts=parts, goal={"z": 0}, dry_run=True)
        self.assertEqual((cm.exception.status, cm.exception.field), (400, "goal.z"))
        dry = c.submit_campaign(preset="draft", params=TINY, seeds=2, parts=parts,
                                goal={"delta_phi_error": 1e-3, "gamma_resolution": 3}, dry_run=True)
        self.assertEqual((dry["jobs"], dry["dry_run"]), (4, True))
        # refinement(): 404 naming the id, for no sweep and for a sweep without a goal
        q = QUIET.client(token=Private.TOKEN)  # no workers: its jobs only wait
        plain = q.submit("py no goal", gamma=[0.01], preset="draft", params=TINY)
        for client, sid in ((q, plain["id"]), (c, 10 ** 6)):
            with self.assertRaises(DilatancyError) as cm:
                client.refinement(sid)
            self.assertEqual((cm.exception.status, cm.exception.field), (404, "id"), str(cm.exception))
        self.assertNotIn("refinement", q.sweep(plain))
        q.cancel(plain)


class Events(unittest.TestCase):
    def test_events_replay_and_reconnect(self):
        c = MAIN.client()
        proxy = CutProxy(MAIN.port)
        try:
            via = Client("http://127.0.0.1:%d" % proxy.port, timeout=10)
            start = current_event_id(c)
            reader = Collector(via, last_event_id=start, timeout=45)
            s1 = c.submit("py events 1", gamma=[0.03], mu=[0.2], seeds=[103], preset="draft", params=TINY)
            reader.wait_for(sweep_done_event(s1["id"]), 30, "sweep %d's done event" % s1["id"])
            first = reader.snapshot()
            self.assertTrue(any(e.event == "job" and e.data.get("sweep_id") == s1["id"] for e in first))
            # the network drops; events go on meanwhile; the reader comes back with Last-Event-ID
            proxy.cut()
            s2 = c.submit("py events 2", gamma=[0.03], mu=[0.2], seeds=[104], preset="draft", params=TINY)
            reader.wait_for(sweep_done_event(s2["id"]), 30, "sweep %d's done event after the cut" % s2["id"])
            self.assertGreaterEqual(proxy.accepted, 2)
            got = reader.snapshot()
            self.assertFalse([e for e in got if e.event == "resync"], "a replay, not a resync")
            runs = {seq(e.id)[0] for e in got}
            self.assertEqual(runs, {seq(start)[0]})
            numbers = [seq(e.id)[1] for e in got]
            self.assertEqual(numbers, list(range(seq(start)[1] + 1, seq(start)[1] + 1 + len(numbers))),
                             "every event once, in order, across the reconnect")
        finally:
            proxy.close()

        # a new reader naming an id of the ring gets what came after it, in order
        mid = got[len(got) // 2]
        replay = []
        for e in c.events(last_event_id=mid.id, timeout=3):
            replay.append(e)
            if len(replay) >= 3:
                break
        self.assertEqual(replay, got[len(got) // 2 + 1:len(got) // 2 + 1 + len(replay)])
        # an id the server never gave: resync first
        e = next(c.events(last_event_id="nonesuch-1", timeout=5))
        self.assertEqual(e.event, "resync")
        self.assertIn("reason", e.data)


class Private(unittest.TestCase):
    TOKEN = "s3cret-token"

    def test_token(self):
        anon = QUIET.client()
        for call in (anon.health, anon.sweeps, lambda: anon.results(), lambda: next(anon.events(timeout=5)),
                     lambda: anon.submit("x")):
            with self.assertRaises(DilatancyError) as cm:
                call()
            self.assertEqual(cm.exception.status, 401)
            self.assertEqual(cm.exception.field, "Authorization")
        wrong = QUIET.client(token="wrong")
        with self.assertRaises(DilatancyError) as cm:
            wrong.health()
        self.assertEqual(cm.exception.status, 401)

        c = QUIET.client(token=self.TOKEN)
        self.assertTrue(c.health()["ok"])
        s = c.submit("py private", gamma=[0.01, 0.02], seeds=2, preset="draft", params=TINY)
        self.assertEqual(s["jobs"], 4)
        with self.assertRaises(WaitTimeout) as cm:
            c.wait(s, timeout=0.5, poll_s=0.1, progress=False)  # no workers: it stays queued
        self.assertEqual(cm.exception.sweep["state"], "queued")
        self.assertEqual(c.cancel(s), {"cancelled": 4})
        self.assertEqual(c.wait(s, timeout=10, progress=False)["state"], "cancelled")
        with self.assertRaises(DilatancyError) as cm:
            c.retry(s)
        self.assertEqual(cm.exception.status, 409)
        self.assertEqual(c.set_priority(s, 5)["priority"], 5)
        e = next(c.events(last_event_id="nonesuch-1", timeout=5))
        self.assertEqual(e.event, "resync")


class Restart(unittest.TestCase):
    def test_server_killed_and_restarted_mid_wait(self):
        # No local workers: an outside dilatancy-worker keeps running through the restart and
        # delivers its result to the new server (retrying while it is down). Its first run holds
        # half-way (the test hooks, engine/include/dilatancy/test_hooks.hpp) until the release
        # file exists, which comes only once the server is down: the sweep is mid-way at the
        # kill, and a result is in flight while the server is away, however fast the engine is.
        release = os.path.join(TMP, "restart-release")
        srv = Server("restart", port=free_port(), workers=0).start()
        worker = spawn("restart-worker", [BINS["worker"], "--server", srv.url, "--id", "outside",
                                          "--poll-s", "0.2", "--max-backoff-s", "1", "--quiet"],
                       env={"DILATANCY_TEST_HOLD_AT": "0.5", "DILATANCY_TEST_HOLD_RELEASE": release})
        c = srv.client(timeout=5)
        start = current_event_id(c)
        s = c.submit("py restart", gamma=linear(0.01, 0.08, 8), mu=[0.5], seeds=[105], preset="draft", params=TINY)
        self.assertEqual(s["jobs"], 8)
        reader = Collector(c, last_event_id=start, timeout=60)
        out = io.StringIO()
        result = {}

        def waiter():
            try:
                result["sweep"] = c.wait(s, timeout=50, poll_s=0.2, file=out)
            except BaseException as e:  # noqa: BLE001 - reported below
                result["error"] = e

        t = threading.Thread(target=waiter, daemon=True)
        t.start()
        worker_log = os.path.join(TMP, "restart-worker.log")
        for _ in deadline_loop(30, "the outside worker's first run held half-way (%s)" % worker_log, 0.05):
            with open(worker_log, errors="replace") as f:
                if "test hold: held at" in f.read():
                    break
        # The claim of the held job is an event of the first server.
        reader.wait_for(lambda e: e.event == "job", 20, "a job event from the first server")
        self.assertEqual(c.sweep(s["id"])["counts"]["done"], 0)
        srv.kill()  # SIGKILL: no goodbye to anyone
        for _ in deadline_loop(20, "wait() to say the server does not answer", 0.05):
            if "no answer from" in out.getvalue():
                break
        self.assertTrue(t.is_alive(), "wait() returned while the server was down: %r" % result)
        # The held run goes on and ends while the server is down: its result waits for the new one.
        with open(release, "w"):
            pass
        for _ in deadline_loop(30, "the held run to go on (%s)" % worker_log, 0.05):
            with open(worker_log, errors="replace") as f:
                if "test hold: released" in f.read():
                    break
        self.assertTrue(t.is_alive(), "wait() returned while the server was down: %r" % result)
        srv.start()  # same port, same database
        t.join(55)
        self.assertFalse(t.is_alive(), "wait() did not return")
        self.assertNotIn("error", result, "%r\n%s\n%s" % (result.get("error"), out.getvalue(), tail("restart")))
        self.assertEqual(result["sweep"]["state"], "done", result["sweep"])
        self.assertEqual(result["sweep"]["counts"]["done"], 8)
        text = out.getvalue()
        self.assertRegex(text, r"no answer from .*; retrying with backoff \(timeout 50 s\)", text)
        self.assertIn("the server answers again", text)
        self.assertEqual(len(c.results(sweep=s["id"])), 8)
        # the event reader reconnected with its last id; the new server (another RUN) says resync
        # (what came before it is not replayed: the reader reloads, as the page does)
        reader.wait_for(lambda e: e.event == "resync", 20, "a resync after the restart")
        got = reader.snapshot()
        k = next(i for i, e in enumerate(got) if e.event == "resync")
        self.assertNotEqual(seq(got[k - 1].id)[0], seq(got[k].id)[0])
        kill(worker)
        srv.kill()


class CommandLine(unittest.TestCase):
    def cli(self, *args, stdin=None, token=None):
        env = dict(os.environ, PYTHONPATH=CLIENT_DIR, PYTHONDONTWRITEBYTECODE="1")
        env.pop("DILATANCY_TOKEN", None)
        env.pop("DILATANCY_URL", None)
        if token:
            env["DILATANCY_TOKEN"] = token
        p = subprocess.run([sys.executable, "-m", "dilatancy_client"] + list(args), input=stdin,
                           capture_output=True, text=True, env=env, cwd=TMP, timeout=60)
        return p.returncode, p.stdout, p.stderr

    def test_cli(self):
        url = ["--url", MAIN.url]
        rc, out, err = self.cli("--help")
        self.assertEqual(rc, 0)
        self.assertIn("exit status", out)
        spec_path = os.path.join(TMP, "cli-sweep.json")
        with open(spec_path, "w") as f:
            json.dump({"name": "py cli", "gamma": [0.04, 0.05], "mu": [0.7], "seeds": [106],
                       "preset": "draft", "params": TINY}, f)
        rc, out, err = self.cli(*url, "submit", spec_path, "--wait", "--timeout", "40", "--poll", "0.2")
        self.assertEqual(rc, 0, err)
        sid = json.loads(out)["id"]
        self.assertIn("done 100 %", err)

        rc, out, err = self.cli(*url, "status", str(sid))
        self.assertEqual(rc, 0, err)
        self.assertIn('sweep %d "py cli": done' % sid, out)
        rc, out, err = self.cli(*url, "status", str(sid), "--json")
        self.assertEqual(json.loads(out)["state"], "done")
        rc, out, err = self.cli(*url, "wait", str(sid), "--timeout", "10", "--quiet")
        self.assertEqual((rc, err), (0, ""))

        rc, out, err = self.cli(*url, "results", "--sweep", str(sid))
        self.assertEqual(rc, 0, err)
        lines = out.splitlines()
        self.assertEqual(lines[0].split()[:6], ["job_id", "sweep_id", "pressure", "gamma", "mu", "seed"])
        self.assertEqual(len(lines), 3)
        rc, out, err = self.cli(*url, "results", "--sweep", str(sid), "--gamma", "0.05", "--json")
        rows = json.loads(out)
        self.assertEqual([r["gamma"] for r in rows], [0.05])
        rc, out, err = self.cli(*url, "results", "--sweep", str(sid), "mu=0.7", "--limit", "1", "--json")
        self.assertEqual(len(json.loads(out)), 1)
        csv_path = os.path.join(TMP, "cli.csv")
        rc, out, err = self.cli(*url, "csv", "--sweep", str(sid), "-o", csv_path)
        self.assertEqual(rc, 0, err)
        with open(csv_path) as f:
            table = list(csv.DictReader(f))
        self.assertEqual(sorted(float(r["gamma"]) for r in table), [0.04, 0.05])
        rc, out, err = self.cli(*url, "csv", "--sweep", str(sid))
        self.assertEqual(out.splitlines()[0].split(",")[:3], ["job_id", "sweep_id", "pressure"])
        rc, out, err = self.cli(*url, "aggregate", "--sweep", str(sid))
        self.assertEqual(json.loads(out)["total"], 2)
        rc, out, err = self.cli(*url, "health")
        self.assertTrue(json.loads(out)["ok"])
        rc, out, err = self.cli(*url, "events", "--last-event-id", "nonesuch-1", "--timeout", "1")
        self.assertEqual(rc, 0, err)
        self.assertEqual(json.loads(out.splitlines()[0])["event"], "resync")

        # errors: the server's, naming the field (1); ours (2); no server (3)
        rc, out, err = self.cli(*url, "submit", "-", stdin='{"name": "bad", "gamma": [0.1, 3]}')
        self.assertEqual(rc, 1)
        self.assertIn("HTTP 400, field gamma[1]", err)
        self.assertIn("must be in [0, 1], got 3", err)
        rc, out, err = self.cli(*url, "results", "bogus=1")
        self.assertEqual(rc, 1)
        self.assertIn("field bogus", err)
        rc, out, err = self.cli(*url, "status", "999999")
        self.assertEqual(rc, 1)
        bad_path = os.path.join(TMP, "not.json")
        with open(bad_path, "w") as f:
            f.write("{name: 1}")
        rc, out, err = self.cli(*url, "submit", bad_path)
        self.assertEqual(rc, 2)
        self.assertIn("not.json: not JSON", err)
        rc, out, err = self.cli(*url, "submit", "-", stdin="[1, 2]")
        self.assertEqual(rc, 2)
        self.assertIn("want a JSON object", err)
        rc, out, err = self.cli(*url, "submit", os.path.join(TMP, "missing.json"))
        self.assertEqual(rc, 2)
        rc, out, err = self.cli(*url, "results", "oops")
        self.assertEqual(rc, 2)
        self.assertIn("KEY=VALUE", err)
        rc, out, err = self.cli(*url, "frobnicate")
        self.assertEqual(rc, 2)
        rc, out, err = self.cli("--url", "http://127.0.0.1:%d" % free_port(), "status", "1")
        self.assertEqual(rc, 3)
        self.assertIn("Connection refused", err)

        # the private server: the token from the environment or a file; wait's 4 and 5
        qurl = ["--url", QUIET.url]
        rc, out, err = self.cli(*qurl, "health")
        self.assertEqual(rc, 1)
        self.assertIn("HTTP 401", err)
        token_file = os.path.join(TMP, "token")
        with open(token_file, "w") as f:
            f.write(Private.TOKEN + "\n")
        rc, out, err = self.cli(*qurl, "--token-file", token_file, "submit", "-",
                                stdin=json.dumps({"name": "py cli queued", "gamma": [0.07], "preset": "draft", "params": TINY}))
        self.assertEqual(rc, 0, err)
        qid = json.loads(out)["id"]
        rc, out, err = self.cli(*qurl, "wait", str(qid), "--timeout", "0.5", "--poll", "0.1", token=Private.TOKEN)
        self.assertEqual(rc, 4, err)
        self.assertIn("not finished within 0.5 s", err)
        rc, out, err = self.cli(*qurl, "--token", Private.TOKEN, "cancel", str(qid))
        self.assertEqual((rc, json.loads(out)), (0, {"cancelled": 1}))
        rc, out, err = self.cli(*qurl, "wait", str(qid), "--timeout", "10", token=Private.TOKEN)
        self.assertEqual(rc, 5, err)
        self.assertIn("ended cancelled", err)
        rc, out, err = self.cli(*qurl, "retry", str(qid), token=Private.TOKEN)
        self.assertEqual(rc, 1)
        self.assertIn("HTTP 409", err)


class Install(unittest.TestCase):
    def test_pip_install_into_venv(self):
        # The interpreter: this one when it has pip, setuptools and wheel (a --no-build-isolation
        # build needs all three; pyenv's builds lack wheel), else Debian's /usr/bin/python3.
        probe = ("import importlib.util as u, sys\n"
                 "sys.exit(0 if all(u.find_spec(m) for m in ('pip', 'setuptools', 'wheel')) else 1)")
        python = None
        for cand in [sys.executable, "/usr/bin/python3"]:
            if os.path.exists(cand) and subprocess.run([cand, "-c", probe], capture_output=True).returncode == 0:
                python = cand
                break
        if python is None:
            self.skipTest("no python3 with pip, setuptools and wheel (Debian: python3-pip python3-setuptools python3-wheel)")
        work = os.path.join(TMP, "pip")
        src = os.path.join(work, "src")
        shutil.copytree(CLIENT_DIR, src, ignore=shutil.ignore_patterns("__pycache__", "build", "*.egg-info"))
        venv = os.path.join(work, "venv")
        subprocess.run([python, "-m", "venv", "--system-site-packages", "--without-pip", venv], check=True, timeout=60)
        vpy = os.path.join(venv, "bin", "python")
        env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
        env.pop("PYTHONPATH", None)
        p = subprocess.run([vpy, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", src],
                           capture_output=True, text=True, env=env, cwd=work, timeout=120)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        p = subprocess.run([vpy, "-c", "import dilatancy_client as d; print(d.__file__, d.__version__)"],
                           capture_output=True, text=True, env=env, cwd=work, timeout=30)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(p.stdout.startswith(os.path.join(venv, "lib")), p.stdout)
        self.assertIn(dilatancy_client.__version__, p.stdout)
        p = subprocess.run([os.path.join(venv, "bin", "dilatancy-client"), "--url", MAIN.url, "health"],
                           capture_output=True, text=True, env=env, cwd=work, timeout=30)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(json.loads(p.stdout)["ok"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", default=os.path.join(ROOT, "build", "bin", "dilatancy-server"))
    ap.add_argument("--worker", default=os.path.join(ROOT, "build", "bin", "dilatancy-worker"))
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder (databases, logs)")
    a, rest = ap.parse_known_args()
    for k in ("server", "worker"):
        path = os.path.abspath(getattr(a, k))
        if not os.access(path, os.X_OK):
            print("test_client.py: --%s %s: not an executable (build it first)" % (k, path), file=sys.stderr)
            return 2
        BINS[k] = path
    t0 = time.monotonic()
    prog = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2)
    ok = prog.result.wasSuccessful()
    for p in PROCS:  # tearDownModule did; again, should setUpModule have failed half way
        kill(p)
    if not ok:
        for name, path in LOGS:
            try:
                with open(path, errors="replace") as f:
                    print("--- %s:\n%s" % (name, "".join(f.readlines()[-30:])), file=sys.stderr)
            except OSError:
                pass
    print("python.client: %.1f s" % (time.monotonic() - t0), file=sys.stderr)
    if TMP and (a.keep or not ok):
        print("python.client: kept %s" % TMP, file=sys.stderr)
    elif TMP:
        shutil.rmtree(TMP, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
