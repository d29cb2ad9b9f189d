#!/usr/bin/python3
"""Analysis of the plane jet on a flat plate (bench/cases/45_jetplate.sh).

Reads the runs RUNS/bdxN/run (B/dx = N) and writes to OUT:
  jetplate.csv                 one row per resolution: cost, speed, pressure and force errors
  jetplate_profile_bdxN.csv    the time-averaged wall pressure along the plate, with the reference
  jetplate_force_bdxN.csv      per snapshot: t, the force on the plate / (rho U^2 B), p(0)/p0,
                               particles and water volume in the domain
  jetplate_pressure.png        p/p0 against x/B, resolutions overlaid, with the reference
  jetplate_force.png           F/(rho U^2 B) against t, with the averaging window
  jetplate.md                  the section of docs/benchmarks.md

Wall pressure: as the Lobovsky bench reads its wall probes (bench/probes.py): the
Shepard-normalised SPH interpolation of the particle pressures at points ON the plate (y = 0),
sum_j p_j W_ij V_j / sum_j W_ij V_j over the particles within 2h, at every snapshot, then averaged
over the snapshots with t >= T_AVG (the steady part). Probe points every dx/2 from x = -0.105 to
0.105 m; a dry probe reads 0.
Reference: data/reference/jet_plate_free_streamline.csv (inviscid, weightless free-streamline
solution on an infinite plate; p(x) listed for x >= 0, symmetric), interpolated linearly at the
probe points' |x|.
Errors: RMS over the probe points of (p - p_ref), as % of p0 = rho U^2 / 2; the normal force
F = integral of p over the plate (trapezoid rule over the probes), per snapshot and its mean over
the window, against rho U^2 B (the jet's momentum flux; the reference's own integral over the
finite plate is printed too: 0.99995 rho U^2 B). Everything here reads measured outputs."""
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

B = 0.028  # jet width (m), as the case file writes it
U = 19.61  # jet speed (m/s)
RHO = 1000.0
X_PLATE = 0.105  # the plate spans -X_PLATE .. X_PLATE at y = 0
P0 = 0.5 * RHO * U * U  # stagnation pressure (Pa)
F0 = RHO * U * U * B  # the jet's momentum flux (N/m)
RMS_TARGET = 5.0  # % of p0, at the finest resolution
F_TARGET = 3.0  # % of rho U^2 B


def reference():
    ref, _ = bl.read_reference("jet_plate_free_streamline.csv")
    return ref["x_m"], ref["p_Pa"]


def series(run_dir, xs, h, dx):
    pts = np.column_stack([xs, np.zeros_like(xs)])
    pts_in = np.column_stack([xs, np.full_like(xs, h)])
    prev = {}

    def one(t, f):
        pos = pr.positions(f, 2)
        p, _ = pr.shepard_pressure(pos, f, pts, h)
        p_in, _ = pr.shepard_pressure(pos, f, pts_in, h)
        # the particles on the axis (|x| < dx): mean pressure of the first row (y < dx) and of
        # the next two (dx <= y < 3 dx)
        ax = np.abs(f["x"]) < dx
        r1 = ax & (f["y"] < dx)
        r23 = ax & (f["y"] >= dx) & (f["y"] < 3 * dx)
        row1 = float(f["p"][r1].mean()) if r1.any() else math.nan
        row23 = float(f["p"][r23].mean()) if r23.any() else math.nan
        # momentum budget since the last snapshot: the net vertical force of everything outside
        # the water on it (the plate, the inlet's piston) = (P_y now - P_y before - the momentum
        # the new particles brought in, at -U, + the momentum of the particles that left, at
        # their last snapshot's velocity) / the interval
        fb = math.nan
        py = f["mass"] * f["vy"]
        if prev:
            new = ~np.isin(f["id"], prev["id"])
            gone = ~np.isin(prev["id"], f["id"])
            fb = (py.sum() - prev["py"].sum() + U * f["mass"][new].sum()
                  + prev["py"][gone].sum()) / (t - prev["t"])
        prev.update(id=f["id"], py=py, t=t)
        return np.concatenate([p, p_in, [float(len(f["x"])), float(np.sum(f["mass"] / f["rho"])),
                                         row1, row23, fb]])

    t, v = bl.snapshot_array(run_dir, one)
    n = len(xs)
    return {"t": t, "p": v[:, :n], "p_in": v[:, n:2 * n], "n": v[:, 2 * n],
            "vol": v[:, 2 * n + 1], "row1": v[:, 2 * n + 2], "row23": v[:, 2 * n + 3],
            "f_budget": v[:, 2 * n + 4]}


def main():
    ap = bl.case_arguments()
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--t-avg", type=float, required=True)
    ap.add_argument("--output-interval", type=float, required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    xr, pr_ref = reference()
    f_ref_plate = None
    failed, rows, curves = [], [], {}

    for bdx in args.res:
        dx = B / bdx
        cdir = os.path.join(args.runs, f"bdx{bdx}")
        run = os.path.join(cdir, "run")
        row = {"B_over_dx": bdx, "dx": dx, "status": "FAILED"}
        npt = int(round(2 * X_PLATE / (dx / 2)))
        xs = np.linspace(-X_PLATE, X_PLATE, npt + 1)
        try:
            summ, info, h = pr.run_inputs(cdir, dx)
            s = series(run, xs, h, dx)
        except Exception as e:  # noqa: BLE001
            failed.append(f"B/dx = {bdx}: {e}")
            rows.append(row)
            continue
        t = s["t"]
        win = t >= args.t_avg - 1e-12
        if win.sum() < 2:
            failed.append(f"B/dx = {bdx}: fewer than 2 snapshots after t = {args.t_avg:g} s")
            rows.append(row)
            continue
        pref = np.interp(np.abs(xs), xr, pr_ref)
        if f_ref_plate is None:
            f_ref_plate = float(np.trapz(pref, xs))
        force = np.trapz(s["p"], xs, axis=1)
        pm = s["p"][win].mean(axis=0)
        psd = s["p"][win].std(axis=0)
        rms = 100.0 * float(np.sqrt(np.mean((pm - pref) ** 2))) / P0
        fm = float(force[win].mean())
        # the second half of the window alone: how steady the mean is
        w2 = t >= 0.5 * (args.t_avg + t[-1])
        fm2 = float(force[w2].mean()) if w2.sum() >= 2 else math.nan
        rms2 = (100.0 * float(np.sqrt(np.mean((s["p"][w2].mean(axis=0) - pref) ** 2))) / P0
                if w2.sum() >= 2 else math.nan)
        # the half-width where the averaged pressure falls to p0/2 (reference: x/B = 0.96)
        half = math.nan
        right = xs >= 0
        xp, pp = xs[right], pm[right] / P0
        below = np.nonzero(pp < 0.5)[0]
        if len(below) and below[0] > 0:
            k = below[0]
            half = float(np.interp(0.5, [pp[k], pp[k - 1]], [xp[k], xp[k - 1]])) / B
        # the same probe h inside the fluid (y = h), as the Lobovsky bench's second reading
        pm_in = s["p_in"][win].mean(axis=0)
        rms_in = 100.0 * float(np.sqrt(np.mean((pm_in - pref) ** 2))) / P0
        fm_in = float(np.trapz(pm_in, xs))
        curves[bdx] = {"xs": xs, "pm": pm, "psd": psd, "pm_in": pm_in, "t": t, "force": force}
        with open(os.path.join(args.out, f"jetplate_profile_bdx{bdx}.csv"), "w") as f:
            f.write("x_m,x_over_B,p_Pa,p_over_p0,p_std_over_p0,p_h_inside_over_p0,"
                    "p_ref_over_p0\n")
            for x, p, sd, pi, q in zip(xs, pm, psd, pm_in, pref):
                f.write(f"{x:.6g},{x / B:.6g},{p:.6g},{p / P0:.6g},{sd / P0:.6g},{pi / P0:.6g},"
                        f"{q / P0:.6g}\n")
        with open(os.path.join(args.out, f"jetplate_force_bdx{bdx}.csv"), "w") as f:
            f.write("t,F_over_rhoU2B,F_budget_over_rhoU2B,p_center_over_p0,"
                    "p_axis_row1_over_p0,p_axis_rows23_over_p0,particles,volume_m2\n")
            ic = int(np.argmin(np.abs(xs)))
            for i in range(len(t)):
                f.write(f"{t[i]:.6g},{force[i] / F0:.6g},{s['f_budget'][i] / F0:.6g},"
                        f"{s['p'][i, ic] / P0:.6g},{s['row1'][i] / P0:.6g},"
                        f"{s['row23'][i] / P0:.6g},{int(s['n'][i])},{s['vol'][i]:.6g}\n")
        row.update(status="ok", **bl.summary_row(summ), c0=info["c0"], h=h,
                   inlet_particles=int(summ.get("inlet_particles", 0)),
                   snapshots_avg=int(win.sum()), rms_pct_p0=rms, rms_pct_p0_2nd_half=rms2,
                   p_center_over_p0=float(np.interp(0.0, xs, pm)) / P0,
                   half_width_over_B=half, F_over_rhoU2B=fm / F0,
                   F_err_pct=100.0 * (fm / F0 - 1.0), F_over_rhoU2B_2nd_half=fm2 / F0,
                   F_std_over_rhoU2B=float(force[win].std()) / F0,
                   rms_in_pct_p0=rms_in, F_in_over_rhoU2B=fm_in / F0,
                   F_budget_over_rhoU2B=float(np.nanmean(s["f_budget"][win])) / F0,
                   p_axis_row1_over_p0=float(np.nanmean(s["row1"][win])) / P0,
                   p_axis_rows23_over_p0=float(np.nanmean(s["row23"][win])) / P0,
                   volume_m2=float(s["vol"][win].mean()),
                   volume_trend_m2=float(s["vol"][-1] - s["vol"][win][0]),
                   reflections=summ.get("reflections", math.nan), **bl.load_row(cdir, "run"))
        rows.append(row)

    cols = ["B_over_dx", "dx", "h", "status", "particles", "inlet_particles", "steps", "wall_s",
            "particle_steps_per_s", "threads", "c0", "snapshots_avg", "rms_pct_p0",
            "rms_pct_p0_2nd_half", "p_center_over_p0", "half_width_over_B", "F_over_rhoU2B",
            "F_err_pct", "F_over_rhoU2B_2nd_half", "F_std_over_rhoU2B", "rms_in_pct_p0",
            "F_in_over_rhoU2B", "F_budget_over_rhoU2B", "p_axis_row1_over_p0",
            "p_axis_rows23_over_p0", "volume_m2",
            "volume_trend_m2", "reflections", "other_cores", "attempts"]
    bl.write_csv(os.path.join(args.out, "jetplate.csv"), cols, rows)

    # --- plots ----------------------------------------------------------------------------------
    colors = bl.resolution_colors(len(args.res))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    xx = np.concatenate([-xr[::-1], xr[1:]])
    pp = np.concatenate([pr_ref[::-1], pr_ref[1:]])
    ax.plot(xx / B, pp / P0, "k-", lw=2, label="free-streamline solution")
    for c, bdx, cv in bl.with_curves(colors, args.res, curves):
        ax.plot(cv["xs"] / B, cv["pm"] / P0, "-", color=c, lw=1.2, label=f"B/dx = {bdx}")
        ax.fill_between(cv["xs"] / B, (cv["pm"] - cv["psd"]) / P0,
                        (cv["pm"] + cv["psd"]) / P0, color=c, alpha=0.15, lw=0)
        ax.plot(cv["xs"] / B, cv["pm_in"] / P0, ":", color=c, lw=1,
                label=f"B/dx = {bdx}, h inside")
    ax.set_xlabel("x/B")
    ax.set_ylabel(r"$p/p_0$,  $p_0 = \rho U^2/2$")
    ax.set_title(f"wall pressure on the plate, mean over t >= {args.t_avg:g} s "
                 "(band: +-1 std of the snapshots; dotted: the probe h above the plate)",
                 fontsize=9)
    ax.set_xlim(-X_PLATE / B, X_PLATE / B)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    bl.save_figure(fig, os.path.join(args.out, "jetplate_pressure.png"), 100)

    fig, ax = plt.subplots(figsize=(9, 3.5))
    for c, bdx, cv in bl.with_curves(colors, args.res, curves):
        ax.plot(cv["t"] * 1000, cv["force"] / F0, "-", color=c, lw=0.8, label=f"B/dx = {bdx}")
    ax.axhline(1.0, color="k", lw=1)
    ax.axvspan(args.t_avg * 1000, args.t_end * 1000, color="0.9", zorder=0)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel(r"$F/(\rho U^2 B)$")
    ax.set_ylim(0, 3)
    ax.set_title("normal force on the plate per snapshot (shaded: the averaging window)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    bl.save_figure(fig, os.path.join(args.out, "jetplate_force.png"), 100)

    # --- Markdown section -----------------------------------------------------------------------
    F = bl.fmt
    ok = [r for r in rows if r["status"] == "ok"]
    c0s = sorted({round(r["c0"], 3) for r in ok if math.isfinite(r["c0"])})
    md = ["## Plane jet on a flat plate (wall pressure against the free-streamline solution)\n"]
    md.append(
        f"SPHERA v9's tutorial 24 geometry in 2D: a jet B = {B} m wide at U = {U} m/s enters "
        "through an inlet section 0.12 m above a plate spanning x = -0.105 .. 0.105 m (free-slip "
        "SA-SPH wall), rho0 = 1000, no gravity; the wall jets leave past the plate's edges "
        "through the domain outflow. Every other `[fluid]` and `[numerics]` key at its default "
        "(cubic B-spline, h = 1.3 dx, leapfrog, CFL 0.2, alpha 0.02, theta_u 0.2, linear EOS, "
        f"c0 = auto = 10 U = {', '.join(F(c, '.4g') for c in c0s)} m/s, Mach 0.1; SPHERA's run "
        f"used 63.2 m/s, Mach 0.3). Run to t = {args.t_end:g} s, a snapshot every "
        f"{args.output_interval * 1000:g} ms; the wall pressure is averaged over the snapshots "
        f"of t >= {args.t_avg:g} s. Case files: `bench/results/runs/jetplate/*/case.ini`.\n")
    md.append(
        "**Wall pressure**: the Lobovsky bench's probe (`bench/probes.py`): Shepard-normalised "
        "SPH interpolation of the particle pressures at points on the plate (y = 0, every dx/2). "
        "**Reference**: `data/reference/jet_plate_free_streamline.csv`, the inviscid, weightless "
        "free-streamline solution on an infinite plate (p0 = rho U^2/2 = 192,276 Pa at the "
        "stagnation point, p0/2 at x = 0.96 B). **Errors**: RMS of p - p_ref over the plate's "
        "probes as % of p0 (target 5 % at the finest resolution), and the mean normal force "
        f"F = integral of p over the plate against rho U^2 B = {F0:.1f} N/m (target 3 %; the "
        f"reference's own integral over the finite plate is {F(f_ref_plate / F0 if f_ref_plate else None, '.5f')} "
        "rho U^2 B).\n")
    md.append("### Measured\n")
    md.append("| B/dx | particles (end) | steps | wall (s) | particle-steps/s "
              "| p RMS err (% p0) | F/(rho U^2 B) | F err | p(0)/p0 | p = p0/2 at x/B "
              "| F std / (rho U^2 B) | others' load (cores) | verdict |")
    md.append("|---:" * 12 + "|:---|")
    for r in rows:
        if r["status"] != "ok":
            md.append(bl.failed_row(r['B_over_dx'], 11))
            continue
        good = r["rms_pct_p0"] <= RMS_TARGET and abs(r["F_err_pct"]) <= F_TARGET
        md.append(
            f"| {r['B_over_dx']} " + bl.cost_cells(r, ".3f") + f"| {r['rms_pct_p0']:.2f} % "
            f"| {r['F_over_rhoU2B']:.4f} | {r['F_err_pct']:+.2f} % "
            f"| {r['p_center_over_p0']:.3f} | {F(r['half_width_over_B'], '.3f')} (ref 0.964) "
            f"| {r['F_std_over_rhoU2B']:.3f} "
            f"| {bl.load_cell(r)} "
            f"| {'within the targets' if good else 'misses the targets'} |")
    md.append("")
    md.append(
        "The second half of the averaging window alone gives "
        + ", ".join(f"B/dx = {r['B_over_dx']}: {r['rms_pct_p0_2nd_half']:.2f} % and F "
                    f"{r['F_over_rhoU2B_2nd_half']:.4f}" for r in ok)
        + " (how steady the means are). The water in the domain changed by "
        + ", ".join(f"{r['volume_trend_m2'] * 1e4:+.2f} cm2 (of {r['volume_m2'] * 1e4:.1f}, "
                    f"B/dx = {r['B_over_dx']})" for r in ok)
        + " over the window. Targets: p RMS within 5 % of p0 and F within 3 % at the finest "
        "resolution.\n")
    md.append(
        "**Second readings.** The same probe h above the plate (y = h, the Lobovsky bench's "
        "'h inside'): RMS "
        + ", ".join(f"{r['rms_in_pct_p0']:.2f} % and F {r['F_in_over_rhoU2B']:.4f} "
                    f"(B/dx = {r['B_over_dx']})" for r in ok)
        + ". On the axis (|x| < dx) the first particle row (y < dx) holds a mean "
        + ", ".join(f"{r['p_axis_row1_over_p0']:.3f} p0 against {r['p_axis_rows23_over_p0']:.3f} "
                    f"p0 in the next two rows (B/dx = {r['B_over_dx']})" for r in ok)
        + ": the probe on the wall reads mostly that first row. **Momentum budget**: the net "
        "vertical force on the water from outside (the plate and the inlet's piston), from the "
        "snapshots (the change of the water's vertical momentum, less what the new particles "
        "brought in at -U, plus what the particles that left carried), averaged over the window: "
        + ", ".join(f"{r['F_budget_over_rhoU2B']:.4f} rho U^2 B (B/dx = {r['B_over_dx']})"
                    for r in ok)
        + ". In a steady state it must be rho U^2 B whatever the solver does (the wall jets "
        "leave horizontally); where the integral of the probed pressure exceeds it, the particle "
        "pressures by the plate are higher than the force the plate exerts through them.\n")
    md.append("![wall pressure](img/jetplate_pressure.png)\n")
    md.append("![force per snapshot](img/jetplate_force.png)\n")
    md.append("CSV: `bench/results/jetplate.csv` (one row per resolution), "
              "`jetplate_profile_bdx*.csv` (the averaged wall pressure with the reference), "
              "`jetplate_force_bdx*.csv` (force per snapshot).\n")
    bl.write_section(args.out, "jetplate", md, failed)

    for r in ok:
        print(f"jetplate: B/dx = {r['B_over_dx']}: {bl.cost_text(r, '.3f')}; p RMS {r['rms_pct_p0']:.2f} % of p0, F/(rho U^2 B) "
              f"{r['F_over_rhoU2B']:.4f} ({r['F_err_pct']:+.2f} %)")
    return bl.exit_status("jetplate", failed)


if __name__ == "__main__":
    sys.exit(main())
