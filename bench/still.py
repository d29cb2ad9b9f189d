#!/usr/bin/python3
"""Analysis of the still-water benchmark (bench/run.sh case_still).

Reads the runs RUNS/NAME/run given by --runs-list NAME:DIM:DX:T_END and writes to OUT:
  still.csv                  one row per run: cost, speed, the histories' end values, the trends
                             over the last half and the verdict
  still_history_NAME.csv     per snapshot: t, RMS pressure error, max |p error|, KE, KE/(M g H),
                             free-surface drift / dx, max speed / sqrt(g H)
  still_history.png          the four histories against time, every run
  still.md                   the section of docs/benchmarks.md

Definitions (per snapshot; H = 0.5 m the initial depth, the floor at z = 0, z the vertical axis):
  RMS pressure error = sqrt(mean((p - rho0 g (H - z))^2)) / (rho0 g H) over the particles whose
      current height z < H - 3 dx (as tests/physics/analyze still);
  KE = sum m |v|^2 / 2 (J, per metre of width in 2D), normalised KE/(M g H), M the total mass;
  free-surface drift = (mean height of the top layer now - initially) / dx, the top layer being
      the particles within 0.5 dx of the highest one in the first snapshot, followed by id;
  max speed = max |v| / sqrt(g H).
Plateau verdict: over the last half of the run (t >= t_end / 2) a least-squares line q = a + b t
is fitted to the RMS pressure error and to KE. The relative trend is b (t_end / 2) / mean(q): how
much the fitted line changes across the window, against the window's mean. "stable plateau" when
the relative trend of both quantities is at most TREND_MAX = 0.2 (a growth of less than 20 % over
the last half), else "growing" (a negative trend, i.e. decay, counts as a plateau)."""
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

H = 0.5
RHO0 = 1000.0
TREND_MAX = 0.2


def histories(run_dir, dim, dx):
    vert = "y" if dim == 2 else "z"
    state = {}

    def one(t, f):
        z = f[vert]
        p = f["p"]
        m = f["mass"]
        v2 = f["vx"] ** 2 + f["vy"] ** 2 + (f["vz"] ** 2 if dim == 3 else 0.0)
        deep = z < H - 3 * dx
        e = (p[deep] - RHO0 * bl.G * (H - z[deep])) / (RHO0 * bl.G * H)
        rms = float(np.sqrt(np.mean(e**2))) if deep.any() else math.nan
        emax = float(np.abs(e).max()) if deep.any() else math.nan
        ke = float(0.5 * np.sum(m * v2))
        mtot = float(np.sum(m))
        order = np.argsort(f["id"])
        ids = f["id"][order]
        zs = z[order]
        if "top" not in state:
            ztop = z.max()
            state["top"] = ids[zs >= ztop - 0.5 * dx]
            state["z0"] = float(zs[zs >= ztop - 0.5 * dx].mean())
            state["n"] = len(ids)
        k = np.searchsorted(ids, state["top"])
        if len(ids) != state["n"] or np.any(k >= len(ids)) or np.any(ids[np.minimum(k, len(ids) - 1)] != state["top"]):
            drift = math.nan
        else:
            drift = (float(zs[k].mean()) - state["z0"]) / dx
        vmax = float(np.sqrt(v2.max())) / math.sqrt(bl.G * H)
        return rms, emax, ke, ke / (mtot * bl.G * H), drift, vmax, int(deep.sum())

    t, v = bl.snapshot_array(run_dir, one, least=4)
    keys = ("rms", "emax", "ke", "ke_n", "drift", "vmax", "ndeep")
    return t, {k: v[:, i] for i, k in enumerate(keys)}


def trend(t, q, t_end):
    """Relative trend over the last half: slope * (t_end/2) / mean, and the fitted slope."""
    sel = t >= 0.5 * t_end - 1e-9
    ts, qs = t[sel], q[sel]
    if len(ts) < 3 or not np.all(np.isfinite(qs)):
        return math.nan, math.nan, math.nan
    b, a = np.polyfit(ts, qs, 1)
    mean = float(np.mean(qs))
    return float(b * 0.5 * t_end / mean) if mean > 0 else math.nan, float(b), mean


def main():
    ap = bl.case_arguments(res=False, mode_default="full")
    ap.add_argument("--runs-list", nargs="+", required=True, help="NAME:DIM:DX:T_END")
    args = ap.parse_args()

    rows, curves, failed = [], {}, []
    for spec in args.runs_list:
        name, dim, dx, tend = spec.split(":")
        dim, dx, tend = int(dim), float(dx), float(tend)
        row = {"run": name, "dim": dim, "dx": dx, "t_end": tend, "status": "FAILED"}
        rdir = os.path.join(args.runs, name, "run")
        summ = bl.read_summary(rdir)
        if summ is None:
            failed.append(f"{name}: no summary.txt (the run failed)")
            rows.append(row)
            continue
        try:
            t, h = histories(rdir, dim, dx)
        except Exception as ex:  # noqa: BLE001
            failed.append(f"{name}: {ex}")
            rows.append(row)
            continue
        if t[-1] < tend - 1e-6:
            failed.append(f"{name}: last snapshot at t = {t[-1]:g} s < t_end = {tend:g} s")
        curves[name] = (t, h, dim, dx)
        with open(os.path.join(args.out, f"still_history_{name}.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "rms_p_err", "max_abs_p_err", "ke_J", "ke_over_MgH", "drift_dx",
                        "vmax_over_sqrt_gH", "n_deep"])
            for i in range(len(t)):
                w.writerow([f"{t[i]:.6g}"] + [f"{h[k][i]:.6g}" for k in
                                              ("rms", "emax", "ke", "ke_n", "drift", "vmax")]
                           + [int(h["ndeep"][i])])
        tr_rms, b_rms, m_rms = trend(t, h["rms"], tend)
        tr_ke, b_ke, m_ke = trend(t, h["ke_n"], tend)
        sel = t >= 0.5 * tend - 1e-9
        drift_rate = float(np.polyfit(t[sel], h["drift"][sel], 1)[0]) \
            if np.all(np.isfinite(h["drift"][sel])) else math.nan
        plateau = (math.isfinite(tr_rms) and math.isfinite(tr_ke) and tr_rms <= TREND_MAX
                   and tr_ke <= TREND_MAX)
        half = t >= 0.5 * tend - 1e-9
        row.update(
            status="ok", **bl.summary_row(summ), snapshots=len(t),
            rms_first=h["rms"][0], rms_last=h["rms"][-1], rms_max=float(np.nanmax(h["rms"])),
            rms_mean_last_half=m_rms, rms_trend=tr_rms,
            ke_n_last=h["ke_n"][-1], ke_n_max=float(np.max(h["ke_n"])),
            ke_n_mean_last_half=m_ke, ke_trend=tr_ke,
            drift_last=h["drift"][-1], drift_rate=drift_rate, drift_max_abs=float(np.nanmax(np.abs(h["drift"]))),
            vmax_last=h["vmax"][-1], vmax_max=float(np.max(h["vmax"])),
            vmax_max_last_half=float(np.max(h["vmax"][half])),
            verdict="stable plateau" if plateau else "growing",
            **bl.load_row(os.path.join(args.runs, name), "run"))
        rows.append(row)

    cols = ["run", "dim", "dx", "t_end", "status", "particles", "steps", "wall_s",
            "particle_steps_per_s", "threads", "snapshots", "rms_first", "rms_last", "rms_max",
            "rms_mean_last_half", "rms_trend", "ke_n_last", "ke_n_max", "ke_n_mean_last_half",
            "ke_trend", "drift_last", "drift_rate", "drift_max_abs", "vmax_last", "vmax_max",
            "vmax_max_last_half", "verdict", "other_cores", "attempts"]

    bl.write_csv(os.path.join(args.out, "still.csv"), cols, rows)

    # --- plots ----------------------------------------------------------------------------------
    fig, axs = plt.subplots(2, 2, figsize=(12, 8))
    panels = [("rms", "RMS p error / (rho0 g H), deeper than 3 dx", True),
              ("ke_n", "kinetic energy / (M g H)", True),
              ("drift", "free-surface drift (top layer, by id) / dx", False),
              ("vmax", "max speed / sqrt(g H)", True)]
    for ax, (k, lab, logy) in zip(axs.flat, panels):
        for name, (t, h, dim, dx) in curves.items():
            ls = "-" if dim == 2 else "--"
            q = h[k]
            if logy:
                q = np.where(q > 0, q, np.nan)
            ax.plot(t, q, ls, lw=1, label=f"{dim}D dx = {dx:.4g}")
        for name, (t, h, dim, dx) in curves.items():
            ax.axvline(0.5 * t[-1], color="0.8", lw=0.8, ls=":")
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, which="both")
    axs[0, 0].legend(fontsize=8)
    fig.suptitle("still water: histories (dotted: start of the last half of each run)")
    bl.save_figure(fig, os.path.join(args.out, "still_history.png"), 110)

    # --- Markdown section -----------------------------------------------------------------------
    F = bl.fmt
    md = ["## Still water (2D tank 1 m, 3D box 0.5 x 0.5 m; water 0.5 m deep)\n"]
    md.append(
        f"Water at rest, H = {H} m deep: 2D tank 1 m wide and 0.8 m high, 3D box 0.5 x 0.5 m and "
        "0.8 m high (open top, free-slip SA-SPH walls), every `[fluid]` and `[numerics]` key at its "
        f"default; 2D runs {STILL_T(rows, 2)} s, 3D runs {STILL_T(rows, 3)} s, a snapshot every "
        "0.1 s. The case files are written by `bench/run.sh` into "
        "`bench/results/runs/still/*/case.ini`.\n")
    md.append(
        "Per snapshot: RMS pressure error = RMS over the particles deeper than 3 dx below the "
        "initial surface of (p - rho0 g (H - z)) / (rho0 g H); kinetic energy KE = sum m v²/2, "
        "shown as KE/(M g H) with M the total mass; free-surface drift = change of the mean height "
        "of the initial top layer (particles within 0.5 dx of the highest, followed by id), in dx; "
        "max speed / sqrt(g H).\n")
    md.append(
        "Verdict: a least-squares line is fitted over the last half of the run (t >= t_end/2) to "
        "the RMS pressure error and to KE; the relative trend = slope x (t_end/2) / mean over the "
        f"window. **stable plateau** when both relative trends are <= {TREND_MAX:g} (the fitted "
        f"line rises by at most {100 * TREND_MAX:.0f} % of the mean across the window; decay "
        "counts as a plateau), else **growing**.\n")
    md.append("### Measured\n")
    md.append("| run | particles | steps | wall (s) | particle-steps/s | RMS p err first | last "
              "| max | trend (last half) | KE/(MgH) mean last half | max | trend | drift last (dx) "
              "| drift rate last half (dx/s) | max abs drift | max speed/sqrt(gH) last half | verdict | others' load |")
    md.append("|---" + "|---:" * 15 + "|---|---:|")
    for r in rows:
        lab = f"{r['dim']}D dx = {r['dx']:.4g}"
        if r["status"] != "ok":
            md.append(bl.failed_row(lab, 16))
            continue
        md.append(
            f"| {lab} " + bl.cost_cells(r) + f"| {100 * r['rms_first']:.3f} % "
            f"| {100 * r['rms_last']:.3f} % | {100 * r['rms_max']:.3f} % | {F(r['rms_trend'], '+.3f')} "
            f"| {r['ke_n_mean_last_half']:.3g} | {r['ke_n_max']:.3g} | {F(r['ke_trend'], '+.3f')} "
            f"| {F(r['drift_last'], '+.3f')} | {F(r['drift_rate'], '+.2g')} "
            f"| {F(r['drift_max_abs'], '.3f')} "
            f"| {r['vmax_max_last_half']:.3g} | **{r['verdict']}** "
            f"| {bl.load_cell(r)} |")
    md.append("")
    md.append("The free-surface drift is not part of the verdict; its rate is the least-squares "
              "slope over the last half. The RMS error's first value is 0 because the initial "
              "state is exactly hydrostatic.\n")
    md.append("![still-water histories](img/still_history.png)\n")
    md.append("CSV: `bench/results/still.csv` (one row per run), `still_history_*.csv` (per "
              "snapshot).\n")
    bl.write_section(args.out, "still", md, failed)

    for r in rows:
        if r["status"] == "ok":
            print(f"still: {r['dim']}D dx = {r['dx']:.4g}: {bl.cost_text(r, None)}; RMS p err last {100 * r['rms_last']:.3f} % "
                  f"(trend {r['rms_trend']:+.3f}), KE/(MgH) mean last half "
                  f"{r['ke_n_mean_last_half']:.3g} (trend {r['ke_trend']:+.3f}), drift "
                  f"{r['drift_last']:+.3f} dx: {r['verdict']}")
    return bl.exit_status("still", failed)


def STILL_T(rows, dim):  # noqa: N802
    ts = sorted({r["t_end"] for r in rows if r["dim"] == dim})
    return ", ".join(f"{t:g}" for t in ts) if ts else "—"


if __name__ == "__main__":
    sys.exit(main())
