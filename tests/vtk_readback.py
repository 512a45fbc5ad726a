#!/usr/bin/env python3
"""ParaView output read back through VTK's own XML readers (Debian's python3-vtk9).

vtk_readback.py COUETTE CKPT_DUMP SOURCE_DIR WORK_DIR

Runs `couette run --vtk` on a small annular cell and on a box, then checks counts and values
against summary.json, profiles*.csv and the final checkpoint (through couette_ckpt_dump).
Tolerances: grain and contact fields are written as float32 (the snapshot's precision), so they
must equal the checkpoint's doubles rounded to float32: |a - b| <= 2^-23 |b| (half an ulp of
the float plus the rounding of the printed text, which reads back exactly at %.9g). Times,
steps and profile columns are written at full double precision and must match exactly.
"""
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

couette, dump, src, work = sys.argv[1:5]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def read(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    check(r.GetErrorCode() == 0, f"{path}: VTK reader error {r.GetErrorCode()}")
    return r.GetOutput()


def arr(data, name):
    a = data.GetArray(name)
    check(a is not None, f"array {name} missing")
    return vtk_to_numpy(a) if a is not None else None


def close32(a, b):
    return abs(a - b) <= 2.0**-23 * abs(b) + 1e-300


def run(args, out):
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run([couette, "run", *args, "--quiet", "--out", out], capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
        sys.exit(f"couette run {' '.join(args)} exited {p.returncode}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def collection(out):
    ds = ET.parse(os.path.join(out, "couette.pvd")).getroot().find("Collection").findall("DataSet")
    grains = [d for d in ds if d.get("part") == "0"]
    contacts = [d for d in ds if d.get("part") == "1"]
    check(len(grains) == len(contacts), "one contacts file per grains file")
    times = [float(d.get("timestep")) for d in grains]
    check(times == sorted(times) and len(set(times)) == len(times), f"times increase: {times}")
    return grains, contacts, times


def check_frame(out, g_entry, c_entry, summary):
    grains = read(os.path.join(out, g_entry.get("file")))
    contacts = read(os.path.join(out, c_entry.get("file")))
    n = summary["n_grains"] + summary["n_wall_grains"]
    check(grains.GetNumberOfPoints() == n, f"grains: {grains.GetNumberOfPoints()} points, summary has {n}")
    check(grains.GetNumberOfVerts() == n, "one vert per grain")
    fd = grains.GetFieldData()
    check(vtk_to_numpy(fd.GetArray("TimeValue"))[0] == float(g_entry.get("timestep")), "TimeValue = the .pvd's time")
    pd, cd = grains.GetPointData(), contacts.GetCellData()
    nc = contacts.GetNumberOfLines()
    check(contacts.GetNumberOfPoints() == 2 * nc, "two points per contact line")
    count, sliding = arr(pd, "contacts"), arr(cd, "sliding")
    check(int(count.sum()) == 2 * nc, f"contact counts sum to twice the {nc} lines")
    ids = arr(pd, "id")
    index = {int(i): k for k, i in enumerate(ids)}
    slid = [0] * n
    for a, b, s in zip(arr(cd, "grain_i"), arr(cd, "grain_j"), sliding):
        for g in (a, b):
            slid[index[int(g)]] += int(s)
    share = arr(pd, "sliding_share")
    check(all(close32(share[k], slid[k] / count[k] if count[k] else 0.0) for k in range(n)),
          "sliding_share = sliding contacts / contacts of each grain")
    mob = arr(cd, "mobilised")
    check(all(m >= 0 and m <= 1 for m in mob), "0 <= mobilised <= 1")
    check(set(int(s) for s in sliding) <= {0, 1}, "sliding is 0 or 1")
    check((arr(cd, "fn") >= 0).all(), "fn >= 0")
    return grains, contacts, nc


def check_against_checkpoint(grains, contacts, ck):
    pd, cd = grains.GetPointData(), contacts.GetCellData()
    pts = vtk_to_numpy(grains.GetPoints().GetData())
    vel = arr(pd, "velocity")
    fields = {"x": pts[:, 0], "y": pts[:, 1], "r": arr(pd, "radius"), "vx": vel[:, 0], "vy": vel[:, 1], "spin": arr(pd, "spin")}
    for name, got in fields.items():
        bad = [k for k in range(len(ck[name])) if not close32(float(got[k]), float(ck[name][k]))]
        check(not bad, f"{name} = checkpoint's (float32) for every grain; differs at {bad[:5]}")
    check(list(arr(pd, "id")) == ck["id"], "id = Grains::id of the checkpoint")
    check(list(arr(pd, "kind")) == ck["kind"], "kind = the checkpoint's")
    check(int((arr(pd, "kind") == 0).sum()) == ck["n_free"], "free grains are kind 0")
    want = {(c[0], c[1]): c for c in ck["contacts"]}
    check(contacts.GetNumberOfLines() == len(want), f"{contacts.GetNumberOfLines()} lines, the checkpoint has {len(want)} contacts")
    for k, (a, b) in enumerate(zip(arr(cd, "grain_i"), arr(cd, "grain_j"))):
        c = want.get((int(a), int(b)))
        if c is None:
            check(False, f"contact {a}-{b} not in the checkpoint")
            break
        if not (close32(float(arr(cd, "fn")[k]), c[2]) and close32(float(arr(cd, "ft")[k]), c[3]) and bool(arr(cd, "sliding")[k]) == c[4]):
            check(False, f"contact {a}-{b}: fn, ft or sliding differ from the checkpoint")
            break


def check_profiles(out, name):
    with open(os.path.join(out, name + ".csv")) as f:
        rows = [line.strip().split(",") for line in f if line.strip() and not line.startswith("#")]
    head, body = rows[0], rows[1:]
    p = read(os.path.join(out, name + ".vtp"))
    check(p.GetNumberOfPoints() == len(body), f"{name}.vtp: {p.GetNumberOfPoints()} points for {len(body)} rows")
    check(p.GetNumberOfLines() == 1, f"{name}.vtp: one polyline")
    for k, col in enumerate(head):
        got = arr(p.GetPointData(), col)
        if got is None:
            continue
        check([float(x) for x in got] == [float(r[k]) for r in body], f"{name}.vtp column {col} = the CSV's")
    check(list(vtk_to_numpy(p.GetPoints().GetData())[:, 0]) == [float(r[0]) for r in body], f"{name}.vtp: x = r")


# An annular cell small enough to prepare in seconds; 400 steps of shear, a VTK frame every 100.
out = os.path.join(work, "couette")
s = run([os.path.join(src, "assets/scenes/couette_R25.toml"), "--set", "cell.Ri=8", "--set", "cell.n=120",
         "--steps", "400", "--vtk", "100"], out)
g, c, times = collection(out)
check(len(g) == 5, f"{len(g)} frames: the start and every 100 of 400 steps")
check(times[-1] == s["sim_time"], f"last time {times[-1]} = summary's sim_time {s['sim_time']}")
for ge, ce in zip(g, c):
    grains, contacts, _ = check_frame(out, ge, ce, s)
check(vtk_to_numpy(grains.GetFieldData().GetArray("step"))[0] == s["total_steps"], "last frame's step = summary's total_steps")
ck = json.loads(subprocess.run([dump, s["checkpoint"]], capture_output=True, text=True, check=True).stdout)
check(ck["time"] == s["sim_time"], "the checkpoint is the final state")
check_against_checkpoint(grains, contacts, ck)
for name in ("profiles", "profiles_fine"):
    check_profiles(out, name)

# A box: the last frame is the end state, its contacts are the summary's.
out = os.path.join(work, "box")
os.makedirs(work, exist_ok=True)
scene = os.path.join(work, "box.toml")
with open(scene, "w") as f:
    f.write('[scene]\ntype = "box"\n[grains]\nn = 60\n[run]\nsteps = 90\n')
s = run([scene, "--vtk", "25"], out)
g, c, times = collection(out)
check(len(g) == 5, f"box: {len(g)} frames: 0, 25, 50, 75 and the end (90)")
grains, contacts, nc = check_frame(out, g[-1], c[-1], s)
check(nc == s["contacts"], f"box: {nc} contact lines, summary has {s['contacts']}")
check(times[-1] == s["sim_time"], "box: the last frame is the end state")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("VTK files read back: counts and values match summary.json, profiles*.csv and the checkpoint")
