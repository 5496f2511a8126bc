#!/usr/bin/env python3
"""Reads granlift's particle and field exports with the readers ParaView and OVITO users use,
and compares their values with the run's own CSV files (docs/outputs.md).

- VTK's own XML readers (pip `vtk`): frames/*.vtp, frames.pvd (as a collection), obstacle.vtp,
  snapshot.vtp, fields.vti;
- ASE (pip `ase`): frames.xyz and snapshot.xyz (extended XYZ: positions, velocities, ids, time).

Usage: check_exports.py RUN_DIR (a `granlift run` output with output.snapshot = true and
output.frames_every > 0). Exits non-zero with a message on the first mismatch.
"""
import csv
import math
import os
import sys
import xml.etree.ElementTree as ET

import ase.io
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(msg):
    print(f"check_exports: FAIL: {msg}")
    sys.exit(1)


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        fail(f"vtk could not read {path}")
    return r.GetOutput()


def close(a, b, what, tol=0.0):
    if not (abs(a - b) <= tol * max(1.0, abs(b))):
        fail(f"{what}: {a} != {b}")


def main(run):
    summary_steps = None
    with open(os.path.join(run, "summary.json")) as f:
        import json

        summary = json.load(f)
        summary_steps = summary["steps"]
        dt = summary["config"]["run"]["dt"]
        lx, ly = summary["config"]["system"]["lx"], summary["config"]["system"]["ly"]
        n = summary["config"]["system"]["n"]
        every = summary["config"]["output"]["frames_every"]

    # The final snapshot: CSV against VTK and ASE, value for value (exact decimals both ways).
    with open(os.path.join(run, "snapshot.csv")) as f:
        rows = [list(map(float, r)) for r in list(csv.reader(f))[1:]]
    if len(rows) != n:
        fail(f"snapshot.csv has {len(rows)} grains, config {n}")
    snap = read_vtp(os.path.join(run, "snapshot.vtp"))
    if snap.GetNumberOfPoints() != n or snap.GetNumberOfVerts() != n:
        fail("snapshot.vtp: wrong number of points or vertices")
    pts = vtk_to_numpy(snap.GetPoints().GetData())
    vel = vtk_to_numpy(snap.GetPointData().GetArray("velocity"))
    om = vtk_to_numpy(snap.GetPointData().GetArray("omega"))
    rad = vtk_to_numpy(snap.GetPointData().GetArray("radius"))
    ids = vtk_to_numpy(snap.GetPointData().GetArray("id"))
    for i, (x, y, vx, vy, w) in enumerate(rows):
        close(pts[i][0], x, f"snapshot.vtp x[{i}]")
        close(pts[i][1], y, f"snapshot.vtp y[{i}]")
        close(pts[i][2], 0.0, f"snapshot.vtp z[{i}]")
        close(vel[i][0], vx, f"snapshot.vtp vx[{i}]")
        close(vel[i][1], vy, f"snapshot.vtp vy[{i}]")
        close(om[i], w, f"snapshot.vtp omega[{i}]")
        close(rad[i], 0.5, f"snapshot.vtp radius[{i}]")
        if ids[i] != i:
            fail(f"snapshot.vtp id[{i}] = {ids[i]}")
    atoms = ase.io.read(os.path.join(run, "snapshot.xyz"), format="extxyz")
    if len(atoms) != n:
        fail("snapshot.xyz: wrong number of atoms")
    # `velo` is the column OVITO reads as Velocity; ASE keeps it as the array of that name
    # (its own velocities come from `momenta`).
    p, v = atoms.get_positions(), atoms.arrays["velo"]
    xid = atoms.arrays["id"]
    for i, (x, y, vx, vy, w) in enumerate(rows):
        close(p[i][0], x, f"snapshot.xyz x[{i}]")
        close(p[i][1], y, f"snapshot.xyz y[{i}]")
        close(v[i][0], vx, f"snapshot.xyz vx[{i}]")
        close(v[i][1], vy, f"snapshot.xyz vy[{i}]")
        close(atoms.arrays["omega"][i], w, f"snapshot.xyz omega[{i}]")
        if xid[i] != i:
            fail(f"snapshot.xyz id[{i}] = {xid[i]}")
    cell = atoms.get_cell()
    close(cell[0][0], lx, "snapshot.xyz Lattice L_X")
    close(cell[1][1], ly, "snapshot.xyz Lattice L_Y")
    close(atoms.info["Time"], summary_steps * dt, "snapshot.xyz Time", 1e-12)

    # The frames: the collection lists every frame with its time; each frame is readable and
    # its ASE twin has the same positions.
    pvd = ET.parse(os.path.join(run, "frames.pvd")).getroot()
    sets = pvd.findall("./Collection/DataSet")
    want = summary_steps // every + 1
    if len(sets) != want:
        fail(f"frames.pvd lists {len(sets)} frames, expected {want}")
    frames = ase.io.read(os.path.join(run, "frames.xyz"), index=":", format="extxyz")
    if len(frames) != want:
        fail(f"frames.xyz holds {len(frames)} frames, expected {want}")
    for k, (ds, fr) in enumerate(zip(sets, frames)):
        t = float(ds.get("timestep"))
        close(t, k * every * dt, f"frame {k} time", 1e-12)
        close(fr.info["Time"], t, f"frames.xyz frame {k} Time", 1e-12)
        poly = read_vtp(os.path.join(run, ds.get("file")))
        if poly.GetNumberOfPoints() != n:
            fail(f"{ds.get('file')}: {poly.GetNumberOfPoints()} points")
        fp = vtk_to_numpy(poly.GetPoints().GetData())
        ap = fr.get_positions()
        for i in range(n):
            close(fp[i][0], ap[i][0], f"frame {k} x[{i}] vtp vs xyz")
            close(fp[i][1], ap[i][1], f"frame {k} y[{i}] vtp vs xyz")
    # The collection itself through VTK's pipeline reader of .pvd files is ParaView's; VTK
    # reads each listed piece above. The last frame is the snapshot.
    last = frames[-1].get_positions()
    for i, (x, y, *_rest) in enumerate(rows):
        close(last[i][0], x, f"last frame x[{i}]")

    # The obstacle outline: a closed polyline on the ellipse.
    ob = read_vtp(os.path.join(run, "obstacle.vtp"))
    if ob.GetNumberOfLines() != 1 or ob.GetNumberOfPoints() < 100:
        fail("obstacle.vtp is not one closed polyline")
    o = summary["config"]["obstacle"]
    cx, cy = lx / 2, ly / 2
    a, b, phi = o["a"], o["a"] * o["k"], o["phi"]
    for q in vtk_to_numpy(ob.GetPoints().GetData()):
        dx, dy = q[0] - cx, q[1] - cy
        u = dx * math.cos(phi) + dy * math.sin(phi)
        w = -dx * math.sin(phi) + dy * math.cos(phi)
        close((u / a) ** 2 + (w / b) ** 2, 1.0, "obstacle.vtp point off the ellipse", 1e-9)

    # The fields: ImageData cell data against fields.csv, bin for bin.
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(run, "fields.vti"))
    r.Update()
    img = r.GetOutput()
    dens = vtk_to_numpy(img.GetCellData().GetArray("number_density"))
    fvel = vtk_to_numpy(img.GetCellData().GetArray("velocity"))
    with open(os.path.join(run, "fields.csv")) as f:
        rd = csv.DictReader(f)
        frows = list(rd)
    if img.GetNumberOfCells() != len(frows):
        fail(f"fields.vti has {img.GetNumberOfCells()} cells, fields.csv {len(frows)} rows")
    seen_empty = False
    for k, row in enumerate(frows):
        close(dens[k], float(row["number_density"]), f"fields.vti density[{k}]")
        c = img.GetCell(k)
        bounds = c.GetBounds()
        close((bounds[0] + bounds[1]) / 2, float(row["x"]), f"fields.vti cell {k} x", 1e-12)
        close((bounds[2] + bounds[3]) / 2, float(row["y"]), f"fields.vti cell {k} y", 1e-12)
        if row["mean_vx"] == "":
            seen_empty = True
            if not math.isnan(fvel[k][0]):
                fail(f"fields.vti velocity[{k}] should be NaN where fields.csv is empty")
        else:
            close(fvel[k][0], float(row["mean_vx"]), f"fields.vti vx[{k}]")
            close(fvel[k][1], float(row["mean_vy"]), f"fields.vti vy[{k}]")
    print(
        f"check_exports: OK: {n} grains, {want} frames (vtp, pvd, xyz), obstacle outline, "
        f"{len(frows)} field bins{' (some empty)' if seen_empty else ''} read back by VTK "
        f"{vtk.vtkVersion.GetVTKVersion()} and ASE {ase.__version__}"
    )


if __name__ == "__main__":
    main(sys.argv[1])
