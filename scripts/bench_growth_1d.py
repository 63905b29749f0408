"""Benchmark: wall time to reach relative growth-rate errors, both discretizations of the 1D box.

Problem: the bundled 1D mode cases (cases/hcs_1d_transverse.toml: shear mode, Eq. 8.20;
cases/hcs_1d_longitudinal.toml: longitudinal branch 0, Eq. 8.28) for the review's Fig. 7 mixture
(d = 3, m1/m2 = 4, sigma1/sigma2 = 1, alpha = 0.9, x1 = 0.2), mode n = 1 at k = k_c/2, t_end = 20
collision times.  Error = |s_sim - Re s|/|Re s| against the continuum eigenvalue.

* finite_volume (solver granhydro-rk4): the modified-wavenumber error O((k dx)^2) plus a ~1e-8
  nonlinear floor (amplitude 1e-4); for each target (1e-3, 1e-4, 1e-5) the cheapest grid is
  predicted from the grid theory (eigenvalue of M_h(k)) and confirmed by running (cfl 0.9, then
  0.5).  1e-6 would need N ~ 1500 and minutes (not run).
* spectral (ETDRK4, 2/3 dealiasing): no modified wavenumber; the linear mode is propagated
  exactly, so the error is the nonlinear remainder (relative ~ amplitude^2: 7e-9 / 2e-8 at the
  cases' 1e-4) plus the fit; the amplitude is set to 1e-6 here (stated in the JSON).  Candidates
  N in (8, 12, 16, 24) x n_samples in (20, 50, 200) (the step is the output interval or
  4 cfl dx/c_s); targets 1e-6 and 1e-8 (issue 11: <= 0.1 s and <= 0.3 s warm).

Wall time = the whole run_box_1d call (coefficient table, setup, kernel load from the disk cache,
stepping), median of --repeats; stepping and compile (cache load) beside it.  A fixed numpy
workload (LU solve of a 300 x 300 system and a 256^2 FFT, 10 times) is timed in the same run
(``numpy_reference_s``) so that the times can be compared across machines.  Writes
benchmarks/growth_1d.json and .png; prints a summary.  Not a timed test; ~1 min on 2 cores.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import pathlib
import platform
import statistics
import time

import numpy as np

from granhydro.analysis.growth import _theory, theory_grid_curve
from granhydro.cases import load_case
from granhydro.hydro.scenes.box1d import _setup, run_box_1d

import sys  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))  # scripts/_bench.py, also when a test imports this file
from _bench import reference_solve_fft as numpy_reference  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
TARGETS = (1e-3, 1e-4, 1e-5)
SPECTRAL_TARGETS = (1e-6, 1e-8)
SPECTRAL_N = (8, 12, 16, 24)
SPECTRAL_SAMPLES = (20, 50, 200)
SPECTRAL_AMPLITUDE = 1e-6
CANDIDATE_N = (16, 24, 32, 40, 48, 64, 80, 96, 112, 128, 160, 192, 224, 256, 320, 384, 448, 512, 640, 768, 1024)
CFLS = (0.9, 0.5)


def predicted_error(case: dict, N: int) -> float:
    data = copy.deepcopy(case)
    data["scene"]["n_cells"] = N
    su = _setup(data)
    mix, tc, mode, n_mode, L, dx, init = su.mixture, su.transport, su.mode, su.n_mode, su.length, su.dx, su.initial
    branch = "transverse" if mode == "transverse" else int(init.get("branch", 0))
    k = 2.0 * math.pi * n_mode / L
    exact = float(_theory(tc, branch, np.array(k)))
    return abs(float(theory_grid_curve(tc, branch, np.array([k]), dx)[0]) - exact) / abs(exact)




def spectral_case(case: dict, N: int, n_samples: int) -> dict:
    data = copy.deepcopy(case)
    data["scene"].update(n_cells=N, discretization="spectral")
    data["run"].pop("solver", None)
    data["run"].update(n_samples=n_samples, dt=0.0)
    data["initial"]["amplitude"] = SPECTRAL_AMPLITUDE
    return data


def run_spectral(case: dict, N: int, n_samples: int) -> dict:
    data = spectral_case(case, N, n_samples)
    t0 = time.perf_counter()
    res = run_box_1d(data, None)
    wall = time.perf_counter() - t0
    s = res.summary
    return {"n_cells": N, "n_samples": n_samples, "dt": s["run"]["dt"], "steps": s["run"]["steps"],
            "wall_time_s": wall, "stepping_time_s": s["stepping_time_s"], "compile_time_s": s["compile_time_s"],
            "relative_error": s["growth"][0]["relative_error"], "relative_error_grid": s["growth"][0]["relative_error_grid"]}


def spectral_rows(case: dict, name: str, repeats: int) -> list[dict]:
    run_spectral(case, 16, 20)  # warm-up: load the kernels from the disk cache
    rows = []
    for target in SPECTRAL_TARGETS:
        chosen, tried = None, []
        for N in SPECTRAL_N:
            for ns in SPECTRAL_SAMPLES:
                r = run_spectral(case, N, ns)
                tried.append({k: r[k] for k in ("n_cells", "n_samples", "relative_error", "wall_time_s")})
                if r["relative_error"] <= target:
                    chosen = r
                    break
            if chosen:
                break
        if chosen is None:
            rows.append({"target": target, "reached": False, "tried": tried})
            print(f"{name:22s} spectral target {target:.0e}: not reached")
            continue
        reps = [run_spectral(case, chosen["n_cells"], chosen["n_samples"]) for _ in range(repeats)]
        row = {"target": target, "reached": True, **{k: chosen[k] for k in ("n_cells", "n_samples", "dt", "steps")},
               "relative_error": reps[-1]["relative_error"],
               "wall_time_s": statistics.median(r["wall_time_s"] for r in reps),
               "stepping_time_s": statistics.median(r["stepping_time_s"] for r in reps),
               "compile_time_s": statistics.median(r["compile_time_s"] for r in reps),
               "wall_time_s_all": [r["wall_time_s"] for r in reps], "tried": tried}
        rows.append(row)
        print(f"{name:22s} spectral target {target:.0e}: N = {row['n_cells']:3d}, {row['steps']:4d} steps, error "
              f"{row['relative_error']:.2e}  wall {row['wall_time_s']:.3f} s (stepping {row['stepping_time_s']:.3f} s)",
              flush=True)
    return rows


def run(case: dict, N: int, cfl: float) -> dict:
    data = copy.deepcopy(case)
    data["scene"]["n_cells"], data["run"]["cfl"], data["run"]["dt"] = N, cfl, 0.0
    data["scene"]["discretization"] = "finite_volume"
    t0 = time.perf_counter()
    res = run_box_1d(data, None)
    wall = time.perf_counter() - t0
    s = res.summary
    return {"n_cells": N, "cfl": cfl, "dt": s["run"]["dt"], "steps": s["run"]["steps"], "wall_time_s": wall,
            "stepping_time_s": s["stepping_time_s"], "compile_time_s": s["compile_time_s"],
            "relative_error": s["growth"][0]["relative_error"],
            "relative_error_grid": s["growth"][0]["relative_error_grid"]}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "growth_1d.json"))
    a = ap.parse_args(argv)
    out = {"targets": list(TARGETS) + list(SPECTRAL_TARGETS), "cases": {}, "repeats": a.repeats,
           "numpy_reference_s": numpy_reference(),
           "numpy_reference": "median s of 10 x (LU solve 300x300 + fft2 256^2), timed in this run",
           "spectral_amplitude": SPECTRAL_AMPLITUDE,
           "error": "relative error of the fitted growth rate against the continuum eigenvalue (Eq. 8.20 / 8.28)",
           "timing": "median of repeats of the whole run_box_1d call (kernel loaded from numba's disk cache)",
           "machine": {"python": platform.python_version(), "processor": platform.processor(),
                       "cpus": __import__("os").cpu_count()}}
    for name in ("hcs_1d_transverse", "hcs_1d_longitudinal"):
        case = load_case(ROOT / "cases" / f"{name}.toml").data
        run(case, 32, 0.5)  # warm-up: load the kernels from the disk cache
        rows = []
        for target in TARGETS:
            chosen, tried = None, []
            for N in CANDIDATE_N:
                if predicted_error(case, N) > 0.9 * target:  # floor ~2e-8 << targets: a 10 % margin suffices
                    continue
                for cfl in CFLS:
                    r = run(case, N, cfl)
                    tried.append({k: r[k] for k in ("n_cells", "cfl", "relative_error", "wall_time_s")})
                    if r["relative_error"] <= target:
                        chosen = r
                        break
                if chosen:
                    break
            if chosen is None:
                rows.append({"target": target, "reached": False, "tried": tried})
                print(f"{name:22s} target {target:.0e}: not reached up to N = {CANDIDATE_N[-1]}")
                continue
            reps = [run(case, chosen["n_cells"], chosen["cfl"]) for _ in range(a.repeats)]
            row = {"target": target, "reached": True, **{k: chosen[k] for k in ("n_cells", "cfl", "dt", "steps")},
                   "relative_error": reps[-1]["relative_error"], "relative_error_grid": reps[-1]["relative_error_grid"],
                   "predicted_error": predicted_error(case, chosen["n_cells"]),
                   "wall_time_s": statistics.median(r["wall_time_s"] for r in reps),
                   "stepping_time_s": statistics.median(r["stepping_time_s"] for r in reps),
                   "compile_time_s": statistics.median(r["compile_time_s"] for r in reps),
                   "wall_time_s_all": [r["wall_time_s"] for r in reps], "tried": tried}
            rows.append(row)
            print(f"{name:22s} target {target:.0e}: N = {row['n_cells']:4d}, cfl {row['cfl']}, {row['steps']:6d} steps, "
                  f"error {row['relative_error']:.2e}  wall {row['wall_time_s']:.3f} s (stepping "
                  f"{row['stepping_time_s']:.3f} s)", flush=True)
        out["cases"][name] = rows  # finite volume (key kept for the older JSON readers)
        out["cases"][name + "_spectral"] = spectral_rows(case, name, a.repeats)
    out["numpy_reference_s_end"] = numpy_reference()
    pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    pathlib.Path(a.out).write_text(json.dumps(out, indent=2))
    from plot_benchmarks import plot_growth_1d  # scripts/ is on sys.path when the script runs
    plot_growth_1d(out, pathlib.Path(a.out).with_suffix(".png"))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
