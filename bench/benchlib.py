"""Shared helpers of the spate benchmark scripts (bench/*.py): reading spate-solve's outputs
(summary.txt, snapshots), the reference CSV files of data/reference/, and the error measures.

Everything here reads measured outputs; nothing is hard-coded."""
import glob
import math
import os

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFDIR = os.path.join(ROOT, "data", "reference")
G = 9.81  # |g| of the cases (the case files leave gravity at its default, 0 -9.81)


def read_summary(run_dir):
    """spate-solve's DIR/summary.txt as a dict of floats (None when the run has none)."""
    path = os.path.join(run_dir, "summary.txt")
    if not os.path.isfile(path):
        return None
    out = {}
    with open(path) as f:
        for line in f:
            if "=" not in line:
                continue
            k, v = (s.strip() for s in line.split("=", 1))
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
    return out


def read_load(case_dir, run):
    """bench/run.sh's DIR/RUN.load (other_cores, waited_s, real_s, attempts) as a dict."""
    out = {}
    try:
        with open(os.path.join(case_dir, run + ".load")) as f:
            for line in f:
                if "=" in line:
                    k, v = (s.strip() for s in line.split("=", 1))
                    out[k] = float(v)
    except (OSError, ValueError):
        pass
    return out


def read_reference(name):
    """A data/reference/ CSV: '#' header lines (the source), one line of column names, numbers.
    Returns (columns dict name -> array, header text)."""
    path = os.path.join(REFDIR, name)
    header, names, rows = [], None, []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                header.append(line[1:].strip())
            elif names is None:
                names = [s.strip() for s in line.split(",")]
            else:
                rows.append([float(s) for s in line.split(",")])
    a = np.array(rows, dtype=float)
    return {n: a[:, i] for i, n in enumerate(names)}, "\n".join(header)


def snapshot_files(run_dir):
    return sorted(glob.glob(os.path.join(run_dir, "snap_*.h5")))


def snapshot_series(run_dir, fn):
    """Calls fn(t, fields) on every snapshot of a run (fields: dict of numpy arrays of the fluid
    particles: x, y, z, vx, vy, vz, rho, p, mass, id) and returns (times, [fn results])."""
    ts, vals = [], []
    for path in snapshot_files(run_dir):
        with h5py.File(path, "r") as f:
            t = float(f.attrs["time"])
            g = f["particles"]
            keep = None
            if "kind" in g:
                keep = g["kind"][:] == 0
            fields = {}
            for k in ("x", "y", "z", "vx", "vy", "vz", "rho", "p", "mass", "id"):
                if k in g:
                    v = g[k][:]
                    fields[k] = v[keep] if keep is not None else v
        ts.append(t)
        vals.append(fn(t, fields))
    return np.array(ts), vals


def rms_relative_error(t_sim, y_sim, t_ref, y_ref, t_max=None):
    """RMS over the reference points with t_ref <= t_max (and inside the simulated range) of
    (y_sim(t_ref) - y_ref) / y_ref, y_sim interpolated linearly in t. Returns (error, points)."""
    t_ref = np.asarray(t_ref, float)
    y_ref = np.asarray(y_ref, float)
    sel = (t_ref >= t_sim[0] - 1e-12) & (t_ref <= t_sim[-1] + 1e-12)
    if t_max is not None:
        sel &= t_ref <= t_max
    if not sel.any():
        return math.nan, 0
    ys = np.interp(t_ref[sel], t_sim, y_sim)
    rel = (ys - y_ref[sel]) / y_ref[sel]
    return float(np.sqrt(np.mean(rel**2))), int(sel.sum())


def rms_abs_error(t_sim, y_sim, t_ref, y_ref):
    """RMS and max over the reference points inside the simulated range of |y_sim(t) - y_ref|."""
    t_ref = np.asarray(t_ref, float)
    y_ref = np.asarray(y_ref, float)
    sel = (t_ref >= t_sim[0] - 1e-12) & (t_ref <= t_sim[-1] + 1e-12)
    if not sel.any():
        return math.nan, math.nan, 0
    d = np.interp(t_ref[sel], t_sim, y_sim) - y_ref[sel]
    return float(np.sqrt(np.mean(d**2))), float(np.max(np.abs(d))), int(sel.sum())


def fmt(v, spec):
    """Formats a number for a Markdown table; missing values as an em dash."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return format(v, spec)


def cell(v):
    """A CSV cell: floats with 6 significant digits, missing values empty."""
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.6g}"
    return str(v)


def write_csv(path, cols, rows):
    """Writes rows (dicts) as a CSV with the columns cols, missing keys as empty cells."""
    import csv
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([cell(r.get(c)) for c in cols])


# --- the analysis scripts' shared plumbing ----------------------------------------------------
def case_arguments(res=True, mode_default=None):
    """An ArgumentParser with the options bench/cases/*.sh give every analysis script: --mode
    (required unless mode_default), --runs, --out and, with res, --res N [N ...]."""
    import argparse
    ap = argparse.ArgumentParser()
    if mode_default is None:
        ap.add_argument("--mode", required=True)
    else:
        ap.add_argument("--mode", default=mode_default)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--out", required=True)
    if res:
        ap.add_argument("--res", type=int, nargs="+", required=True)
    return ap


def summary_row(summ):
    """The cost columns of a run from its read_summary dict: particles, steps, wall_s,
    particle_steps_per_s, pair_interactions_per_s (NaN when absent) and threads (0 when absent)."""
    return dict(particles=int(summ["particles"]), steps=int(summ["steps"]),
                wall_s=summ["wall_s"], particle_steps_per_s=summ["particle_steps_per_s"],
                pair_interactions_per_s=summ.get("pair_interactions_per_s", math.nan),
                threads=int(summ.get("threads", 0)))


def load_row(case_dir, run):
    """The load columns of a timed run from DIR/RUN.load: other_cores (NaN when unknown) and
    attempts (1 when unknown)."""
    ld = read_load(case_dir, run)
    return {"other_cores": ld.get("other_cores", math.nan), "attempts": int(ld.get("attempts", 1))}


def load_cell(r):
    """The 'others' load (cores)' text of a row: other_cores, '(repeated)' when run twice."""
    return f"{fmt(r.get('other_cores'), '.2f')}{' (repeated)' if r.get('attempts', 1) > 1 else ''}"


def cost_cells(r, rate=".2f"):
    """A table row's 'particles | steps | wall (s) | particle-steps/s' cells (rate: the format of
    the M particle-steps/s), each opened by '| '."""
    return (f"| {r['particles']:,} | {r['steps']:,} | {r['wall_s']:.1f} "
            f"| {r['particle_steps_per_s'] / 1e6:{rate}} M ")


def cost_text(r, rate=".2f"):
    """'N particles, N steps, W s' of a row for the console, then ', R M particle-steps/s' in the
    format rate (rate None: without it)."""
    text = f"{r['particles']} particles, {r['steps']} steps, {r['wall_s']:.1f} s"
    if rate is None:
        return text
    return text + f", {r['particle_steps_per_s'] / 1e6:{rate}} M particle-steps/s"


def failed_row(label, cells):
    """A table row for a failed run: its label, **FAILED**, then `cells` empty cells."""
    return f"| {label} | **FAILED** " + "| " * cells + "|"


def with_curves(colors, res, curves):
    """(colour, resolution, curve) for each resolution of res that has a curve, the colours
    matched to res by position."""
    return [(c, n, curves[n]) for c, n in zip(colors, res) if n in curves]


def snapshot_array(run_dir, fn, least=2):
    """snapshot_series with fn returning a row of numbers per snapshot: (times, 2D array);
    RuntimeError when the run has fewer than `least` snapshots."""
    t, vals = snapshot_series(run_dir, fn)
    if len(t) < least:
        raise RuntimeError(f"{run_dir}: fewer than {least} snapshots")
    return t, np.array(vals, dtype=float)


def resolution_colors(n, top=0.85):
    """n colours of the viridis map from 0 to top, one per resolution (at least one)."""
    import matplotlib.pyplot as plt
    return plt.cm.viridis(np.linspace(0.0, top, max(1, n)))


def save_figure(fig, path, dpi):
    """Lays fig out tightly, writes it to path at dpi and closes it."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def stacked_panels(path, titles, xlabel, ylabel, height, draw, legend_ncol=1):
    """A column of panels sharing x, 10 wide and `height` high each: panel k is drawn by
    draw(ax, k) and titled titles[k], the first holds the legend; saved to path at 100 dpi."""
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(len(titles), 1, figsize=(10, height * len(titles)), sharex=True)
    for k, (ax, title) in enumerate(zip(axs, titles)):
        draw(ax, k)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, ncol=legend_ncol)
    axs[-1].set_xlabel(xlabel)
    save_figure(fig, path, 100)


def front_figure(path, refs, ref_specs, t_max_err, draw, wall_z, title, legend):
    """The dam-break surge front Z(T): the reference points (refs[key], ref_specs rows key, file,
    label, marker) and draw(ax) the runs, in full (wall at Z = wall_z, title, legend kwargs) and
    zoomed on the error window T <= t_max_err; saved to path at 110 dpi."""
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, zoom in zip(axs, (False, True)):
        for (k, _, lab, mk) in ref_specs:
            ax.plot(refs[k]["T"], refs[k]["Z"], mk, mfc="none", color="k", label=lab)
        draw(ax)
        ax.axvline(t_max_err, color="0.6", ls=":", lw=1)
        ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
        ax.set_ylabel(r"$Z = x_{front}/a$")
        ax.grid(alpha=0.3)
        if zoom:
            ax.set_xlim(0, 3.4)
            ax.set_ylim(0.8, 4.2)
            ax.set_title(f"zoom: the error window T <= {t_max_err}")
        else:
            ax.axhline(wall_z, color="0.6", ls="--", lw=1)
            ax.set_title(title)
            ax.legend(**legend)
    save_figure(fig, path, 110)


def write_section(out_dir, name, md, failed):
    """Writes OUT_DIR/NAME.md, the case's section of docs/benchmarks.md: the lines md, then a
    '**Failures:**' line when failed (messages) is not empty."""
    if failed:
        md.append("**Failures:** " + "; ".join(failed) + "\n")
    with open(os.path.join(out_dir, name + ".md"), "w") as f:
        f.write("\n".join(md) + "\n")


def exit_status(name, failed):
    """Prints each failure as 'NAME: FAILED: message' on stderr; returns the script's exit
    status: 1 when any failed, else 0."""
    import sys
    for m in failed:
        print(f"{name}: FAILED: {m}", file=sys.stderr)
    return 1 if failed else 0
