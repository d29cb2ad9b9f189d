"""Probe helpers shared by the Lobovsky 2D and the 3D dam-break benchmarks (bench/lobovsky2d.py,
bench/dambreak3d.py): pressure probes and water-level gauges read from the snapshot particles.

Pressure probe: SPH interpolation of the particle pressures at a point, Shepard-normalised,

    p(x) = sum_j p_j W(|x - x_j|, h) V_j / sum_j W(|x - x_j|, h) V_j,   V_j = m_j / rho_j,

over the fluid particles within the kernel support 2h of the point (cubic B-spline, the solver's
default kernel; its normalisation cancels). No particle within 2h: the probe is dry, p = 0.

Water-level gauge: in the vertical column of half-width dx around the gauge (|x - xg| < dx, and
|y - yg| < dx in 3D), the top of the water connected to the bed (no vertical gap over GAP_DX dx
between consecutive particles), plus dx/2; 0 when the column is dry. Everything here reads measured outputs; nothing is hard-coded."""
import math

import numpy as np

GAP_DX = 2.0


def cubic_w(q):
    """Cubic B-spline shape (unnormalised) of q = r/h: support q < 2."""
    q = np.asarray(q, float)
    w = np.zeros_like(q)
    a = q < 1.0
    b = (q >= 1.0) & (q < 2.0)
    w[a] = 1.0 - 1.5 * q[a] ** 2 + 0.75 * q[a] ** 3
    w[b] = 0.25 * (2.0 - q[b]) ** 3
    return w


def positions(fields, dim):
    """(N, dim) positions; the vertical axis is the last column (y in 2D, z in 3D)."""
    if dim == 2:
        return np.column_stack([fields["x"], fields["y"]])
    return np.column_stack([fields["x"], fields["y"], fields["z"]])


def shepard_pressure(pos, fields, points, h):
    """Shepard-normalised SPH pressure at each point (array (P, dim)); returns (P,) pressures
    and (P,) kernel sums sum_j W_ij V_j (the 'wetness' of the probe, ~1 inside the fluid)."""
    p = fields["p"]
    vol = fields["mass"] / fields["rho"]
    out = np.zeros(len(points))
    wet = np.zeros(len(points))
    dim = pos.shape[1]
    # normalisation of the cubic B-spline (1D: 2/3h, 2D: 10/(7 pi h^2), 3D: 1/(pi h^3))
    norm = 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h ** 3)
    for k, pt in enumerate(points):
        d = pos - pt
        # cheap box prefilter before the distances
        sel = np.all(np.abs(d) < 2.0 * h, axis=1)
        if not sel.any():
            continue
        r = np.sqrt(np.sum(d[sel] ** 2, axis=1))
        w = cubic_w(r / h) * vol[sel]
        sw = w.sum()
        if sw > 0:
            out[k] = float(np.dot(w, p[sel]) / sw)
            wet[k] = float(sw * norm)
    return out, wet


def water_level(pos, gauges, dx):
    """Water level (height of the free surface above z = 0) at each gauge: gauges is a list of
    horizontal positions (x,) in 2D or (x, y) in 3D. The top of the water column connected to
    the bed: the particles within dx of the gauge (horizontally), taken upwards from the bed,
    as long as each is within GAP_DX dx of the one below (the first within GAP_DX dx of the bed),
    plus dx/2; 0 when the column is dry. Spray, a jet flying over the gauge and water running
    along a roof are not counted (a plunging jet over an air cavity is not counted either)."""
    dim = pos.shape[1]
    horiz = pos[:, : dim - 1]
    z = pos[:, dim - 1]
    out = np.zeros(len(gauges))
    for k, g in enumerate(gauges):
        g = np.asarray(g, float)
        col = np.all(np.abs(horiz - g) < dx, axis=1)
        top = None
        for zi in np.sort(z[col]):
            if zi - (0.0 if top is None else top) > GAP_DX * dx:
                break
            top = zi
        out[k] = 0.0 if top is None else float(top) + 0.5 * dx
    return out


def first_peak(t, y):
    """(time, value) of the largest value of a series."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if len(y) == 0:
        return math.nan, math.nan
    i = int(np.argmax(y))
    return float(t[i]), float(y[i])


def particles_log(case_dir):
    """c0 (m/s), h (m) and the particle count as spate-particles reported them in
    CASE_DIR/particles.log (NaN where missing)."""
    import os
    import re
    out = {"c0": math.nan, "h": math.nan, "particles": math.nan}
    try:
        with open(os.path.join(case_dir, "particles.log")) as f:
            s = f.read()
    except OSError:
        return out
    for k, pat in (("c0", r"c0 ([0-9.eE+-]+) m/s"), ("h", r"\bh ([0-9.eE+-]+) m"),
                   ("particles", r"(\d+) particles")):
        m = re.search(pat, s)
        if m:
            out[k] = float(m.group(1))
    return out


def run_inputs(case_dir, dx):
    """(summary, particles_log(case_dir), h) of the run CASE_DIR/run: its summary.txt dict and
    the h spate-particles reported (1.3 dx when it did not); RuntimeError when the run has no
    summary.txt."""
    import os
    from benchlib import read_summary
    summ = read_summary(os.path.join(case_dir, "run"))
    if summ is None:
        raise RuntimeError("no summary.txt (the run failed)")
    info = particles_log(case_dir)
    return summ, info, info["h"] if math.isfinite(info["h"]) else 1.3 * dx


from benchlib import cell  # noqa: E402,F401  (kept for callers of probes.cell)
