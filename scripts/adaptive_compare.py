#!/usr/bin/env python3
"""Compares a uniform-grid campaign with an adaptive one (issue 18; docs/adaptive.md "Adaptive sweeps").

Reads the two campaigns' reports (GET /api/campaigns/{id}/report, as scripts/campaign.sh writes
them to OUT/report.json) and prints, per curve (P̂, μ), what each located with the claims
checker's own definitions — the γ_c bracket (critical_strains) and δφ_max ± its between-seed
error at its γ (delta_phi_max) — and what each cost (the CPU seconds of the results its jobs
computed, report["cost"]).

    scripts/adaptive_compare.py UNIFORM/report.json ADAPTIVE/report.json [--markdown]
"""
import argparse
import json
import math
import sys


def curves(report):
    out = {}
    for s in report["critical_strains"]:
        out.setdefault((s["pressure"], s["mu"]), {})["gamma_c"] = s.get("gamma_c_bracket")
    for m in report["delta_phi_max"]:
        out.setdefault((m["pressure"], m["mu"]), {})["max"] = m
    return out


def gamma_points(report, key):
    return sorted({p["gamma"] for p in report["points"] if (p["pressure"], p["mu"]) == key and p["gamma"] > 0})


def bracket_text(b):
    if not b:
        return "none"
    lo, hi = b
    return "[%.3g, %.3g] (×%.3g)" % (lo, hi, hi / lo) if lo else "≤ %.3g" % hi


def max_text(m):
    if not m or m.get("delta_phi") is None:
        return "none"
    return "%+.2e ± %.1e at γ = %.3g" % (m["delta_phi"], m["delta_phi_se"] or float("nan"), m["gamma"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("uniform")
    ap.add_argument("adaptive")
    ap.add_argument("--markdown", action="store_true", help="a Markdown table")
    a = ap.parse_args()
    u, d = json.load(open(a.uniform)), json.load(open(a.adaptive))
    cu, cd = curves(u), curves(d)
    rows = []
    for key in sorted(set(cu) | set(cd)):
        p, mu = key
        rows.append(["%g" % p, "%g" % mu,
                     "%d / %d" % (len(gamma_points(u, key)), len(gamma_points(d, key))),
                     bracket_text(cu.get(key, {}).get("gamma_c")), bracket_text(cd.get(key, {}).get("gamma_c")),
                     max_text(cu.get(key, {}).get("max")), max_text(cd.get(key, {}).get("max"))])
    head = ["P̂", "μ", "γ points uniform / adaptive", "γ_c uniform", "γ_c adaptive", "δφ_max uniform", "δφ_max adaptive"]
    if a.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        for r in [head] + rows:
            print("  ".join(r))
    cost_u, cost_d = u["cost"], d["cost"]
    print()
    print("uniform:  %d results, %.0f CPU s" % (cost_u["results"], cost_u["cpu_s"]))
    print("adaptive: %d results, %.0f CPU s" % (cost_d["results"], cost_d["cpu_s"]))
    if cost_d["cpu_s"] > 0:
        print("ratio:    %.2f× fewer CPU seconds, %.2f× fewer results" % (
            cost_u["cpu_s"] / cost_d["cpu_s"], cost_u["results"] / max(1, cost_d["results"])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
