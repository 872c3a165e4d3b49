"""The client of the dilatancy sweep service (server/API.md), on the standard library only."""

import http.client
import json
import random
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from collections import namedtuple

__all__ = [
    "Client",
    "DilatancyError",
    "ServerUnreachable",
    "WaitTimeout",
    "Results",
    "Event",
    "log",
    "linear",
    "TERMINAL_STATES",
]

#: A sweep in one of these states has nothing left to run (server/API.md, "state").
TERMINAL_STATES = ("done", "failed", "cancelled")

# The order of the columns of a result row (GET /api/results.csv's header) and of an aggregate
# group, for a server without GET /api/result-fields (before issue 31); a newer one names its
# measured fields there (Client.result_fields), and the columns follow its table. Keys the
# server adds beyond those follow, alphabetically.
RESULT_COLUMNS = (
    "job_id", "sweep_id", "pressure", "gamma", "mu", "seed", "delta_phi", "delta_phi_err",
    "phi0", "storage_modulus", "loss_modulus", "engine_version", "finished_at",
)
GROUP_COLUMNS = (
    "pressure", "mu", "gamma", "n", "delta_phi", "delta_phi_err", "delta_phi_sem", "phi0",
    "storage_modulus", "loss_modulus", "engine_version", "seeds",
)


class DilatancyError(Exception):
    """A request the server refused, or could not answer.

    status: the HTTP status (None when no answer came: see ServerUnreachable); message: the
    server's "error" text; field: the server's "field", the dotted/indexed path of the offending
    value in the request ("gamma[0]", "params.n", "sweep"), or None when no single field is at
    fault; retry_after: the Retry-After header's seconds (503), else None; body: the raw answer.
    """

    def __init__(self, status, message, field=None, retry_after=None, body=None):
        super().__init__(status, message, field)
        self.status = status
        self.message = message
        self.field = field
        self.retry_after = retry_after
        self.body = body

    @property
    def transient(self):
        """True for what passes by itself: no answer, 503 (a cap, a full disk), 502/504 (a
        proxy in front of a restarting server), 408."""
        return self.status is None or self.status in (408, 502, 503, 504)

    def __str__(self):
        where = "" if self.field is None else " (field %s)" % self.field
        if self.status is None:
            return "%s%s" % (self.message, where)
        return "HTTP %d: %s%s" % (self.status, self.message, where)


class ServerUnreachable(DilatancyError):
    """No answer: the connection was refused or reset, or timed out (status None)."""

    def __init__(self, message):
        super().__init__(None, message)


class WaitTimeout(TimeoutError):
    """wait() gave up: the sweep was not finished within the timeout. `sweep` holds its last
    summary (None if the server never answered)."""

    def __init__(self, message, sweep=None):
        super().__init__(message)
        self.sweep = sweep


class Results(list):
    """A list of dicts (result rows, aggregate groups, jobs) with the answer's other keys as
    attributes (`total`, `grouped_by`) and `to_pandas()`."""

    def __init__(self, rows=(), columns=(), **attrs):
        super().__init__(rows)
        self.columns = tuple(columns)
        for k, v in attrs.items():
            setattr(self, k, v)

    def to_pandas(self, flatten=True):
        """A pandas.DataFrame of the rows; nested dicts (an aggregate group's `params`) become
        dotted columns ("params.n") unless flatten=False. Needs pandas (Debian: python3-pandas,
        or pip install pandas)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError(
                "to_pandas() needs pandas, which is not installed "
                "(Debian: apt install python3-pandas; else pip install pandas)") from e
        rows = [_flatten(r) for r in self] if flatten else list(self)
        seen = {}
        for r in rows:
            for k in r:
                seen.setdefault(k, None)
        known = [c for c in self.columns if c in seen or not rows]
        rest = sorted(k for k in seen if k not in self.columns)
        return pandas.DataFrame(rows, columns=known + rest)


def _flatten(row, prefix=""):
    out = {}
    for k, v in row.items():
        if isinstance(v, dict):
            out.update(_flatten(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


#: One server-sent event: its type ("job", "sweep", "resync", ...), its data (the JSON
#: parsed; the text when it is not JSON) and its id ("RUN-SEQ"). Unpacks as (event, data, id).
Event = namedtuple("Event", ["event", "data", "id"])


def log(a, b, n):
    """A log-spaced axis from a to b, n points, ends exact (the server expands it)."""
    return {"log": [a, b, n]}


def linear(a, b, n):
    """A linear axis from a to b, n points, ends exact (the server expands it)."""
    return {"linear": [a, b, n]}


def _jsonable(x):
    # numpy arrays and scalars, ranges, tuples, sets: what a notebook hands over.
    if hasattr(x, "tolist"):
        return x.tolist()
    if isinstance(x, (range, set, frozenset)):
        return list(x)
    raise TypeError("%r (%s) is not JSON" % (x, type(x).__name__))


def _axis(v):
    """An axis as the server takes it: a list, {"log"|"linear": [a, b, n]}; a single number is
    a list of one; anything iterable (a tuple, a range, a numpy array) becomes a list."""
    if v is None or isinstance(v, (dict, list, str)):
        return v
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return [v]
    if hasattr(v, "tolist"):
        v = v.tolist()
        return v if isinstance(v, list) else [v]
    try:
        return list(v)
    except TypeError:
        return v  # the server names the field and what it wanted


def _seeds(v):
    if v is None or isinstance(v, (int, list)):
        return v
    if hasattr(v, "tolist"):
        return v.tolist()
    try:
        return list(v)
    except TypeError:
        return v


def _query_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)  # the shortest text that reads back as the same double
    if hasattr(v, "item"):  # a numpy scalar
        return _query_value(v.item())
    return str(v)


def _refining(s):
    """Whether a sweep summary says its refinement (a sweep with a goal) goes on: its next
    round is still to come, whatever its state."""
    r = s.get("refinement") if isinstance(s, dict) else None
    return isinstance(r, dict) and r.get("state") == "refining"


def _sweep_id(s):
    # wait(c.submit(...)) works: the answer's "id".
    if isinstance(s, dict):
        return int(s["id"])
    return int(s)


def _filters(f):
    # sweep=c.submit(...) works: the answer's "id".
    if isinstance(f.get("sweep"), dict):
        f["sweep"] = _sweep_id(f["sweep"])
    return f


def _is_loopback(host):
    host = (host or "").strip("[]").lower()
    return host in ("localhost", "::1") or host.startswith("127.") or host.endswith(".localhost")


class _Backoff:
    """Equal jitter: the ceiling starts at `first` and doubles up to `most`; each wait is drawn
    from the ceiling's upper half (as dilatancy-worker's), so clients cut off by one restart do
    not come back in lockstep."""

    def __init__(self, first=0.5, most=10.0):
        self.first, self.most, self.ceiling = first, most, first

    def next(self):
        c = self.ceiling
        self.ceiling = min(self.most, self.ceiling * 2)
        return random.uniform(c / 2, c)

    def reset(self):
        self.ceiling = self.first


class Client:
    """A dilatancy-server at `url` (default http://127.0.0.1:8080).

    token: sent as `Authorization: Bearer TOKEN` on every request (a server with --token needs
    it for POST and PATCH, a --private one for every /api/ route). timeout: seconds for one
    request. Proxies from the environment (http_proxy, ...) are used except for a loopback
    server.
    """

    def __init__(self, url="http://127.0.0.1:8080", token=None, timeout=30.0):
        if "://" not in url:
            url = "http://" + url
        self.url = url.rstrip("/")
        parts = urllib.parse.urlsplit(self.url)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise ValueError("url: want http://HOST:PORT, got %r" % url)
        self.token = token or None
        self.timeout = timeout
        handlers = [urllib.request.ProxyHandler({})] if _is_loopback(parts.hostname) else []
        self._opener = urllib.request.build_opener(*handlers)

    def __repr__(self):
        return "Client(%r%s)" % (self.url, ", token=..." if self.token else "")

    # ---- HTTP ----------------------------------------------------------------------------

    def _url(self, path, query=None):
        u = self.url + path
        if query:
            q = [(k, _query_value(v)) for k, v in query.items() if v is not None]
            if q:
                u += "?" + urllib.parse.urlencode(q)
        return u

    def _open(self, method, path, query=None, body=None, headers=None, timeout=None):
        """The open response (2xx), or DilatancyError / ServerUnreachable."""
        data = None
        h = {"Accept": "application/json"}
        if body is not None:
            data = json.dumps(body, default=_jsonable, allow_nan=False).encode("utf-8")
            h["Content-Type"] = "application/json"
        if self.token:
            h["Authorization"] = "Bearer " + self.token
        h.update(headers or {})
        req = urllib.request.Request(self._url(path, query), data=data, headers=h, method=method)
        try:
            return self._opener.open(req, timeout=self.timeout if timeout is None else timeout)
        except urllib.error.HTTPError as e:
            raise self._refusal(e) from None
        except urllib.error.URLError as e:
            raise ServerUnreachable("%s: no answer from %s (%s)" % (path, self.url, e.reason)) from None
        except (OSError, http.client.HTTPException) as e:
            raise ServerUnreachable("%s: no answer from %s (%s)" % (path, self.url, e or type(e).__name__)) from None

    @staticmethod
    def _refusal(e):
        try:
            raw = e.read()
        except (OSError, http.client.HTTPException):
            raw = b""
        text = raw.decode("utf-8", "replace")
        message, field = text.strip() or e.reason or "HTTP %d" % e.code, None
        try:
            j = json.loads(text)
            if isinstance(j, dict) and "error" in j:
                message, field = j["error"], j.get("field")
        except ValueError:
            pass
        retry_after = None
        ra = e.headers.get("Retry-After") if e.headers else None
        if ra:
            try:
                retry_after = float(ra)
            except ValueError:
                pass
        return DilatancyError(e.code, message, field, retry_after, text)

    def _request(self, method, path, query=None, body=None, raw=False, timeout=None):
        resp = self._open(method, path, query, body, timeout=timeout)
        try:
            data = resp.read()
        except (OSError, http.client.HTTPException) as e:
            raise ServerUnreachable("%s: the answer from %s was cut off (%s)" % (path, self.url, e)) from None
        finally:
            resp.close()
        if raw:
            return data.decode("utf-8")
        if not data:
            return None  # 204
        try:
            return json.loads(data)
        except ValueError:
            raise DilatancyError(resp.status, "%s: the answer is not JSON: %r" % (path, data[:200])) from None

    def get(self, path, **query):
        """GET any route; the JSON answer."""
        return self._request("GET", path, query)

    def post(self, path, body=None):
        """POST any route with a JSON body; the JSON answer."""
        return self._request("POST", path, body=body)

    # ---- reads ---------------------------------------------------------------------------

    def health(self):
        """GET /api/health: {"ok", "engine": {"version", ...}, "workers", "http", ...}."""
        return self.get("/api/health")

    def presets(self):
        """GET /api/presets: the named parameter sets."""
        return self.get("/api/presets")["presets"]

    def result_fields(self):
        """GET /api/result-fields: the measured quantities of a result, as the server's table
        ([{"name", "unit", "meaning", "required"}], in order), asked once per client. A server
        before issue 31 has no such route: the fields of RESULT_COLUMNS, then."""
        if getattr(self, "_result_fields", None) is None:
            try:
                self._result_fields = self.get("/api/result-fields")["fields"]
            except DilatancyError as e:
                if e.status != 404:
                    raise
                self._result_fields = [{"name": n, "unit": "", "meaning": "", "required": True}
                                       for n in RESULT_COLUMNS[6:-2]]
        return self._result_fields

    def _columns(self, grouped):
        """The order of a result row's columns (grouped: an aggregate group's), from the table."""
        names = [f["name"] for f in self.result_fields()]
        if grouped:
            out = ["pressure", "mu", "gamma", "n"]
            for n in names:
                out.append(n)
                if n == "delta_phi_err":
                    out.append("delta_phi_sem")
            return tuple(out + ["engine_version", "seeds"])
        return tuple(["job_id", "sweep_id", "pressure", "gamma", "mu", "seed"] + names + ["engine_version", "finished_at"])

    def sweeps(self, **query):
        """GET /api/sweeps: every sweep's summary, newest first."""
        return self.get("/api/sweeps", **query)["sweeps"]

    def sweep(self, sweep_id):
        """GET /api/sweeps/{id}: counts, progress, eta_s, state, the submitted spec."""
        return self.get("/api/sweeps/%d" % _sweep_id(sweep_id))

    def jobs(self, sweep_id, state=None, page_size=1000):
        """GET /api/sweeps/{id}/jobs, every page: the sweep's jobs (without results), optionally
        those in one state ("queued", "running", "done", "failed", "cancelled")."""
        sid = _sweep_id(sweep_id)
        rows, offset, total = [], 0, None
        while True:
            page = self.get("/api/sweeps/%d/jobs" % sid, state=state, limit=page_size, offset=offset)
            rows.extend(page["jobs"])
            total = page.get("total")
            offset += len(page["jobs"])
            if not page["jobs"] or total is None or offset >= total:
                break
        return Results(rows, total=total)

    def job(self, job_id):
        """GET /api/jobs/{id}: parameters, state, progress, result, provenance."""
        return self.get("/api/jobs/%d" % int(job_id))

    def snapshot(self, job_id):
        """GET /api/jobs/{id}/snapshot: a done job's final configuration."""
        return self.get("/api/jobs/%d/snapshot" % int(job_id))

    def study(self, sweep_id):
        """GET /api/sweeps/{id}/study: an accuracy-cost study's analysis."""
        return self.get("/api/sweeps/%d/study" % _sweep_id(sweep_id))

    def refinement(self, sweep_id):
        """GET /api/sweeps/{id}/refinement: an adaptive sweep's (a sweep or campaign with a
        goal) refinement: {"sweep_id", "goal" (every key, null where unset), "round", "state"
        ("refining" | "stopped"), "outcome" ("batch" | "goal" | "budget" | "cap" |
        "cancelled"), "reason", "spent_cpu_s", "budget_cpu_s", "rounds": [{"round", "jobs",
        "outcome", "reason", "decisions": [...], ...}], "curves": [{"pressure", "mu",
        "gamma_c", "gamma_c_bracket", "peak_gamma", "delta_phi_max", ...}]}. A sweep without a
        goal is the server's 404 (field "id")."""
        return self.get("/api/sweeps/%d/refinement" % _sweep_id(sweep_id))

    def results(self, page_size=1000, **filters):
        """GET /api/results, every page: the result rows as a list of dicts (`Results`, with
        `total` and `to_pandas()`).

        filters: the route's query parameters (sweep=, pressure=, mu=, gamma=, gamma_min=,
        gamma_max=, and whatever else the server filters on); an unknown one is the server's 400.
        limit= and offset= take a slice; without them every row comes, page_size at a time. For
        a snapshot of a store that changes meanwhile, results_csv() is one request.
        """
        filters = _filters(filters)
        offset = int(filters.pop("offset", 0) or 0)
        cap = filters.pop("limit", None)
        rows, total = [], None
        while cap is None or len(rows) < cap:
            want = page_size if cap is None else min(page_size, cap - len(rows))
            page = self.get("/api/results", limit=want, offset=offset, **filters)
            rows.extend(page["results"])
            total = page.get("total")
            nxt = page.get("next_offset")
            if nxt is None or not page["results"]:
                break
            offset = nxt
        return Results(rows, self._columns(grouped=False), total=total)

    def aggregate(self, **filters):
        """GET /api/results/aggregate: rows grouped over seeds (`Results` of groups, with
        `grouped_by`, `total` and `to_pandas()`; a group's `params` become "params.KEY"
        columns)."""
        a = self.get("/api/results/aggregate", **_filters(filters))
        return Results(a["groups"], self._columns(grouped=True), total=a.get("total"), grouped_by=a.get("grouped_by"))

    def results_csv(self, path=None, **filters):
        """GET /api/results.csv: every matching row as CSV text (17 significant digits); with
        path=, also written to that file."""
        text = self._request("GET", "/api/results.csv", _filters(filters), raw=True)
        if path is not None:
            with open(path, "w", encoding="utf-8", newline="") as f:
                f.write(text)
        return text

    def campaigns(self):
        """GET /api/campaigns: every campaign's summary, newest first."""
        return self.get("/api/campaigns")["campaigns"]

    def campaign(self, campaign_id):
        """GET /api/campaigns/{id}: a campaign's summary."""
        return self.get("/api/campaigns/%d" % _sweep_id(campaign_id))

    def campaign_report(self, campaign_id, phi0=None):
        """GET /api/campaigns/{id}/report: the paper's claims checked on the stored results;
        phi0="relaxed" (the server's default) or "unsheared"."""
        return self.get("/api/campaigns/%d/report" % _sweep_id(campaign_id), phi0=phi0)

    # ---- writes --------------------------------------------------------------------------

    def submit(self, name, pressure=None, gamma=None, mu=None, seeds=None, preset=None,
               params=None, priority=None, study=None, goal=None):
        """POST /api/sweeps: a sweep of pressure x gamma x mu x seeds.

        Each axis: a list, a number, log(a, b, n), linear(a, b, n) (or {"log": [a, b, n]}); absent
        means the single value of the preset/params. seeds: a count k (seeds 1..k) or a list.
        preset: "draft", "standard" (the server's default), "paper"; params: engine parameters
        ({"n": 400, ...}); priority: higher runs first. study: an accuracy-cost study's spec.
        goal: an adaptive sweep's goal ({"gamma_resolution": 1.26, "delta_phi_error": 2e-4,
        "budget_cpu_s": 20000, "max_seeds": 12, "z": 2, "max_rounds": 20}, at least one of the
        first two): the server refines the sweep round by round (refinement(id)); wait() waits
        for the refinement to stop. Arguments left None are not sent.
        Returns {"id", "jobs", "reused", "url", "estimated_cpu_s", "estimate_measured"}.
        """
        body = {"name": name}
        for key, v in (("pressure", _axis(pressure)), ("gamma", _axis(gamma)), ("mu", _axis(mu)),
                       ("seeds", _seeds(seeds)), ("preset", preset), ("params", params),
                       ("priority", priority), ("study", study), ("goal", goal)):
            if v is not None:
                body[key] = v
        return self.post("/api/sweeps", body)

    def submit_spec(self, spec):
        """POST /api/sweeps with a body as it is (a JSON file's contents)."""
        return self.post("/api/sweeps", spec)

    def submit_campaign(self, kind="paper", name=None, preset=None, params=None, seeds=None,
                        parts=None, gamma=None, priority=None, dry_run=None, goal=None, **more):
        """POST /api/campaigns: "reproduce the paper" as one request.

        dry_run=True counts and estimates, writes nothing (the answer has no "id"). parts: a
        list of {"figure", "pressure", "mu", "gamma"} (axes as in submit()); gamma replaces every
        part's gamma axis. goal: refine the campaign round by round, as submit()'s goal.
        Arguments left None are not sent (the server's defaults: the paper's preset and grid, 3
        seeds). Returns {"id", "jobs", "reused", "to_run", "estimated_cpu_s",
        "estimated_wall_s", ...}.
        """
        body = {"kind": kind}
        if parts is not None:
            parts = [dict(p, **{k: _axis(p[k]) for k in ("pressure", "mu", "gamma") if k in p})
                     if isinstance(p, dict) else p for p in parts]
        for key, v in (("name", name), ("preset", preset), ("params", params), ("seeds", _seeds(seeds)),
                       ("parts", parts), ("gamma", _axis(gamma)), ("priority", priority),
                       ("dry_run", dry_run), ("goal", goal)):
            if v is not None:
                body[key] = v
        body.update(more)
        return self.post("/api/campaigns", body)

    def cancel(self, sweep_id):
        """POST /api/sweeps/{id}/cancel: queued and running jobs become cancelled; {"cancelled": K}."""
        return self.post("/api/sweeps/%d/cancel" % _sweep_id(sweep_id), {})

    def retry(self, sweep_id):
        """POST /api/sweeps/{id}/retry: failed jobs go back to the queue; {"requeued": K}
        (409 when none failed)."""
        return self.post("/api/sweeps/%d/retry" % _sweep_id(sweep_id), {})

    def set_priority(self, sweep_id, priority):
        """PATCH /api/sweeps/{id} {"priority": P}: the sweep's summary."""
        return self._request("PATCH", "/api/sweeps/%d" % _sweep_id(sweep_id), body={"priority": priority})

    # ---- waiting and events --------------------------------------------------------------

    def wait(self, sweep_id, timeout=None, progress=True, poll_s=1.0, file=None):
        """Polls the sweep until it is done, failed or cancelled; returns its last summary
        (check its "state"). A sweep with a goal is waited for until its refinement stops
        (its summary's "refinement": {"state": "stopped", "outcome", "reason", ...}): never
        while it says "refining", whatever the state between rounds.

        timeout: seconds (None: no limit), then WaitTimeout. progress: on `file` (default
        stderr), a tqdm bar when tqdm is installed and `file` is a terminal (or in a notebook),
        else a plain line. A server that cannot be reached (refused, reset, restarting, not
        answering) or answers 503/502/504 is asked again with backoff (0.5 s doubling to 10 s,
        jittered, at least its Retry-After) until the timeout; any other refusal (404: no such
        sweep, 401) raises DilatancyError at once.
        """
        sid = _sweep_id(sweep_id)
        deadline = None if timeout is None else time.monotonic() + timeout
        shown = _Progress(sid, file if file is not None else sys.stderr) if progress else None
        backoff = _Backoff()
        last = None
        down_since = noted_at = None
        try:
            while True:
                t = self.timeout
                if deadline is not None:  # a server that hangs holds no request past the timeout
                    t = min(t, max(0.5, deadline - time.monotonic()))
                try:
                    s = self._request("GET", "/api/sweeps/%d" % sid, timeout=t)
                except DilatancyError as e:
                    if not e.transient:
                        raise
                    delay = max(backoff.next(), e.retry_after or 0.0)
                    if deadline is not None:
                        left = deadline - time.monotonic()
                        if left <= 0:
                            raise WaitTimeout("sweep %d: not finished within %g s; the server last "
                                              "failed to answer: %s" % (sid, timeout, e), last) from None
                        delay = min(delay, left)
                    now = time.monotonic()
                    if down_since is None:
                        down_since = noted_at = now
                        if shown:
                            shown.note("sweep %d: %s; retrying with backoff%s" % (
                                sid, e, "" if timeout is None else " (timeout %g s)" % timeout))
                    elif shown and now - noted_at >= 15:
                        noted_at = now
                        shown.note("sweep %d: still no answer after %.0f s (%s); retrying" % (sid, now - down_since, e))
                    time.sleep(delay)
                    continue
                if down_since is not None and shown:
                    shown.note("sweep %d: the server answers again (after %.1f s)"
                               % (sid, time.monotonic() - down_since))
                down_since = None
                backoff.reset()
                last = s
                if shown:
                    shown.update(s)
                if s.get("state") in TERMINAL_STATES and not _refining(s):
                    return s
                delay = poll_s
                if deadline is not None:
                    left = deadline - time.monotonic()
                    if left <= 0:
                        raise WaitTimeout("sweep %d: not finished within %g s (%s%s, progress %.0f %%)"
                                          % (sid, timeout, s.get("state"),
                                             ", refining" if _refining(s) else "",
                                             100 * (s.get("progress") or 0)), s)
                    delay = min(delay, left)
                time.sleep(delay)
        finally:
            if shown:
                shown.close()

    def events(self, last_event_id=None, timeout=None, reconnect=True, read_timeout=45.0):
        """The server-sent events of GET /api/events, as Event(event, data, id) tuples: "job"
        ({"id", "sweep_id", "state", "progress", ...}) and "sweep" ({"id", "state", "counts",
        "progress", "eta_s", and "refinement": {"round", "state", "outcome"} for a sweep with a
        goal}) on every change, and "resync" when events were missed (the server no longer
        held them, or it restarted): the reader should reload what it shows.

        last_event_id: start after that event (the server replays what came since). On a
        disconnect it reconnects (reconnect=True), sending Last-Event-ID, after the server's
        `retry:` delay (2 s) with jitter, backing off while the server is down or answers 503.
        timeout: seconds after which the generator ends (None: never). read_timeout: a
        connection silent that long is taken for dead (the server writes a comment every 15 s).
        A 401 or other refusal raises DilatancyError.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        last = last_event_id
        retry_s = 2.0
        backoff = _Backoff(retry_s, 30.0)

        def left():
            return None if deadline is None else deadline - time.monotonic()

        while True:
            l = left()
            if l is not None and l <= 0:
                return
            headers = {"Accept": "text/event-stream", "Cache-Control": "no-cache"}
            if last:
                headers["Last-Event-ID"] = last
            t = read_timeout if l is None else max(0.05, min(read_timeout, l))
            try:
                resp = self._open("GET", "/api/events", headers=headers, timeout=t)
            except DilatancyError as e:
                if not (e.transient and reconnect):
                    raise
                delay = max(backoff.next(), e.retry_after or 0.0)
            else:
                try:
                    for kind, value in _sse(resp):
                        if kind == "retry":
                            retry_s = value
                            continue
                        backoff.reset()
                        if value.id is not None:
                            last = value.id
                        yield value
                        l = left()
                        if l is not None and l <= 0:
                            return
                except (OSError, http.client.HTTPException, ValueError):
                    pass  # the connection broke or went silent: reconnect below
                finally:
                    resp.close()
                if not reconnect:
                    return
                delay = random.uniform(retry_s / 2, retry_s)
            l = left()
            if l is not None:
                if l <= 0:
                    return
                delay = min(delay, l)
            time.sleep(delay)


def _sse(resp):
    """Parses a text/event-stream: yields ("event", Event) and ("retry", seconds)."""
    event, data = "", []
    last_id = None
    while True:
        raw = resp.readline()
        if not raw:
            return  # the stream ended
        line = raw.decode("utf-8", "replace").rstrip("\r\n")
        if not line:
            if data:
                text = "\n".join(data)
                try:
                    parsed = json.loads(text)
                except ValueError:
                    parsed = text
                yield "event", Event(event or "message", parsed, last_id)
            event, data = "", []
            continue
        if line.startswith(":"):
            continue  # a comment: the server's keep-alive
        name, _, value = line.partition(":")
        if value.startswith(" "):
            value = value[1:]
        if name == "event":
            event = value
        elif name == "data":
            data.append(value)
        elif name == "id":
            if "\0" not in value:
                last_id = value
        elif name == "retry" and value.isdigit():
            yield "retry", int(value) / 1000.0


class _Progress:
    """wait()'s progress: on a terminal or in a notebook a tqdm bar when tqdm is installed,
    else one plain line (redrawn in place on a terminal; on a file or pipe a line when the state
    changes, else at most one every 10 s)."""

    def __init__(self, sweep_id, file):
        self.sweep_id, self.file = sweep_id, file
        self.bar = None
        self.tqdm = None
        try:
            self.tty = bool(file.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        # A bar where someone watches it (a terminal, a notebook); lines in a log or a pipe.
        if self.tty or "ipykernel" in sys.modules:
            try:
                from tqdm.auto import tqdm
                self.tqdm = tqdm
            except ImportError:
                pass
        self.last_text, self.last_state, self.last_at, self.width = None, None, 0.0, 0

    @staticmethod
    def _describe(s):
        c = s.get("counts") or {}
        finished = sum(c.get(k, 0) for k in TERMINAL_STATES)
        parts = ["%d/%d jobs finished" % (finished, s.get("total") or 0)]
        for k in ("running", "queued", "failed", "cancelled"):
            if c.get(k):
                parts.append("%d %s" % (c[k], k))
        if s.get("reused"):
            parts.append("%d reused" % s["reused"])
        eta = s.get("eta_s")
        if eta is not None and s.get("state") not in TERMINAL_STATES:
            parts.append("eta %s" % _duration(eta))
        r = s.get("refinement")
        if isinstance(r, dict):
            parts.append("refinement round %s %s" % (
                r.get("round"), "refining" if r.get("state") == "refining" else "stopped: %s" % r.get("outcome")))
        return ", ".join(parts)

    def update(self, s):
        state = s.get("state")
        total = s.get("total") or 0
        if self.tqdm is not None:
            if self.bar is None:
                self.bar = self.tqdm(total=total, unit="job", desc="sweep %d" % self.sweep_id,
                                     file=self.file, leave=True)
            elif getattr(self.bar, "total", total) != total:
                self.bar.total = total  # an adaptive sweep's rounds add jobs
            n = (s.get("progress") or 0) * total  # running jobs' fractions included
            self.bar.n = int(round(n)) if abs(n - round(n)) < 1e-6 else round(n, 2)
            self.bar.set_postfix_str("%s, %s" % (state, self._describe(s)), refresh=False)
            self.bar.refresh()
            return
        text = "sweep %d %s: %s %.0f %%, %s" % (self.sweep_id, s.get("name", ""), state,
                                                 100 * (s.get("progress") or 0), self._describe(s))
        now = time.monotonic()
        if self.tty:
            if text != self.last_text:
                pad = max(0, self.width - len(text))
                self.file.write("\r" + text + " " * pad)
                self.file.flush()
                self.width = len(text)
        elif text != self.last_text and (state != self.last_state or now - self.last_at >= 10
                                         or state in TERMINAL_STATES):
            self.file.write(text + "\n")
            self.file.flush()
            self.last_at = now
        self.last_text, self.last_state = text, state

    def note(self, message):
        if self.bar is not None:
            self.bar.write(message, file=self.file)
            return
        if self.tty and self.width:
            self.file.write("\n")
            self.width = 0
            self.last_text = None
        self.file.write(message + "\n")
        self.file.flush()

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        elif self.tty and self.width:
            self.file.write("\n")
            self.file.flush()
            self.width = 0


def _duration(s):
    s = float(s)
    if s < 90:
        return "%.0f s" % s
    if s < 5400:
        return "%.0f min" % (s / 60)
    if s < 172800:
        return "%.1f h" % (s / 3600)
    return "%.1f d" % (s / 86400)
