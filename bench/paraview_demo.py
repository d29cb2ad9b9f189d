#!/usr/bin/pvpython
"""ParaView bench: a study's XDMF indexes (run/particles.xdmf, run/boundary.xdmf, spate-solve)
opened by real ParaView (Debian's paraview and python3-paraview, 5.11), bench/cases/
96_paraview_demo.sh. Runs under pvpython, not Debian's python3.

Reads --study (the demo's folder) and writes to OUT:
  paraview_demo.csv  one row per index: reader, timesteps, points, cells, arrays, bounds
  paraview_demo.md   the section of docs/benchmarks.md

Checks (each failure is named, and the script exits 1):
  - ParaView's XDMF Reader opens both indexes; the particles have one timestep per snapshot
    file, at every checked timestep (the first, the middle, the last) as many points as that
    snapshot holds (h5py) and the arrays velocity (3 components), p, rho, mass, id;
  - the boundary has one cell per face of boundary.h5 and the cell arrays group, slip, velocity;
  - the particles at t = 0 lie within the boundary's horizontal bounds (both in the local frame;
    later, water falling off the study area's open edge is outside them until it leaves);
  - the origin of both indexes' Information element is the origin attribute of the files, and a
    Transform by it puts the boundary at the map place (its bounds + origin, to 1e-6 m).
ParaView's Xdmf3 readers are tried too and their point counts reported (they do not read the
particles' separate X_Y_Z arrays: README)."""
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402
import h5py  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import Transform, Xdmf3ReaderS, XDMFReader  # noqa: E402


def arg(name, default=None):
    """The value after --NAME on the command line, or default."""
    a = sys.argv
    return a[a.index("--" + name) + 1] if "--" + name in a else default


def origin_of(xdmf):
    """The X Y Z of the index's <Information Name="origin" Value="X Y Z"/>, or None."""
    with open(xdmf) as f:
        m = re.search(r'<Information Name="origin" Value="([^"]*)"', f.read())
    return [float(v) for v in m.group(1).split()] if m else None


def arrays(data, point):
    """Name -> number of components of the point (or cell) arrays of a fetched dataset."""
    fd = data.GetPointData() if point else data.GetCellData()
    return {fd.GetArrayName(i): fd.GetArray(i).GetNumberOfComponents()
            for i in range(fd.GetNumberOfArrays())}


def check_particles(run, failed):
    """Opens run/particles.xdmf; returns (row, the particles' local bounds at t = 0)."""
    path = os.path.join(run, "particles.xdmf")
    snaps = sorted(f for f in os.listdir(run) if re.fullmatch(r"snap_\d{5}\.h5", f))
    t0 = time.time()
    r = XDMFReader(FileNames=[path])
    times = list(r.TimestepValues)
    if len(times) != len(snaps):
        failed.append(f"particles.xdmf: {len(times)} timesteps for {len(snaps)} snapshots")
    bounds, npts = None, []
    n = min(len(times), len(snaps))
    for k in sorted({0, n // 2, n - 1}) if n else []:
        r.UpdatePipeline(times[k])
        d = servermanager.Fetch(r)
        with h5py.File(os.path.join(run, snaps[k]), "r") as f:
            want = f["particles/x"].shape[0]
        npts.append(d.GetNumberOfPoints())
        if d.GetNumberOfPoints() != want:
            failed.append(f"particles.xdmf t = {times[k]:g} s: {d.GetNumberOfPoints()} points, "
                          f"{snaps[k]} holds {want}")
        got = arrays(d, True)
        for name, nc in (("velocity", 3), ("p", 1), ("rho", 1), ("mass", 1), ("id", 1)):
            if got.get(name) != nc:
                failed.append(f"particles.xdmf t = {times[k]:g} s: array {name} has "
                              f"{got.get(name, 'no')} components, want {nc}")
        if k == 0:
            bounds = d.GetBounds()
    s3 = Xdmf3ReaderS(FileName=path)
    s3.UpdatePipeline(times[0] if times else 0)
    xdmf3 = servermanager.Fetch(s3).GetNumberOfPoints()
    row = ["particles.xdmf", "XDMF Reader", len(times), "/".join(map(str, npts)), "",
           " ".join(sorted(got)) if n else "", f"{time.time() - t0:.2f}", xdmf3]
    return row, bounds


def check_boundary(study, run, pbounds, failed):
    """Opens run/boundary.xdmf and checks it against boundary.h5 and the particles' bounds."""
    path = os.path.join(run, "boundary.xdmf")
    with h5py.File(os.path.join(study, "boundary.h5"), "r") as f:
        nf = f["boundary/faces"].shape[0]
        origin = [float(v) for v in f.attrs["origin"]]
    t0 = time.time()
    r = XDMFReader(FileNames=[path])
    r.UpdatePipeline()
    d = servermanager.Fetch(r)
    if d.GetNumberOfCells() != nf:
        failed.append(f"boundary.xdmf: {d.GetNumberOfCells()} cells for {nf} faces of boundary.h5")
    got = arrays(d, False)
    for name, nc in (("group", 1), ("slip", 1), ("velocity", 3)):
        if got.get(name) != nc:
            failed.append(f"boundary.xdmf: cell array {name} has {got.get(name, 'no')} "
                          f"components, want {nc}")
    b = d.GetBounds()
    if pbounds and not (b[0] <= pbounds[0] and pbounds[1] <= b[1] and
                        b[2] <= pbounds[2] and pbounds[3] <= b[3]):
        failed.append(f"particles at t = 0 {pbounds[:4]} outside the boundary's x/y bounds {b[:4]}")
    for name in ("particles.xdmf", "boundary.xdmf"):
        o = origin_of(os.path.join(run, name))
        if o != origin:
            failed.append(f"{name}: origin {o}, boundary.h5 says {origin}")
    placed = Transform(Input=r)
    placed.Transform.Translate = origin
    placed.UpdatePipeline()
    pb = servermanager.Fetch(placed).GetBounds()
    want = [b[i] + origin[i // 2] for i in range(6)]
    if max(abs(pb[i] - want[i]) for i in range(6)) > 1e-6:
        failed.append(f"boundary placed at {pb}, want {want}")
    s3 = Xdmf3ReaderS(FileName=path)
    s3.UpdatePipeline()
    xdmf3 = servermanager.Fetch(s3).GetNumberOfPoints()
    row = ["boundary.xdmf", "XDMF Reader", 1, d.GetNumberOfPoints(), d.GetNumberOfCells(),
           " ".join(sorted(got)), f"{time.time() - t0:.2f}", xdmf3]
    return row, b, pb


def main():
    study, out = arg("study"), arg("out", "bench/results")
    run = os.path.join(study, "run")
    failed = []
    prow, pbounds = check_particles(run, failed)
    brow, b, pb = check_boundary(study, run, pbounds, failed)
    cols = ["index", "reader", "timesteps", "points", "cells", "arrays", "open_s",
            "xdmf3_points"]
    bl.write_csv(os.path.join(out, "paraview_demo.csv"), cols,
                 [dict(zip(cols, r)) for r in (prow, brow)])
    md = ["## ParaView: the demo's particles and frontiers (`paraview_demo`)", "",
          "bench/paraview_demo.py (pvpython, ParaView 5.11) opens the demo's `run/particles.xdmf` "
          "and `run/boundary.xdmf` with the XDMF Reader and checks them against the snapshot "
          "and boundary files (bench/cases/96_paraview_demo.sh).", "",
          "| index | timesteps | points (first/middle/last) | cells | arrays | open s | Xdmf3 reader points |",
          "|---|---:|---:|---:|---|---:|---:|"]
    for r in (prow, brow):
        md.append(f"| `{r[0]}` | {r[2]} | {r[3]} | {r[4]} | {r[5]} | {r[6]} | {r[7]} |")
    md += ["", f"Boundary bounds (local) x {b[0]:.1f} .. {b[1]:.1f}, y {b[2]:.1f} .. {b[3]:.1f}, "
           f"z {b[4]:.1f} .. {b[5]:.1f} m; placed on the map by the origin: x {pb[0]:.1f} .. "
           f"{pb[1]:.1f}, y {pb[2]:.1f} .. {pb[3]:.1f} m. The Xdmf3 readers give the particles "
           "no points (they do not read X_Y_Z geometry): the README names the XDMF Reader.", ""]
    bl.write_section(out, "paraview_demo", md, failed)
    return bl.exit_status("paraview_demo", failed)


if __name__ == "__main__":
    sys.exit(main())
