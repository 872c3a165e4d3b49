#!/usr/bin/env python3
"""Dumps read back by the tools they are for (issue 16), every number equal to the JSON dump.

    test_dump_readers.py --bin BUILD/bin --source SOURCE lammps|vtk|server

lammps  dilatancy-run's LAMMPS dumps (a trajectory of the protocol with walls and friction, the
        final frame of a periodic scene) read by Debian's LAMMPS (`lmp`, package lammps):
        read_dump of each frame in 2D, atom_style sphere, box from the dump, then write_dump at
        %.17g; id, type, x, y, vx, vy, fx, fy and the box equal the JSON frame's exactly. The
        columns read_dump does not take (radius, omegaz, tqz) and the contacts' dump local
        (LAMMPS has no reader for it) are parsed here, equally exactly.
vtk     the VTU files (single frames, and a .pvd trajectory) read by VTK's Python reader
        (vtkXMLUnstructuredGridReader; Debian's python3-vtk9): every point, cell and array
        equal to the JSON frame.
server  a real dilatancy-server and worker run a job; GET /api/jobs/{id}/snapshot?format=
        json|lammps|vtu (&part=contacts) serves the stored snapshot through the same writers:
        byte for byte the files dilatancy-run writes for the same parameters, and read back
        by LAMMPS and VTK where they are installed (by the parsers here otherwise). Bad
        format and part values answer 400 naming the parameter.

Exit 77 (ctest's SKIP_RETURN_CODE) when the reader a mode needs is missing. Standard library
only, besides vtkmodules for `vtk` (Debian's /usr/bin/python3 is tried when the python3 that
runs this has no vtkmodules, e.g. a pyenv shim).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import xml.etree.ElementTree as ET

SKIP = 77
KINDS = {"bulk": 1, "bottom_wall": 2, "top_wall": 3}


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def same(a, b, what):
    """Exact equality of two numbers (NaN equal to NaN); the message shows both at %.17g."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return
    if a != b:
        fail(f"{what}: {a:.17g} != {b:.17g}" if isinstance(a, float) or isinstance(b, float) else f"{what}: {a!r} != {b!r}")


def num(v):
    return float("nan") if v is None else float(v)


# ---- the JSON frame, as the writers see it (dump.hpp's Frame) --------------------------------

def frame_disks(frame):
    """Every disk in Frame order (bulk, bottom row, top row): dicts of the dump's columns."""
    out = []
    groups = [("bulk", frame["particles"], None)]
    if frame.get("walls"):
        w = frame["walls"]
        groups += [("bottom_wall", w["bottom"], w["diameter"]), ("top_wall", w["top"], w["diameter"])]
    for kind, g, wall_d in groups:
        for k in range(len(g["id"])):
            d = {key: num(g[key][k]) for key in ("x", "y", "vx", "vy", "omega", "fx", "fy", "torque")}
            d["diameter"] = num(wall_d if wall_d is not None else g["diameter"][k])
            d["id"] = g["id"][k]
            d["kind"] = KINDS[kind]
            out.append(d)
    return out


def frame_box(frame):
    """x and y bounds as the writers give them (dump.hpp: Frame::y_lo, y_hi)."""
    lx = num(frame["box"]["lx"])
    if frame.get("walls"):
        w = frame["walls"]
        return (0.0, lx), (num(w["y_bottom"]) - num(w["diameter"]) / 2, num(w["y_top"]) + num(w["diameter"]) / 2)
    return (0.0, lx), (0.0, num(frame["box"]["ly"]))


def load_frames(path):
    """A JSON dump: one object, or one a line (a trajectory)."""
    with open(path) as f:
        text = f.read()
    lines = [l for l in text.split("\n") if l.strip()]
    return [json.loads(l) for l in lines]


def run_engine(bin_dir, *args):
    cmd = [os.path.join(bin_dir, "dilatancy-run"), "--quiet", *args]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr}")


# ---- LAMMPS ---------------------------------------------------------------------------------

def parse_lammps(path, entries=False):
    """Our dump (custom or local) parsed: a list of frames {step, time, bounds, columns, rows}."""
    frames = []
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    item = "ENTRIES" if entries else "ATOMS"
    count_item = "ITEM: NUMBER OF ENTRIES" if entries else "ITEM: NUMBER OF ATOMS"
    while i < len(lines) and lines[i]:
        fr = {}
        if lines[i] != "ITEM: UNITS" or lines[i + 1] != "lj":
            fail(f"{path}:{i + 1}: expected ITEM: UNITS / lj, got {lines[i]!r}")
        if lines[i + 2] != "ITEM: TIME" or lines[i + 4] != "ITEM: TIMESTEP" or lines[i + 6] != count_item:
            fail(f"{path}:{i + 3}: the header items are out of order")
        fr["time"] = float(lines[i + 3])
        fr["step"] = int(lines[i + 5])
        n = int(lines[i + 7])
        fr["bounds_flags"] = lines[i + 8]
        fr["bounds"] = [tuple(float(v) for v in lines[i + 9 + k].split()) for k in range(3)]
        head = lines[i + 12].split()
        if head[:2] != ["ITEM:", item]:
            fail(f"{path}:{i + 13}: expected ITEM: {item}, got {lines[i + 12]!r}")
        fr["columns"] = head[2:]
        fr["rows"] = [lines[i + 13 + k].split() for k in range(n)]
        frames.append(fr)
        i += 13 + n
    return frames


def check_lammps_text(atoms, local, frames, label):
    """Our own reading of the LAMMPS files: every column, the box, the contacts."""
    if len(atoms) != len(frames) or len(local) != len(frames):
        fail(f"{label}: {len(atoms)} atom frames, {len(local)} local frames for {len(frames)} JSON frames")
    for a, l, fr in zip(atoms, local, frames):
        at = f"{label} step {fr['step']}"
        same(a["step"], fr["step"], at + " TIMESTEP")
        same(a["time"], num(fr["time"]), at + " TIME")
        same(l["step"], fr["step"], at + " local TIMESTEP")
        (xlo, xhi), (ylo, yhi) = frame_box(fr)
        flags = "ITEM: BOX BOUNDS pp pp pp" if fr["box"]["periodic_y"] else "ITEM: BOX BOUNDS pp ff pp"
        if a["bounds_flags"] != flags or l["bounds_flags"] != flags:
            fail(f"{at}: {a['bounds_flags']!r}, expected {flags!r}")
        for b in (a["bounds"], l["bounds"]):
            same(b[0][0], xlo, at + " xlo")
            same(b[0][1], xhi, at + " xhi")
            same(b[1][0], ylo, at + " ylo")
            same(b[1][1], yhi, at + " yhi")
            if b[2] != (-0.5, 0.5):
                fail(f"{at}: z bounds {b[2]}")
        if a["columns"] != "id type x y vx vy radius omegaz fx fy tqz".split():
            fail(f"{at}: columns {a['columns']}")
        disks = frame_disks(fr)
        if len(a["rows"]) != len(disks):
            fail(f"{at}: {len(a['rows'])} atoms, the JSON has {len(disks)} disks")
        for row, d in zip(a["rows"], disks):
            same(int(row[0]), d["id"], at + " id")
            same(int(row[1]), d["kind"], at + f" type of {d['id']}")
            for col, key in ((2, "x"), (3, "y"), (4, "vx"), (5, "vy"), (7, "omega"), (8, "fx"), (9, "fy"), (10, "torque")):
                same(float(row[col]), d[key], f"{at} {a['columns'][col]} of atom {d['id']}")
            same(float(row[6]), d["diameter"] / 2, f"{at} radius of atom {d['id']}")
        if l["columns"] != "index id1 id2 fn ft sliding".split():
            fail(f"{at}: local columns {l['columns']}")
        contacts = fr["contacts"]
        if len(l["rows"]) != len(contacts):
            fail(f"{at}: {len(l['rows'])} entries, the JSON has {len(contacts)} contacts")
        for k, (row, c) in enumerate(zip(l["rows"], contacts)):
            same(int(row[0]), k + 1, at + " index")
            same(int(row[1]), disks[c["i"]]["id"], f"{at} contact {k} id1")
            same(int(row[2]), disks[c["j"]]["id"], f"{at} contact {k} id2")
            same(float(row[3]), num(c["normal"]), f"{at} contact {k} fn")
            same(float(row[4]), num(c["tangential"]), f"{at} contact {k} ft")
            same(int(row[5]), 1 if c["sliding"] else 0, f"{at} contact {k} sliding")


def lammps_read_back(work, dump_path, frames, label):
    """Each frame through LAMMPS's read_dump and write_dump; compared with the JSON frame."""
    script = []
    for fr in frames:
        step = fr["step"]
        boundary = "p p p" if fr["box"]["periodic_y"] else "p f p"
        out = os.path.join(work, f"{label}.back.{step}")
        # read_dump sets forces only on atoms it did not add: a second pass reads them.
        script += ["clear", "units lj", "dimension 2", "atom_style sphere", f"boundary {boundary}",
                   "region box block 0 1 0 1 -0.5 0.5", "create_box 3 box",
                   f"read_dump {dump_path} {step} x y vx vy box yes add keep",
                   f"read_dump {dump_path} {step} x y vx vy fx fy box yes",
                   f"write_dump all custom {out} id type x y vx vy fx fy modify sort id format float %.17g"]
    inp = os.path.join(work, f"{label}.in")
    with open(inp, "w") as f:
        f.write("\n".join(script) + "\n")
    r = subprocess.run(["lmp", "-in", inp, "-log", os.path.join(work, f"{label}.log"), "-screen", "none",
                        "-nocite"], capture_output=True, text=True)
    if r.returncode != 0:
        log = open(os.path.join(work, f"{label}.log")).read()[-2000:]
        fail(f"lmp failed on {label} (exit {r.returncode}): {r.stdout[-1000:]}{r.stderr[-1000:]}{log}")
    values = 0
    for fr in frames:
        at = f"LAMMPS {label} step {fr['step']}"
        back = open(os.path.join(work, f"{label}.back.{fr['step']}")).read().split("\n")
        if back[0] != "ITEM: TIMESTEP" or int(back[1]) != fr["step"]:
            fail(f"{at}: write_dump's timestep {back[:2]}")
        n = int(back[3])
        (xlo, xhi), (ylo, yhi) = frame_box(fr)
        bx = [float(v) for v in back[5].split()]
        by = [float(v) for v in back[6].split()]
        same(bx[0], xlo, at + " box xlo")
        same(bx[1], xhi, at + " box xhi")
        same(by[0], ylo, at + " box ylo")
        same(by[1], yhi, at + " box yhi")
        if back[8].split()[2:] != "id type x y vx vy fx fy".split():
            fail(f"{at}: columns {back[8]}")
        disks = sorted(frame_disks(fr), key=lambda d: d["id"])
        if n != len(disks):
            fail(f"{at}: LAMMPS has {n} atoms, the JSON {len(disks)} disks")
        for row, d in zip((l.split() for l in back[9:9 + n]), disks):
            same(int(row[0]), d["id"], at + " id")
            same(int(row[1]), d["kind"], f"{at} type of atom {d['id']}")
            for col, key in enumerate(("x", "y", "vx", "vy", "fx", "fy"), start=2):
                same(float(row[col]), d[key], f"{at} {key} of atom {d['id']}")
                values += 1
    return values


def mode_lammps(args, work):
    if not shutil.which("lmp"):
        print("SKIP: lmp not found (Debian package lammps: apt-get install -y --no-install-recommends lammps)")
        return SKIP
    version = "LAMMPS (" + subprocess.run(["lmp", "-h"], capture_output=True, text=True).stdout.split("\n")[1].split(" - ", 1)[-1].strip() + ")"
    scene = os.path.join(args.source, "examples/scenes/protocol_small.json")
    two = os.path.join(args.source, "examples/scenes/two_disks.json")
    cases = []
    # The protocol (walls, pressure, shear, friction) as a trajectory; a periodic scene's final frame.
    run_engine(args.bin, "--scene", scene, "--output", f"{work}/r.json", "--dump", f"{work}/p.jsonl", "--dump-every", "5000")
    run_engine(args.bin, "--scene", scene, "--output", f"{work}/r.json", "--dump", f"{work}/p.lammps",
               "--dump-format", "lammps", "--dump-every", "5000")
    cases.append(("protocol", f"{work}/p.lammps", load_frames(f"{work}/p.jsonl")))
    run_engine(args.bin, "--scene", two, "--output", f"{work}/r.json", "--dump", f"{work}/t.json")
    run_engine(args.bin, "--scene", two, "--output", f"{work}/r.json", "--dump", f"{work}/t.lammps", "--dump-format", "lammps")
    cases.append(("two_disks", f"{work}/t.lammps", load_frames(f"{work}/t.json")))
    for label, path, frames in cases:
        check_lammps_text(parse_lammps(path), parse_lammps(path + ".local", entries=True), frames, label)
        values = lammps_read_back(work, path, frames, label)
        disks = sum(len(frame_disks(f)) for f in frames)
        contacts = sum(len(f["contacts"]) for f in frames)
        print(f"{label}: {len(frames)} frames, {disks} atoms and {contacts} contacts; {version} read_dump "
              f"read back {values} numbers (x y vx vy fx fy), the box and every id and type, all equal to the "
              f"JSON dump; radius, omegaz, tqz and the dump local equal by this parser")
    return 0


# ---- VTK ------------------------------------------------------------------------------------

def vtk_reader():
    try:
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # noqa: F401
        return True
    except ImportError:
        return False


def check_vtu(disks_path, contacts_path, fr, label):
    """VTK's reader on both files of a frame; every value against the JSON frame."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    def read(path):
        r = vtkXMLUnstructuredGridReader()
        r.SetFileName(path)
        r.Update()
        if r.GetErrorCode() != 0:
            fail(f"{path}: VTK error {r.GetErrorCode()}")
        return r.GetOutput()

    at = f"VTK {label} step {fr['step']}"
    disks = frame_disks(fr)
    g = read(disks_path)
    n = len(disks)
    if g.GetNumberOfPoints() != n or g.GetNumberOfCells() != n:
        fail(f"{at}: {g.GetNumberOfPoints()} points, {g.GetNumberOfCells()} cells for {n} disks")
    fd = g.GetFieldData()
    same(fd.GetArray("TimeValue").GetValue(0), num(fr["time"]), at + " TimeValue")
    same(int(fd.GetArray("step").GetValue(0)), fr["step"], at + " step")
    pd = g.GetPointData()
    arrays = {pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())}
    if arrays != {"id", "kind", "velocity", "omega", "diameter", "force", "torque"}:
        fail(f"{at}: point arrays {sorted(arrays)}")
    ids, kinds, vel, omega, diam, force, torque = (pd.GetArray(a) for a in
                                                    ("id", "kind", "velocity", "omega", "diameter", "force", "torque"))
    if vel.GetNumberOfComponents() != 3 or force.GetNumberOfComponents() != 3:
        fail(f"{at}: velocity and force must have 3 components")
    values = 0
    for k, d in enumerate(disks):
        if g.GetCellType(k) != 1:  # VTK_VERTEX
            fail(f"{at}: cell {k} has type {g.GetCellType(k)}")
        if g.GetCell(k).GetPointIds().GetId(0) != k:
            fail(f"{at}: cell {k} is not point {k}")
        p = g.GetPoint(k)
        same(p[0], d["x"], f"{at} x of {d['id']}")
        same(p[1], d["y"], f"{at} y of {d['id']}")
        same(p[2], 0.0, f"{at} z of {d['id']}")
        same(int(ids.GetValue(k)), d["id"], f"{at} id {k}")
        same(int(kinds.GetValue(k)), d["kind"], f"{at} kind of {d['id']}")
        v, f = vel.GetTuple3(k), force.GetTuple3(k)
        for got, want, name in ((v[0], d["vx"], "vx"), (v[1], d["vy"], "vy"), (v[2], 0.0, "vz"),
                                (omega.GetValue(k), d["omega"], "omega"), (diam.GetValue(k), d["diameter"], "diameter"),
                                (f[0], d["fx"], "fx"), (f[1], d["fy"], "fy"), (f[2], 0.0, "fz"),
                                (torque.GetValue(k), d["torque"], "torque")):
            same(got, want, f"{at} {name} of {d['id']}")
        values += 12
    h = read(contacts_path)
    contacts = fr["contacts"]
    m = len(contacts)
    if h.GetNumberOfPoints() != 2 * m or h.GetNumberOfCells() != m:
        fail(f"{at}: contacts file has {h.GetNumberOfPoints()} points, {h.GetNumberOfCells()} cells for {m} contacts")
    cd = h.GetCellData()
    lx = num(fr["box"]["lx"])
    ly = num(fr["box"]["ly"])
    for k, c in enumerate(contacts):
        a, b = disks[c["i"]], disks[c["j"]]
        if h.GetCellType(k) != 3:  # VTK_LINE
            fail(f"{at}: contact cell {k} has type {h.GetCellType(k)}")
        pid = h.GetCell(k).GetPointIds()
        if (pid.GetId(0), pid.GetId(1)) != (2 * k, 2 * k + 1):
            fail(f"{at}: contact {k}'s points {pid.GetId(0)}, {pid.GetId(1)}")
        p0, p1 = h.GetPoint(2 * k), h.GetPoint(2 * k + 1)
        same(p0[0], a["x"], f"{at} contact {k} x1")
        same(p0[1], a["y"], f"{at} contact {k} y1")
        sx = lx * round((b["x"] - a["x"]) / lx)  # j's nearest periodic image (round: half to even, as nearbyint)
        same(p1[0], b["x"] - sx if sx != 0 else b["x"], f"{at} contact {k} x2")
        sy = ly * round((b["y"] - a["y"]) / ly) if fr["box"]["periodic_y"] else 0.0
        same(p1[1], b["y"] - sy if sy != 0 else b["y"], f"{at} contact {k} y2")
        same(int(cd.GetArray("id1").GetValue(k)), a["id"], f"{at} contact {k} id1")
        same(int(cd.GetArray("id2").GetValue(k)), b["id"], f"{at} contact {k} id2")
        same(cd.GetArray("normal").GetValue(k), num(c["normal"]), f"{at} contact {k} normal")
        same(cd.GetArray("tangential").GetValue(k), num(c["tangential"]), f"{at} contact {k} tangential")
        same(int(cd.GetArray("sliding").GetValue(k)), 1 if c["sliding"] else 0, f"{at} contact {k} sliding")
        values += 9
    return values


def check_pvd(pvd_path, frames, label):
    root = ET.parse(pvd_path).getroot()
    if root.get("type") != "Collection":
        fail(f"{pvd_path}: not a VTK collection")
    sets = root.find("Collection").findall("DataSet")
    if len(sets) != 2 * len(frames):
        fail(f"{pvd_path}: {len(sets)} data sets for {len(frames)} frames (two parts each)")
    values = 0
    folder = os.path.dirname(pvd_path)
    for k, fr in enumerate(frames):
        d, c = sets[2 * k], sets[2 * k + 1]
        if (d.get("part"), c.get("part")) != ("0", "1"):
            fail(f"{pvd_path}: frame {k}'s parts {d.get('part')}, {c.get('part')}")
        same(float(d.get("timestep")), num(fr["time"]), f"{label} pvd timestep {k}")
        same(float(c.get("timestep")), num(fr["time"]), f"{label} pvd timestep {k}")
        values += check_vtu(os.path.join(folder, d.get("file")), os.path.join(folder, c.get("file")), fr, label)
    return values


def mode_vtk(args, work):
    if not vtk_reader():
        print("SKIP: VTK's Python reader not found (Debian package python3-vtk9: apt-get install -y "
              "--no-install-recommends python3-vtk9)")
        return SKIP
    from vtkmodules.vtkCommonCore import vtkVersion
    scene = os.path.join(args.source, "examples/scenes/protocol_small.json")
    two = os.path.join(args.source, "examples/scenes/two_disks.json")
    run_engine(args.bin, "--scene", scene, "--output", f"{work}/r.json", "--dump", f"{work}/p.jsonl", "--dump-every", "5000")
    run_engine(args.bin, "--scene", scene, "--output", f"{work}/r.json", "--dump", f"{work}/p.pvd",
               "--dump-format", "vtu", "--dump-every", "5000")
    frames = load_frames(f"{work}/p.jsonl")
    values = check_pvd(f"{work}/p.pvd", frames, "protocol trajectory")
    print(f"protocol trajectory: {len(frames)} frames of {len(frame_disks(frames[0]))} disks through p.pvd, "
          f"{values} values read by VTK {vtkVersion.GetVTKVersion()} equal to the JSON dump")
    for label, sc in (("protocol", scene), ("two_disks", two)):
        run_engine(args.bin, "--scene", sc, "--output", f"{work}/r.json", "--dump", f"{work}/{label}.json")
        run_engine(args.bin, "--scene", sc, "--output", f"{work}/r.json", "--dump", f"{work}/{label}.vtu", "--dump-format", "vtu")
        fr = load_frames(f"{work}/{label}.json")[0]
        values = check_vtu(f"{work}/{label}.vtu", f"{work}/{label}.contacts.vtu", fr, label)
        print(f"{label} final frame: {len(frame_disks(fr))} disks, {len(fr['contacts'])} contacts, {values} values "
              f"read by VTK equal to the JSON dump")
    return 0


def parse_vtu_xml(path):
    """Without VTK: the ASCII VTU's arrays as lists of numbers (ElementTree)."""
    root = ET.parse(path).getroot()
    out = {}
    for a in root.iter("DataArray"):
        out[a.get("Name")] = [float(v) if a.get("type") == "Float64" else int(v) for v in (a.text or "").split()]
    return out


# ---- the server -----------------------------------------------------------------------------

def http(url, expect=200):
    try:
        with urllib.request.urlopen(url, timeout=30) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def post(url, body):
    req = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read())


def mode_server(args, work):
    server_bin = os.path.join(args.bin, "dilatancy-server")
    worker_bin = os.path.join(args.bin, "dilatancy-worker")
    port_file = os.path.join(work, "port")
    log = open(os.path.join(work, "server.log"), "w")
    server = subprocess.Popen([server_bin, "--db", os.path.join(work, "db.sqlite"), "--port", "0", "--port-file",
                               port_file, "--workers", "1", "--worker-bin", worker_bin, "--quiet"],
                              stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 30
        while not os.path.exists(port_file) or not open(port_file).read().strip():
            if server.poll() is not None or time.time() > deadline:
                fail("the server did not start: " + open(os.path.join(work, "server.log")).read()[-2000:])
            time.sleep(0.1)
        base = f"http://127.0.0.1:{open(port_file).read().strip()}"
        params = {"n": 40, "transient_cycles": 1, "measured_cycles": 1}
        sweep = post(base + "/api/sweeps", {"name": "dump formats", "pressure": [2e-3], "gamma": [0.05], "mu": [0.5],
                                            "seeds": [3], "preset": "draft", "params": params})
        deadline = time.time() + 180
        while True:
            _, _, body = http(f"{base}/api/sweeps/{sweep['id']}/jobs")
            job = json.loads(body)["jobs"][0]
            if job["state"] == "done":
                break
            if job["state"] in ("failed", "cancelled") or time.time() > deadline:
                fail(f"the job did not finish: {job}")
            time.sleep(0.3)
        jid = job["id"]
        snap = f"{base}/api/jobs/{jid}/snapshot"
        status, _, stored = http(snap)
        status2, _, as_json = http(snap + "?format=json")
        if status != 200 or status2 != 200 or stored != as_json:
            fail(f"format=json is not the stored snapshot ({status}, {status2})")
        files = {}
        for query, name, disposition in (("format=lammps", "s.lammps", f"snapshot-{jid}.lammps"),
                                         ("format=lammps&part=contacts", "s.lammps.local", f"snapshot-{jid}.lammps.local"),
                                         ("format=lammps&part=disks", "s2.lammps", f"snapshot-{jid}.lammps"),
                                         ("format=vtu", "s.vtu", f"snapshot-{jid}.vtu"),
                                         ("format=vtu&part=contacts", "s.contacts.vtu", f"snapshot-{jid}.contacts.vtu")):
            status, headers, body = http(f"{snap}?{query}")
            if status != 200:
                fail(f"?{query}: {status} {body[:300]!r}")
            cd = {k.lower(): v for k, v in headers.items()}.get("content-disposition", "")
            if f'filename="{disposition}"' not in cd:
                fail(f"?{query}: Content-Disposition {cd!r}, expected filename {disposition}")
            files[name] = body
            with open(os.path.join(work, name), "wb") as f:
                f.write(body)
        if files["s.lammps"] != files["s2.lammps"]:
            fail("part=disks is not the default")
        # The same parameters through dilatancy-run: the same files, byte for byte.
        flags = ["--preset", "draft", "--pressure", "2e-3", "--gamma", "0.05", "--mu", "0.5", "--seed", "3"]
        for k, v in params.items():
            flags += [f"--{k}", str(v)]
        run_engine(args.bin, *flags, "--output", f"{work}/r.json", "--dump", f"{work}/cli.json")
        run_engine(args.bin, *flags, "--output", f"{work}/r.json", "--dump", f"{work}/cli.lammps", "--dump-format", "lammps")
        run_engine(args.bin, *flags, "--output", f"{work}/r.json", "--dump", f"{work}/cli.vtu", "--dump-format", "vtu")
        frame = json.loads(stored)
        if frame != load_frames(f"{work}/cli.json")[0]:
            fail("the stored snapshot differs from dilatancy-run's dump of the same parameters")
        for served, cli in (("s.lammps", "cli.lammps"), ("s.lammps.local", "cli.lammps.local"), ("s.vtu", "cli.vtu"),
                            ("s.contacts.vtu", "cli.contacts.vtu")):
            if files[served] != open(os.path.join(work, cli), "rb").read():
                fail(f"the served {served} differs from dilatancy-run's {cli}")
        check_lammps_text(parse_lammps(f"{work}/s.lammps"), parse_lammps(f"{work}/s.lammps.local", entries=True),
                          [frame], "served")
        readers = []
        if shutil.which("lmp"):
            values = lammps_read_back(work, f"{work}/s.lammps", [frame], "served")
            readers.append(f"LAMMPS read_dump ({values} numbers)")
        if vtk_reader():
            values = check_vtu(f"{work}/s.vtu", f"{work}/s.contacts.vtu", frame, "served")
            readers.append(f"VTK ({values} values)")
        else:
            arrays = parse_vtu_xml(f"{work}/s.vtu")
            disks = frame_disks(frame)
            for k, d in enumerate(disks):
                same(arrays["Points"][3 * k], d["x"], f"served vtu x of {d['id']}")
                same(arrays["force"][3 * k + 1], d["fy"], f"served vtu fy of {d['id']}")
                same(arrays["id"][k], d["id"], f"served vtu id {k}")
            readers.append("an XML parser (no VTK here)")
        # Bad values answer 400 naming the parameter; nothing else is known.
        for query, field in (("format=xyz", "format"), ("format=LAMMPS", "format"), ("format=json&part=contacts", "part"),
                             ("format=vtu&part=lines", "part"), ("colour=red", "colour"), ("format=vtu&format=json", "format")):
            status, _, body = http(f"{snap}?{query}")
            err = json.loads(body) if body else {}
            if status != 400 or err.get("field") != field:
                fail(f"?{query}: {status} {body[:300]!r}, expected 400 with field {field}")
        status, _, body = http(f"{base}/api/jobs/999999/snapshot?format=vtu")
        if status != 404 or json.loads(body).get("field") != "id":
            fail(f"an unknown job's vtu: {status} {body[:200]!r}")
        print(f"job {jid}: the served json, lammps, lammps local, vtu and contacts vtu equal dilatancy-run's files "
              f"byte for byte; read back by {', '.join(readers)} equal to the stored JSON; bad format/part -> 400")
        return 0
    finally:
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
        log.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="the build's bin/ (dilatancy-run, -server, -worker)")
    ap.add_argument("--source", required=True, help="the source tree (examples/scenes)")
    ap.add_argument("mode", choices=["lammps", "vtk", "server"])
    args = ap.parse_args()
    if args.mode in ("vtk", "server") and not vtk_reader():
        # Debian's python3-vtk9 serves Debian's python3; a python3 of its own (pyenv) lacks it.
        debian = "/usr/bin/python3"
        if os.path.realpath(sys.executable) != os.path.realpath(debian) and os.access(debian, os.X_OK) and \
                subprocess.run([debian, "-c", "import vtkmodules.vtkIOXML"], capture_output=True).returncode == 0:
            os.execv(debian, [debian, os.path.abspath(__file__), *sys.argv[1:]])
    work = tempfile.mkdtemp(prefix="dilatancy-dump-")
    try:
        code = {"lammps": mode_lammps, "vtk": mode_vtk, "server": mode_server}[args.mode](args, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    sys.exit(code)


if __name__ == "__main__":
    main()
