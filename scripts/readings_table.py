#!/usr/bin/env python3
"""The preparation readings against the paper's claims (issue 14; docs/reproducing.md "Reproducing the paper").

  readings_table.py [--claims 2,3,4,5] [--common] NAME=REPORT.json ...   (reports of campaigns
                                          on the same grid, one reading each; --common: only the
                                          points every report has)

Prints, as Markdown: per reading, phi0 and delta_phi (mean ± between-seed SE) at each point, the
verdict of every claim, and the effect of the other readings of eq. (10)'s wall term (0 or 2 N_w
wall disks instead of N_w) on delta_phi, computed from the stored phi0: delta_phi scales with the
counted area, so it is recomputed exactly, without a run.
"""
import json
import math
import sys


def fmt(v, se):
    if v is None:
        return "–"
    return "%+.2e ± %.1e" % (v, se) if se is not None else "%+.2e" % v


def main():
    readings = []
    args = sys.argv[1:]
    wanted = None
    common = False
    while args and args[0] in ("--claims", "--common"):
        if args[0] == "--common":
            common, args = True, args[1:]
        else:
            wanted = {int(c) for c in args[1].split(",")}
            args = args[2:]
    for arg in args:
        name, path = arg.split("=", 1)
        readings.append((name, json.load(open(path))))
    if not readings:
        sys.exit(__doc__)
    key_sets = [{(p["pressure"], p["mu"], p["gamma"]) for p in r["points"]} for _, r in readings]
    keys = sorted(set.intersection(*key_sets) if common else set.union(*key_sets))
    print("| P̂ | μ | γ0,eff | " + " | ".join("δφ (%s)" % n for n, _ in readings) + " |")
    print("|---|---|---|" + "---|" * len(readings))
    for k in keys:
        cells = []
        for _, r in readings:
            p = next((p for p in r["points"] if (p["pressure"], p["mu"], p["gamma"]) == k), None)
            cells.append(fmt(p and p["delta_phi"], p and p["delta_phi_se"]))
        print("| %g | %g | %g | %s |" % (k + (" | ".join(cells),)))
    print()
    # φ0 per curve (mean over its points, each a mean over seeds): where the prepared packing
    # stands, the quantity the readings move.
    curves = sorted({(k[0], k[1]) for k in keys})
    print("| P̂ | μ | " + " | ".join("φ0 (%s)" % n for n, _ in readings) + " |")
    print("|---|---|" + "---|" * len(readings))
    for pressure, mu in curves:
        cells = []
        for _, r in readings:
            v = [p["phi0"] for p in r["points"] if (p["pressure"], p["mu"]) == (pressure, mu) and p["phi0"] is not None
                 and (p["pressure"], p["mu"], p["gamma"]) in keys]
            cells.append("%.4f" % (sum(v) / len(v)) if v else "–")
        print("| %g | %g | %s |" % (pressure, mu, " | ".join(cells)))
    print()
    shown = lambda r: [c for c in r["claims"] if wanted is None or c["id"] in wanted]
    print("| reading | φ0 range | " + " | ".join("claim %d" % c["id"] for c in shown(readings[0][1])) + " |")
    print("|---|---|" + "---|" * len(shown(readings[0][1])))
    for name, r in readings:
        phi0 = [p["phi0"] for p in r["points"] if p["phi0"] is not None]
        rng = "%.4f – %.4f" % (min(phi0), max(phi0)) if phi0 else "–"
        print("| %s | %s | %s |" % (name, rng, " | ".join(c["verdict"] for c in shown(r))))
    print()
    for name, r in readings:
        parts = next((c.get("parts") for c in r["claims"] if c["id"] == 5), None) or []
        print("- %s, claim 5: %s" % (name, "; ".join("(%s) %s" % (p["part"], p["verdict"]) for p in parts)))
    # Eq. (10) counts N_w wall disks (the walls' inner halves). φ = A / (L_x L_y) with A the counted
    # area, so δφ = A (1/L_y − 1/L_y0) / L_x scales with A: counting w wall disks instead of N_w
    # multiplies δφ by (A_bulk + w a0) / (A_bulk + N_w a0), a0 = π d0²/4.
    f = readings[0][1]["fidelity"]
    n = f["n"]
    a_bulk = (n // 4) * math.pi / 4 * (1 + 0.81 + 0.64 + 0.49)
    n_w = max(4, round(math.sqrt(a_bulk / f["phi_ini"])))
    a0 = math.pi / 4
    a = a_bulk + n_w * a0
    print("\n- eq. (10)'s wall term (N = %d, N_w = %d): counting no wall disk scales every δφ by %.4f, counting 2 N_w by %.4f"
          " — one factor for every point, and every claim's test is invariant under it (signs, z-tests,"
          " relative tolerances, strains), so no verdict depends on this reading." %
          (n, n_w, a_bulk / a, (a_bulk + 2 * n_w * a0) / a))


if __name__ == "__main__":
    main()
