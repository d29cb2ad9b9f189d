#!/usr/bin/python3
"""Analysis of the PySPH side-by-side benchmark (bench/cases/70_pysph.sh).

Reads, per a/dx, RUNS/adxN/spate (spate-solve run and summary.txt) and RUNS/adxN/pysph (PySPH's
dam_break_2d output: dam_break_2d_*.hdf5 and .info; exit status in pysph.load), both on PySPH's
geometry (tank 4 m x 4 m, column 1 m x 2 m, identical initial particle positions), and writes:
  pysph.csv           one row per (code, a/dx): outcome, particles, steps, wall time, rates, errors
  pysph_series_*.csv  per snapshot: t, T, Z_front, for each code and a/dx
  pysph_front.png     Z(T) of both codes with Koshizuka & Oka and Martin & Moyce
  pysph.md            the section of docs/benchmarks.md

Front = the largest x of any fluid particle, measured from the left wall (PySPH's wall-particle
layer is at x = 0 and its fluid starts at x = dx, so the wall face is taken at x = dx/2; spate's
wall is placed there): Z = (x_max - dx/2)/a, a = 1 m, T = t sqrt(2g/a). Front error = RMS over the
reference points with T <= 3.1 of (Z_sim - Z_ref)/Z_ref, Z_sim interpolated linearly in T
(bench/benchlib.py, the same code for both codes and for case 1).
A PySPH run counts as blown up from the first snapshot with a non-finite position or a fluid
particle outside [-0.5, 4.5] m in x or below -0.5 m in y (outside the tank)."""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

# this script is bench/pysph.py: keep its folder off the path so that `import pysph` finds PySPH
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != _here]
import pysph  # noqa: E402
import pysph.solver.utils  # noqa: E402

PYSPH_VERSION = getattr(pysph, "__version__", "?")

A = 1.0
T_MAX_ERR = 3.1
REFS = [
    ("ko", "koshizuka_oka_1996_exp_front.csv", "Koshizuka & Oka 1996", "o"),
    ("mm225", "martin_moyce_1952_n2_2_a2.25in_front.csv", "Martin & Moyce 1952, a = 2.25 in", "s"),
]
TANK = (-0.5, 4.5, -0.5)  # x range and floor of 'inside the tank' (m)
BLOWN_FRACTION = 0.01  # blown up: non-finite positions or more than 1 % of the fluid outside


def spate_row(cdir, adx, dx):
    run = os.path.join(cdir, "spate")
    row = {"code": "spate", "a_over_dx": adx, "dx": dx, "status": "FAILED"}
    summ = bl.read_summary(run)
    ld = bl.read_load(cdir, "spate")
    row.update(bl.load_row(cdir, "spate"))
    if summ is None:
        row["note"] = "no summary.txt: spate-solve failed (see spate.log)"
        return row, None

    def one(t, f):
        return float(np.max(f["x"]))

    t, xs = bl.snapshot_series(run, one)
    xs = np.array(xs)
    row.update(status="ok", particles=int(summ["particles"]), wall_particles=0,
               steps=int(summ["steps"]), t_reached=float(summ.get("t", t[-1])),
               wall_s=float(summ["wall_s"]), process_s=ld.get("real_s", math.nan),
               threads=int(summ["threads"]), snapshots=len(t))
    row["particle_steps_per_s"] = row["particles"] * row["steps"] / row["wall_s"]
    row["all_particle_steps_per_s"] = row["particle_steps_per_s"]
    return row, (t, xs)


def pysph_row(cdir, adx, dx, run="pysph"):
    from pysph.solver.utils import load

    rdir = os.path.join(cdir, run)
    row = {"code": "PySPH" if run == "pysph" else "PySPH (stock example)", "a_over_dx": adx,
           "dx": dx, "status": "FAILED"}
    ld = bl.read_load(cdir, run)
    rc = int(ld.get("exit", -1))
    row.update(exit=rc, **bl.load_row(cdir, run), process_s=ld.get("real_s", math.nan))
    files = sorted(glob.glob(os.path.join(rdir, "dam_break_2d_*.hdf5")) +
                   glob.glob(os.path.join(rdir, "dam_break_2d_*.npz")),
                   key=lambda p: int(os.path.splitext(p)[0].rsplit("_", 1)[1]))
    info = {}
    try:
        with open(os.path.join(rdir, "dam_break_2d.info")) as f:
            info = json.load(f)
    except (OSError, ValueError):
        pass
    if not files:
        row["status"] = "crashed"
        row["note"] = f"exit {rc}, no output"
        return row, None
    t, xs, counts = [], [], []
    blown = None
    nfl = nwall = 0
    for p in files:
        d = load(p)
        sd = d["solver_data"]
        fl = d["arrays"]["fluid"]
        x, y = fl.get("x"), fl.get("y")
        nfl = fl.get_number_of_particles()
        nwall = d["arrays"]["boundary"].get_number_of_particles()
        out = (x < TANK[0]) | (x > TANK[1]) | (y < TANK[2])
        n_out = int(out.sum())
        bad = (~np.isfinite(x)).any() or (~np.isfinite(y)).any() or \
            n_out > BLOWN_FRACTION * len(x)
        if n_out and "first_out_t" not in row:
            row["first_out_t"] = float(sd["t"])
        if bad and blown is None:
            blown = float(sd["t"])
        if blown is not None:
            continue  # the front is read only up to the blow-up
        t.append(float(sd["t"]))
        xs.append(float(np.max(x[~out])) if (~out).any() else math.nan)
        counts.append(int(sd["count"]))
    row["left_tank_at_end"] = n_out
    last = load(files[-1])["solver_data"]
    steps, t_last = int(last["count"]), float(last["t"])
    completed = bool(info.get("completed")) and rc == 0
    wall = float(info["cpu_time"]) if completed else math.nan
    row.update(particles=nfl, wall_particles=nwall, steps=steps, t_reached=t_last,
               wall_s=wall, snapshots=len(t),
               threads=int(os.environ.get("BENCH_THREADS", "2")))
    if completed and blown is None:
        row["status"] = "ok"
        if n_out:
            row["note"] = (f"{n_out} fluid particle(s) outside the tank at the end, the first "
                           f"from t = {row['first_out_t']:g} s (splash over a wall)")
    elif completed:
        row["status"] = "blew up"
        row["note"] = f"particles non-finite or outside the tank from t = {blown:g} s"
    else:
        row["status"] = "crashed"
        row["note"] = (f"exit {rc}" + (" (signal %d)" % (rc - 128) if rc > 128 else "") +
                       f"; last snapshot t = {t_last:g} s, step {steps}")
        if blown is not None:
            row["note"] += f"; particles non-finite or outside the tank from t = {blown:g} s"
        # rate up to the last snapshot is unknown (no timer): process time is an upper bound
    if math.isfinite(wall) and wall > 0:
        row["particle_steps_per_s"] = nfl * steps / wall
        row["all_particle_steps_per_s"] = (nfl + nwall) * steps / wall
    if len(t) < 2:
        return row, None
    return row, (np.array(t), np.array(xs))


def main():
    ap = bl.case_arguments()
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    refs = {k: bl.read_reference(fn)[0] for k, fn, _, _ in REFS}
    rows, curves, failed = [], {}, []
    for adx in args.res:
        dx = A / adx
        cdir = os.path.join(args.runs, f"adx{adx}")
        try:
            with open(os.path.join(cdir, "t_end")) as f:
                t_end = float(f.read())
        except (OSError, ValueError):
            t_end = math.nan
        runs = [("spate", spate_row), ("pysph", pysph_row)]
        if os.path.isfile(os.path.join(cdir, "pysph_stock.load")):
            runs.append(("pysph_stock", lambda c, a, d: pysph_row(c, a, d, "pysph_stock")))
        for key, fn in runs:
            try:
                row, cur = fn(cdir, adx, dx)
            except Exception as e:  # noqa: BLE001
                row, cur = {"code": key, "a_over_dx": adx, "dx": dx, "status": "FAILED",
                            "note": f"analysis: {e}"}, None
            row["t_end"] = t_end
            if key == "spate" and row["status"] != "ok":
                failed.append(f"spate a/dx = {adx}: {row.get('note', '')}")
            if cur is not None:
                t, xs = cur
                T = t * math.sqrt(2 * bl.G / A)
                Z = (xs - 0.5 * dx) / A
                curves[(key, adx)] = (T, Z)
                for k, _, _, _ in REFS:
                    e, n = bl.rms_relative_error(T, Z, refs[k]["T"], refs[k]["Z"], T_MAX_ERR)
                    # only when the run covers the whole error window
                    row[f"err_{k}"] = e if T[-1] >= T_MAX_ERR else math.nan
                    row[f"n_{k}"] = n
                with open(os.path.join(args.out, f"pysph_series_{key}_adx{adx}.csv"), "w",
                          newline="") as f:
                    w = csv.writer(f)
                    w.writerow(["t", "T", "x_max", "Z_front"])
                    for i in range(len(t)):
                        w.writerow([f"{t[i]:.6g}", f"{T[i]:.6g}", f"{xs[i]:.6g}", f"{Z[i]:.6g}"])
            rows.append(row)

    cols = ["code", "a_over_dx", "dx", "status", "particles", "wall_particles", "t_end",
            "t_reached", "steps", "wall_s", "process_s", "particle_steps_per_s",
            "all_particle_steps_per_s", "threads", "snapshots", "err_ko", "err_mm225", "n_ko",
            "n_mm225", "left_tank_at_end", "other_cores", "attempts", "exit", "note"]

    bl.write_csv(os.path.join(args.out, "pysph.csv"), cols, rows)

    # --- plot -----------------------------------------------------------------------------------
    colors = bl.resolution_colors(len(args.res), top=0.8)

    def fronts(ax):
        for c, adx in zip(colors, args.res):
            for key, ls, lab in (("spate", "-", "spate"), ("pysph", "--", "PySPH WCSPH"),
                                 ("pysph_stock", ":", "PySPH stock example")):
                if (key, adx) in curves:
                    T, Z = curves[(key, adx)]
                    ax.plot(T, Z, ls, color=c, label=f"{lab}, a/dx = {adx}")

    bl.front_figure(os.path.join(args.out, "pysph_front.png"), refs, REFS, T_MAX_ERR, fronts,
                    4.0, "dam break, PySPH geometry (tank 4a, right wall at Z ~ 4)",
                    dict(fontsize=7, loc="lower right"))

    # --- Markdown ---------------------------------------------------------------------------------
    F = bl.fmt
    md = ["## A peer side by side: PySPH dam_break_2d\n"]
    md.append(
        f"PySPH {PYSPH_VERSION} (Debian python3-pysph) runs its own `dam_break_2d` example "
        "(WCSPH, Wendland quintic kernel, h = 1.3 dx, PEC integrator, adaptive time step, c0 = "
        "10 sqrt(2 g 2 m) = 62.6 m/s, alpha 0.1, 4 layers of dummy wall particles) in its "
        "Koshizuka & Oka geometry: tank 4 m x 4 m, water column a = 1 m wide and 2 m high, dry "
        f"bed, with `--openmp` on {args.threads} threads, through `bench/pysph_dambreak.py`, which "
        "changes only (1) a snapshot every 0.01 s and (2) the particle mass and initial h, which "
        "the example derives from its built-in dx = 0.03 m whatever `--dx` says (so at another "
        "dx its particles would have the wrong mass and h/dx); the script sets m = rho0 dx² and "
        "h = 1.3 dx from the dx used. spate runs the same geometry in the same bench run: walls "
        "at the faces of PySPH's wall-particle layers (x = dx/2 and 4 - dx/2, y = dx/2), its "
        "block placed so that its particles start at exactly PySPH's positions (x = dx ... 1 + dx, "
        "y = dx ... 2 + dx: the column is really a + dx wide and 2a + dx high in both), c0 = "
        "62.6 m/s, every other setting at spate's defaults (as case 1). Same dx, end time and "
        "snapshot interval; the same analysis code for both.\n")
    md.append(
        "Front = the largest x of any fluid particle, measured from the left wall face "
        "(x = dx/2); Z = x/a, T = t sqrt(2g/a); front error = RMS relative error over the "
        f"reference points with T <= {T_MAX_ERR} (as case 1). Particles = fluid particles for "
        "both codes; PySPH also moves its wall particles (column 'wall'), spate has none (SA-SPH "
        "boundary segments). Wall time = each code's own time-loop timer, snapshot writing "
        "included (spate's summary.txt `wall_s`, PySPH's `Run took`); PySPH's Cython "
        "compilation is excluded (an untimed warm-up run at each dx compiles and caches it "
        "first). Particle-steps/s = fluid particles x steps / wall time.\n")
    md.append("### Measured\n")
    md.append("| a/dx | code | outcome | end time (s) | fluid particles (+ wall) | steps | wall (s) "
              "| particle-steps/s | (incl. wall particles) | front error vs K&O | vs M&M a = 2.25 in "
              "| others' load (cores) |")
    md.append("|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        st = r["status"] if r["status"] == "ok" else f"**{r['status']}**"
        if r.get("note"):
            st += f" ({r['note']})"
        parts = (f"{r['particles']:,}" + (f" (+{r['wall_particles']:,})" if r.get("wall_particles")
                                          else "")) if "particles" in r else "—"
        steps = f"{r['steps']:,}" if "steps" in r else "—"
        md.append(f"| {r['a_over_dx']} | {r['code']} | {st} | {F(r.get('t_end'), 'g')} | {parts} "
                  f"| {steps} | ")
        md[-1] += (f"{F(r.get('wall_s'), '.1f')} "
                   f"| {F(r.get('particle_steps_per_s', math.nan) / 1e6, '.2f')} M "
                   f"| {F(r.get('all_particle_steps_per_s', math.nan) / 1e6, '.2f')} M "
                   f"| {F(100 * r.get('err_ko', math.nan), '.1f')} % "
                   f"| {F(100 * r.get('err_mm225', math.nan), '.1f')} % "
                   f"| {bl.load_cell(r)} |")
    md.append("")
    md.append(
        "Others' load: cores other processes kept busy during the timed run (as case 1); rates "
        "from rows with a load above ~0.1 are not representative. Front errors are left out "
        f"(—) when a run did not reach T = {T_MAX_ERR}; a PySPH run that crashed or blew up has "
        "no wall time (its timer reports only on completion).\n")
    if any(r["a_over_dx"] >= 80 for r in rows):
        md.append("a/dx >= 80 runs end at the shorter end time in the table (both codes), past the "
                  "error window, to keep the bench inside its budget.\n")
    md.append("![PySPH and spate fronts](img/pysph_front.png)\n")
    md.append("CSV: `bench/results/pysph.csv`, `pysph_series_*.csv` (front per snapshot).\n")
    bl.write_section(args.out, "pysph", md, failed)

    for r in rows:
        print(f"pysph: a/dx = {r['a_over_dx']} {r['code']}: {r['status']} {r.get('note', '')}; "
              f"{r.get('particles', '?')} particles, {r.get('steps', '?')} steps, wall "
              f"{F(r.get('wall_s'), '.1f')} s, {F(r.get('particle_steps_per_s', math.nan) / 1e6, '.2f')} M "
              f"particle-steps/s; front error K&O {F(100 * r.get('err_ko', math.nan), '.1f')} %, "
              f"M&M {F(100 * r.get('err_mm225', math.nan), '.1f')} %")
    return bl.exit_status("pysph", failed)


if __name__ == "__main__":
    sys.exit(main())
