#!/usr/bin/python3
"""Stability stress benchmark (bench/run.sh case_stress).

Unlike the other cases this script also runs the simulations (bench/cases/60_stress.sh only calls
it), because the CFL bisection decides the next run from the outcome of the last one. Runs go to
RUNS/<name>/ (case.ini, particles.h5, boundary.h5, run/, solve.out, solve.err); snapshots are
deleted once a run is measured unless --keep.

Cases (a = 1 m, g = 9.81, default fluid and numerics except the integrator and cfl):
  dambreak  2D dam break, column a x 2a, tank 15a x 2.5a (open top), a/dx = 20, t_end = 0.5 s
            (T = t sqrt(2g/a) = 2.21). Sanity: front Z = x_max/a at T = 2 (linear interpolation
            between snapshots) within 20 % of Koshizuka & Oka 1996 interpolated at T = 2.
  still     2D still tank 1 m wide, 0.8 m high (open top), water 0.5 m deep, dx = 0.02, 1 s.
            Sanity: on the last snapshot RMS over the particles deeper than 3 dx below the
            surface of (p - rho0 g (H - y)) / (rho0 g H) < 5 % (the definition of
            tests/physics/analyze.c still).
Sweep: CFL 0.1 0.2 0.3 0.4 0.6 0.8 1.0 1.5 2.0 for leapfrog, euler and heun; when even the
lowest fails, the CFL is halved (0.05, 0.025, 0.0125) until a run is stable. Full mode then
bisects between the last stable and the first failing CFL until they are 0.05 apart (below
0.1: until the failing one is at most 1.5 times the stable one). Largest stable CFL = the last stable CFL below the
first failure (a stable run above a failure is reported separately).

Outcomes: "stable"; "finished but wrong" (exit 0, sanity check fails: the value is in the
message); "detector fired" (exit 1 and stderr has "unstable: step N, t = ..., particle ...", the
message is that line); detector MISSES: "silent NaN" (exit 0 with a non-finite field or a particle
outside the tank in a snapshot), "timeout/hang" (killed by timeout), "error" (exit 1 without the
detector message), "crash" (any other exit status, e.g. a signal).

Other runs:
  perturbation  the still tank (leapfrog, cfl 0.2) with the particles.h5 positions of every fluid
                particle moved by uniform noise in [-0.1, 0.1] dx per axis (numpy seed 20240605),
                next to the unperturbed run: histories of RMS pressure error and max speed.
                Settles = exit 0, final RMS p error < 5 % and the max speed over the last quarter
                of the run below the max speed over the first quarter (decaying, not growing).
  field scale   the dam break at a = 10 m (column 10 m x 20 m, tank 150 m x 25 m), a/dx = 20,
                leapfrog cfl 0.2, to T = 3.15 (t = 2.25 s): outcome, max speed, front error
                against Koshizuka & Oka (RMS over T <= 3.1 as bench/dambreak2d.py) and the largest
                |Z - Z_1m| against the a = 1 m run of the sweep (Froude similarity: the same
                dimensionless flow).
  threads       the dam break (leapfrog, cfl 0.2) on 1 and on 2 threads (a/dx = 20; full mode
                also 40): max |difference| per field of the last snapshots, matched by id.

Writes OUT/stress.csv (one row per run), OUT/stress_perturb.csv (histories), OUT/stress_map.png
(outcome map), OUT/stress_perturb.png and OUT/stress.md. Exit status 1 when the detector missed a
failure, the thread runs differ, a non-sweep run failed, or the default (leapfrog, cfl 0.2) is
not stable; the reasons are printed as lines "stress: FAIL ...".
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import time

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

CFLS = [0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0]
INTEGRATORS = ["leapfrog", "euler", "heun"]
CASES = ["dambreak", "still"]
DB_A, DB_ADX, DB_TEND, DB_T_CHECK, DB_TOL = 1.0, 20, 0.5, 2.0, 0.20
ST_W, ST_TANK_H, ST_H, ST_DX, ST_TEND, ST_TOL = 1.0, 0.8, 0.5, 0.02, 1.0, 0.05
PERT_AMP, PERT_SEED = 0.1, 20240605
FIELD_A, FIELD_T_END = 10.0, 2.25
T_MAX_ERR = 3.1
KO = "koshizuka_oka_1996_exp_front.csv"
UNSTABLE_RE = re.compile(r"unstable: step \d+, t = \S+.*particle.*")
MISS = ("silent NaN/leak", "timeout/hang", "error", "crash")


# ------------------------------------------------------------------------------ case files
def tank_ini(header, dx, integ, cfl, t_end, out, tank, water):
    """A 2D case file of the stress runs: the comment lines header, dx (text), the integrator and
    cfl, the run's times, a tank box 0 0 TANK (open top) holding a water block 0 0 WATER."""
    return f"""{header}
[domain]
dim = 2
dx = {dx}

[numerics]
integrator = {integ}
cfl = {cfl:.10g}

[run]
t_end = {t_end:.10g}
output_interval = {out:.10g}
checkpoint_interval = {t_end:.10g}

[wall:tank]
box = 0 0 {tank}
open = top

[block:water]
box = 0 0 {water}
"""


def dambreak_ini(a, adx, t_end, out, integ, cfl):
    return tank_ini(f"; spate bench stress (bench/stress.py): 2D dam break, column a = {a:g} m x "
                    f"2a, tank 15a x 2.5a\n; (open top), a/dx = {adx}. Generated; do not edit.",
                    f"{a / adx:.10g}", integ, cfl, t_end, out, f"{15 * a:.10g} {2.5 * a:.10g}",
                    f"{a:.10g} {2 * a:.10g}")


def still_ini(t_end, out, integ, cfl):
    return tank_ini(f"; spate bench stress (bench/stress.py): 2D still tank {ST_W:g} m x "
                    f"{ST_TANK_H:g} m (open top),\n; water {ST_H:g} m deep, dx = {ST_DX:g}. "
                    "Generated; do not edit.", f"{ST_DX:g}", integ, cfl, t_end, out,
                    f"{ST_W:g} {ST_TANK_H:g}", f"{ST_W:g} {ST_H:g}")


def read_snap(path):
    with h5py.File(path, "r") as f:
        g = f["particles"]
        d = {k: g[k][:] for k in g}
        t = float(f.attrs["time"])
    if "kind" in d:
        keep = d["kind"] == 0
        d = {k: v[keep] for k, v in d.items()}
    return t, d


def finite_and_inside(files, box):
    """None when every field of every snapshot is finite and every particle inside box
    (x0, y0, x1, y1); else a description of the first problem."""
    x0, y0, x1, y1 = box
    for path in files:
        t, d = read_snap(path)
        for k, v in d.items():
            if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
                return f"non-finite {k} in {os.path.basename(path)} (t = {t:g})"
        out = (d["x"] < x0) | (d["x"] > x1) | (d["y"] < y0) | (d["y"] > y1)
        if out.any():
            return f"{int(out.sum())} particle(s) outside the tank in {os.path.basename(path)} (t = {t:g})"
    return None


def front_series(files, a):
    ts, z = [], []
    for path in files:
        t, d = read_snap(path)
        ts.append(t)
        z.append(float(d["x"].max()) / a)
    return np.array(ts) * math.sqrt(2 * bl.G / a), np.array(z)


def still_metrics(d):
    y, p = d["y"], d["p"]
    deep = y < ST_H - 3 * ST_DX
    e = (p[deep] - 1000.0 * bl.G * (ST_H - y[deep])) / (1000.0 * bl.G * ST_H)
    vmax = float(np.sqrt(d["vx"] ** 2 + d["vy"] ** 2).max())
    return float(np.sqrt(np.mean(e**2))), vmax


# ------------------------------------------------------------------------------ running
class Runner:
    def __init__(self, args):
        self.args = args
        self.rows = []
        self.fails = []
        self.ko = bl.read_reference(KO)[0]

    def solve(self, name, ini, threads=1, perturb=None, keep_snaps=False):
        """Builds and runs one case in RUNS/name. Returns a dict: rc, wall_s, err (the detector
        line or the stderr tail), files (snapshots, sorted), dir."""
        d = os.path.join(self.args.runs, name)
        if os.path.isdir(d):
            shutil.rmtree(d)
        os.makedirs(d)
        with open(os.path.join(d, "case.ini"), "w") as f:
            f.write(ini)
        r = subprocess.run([self.args.particles, "--quiet", "case.ini"], cwd=d,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{name}: spate-particles exit {r.returncode}: {r.stderr[-300:]}")
        if perturb is not None:
            perturb(os.path.join(d, "particles.h5"))
        env = dict(os.environ, OMP_WAIT_POLICY="passive")
        cmd = ["timeout", "-k", "5", str(self.args.timeout), self.args.solve, "--run", "run",
               "--threads", str(threads), "--quiet", "case.ini"]
        t0 = time.monotonic()
        with open(os.path.join(d, "solve.out"), "w") as fo, \
                open(os.path.join(d, "solve.err"), "w") as fe:
            rc = subprocess.run(cmd, cwd=d, stdout=fo, stderr=fe, env=env).returncode
        wall = time.monotonic() - t0
        with open(os.path.join(d, "solve.err")) as f:
            err = f.read()
        m = UNSTABLE_RE.search(err)
        files = bl.snapshot_files(os.path.join(d, "run"))
        return {"rc": rc, "wall_s": wall, "err": m.group(0) if m else err.strip()[-200:],
                "detector": m is not None, "files": files, "dir": d,
                "summary": bl.read_summary(os.path.join(d, "run"))}

    def classify(self, res, box):
        """(outcome, message) before the sanity check; outcome None = finished cleanly."""
        rc = res["rc"]
        if rc == 0:
            if res["summary"] is None:
                return "error", "exit 0 but no summary.txt"
            bad = finite_and_inside(res["files"], box)
            if bad:
                return "silent NaN/leak", bad
            return None, ""
        if rc in (124, 137):
            return "timeout/hang", f"killed after {self.args.timeout} s"
        if rc == 1 and res["detector"]:
            bad = finite_and_inside(res["files"][-1:], box) if res["files"] else "no snapshot kept"
            if bad:
                return "detector fired", res["err"] + f" [but the last kept snapshot: {bad}]"
            return "detector fired", res["err"]
        if rc == 1:
            return "error", "exit 1 without the detector message: " + res["err"].replace("\n", " ")
        return "crash", f"exit {rc}: " + res["err"].replace("\n", " ")

    def cleanup(self, res):
        if not self.args.keep:
            for p in res["files"]:
                os.remove(p)
            ck = os.path.join(res["dir"], "run", "checkpoint.h5")
            if os.path.exists(ck):
                os.remove(ck)

    def add_row(self, case, integ, cfl, outcome, msg, res, metric=math.nan, threads=1):
        s = res["summary"] or {}
        row = {"case": case, "integrator": integ, "cfl": cfl, "outcome": outcome,
               "message": msg, "wall_s": res["wall_s"], "threads": threads,
               "steps": s.get("steps", math.nan), "t_reached": s.get("t", math.nan),
               "metric": metric}
        self.rows.append(row)
        if outcome in MISS:
            self.fails.append(f"detector missed: {case} {integ} cfl {cfl:g}: {outcome}: {msg}")
        print(f"stress:   {case:<14} {integ:<8} cfl {cfl:<6g} {outcome:<18} {res['wall_s']:6.1f} s  {msg[:110]}",
              flush=True)
        return row

    # --- one sweep point
    def sweep_point(self, case, integ, cfl):
        name = f"{case}_{integ}_cfl{cfl:.4g}"
        if case == "dambreak":
            ini = dambreak_ini(DB_A, DB_ADX, DB_TEND, 0.025, integ, cfl)
            box = (0, 0, 15 * DB_A, 1e30)  # the open top is not a wall: only x and the floor
        else:
            ini = still_ini(ST_TEND, 0.1, integ, cfl)
            box = (0, 0, ST_W, 1e30)
        res = self.solve(name, ini)
        outcome, msg = self.classify(res, box)
        metric = math.nan
        if outcome is None:
            if case == "dambreak":
                T, Z = front_series(res["files"], DB_A)
                zref = float(np.interp(DB_T_CHECK, self.ko["T"], self.ko["Z"]))
                zs = float(np.interp(DB_T_CHECK, T, Z))
                metric = (zs - zref) / zref
                ok = abs(metric) <= DB_TOL
                msg = f"front Z(T=2) = {zs:.3f}, K&O {zref:.3f} ({100 * metric:+.1f} %)"
                if integ == "leapfrog" and abs(cfl - 0.2) < 1e-9:
                    self.db_ref = (T, Z)
            else:
                _, dlast = read_snap(res["files"][-1])
                metric, vmax = still_metrics(dlast)
                ok = metric < ST_TOL
                msg = f"RMS p error {100 * metric:.2f} % of rho0 g H, max speed {vmax:.3g} m/s"
            outcome = "stable" if ok else "finished but wrong"
        self.cleanup(res)
        self.add_row(case, integ, cfl, outcome, msg, res, metric)
        return outcome == "stable"

    def sweep(self, case, integ):
        tested = {}
        for c in CFLS:
            tested[c] = self.sweep_point(case, integ, c)
        c = CFLS[0]
        while not tested[c] and c > 0.015:
            c = round(c / 2, 6)
            tested[c] = self.sweep_point(case, integ, c)
        if self.args.mode == "full":
            while True:
                lo, hi = bracket(tested)
                if lo is None or hi is None:
                    break
                if (lo >= 0.1 and hi - lo <= 0.05 + 1e-9) or (lo < 0.1 and hi <= 1.5 * lo + 1e-9):
                    break
                mid = round(0.5 * (lo + hi), 4)
                if hi - lo <= 0.1 + 1e-9 and lo >= 0.1:
                    mid = round(lo + 0.05, 4)
                tested[mid] = self.sweep_point(case, integ, mid)
        return tested


def bracket(tested):
    """(largest stable CFL below the first failure, first failing CFL)."""
    lo = hi = None
    for c in sorted(tested):
        if tested[c]:
            lo = c
        else:
            hi = c
            break
    return lo, hi


# ------------------------------------------------------------------------------ main parts
def make_perturb(seed):
    def perturb(path):
        rng = np.random.default_rng(seed)
        with h5py.File(path, "r+") as f:
            g = f["particles"]
            fluid = g["kind"][:] == 0 if "kind" in g else np.ones(g["x"].shape, bool)
            for k in ("x", "y"):
                v = g[k][:]
                v[fluid] += rng.uniform(-PERT_AMP, PERT_AMP, int(fluid.sum())) * ST_DX
                g[k][...] = v
    return perturb


def run_perturbation(R, t_end):
    out = {}
    for label, pert in (("unperturbed", None), ("perturbed", make_perturb(PERT_SEED))):
        res = R.solve(f"still_{label}", still_ini(t_end, 0.05, "leapfrog", 0.2), perturb=pert)
        outcome, msg = R.classify(res, (0, 0, ST_W, 1e30))
        hist = []
        for p in res["files"]:
            t, d = read_snap(p)
            rms, vmax = still_metrics(d)
            hist.append((t, rms, vmax))
        h = np.array(hist) if hist else np.zeros((0, 3))
        settles = False
        if outcome is None and len(h) >= 8:
            n4 = max(1, len(h) // 4)
            first, last = h[1:n4 + 1], h[-n4:]
            settles = bool(last[:, 1].mean() < ST_TOL and last[:, 1].mean() < first[:, 1].mean()
                           and last[:, 2].max() < first[:, 2].max())
            outcome = "stable" if h[-1, 1] < ST_TOL else "finished but wrong"
            msg = (f"final RMS p error {100 * h[-1, 1]:.2f} % (last-quarter mean "
                   f"{100 * last[:, 1].mean():.2f} %), max speed {h[-1, 2]:.3g} m/s; "
                   f"{'settles' if settles else 'does not settle'}")
        R.cleanup(res)
        R.add_row(f"still_{label}", "leapfrog", 0.2, outcome, msg, res,
                  h[-1, 1] if len(h) else math.nan)
        out[label] = {"hist": h, "settles": settles, "outcome": outcome, "msg": msg,
                      "wall_s": res["wall_s"]}
    if out["perturbed"]["outcome"] in MISS or not out["perturbed"]["hist"].size:
        R.fails.append("perturbed still tank: " + str(out["perturbed"]["msg"]))
    out["t_end"] = t_end
    return out


def run_field(R):
    a = FIELD_A
    res = R.solve("dambreak_H20", dambreak_ini(a, DB_ADX, FIELD_T_END, 0.025 * math.sqrt(a),
                                              "leapfrog", 0.2))
    outcome, msg = R.classify(res, (0, 0, 15 * a, 1e30))
    info = {"outcome": outcome or "stable", "wall_s": res["wall_s"]}
    if outcome is None:
        T, Z = front_series(res["files"], a)
        vmax = 0.0
        for p in res["files"]:
            _, d = read_snap(p)
            vmax = max(vmax, float(np.sqrt(d["vx"] ** 2 + d["vy"] ** 2).max()))
        err, n = bl.rms_relative_error(T, Z, R.ko["T"], R.ko["Z"], T_MAX_ERR)
        zref = float(np.interp(DB_T_CHECK, R.ko["T"], R.ko["Z"]))
        z2 = float(np.interp(DB_T_CHECK, T, Z))
        info.update(vmax=vmax, err=err, n=n, z2=z2, z2err=(z2 - zref) / zref, T_end=T[-1],
                    steps=(res["summary"] or {}).get("steps"), c0_hint=10 * math.sqrt(2 * bl.G * 2 * a))
        if getattr(R, "db_ref", None) is not None:
            T1, Z1 = R.db_ref
            sel = T <= T1[-1] + 1e-9
            info["dz_1m"] = float(np.max(np.abs(Z[sel] - np.interp(T[sel], T1, Z1))))
        ok = abs(info["z2err"]) <= DB_TOL
        outcome = "stable" if ok else "finished but wrong"
        info["outcome"] = outcome
        msg = (f"max speed {vmax:.1f} m/s, front RMS error vs K&O {100 * err:.1f} % ({n} points), "
               f"Z(T=2) {z2:.3f} ({100 * info['z2err']:+.1f} %)")
    info["msg"] = msg
    R.cleanup(res)
    R.add_row("dambreak_H20", "leapfrog", 0.2, outcome, msg, res, info.get("err", math.nan))
    if outcome != "stable":
        R.fails.append(f"field-scale dam break: {outcome}: {msg}")
    return info


def run_threads(R, adxs):
    out = []
    for adx in adxs:
        snaps, rs = {}, {}
        for th in (1, 2):
            res = R.solve(f"threads_adx{adx}_{th}t", dambreak_ini(DB_A, adx, DB_TEND, 0.1,
                                                                  "leapfrog", 0.2), threads=th)
            outcome, msg = R.classify(res, (0, 0, 15 * DB_A, 1e30))
            outcome = outcome or "stable"
            if res["files"]:
                t, d = read_snap(res["files"][-1])
                o = np.argsort(d["id"])
                snaps[th] = (t, {k: v[o] for k, v in d.items()})
            rs[th] = res
            R.cleanup(res)
            R.add_row(f"dambreak_threads_adx{adx}", "leapfrog", 0.2, outcome,
                      msg or f"{th} thread(s)", res, threads=th)
        row = {"adx": adx, "wall1": rs[1]["wall_s"], "wall2": rs[2]["wall_s"],
               "steps1": (rs[1]["summary"] or {}).get("steps"),
               "steps2": (rs[2]["summary"] or {}).get("steps")}
        if 1 in snaps and 2 in snaps and rs[1]["rc"] == 0 and rs[2]["rc"] == 0:
            (t1, d1), (t2, d2) = snaps[1], snaps[2]
            row["t1"], row["t2"] = t1, t2
            row["diff"] = {}
            for k in ("x", "y", "vx", "vy", "rho", "p", "mass"):
                row["diff"][k] = float(np.max(np.abs(d1[k] - d2[k]))) if d1[k].shape == d2[k].shape else math.inf
            row["bitwise"] = bool(t1 == t2 and all(np.array_equal(d1[k], d2[k]) for k in d1))
            if not row["bitwise"]:
                R.fails.append(f"threads a/dx = {adx}: 1 and 2 threads differ: {row['diff']}")
        else:
            row["bitwise"] = False
            R.fails.append(f"threads a/dx = {adx}: a run failed")
        out.append(row)
    return out


# ------------------------------------------------------------------------------ outputs
COLORS = {"stable": "#2ca02c", "finished but wrong": "#ff7f0e", "detector fired": "#d62728",
          "silent NaN/leak": "#000000", "timeout/hang": "#7f7f7f", "error": "#9467bd", "crash": "#8c564b"}


def plot_map(rows, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.4), sharey=True)
    for ax, case in zip(axes, CASES):
        for j, integ in enumerate(INTEGRATORS):
            for r in rows:
                if r["case"] == case and r["integrator"] == integ:
                    ax.scatter(r["cfl"], j, s=90, marker="s", color=COLORS.get(r["outcome"], "c"),
                               edgecolors="k", linewidths=0.5)
        ax.set_xscale("log")
        ax.set_xticks([0.025, 0.05, 0.1, 0.2, 0.4, 1.0, 2.0])
        ax.set_xticklabels(["0.025", "0.05", "0.1", "0.2", "0.4", "1", "2"])
        ax.set_yticks(range(len(INTEGRATORS)))
        ax.set_yticklabels(INTEGRATORS)
        ax.set_ylim(-0.6, len(INTEGRATORS) - 0.4)
        ax.set_xlabel("CFL")
        ax.set_title({"dambreak": "2D dam break, a/dx = 20, 0.5 s",
                      "still": "2D still tank, dx = 0.02, 1 s"}[case])
        ax.grid(True, axis="x", alpha=0.3)
    seen = sorted({r["outcome"] for r in rows if r["case"] in CASES})
    handles = [plt.Line2D([], [], marker="s", ls="", color=COLORS.get(o, "c"), markeredgecolor="k",
                          label=o) for o in seen]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_perturb(pert, path):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for label, st in (("unperturbed", "-"), ("perturbed", "--")):
        h = pert[label]["hist"]
        if not len(h):
            continue
        axes[0].plot(h[:, 0], 100 * h[:, 1], st, label=label)
        axes[1].plot(h[:, 0], h[:, 2], st, label=label)
    axes[0].set_ylabel("RMS p error (% of rho0 g H)")
    axes[1].set_ylabel("max speed (m/s)")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("t (s)")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle(f"2D still tank, positions perturbed by +-{PERT_AMP:g} dx (seed {PERT_SEED})")
    bl.save_figure(fig, path, 110)


def write_outputs(R, args, sweeps, pert, field, threads, elapsed):
    os.makedirs(args.out, exist_ok=True)
    cols = ["case", "integrator", "cfl", "outcome", "message", "wall_s", "threads", "steps",
            "t_reached", "metric"]
    with open(os.path.join(args.out, "stress.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in R.rows:
            w.writerow([f"{r[c]:.6g}" if isinstance(r[c], float) else r[c] for c in cols])
    with open(os.path.join(args.out, "stress_perturb.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "t", "rms_p_error", "max_speed"])
        for label in ("unperturbed", "perturbed"):
            for t, e, v in pert[label]["hist"]:
                w.writerow([label, f"{t:.6g}", f"{e:.6g}", f"{v:.6g}"])
    plot_map(R.rows, os.path.join(args.out, "stress_map.png"))
    plot_perturb(pert, os.path.join(args.out, "stress_perturb.png"))

    L = ["## Stability stress", ""]
    L.append(f"Mode {args.mode}; {len(R.rows)} runs in {elapsed:.0f} s (1 thread each except the "
             "2-thread runs; wall times on a shared machine). Generated by `bench/stress.py`.")
    L.append("")
    L.append("Stable = exit 0 and the sanity check: dam break (a = 1 m, a/dx = 20, 0.5 s) front "
             "Z(T = 2) within 20 % of Koshizuka & Oka; still tank (1 m x 0.5 m deep, dx = 0.02, "
             "1 s) final RMS pressure error < 5 % of rho0 g H. Sweep "
             + ", ".join(f"{c:g}" for c in CFLS)
             + (", halved below 0.1 while even 0.1 fails" )
             + ("; bisected to 0.05." if args.mode == "full" else " (quick mode: no bisection)."))
    L.append("")
    L.append("### Largest stable CFL")
    L.append("")
    L.append("| integrator | dam break | first failure (dam break) | still tank | first failure (still tank) |")
    L.append("|---|---|---|---|---|")
    for integ in INTEGRATORS:
        cells = []
        for case in CASES:
            tested = sweeps[(case, integ)]
            lo, hi = bracket(tested)
            above = [c for c in sorted(tested) if hi is not None and c > hi and tested[c]]
            s = bl.fmt(lo, "g") if lo is not None else "none tested"
            if above:
                s += f" (stable again at {', '.join(f'{c:g}' for c in above)})"
            cells.append(s)
            if hi is None:
                cells.append("none up to 2")
            else:
                r = next(r for r in R.rows if r["case"] == case and r["integrator"] == integ
                         and r["cfl"] == hi)
                cells.append(f"{hi:g}: {r['outcome']} ({r['message'][:90]})")
        L.append(f"| {integ} | " + " | ".join(cells) + " |")
    L.append("")
    counts = {}
    for r in R.rows:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    L.append("Outcomes of all runs: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
             + ". Detector misses (silent NaN or leak, hang, exit without the message): "
             + (str(sum(counts.get(k, 0) for k in MISS)) if any(k in counts for k in MISS) else "none")
             + ". Every run: `bench/results/stress.csv`.")
    wrong = [r for r in R.rows if r["outcome"] == "finished but wrong"]
    if wrong:
        L.append("")
        L.append("Runs that finished (exit 0, finite fields, every particle in the tank) with a wrong "
                 "answer, which the detector does not see (its density band 0.8-1.2 rho0 allows "
                 "pressure errors up to 0.2 rho0 c0^2, many times rho0 g H):")
        L.append("")
        for r in wrong:
            L.append(f"- {r['case']}, {r['integrator']}, cfl {r['cfl']:g}: {r['message']}")
    L.append("")
    L.append("![outcome map](img/stress_map.png)")
    L.append("")
    L.append("### Random perturbation of the initial positions (still tank)")
    L.append("")
    L.append(f"Leapfrog, cfl 0.2, fluid positions moved by uniform noise in +-{PERT_AMP:g} dx "
             f"(seed {PERT_SEED}). Max speed over the first / last quarter of the run.")
    L.append("")
    L.append("| run | outcome | mean RMS p error, first quarter | mean RMS p error, last quarter | "
             "final RMS p error | max speed, first quarter (m/s) | max speed, last quarter (m/s) | "
             "settles |")
    L.append("|---|---|---|---|---|---|---|---|")
    for label in ("unperturbed", "perturbed"):
        p = pert[label]
        h = p["hist"]
        if len(h) >= 8:
            n4 = max(1, len(h) // 4)
            first, last = h[1:n4 + 1], h[-n4:]
            L.append(f"| {label} | {p['outcome']} | {100 * first[:, 1].mean():.2f} % | "
                     f"{100 * last[:, 1].mean():.2f} % | {100 * h[-1, 1]:.2f} % | "
                     f"{first[:, 2].max():.3g} | {last[:, 2].max():.3g} | "
                     f"{'yes' if p['settles'] else 'no'} |")
        else:
            L.append(f"| {label} | {p['outcome']} | — | — | — | — | — | no |")
    L.append("")
    L.append("Settles = last-quarter mean RMS p error < 5 % and below the first-quarter mean, and "
             "the last-quarter max speed below the first-quarter one (t = 0 excluded). Run length "
             f"{pert['t_end']:g} s. Histories: `bench/results/stress_perturb.csv`.")
    L.append("")
    L.append("![perturbation](img/stress_perturb.png)")
    L.append("")
    L.append("### Field-scale dam break (a = 10 m, H = 20 m)")
    L.append("")
    if "vmax" in field:
        L.append("| outcome | T reached | max speed (m/s) | front RMS error vs K&O (T <= 3.1) | "
                 "Z(T=2) error | max abs Z - Z(a = 1 m), T <= 2.2 | steps | wall (s) |")
        L.append("|---|---|---|---|---|---|---|---|")
        L.append(f"| {field['outcome']} | {field['T_end']:.2f} | {field['vmax']:.1f} | "
                 f"{100 * field['err']:.1f} % ({field['n']} points) | {100 * field['z2err']:+.1f} % | "
                 f"{bl.fmt(field.get('dz_1m'), '.3g')} | {bl.fmt(field.get('steps'), '.0f')} | "
                 f"{field['wall_s']:.1f} |")
    else:
        L.append(f"{field['outcome']}: {field['msg']}")
    L.append("")
    L.append("### 1 thread against 2 threads (dam break, leapfrog, cfl 0.2, 0.5 s)")
    L.append("")
    L.append("| a/dx | bitwise identical | max abs diff x | y | vx | vy | rho | p | mass | wall 1 thread (s) | wall 2 threads (s) |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in threads:
        dd = r.get("diff", {})
        L.append(f"| {r['adx']} | {'yes' if r['bitwise'] else 'NO'} | "
                 + " | ".join(bl.fmt(dd.get(k), ".3g") for k in ("x", "y", "vx", "vy", "rho", "p", "mass"))
                 + f" | {r['wall1']:.1f} | {r['wall2']:.1f} |")
    L.append("")
    if R.fails:
        L.append("**Problems:**")
        L.append("")
        for f_ in R.fails:
            L.append(f"- {f_}")
        L.append("")
    with open(os.path.join(args.out, "stress.md"), "w") as f:
        f.write("\n".join(L))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", choices=("quick", "full"), required=True)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--particles", required=True)
    ap.add_argument("--solve", required=True)
    ap.add_argument("--timeout", type=int, default=120, help="s per run")
    ap.add_argument("--keep", action="store_true", help="keep the snapshots")
    args = ap.parse_args()
    os.makedirs(args.runs, exist_ok=True)
    t0 = time.monotonic()
    R = Runner(args)
    R.db_ref = None
    sweeps = {}
    for case in CASES:
        for integ in INTEGRATORS:
            print(f"stress: sweep {case} {integ}", flush=True)
            sweeps[(case, integ)] = R.sweep(case, integ)
    for case in CASES:
        if not sweeps[(case, "leapfrog")].get(0.2):
            R.fails.append(f"{case}: the default (leapfrog, cfl 0.2) is not stable")
    print("stress: perturbed still tank", flush=True)
    pert = run_perturbation(R, 1.0 if args.mode == "quick" else 3.0)
    print("stress: field-scale dam break", flush=True)
    field = run_field(R)
    print("stress: 1 against 2 threads", flush=True)
    threads = run_threads(R, [20] if args.mode == "quick" else [20, 40])
    write_outputs(R, args, sweeps, pert, field, threads, time.monotonic() - t0)
    for f in R.fails:
        print("stress: FAIL " + f)
    print(f"stress: {len(R.rows)} runs in {time.monotonic() - t0:.0f} s")
    return 1 if R.fails else 0


if __name__ == "__main__":
    sys.exit(main())
