"""python3 -m dilatancy_client: the sweep service from a shell."""

import argparse
import json
import os
import sys

from . import __version__
from .client import (
    RESULT_COLUMNS,
    TERMINAL_STATES,
    Client,
    DilatancyError,
    ServerUnreachable,
    WaitTimeout,
    _duration,
)

PROG = "python3 -m dilatancy_client"

# Exit codes (also in --help).
OK, REFUSED, USAGE, UNREACHABLE, TIMED_OUT, NOT_DONE = 0, 1, 2, 3, 4, 5

EPILOG = """\
commands:
  submit FILE.json|-   POST the file's sweep (a body with "kind" is a campaign); prints the
                       answer as JSON. --wait then waits for it (exit codes as wait's)
  status ID            a sweep's state, counts, progress and ETA, and an adaptive sweep's
                       refinement (--json: the summary)
  wait ID              waits until the sweep is done, failed or cancelled, with progress on
                       stderr; rides out a server restart (retries until --timeout)
  results              result rows as a table (--json: a JSON array); filters below
  csv                  result rows as CSV (-o FILE, else stdout); filters below
  aggregate            rows grouped over seeds, as JSON
  events               the server's events, one JSON line each, until --timeout
  cancel ID, retry ID  cancel a sweep's queued and running jobs; requeue its failed jobs
  health               the server's health, as JSON

filters (results, csv, aggregate): --sweep ID --pressure P --mu MU --gamma G --gamma-min G
  --gamma-max G, and KEY=VALUE for any other query parameter the server filters on
  (e.g. n=1000 preset=paper); an unknown one is the server's error, naming it.

environment: DILATANCY_URL (default for --url, else http://127.0.0.1:8080),
  DILATANCY_TOKEN (default for --token).

exit status:
  0  success (wait, submit --wait: the sweep is done)
  1  the server refused the request (HTTP 4xx/5xx); the message names the field at fault
  2  bad command line or input file (not JSON, not an object, unreadable)
  3  no answer from the server (connection refused or reset, timed out)
  4  wait: the sweep was not finished within --timeout
  5  wait: the sweep ended failed or cancelled
"""


class UsageError(Exception):
    pass


def _parser():
    p = argparse.ArgumentParser(
        prog=PROG, description="The dilatancy sweep service's client (server/API.md).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--url", default=os.environ.get("DILATANCY_URL") or "http://127.0.0.1:8080",
                   help="the server (default: $DILATANCY_URL, else %(default)s)")
    p.add_argument("--token", default=None, help="bearer token (default: $DILATANCY_TOKEN)")
    p.add_argument("--token-file", default=None, metavar="FILE",
                   help="read the token from FILE's first line (not on the command line, so not in ps)")
    p.add_argument("--request-timeout", type=float, default=30.0, metavar="S",
                   help="seconds for one request (default %(default)s)")
    p.add_argument("--version", action="version", version="dilatancy_client " + __version__)
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    def wait_flags(q):
        q.add_argument("--timeout", type=float, default=None, metavar="S",
                       help="give up after S seconds (exit 4; default: no limit)")
        q.add_argument("--poll", type=float, default=1.0, metavar="S", help="seconds between polls (default 1)")
        q.add_argument("--quiet", action="store_true", help="no progress on stderr")

    def filters(q):
        q.add_argument("--sweep", type=int, metavar="ID")
        q.add_argument("--pressure", metavar="P")
        q.add_argument("--mu", metavar="MU")
        q.add_argument("--gamma", metavar="G")
        q.add_argument("--gamma-min", dest="gamma_min", metavar="G")
        q.add_argument("--gamma-max", dest="gamma_max", metavar="G")
        q.add_argument("filter", nargs="*", metavar="KEY=VALUE", help="any other filter")

    q = sub.add_parser("submit", help="submit a sweep or campaign from a JSON file (- for stdin)")
    q.add_argument("file", metavar="FILE.json|-")
    q.add_argument("--campaign", action="store_true", help="POST /api/campaigns (implied by a \"kind\" key)")
    q.add_argument("--dry-run", action="store_true", help="campaigns: count and estimate, write nothing")
    q.add_argument("--wait", action="store_true", help="then wait for it")
    wait_flags(q)

    q = sub.add_parser("status", help="a sweep's state and progress")
    q.add_argument("id", type=int)
    q.add_argument("--json", action="store_true", help="the summary as JSON")

    q = sub.add_parser("wait", help="wait for a sweep to finish")
    q.add_argument("id", type=int)
    wait_flags(q)

    q = sub.add_parser("results", help="result rows")
    filters(q)
    q.add_argument("--limit", type=int, metavar="K", help="at most K rows")
    q.add_argument("--json", action="store_true", help="a JSON array of the rows")

    q = sub.add_parser("csv", help="result rows as CSV")
    filters(q)
    q.add_argument("-o", "--output", metavar="FILE", help="write to FILE (default stdout)")

    q = sub.add_parser("aggregate", help="result rows grouped over seeds, as JSON")
    filters(q)

    q = sub.add_parser("events", help="the server's events as JSON lines")
    q.add_argument("--last-event-id", metavar="ID", help="start after this event (replay)")
    q.add_argument("--timeout", type=float, default=None, metavar="S", help="stop after S seconds")

    for name, what in (("cancel", "cancel a sweep's queued and running jobs"),
                       ("retry", "requeue a sweep's failed jobs")):
        q = sub.add_parser(name, help=what)
        q.add_argument("id", type=int)

    sub.add_parser("health", help="the server's health")
    return p


def _filters(a):
    f = {}
    for key in ("sweep", "pressure", "mu", "gamma", "gamma_min", "gamma_max"):
        v = getattr(a, key)
        if v is not None:
            f[key] = v
    for item in a.filter or ():
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise UsageError("filter %r: want KEY=VALUE (e.g. n=1000)" % item)
        f[key] = value
    return f


def _read_json(path):
    try:
        if path == "-":
            text = sys.stdin.read()
            path = "stdin"
        else:
            with open(path, encoding="utf-8") as f:
                text = f.read()
    except OSError as e:
        raise UsageError("%s: cannot read it (%s)" % (path, e.strerror or e))
    except UnicodeDecodeError as e:
        raise UsageError("%s: not UTF-8 text (%s)" % (path, e))
    try:
        body = json.loads(text)
    except ValueError as e:
        raise UsageError("%s: not JSON: %s" % (path, e))
    if not isinstance(body, dict):
        raise UsageError("%s: want a JSON object (the body of POST /api/sweeps), got %s"
                         % (path, type(body).__name__))
    return body


def _print_json(x):
    json.dump(x, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def _status_text(s):
    c = s.get("counts") or {}
    lines = ['sweep %s "%s": %s, %.0f %%' % (s.get("id"), s.get("name", ""), s.get("state"),
                                            100 * (s.get("progress") or 0))]
    jobs = "  jobs: %d" % (s.get("total") or 0)
    if s.get("reused"):
        jobs += " (%d reused)" % s["reused"]
    jobs += ": " + ", ".join("%d %s" % (c.get(k, 0), k) for k in ("done", "running", "queued", "failed", "cancelled"))
    lines.append(jobs)
    if s.get("eta_s") is not None and s.get("state") not in TERMINAL_STATES:
        basis = " (%s)" % s["eta_basis"] if s.get("eta_basis") else ""
        lines.append("  eta: %s%s" % (_duration(s["eta_s"]), basis))
    r = s.get("refinement")
    if isinstance(r, dict):  # a sweep with a goal
        spent = "%.4g CPU s spent" % (r.get("spent_cpu_s") or 0)
        if r.get("budget_cpu_s") is not None:
            spent += " of %.4g" % r["budget_cpu_s"]
        lines.append("  refinement: round %s, %s (%s), %s: %s" % (r.get("round"), r.get("state"), r.get("outcome"),
                                                                spent, r.get("reason", "")))
    return "\n".join(lines)


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.6g" % v
    if isinstance(v, (dict, list)):
        return json.dumps(v, separators=(",", ":"))
    return str(v)


def _table(rows, columns):
    if not rows:
        return ""
    keys = [k for k in columns if any(k in r for r in rows)]
    keys += sorted({k for r in rows for k in r} - set(keys))
    cells = [keys] + [[_cell(r.get(k)) for k in keys] for r in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(keys))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in cells) + "\n"


def _wait(client, sweep_id, a):
    s = client.wait(sweep_id, timeout=a.timeout, progress=not a.quiet, poll_s=a.poll)
    if s.get("state") != "done":
        print("%s: sweep %d ended %s" % (PROG, sweep_id, s.get("state")), file=sys.stderr)
        if not a.quiet:
            print(_status_text(s), file=sys.stderr)
        return NOT_DONE
    return OK


def _run(a):
    token = a.token
    if a.token_file:
        try:
            with open(a.token_file, encoding="utf-8") as f:
                token = f.readline().strip()
        except OSError as e:
            raise UsageError("--token-file %s: cannot read it (%s)" % (a.token_file, e.strerror or e))
        if not token:
            raise UsageError("--token-file %s: its first line is empty" % a.token_file)
    if token is None:
        token = os.environ.get("DILATANCY_TOKEN") or None
    try:
        client = Client(a.url, token=token, timeout=a.request_timeout)
    except ValueError as e:
        raise UsageError("--%s" % e)

    cmd = a.command
    if cmd == "submit":
        body = _read_json(a.file)
        campaign = a.campaign or "kind" in body
        if a.dry_run:
            if not campaign:
                raise UsageError("--dry-run: only for a campaign (--campaign, or a body with \"kind\")")
            body["dry_run"] = True
        answer = client.post("/api/campaigns" if campaign else "/api/sweeps", body)
        _print_json(answer)
        sys.stdout.flush()
        if a.wait and answer.get("id") is not None:
            return _wait(client, int(answer["id"]), a)
        return OK
    if cmd == "status":
        s = client.sweep(a.id)
        if a.json:
            _print_json(s)
        else:
            print(_status_text(s))
        return OK
    if cmd == "wait":
        return _wait(client, a.id, a)
    if cmd == "results":
        f = _filters(a)
        if a.limit is not None:
            if a.limit < 1:
                raise UsageError("--limit: must be at least 1, got %d" % a.limit)
            f["limit"] = a.limit
        rows = client.results(**f)
        if a.json:
            _print_json(list(rows))
        else:
            sys.stdout.write(_table(rows, rows.columns or RESULT_COLUMNS))
            print("%d of %s rows" % (len(rows), rows.total), file=sys.stderr)
        return OK
    if cmd == "csv":
        text = client.results_csv(**_filters(a))
        if a.output:
            try:
                with open(a.output, "w", encoding="utf-8", newline="") as out:
                    out.write(text)
            except OSError as e:
                raise UsageError("-o %s: cannot write it (%s)" % (a.output, e.strerror or e))
        else:
            sys.stdout.write(text)
        return OK
    if cmd == "aggregate":
        g = client.aggregate(**_filters(a))
        _print_json({"groups": list(g), "grouped_by": g.grouped_by, "total": g.total})
        return OK
    if cmd == "events":
        for e in client.events(last_event_id=a.last_event_id, timeout=a.timeout):
            print(json.dumps({"event": e.event, "id": e.id, "data": e.data}), flush=True)
        return OK
    if cmd == "cancel":
        _print_json(client.cancel(a.id))
        return OK
    if cmd == "retry":
        _print_json(client.retry(a.id))
        return OK
    if cmd == "health":
        _print_json(client.health())
        return OK
    raise UsageError("unknown command %r" % cmd)


def main(argv=None):
    a = _parser().parse_args(argv)
    try:
        return _run(a)
    except UsageError as e:
        print("%s: %s" % (PROG, e), file=sys.stderr)
        return USAGE
    except ServerUnreachable as e:
        print("%s: %s" % (PROG, e), file=sys.stderr)
        return UNREACHABLE
    except WaitTimeout as e:
        print("%s: %s" % (PROG, e), file=sys.stderr)
        return TIMED_OUT
    except DilatancyError as e:
        where = "" if e.field is None else ", field %s" % e.field
        print("%s: the server refused it (HTTP %s%s): %s" % (PROG, e.status, where, e.message), file=sys.stderr)
        return REFUSED
    except KeyboardInterrupt:
        print("%s: interrupted" % PROG, file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `... results | head`: the reader left; nothing more to say.
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return OK


if __name__ == "__main__":
    sys.exit(main())
