#!/usr/bin/env python3
"""Hertz–Mindlin two-disk collisions against Debian's LAMMPS running the same law (issue 30).

Each case is a scene for dilatancy-run (contact "normal_law": "hertz_material") and the same two
disks in LAMMPS's `pair_style granular` with `hertz/material E eta_n0 nu tangential mindlin NULL
x_gamma mu damping viscoelastic`, 2D (`fix enforce2d`), `fix nve/sphere disc` (I = m r^2 / 2, as
the engine's disks), masses set to d^2 (m0 = 1 at d0 = 1). After the collision both disks'
positions, velocities and spins are compared, at two time steps: the integrators differ (LAMMPS's
velocity Verlet, the engine's symplectic Euler with the dashpots' extrapolated velocity,
stepper.hpp), so the gap must be small and shrink with dt.

Cases: head-on (normal law and damping alone); oblique with spin (Mindlin's spring, sticking
then sliding, torques); grazing (a short contact that slides throughout).

Known difference, stated, not hidden: LAMMPS's granular style applies the tangential force's
torque at r - delta/2 from the centre, the engine at r (the paper's eq. (6)). With torques the
gap left does not shrink with dt but with the overlap (delta/r about 2 % here), as that
difference's would.

Tolerance: at dt = 5e-4 every velocity and spin within 2e-3 of the closing speed (spins times the
radius) and every position within 2e-3 d0; head-on, the largest velocity gap at dt = 5e-4 below
0.75 of the one at dt = 1e-3 (the integrators converge to one solution); with torques, the gap
at half the speeds (overlaps x 2^-0.8) below 0.8 of the one at full speed (what is left is the
lever arm's, and it vanishes with the overlap). Measured (Debian 12's LAMMPS 29 Sep 2021):
head-on 1.8e-5 and 8.0e-6 of the closing speed at dt = 1e-3 and 5e-4; oblique 5.1e-4, then
3.4e-4 at half the speeds; grazing 1.3e-3, then 7.9e-4.

  test_hertz_lammps.py --bin BUILD/bin     exit 0 pass, 1 fail, 77 skip (no lmp)
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

E, NU, ETA, X_GAMMA, MU = 50.0, 0.3, 20.0, 1.0, 0.5
BOX = 10.0

# (label, disks as (x, y, vx, vy, spin, d), time to run)
CASES = [
    ("head-on", [(4.0, 5.0, 0.01, 0.0, 0.0, 1.0), (5.005, 5.0, -0.01, 0.0, 0.0, 1.0)], 3.0),
    ("oblique with spin", [(4.0, 5.0, 0.012, 0.0, 0.01, 1.0), (4.82, 5.41, -0.008, -0.004, -0.02, 0.8)], 4.0),
    ("grazing", [(4.0, 5.0, 0.02, 0.0, 0.0, 1.0), (4.55, 5.72, -0.02, 0.0, 0.0, 0.8)], 3.0),
]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def engine_run(bin_dir, work, label, disks, dt, steps):
    scene = {
        "description": f"Hertz-Mindlin two-disk collision, {label} (tests/lammps/test_hertz_lammps.py)",
        "box": {"lx": BOX, "ly": BOX},
        "particles": [{"x": x, "y": y, "vx": vx, "vy": vy, "spin": w, "diameter": d} for x, y, vx, vy, w, d in disks],
        "contact": {"normal_law": "hertz_material", "mu": MU, "youngs_modulus": E, "poisson_ratio": NU,
                    "hertz_damping": ETA, "hertz_x_gamma": X_GAMMA},
        "dt": dt, "steps": steps, "sample_every": 0,
    }
    path = os.path.join(work, "scene.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    out, dump = os.path.join(work, "r.json"), os.path.join(work, "final.json")
    r = subprocess.run([os.path.join(bin_dir, "dilatancy-run"), "--quiet", "--scene", path, "--output", out,
                        "--dump", dump], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"dilatancy-run on {label}: exit {r.returncode}: {r.stderr}")
    with open(out) as f:
        effects = json.load(f)["effects"]
    if not effects.startswith("hertz_material+mindlin"):
        fail(f"{label}: the engine ran {effects}, not hertz_material+mindlin")
    with open(dump) as f:
        p = json.load(f)["particles"]
    order = sorted(range(len(p["id"])), key=lambda k: p["id"][k])
    return [{k: p[k][i] for k in ("x", "y", "vx", "vy", "omega")} for i in order]


def lammps_run(work, label, disks, dt, steps):
    lines = ["units lj", "dimension 2", "atom_style sphere", "boundary p p p", "comm_modify vel yes",
             f"region box block 0 {BOX} 0 {BOX} -0.5 0.5", "create_box 1 box"]
    for k, (x, y, vx, vy, w, d) in enumerate(disks, start=1):
        lines += [f"create_atoms 1 single {x!r} {y!r} 0", f"set atom {k} diameter {d!r}",
                  f"set atom {k} mass {d * d!r}", f"set atom {k} omega 0 0 {w!r}",
                  f"group g{k} id {k}", f"velocity g{k} set {vx!r} {vy!r} 0"]
    lines += [f"pair_style granular",
              f"pair_coeff * * hertz/material {E} {ETA} {NU} tangential mindlin NULL {X_GAMMA} {MU} damping viscoelastic",
              "neighbor 0.3 bin", "neigh_modify delay 0 every 1 check yes",
              "fix move all nve/sphere disc", "fix plane all enforce2d", f"timestep {dt!r}", f"run {steps}",
              f"write_dump all custom {work}/final.lammps id x y vx vy omegaz modify sort id format float %.17g"]
    inp = os.path.join(work, "in.lammps")
    with open(inp, "w") as f:
        f.write("\n".join(lines) + "\n")
    r = subprocess.run(["lmp", "-in", inp, "-log", os.path.join(work, "log.lammps"), "-screen", "none", "-nocite"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        log = open(os.path.join(work, "log.lammps")).read()[-2000:]
        fail(f"lmp on {label}: exit {r.returncode}: {r.stdout[-800:]}{r.stderr[-800:]}{log}")
    rows = open(os.path.join(work, "final.lammps")).read().split("\n")[9:]
    out = []
    for row in rows:
        if row.strip():
            _, x, y, vx, vy, w = (float(v) for v in row.split())
            out.append({"x": x, "y": y, "vx": vx, "vy": vy, "omega": w})
    return out


def gaps(ours, theirs, disks):
    """The largest position gap (in d0) and velocity gap (spins times the radius), over both disks."""
    pos = vel = 0.0
    for a, b, (_, _, _, _, _, d) in zip(ours, theirs, disks):
        pos = max(pos, abs(a["x"] - b["x"]), abs(a["y"] - b["y"]))
        vel = max(vel, abs(a["vx"] - b["vx"]), abs(a["vy"] - b["vy"]), abs(a["omega"] - b["omega"]) * d / 2)
    return pos, vel


def compare(bin_dir, label, disks, duration, dt, scale=1.0):
    """Both runs of a case with its velocities and spins times `scale` (and its duration over it)."""
    disks = [(x, y, vx * scale, vy * scale, w * scale, d) for x, y, vx, vy, w, d in disks]
    steps = int(round(duration / scale / dt))
    with tempfile.TemporaryDirectory() as work:
        ours = engine_run(bin_dir, work, label, disks, dt, steps)
        theirs = lammps_run(work, label, disks, dt, steps)
    if len(theirs) != 2:
        fail(f"{label}: LAMMPS wrote {len(theirs)} atoms")
    closing = max(abs(d1 - d2) for d1, d2 in zip(disks[0][2:4], disks[1][2:4]))
    # The disks must have collided: a velocity changed by more than 10 % of the closing speed.
    moved = max(abs(ours[k][v] - disks[k][2 + j]) for k in range(2) for j, v in enumerate(("vx", "vy")))
    if moved < 0.1 * closing:
        fail(f"{label}: the disks did not collide (largest velocity change {moved:.3g})")
    pos, vel = gaps(ours, theirs, disks)
    print(f"{label}, dt = {dt:g}, speeds x {scale:g}: largest gap to LAMMPS {pos:.2e} d0 in position, "
          f"{vel / closing:.2e} of the closing speed in velocity and spin; after: ours v1 = "
          f"({ours[0]['vx']:.6f}, {ours[0]['vy']:.6f}) w1 = {ours[0]['omega']:.6f}, LAMMPS "
          f"({theirs[0]['vx']:.6f}, {theirs[0]['vy']:.6f}) w1 = {theirs[0]['omega']:.6f}")
    return pos, vel / closing


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    args = ap.parse_args()
    if not shutil.which("lmp"):
        print("SKIP: lmp not found (Debian package lammps: apt-get install -y --no-install-recommends lammps)")
        return 77
    for label, disks, duration in CASES:
        coarse = compare(args.bin, label, disks, duration, 1e-3)
        pos, vel = compare(args.bin, label, disks, duration, 5e-4)
        if vel > 2e-3:
            fail(f"{label}: velocities differ from LAMMPS by {vel:.2e} of the closing speed (> 2e-3)")
        if pos > 2e-3:
            fail(f"{label}: positions differ from LAMMPS by {pos:.2e} d0 (> 2e-3)")
        frictional = any(d[4] != 0 for d in disks) or disks[0][1] != disks[1][1]
        if not frictional:
            # Head-on, no torque: what is left is the integrators', and it halves with dt.
            if vel > 0.75 * coarse[1]:
                fail(f"{label}: the gap does not shrink with dt ({coarse[1]:.3g} at 1e-3, {vel:.3g} at 5e-4)")
        else:
            # With torques the lever arm's r - delta/2 leaves a gap that does not depend on dt but
            # on the overlap: at half the speeds (overlaps x 2^-0.8) it must shrink.
            slow = compare(args.bin, label, disks, duration, 5e-4, scale=0.5)
            if slow[1] > 0.8 * vel:
                fail(f"{label}: the gap does not shrink with the overlap ({vel:.3g}, {slow[1]:.3g} at half the speeds)")
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
