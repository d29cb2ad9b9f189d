#!/usr/bin/python3
"""Analysis of the 3D dam break on a box (SPHERIC Test 2 geometry, bench/cases/50_dambreak3d.sh).

Reads the runs RUNS/wdxN/run (dx = 1/N m) and writes to OUT:
  dambreak3d.csv                 one row per resolution: cost, speed, pressure peaks
  dambreak3d_series_wdxN.csv     per snapshot: t, p at the 5 probes (Pa), h at the 4 gauges (m)
  dambreak3d_pressure.png        probe pressures against t, resolutions overlaid
  dambreak3d_levels.png          water levels against t, resolutions overlaid
  dambreak3d.md                  the section of docs/benchmarks.md

Probes and gauges: bench/probes.py. The pressure probes are points ON the box faces: four on the
face x = 0.8245 (the face towards the reservoir, which the surge hits), y = 0.5, z = 0.021,
0.061, 0.101, 0.141 m, and one on the top, (0.7440, 0.5, 0.161); Shepard-normalised SPH pressure
over the particles within 2h of the point. Gauges at x = 0.496, 0.992, 1.488, 2.638 m, y = 0.5."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402
import probes as pr  # noqa: E402

X_FRONT = 0.8245  # the obstacle face towards the water
BOX = (0.6635, 0.2985, 0.0, 0.8245, 0.7015, 0.161)
PROBES = [("P1", (X_FRONT, 0.5, 0.021)), ("P2", (X_FRONT, 0.5, 0.061)),
          ("P3", (X_FRONT, 0.5, 0.101)), ("P4", (X_FRONT, 0.5, 0.141)),
          ("P_top", (0.7440, 0.5, 0.161))]
GAUGES = [("H1", 0.496), ("H2", 0.992), ("H3", 1.488), ("H4", 2.638)]
TANK = (3.22, 1.0, 1.0)


def series(run_dir, dx, h):
    pts = np.array([p for _, p in PROBES])
    gs = [(x, 0.5) for _, x in GAUGES]

    def one(t, f):
        pos = pr.positions(f, 3)
        p, wet = pr.shepard_pressure(pos, f, pts, h)
        lv = pr.water_level(pos, gs, dx)
        x, y, z = f["x"], f["y"], f["z"]
        inside_box = ((x > BOX[0] + 1e-9) & (x < BOX[3] - 1e-9) & (y > BOX[1] + 1e-9)
                      & (y < BOX[4] - 1e-9) & (z < BOX[5] - 1e-9))
        out = ((x < -1e-9) | (x > TANK[0] + 1e-9) | (y < -1e-9) | (y > TANK[1] + 1e-9)
               | (z < -1e-9))
        return np.concatenate([p, wet, lv, [float(inside_box.sum()), float(out.sum()),
                                            float(z.max())]])

    t, v = bl.snapshot_array(run_dir, one)
    n, m = len(PROBES), len(GAUGES)
    return {"t": t, "p": v[:, :n], "wet": v[:, n:2 * n], "level": v[:, 2 * n:2 * n + m],
            "in_box": v[:, -3], "escaped": v[:, -2], "zmax": v[:, -1]}


def block_of(case_dir):
    """(x0, z1) of the water block in the case file (the bench sizes it to whole particles)."""
    try:
        with open(os.path.join(case_dir, "case.ini")) as f:
            sec = None
            for line in f:
                line = line.split(";")[0].strip()
                if line.startswith("["):
                    sec = line
                elif sec == "[block:water]" and line.startswith("box"):
                    v = [float(s) for s in line.split("=", 1)[1].split()]
                    return v[0], v[5]
    except (OSError, ValueError, IndexError):
        pass
    return math.nan, math.nan


def main():
    ap = bl.case_arguments()
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--output-interval", type=float, required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    failed, rows, curves = [], [], {}

    for n in args.res:
        dx = 1.0 / n
        cdir = os.path.join(args.runs, f"wdx{n}")
        run = os.path.join(cdir, "run")
        x0, z1 = block_of(cdir)
        row = {"W_over_dx": n, "dx": dx, "status": "FAILED", "water_length": TANK[0] - x0,
               "water_depth": z1}
        try:
            summ, info, h = pr.run_inputs(cdir, dx)
            s = series(run, dx, h)
        except Exception as e:  # noqa: BLE001
            failed.append(f"W/dx = {n}: {e}")
            rows.append(row)
            continue
        curves[n] = s
        t = s["t"]
        with open(os.path.join(args.out, f"dambreak3d_series_wdx{n}.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t"] + [f"p_{k}_Pa" for k, _ in PROBES] + [f"h_{k}_m" for k, _ in GAUGES])
            for i in range(len(t)):
                w.writerow([f"{t[i]:.6g}"] + [f"{v:.6g}" for v in s["p"][i]]
                           + [f"{v:.6g}" for v in s["level"][i]])
        row.update(status="ok", **bl.summary_row(summ), t_end=summ.get("t", math.nan),
                   c0=info["c0"], h=h, snapshots=len(t),
                   reflections=summ.get("reflections", math.nan),
                   in_box_max=int(s["in_box"].max()), escaped_max=int(s["escaped"].max()),
                   zmax=float(s["zmax"].max()))
        wet = np.nonzero(s["wet"][:, 0] > 0.05)[0]
        row["t_arrival_P1"] = float(t[wet[0]]) if len(wet) else math.nan
        for k, (name, _) in enumerate(PROBES):
            tp, vp = pr.first_peak(t, s["p"][:, k])
            row[f"peak_{name}_Pa"] = vp
            row[f"t_peak_{name}"] = tp
        for k, (name, _) in enumerate(GAUGES):
            tp, vp = pr.first_peak(t, s["level"][:, k])
            row[f"max_{name}_m"] = vp
            row[f"t_max_{name}"] = tp
        row.update(bl.load_row(cdir, "run"))
        rows.append(row)

    cols = ["W_over_dx", "dx", "h", "status", "water_length", "water_depth", "particles",
            "t_end", "snapshots", "steps", "wall_s", "particle_steps_per_s",
            "pair_interactions_per_s", "threads", "c0", "t_arrival_P1"] + \
        [f"{p}{k}" for k, _ in PROBES for p in ("peak_", "t_peak_")] + \
        [f"{p}{k}" for k, _ in GAUGES for p in ("max_", "t_max_")] + \
        ["reflections", "in_box_max", "escaped_max", "zmax", "other_cores", "attempts"]
    # the Pa / m suffixes of the peak columns
    cols = [c + ("_Pa" if c.startswith("peak_") else "_m" if c.startswith("max_") else "")
            for c in cols]
    bl.write_csv(os.path.join(args.out, "dambreak3d.csv"), cols, rows)

    # --- plots ----------------------------------------------------------------------------------
    colors = bl.resolution_colors(len(args.res))

    def series_of(key):
        """draw(ax, k) for stacked_panels: column k of curves[n][key] against t per resolution"""
        def draw(ax, k):
            for c, n, s in bl.with_curves(colors, args.res, curves):
                ax.plot(s["t"], s[key][:, k], "-", color=c, lw=1, label=f"dx = 1/{n} m")
        return draw

    bl.stacked_panels(
        os.path.join(args.out, "dambreak3d_pressure.png"),
        [f"{name}: box {'front face' if name != 'P_top' else 'top'}, "
         f"(x, y, z) = ({p[0]:g}, {p[1]:g}, {p[2]:g}) m" for name, p in PROBES],
        "t (s)", "p (Pa)", 2.3, series_of("p"))
    bl.stacked_panels(
        os.path.join(args.out, "dambreak3d_levels.png"),
        [f"{name}: water level at x = {x:g} m, y = 0.5 m" for name, x in GAUGES],
        "t (s)", "h (m)", 2.3, series_of("level"))

    # --- Markdown section -----------------------------------------------------------------------
    F = bl.fmt
    ok = [r for r in rows if r["status"] == "ok"]
    md = ["## 3D dam break on a box (SPHERIC Test 2 geometry)\n"]
    c0s = sorted({round(r["c0"], 3) for r in ok if math.isfinite(r["c0"])})
    md.append(
        "Tank 3.22 x 1.0 x 1.0 m (closed: a roof at z = 1 m, so that the run-up jet on the x = 0 wall cannot go over it; free-slip SA-SPH walls); water against the x = 3.22 m "
        "wall, nominally 1.228 m long (x = 1.992-3.22 m), 0.55 m deep, full width; box obstacle "
        "0.161 x 0.403 x 0.161 m at x = 0.6635-0.8245, y = 0.2985-0.7015, standing on the bed (a "
        "closed box wall open at its bottom). dx = 1/N m with N = W/dx (W = 1 m, the tank width). "
        "The particle lattice cannot fit 1.228 x 0.55 m exactly at these dx, so the block is "
        "sized to whole particles against the x = 3.22 wall: "
        + "; ".join(f"N = {r['W_over_dx']}: {r['water_length']:.4f} m long, "
                    f"{r['water_depth']:.4f} m deep" for r in rows)
        + f". Every `[fluid]` and `[numerics]` key at its default (c0 = auto = "
        f"{', '.join(F(c, '.4g') for c in c0s)} m/s). Run to t = {args.t_end:g} s, a snapshot "
        f"every {args.output_interval * 1000:g} ms. Case files: "
        "`bench/results/runs/dambreak3d/*/case.ini`.\n")
    md.append(
        "**Pressure probes**: Shepard-normalised SPH interpolation (`bench/probes.py`) at points "
        "on the box faces: P1-P4 on the face x = 0.8245 m (the face towards the reservoir, which "
        "the surge hits; the face at x = 0.6635 is in its lee), y = 0.5 m, z = 0.021, 0.061, "
        "0.101, 0.141 m; P_top on the top face at (0.7440, 0.5, 0.161) m. With 2h = 2.6 dx "
        f"({', '.join(f'{2.6 / r * 1000:.0f} mm at N = {r}' for r in args.res)}) the four "
        "front-face probes, 40 mm apart, share particles: at these coarse resolutions they are "
        "not independent. **Water-level gauges** H1-H4 at x = 0.496, 0.992, 1.488, 2.638 m, "
        "y = 0.5 m: top of the water column connected to the bed within dx of the gauge "
        f"(horizontally): particles taken upwards from the bed while each is within {pr.GAP_DX:g} dx "
        "of the one below, plus dx/2 (spray, a jet flying over the gauge or water running along "
        "a roof does not count; water over an air cavity does not either).\n")
    md.append(
        "**No experimental data**: there is no SPHERIC Test 2 (Kleefsman et al. 2005) data file in "
        "`data/reference/` (the validation data copied into the repository), so the series are "
        "plotted without the measurements; only the convergence across resolutions can be "
        "judged here.\n")
    md.append("### Measured\n")
    md.append("| N = W/dx | particles | steps | wall (s) | particle-steps/s "
              "| pair interactions/s | surge at P1, t (s) "
              + "".join(f"| peak {k} (Pa) " for k, _ in PROBES)
              + "| others' load (cores) |")
    md.append("|---:" * (8 + len(PROBES)) + "|")
    for r in rows:
        if r["status"] != "ok":
            md.append(bl.failed_row(r['W_over_dx'], 6 + len(PROBES)))
            continue
        md.append(
            f"| {r['W_over_dx']} " + bl.cost_cells(r, ".3f")
            + f"| {r['pair_interactions_per_s'] / 1e6:.1f} M "
            f"| {F(r['t_arrival_P1'], '.3f')} "
            + "".join(f"| {F(r[f'peak_{k}_Pa'], '.0f')} (t {F(r[f't_peak_{k}'], '.3f')}) "
                      for k, _ in PROBES)
            + f"| {bl.load_cell(r)} |")
    md.append("")
    md.append("| N = W/dx " + "".join(f"| max {k} (m) " for k, _ in GAUGES) + "|")
    md.append("|---:" * (1 + len(GAUGES)) + "|")
    for r in ok:
        md.append(f"| {r['W_over_dx']} "
                  + "".join(f"| {F(r[f'max_{k}_m'], '.3f')} (t {F(r[f't_max_{k}'], '.2f')}) "
                            for k, _ in GAUGES) + "|")
    md.append("")
    md.append(
        "Peaks are the largest snapshot value over the run (snapshots every "
        f"{args.output_interval * 1000:g} ms: a narrower impact spike is under-sampled). "
        "'Surge at P1': the first snapshot with fluid in the support of P1. "
        "Fluid particles found inside the obstacle at any snapshot: "
        + ", ".join(f"N = {r['W_over_dx']}: {r['in_box_max']}" for r in ok)
        + "; outside the tank: "
        + ", ".join(f"N = {r['W_over_dx']}: {r['escaped_max']}" for r in ok)
        + "; wall reflections (solver count): "
        + ", ".join(f"N = {r['W_over_dx']}: {F(r['reflections'], '.0f')}" for r in ok)
        + "; highest particle: "
        + ", ".join(f"{r['zmax']:.2f} m (N = {r['W_over_dx']})" for r in ok) + ".\n")
    md.append("![pressure probes](img/dambreak3d_pressure.png)\n")
    md.append("![water-level gauges](img/dambreak3d_levels.png)\n")
    md.append("CSV: `bench/results/dambreak3d.csv` (one row per resolution), "
              "`dambreak3d_series_wdx*.csv` (probes in Pa and gauges in m per snapshot).\n")
    bl.write_section(args.out, "dambreak3d", md, failed)

    for r in ok:
        print(f"dambreak3d: W/dx = {r['W_over_dx']}: {bl.cost_text(r, '.3f')}; peaks P1 {r['peak_P1_Pa']:.0f} Pa at t = {r['t_peak_P1']:.3f} s, "
              f"P_top {r['peak_P_top_Pa']:.0f} Pa")
    return bl.exit_status("dambreak3d", failed)


if __name__ == "__main__":
    sys.exit(main())
