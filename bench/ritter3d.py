#!/usr/bin/python3
"""Analysis of the 3D Ritter dam break (bench/cases/85_ritter3d.sh).

Reads the runs RUNS/NAME (case.ini, particles.log, run.log, run.load, run/) given by
--runs-list NAME:DX and writes to OUT:
  ritter3d.csv          one row per dx and time: cost, speed, the depth errors
  ritter3d_profile.png  the flood grids' depth along the channel against Ritter's profile
  ritter3d.md           the section of docs/benchmarks.md

Definitions (per run and compared time t):
  depth h(x): the flood grids' series depth (run/grids.h5, the water volume in the column over
      the cell area) at time t, averaged over the grid rows --rows (the rows whose cells lie
      wholly between the side walls), at the cell centres x along the channel;
  h0: the depth the water present has at rest in the reservoir, the particles' volume (sum of
      m/rho in the first snapshot) over the reservoir's plan area between the walls (--width x
      --length); spate-particles leaves no particle closer than dx/2 to a wall, and where the
      lattice falls exactly dx/2 from one the rounding drops that row, so h0 is below the case's
      level (reported beside it);
  Ritter's depth: h0 h_over_h0(xi), xi = (x - x_dam) / (t sqrt(g h0)), linearly interpolated in
      data/reference/ritter_dry_dambreak_selfsimilar.csv (the closed form tabulated every 0.125);
  compared cells: xi >= -1 (the rarefaction and the front; the reservoir behind the rarefaction
      head is trivially h0) where the reference or the simulated depth is above dx/4;
  RMS error: sqrt(mean((h - h_ref)^2)) / h0 over the compared cells; "below dx": how many of
      them have a reference depth below dx;
  against the level: the same RMS against Ritter's profile for h0 = the case's level (--h0);
  top-particle depth: for comparison, the old rule (the highest particle in the column, z + dx/2,
      over the same rows, from the snapshot at t) scored the same way;
  total: the RMS over the compared cells of all the times.
The criterion of the case: an RMS error within 10 % of h0."""
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

TIMES = (0.6, 0.8, 1.0)
LIMIT = 0.10


def grid_profiles(run_dir, rows):
    """(x centres (map), {t: mean depth over rows}) from run/grids.h5's series."""
    with h5py.File(os.path.join(run_dir, "grids.h5"), "r") as f:
        g = f["grids"]
        gt = g.attrs["geotransform"]
        times = g["series/time"][:]
        depth = g["series/depth"]
        out = {}
        for t in TIMES:
            k = int(np.argmin(np.abs(times - t)))
            if abs(times[k] - t) > 1e-6:
                raise RuntimeError(f"{run_dir}/grids.h5: no series time {t:g} s")
            out[t] = np.asarray(depth[k, rows[0]:rows[1] + 1, :], float).mean(axis=0)
        nx = depth.shape[2]
    x = gt[0] + (np.arange(nx) + 0.5) * gt[1]
    return x, out, gt


def top_profiles(run_dir, gt, rows, nx, dx):
    """{t: the old top-particle depth per column} from the snapshots at TIMES, over rows."""
    out = {}
    for path in bl.snapshot_files(run_dir):
        with h5py.File(path, "r") as f:
            t = float(f.attrs["time"])
            hit = [tt for tt in TIMES if abs(tt - t) < 1e-6]
            if not hit:
                continue
            o = f.attrs["origin"]
            p = f["particles"]
            X, Y, Z = p["x"][:] + o[0], p["y"][:] + o[1], p["z"][:] + o[2]
        col = np.floor((X - gt[0]) / gt[1]).astype(int)
        row = np.floor((Y - gt[3]) / gt[5]).astype(int)
        sel = (row >= rows[0]) & (row <= rows[1]) & (col >= 0) & (col < nx)
        tops = np.full((rows[1] - rows[0] + 1, nx), 0.0)
        for r, c, z in zip(row[sel], col[sel], Z[sel]):
            tops[r - rows[0], c] = max(tops[r - rows[0], c], z + 0.5 * dx)
        out[hit[0]] = tops.mean(axis=0)
    return out


def score(x, h, t, h0, dx, x_dam, ref):
    """(RMS / h0, compared cells, of them below dx, squared errors) of profile h at time t."""
    xi = (x - x_dam) / (t * math.sqrt(bl.G * h0))
    href = h0 * np.interp(xi, ref["xi"], ref["h_over_h0"], left=1.0, right=0.0)
    sel = (xi >= -1) & ((href > dx / 4) | (h > dx / 4))
    e2 = (h[sel] - href[sel]) ** 2
    rms = math.sqrt(float(e2.mean())) / h0 if sel.any() else math.nan
    return rms, int(sel.sum()), int((href[sel] < dx).sum()), e2, href


def water_depth(run_dir, area):
    """The first snapshot's particle volume (sum of m/rho) over area."""
    files = bl.snapshot_files(run_dir)
    if not files:
        raise RuntimeError(f"{run_dir}: no snapshot")
    with h5py.File(files[0], "r") as f:
        p = f["particles"]
        return float(np.sum(p["mass"][:] / p["rho"][:])) / area


def analyse_run(cdir, dx, args, ref, rows):
    run = os.path.join(cdir, "run")
    summ = bl.read_summary(run)
    if summ is None:
        raise RuntimeError("no run/summary.txt (a stage or the solver failed)")
    h0 = water_depth(run, args.width * args.length)
    x, prof, gt = grid_profiles(run, rows)
    tops = top_profiles(run, gt, rows, len(x), dx)
    base = dict(dx=dx, h0=h0, **bl.summary_row(summ), **bl.load_row(cdir, "run"))
    out, all2, all2_top, all2_lv = [], [], [], []
    for t in TIMES:
        rms, n, below, e2, href = score(x, prof[t], t, h0, dx, args.dam_x, ref)
        row = dict(base, t=t, rms_over_h0=rms, cells=n, cells_below_dx=below,
                   rms_over_level=score(x, prof[t], t, args.h0, dx, args.dam_x, ref)[0])
        all2.append(e2)
        all2_lv.append(score(x, prof[t], t, args.h0, dx, args.dam_x, ref)[3])
        if t in tops:
            rt, _, _, e2t, _ = score(x, tops[t], t, h0, dx, args.dam_x, ref)
            row["rms_top_particle_over_h0"] = rt
            all2_top.append(e2t)
        out.append(row)
    tot = math.sqrt(float(np.concatenate(all2).mean())) / h0
    tot_top = (math.sqrt(float(np.concatenate(all2_top).mean())) / h0
               if all2_top else math.nan)
    tot_lv = math.sqrt(float(np.concatenate(all2_lv).mean())) / args.h0
    out.append(dict(base, t="all", rms_over_h0=tot, rms_top_particle_over_h0=tot_top,
                    rms_over_level=tot_lv,
                    cells=sum(r["cells"] for r in out),
                    cells_below_dx=sum(r["cells_below_dx"] for r in out)))
    return out, (x, prof, tops, h0)


def plot(curves, args, ref, path):
    fig, axs = plt.subplots(len(TIMES), 1, figsize=(10, 2.6 * len(TIMES)), sharex=True)
    colors = bl.resolution_colors(len(curves))
    for ax, t in zip(axs, TIMES):
        xs = np.linspace(-2.0, 4.0, 600)
        for c, (dx, (x, prof, tops, h0)) in zip(colors, sorted(curves.items(), reverse=True)):
            xi = xs / (t * math.sqrt(bl.G * h0))
            ax.plot(xs, h0 * np.interp(xi, ref["xi"], ref["h_over_h0"], left=1, right=0), "-",
                    color=c, lw=2.5, alpha=0.35, label=f"Ritter, h0 = {h0:.4f} m (dx = {dx:g} m)")
            ax.plot(x - args.dam_x, prof[t], "-", color=c, lw=1, label=f"volume depth, dx = {dx:g} m")
            if t in tops:
                ax.plot(x - args.dam_x, tops[t], ":", color=c, lw=1,
                        label=f"top particle + dx/2, dx = {dx:g} m")
        ax.set_title(f"t = {t:g} s", fontsize=9)
        ax.set_ylabel("h (m)")
        ax.set_xlim(-2.1, 4.0)
        ax.grid(alpha=0.3)
        if t == TIMES[0]:
            ax.legend(fontsize=7)
    axs[-1].set_xlabel("x - x_dam (m)")
    bl.save_figure(fig, path, 100)


def markdown(rows, failed, args):
    F = bl.fmt
    md = ["## Ritter's dry-bed dam break in 3D (flood-grid depth on a flat terrain)\n"]
    md.append(
        f"A terrain study on a flat DEM (cells of 0.1 m): a channel 6.1 m long and 0.3 m wide, "
        f"walled by NODATA cells (free slip), the reservoir's first {args.length:g} m filled to "
        f"{args.h0:g} m and released at t = 0; every `[fluid]` and `[numerics]` key at its "
        "default (no bed roughness; a terrain study's numerics, SPHERA's field-scale set with "
        "`boundary_refresh = 0.1`). Ritter's h0 is the "
        "depth the particles' volume has at rest in the reservoir (its plan area between the "
        "walls): spate-particles keeps particles dx/2 or more from the walls, and drops the row "
        "that falls exactly dx/2 from one by rounding, so h0 is below the case's level (table). "
        "The depth is the flood grids' (`run/grids.h5`: the particle volume in the column "
        "over the cell area), averaged across the channel over the grid rows that lie wholly "
        "between the walls; Ritter's profile is `data/reference/ritter_dry_dambreak_selfsimilar.csv`. "
        "The RMS error (over h0) counts the cells from the rarefaction head (xi >= -1) where the "
        "reference or the simulated depth is above dx/4; \"below dx\" is how many of them have a "
        "reference depth below dx. For comparison, the old top-particle rule (z + dx/2 of the "
        "highest particle in the column, from the snapshots) is scored the same way. The criterion "
        f"is {LIMIT * 100:g} % of h0. Case files: `bench/results/runs/ritter3d/*/case.ini`.\n")
    md.append("| dx (m) | h0 (m) | particles | steps | wall (s) | particle-steps/s | t (s) "
              "| compared cells | below dx | RMS / h0, volume depth | RMS / h0, top particle "
              "| RMS / level, volume depth against Ritter for the level | others' load (cores) |")
    md.append("|---:" * 13 + "|")
    for r in rows:
        md.append(f"| {r['dx']:g} | {r['h0']:.4f} " + bl.cost_cells(r, ".3f")
                  + f"| {r['t']} | {r['cells']} "
                  f"| {r['cells_below_dx']} | {F(100 * r['rms_over_h0'], '.2f')} % "
                  f"| {F(100 * r.get('rms_top_particle_over_h0', math.nan), '.2f')} % "
                  f"| {F(100 * r['rms_over_level'], '.2f')} % | {F(r['other_cores'], '.2f')} |")
    for f in failed:
        md.append(f"\n**FAILED**: {f}")
    md.append("\n![Ritter 3D](img/ritter3d_profile.png)\n")
    return "\n".join(md) + "\n"


def main():
    ap = bl.case_arguments(res=False)
    ap.add_argument("--h0", type=float, required=True, help="the case's water level over the bed")
    ap.add_argument("--dam-x", type=float, required=True)
    ap.add_argument("--width", type=float, required=True, help="channel width between the walls")
    ap.add_argument("--length", type=float, required=True, help="reservoir length from its wall")
    ap.add_argument("--rows", required=True, help="first-last grid rows across the channel")
    ap.add_argument("--runs-list", nargs="+", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    ref, _ = bl.read_reference("ritter_dry_dambreak_selfsimilar.csv")
    rows_sel = tuple(int(s) for s in args.rows.split("-"))
    rows, failed, curves = [], [], {}
    for item in args.runs_list:
        name, dx = item.split(":")
        dx = float(dx)
        try:
            r, curve = analyse_run(os.path.join(args.runs, name), dx, args, ref, rows_sel)
        except Exception as e:  # noqa: BLE001
            failed.append(f"dx = {dx:g} m: {e}")
            continue
        rows += r
        curves[dx] = curve
    cols = ["dx", "h0", "t", "particles", "steps", "wall_s", "particle_steps_per_s", "threads", "cells",
            "cells_below_dx", "rms_over_h0", "rms_top_particle_over_h0", "rms_over_level",
            "other_cores"]
    bl.write_csv(os.path.join(args.out, "ritter3d.csv"), cols, rows)
    if curves:
        plot(curves, args, ref, os.path.join(args.out, "ritter3d_profile.png"))
    with open(os.path.join(args.out, "ritter3d.md"), "w") as f:
        f.write(markdown(rows, failed, args))
    for r in rows:
        print(f"ritter3d: dx {r['dx']:g} m, h0 {r['h0']:.4f} m, t {r['t']}: RMS {100 * r['rms_over_h0']:.2f} % of h0 "
              f"over {r['cells']} cells ({r['cells_below_dx']} below dx); top particle "
              f"{100 * r.get('rms_top_particle_over_h0', math.nan):.2f} %; against the level "
              f"{100 * r['rms_over_level']:.2f} %")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
