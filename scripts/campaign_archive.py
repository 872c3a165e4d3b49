#!/usr/bin/env python3
"""A campaign's stored results as a committed archive, and back (issue 14; docs/reproducing.md "Reproducing
the paper"). Talks to dilatancy-server over HTTP only (the server is the one process that opens
SQLite); standard library only.

  campaign_archive.py dump URL CAMPAIGN_ID OUT.json.gz [--snapshot-job ID]
      every done job of the campaign: its identity, the engine result (without the per-sample
      "series", which the figures and claims do not use), its provenance; the snapshot of the
      report's Fig. 1 job (or --snapshot-job) only.
  campaign_archive.py table URL CAMPAIGN_ID OUT.json
      the result rows (pressure, gamma, mu, seed, delta_phi, delta_phi_err, phi0, storage_modulus,
      loss_modulus, job_id, cpu_time_s, and the preparation readings) as a JSON list.
  campaign_archive.py import URL ARCHIVE.json.gz [--sweep ID] [--token T]
      brings archived results back into a server: exports the queued jobs (of one sweep, or all)
      offline, answers every job whose identity the archive holds with its archived result and
      hands the others back to the queue (a retryable failure), through POST /api/offline/import.
"""
import argparse
import gzip
import json
import sys
import urllib.error
import urllib.request

FORMAT = "dilatancy-archive"


def request(url, method="GET", body=None, token=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            return json.loads(r.read().decode())
    except urllib.error.HTTPError as e:
        sys.exit("campaign_archive: %s %s: HTTP %d %s" % (method, url, e.code, e.read().decode()[:500]))


def done_jobs(url, campaign):
    jobs, offset = [], 0
    while True:
        page = request("%s/api/sweeps/%d/jobs?state=done&limit=1000&offset=%d" % (url, campaign, offset))
        jobs += page["jobs"]
        offset += len(page["jobs"])
        if not page["jobs"] or offset >= page["total"]:
            return jobs


def dump(args):
    report = request("%s/api/campaigns/%d/report" % (args.url, args.campaign))
    snapshot_job = args.snapshot_job if args.snapshot_job is not None else report.get("snapshot_job_id")
    entries = []
    for j in done_jobs(args.url, args.campaign):
        full = request("%s/api/jobs/%d" % (args.url, j["id"]))
        result = dict(full["result"])
        result.pop("series", None)
        prov = full["provenance"]
        entry = {
            "identity": full["identity"],
            "result": result,
            "provenance": {
                "host": prov["host"], "started_at": prov["started_at"], "finished_at": prov["finished_at"],
                "wall_time_s": prov["wall_time_s"], "cpu_time_s": prov.get("cpu_time_s"),
                "engine": {"version": prov["engine_version"], "git_commit": prov["git_commit"],
                           "build_type": prov["build_type"]}},
            "snapshot": None,
        }
        if j["id"] == snapshot_job:
            entry["snapshot"] = request("%s/api/jobs/%d/snapshot" % (args.url, j["id"]))
        entries.append(entry)
    entries.sort(key=lambda e: e["identity"])
    archive = {"format": FORMAT, "version": 1, "campaign": report["campaign"]["definition"],
               "engine": report["engine"], "results": entries}
    with gzip.open(args.out, "wt") as f:
        json.dump(archive, f, separators=(",", ":"))
    print("campaign_archive: %d results of campaign %d in %s" % (len(entries), args.campaign, args.out))


def table(args):
    rows = []
    for j in done_jobs(args.url, args.campaign):
        full = request("%s/api/jobs/%d" % (args.url, j["id"]))
        r, p = full["result"], full["params"]
        rows.append({
            "pressure": p["pressure"], "gamma": p["gamma"], "mu": p["mu"], "seed": p["seed"],
            "delta_phi": r.get("delta_phi"), "delta_phi_err": r.get("delta_phi_err"), "phi0": r.get("phi0"),
            "storage_modulus": r.get("storage_modulus"), "loss_modulus": r.get("loss_modulus"),
            # The stroboscopic displacement (issue 31; absent from an older engine's result: null).
            "stroboscopic_msd": r.get("stroboscopic_msd"), "irreversible_fraction": r.get("irreversible_fraction"),
            "relaxation_steps": r.get("relaxation", {}).get("steps"),
            "n": p["n"], "frequency": p["frequency"], "transient_cycles": p["transient_cycles"],
            "measured_cycles": p["measured_cycles"], "growth_friction": p.get("growth_friction"),
            "relax_friction": p.get("relax_friction"), "relax_min_steps": p.get("relax_min_steps"),
            # The readings of issue 29 (absent from an older engine's params: their defaults).
            "phi_ini": p.get("phi_ini"), "phi_ini_region": p.get("phi_ini_region", 0),
            "damping_velocity": p.get("damping_velocity", 0), "slip_rule": p.get("slip_rule", 0),
            "pressure_ramp_steps": p.get("pressure_ramp_steps", 0), "wall_damping": p.get("wall_damping", 1.0),
            # The contact law of issue 30 (absent from an older engine's params: the linear spring).
            "dt": p.get("dt"), "normal_law": p.get("normal_law", 0),
            "job_id": full["id"], "cpu_time_s": full["provenance"].get("cpu_time_s"),
        })
    rows.sort(key=lambda r: (r["pressure"], r["mu"], r["gamma"], r["seed"]))
    with open(args.out, "w") as f:
        json.dump(rows, f, indent=1)
        f.write("\n")
    print("campaign_archive: %d result rows of campaign %d in %s" % (len(rows), args.campaign, args.out))


def import_archive(args):
    with gzip.open(args.archive, "rt") as f:
        archive = json.load(f)
    if archive.get("format") != FORMAT:
        sys.exit("campaign_archive: %s is no %s file" % (args.archive, FORMAT))
    by_identity = {e["identity"]: e for e in archive["results"]}
    # One batch (a sweep holds at most 100000 jobs): each export is a claim, an attempt.
    body = {"limit": 100000, "lease_s": 600}
    if args.sweep is not None:
        body["sweep"] = args.sweep
    batch = request(args.url + "/api/offline/export", "POST", body, args.token)
    results, failures = [], []
    for job in batch["jobs"]:
        e = by_identity.get(job["identity"])
        if e is None:
            failures.append({"job_id": job["job_id"], "attempt": job["attempt"], "retryable": True,
                             "error": {"error": "not in the archive " + args.archive, "kind": "archive"}})
        else:
            results.append({"job_id": job["job_id"], "attempt": job["attempt"], "result": e["result"],
                            "provenance": e["provenance"], "snapshot": e["snapshot"]})
    stored = released = 0
    if batch["jobs"]:
        answer = request(args.url + "/api/offline/import", "POST",
                         {"format": "dilatancy-results", "version": 1, "export_id": batch["export_id"],
                          "results": results, "failures": failures}, args.token)
        stored = answer["stored"] + answer["duplicates"]
        released = len(failures)
    print("campaign_archive: %d results brought back from %s, %d jobs left to run" % (stored, args.archive, released))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump")
    d.add_argument("url"), d.add_argument("campaign", type=int), d.add_argument("out")
    d.add_argument("--snapshot-job", type=int)
    t = sub.add_parser("table")
    t.add_argument("url"), t.add_argument("campaign", type=int), t.add_argument("out")
    i = sub.add_parser("import")
    i.add_argument("url"), i.add_argument("archive")
    i.add_argument("--sweep", type=int), i.add_argument("--token")
    args = ap.parse_args()
    {"dump": dump, "table": table, "import": import_archive}[args.command](args)


if __name__ == "__main__":
    main()
