#!/usr/bin/env python3
"""dilatancy-claims (server/analysis/claims_cli.cpp) on a campaign's results file gives the verdicts,
reasons and critical strains the server's report gave for the same campaign (issue 31: the
analysis room runs the report's code off the server); bad input is refused naming it.

  test_claims_cli.py --bin BUILD/bin --source REPO
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(bin_dir, *args):
    return subprocess.run([os.path.join(bin_dir, "dilatancy-claims"), *args], capture_output=True, text=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    compared = 0
    for name in ("law-linear", "law-hertz"):
        results = os.path.join(a.source, "examples/campaign/%s.results.json" % name)
        report = json.load(open(os.path.join(a.source, "examples/campaign/%s.report.json" % name)))
        r = run(a.bin, results)
        if r.returncode != 0:
            fail("%s: exit %d: %s" % (name, r.returncode, r.stderr))
        analysis = json.loads(r.stdout)
        mine = {c["id"]: c for c in analysis["claims"]}
        for c in report["claims"]:  # the stored report is of a server with claims 1-9
            m = mine.get(c["id"])
            if m is None:
                fail("%s: no claim %d offline" % (name, c["id"]))
            if (m["verdict"], m["reason"]) != (c["verdict"], c["reason"]):
                fail("%s claim %d: offline %s (%s), the report %s (%s)" % (name, c["id"], m["verdict"], m["reason"],
                                                                           c["verdict"], c["reason"]))
            compared += 1
        strains = {(s["pressure"], s["mu"]): s for s in analysis["critical_strains"]}
        for s in report["critical_strains"]:
            m = strains.get((s["pressure"], s["mu"]))
            if m is None or (m["gamma_c"], m["gamma_s"]) != (s["gamma_c"], s["gamma_s"]):
                fail("%s: critical strains at P = %g, mu = %g differ: %s vs %s" % (name, s["pressure"], s["mu"], m, s))
        print("%s: %d claims and %d curves' strains as the report's" % (name, len(report["claims"]), len(strains)))
    summary = run(a.bin, os.path.join(a.source, "examples/campaign/law-linear.results.json"), "--summary")
    if summary.returncode != 0 or len(summary.stdout.strip().split("\n")) != 10:
        fail("--summary: exit %d, %r" % (summary.returncode, summary.stdout[:300]))
    with tempfile.TemporaryDirectory() as tmp:
        bad = os.path.join(tmp, "bad.json")
        with open(bad, "w") as f:
            f.write("[{\"pressure\": \"high\"}]")
        for args, code, names in ((["/nonexistent.json"], 2, "results"), ([bad], 1, "row 0"),
                                  ([bad, "--z", "0"], 2, "--z"), ([bad, "--min-seeds", "1"], 2, "--min-seeds")):
            r = run(a.bin, *args)
            if r.returncode != code or names not in r.stderr:
                fail("%s: exit %d (want %d), stderr %r does not name %s" % (args, r.returncode, code, r.stderr, names))
    print("PASS: %d verdicts and reasons compared" % compared)
    return 0


if __name__ == "__main__":
    sys.exit(main())
