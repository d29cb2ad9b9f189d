#!/usr/bin/python3
"""Analysis of the terrain benchmark: the demo dam break in a valley (bench/cases/80_terrain.sh).

Reads the runs RUNS/NAME (case.ini, front.log, particles.log, run.log, run.load, run/) given by
--runs-list NAME:DX and writes to OUT:
  terrain.csv      one row per dx: cost, speed, boundary sweeps, reflections, volumes, arrivals
  terrain_dx.png   run time and the volume through section x200 against dx
  terrain.md       the section of docs/benchmarks.md

Definitions (per run):
  particles: at t = 0 (first snapshot) and at the end (summary.txt; the outflow removes some);
  particle-steps/s, pair interactions/s, wall reflections, outflow volume: spate-solve's
      run/summary.txt;
  boundary sweeps per particle-step: the "N boundary sweeps" of the solver's "done:" line in
      run.log, divided by the particle-steps of the run (particle_steps_per_s x wall_s; the
      particle count falls as water leaves);
  volume in particles vs scene: spate-particles' line "NAME: V m3 in particles (scene: S m3, E %)"
      in particles.log (one per water body; the table sums them);
  section volume: the cumulative volume through section x200 in the last row of run/sections.csv;
  volume balance: (V_end + V_out - V_0) / V_0 with V_0 and V_end the sums of mass/rho0 over the
      fluid particles of the first and the last snapshot and V_out summary.txt's
      outflow_volume_m3 (rho0 = 1000, the default of the case);
  arrival at G2, G3: the first time in run/monitors.csv with depth_m >= THRESHOLD (0.05 m, the
      case's [outputs] threshold).
No reference data exists for this synthetic valley: the change of the section volume with dx is a
self-convergence indicator, not an error."""
import csv
import math
import os
import re
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

RHO0 = 1000.0
THRESHOLD = 0.05
SECTION = "x200"
GAUGES = ("G2", "G3")
VOL_RE = re.compile(r"(\S+): ([-+0-9.eE]+) m3 in particles \(scene: ([-+0-9.eE]+) m3")
SWEEP_RE = re.compile(r"done: .*?(\d+) boundary sweeps")


def read_text(path):
    try:
        with open(path, errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def body_volumes(case_dir):
    """Sum over the water bodies of (volume in particles, scene volume), from particles.log."""
    found = VOL_RE.findall(read_text(os.path.join(case_dir, "particles.log")))
    if not found:
        return math.nan, math.nan
    return sum(float(v) for _, v, _ in found), sum(float(s) for _, _, s in found)


def sweeps(case_dir):
    m = SWEEP_RE.findall(read_text(os.path.join(case_dir, "run.log")))
    return int(m[-1]) if m else None


def section_volume(run_dir):
    """(time, cumulative volume) of the last row of run/sections.csv for SECTION."""
    path = os.path.join(run_dir, "sections.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise RuntimeError(f"{path}: no rows")
    last = rows[-1]
    return float(last["time_s"]), float(last[f"{SECTION}_volume_m3"])


def arrivals(run_dir):
    """First time each gauge's depth reaches THRESHOLD (NaN: never)."""
    out = {g: math.nan for g in GAUGES}
    with open(os.path.join(run_dir, "monitors.csv"), newline="") as f:
        for r in csv.DictReader(f):
            g = r["id"]
            if g in out and math.isnan(out[g]) and r["depth_m"] not in ("", "nan"):
                if float(r["depth_m"]) >= THRESHOLD:
                    out[g] = float(r["time_s"])
    return out


def volumes(run_dir):
    """(first time, V_0, n_0, last time, V_end) from the snapshots (fluid particles)."""
    files = bl.snapshot_files(run_dir)
    if len(files) < 2:
        raise RuntimeError(f"{run_dir}: fewer than 2 snapshots")
    out = []
    for path in (files[0], files[-1]):
        with h5py.File(path, "r") as f:
            g = f["particles"]
            m = g["mass"][:]
            if "kind" in g:
                m = m[g["kind"][:] == 0]
            out.append((float(f.attrs["time"]), float(np.sum(m)) / RHO0, len(m)))
    return out[0][0], out[0][1], out[0][2], out[1][0], out[1][1]


def analyse(case_dir, dx, t_end):
    rdir = os.path.join(case_dir, "run")
    summ = bl.read_summary(rdir)
    if summ is None:
        raise RuntimeError("no run/summary.txt (a stage or the solver failed; see the bench output)")
    t0, v0, n0, t1, v1 = volumes(rdir)
    if t1 < t_end - 1e-6:
        raise RuntimeError(f"last snapshot at t = {t1:g} s < t_end = {t_end:g} s")
    vin, vscene = body_volumes(case_dir)
    ts, vsec = section_volume(rdir)
    arr = arrivals(rdir)
    nsw = sweeps(case_dir)
    psteps = summ["particle_steps_per_s"] * summ["wall_s"]
    vout = summ.get("outflow_volume_m3", math.nan)
    return dict(
        status="ok", particles_start=n0, particles_end=int(summ["particles"]),
        **bl.summary_row(summ), boundary_sweeps=nsw if nsw is not None else None,
        sweeps_per_particle_step=(nsw / psteps if nsw is not None and psteps > 0 else math.nan),
        wall_reflections=int(summ.get("reflections", 0)),
        volume_particles_m3=vin, volume_scene_m3=vscene,
        volume_particles_vs_scene=(vin / vscene - 1 if vscene > 0 else math.nan),
        section_time_s=ts, section_volume_m3=vsec,
        outflow_particles=int(summ.get("outflow_particles", 0)), outflow_volume_m3=vout,
        volume_start_m3=v0, volume_end_m3=v1,
        volume_balance_rel=(v1 + vout - v0) / v0 if v0 > 0 else math.nan,
        arrival_G2_s=arr["G2"], arrival_G3_s=arr["G3"], **bl.load_row(case_dir, "run"))


COLS = ["run", "dx", "status", "particles_start", "particles_end", "steps", "wall_s",
        "particle_steps_per_s", "pair_interactions_per_s", "threads", "boundary_sweeps",
        "sweeps_per_particle_step", "wall_reflections", "volume_particles_m3", "volume_scene_m3",
        "volume_particles_vs_scene", "section_time_s", "section_volume_m3", "outflow_particles",
        "outflow_volume_m3", "volume_start_m3", "volume_end_m3", "volume_balance_rel",
        "arrival_G2_s", "arrival_G3_s", "other_cores", "attempts"]


def plot(rows, path):
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: -r["dx"])
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    if ok:
        dx = [r["dx"] for r in ok]
        axs[0].plot(dx, [r["wall_s"] for r in ok], "o-")
        for r in ok:
            axs[0].annotate(f"{r['particles_start']:,} p", (r["dx"], r["wall_s"]), fontsize=8,
                            textcoords="offset points", xytext=(4, 4))
        axs[1].plot(dx, [r["section_volume_m3"] for r in ok], "s-", color="C1")
        for ax in axs:
            ax.set_xticks(dx)
    axs[0].set_ylabel("solver wall time (s)")
    axs[0].set_title("run time (30 s simulated)")
    axs[1].set_ylabel(f"volume through section {SECTION} by t_end (m³)")
    axs[1].set_title("self-convergence (no reference data)")
    for ax in axs:
        ax.set_xlabel("particle spacing dx (m)")
        ax.margins(x=0.1, y=0.12)
        ax.set_ylim(bottom=0)
        ax.invert_xaxis()
        ax.grid(alpha=0.3, which="both")
    fig.suptitle("terrain: dam break in the demo valley")
    bl.save_figure(fig, path, 110)


def sentences(ok, t_end):
    """The 3-5 sentences of the section, from the measured numbers."""
    F = bl.fmt
    s = ["No reference data exists for this synthetic valley (`tools/make_demo_data.sh` made "
         "the DEM), so nothing here is an accuracy error: the table shows cost and consistency."]
    if not ok:
        return s
    a, b = ok[0], ok[-1]
    if len(ok) > 1:
        s.append(f"From dx = {a['dx']:g} m to {b['dx']:g} m the particles grow from "
                 f"{a['particles_start']:,} to {b['particles_start']:,} and the solver's wall time "
                 f"from {a['wall_s']:.1f} s to {b['wall_s']:.1f} s "
                 f"({b['wall_s'] / a['wall_s']:.1f} x), at {a['particle_steps_per_s'] / 1e6:.3f} to "
                 f"{b['particle_steps_per_s'] / 1e6:.3f} M particle-steps/s.")
        f1, f2 = ok[-2], ok[-1]
        d = (f2["section_volume_m3"] / f1["section_volume_m3"] - 1
             if f1["section_volume_m3"] > 0 else math.nan)
        s.append(f"The volume through section {SECTION} by {t_end:g} s is "
                 + ", ".join(f"{r['section_volume_m3']:,.0f} m³" for r in ok)
                 + " and the arrival at G2 / G3 "
                 + ", ".join(f"{F(r['arrival_G2_s'], '.1f')} / {F(r['arrival_G3_s'], '.1f')} s"
                             for r in ok)
                 + " for dx = " + ", ".join(f"{r['dx']:g}" for r in ok) + " m; the section "
                 f"volume changes by {F(100 * d, '+.1f')} % between the "
                 f"{'two finest' if len(ok) > 2 else 'two'} spacings, a "
                 "self-convergence indicator (how far the answer still moves with dx), not an "
                 "error.")
    else:
        s.append(f"At dx = {a['dx']:g} m: {a['particles_start']:,} particles, "
                 f"{a['wall_s']:.1f} s, {a['section_volume_m3']:,.0f} m³ through section "
                 f"{SECTION}; one spacing gives no self-convergence indicator.")
    eb = max(abs(r["volume_balance_rel"]) for r in ok)
    vs = [100 * r["volume_particles_vs_scene"] for r in ok]
    s.append(f"The volume balance (start = in the domain at the end + outflow) holds to "
             f"{eb:.1e} relative (particles keep their mass; the outflow counts what leaves), and "
             f"the particles hold {min(vs):+.1f} to {max(vs):+.1f} % of the scene's body volume at "
             "t = 0 (round(depth/dx) particles per wet column: coarse spacings miss or add up to "
             "dx/2 per column of this shallow reservoir).")
    sw = [r for r in ok if math.isfinite(r["sweeps_per_particle_step"])]
    if sw:
        t = ("Full boundary ray sweeps per particle-step (one boundary update per step with the "
             "default leapfrog): "
             + ", ".join(f"{r['sweeps_per_particle_step']:.2f} at dx = {r['dx']:g} m" for r in sw)
             + " (the other particle-steps take the plane tables of the tiled-surface path or "
             "have no face within R, docs/architecture.md \"Terrain studies\")")
        fr = [r["sweeps_per_particle_step"] for r in sw]
        rate = [r["particle_steps_per_s"] for r in sw]
        if len(sw) > 1 and all(x > y for x, y in zip(fr, fr[1:])) and \
                all(x < y for x, y in zip(rate, rate[1:])):
            t += ("; the rate per particle-step rises as the sweeps become rarer at finer dx, "
                  "presumably because a support (R = 2h = 2.6 dx) that spans fewer 4 m DEM cells "
                  "passes the planarity test more often, so at coarse spacings the sweeps, not "
                  "the particle count, set the cost")
        s.append(t + ".")
    return s


def main():
    ap = bl.case_arguments(res=False, mode_default="full")
    ap.add_argument("--t-end", type=float, default=30.0)
    ap.add_argument("--runs-list", nargs="+", required=True, help="NAME:DX")
    args = ap.parse_args()

    rows, failed = [], []
    for spec in args.runs_list:
        name, dx = spec.split(":")
        row = {"run": name, "dx": float(dx), "status": "FAILED"}
        try:
            row.update(analyse(os.path.join(args.runs, name), float(dx), args.t_end))
        except Exception as ex:  # noqa: BLE001
            failed.append(f"dx = {float(dx):g} m: {ex}")
        rows.append(row)
    bl.write_csv(os.path.join(args.out, "terrain.csv"), COLS, rows)
    plot(rows, os.path.join(args.out, "terrain_dx.png"))

    F = bl.fmt
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: -r["dx"])
    md = ["## Terrain: dam break in the demo valley (3D, SA-SPH on a DEM)\n"]
    md.append(
        "The demo study (`pipelines/demo/case.ini`): the embedded DEM `data/demo/valley.tif` "
        "(80 x 40 cells of 4 m, UTM 32N), a reservoir at 121 m (up to 6 m deep) against a dam "
        f"removed at t = 0, run to {args.t_end:g} s with a snapshot every 1 s, the demo's "
        "`[outputs]` (gauges G1-G3, threshold 0.05 m) and section x200; the flood leaves the study "
        "area at its downstream edge (outflow). Per dx the front stages spate-dem, spate-extrude "
        "and spate-perimeter run untimed; spate-particles and the timed spate-solve run as in "
        "every case. Case files: `bench/results/runs/terrain/*/case.ini`.\n")
    md.append(
        "Columns: particles at t = 0 (at the end, after the outflow); boundary sweeps = full "
        "512-ray sweeps per particle-step; volume in particles against the scene's body volume at "
        f"t = 0; volume through section {SECTION} by t_end; outflow volume; volume balance = "
        "(V_end + V_out - V_0) / V_0 from the first and last snapshot (sum of mass/rho0); arrival "
        "= first time the depth at the gauge reaches 0.05 m (run/monitors.csv).\n")
    md.append("| dx (m) | particles | steps | wall (s) | particle-steps/s | pair interactions/s "
              "| sweeps per particle-step | wall reflections | particles vs scene volume "
              f"| volume through {SECTION} (m³) | outflow (m³) | volume balance | G2 arrival (s) "
              "| G3 arrival (s) | others' load |")
    md.append("|---:" * 15 + "|")
    for r in sorted(rows, key=lambda r: -r["dx"]):
        if r["status"] != "ok":
            md.append(bl.failed_row(f"{r['dx']:g}", 13))
            continue
        md.append(
            f"| {r['dx']:g} | {r['particles_start']:,} ({r['particles_end']:,}) | {r['steps']:,} "
            f"| {r['wall_s']:.1f} | {r['particle_steps_per_s'] / 1e6:.3f} M "
            f"| {r['pair_interactions_per_s'] / 1e6:.2f} M "
            f"| {F(r['sweeps_per_particle_step'], '.3f')} | {r['wall_reflections']:,} "
            f"| {r['volume_particles_m3']:,.0f} / {r['volume_scene_m3']:,.0f} m³ "
            f"({F(100 * r['volume_particles_vs_scene'], '+.1f')} %) "
            f"| {r['section_volume_m3']:,.0f} | {r['outflow_volume_m3']:,.0f} "
            f"| {F(r['volume_balance_rel'], '.1e')} | {F(r['arrival_G2_s'], '.1f')} "
            f"| {F(r['arrival_G3_s'], '.1f')} "
            f"| {bl.load_cell(r)} |")
    md.append("")
    md.append(" ".join(sentences(ok, args.t_end)) + "\n")
    md.append("![terrain: run time and section volume against dx](img/terrain_dx.png)\n")
    md.append("CSV: `bench/results/terrain.csv`.\n")
    bl.write_section(args.out, "terrain", md, failed)

    for r in ok:
        print(f"terrain: dx = {r['dx']:g} m: {r['particles_start']} particles, {r['steps']} steps, "
              f"{r['wall_s']:.1f} s; {SECTION} {r['section_volume_m3']:.0f} m3, outflow "
              f"{r['outflow_volume_m3']:.0f} m3, balance {r['volume_balance_rel']:.1e}, G2 "
              f"{F(r['arrival_G2_s'], '.1f')} s, G3 {F(r['arrival_G3_s'], '.1f')} s")
    return bl.exit_status("terrain", failed)


if __name__ == "__main__":
    sys.exit(main())
