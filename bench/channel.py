#!/usr/bin/python3
"""Analysis of the start-up channel-flow benchmark (bench/run.sh case_channel).

Reads RUNS/{poiseuille,couette}_nN/run (L/dx = N) and writes to OUT:
  channel.csv                 one row per flow and resolution: cost, L2 errors at each time,
                              observed orders
  channel_error.png           L2 error against dx (log-log) per time, both flows
  channel_profiles.png        u(y) at the finest resolution against the series solutions
  channel.md                  the section of docs/benchmarks.md

The reference is the series solution of Morris, Fox & Zhu (1997), evaluated here at every
particle's y (Poiseuille 200 odd terms, Couette 2000 terms). The same series are the columns of
data/reference/morris1997_{poiseuille,couette}_startup.csv; the script checks that its series
reproduce those columns (to 1e-3 of the velocity scale) before using them, so the error is against
the reference data, without the linear interpolation between its 21 points (which alone would
be a visible part of the error at t = 0.0225 s near the moving wall).
L2 error = sqrt(sum_i (u_i - u_ref(y_i))^2 / sum_i u_ref(y_i)^2) over the fluid particles (the
measure of tests/physics/analyze profile). "steady" = the snapshot at t = 1.0 s against the
steady profile (at t = 1 s = L^2/nu the slowest mode is down to exp(-pi^2) = 5e-5).
Observed order between L/dx = N and 2N: log2(e_N / e_2N)."""
import csv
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

L = 1e-3
NU = 1e-6
F = 2e-4
V0 = 2.5e-5
TIMES = [(0.0225, "u_t0.0225s"), (0.1125, "u_t0.1125s"), (0.225, "u_t0.225s"), (1.0, "u_t1s")]
REFS = {"poiseuille": "morris1997_poiseuille_startup.csv",
        "couette": "morris1997_couette_startup.csv"}
USCALE = {"poiseuille": F * L * L / (8 * NU), "couette": V0}


def series(flow, y, t):
    """u(y, t); t = None: steady."""
    y = np.asarray(y, float)
    if flow == "poiseuille":
        u = F / (2 * NU) * y * (L - y)
        if t is not None:
            for n in range(200):
                k = 2 * n + 1
                u = u - 4 * F * L * L / (NU * math.pi**3 * k**3) * np.sin(k * math.pi * y / L) \
                    * math.exp(-k * k * math.pi**2 * NU * t / (L * L))
        return u
    u = V0 * y / L
    if t is not None:
        for n in range(1, 2001):
            e = math.exp(-NU * n * n * math.pi**2 * t / (L * L))
            if e < 1e-300:
                break
            u = u + 2 * V0 / (n * math.pi) * (-1) ** n * np.sin(n * math.pi * y / L) * e
    return u


def check_reference(flow):
    """Largest difference between our series and the reference file's columns (/ velocity scale)."""
    cols, _ = bl.read_reference(REFS[flow])
    y = cols["y_m"]
    worst = 0.0
    for t, c in TIMES + [(None, "u_steady")]:
        d = np.abs(series(flow, y, t) - cols[c])
        worst = max(worst, float(d.max()) / USCALE[flow])
    return worst, cols


def snapshot_at(run_dir, t):
    for path in bl.snapshot_files(run_dir):
        with h5py.File(path, "r") as f:
            tt = float(f.attrs["time"])
            if abs(tt - t) <= 1e-9 * max(1.0, abs(t)):
                g = f["particles"]
                keep = g["kind"][:] == 0 if "kind" in g else slice(None)
                return g["y"][:][keep], g["vx"][:][keep]
    raise RuntimeError(f"{run_dir}: no snapshot at t = {t:g} s")


def l2(y, u, uref):
    return float(np.sqrt(np.sum((u - uref) ** 2) / np.sum(uref**2)))


def main():
    args = bl.case_arguments(mode_default="full").parse_args()
    res = sorted(args.res)
    labels = [f"{t:g}" for t, _ in TIMES] + ["steady"]

    failed, rows, profiles, refcheck = [], [], {}, {}
    for flow in ("poiseuille", "couette"):
        worst, _ = check_reference(flow)
        refcheck[flow] = worst
        if worst > 1e-3:
            failed.append(f"{flow}: the series differs from {REFS[flow]} by {worst:.3g} of the "
                          "velocity scale")
        for n in res:
            row = {"flow": flow, "L_over_dx": n, "dx": L / n, "status": "FAILED"}
            rdir = os.path.join(args.runs, f"{flow}_n{n}", "run")
            summ = bl.read_summary(rdir)
            if summ is None:
                failed.append(f"{flow} L/dx = {n}: no summary.txt (the run failed)")
                rows.append(row)
                continue
            try:
                for (t, _), lab in zip(TIMES, labels):
                    y, u = snapshot_at(rdir, t)
                    row[f"l2_{lab}"] = l2(y, u, series(flow, y, t))
                    profiles[(flow, n, lab)] = (y, u)
                y, u = snapshot_at(rdir, 1.0)
                row["l2_steady"] = l2(y, u, series(flow, y, None))
            except Exception as ex:  # noqa: BLE001
                failed.append(f"{flow} L/dx = {n}: {ex}")
                rows.append(row)
                continue
            row.update(status="ok", **bl.summary_row(summ),
                       **bl.load_row(os.path.join(args.runs, f"{flow}_n{n}"), "run"))
            rows.append(row)
    # observed orders between successive resolutions (n, 2n)
    orders = {}
    for flow in ("poiseuille", "couette"):
        byn = {r["L_over_dx"]: r for r in rows if r["flow"] == flow and r["status"] == "ok"}
        for n in res:
            if n in byn and 2 * n in byn:
                for lab in labels:
                    a, b = byn[n][f"l2_{lab}"], byn[2 * n][f"l2_{lab}"]
                    p = math.log2(a / b) if a > 0 and b > 0 else math.nan
                    orders[(flow, n, lab)] = p
                    byn[2 * n][f"order_{lab}"] = p

    cols = ["flow", "L_over_dx", "dx", "status", "particles", "steps", "wall_s",
            "particle_steps_per_s", "threads"] + [f"l2_{lab}" for lab in labels] + \
        [f"order_{lab}" for lab in labels] + ["other_cores"]

    bl.write_csv(os.path.join(args.out, "channel.csv"), cols, rows)

    # --- plots ----------------------------------------------------------------------------------
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, flow in zip(axs, ("poiseuille", "couette")):
        ok = [r for r in rows if r["flow"] == flow and r["status"] == "ok"]
        for lab, mk in zip(labels, "osd^v"):
            xs = [r["dx"] for r in ok]
            ys = [r[f"l2_{lab}"] for r in ok]
            ax.loglog(xs, ys, mk + "-", label=f"t = {lab} s" if lab != "steady" else "steady (t = 1 s)")
        if ok:
            x0, y0 = ok[-1]["dx"], ok[-1]["l2_0.1125"]
            xs = np.array([r["dx"] for r in ok])
            for p, ls in ((1, ":"), (2, "--")):
                ax.loglog(xs, y0 * (xs / x0) ** p, ls, color="0.5", lw=1, label=f"order {p}")
        ax.set_xlabel("dx (m)")
        ax.set_ylabel("L2 error of u(y)")
        ax.set_title(f"start-up {flow} flow: L2 error against dx")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    bl.save_figure(fig, os.path.join(args.out, "channel_error.png"), 110)

    nfine = max((r["L_over_dx"] for r in rows if r["status"] == "ok"), default=None)
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    yy = np.linspace(0, L, 201)
    for ax, flow in zip(axs, ("poiseuille", "couette")):
        for (t, _), lab, c in zip(TIMES, labels, plt.cm.viridis(np.linspace(0, 0.85, len(TIMES)))):
            ax.plot(series(flow, yy, t) * 1e6, yy * 1e3, "-", color=c, lw=1,
                    label=f"series t = {lab} s")
            for n, mk in ((res[0], "x"), (nfine, "o")):
                if (flow, n, lab) in profiles:
                    y, u = profiles[(flow, n, lab)]
                    ax.plot(u * 1e6, y * 1e3, mk, ms=2.5 if mk == "o" else 4, color=c, mfc="none",
                            label=f"spate L/dx = {n}" if lab == labels[0] else None)
        ax.set_xlabel("u (µm/s)")
        ax.set_ylabel("y (mm)")
        ax.set_title(f"start-up {flow} flow: profiles")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    bl.save_figure(fig, os.path.join(args.out, "channel_profiles.png"), 110)

    # --- Markdown section -----------------------------------------------------------------------
    F_ = bl.fmt
    md = ["## Start-up Poiseuille and Couette flow (Morris, Fox & Zhu 1997)\n"]
    md.append(
        "Channel L = 1 mm between no-slip SA-SPH walls, periodic in x over 10 dx, nu = 1e-6 m²/s, "
        "rho0 = 1000, c0 = 2.5e-4 m/s, no gravity, alpha = 0, no partial smoothing, default "
        "kernel and integrator. Poiseuille: body force F = 2e-4 m/s² (steady u_max = F L²/(8 nu) "
        "= 2.5e-5 m/s). Couette: lower wall fixed, upper wall moving at V0 = 2.5e-5 m/s from t = 0 "
        "(`[wall:top] velocity`), no body force. Run to t = 1 s = L²/nu. The case files are "
        "written by `bench/run.sh` into `bench/results/runs/channel/*/case.ini`.\n")
    md.append(
        "L2 error = sqrt(sum (u_i - u_ref(y_i))² / sum u_ref(y_i)²) over the fluid particles, "
        "u_ref the series solution at the particle's y (the series of "
        "`data/reference/morris1997_poiseuille_startup.csv` and `morris1997_couette_startup.csv`; "
        "the script's series reproduce those files' columns to "
        f"{refcheck['poiseuille']:.1e} (Poiseuille) and {refcheck['couette']:.1e} (Couette) of "
        "the velocity scale). \"steady\" = the t = 1 s snapshot against the steady profile. "
        "Observed order between L/dx = N and 2N = log2(e_N / e_2N).\n")
    for flow in ("poiseuille", "couette"):
        md.append(f"### {flow.capitalize()}\n")
        md.append("| L/dx | particles | steps | wall (s) | " +
                  " | ".join(f"L2 t = {lab}" if lab != "steady" else "L2 steady" for lab in labels)
                  + " | others' load |")
        md.append("|---:" * (5 + len(labels)) + "|")
        for r in rows:
            if r["flow"] != flow:
                continue
            if r["status"] != "ok":
                md.append(bl.failed_row(r['L_over_dx'], 3 + len(labels)))
                continue
            md.append(f"| {r['L_over_dx']} | {r['particles']:,} | {r['steps']:,} | "
                      f"{r['wall_s']:.1f} | " +
                      " | ".join(f"{100 * r[f'l2_{lab}']:.2f} %" for lab in labels) +
                      f" | {F_(r['other_cores'], '.2f')} |")
        md.append("")
        pairs = [n for n in res if (flow, n, labels[0]) in orders]
        if pairs:
            md.append("Observed order of convergence, log2(e_N / e_2N):\n")
            md.append("| pair | " + " | ".join(f"t = {lab}" if lab != "steady" else "steady"
                                              for lab in labels) + " |")
            md.append("|---" + "|---:" * len(labels) + "|")
            for n in pairs:
                md.append(f"| {n} → {2 * n} | " +
                          " | ".join(F_(orders[(flow, n, lab)], '.2f') for lab in labels) + " |")
            md.append("")
            nf = pairs[-1]
            md.append(f"Finest pair (L/dx = {nf} → {2 * nf}): observed order "
                      + ", ".join(f"{F_(orders[(flow, nf, lab)], '.2f')} at "
                                  + (f"t = {lab} s" if lab != "steady" else "steady")
                                  for lab in labels) + ".\n")
    md.append("![L2 error against dx](img/channel_error.png)\n")
    md.append("![velocity profiles](img/channel_profiles.png)\n")
    md.append("CSV: `bench/results/channel.csv` (one row per flow and resolution, errors and "
              "orders).\n")
    bl.write_section(args.out, "channel", md, failed)

    for r in rows:
        if r["status"] == "ok":
            print(f"channel: {r['flow']} L/dx = {r['L_over_dx']}: {bl.cost_text(r, None)}; L2 " +
                  ", ".join(f"{lab} {100 * r[f'l2_{lab}']:.2f} %" for lab in labels))
    for (flow, n, lab), p in sorted(orders.items()):
        if lab in ("0.1125", "steady"):
            print(f"channel: {flow} order {n}->{2 * n} at {lab}: {p:.2f}")
    return bl.exit_status("channel", failed)


if __name__ == "__main__":
    sys.exit(main())
