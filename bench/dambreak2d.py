#!/usr/bin/python3
"""Analysis of the 2D dam-break benchmark (bench/run.sh case_dambreak2d).

Reads the runs under RUNS/adxN/run (column a x 2a, 2 threads), RUNS/adxMID/run_1t (the same on
1 thread) and RUNS/square_adxMID/run (column a x a), and writes to OUT:
  dambreak2d.csv               one row per resolution: cost, speed, front errors, residual height
  dambreak2d_square.csv        the square column's residual height against the n^2 = 1 data
  dambreak2d_series_*.csv      per snapshot: t, T, tau, front Z = x/a, h(x=0)
  dambreak2d_front.png         Z(T) per resolution with Koshizuka & Oka and both Martin & Moyce
  dambreak2d_residual.png      residual column height at the left wall against tau
  dambreak2d_error_walltime.png  front error against wall time (the run-time/error curve)
  dambreak2d.md                the section of docs/benchmarks.md

Definitions (as in docs/notes/baselines.md): front = the largest x of any particle; Z = x/a,
T = t sqrt(2g/a); front error = RMS over the reference points with T <= 3.1 of
(Z_sim(T) - Z_ref)/Z_ref, Z_sim interpolated linearly in T between snapshots. Residual height
h(x=0) = the highest particle with x < 1.5 dx, plus dx/2; tau = t sqrt(g/a)."""
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402,F401
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

A = 1.0  # column width (m), as bench/run.sh writes the case files
T_MAX_ERR = 3.1
REFS = [  # key, file, label, marker
    ("ko", "koshizuka_oka_1996_exp_front.csv", "Koshizuka & Oka 1996", "o"),
    ("mm225", "martin_moyce_1952_n2_2_a2.25in_front.csv", "Martin & Moyce 1952, a = 2.25 in", "s"),
    ("mm1125", "martin_moyce_1952_n2_2_a1.125in_front.csv", "Martin & Moyce 1952, a = 1.125 in", "^"),
]
RESIDUAL_REF = "martin_moyce_1952_n2_1_residual_height_jaxsph.csv"
ETA_TAUS = (2.0, 4.0, 6.0)


def series(run_dir, dx):
    """(t, front x, h(x=0)) per snapshot."""
    def one(t, f):
        x, y = f["x"], f["y"]
        wall = x < 1.5 * dx
        h = float(y[wall].max()) + 0.5 * dx if wall.any() else 0.0
        return float(x.max()), h

    t, v = bl.snapshot_array(run_dir, one)
    return t, v[:, 0], v[:, 1]


def c0_of(case_dir):
    try:
        with open(os.path.join(case_dir, "particles.log")) as f:
            m = re.search(r"c0 ([0-9.eE+-]+) m/s", f.read())
        return float(m.group(1)) if m else math.nan
    except OSError:
        return math.nan


def write_series(path, t, xf, h, height):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "T", "tau", "Z_front", f"h0_over_{height}"])
        for i in range(len(t)):
            w.writerow([f"{t[i]:.6g}", f"{t[i] * math.sqrt(2 * bl.G / A):.6g}",
                        f"{t[i] * math.sqrt(bl.G / A):.6g}", f"{xf[i] / A:.6g}",
                        f"{h[i] / (2 * A if height == '2a' else A):.6g}"])


def main():
    ap = bl.case_arguments()
    ap.add_argument("--mid", type=int, required=True)
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--output-interval", type=float, required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    refs = {k: bl.read_reference(fn)[0] for k, fn, _, _ in REFS}
    rres = bl.read_reference(RESIDUAL_REF)[0]
    failed = []
    rows, curves = [], {}

    for adx in args.res:
        dx = A / adx
        cdir = os.path.join(args.runs, f"adx{adx}")
        run = os.path.join(cdir, "run")
        row = {"a_over_dx": adx, "dx": dx, "status": "FAILED"}
        summ = bl.read_summary(run)
        if summ is None:
            failed.append(f"a/dx = {adx}: no summary.txt (the run failed)")
            rows.append(row)
            continue
        try:
            t, xf, h = series(run, dx)
        except Exception as e:  # noqa: BLE001
            failed.append(f"a/dx = {adx}: {e}")
            rows.append(row)
            continue
        T = t * math.sqrt(2 * bl.G / A)
        Z = xf / A
        tau = t * math.sqrt(bl.G / A)
        eta = h / (2 * A)
        curves[adx] = (T, Z, tau, eta)
        write_series(os.path.join(args.out, f"dambreak2d_series_adx{adx}.csv"), t, xf, h, "2a")
        row.update(status="ok", **bl.summary_row(summ), t_end=summ.get("t", math.nan),
                   c0=c0_of(cdir), snapshots=len(t), **bl.load_row(cdir, "run"))
        for k, _, _, _ in REFS:
            e, n = bl.rms_relative_error(T, Z, refs[k]["T"], refs[k]["Z"], T_MAX_ERR)
            row[f"err_{k}"] = e
            row[f"n_{k}"] = n
        for tv in ETA_TAUS:
            row[f"eta_tau{tv:g}"] = float(np.interp(tv, tau, eta)) if tau[-1] >= tv else math.nan
        e, emax, n = bl.rms_abs_error(tau, eta, rres["tau"], rres["eta"])
        row["res_height_rms_vs_n2_1"] = e
        if adx == args.mid:
            s1 = bl.read_summary(os.path.join(cdir, "run_1t"))
            if s1 is None:
                failed.append(f"a/dx = {adx}, 1 thread: no summary.txt (the run failed)")
            else:
                row["particle_steps_per_s_1thread"] = s1["particle_steps_per_s"]
                row["wall_s_1thread"] = s1["wall_s"]
                row["speedup"] = summ["particle_steps_per_s"] / s1["particle_steps_per_s"]
                row["other_cores_1thread"] = bl.read_load(cdir, "run_1t").get("other_cores",
                                                                                math.nan)
        rows.append(row)

    # square column a x a at the middle resolution
    sq = {"a_over_dx": args.mid, "status": "FAILED"}
    sq_curve = None
    sqdir = os.path.join(args.runs, f"square_adx{args.mid}")
    ssum = bl.read_summary(os.path.join(sqdir, "run"))
    if ssum is None:
        failed.append(f"square column, a/dx = {args.mid}: no summary.txt (the run failed)")
    else:
        try:
            dx = A / args.mid
            t, xf, h = series(os.path.join(sqdir, "run"), dx)
            tau = t * math.sqrt(bl.G / A)
            eta = h / A
            sq_curve = (tau, eta)
            write_series(os.path.join(args.out, f"dambreak2d_series_square_adx{args.mid}.csv"),
                         t, xf, h, "a")
            e, emax, n = bl.rms_abs_error(tau, eta, rres["tau"], rres["eta"])
            sq.update(status="ok", **bl.summary_row(ssum), res_height_rms=e, res_height_max=emax,
                      n_points=n)
        except Exception as ex:  # noqa: BLE001
            failed.append(f"square column: {ex}")

    # --- CSV ----------------------------------------------------------------------------------
    cols = ["a_over_dx", "dx", "status", "particles", "t_end", "snapshots", "steps", "wall_s",
            "particle_steps_per_s", "pair_interactions_per_s", "threads", "c0", "err_ko",
            "err_mm225", "err_mm1125", "n_ko", "n_mm225", "n_mm1125"] + \
        [f"eta_tau{tv:g}" for tv in ETA_TAUS] + \
        ["res_height_rms_vs_n2_1", "particle_steps_per_s_1thread", "wall_s_1thread", "speedup",
         "other_cores", "attempts", "other_cores_1thread"]

    bl.write_csv(os.path.join(args.out, "dambreak2d.csv"), cols, rows)
    scols = ["a_over_dx", "status", "particles", "steps", "wall_s", "particle_steps_per_s",
             "res_height_rms", "res_height_max", "n_points"]
    with open(os.path.join(args.out, "dambreak2d_square.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(scols)
        w.writerow([bl.cell(sq.get(c)) for c in scols])

    # --- plots ----------------------------------------------------------------------------------
    colors = bl.resolution_colors(len(args.res))

    def fronts(ax):
        for c, adx, (T, Z, _, _) in bl.with_curves(colors, args.res, curves):
            ax.plot(T, Z, "-", color=c, label=f"spate a/dx = {adx}")

    bl.front_figure(os.path.join(args.out, "dambreak2d_front.png"), refs, REFS, T_MAX_ERR,
                    fronts, 15, "2D dam break, column a x 2a: surge front (right wall at Z = 15)",
                    dict(fontsize=8, loc="upper left"))

    fig, ax = plt.subplots(figsize=(7, 4.8))
    ax.plot(rres["tau"], rres["eta"], "o", mfc="none", color="k",
            label="Martin & Moyce 1952, n² = 1 (via jax-sph)")
    if sq_curve:
        ax.plot(sq_curve[0], sq_curve[1], "-", color="C3", lw=2,
                label=f"spate, square column a x a, a/dx = {args.mid}: h/a")
    for c, adx, (_, _, tau, eta) in bl.with_curves(colors, args.res, curves):
        ax.plot(tau, eta, "--", color=c, lw=1, label=f"spate, column a x 2a, a/dx = {adx}: h/(2a)")
    ax.set_xlabel(r"$\tau = t\,\sqrt{g/a}$")
    ax.set_ylabel("residual height at the left wall h(x=0)/H")
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("2D dam break: residual column height")
    bl.save_figure(fig, os.path.join(args.out, "dambreak2d_residual.png"), 110)

    fig, ax = plt.subplots(figsize=(7, 4.8))
    ok = [r for r in rows if r["status"] == "ok"]
    for (k, _, lab, mk) in REFS:
        xs = [r["wall_s"] for r in ok]
        ys = [100 * r[f"err_{k}"] for r in ok]
        ax.plot(xs, ys, mk + "-", label=f"vs {lab}")
    for r in ok:
        ax.annotate(f"a/dx={r['a_over_dx']}", (r["wall_s"], 100 * r["err_ko"]),
                    textcoords="offset points", xytext=(4, 6), fontsize=8)
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel(f"wall time (s) of the run to t = {args.t_end:g} s, "
                  f"{ok[0]['threads'] if ok else '?'} threads")
    ax.set_ylabel(f"front error, RMS relative, T <= {T_MAX_ERR} (%)")
    ax.grid(alpha=0.3, which="both")
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.legend(fontsize=8)
    ax.set_title("2D dam break: run time against error")
    bl.save_figure(fig, os.path.join(args.out, "dambreak2d_error_walltime.png"), 110)

    # --- Markdown section -----------------------------------------------------------------------
    F = bl.fmt
    md = []
    md.append("## 2D dam break (column a x 2a, tank 15a)\n")
    c0s = sorted({round(r.get("c0", math.nan), 4) for r in ok})
    threads = sorted({r["threads"] for r in ok})
    md.append(
        "Water column a = 1 m wide and 2a high against the left wall of a tank 15a long and 2.5a "
        "high (open top, free-slip SA-SPH walls), dry bed; every `[fluid]` and `[numerics]` key at "
        "its default (per docs/case-file.md: cubic B-spline, h = 1.3 dx, leapfrog, CFL 0.2, "
        "alpha 0.02, partial smoothing 0.2/0.2, linear EOS, c0 = auto, which spate-particles "
        f"reported as {', '.join(F(c, '.4g') for c in c0s)} m/s). "
        f"Run to t = {args.t_end:g} s (T = t sqrt(2g/a) = {args.t_end * math.sqrt(2 * bl.G):.2f}, "
        f"tau = t sqrt(g/a) = {args.t_end * math.sqrt(bl.G):.2f}), a snapshot every "
        f"{args.output_interval:g} s (the front and the residual height are read per snapshot). "
        f"Timed runs on {', '.join(map(str, threads))} thread(s). The case files are written by "
        "`bench/run.sh` into `bench/results/runs/dambreak2d/*/case.ini`.\n")
    md.append(
        f"Front = the largest x of any particle, Z = x/a. Front error = RMS over the reference "
        f"points with T <= {T_MAX_ERR} of (Z_sim - Z_ref)/Z_ref, Z_sim interpolated linearly in T "
        "(the measure of docs/notes/baselines.md). Residual height h(x=0) = the highest particle with "
        "x < 1.5 dx, plus dx/2. Wall time, steps and rates are spate-solve's `summary.txt` "
        "(wall time of the time loop, snapshot writing included).\n")
    md.append("### Measured\n")
    md.append("| a/dx | particles | steps | wall (s) | particle-steps/s | pair interactions/s "
              "| front error vs K&O | vs M&M a = 2.25 in | vs M&M a = 1.125 in "
              + "".join(f"| h(x=0)/(2a) at tau = {tv:g} " for tv in ETA_TAUS)
              + "| others' load (cores) |")
    md.append("|---:" * (10 + len(ETA_TAUS)) + "|")
    for r in rows:
        if r["status"] != "ok":
            md.append(bl.failed_row(r['a_over_dx'], 8 + len(ETA_TAUS)))
            continue
        md.append(
            f"| {r['a_over_dx']} " + bl.cost_cells(r)
            + f"| {r['pair_interactions_per_s'] / 1e6:.1f} M "
            f"| {F(100 * r['err_ko'], '.1f')} % | {F(100 * r['err_mm225'], '.1f')} % "
            f"| {F(100 * r['err_mm1125'], '.1f')} % "
            + "".join(f"| {F(r[f'eta_tau{tv:g}'], '.3f')} " for tv in ETA_TAUS)
            + f"| {bl.load_cell(r)} |")
    md.append("")
    md.append(
        "Others' load: the average number of cores other processes kept busy during the timed "
        "run (from /proc/stat, less the run's own CPU time); the bench waits for a quiet machine "
        "before each timed run and repeats a run once when others used more than 0.25 cores. "
        "With 2 threads on 2 cores, any other load slows spate-solve far more than in proportion, "
        "so rates from rows with a load above ~0.1 are not "
        "representative.\n")
    npts = ", ".join(f"{lab.split(',')[0] if k == 'ko' else lab}: {ok[0][f'n_{k}']}"
                     for k, _, lab, _ in REFS) if ok else ""
    if npts:
        md.append(f"Reference points in the error window: {npts}.\n")
    mid = next((r for r in rows if r["a_over_dx"] == args.mid and r["status"] == "ok"), None)
    if mid and "particle_steps_per_s_1thread" in mid:
        md.append(
            f"Thread scaling at a/dx = {args.mid} (the same run, one after the other): 1 thread "
            f"{mid['particle_steps_per_s_1thread'] / 1e6:.2f} M particle-steps/s "
            f"({mid['wall_s_1thread']:.1f} s), {mid['threads']} threads "
            f"{mid['particle_steps_per_s'] / 1e6:.2f} M ({mid['wall_s']:.1f} s): speed-up "
            f"{mid['speedup']:.2f} (others' load {F(mid.get('other_cores_1thread'), '.2f')} and "
            f"{F(mid['other_cores'], '.2f')} cores).\n")
    r80 = next((r for r in rows if r["a_over_dx"] == 80), None)
    if r80 is None:
        md.append("The first speed target (>= 3 M particle-steps/s at a/dx = 80 on 2 cores): "
                  f"a/dx = 80 is not run in {args.mode} mode; see `make bench`.\n")
    elif r80["status"] != "ok":
        md.append("The first speed target (>= 3 M particle-steps/s at a/dx = 80 on 2 cores): "
                  "the a/dx = 80 run FAILED.\n")
    else:
        met = r80["particle_steps_per_s"] >= 3e6 and r80["threads"] == 2
        md.append(
            "The first speed target (>= 3 M particle-steps/s at a/dx = 80 on 2 cores): measured "
            f"{r80['particle_steps_per_s'] / 1e6:.2f} M on {r80['threads']} threads: "
            + ("**met**." if met else f"**not met** ({r80['particle_steps_per_s'] / 3e6:.0%} of "
                                     "the target).") + "\n")
    md.append("![surge front](img/dambreak2d_front.png)\n")
    md.append("![run time against error](img/dambreak2d_error_walltime.png)\n")
    md.append("### Residual column height\n")
    md.append(
        f"The residual-height data ({RESIDUAL_REF}) are for a **square** column (n² = 1, "
        "height a) and their time scaling is not stated by the source (taken as tau = t sqrt(g/a), "
        "unverified; see the file header). So a square column a x a in the same tank is also run, "
        f"at a/dx = {args.mid} only, for this comparison; the a x 2a columns' h(x=0)/(2a) is "
        "plotted beside it for information, not as a like-for-like comparison.\n")
    if sq["status"] == "ok":
        md.append(
            f"Square column, a/dx = {args.mid}: {sq['particles']:,} particles, {sq['steps']:,} steps, "
            f"{sq['wall_s']:.1f} s, {sq['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s; "
            f"h(x=0)/a against the {sq['n_points']} reference points: RMS difference "
            f"{sq['res_height_rms']:.3f}, largest {sq['res_height_max']:.3f} (in units of a).\n")
        md.append("| tau | M&M n² = 1 h/a | spate square column h/a"
                  + "".join(f" | spate a x 2a, a/dx = {adx}: h/(2a)" for adx in args.res if adx in curves)
                  + " |")
        md.append("|---:" * (3 + sum(1 for adx in args.res if adx in curves)) + "|")
        for tv, ev in zip(rres["tau"], rres["eta"]):
            s = float(np.interp(tv, sq_curve[0], sq_curve[1])) if tv <= sq_curve[0][-1] else math.nan
            line = f"| {tv:g} | {ev:.2f} | {F(s, '.3f')}"
            for adx in args.res:
                if adx in curves:
                    _, _, tau, eta = curves[adx]
                    v = float(np.interp(tv, tau, eta)) if tv <= tau[-1] else math.nan
                    line += f" | {F(v, '.3f')}"
            md.append(line + " |")
        md.append("")
    else:
        md.append(f"Square column, a/dx = {args.mid}: **FAILED**.\n")
    md.append("![residual height](img/dambreak2d_residual.png)\n")
    md.append("CSV: `bench/results/dambreak2d.csv` (one row per resolution), "
              "`dambreak2d_square.csv`, `dambreak2d_series_*.csv` (front and residual height per "
              "snapshot).\n")
    bl.write_section(args.out, "dambreak2d", md, failed)

    for r in rows:
        if r["status"] == "ok":
            print(f"dambreak2d: a/dx = {r['a_over_dx']}: {bl.cost_text(r)}; "
                  f"front error K&O {100 * r['err_ko']:.1f} %, M&M 2.25 in "
                  f"{100 * r['err_mm225']:.1f} %, M&M 1.125 in {100 * r['err_mm1125']:.1f} %")
    return bl.exit_status("dambreak2d", failed)


if __name__ == "__main__":
    sys.exit(main())
