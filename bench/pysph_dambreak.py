#!/usr/bin/python3
"""PySPH's own dam_break_2d example (pysph.examples.dam_break_2d, Debian python3-pysph), run for
the spate bench (bench/cases/70_pysph.sh). Everything is the example's (geometry:
the Koshizuka & Oka tank 4 m x 4 m, column 1 m x 2 m; scheme WCSPH, Wendland quintic kernel, PEC
integrator, adaptive time step, dummy wall particles) except two things:

1. Snapshots every --output-dt seconds (default 0.01 s, as spate's case 1), so that the surge
   front can be read per snapshot; the example itself writes only at t = 0.4, 0.6, 0.8, 1.0 and
   every --pfreq steps (the bench passes a huge --pfreq so only these times are written).
2. The example computes the particle mass m = dx^2 rho0 and the initial smoothing length
   h = 1.3 dx from its module-level dx = 0.03 m, not from --dx (its --dx only changes the
   spacing). At any other dx that gives the wrong mass and h/dx (e.g. h = 0.78 dx at dx = 0.05,
   3.1 dx at dx = 0.0125). By default this script sets m = dx^2 rho0 and h = hdx dx from the dx
   actually used, as the example does at its own dx = 0.03; --stock keeps the example's values.

Usage: pysph_dambreak.py --dx DX --tf T --openmp -d OUTDIR [--output-dt 0.01] [--stock] [...]
(any option of the PySPH example/application is passed through)."""
import os
import sys

# bench/pysph.py (the analysis script next to this one) would shadow the pysph package
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != _here]

import numpy as np  # noqa: E402

from pysph.examples import dam_break_2d as db


class BenchDamBreak2D(db.DamBreak2D):
    def add_user_options(self, group):
        super().add_user_options(group)
        group.add_argument("--output-dt", action="store", type=float, dest="output_dt",
                           default=0.01, help="snapshot interval (s)")
        group.add_argument("--stock", action="store_true", dest="stock", default=False,
                           help="keep the example's m and h (computed from dx = 0.03)")

    def configure_scheme(self):
        tf = self.options.final_time if self.options.final_time is not None else 2.5
        n = int(round(tf / self.options.output_dt))
        times = self.options.output_dt * np.arange(1, n + 1)
        orig = self.scheme.configure_solver

        def with_times(**kw):
            kw["output_at_times"] = times
            return orig(**kw)

        self.scheme.configure_solver = with_times
        try:
            super().configure_scheme()
        finally:
            self.scheme.configure_solver = orig

    def create_particles(self):
        arrays = super().create_particles()
        if not self.options.stock:
            for pa in arrays:
                pa.h[:] = self.h
                pa.m[:] = self.dx ** 2 * db.ro
        fl = [pa for pa in arrays if pa.name == "fluid"][0]
        bd = [pa for pa in arrays if pa.name == "boundary"][0]
        print(f"pysph_dambreak: dx {self.dx:g}, h {float(fl.h[0]):g}, m {float(fl.m[0]):g}, "
              f"{fl.get_number_of_particles()} fluid + {bd.get_number_of_particles()} wall "
              f"particles, c0 {self.co:g}, stock {self.options.stock}")
        return arrays


if __name__ == "__main__":
    app = BenchDamBreak2D(fname="dam_break_2d")
    app.run()
