#!/usr/bin/env python3
"""The phi_ini dependence the paper defers (issue 29): delta_phi_max and phi0 against phi_ini,
at each pressure for each mu, with between-seed errors, as one SVG (no dependency but Python).

  phi_ini_figure.py OUT.svg REPORT.json              (a campaign report: its phi_ini_dependence,
                                                     the server's, over the campaigns alike but for phi_ini)
  phi_ini_figure.py OUT.svg PHI_INI=REPORT.json ...   (campaign reports on one grid, one phi_ini each)

With one report the numbers are the server's (server/phi_ini_dependence.hpp): phi0 the mean over
seeds of each seed's phi0, its error the between-seed se. With several:

delta_phi_max is the claims checker's (the largest mean delta_phi over a curve's gamma0,eff, with
its between-seed se); phi0 the mean of the curve's points' phi0 (each a mean over seeds), its
error the between-seed se of the curve's points' phi0 means.
"""
import json
import math
import sys

COLOURS = {0.01: "#1b9e77", 0.4: "#d95f02", 1.0: "#7570b3"}
DASH = {2e-3: "", 2e-4: "6,4"}


def series(reports):
    out = {}  # (pressure, mu) -> [(phi_ini, dmax, dmax_se, phi0, phi0_se)]
    for phi_ini, r in reports:
        for m in r["delta_phi_max"]:
            key = (m["pressure"], m["mu"])
            pts = [p for p in r["points"] if (p["pressure"], p["mu"]) == key and p["phi0"] is not None]
            phi0 = [p["phi0"] for p in pts]
            mean = sum(phi0) / len(phi0) if phi0 else float("nan")
            se = math.sqrt(sum((v - mean) ** 2 for v in phi0) / (len(phi0) - 1) / len(phi0)) if len(phi0) > 1 else 0
            out.setdefault(key, []).append((phi_ini, m["delta_phi"], m["delta_phi_se"] or 0, mean, se))
    for v in out.values():
        v.sort()
    return out


def dependence(report):
    out = {}
    for c in report["phi_ini_dependence"]["curves"]:
        pts = [(p["phi_ini"], p["delta_phi_max"], p["delta_phi_max_se"] or 0, p["phi0"], p["phi0_se"] or 0)
               for p in c["points"] if p["delta_phi_max"] is not None and p["phi0"] is not None]
        out[(c["pressure"], c["mu"])] = sorted(pts)
    return out


def panel(x0, y0, w, h, data, idx, err, title, xr, yr):
    sx = lambda x: x0 + (x - xr[0]) / (xr[1] - xr[0]) * w
    sy = lambda y: y0 + h - (y - yr[0]) / (yr[1] - yr[0]) * h
    parts = ['<rect x="%g" y="%g" width="%g" height="%g" fill="none" stroke="#444"/>' % (x0, y0, w, h),
             '<text x="%g" y="%g" font-size="14" text-anchor="middle">%s</text>' % (x0 + w / 2, y0 - 8, title)]
    for k in range(5):
        yv = yr[0] + k * (yr[1] - yr[0]) / 4
        parts.append('<text x="%g" y="%g" font-size="11" text-anchor="end">%.4g</text>' % (x0 - 4, sy(yv) + 4, yv))
        parts.append('<line x1="%g" x2="%g" y1="%g" y2="%g" stroke="#ddd"/>' % (x0, x0 + w, sy(yv), sy(yv)))
    for xv in sorted({p[0] for s in data.values() for p in s}):
        parts.append('<text x="%g" y="%g" font-size="11" text-anchor="middle">%g</text>' % (sx(xv), y0 + h + 16, xv))
    if yr[0] < 0 < yr[1]:
        parts.append('<line x1="%g" x2="%g" y1="%g" y2="%g" stroke="#888"/>' % (x0, x0 + w, sy(0), sy(0)))
    for (pressure, mu), pts in sorted(data.items()):
        c, dash = COLOURS.get(mu, "#000"), DASH.get(pressure, "2,2")
        path = " ".join("%s%g,%g" % ("M" if i == 0 else "L", sx(p[0]), sy(p[idx])) for i, p in enumerate(pts))
        parts.append('<path d="%s" fill="none" stroke="%s" stroke-width="2" stroke-dasharray="%s"/>' % (path, c, dash))
        for p in pts:
            parts.append('<line x1="%g" x2="%g" y1="%g" y2="%g" stroke="%s"/>' % (sx(p[0]), sx(p[0]), sy(p[idx] - p[err]), sy(p[idx] + p[err]), c))
            parts.append('<circle cx="%g" cy="%g" r="3.5" fill="%s"/>' % (sx(p[0]), sy(p[idx]), c))
    parts.append('<text x="%g" y="%g" font-size="12" text-anchor="middle">φ_ini</text>' % (x0 + w / 2, y0 + h + 32))
    return parts


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    if len(sys.argv) == 3 and "=" not in sys.argv[2]:
        data = dependence(json.load(open(sys.argv[2])))
    else:
        reports = [(float(a.split("=", 1)[0]), json.load(open(a.split("=", 1)[1]))) for a in sys.argv[2:]]
        data = series(reports)
    xs = [p[0] for s in data.values() for p in s]
    xr = (min(xs) - 0.003, max(xs) + 0.003)
    def span(i, e):
        lo = min(p[i] - p[e] for s in data.values() for p in s)
        hi = max(p[i] + p[e] for s in data.values() for p in s)
        pad = 0.08 * (hi - lo)
        return (lo - pad, hi + pad)
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="900" height="420" font-family="DejaVu Sans, sans-serif">',
           '<rect width="900" height="420" fill="white"/>']
    svg += panel(80, 40, 330, 300, data, 1, 2, "δφ_max (> 0: compaction)", xr, span(1, 2))
    svg += panel(520, 40, 330, 300, data, 3, 4, "φ0 (end of the relaxation under P̂)", xr, span(3, 4))
    y = 395
    x = 80
    for mu, c in COLOURS.items():
        svg.append('<circle cx="%g" cy="%g" r="4" fill="%s"/><text x="%g" y="%g" font-size="12">μ = %g</text>' % (x, y - 4, c, x + 8, y, mu))
        x += 90
    for pressure, dash in DASH.items():
        svg.append('<line x1="%g" x2="%g" y1="%g" y2="%g" stroke="#333" stroke-width="2" stroke-dasharray="%s"/>'
                   '<text x="%g" y="%g" font-size="12">P̂ = %g</text>' % (x, x + 30, y - 4, y - 4, dash, x + 36, y, pressure))
        x += 130
    svg.append('</svg>')
    open(sys.argv[1], "w").write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
