#!/usr/bin/python3
"""Analysis of the 2D Lobovsky et al. 2014 dam-break benchmark (bench/cases/40_lobovsky2d.sh).

Reads the runs RUNS/hdxN/run (H/dx = N) and writes to OUT:
  lobovsky2d.csv                 one row per resolution: cost, speed, pressure peaks
  lobovsky2d_series_hdxN.csv     per snapshot: t, T, p/(rho0 g H) at the 4 probes (at the wall and
                                 h inside the fluid), h/H at the 4 gauges
  lobovsky2d_pressure.png        p/(rho0 g H) against T per probe, resolutions overlaid
  lobovsky2d_levels.png          h/H against T per gauge, resolutions overlaid
  lobovsky2d.md                  the section of docs/benchmarks.md

Probes and gauges: bench/probes.py (Shepard-normalised SPH pressure over the particles within 2h
of the probe point; water level = the highest non-isolated particle within dx of the gauge, plus
dx/2). The primary probe point is ON the downstream wall (x = 1.61 m) at the sensor height; a
second value, h inside the fluid (x = 1.61 - h), is kept for comparison."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402
import probes as pr  # noqa: E402

H = 0.3  # water column height (m), as the case file writes it
L_COL = 0.6
X_WALL = 1.61
RHO0 = 1000.0  # the default [fluid] rho0
PROBE_Z = (0.003, 0.015, 0.030, 0.080)  # m above the bed, on the downstream wall
GAUGE_X = (0.300, 0.865, 1.114, 1.3625)
TS = math.sqrt(bl.G / H)  # T = t * TS
PS = RHO0 * bl.G * H  # p scale


def series(run_dir, dx, h):
    wall_pts = np.array([[X_WALL, z] for z in PROBE_Z])
    in_pts = np.array([[X_WALL - h, z] for z in PROBE_Z])

    def one(t, f):
        pos = pr.positions(f, 2)
        pw, ww = pr.shepard_pressure(pos, f, wall_pts, h)
        pi, _ = pr.shepard_pressure(pos, f, in_pts, h)
        lv = pr.water_level(pos, [(x,) for x in GAUGE_X], dx)
        out = (f["x"] < -1e-9) | (f["x"] > X_WALL + 1e-9) | (f["y"] < -1e-9)
        return np.concatenate([pw, pi, ww, lv, [float(out.sum()), float(f["y"].max())]])

    t, v = bl.snapshot_array(run_dir, one)
    n = len(PROBE_Z)
    return {"t": t, "p_wall": v[:, :n], "p_in": v[:, n:2 * n], "wet": v[:, 2 * n:3 * n],
            "level": v[:, 3 * n:3 * n + len(GAUGE_X)], "escaped": v[:, -2], "ymax": v[:, -1]}


def zlab(z):
    return f"{1000 * z:g} mm"


def main():
    ap = bl.case_arguments()
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--output-interval", type=float, required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    failed, rows, curves = [], [], {}

    for hdx in args.res:
        dx = H / hdx
        cdir = os.path.join(args.runs, f"hdx{hdx}")
        run = os.path.join(cdir, "run")
        row = {"H_over_dx": hdx, "dx": dx, "status": "FAILED"}
        try:
            summ, info, h = pr.run_inputs(cdir, dx)
            s = series(run, dx, h)
        except Exception as e:  # noqa: BLE001
            failed.append(f"H/dx = {hdx}: {e}")
            rows.append(row)
            continue
        curves[hdx] = s
        t = s["t"]
        T = t * TS
        with open(os.path.join(args.out, f"lobovsky2d_series_hdx{hdx}.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "T"] + [f"p_wall_{1000 * z:g}mm" for z in PROBE_Z]
                       + [f"p_in_{1000 * z:g}mm" for z in PROBE_Z]
                       + [f"h_x{x:g}" for x in GAUGE_X])
            for i in range(len(t)):
                w.writerow([f"{t[i]:.6g}", f"{T[i]:.6g}"]
                           + [f"{v / PS:.6g}" for v in s["p_wall"][i]]
                           + [f"{v / PS:.6g}" for v in s["p_in"][i]]
                           + [f"{v / H:.6g}" for v in s["level"][i]])
        row.update(status="ok", **bl.summary_row(summ), t_end=summ.get("t", math.nan),
                   c0=info["c0"], h=h, snapshots=len(t),
                   reflections=summ.get("reflections", math.nan),
                   escaped_max=int(s["escaped"].max()), ymax=float(s["ymax"].max()))
        for k, z in enumerate(PROBE_Z):
            tp, vp = pr.first_peak(T, s["p_wall"][:, k] / PS)
            row[f"peak_p_{1000 * z:g}mm"] = vp
            row[f"T_peak_{1000 * z:g}mm"] = tp
            tp, vp = pr.first_peak(T, s["p_in"][:, k] / PS)
            row[f"peak_p_in_{1000 * z:g}mm"] = vp
            row[f"T_peak_in_{1000 * z:g}mm"] = tp
        # arrival of the front at the downstream wall: first snapshot with a wet 3 mm probe
        wet = np.nonzero(s["wet"][:, 0] > 0.05)[0]
        row["T_arrival"] = float(T[wet[0]]) if len(wet) else math.nan
        # the pressure peak's width: snapshots above half the peak around it (3 mm probe)
        pk = int(np.argmax(s["p_wall"][:, 0]))
        half = s["p_wall"][:, 0] >= 0.5 * s["p_wall"][pk, 0]
        a = pk
        while a > 0 and half[a - 1]:
            a -= 1
        b = pk
        while b < len(half) - 1 and half[b + 1]:
            b += 1
        row["peak_width_snapshots"] = b - a + 1
        row.update(bl.load_row(cdir, "run"))
        rows.append(row)

    cols = ["H_over_dx", "dx", "h", "status", "particles", "t_end", "snapshots", "steps",
            "wall_s", "particle_steps_per_s", "pair_interactions_per_s", "threads", "c0",
            "T_arrival"] + \
        [f"{p}_{1000 * z:g}mm" for z in PROBE_Z for p in ("peak_p", "T_peak", "peak_p_in",
                                                           "T_peak_in")] + \
        ["peak_width_snapshots", "reflections", "escaped_max", "ymax", "other_cores", "attempts"]
    bl.write_csv(os.path.join(args.out, "lobovsky2d.csv"), cols, rows)

    # --- plots ----------------------------------------------------------------------------------
    colors = bl.resolution_colors(len(args.res))

    def pressures(ax, k):
        for c, hdx, s in bl.with_curves(colors, args.res, curves):
            ax.plot(s["t"] * TS, s["p_wall"][:, k] / PS, "-", color=c, lw=1,
                    label=f"H/dx = {hdx}, at the wall")
            ax.plot(s["t"] * TS, s["p_in"][:, k] / PS, ":", color=c, lw=0.8,
                    label=f"H/dx = {hdx}, h inside")

    bl.stacked_panels(
        os.path.join(args.out, "lobovsky2d_pressure.png"),
        [f"pressure probe on the downstream wall, {zlab(z)} above the bed" for z in PROBE_Z],
        r"$T = t\,\sqrt{g/H}$", r"$p/(\rho_0 g H)$", 2.6, pressures, legend_ncol=2)

    # zoom on the first impact (all probes, at the wall)
    arr = [r["T_arrival"] for r in rows if r["status"] == "ok" and math.isfinite(r["T_arrival"])]
    if arr:
        t0 = min(arr) - 0.15
        fig, axs = plt.subplots(1, len(PROBE_Z), figsize=(14, 3.8), sharey=True)
        for k, (ax, z) in enumerate(zip(axs, PROBE_Z)):
            for c, hdx, s in bl.with_curves(colors, args.res, curves):
                ax.plot(s["t"] * TS, s["p_wall"][:, k] / PS, ".-", color=c, lw=1, ms=3,
                        label=f"H/dx = {hdx}")
            ax.set_xlim(t0, t0 + 1.2)
            ax.set_title(f"impact, probe {zlab(z)} (at the wall)", fontsize=9)
            ax.set_xlabel(r"$T = t\,\sqrt{g/H}$")
            ax.grid(alpha=0.3)
        axs[0].set_ylabel(r"$p/(\rho_0 g H)$")
        axs[0].legend(fontsize=7)
        bl.save_figure(fig, os.path.join(args.out, "lobovsky2d_impact.png"), 100)

    def levels(ax, k):
        for c, hdx, s in bl.with_curves(colors, args.res, curves):
            ax.plot(s["t"] * TS, s["level"][:, k] / H, "-", color=c, lw=1, label=f"H/dx = {hdx}")

    bl.stacked_panels(os.path.join(args.out, "lobovsky2d_levels.png"),
                      [f"water-level gauge at x = {x:g} m" for x in GAUGE_X],
                      r"$T = t\,\sqrt{g/H}$", "h/H", 2.4, levels)

    # --- Markdown section -----------------------------------------------------------------------
    F = bl.fmt
    ok = [r for r in rows if r["status"] == "ok"]
    md = ["## Lobovsky et al. 2014 dam break in 2D (pressure on the downstream wall)\n"]
    c0s = sorted({round(r["c0"], 3) for r in ok if math.isfinite(r["c0"])})
    md.append(
        f"Tank {X_WALL} m long and 0.6 m high (open top, free-slip SA-SPH walls), water column "
        f"{L_COL} m long and H = {H} m high against the upstream (left) wall, dry bed; every "
        "`[fluid]` and `[numerics]` key at its default (cubic B-spline, h = 1.3 dx, leapfrog, "
        f"CFL 0.2, alpha 0.02, linear EOS, c0 = auto = {', '.join(F(c, '.4g') for c in c0s)} m/s). "
        f"Run to t = {args.t_end:g} s (T = t sqrt(g/H) = {args.t_end * TS:.2f}), a snapshot every "
        f"{args.output_interval * 1000:g} ms (dT = {args.output_interval * TS:.4f}); the probes "
        "and gauges are read from the snapshots. Case files: "
        "`bench/results/runs/lobovsky2d/*/case.ini`.\n")
    md.append(
        "**Pressure probes** at 3, 15, 30 and 80 mm above the bed on the downstream wall "
        f"(x = {X_WALL} m): Shepard-normalised SPH interpolation of the particle pressures, "
        "sum_j p_j W_ij V_j / sum_j W_ij V_j over the particles within 2h of the probe point "
        "(`bench/probes.py`). The probe point is **on the wall** (x = 1.61 m; only the fluid half "
        "of the support holds particles, the normalisation accounts for it); the dotted curves "
        "evaluate it h inside the fluid (x = 1.61 - h) instead. With 2h = 2.6 dx "
        f"({', '.join(f'{2.6 * H / r * 1000:.0f} mm at H/dx = {r}' for r in args.res)}), the "
        "3, 15 and 30 mm probes overlap at the coarse resolutions: they are not independent "
        "measurements there. **Water-level gauges** at x = 0.300, 0.865, 1.114 and 1.3625 m: the "
        "top of the water column connected to the bed within dx of the gauge "
        f"(horizontally): particles taken upwards from the bed while each is within {pr.GAP_DX:g} dx "
        "of the one below, plus dx/2 (spray, a jet flying over the gauge or water running along "
        "a roof does not count; water over an air cavity does not either). Units: T = t sqrt(g/H), p/(rho0 g H), h/H.\n")
    md.append(
        "**No experimental data**: there is no Lobovsky et al. (2014) data file in "
        "`data/reference/` (the validation data copied into the repository), so the series are "
        "plotted without the measurements and only the convergence across resolutions can be "
        "judged here; the published peak values (Lobovsky et al. 2014, J. Fluids Struct. 48) are "
        "not quoted.\n")
    md.append("### Measured\n")
    md.append("| H/dx | particles | steps | wall (s) | particle-steps/s | front at wall, T "
              "| peak p/(rho0 g H) at 3 mm (wall) | its T | 3 mm, h inside | its T "
              "| peak at 15 mm | at 30 mm | at 80 mm | others' load (cores) |")
    md.append("|---:" * 14 + "|")
    for r in rows:
        if r["status"] != "ok":
            md.append(bl.failed_row(r['H_over_dx'], 12))
            continue
        md.append(
            f"| {r['H_over_dx']} " + bl.cost_cells(r) + f"| {F(r['T_arrival'], '.3f')} "
            f"| {F(r['peak_p_3mm'], '.3f')} | {F(r['T_peak_3mm'], '.3f')} "
            f"| {F(r['peak_p_in_3mm'], '.3f')} | {F(r['T_peak_in_3mm'], '.3f')} "
            f"| {F(r['peak_p_15mm'], '.3f')} (T {F(r['T_peak_15mm'], '.2f')}) "
            f"| {F(r['peak_p_30mm'], '.3f')} (T {F(r['T_peak_30mm'], '.2f')}) "
            f"| {F(r['peak_p_80mm'], '.3f')} (T {F(r['T_peak_80mm'], '.2f')}) "
            f"| {bl.load_cell(r)} |")
    md.append("")
    md.append(
        "Peaks are the largest snapshot value over the whole run (snapshots every "
        f"{args.output_interval * 1000:g} ms, so a peak narrower than that is under-sampled; the "
        "CSV gives the number of snapshots above half the 3 mm peak: "
        + ", ".join(f"H/dx = {r['H_over_dx']}: {r['peak_width_snapshots']}" for r in ok)
        + "). 'Front at wall' is the first snapshot where the 3 mm probe has fluid in its "
        "support. The 3 mm peak of weakly compressible SPH is noisy (acoustic waves at c0 "
        "bounce in the tank): compare resolutions with that in mind.\n")
    esc = [r for r in ok if r["escaped_max"] > 0]
    md.append(
        "Particles outside the tank (x < 0, x > 1.61 or below the bed) at any snapshot: "
        + (", ".join(f"H/dx = {r['H_over_dx']}: {r['escaped_max']}" for r in esc) if esc
           else "none") + "; highest particle over the run: "
        + ", ".join(f"{r['ymax']:.3f} m (H/dx = {r['H_over_dx']})" for r in ok)
        + " (the walls end at 0.6 m).\n")
    md.append("![pressure probes](img/lobovsky2d_pressure.png)\n")
    md.append("![first impact, zoom (dots: the snapshots)](img/lobovsky2d_impact.png)\n")
    md.append("![water-level gauges](img/lobovsky2d_levels.png)\n")
    md.append("CSV: `bench/results/lobovsky2d.csv` (one row per resolution), "
              "`lobovsky2d_series_hdx*.csv` (probes and gauges per snapshot).\n")
    bl.write_section(args.out, "lobovsky2d", md, failed)

    for r in ok:
        print(f"lobovsky2d: H/dx = {r['H_over_dx']}: {bl.cost_text(r)}; peak p/(rho g H) at 3 mm {r['peak_p_3mm']:.3f} at T = "
              f"{r['T_peak_3mm']:.3f} (h inside: {r['peak_p_in_3mm']:.3f} at T = "
              f"{r['T_peak_in_3mm']:.3f})")
    return bl.exit_status("lobovsky2d", failed)


if __name__ == "__main__":
    sys.exit(main())
