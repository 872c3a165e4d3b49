#!/usr/bin/env python3
"""dilatancy-refine (server/analysis/refine_cli.cpp) on a campaign's results file brackets each
curve's gamma_c exactly as the server's report did for the same campaign (the planner and the
claims checker bracket alike), plans its midpoints, stops at a budget that cannot pay for one job,
and refuses bad input naming it (issue 31: the analysis room off the server).

  test_refine_cli.py --bin BUILD/bin --source REPO
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(bin_dir, *args):
    return subprocess.run([os.path.join(bin_dir, "dilatancy-refine"), *args], capture_output=True, text=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    for name in ("law-linear", "law-hertz"):
        results = os.path.join(a.source, "examples/campaign/%s.results.json" % name)
        report = json.load(open(os.path.join(a.source, "examples/campaign/%s.report.json" % name)))
        r = run(a.bin, results, "--gamma-resolution", "1.26")
        if r.returncode != 0:
            fail("%s: exit %d: %s" % (name, r.returncode, r.stderr))
        out = json.loads(r.stdout)
        curves = {(c["pressure"], c["mu"]): c for c in out["curves"]}
        for s in report["critical_strains"]:
            c = curves.get((s["pressure"], s["mu"]))
            if c is None:
                fail("%s: no curve at P = %g, mu = %g" % (name, s["pressure"], s["mu"]))
            if c["gamma_c_bracket"] != s["gamma_c_bracket"]:
                fail("%s: gamma_c bracket at P = %g, mu = %g: %s, the report %s" % (
                    name, s["pressure"], s["mu"], c["gamma_c_bracket"], s["gamma_c_bracket"]))
        plan = out["plan"]
        if plan["outcome"] != "batch" or not plan["decisions"]:
            fail("%s: brackets a factor 2 wide and a resolution of 1.26 plan nothing: %s" % (name, plan))
        for d in plan["decisions"]:
            if d["kind"] != "gamma":
                continue
            c = curves[(d["pressure"], d["mu"])]
            brackets = [b for b in (c["gamma_c_bracket"], c["peak_bracket"]) if b]
            # Every inserted gamma is the rounded geometric midpoint of two grid neighbours.
            grid = sorted({b for br in brackets for b in br} | ({c["peak_gamma"]} if c["peak_gamma"] else set()))
            mids = [math.sqrt(x * y) for x, y in zip(grid, grid[1:])]
            if not any(abs(d["gamma"] / m - 1) < 1e-3 for m in mids):
                fail("%s: gamma %g inserted at P = %g, mu = %g is no midpoint of %s" % (
                    name, d["gamma"], d["pressure"], d["mu"], grid))
        print("%s: %d curves' gamma_c brackets as the report's; %d decisions, %d jobs" % (
            name, len(curves), len(plan["decisions"]), plan["jobs"]))
        cost = out["cost_per_job_s"]
        poor = run(a.bin, results, "--gamma-resolution", "1.26", "--budget-cpu-s", str(cost / 2))
        if poor.returncode != 0 or json.loads(poor.stdout)["plan"]["outcome"] != "budget":
            fail("%s: a budget of half a job (%g s) should stop at budget: %s" % (name, cost / 2, poor.stdout[:300]))
    summary = run(a.bin, os.path.join(a.source, "examples/campaign/law-linear.results.json"), "--gamma-resolution",
                  "1.26", "--summary")
    if summary.returncode != 0 or not summary.stdout.startswith("P ") or "\nnext: batch" not in summary.stdout:
        fail("--summary: exit %d, %r" % (summary.returncode, summary.stdout[:300]))
    with tempfile.TemporaryDirectory() as tmp:
        bad = os.path.join(tmp, "bad.json")
        with open(bad, "w") as f:
            f.write("[{\"pressure\": 1e-3, \"gamma\": 0.1, \"mu\": \"rough\"}]")
        notjson = os.path.join(tmp, "not.json")
        with open(notjson, "w") as f:
            f.write("{")
        for args, code, names in ((["/nonexistent.json"], 2, "results"), ([notjson], 2, "not JSON"),
                                  ([bad], 1, "row 0: mu"), ([bad, "--gamma-resolution", "1"], 2, "--gamma-resolution"),
                                  ([bad, "--max-seeds", "1"], 2, "--max-seeds"), ([bad, "--z", "-1"], 2, "--z")):
            r = run(a.bin, *args)
            if r.returncode != code or names not in r.stderr:
                fail("%s: exit %d (want %d), stderr %r does not name %s" % (args, r.returncode, code, r.stderr, names))
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
