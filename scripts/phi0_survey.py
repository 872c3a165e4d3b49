#!/usr/bin/env python3
"""phi0 against phi_ini and N (issue 29): the prepared density the shear starts from.

  phi0_survey.py run OUT.json [--procs K]   runs the grid below with build/bin/dilatancy-run --batch
                                            (K processes; the standard preset's preparation, a
                                            single short unsheared cycle after it), writes the rows
  phi0_survey.py table OUT.json             prints phi0 (mean ± between-seed se) per reading, N, P, mu

The grid: N in {500, 1000, 2000, 4000}; phi_ini = 0.82, 0.835, 0.85 as eq. (10) counts it
(phi_ini_region 0) and 0.82 over the strip the bulk reaches (phi_ini_region 2, the same bulk density
at every N); P in {2e-4, 2e-3}; mu in {0.4, 1}; seeds 1, 2. phi0 is the area fraction (eq. (10))
at the end of the relaxation under P; the shear that follows is one cycle at gamma = 0 and does
not enter it.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

READINGS = [(0.82, 0), (0.835, 0), (0.85, 0), (0.82, 2)]
NS = [500, 1000, 2000, 4000]
PRESSURES = [2e-4, 2e-3]
MUS = [0.4, 1.0]
SEEDS = [1, 2]
# The standard preset's preparation (engine/src/presets.cpp, "standard"): dt 0.05, growth 20000
# steps, relaxation to the criterion; then one unsheared cycle, which leaves phi0 alone.
BASE = {"dt": 0.05, "growth_steps": 20000, "relax_max_steps": 2000000, "gamma": 0.0, "frequency": 2e-3,
        "transient_cycles": 0, "measured_cycles": 1, "samples_per_cycle": 10}


def version():
    out = subprocess.run(["build/bin/dilatancy-run", "--version"], capture_output=True, text=True, check=True).stdout
    return out.split()[1]


def run(out, procs):
    jobs = []
    for n in NS:
        for phi_ini, region in READINGS:
            for p in PRESSURES:
                for mu in MUS:
                    for seed in SEEDS:
                        params = dict(BASE, n=n, phi_ini=phi_ini, phi_ini_region=region, pressure=p, mu=mu, seed=seed)
                        jobs.append(params)
    # Largest first, dealt round-robin, so the processes end together.
    jobs.sort(key=lambda j: -j["n"])
    ver = version()
    tmp = tempfile.mkdtemp(prefix="phi0-survey-")
    running = []
    for k in range(procs):
        mine = [{"job_id": i + 1, "attempt": 1, "identity": "survey", "params": j} for i, j in enumerate(jobs) if i % procs == k]
        batch = {"format": "dilatancy-batch", "version": 1, "export_id": k + 1, "engine_version": ver, "jobs": mine}
        path = os.path.join(tmp, "batch-%d.json" % k)
        json.dump(batch, open(path, "w"))
        running.append((subprocess.Popen(["build/bin/dilatancy-run", "--quiet", "--batch", path, "--out", path + ".out"]), path))
    rows = []
    for proc, path in running:
        if proc.wait() != 0:
            sys.exit("dilatancy-run --batch %s failed" % path)
        res = json.load(open(path + ".out"))
        for f in res["failures"]:
            print("failed: job %s: %s" % (f["job_id"], f["error"]), file=sys.stderr)
        for r in res["results"]:
            p, result = r["result"]["params"], r["result"]
            rows.append({"n": p["n"], "phi_ini": p["phi_ini"], "phi_ini_region": p.get("phi_ini_region", 0),
                         "pressure": p["pressure"], "mu": p["mu"], "seed": p["seed"], "phi0": result["phi0"],
                         "relaxation_steps": result["relaxation"]["steps"], "wall_time_s": r["provenance"]["wall_time_s"]})
    rows.sort(key=lambda r: (r["phi_ini_region"], r["phi_ini"], r["n"], r["pressure"], r["mu"], r["seed"]))
    with open(out, "w") as f:
        json.dump({"engine_version": ver, "base": BASE, "rows": rows}, f, indent=1)
        f.write("\n")
    print("%d rows in %s" % (len(rows), out))


def table(path):
    rows = json.load(open(path))["rows"]
    groups = {}
    for r in rows:
        groups.setdefault((r["phi_ini_region"], r["phi_ini"], r["pressure"], r["mu"], r["n"]), []).append(r["phi0"])
    ns = sorted({r["n"] for r in rows})
    print("| φ_ini (what it counts) | P̂ | μ | " + " | ".join("N = %d" % n for n in ns) + " |")
    print("|---|---|---|" + "---|" * len(ns))
    for region, phi_ini in sorted({(k[0], k[1]) for k in groups}):
        for p in sorted({k[2] for k in groups}):
            for mu in sorted({k[3] for k in groups}):
                cells = []
                for n in ns:
                    v = groups.get((region, phi_ini, p, mu, n), [])
                    if not v:
                        cells.append("–")
                        continue
                    m = sum(v) / len(v)
                    se = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) > 1 else float("nan")
                    cells.append("%.4f ± %.4f" % (m, se))
                what = "eq. (10)" if region == 0 else ("bulk" if region == 1 else "bulk, reachable strip")
                print("| %g (%s) | %g | %g | %s |" % (phi_ini, what, p, mu, " | ".join(cells)))


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "run":
        procs = int(sys.argv[4]) if len(sys.argv) >= 5 and sys.argv[3] == "--procs" else 1
        run(sys.argv[2], procs)
    elif len(sys.argv) == 3 and sys.argv[1] == "table":
        table(sys.argv[2])
    else:
        sys.exit(__doc__)
