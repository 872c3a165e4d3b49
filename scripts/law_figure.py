#!/usr/bin/env python3
"""Two contact laws side by side (issue 30): delta_phi against gamma0,eff at each pressure, one
panel per pressure, a colour per mu, the linear spring solid and Hertz-Mindlin dashed, with
between-seed errors; and, on stdout, a markdown table of each curve's delta_phi_max, gamma_c, gamma_S
and gamma_Y and of the claims' verdicts, from the two campaigns' reports (no dependency but Python).

  law_figure.py OUT.svg LINEAR_REPORT.json HERTZ_REPORT.json

The reports are GET /api/campaigns/{id}/report of two campaigns alike but for normal_law
(examples/campaign/law-linear.json and law-hertz.json); the numbers are the server's.
"""
import json
import math
import sys

COLOURS = {0.4: "#d95f02", 1.0: "#7570b3"}
LAWS = (("linear spring (eq. 8-9)", ""), ("Hertz-Mindlin", "6,4"))
W, H, PAD_L, PAD_R, PAD_T, PAD_B = 340, 260, 62, 12, 28, 44


def curves(report):
    out = {}  # (pressure, mu) -> [(gamma, delta_phi, se)]
    for p in report["points"]:
        if p["gamma"] > 0 and p["delta_phi"] is not None:
            out.setdefault((p["pressure"], p["mu"]), []).append((p["gamma"], p["delta_phi"], p["delta_phi_se"] or 0))
    for v in out.values():
        v.sort()
    return out


def fmt(v, digits=2):
    return "—" if v is None else f"{v:.{digits}e}"


def panel(x0, pressure, by_law, lo, hi, glo, ghi):
    def X(g):
        return x0 + PAD_L + (math.log10(g) - math.log10(glo)) / (math.log10(ghi) - math.log10(glo)) * (W - PAD_L - PAD_R)

    def Y(v):
        return PAD_T + (hi - v) / (hi - lo) * (H - PAD_T - PAD_B)

    s = [f'<text x="{x0 + W / 2}" y="16" text-anchor="middle" font-size="13">P = {pressure:g}</text>',
         f'<rect x="{x0 + PAD_L}" y="{PAD_T}" width="{W - PAD_L - PAD_R}" height="{H - PAD_T - PAD_B}" '
         'fill="none" stroke="#888"/>']
    if lo < 0 < hi:
        s.append(f'<line x1="{X(glo)}" x2="{X(ghi)}" y1="{Y(0)}" y2="{Y(0)}" stroke="#bbb"/>')
    for e in range(round(math.log10(glo)), round(math.log10(ghi)) + 1):
        g = 10.0 ** e
        s.append(f'<text x="{X(g)}" y="{H - PAD_B + 14}" text-anchor="middle" font-size="10">1e{e}</text>')
    for k in range(5):
        v = lo + (hi - lo) * k / 4
        s.append(f'<text x="{x0 + PAD_L - 4}" y="{Y(v) + 3}" text-anchor="end" font-size="10">{v:.1e}</text>')
    s.append(f'<text x="{x0 + W / 2}" y="{H - 8}" text-anchor="middle" font-size="11">gamma0,eff</text>')
    for (law, dash), data in zip(LAWS, by_law):
        for mu, pts in sorted(data.items()):
            c = COLOURS.get(mu, "#444")
            path = " ".join(f"{'M' if i == 0 else 'L'}{X(g):.1f},{Y(v):.1f}" for i, (g, v, _) in enumerate(pts))
            s.append(f'<path d="{path}" fill="none" stroke="{c}" stroke-width="1.6" stroke-dasharray="{dash}"/>')
            for g, v, se in pts:
                s.append(f'<line x1="{X(g):.1f}" x2="{X(g):.1f}" y1="{Y(v - se):.1f}" y2="{Y(v + se):.1f}" stroke="{c}"/>')
                s.append(f'<circle cx="{X(g):.1f}" cy="{Y(v):.1f}" r="2.2" fill="{c}"/>')
    return s


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    out, paths = sys.argv[1], sys.argv[2:]
    reports = [json.load(open(p)) for p in paths]
    per_law = [curves(r) for r in reports]
    pressures = sorted({k[0] for c in per_law for k in c}, reverse=True)
    gammas = [g for c in per_law for pts in c.values() for g, _, _ in pts]
    values = [v + s * e for c in per_law for pts in c.values() for _, v, se in pts for s, e in ((1, se), (-1, se))]
    lo, hi = min(values + [0]), max(values + [0])
    margin = 0.05 * (hi - lo or 1)
    lo, hi, glo, ghi = lo - margin, hi + margin, min(gammas), max(gammas)
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W * len(pressures)}" height="{H + 30}" '
           'font-family="sans-serif">', '<rect width="100%" height="100%" fill="white"/>']
    for i, p in enumerate(pressures):
        by_law = [{mu: pts for (pp, mu), pts in c.items() if pp == p} for c in per_law]
        svg += panel(i * W, p, by_law, lo, hi, glo, ghi)
    x = 10
    for law, dash in LAWS:
        svg.append(f'<line x1="{x}" x2="{x + 24}" y1="{H + 18}" y2="{H + 18}" stroke="#333" stroke-dasharray="{dash}"/>')
        svg.append(f'<text x="{x + 30}" y="{H + 22}" font-size="11">{law}</text>')
        x += 190
    for mu, c in COLOURS.items():
        svg.append(f'<circle cx="{x}" cy="{H + 18}" r="4" fill="{c}"/><text x="{x + 8}" y="{H + 22}" font-size="11">mu = {mu:g}</text>')
        x += 80
    svg.append(f'<text x="{x + 10}" y="{H + 22}" font-size="11">delta_phi, between-seed se</text>')
    svg.append("</svg>")
    with open(out, "w") as f:
        f.write("\n".join(svg) + "\n")

    print("| P̂ | μ | δφ_max linear | δφ_max Hertz | γ_c linear | γ_c Hertz | γ_S linear | γ_S Hertz | γ_Y linear | γ_Y Hertz |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    maxima = [{(m["pressure"], m["mu"]): m for m in r["delta_phi_max"]} for r in reports]
    strains = [{(m["pressure"], m["mu"]): m for m in r["critical_strains"]} for r in reports]
    for key in sorted(maxima[0], key=lambda k: (-k[0], k[1])):
        row = [f"{key[0]:g}", f"{key[1]:g}"]
        for m in maxima:
            d = m.get(key)
            row.append("—" if not d else f"{d['delta_phi']:+.2e} ± {d['delta_phi_se'] or 0:.1e} (γ {d['gamma']:g})")
        for name in ("gamma_c", "gamma_s", "gamma_y"):
            for s in strains:
                row.append(fmt(s.get(key, {}).get(name)))
        print("| " + " | ".join(row) + " |")
    print()
    print("| claim | linear | Hertz |")
    print("|---|---|---|")
    verdicts = [{c["id"]: c["verdict"] for c in r["claims"]} for r in reports]
    statements = {c["id"]: c["statement"] for c in reports[0]["claims"]}
    for cid in sorted(statements):
        print(f"| {cid}. {statements[cid][:90]} | {verdicts[0].get(cid, '—')} | {verdicts[1].get(cid, '—')} |")


if __name__ == "__main__":
    main()
