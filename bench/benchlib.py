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
