"""Wall time to steady state and error, time-dependent route (grid ladder, Jacobian variants) vs BVP route.

Writes benchmarks/column.json.  Reference: the BVP at tol 1e-10 (its own error ~1e-9); the
time-dependent error is max|x1 - x1_ref| and max|T - T_ref| at the cell centres (O(dz^2)).
Expected run time ~1 min on one core.  Usage: python scripts/bench_column.py [--quick]
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import numpy as np

from granhydro.column.steady import ColumnSetup, solve_column
from granhydro.hydro.scenes.column import integrate_to_steady
from granhydro.hydro.finite_volume.equations_column import column_parameters, profiles
from granhydro.kinetic import Mixture

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main(quick: bool = False) -> dict:
    mix = Mixture.create(3, mass_ratio=4.0, size_ratio=1.5, alpha=0.7, x_1=0.3)
    kw = dict(driving="stochastic", particles_per_area=10.0, gravity=1.0, top="fixed", temperature_ratio=0.5)
    setup = ColumnSetup(mix, kw["driving"], kw["particles_per_area"], kw["gravity"], kw["top"], kw["temperature_ratio"])
    ref = solve_column(mix, tol=1e-10, **kw)
    out = {"case": {"mixture": mix.as_dict(), **kw}, "reference": "solve_bvp tol 1e-10", "time_dependent": [], "bvp": []}
    grids = (16, 32, 64) if quick else (16, 32, 64, 128, 256)
    for N in grids:
        cp = column_parameters(setup, N)
        for jac in ("coloured", "sparsity") if N <= 64 else ("coloured",):
            t0 = time.perf_counter()
            sr = integrate_to_steady(cp, t_max=5000.0, check_interval=2.5 * setup.depth, steady_tol=1e-8,
                                     rtol=1e-7, atol=1e-10, jacobian=jac)
            wall = time.perf_counter() - t0
            p = profiles(sr.y, cp)
            r = ref.interpolate(p["z"])
            rec = {"n_cells": N, "jacobian": jac, "wall_time_s": wall, "rhs_evaluations": sr.rhs_evaluations,
                   "t_steady": sr.t, "reached": sr.reached, "criterion": sr.criterion,
                   "error_x1": float(np.max(np.abs(p["x1"] - r["x1"]))), "error_T": float(np.max(np.abs(p["T"] - r["T"])))}
            out["time_dependent"].append(rec)
            print(rec, flush=True)
    z = np.linspace(0, 1, 401)
    rz = ref.interpolate(z)
    for tol in (1e-4, 1e-6, 1e-8):
        t0 = time.perf_counter()
        sol = solve_column(mix, tol=tol, **kw)
        wall = time.perf_counter() - t0
        s = sol.interpolate(z)
        rec = {"tol": tol, "wall_time_s": wall, "nodes": sol.diagnostics.nodes,
               "error_x1": float(np.max(np.abs(s["x1"] - rz["x1"]))), "error_T": float(np.max(np.abs(s["T"] - rz["T"])))}
        out["bvp"].append(rec)
        print(rec, flush=True)
    (ROOT / "benchmarks").mkdir(exist_ok=True)
    (ROOT / "benchmarks" / "column.json").write_text(json.dumps(out, indent=2))
    from plot_benchmarks import plot_column  # scripts/ is on sys.path when the script runs
    plot_column(out, ROOT / "benchmarks" / "column.png")
    return out


if __name__ == "__main__":
    main("--quick" in sys.argv)
