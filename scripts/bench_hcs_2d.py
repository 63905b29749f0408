"""Benchmark of the 2D HCS box solvers: cost per cell per step vs N, and wall time at equal accuracy.

    python scripts/bench_hcs_2d.py [--sizes 64,128,256,512] [--stiff-n 256] [--out benchmarks/hcs_2d.json]

Part 1 (scaling): for each N (N^2 cells, the box of cases/hcs_2d_clusters.toml's mixture) the time of
one step of "granhydro-rk4" (4 compiled RHS), "granhydro-imex" (SBDF2: 1 compiled RHS + one rfft2/irfft2
pair of the 5 fields) and one RHS evaluation as py-pde's "scipy" solver sees it (the trampoline
called from Python); per cell per step, and the exponent b of time/step ~ cells^b (least squares).

Part 2 (equal accuracy, stiff): N = --stiff-n cells per side, dx = 0.1 mean free paths (a small, finely
resolved box: the explicit diffusive limit dt ~ dx^2/(8 kappa) is ~30x below the acoustic one), smooth
seeded noise (amplitude 0.02), run to tau = --t-end.  Reference: RK4 at half its stability-limited
step.  Error = max |state - reference| over all fields and cells.  Rows: RK4 at its limit, SBDF2 at a
ladder of dt, scipy RK45 at a few rtol (its adaptive steps are stability limited as well).
Part 3 (discretizations, ``--parts discretizations``): finite volume (granhydro-imex) against
Fourier pseudo-spectral (granhydro-spectral, SBDF2 with the HCS linear operator implicit, 2/3
dealiasing) through run_box_2d, Fig. 7 mixture (d = 3, m1/m2 = 4, alpha = 0.9, x1 = 0.2), L = 40:
(a) a shear mode w_y = 1e-4 cos(2 pi s_x/L): growth of E_perp^(1/2) against Eq. 8.20 per N;
(b) the box's band-limited noise (rms 2 %, seed 3) to tau = --noise-t-end: cost per step and the
trajectory error max_tau |E(tau)/E_ref(tau) - 1| (kinetic energy) and of the rms vorticity against
the finest spectral run (N = max of --disc-sizes).
Part 4 (cluster regime at equal accuracy, ``--parts cluster``): from ``benchmarks/cluster_collapse.json``
(scripts/fig_cluster_collapse.py, cases/hcs_2d_collapse.toml against its converged reference): per
resolution the max peak-n error over 48 <= tau <= 52, whether it meets the 10 % target of issue 14, and
the wall time of the stepping to tau = 52 (and 53); the coarsest resolution that meets the target is
``cluster.at_target``; the same for the early-collapsing noise state of ``benchmarks/cluster_defaults.json``
(state "s13", every discretization; ``cluster.early_collapse.at_target``), with the load averages the two
files recorded when their runs were read.  The independent spectral code's costs are quoted from issue 14 (51 s of
stepping at 128^2 to tau ~ 53, > 200 s at 256^2 to tau = 40; not re-measured here).
Wall times exclude compilation (reported separately).  Serial, single thread, shared machine: the
numbers carry ~20% noise.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import platform
import time

import numpy as np

from granhydro.hydro import _pde_compat as compat
from granhydro.hydro.scenes.box2d import initial_state_2d, rk4_dt
from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d
from granhydro.hydro.imex import SBDF2
from granhydro.hydro.finite_volume.pde_2d import HCSBox2D
from granhydro.kinetic import Mixture

MIX = dict(dim=2, mass_ratio=4.0, size_ratio=1.0, alpha=0.8, x_1=0.2)


def _setup(N, dx, seed=1, amplitude=0.02):
    mix = Mixture.create(**MIX)
    eq = HCSBox2D(box_parameters_2d(mix, dx, dx))
    L = N * dx
    y0 = initial_state_2d("noise", {"amplitude": amplitude}, eq.box, N, L, 2.0, np.random.default_rng(seed))
    return eq, y0


def _best(f, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def scaling(sizes):
    rows = []
    for N in sizes:
        eq, y0 = _setup(N, 42.27 / N)
        k = max(1, int(3e5 // N**2))  # steps per timing
        eq.rk4_steps(y0.copy(), eq.params, eq.coefs, 1e-4, 1)
        t_rk4 = _best(lambda: eq.rk4_steps(y0.copy(), eq.params, eq.coefs, 1e-4, k)) / k
        core = SBDF2(eq.explicit_rate, eq.diffusivities, (N, N), eq.spacing)
        u = core.step(y0, 1e-3)

        def imex_steps():
            v = u
            for _ in range(k):
                v = core.step(v, 1e-3)

        t_imex = _best(imex_steps) / k
        rhs = eq.rhs_dispatcher
        rhs(y0, 0.0)
        t_rhs = _best(lambda: [rhs(y0, 0.0) for _ in range(k)]) / k
        cells = N * N
        rows.append({"N": N, "cells": cells, "rk4_step_s": t_rk4, "imex_step_s": t_imex, "scipy_rhs_eval_s": t_rhs,
                     "rk4_ns_per_cell_step": 1e9 * t_rk4 / cells, "imex_ns_per_cell_step": 1e9 * t_imex / cells,
                     "scipy_rhs_ns_per_cell_eval": 1e9 * t_rhs / cells})
        print(f"N={N:4d}  rk4 {1e9 * t_rk4 / cells:7.1f} ns/cell/step  imex {1e9 * t_imex / cells:7.1f}  "
              f"rhs {1e9 * t_rhs / cells:7.1f} ns/cell/eval", flush=True)
    cells = np.array([r["cells"] for r in rows], float)
    fit = {}
    for key in ("rk4_step_s", "imex_step_s", "scipy_rhs_eval_s"):
        fit[key] = float(np.polyfit(np.log(cells), np.log([r[key] for r in rows]), 1)[0]) if len(rows) > 1 else None
    return rows, fit


def equal_accuracy(N, t_end, imex_dts, rtols):
    eq, y0 = _setup(N, 0.1)
    grid = compat.periodic_grid_2d((N * 0.1, N * 0.1), (N, N))
    dt_rk4 = rk4_dt(eq, y0, 1.0)
    t0 = time.perf_counter()
    eq.rk4_steps(y0.copy(), eq.params, eq.coefs, 0.0, 1)
    compile_s = time.perf_counter() - t0

    def rk4(dt):
        steps = math.ceil(t_end / dt)
        t0 = time.perf_counter()
        y = eq.rk4_steps(y0.copy(), eq.params, eq.coefs, t_end / steps, steps)
        return y, time.perf_counter() - t0, steps

    ref, wall_ref, steps_ref = rk4(0.5 * dt_rk4)
    rows = []
    y, wall, steps = rk4(dt_rk4)
    rows.append({"solver": "granhydro-rk4", "dt": t_end / steps, "steps": steps, "rhs_evaluations": 4 * steps,
                 "wall_time_s": wall, "error": float(np.max(np.abs(y - ref)))})
    print(f"rk4   dt={t_end / steps:.3g} steps={steps} wall={wall:.2f}s error={rows[-1]['error']:.2e}", flush=True)
    for dt in imex_dts:
        core = SBDF2(eq.explicit_rate, eq.diffusivities, (N, N), eq.spacing)
        steps = math.ceil(t_end / dt - 1e-9)
        t0 = time.perf_counter()
        u = y0.copy()
        core.update_kappa(u)
        for _ in range(steps):
            u = core.step(u, t_end / steps)
        wall = time.perf_counter() - t0
        rows.append({"solver": "granhydro-imex", "dt": t_end / steps, "steps": steps, "rhs_evaluations": core.n_rhs,
                     "wall_time_s": wall, "error": float(np.max(np.abs(u - ref))) if np.all(np.isfinite(u)) else None})
        print(f"imex  dt={t_end / steps:.3g} steps={steps} wall={wall:.2f}s error={rows[-1]['error']}", flush=True)
    for rtol in rtols:
        # RK45's error control alone lets trial steps leave the physical domain (NaN from sqrt(T < 0),
        # which py-pde's scipy wrapper turns into an error); cap the step at 2x the RK4 stability limit
        state = compat.state_collection(grid, y0, eq.labels)
        t0 = time.perf_counter()
        out, info = compat.solve(eq, state, t_end, solver="scipy", dt=None, trackers=[], method="RK45", rtol=rtol,
                                 atol=rtol * 1e-2, first_step=0.5 * dt_rk4, max_step=2.0 * dt_rk4)
        wall = time.perf_counter() - t0
        s_info = info.get("solver", {})
        rows.append({"solver": "scipy-RK45", "rtol": rtol, "steps": int(s_info.get("steps", 0)),
                     "rhs_evaluations": int(s_info.get("stats", {}).get("nfev", 0)) or None,
                     "wall_time_s": wall, "error": float(np.max(np.abs(np.array(out.data) - ref)))})
        print(f"scipy rtol={rtol:g} wall={wall:.2f}s error={rows[-1]['error']:.2e}", flush=True)
    return {"N": N, "dx": 0.1, "t_end": t_end, "rk4_stable_dt": dt_rk4, "acoustic_dt_cfl1": 0.1 / eq.max_signal_speed(y0),
            "kappa": eq.diffusivities(y0).tolist(), "compile_time_s": compile_s,
            "reference": {"solver": "granhydro-rk4", "dt": t_end / steps_ref, "wall_time_s": wall_ref}, "rows": rows}


FIG7 = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def _disc_case(disc, N, mode, t_end, n_samples):
    init = {"mode": "transverse", "amplitude": 1e-4} if mode == "shear" else {"mode": "noise", "amplitude": 0.02, "seed": 3}
    return {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "n_cells": N, "length": 40.0, "discretization": disc,
                                             "max_mach": 1e9},
            "initial": init, "run": {"t_end": t_end, "n_samples": n_samples}, "output": {"figures": False}}


def discretizations(sizes, noise_t_end):
    """Part 3 (module docstring)."""
    from granhydro.hydro.scenes.box2d import run_box_2d
    from granhydro.kinetic import transport_coefficients
    from granhydro.linear import transverse_mode

    mix = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
    exact = float(transverse_mode(transport_coefficients(mix, "free", "maxwellian"), 2 * math.pi / 40.0))
    shear, noise = [], []
    for disc in ("finite_volume", "spectral"):
        run_box_2d(_disc_case(disc, 32, "shear", 1.0, 10))  # warm-up (cache load)
        for N in sizes:
            t0 = time.perf_counter()
            res = run_box_2d(_disc_case(disc, N, "shear", 20.0, 40))
            wall = time.perf_counter() - t0
            h = res.summary["history"]
            tau, e = np.array(h["tau"]), np.array(h["kinetic_energy_transverse"])
            sel = tau >= 5.0
            sim = 0.5 * float(np.polyfit(tau[sel], np.log(e[sel]), 1)[0])
            shear.append({"discretization": disc, "n_cells": N, "wall_time_s": wall,
                          "stepping_time_s": res.summary["stepping_time_s"], "steps": res.summary["run"]["steps"],
                          "relative_error": abs(sim - exact) / abs(exact)})
            print(f"shear {disc:13s} N = {N:4d}: error {shear[-1]['relative_error']:.2e}, wall {wall:.2f} s", flush=True)
            t0 = time.perf_counter()
            res = run_box_2d(_disc_case(disc, N, "noise", noise_t_end, 40))
            wall = time.perf_counter() - t0
            s = res.summary
            noise.append({"discretization": disc, "n_cells": N, "wall_time_s": wall, "stepping_time_s": s["stepping_time_s"],
                          "compile_time_s": s["compile_time_s"], "steps": s["run"]["steps"],
                          "time_per_step_s": s["stepping_time_s"] / max(s["run"]["steps"], 1),
                          "energy": s["history"]["kinetic_energy"], "vorticity": s["history"]["vorticity_rms"],
                          "tau": s["history"]["tau"]})
            print(f"noise {disc:13s} N = {N:4d}: {s['run']['steps']} steps, {noise[-1]['time_per_step_s'] * 1e3:.1f} ms/step, "
                  f"wall {wall:.2f} s", flush=True)
    ref = [r for r in noise if r["discretization"] == "spectral"][-1]
    for r in noise:
        r["energy_error"] = float(np.max(np.abs(np.array(r["energy"]) / np.array(ref["energy"]) - 1.0)))
        r["vorticity_error"] = float(np.max(np.abs(np.array(r["vorticity"]) / np.array(ref["vorticity"]) - 1.0)))
        r["relative_error"] = max(r["energy_error"], r["vorticity_error"])
    return {"shear": shear, "noise": noise, "reference": f"spectral N = {ref['n_cells']}", "noise_t_end": noise_t_end,
            "shear_theory": exact}


def cluster(collapse_json: pathlib.Path, target: float = 0.10) -> dict:
    """Part 4 (module docstring): time to tau = 52 at the resolution that meets the peak-n target."""
    rec = json.loads(collapse_json.read_text())
    rows = []
    for r in rec["runs"]:
        e = (r.get("errors_vs_reference") or {}).get("48-52") or {}
        cov = e.get("tau_covered")
        err = e.get("n_max")
        rows.append({"n_cells": r["n_cells"], "flux": r.get("flux"), "status": r["status"], "t_reached": r["t_reached"],
                     "peak_n_max_abs_error_48_52": err, "tau_covered": cov,
                     "meets_10pc_target": bool(err is not None and err <= target and cov and cov[1] >= 52.0 - 1e-6),
                     "stepping_s_to_tau_52": r["stepping_s_to"].get("52.0"),
                     "stepping_s_to_tau_53": r["stepping_s_to"].get("53.0"),
                     "stepping_s_total": r["stepping_time_s"], "steps_total": r["steps"],
                     "compile_time_s": r["compile_time_s"]})
    ok = [r for r in rows if r["meets_10pc_target"]]
    early = None
    defaults_json = collapse_json.with_name("cluster_defaults.json")
    if defaults_json.is_file():  # the early-collapsing state (seed 13), issue 14's whole check per run
        d = json.loads(defaults_json.read_text())
        st = d["states"].get("s13")
        if st:
            erows = []
            for label, r in st["runs"].items():
                e = r["errors_vs_reference"].get("48-52") or {}
                erows.append({"label": label, "n_cells": r["n_cells"], "discretization": r["discretization"],
                              "flux": r.get("flux"), "status": r["status"], "t_reached": r["t_reached"],
                              "peak_n_max_abs_error_48_52": e.get("n_max"), "tau_covered": e.get("tau_covered"),
                              "meets_10pc_target": bool(r["check"]["48-52"]["passes"]),
                              "meets_issue_check": bool(r["check"]["passes_all"] and r["check"]["reaches_53"]),
                              "stepping_s_to_tau_52": r["stepping_s_to"].get("52.0"),
                              "stepping_s_to_tau_53": r["stepping_s_to"].get("53.0"), "steps_total": r["steps"]})
            meet = [r for r in erows if r["meets_10pc_target"] and isinstance(r["stepping_s_to_tau_52"], float)]
            early = {"source": defaults_json.name, "state": "s13", "reference": st["reference"]["label"],
                     "load_average_when_written": d.get("load_average"), "runs": erows,
                     "at_target": min(meet, key=lambda r: (r["n_cells"], r["stepping_s_to_tau_52"])) if meet else None}
    return {"source": str(collapse_json.name), "target": "peak n within 10 % of the converged reference, 48 <= tau <= 52",
            "reference": rec.get("reference", {}) and {k: rec["reference"].get(k) for k in ("n_cells", "pieces", "flux")},
            "load_average_when_written": rec.get("load_average"),
            "runs": rows, "at_target": min(ok, key=lambda r: r["n_cells"]) if ok else None,
            "early_collapse": early,
            "independent_spectral_code": {"stepping_s_128_to_tau_53": 51.0, "stepping_s_256_to_tau_40": "> 200",
                                          "source": "issue 14 (quoted, not re-measured)"},
            "note": "shared 2-core machine, loaded (up to ~8 concurrent jobs): wall times carry a factor ~2 noise"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="64,128,256,512")
    ap.add_argument("--stiff-n", type=int, default=256)
    ap.add_argument("--t-end", type=float, default=0.5)
    ap.add_argument("--imex-dt", default="0.1,0.05,0.025,0.0125")
    ap.add_argument("--rtol", default="1e-5")
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "hcs_2d.json"))
    ap.add_argument("--parts", default="scaling,accuracy,discretizations")
    ap.add_argument("--disc-sizes", default="32,64,128")
    ap.add_argument("--noise-t-end", type=float, default=30.0)
    a = ap.parse_args(argv)
    parts = set(a.parts.split(","))
    old = json.loads(pathlib.Path(a.out).read_text()) if pathlib.Path(a.out).is_file() else {}
    if parts == {"cluster"}:  # only part 4: keep the committed parts 1-3
        old["cluster"] = cluster(pathlib.Path(a.out).with_name("cluster_collapse.json"))
        pathlib.Path(a.out).write_text(json.dumps(old, indent=2))
        print(json.dumps(old["cluster"]["at_target"], indent=1))
        print(f"wrote {a.out}")
        return
    if parts == {"discretizations"}:  # only part 3: keep the committed parts 1-2
        old["discretizations"] = discretizations([int(s) for s in a.disc_sizes.split(",")], a.noise_t_end)
        pathlib.Path(a.out).write_text(json.dumps(old, indent=2))
        from plot_benchmarks import plot_hcs_2d  # scripts/ is on sys.path when the script runs
        plot_hcs_2d(old, pathlib.Path(a.out).with_suffix(".png"))
        print(f"wrote {a.out}")
        return
    t0 = time.perf_counter()
    _setup(16, 1.0)[0].explicit_rate(_setup(16, 1.0)[1])
    warm = time.perf_counter() - t0
    rows, fit = scaling([int(s) for s in a.sizes.split(",") if s])
    print("scaling exponents (time/step ~ cells^b):", fit, flush=True)
    acc = equal_accuracy(a.stiff_n, a.t_end, [float(s) for s in a.imex_dt.split(",")],
                         [float(s) for s in a.rtol.split(",") if s])
    rec = {"mixture": MIX, "warmup_compile_or_cache_s": warm, "scaling": rows, "scaling_exponent": fit,
           "equal_accuracy": acc, "machine": platform.platform(), "python": platform.python_version(),
           "note": "serial numba kernels and scipy.fft(workers=1); wall times exclude compilation"}
    if "discretizations" in parts:
        rec["discretizations"] = discretizations([int(s) for s in a.disc_sizes.split(",")], a.noise_t_end)
    pathlib.Path(a.out).write_text(json.dumps(rec, indent=2))
    from plot_benchmarks import plot_hcs_2d  # scripts/ is on sys.path when the script runs
    plot_hcs_2d(rec, pathlib.Path(a.out).with_suffix(".png"))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
