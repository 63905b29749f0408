"""Scene ``column``: the vertical column under gravity integrated in time to its steady state (review Sec. 9).

Equations, units and scheme: :mod:`..finite_volume.equations_column` (units of :mod:`granhydro.column.steady`,
so the time-dependent and the boundary-value routes compare point by point), its py-pde PDE
:class:`..finite_volume.pde_column.ColumnPDE`.  This module holds the steady-state run (trackers
:class:`..trackers.BlowUpTracker`, :class:`..trackers.SteadyStateTracker`) and the ``granhydro run`` scene.

Time integration.  The semi-discrete system is stiff (heat conduction and diffusion ~ v0/(K dz^2),
sound ~ c/dz, against a slowest, diffusive relaxation ~ K/v0), so it is integrated by py-pde's
"scipy" solver with ``method="BDF"`` and a banded Jacobian (pattern :func:`.column_equations.jacobian_sparsity`,
bandwidth 2 cells per field block), computed by coloured finite differences in 20 RHS calls
(:func:`.column_equations.jacobian_fd`, passed as ``jac``); each Newton step is one sparse LU of a
(4N)^2 matrix.  scipy's own ``jac_sparsity`` route works too (``jacobian="sparsity"``) but its
increments are tied to atol, and for the momentum row (u -> 0) that made BDF erratic: at N = 64,
rtol 1e-6, it took 2349 RHS calls with atol 1e-9 and 25732 (14 s) with atol 1e-10, against
2100-4000 calls (0.5-0.7 s) for every rtol/atol pair with the coloured Jacobian.  Measured (scripts/bench_column.py,
benchmarks/column.json): explicit RK4 would need dt ~ dz^2 K/v0 over t ~ 10^3, i.e. ~10^6-10^7 steps.

Steady state.  Every ``check_interval`` (time units H/c) a tracker evaluates the compiled RHS and
R = max over the rows (n_1, n_2, G, T) of max_i |d_t f_i| / scale_f, scales max n_1, max n_2,
max(rho T^(1/2)), max T (:func:`.column_equations.steady_rate`).  The run stops when R < ``steady_tol``
at ``steady_window`` consecutive checks.  R is a rate per acoustic time; the distance from the
discrete steady state is about R/lambda_slow, lambda_slow the late decay rate of R (reported).
Note: for stiff rows R is bounded below by ~ (BDF Newton tolerance) x (stiffness); rtol/atol of the
case are chosen so that this floor lies below steady_tol.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..._compile_clock import RunClock
from ..._json import jsonable
from ...column.steady import ColumnSetup, solve_column
from ...column.steady import combination_table, composition_validity, cooling_number, particles_for_cooling_number
from ...column.verdict import segregation_verdict
from .. import _pde_compat as compat
from .. import runs
from ..finite_volume.equations_column import (FIELD_NAMES, ColumnParameters, column_parameters, jacobian_fd, jacobian_sparsity,
                               profiles, rate_scales, steady_rate)
from ..finite_volume.pde_column import ColumnPDE
from ..solvers import solve
from ..trackers import BlowUpTracker, InterruptTracker, SteadyStateTracker

__all__ = ["ColumnPDE", "SteadyRun", "ColumnRun", "setup_from_case", "initial_state", "integrate_to_steady",
           "run_column", "DEFAULTS"]

log = logging.getLogger(__name__)

DEFAULTS = {"n_cells": 64, "particles_per_area": None, "cooling_number": 8.0, "gravity": 1.0, "top": "fixed", "temperature_ratio": 0.5,
            "t_max": 0.0, "check_interval": 0.0, "steady_tol": 1e-8, "steady_window": 3, "rtol": 1e-7,
            "atol": 1e-10, "method": "BDF"}


def setup_from_case(case: dict) -> tuple[ColumnSetup, dict]:
    """(ColumnSetup, run options with defaults filled in) from a validated case dict."""
    from ...cases import mixture_from_section
    sc, run = case["scene"], case.get("run", {})
    opts = {k: sc.get(k, run.get(k, v)) for k, v in DEFAULTS.items()}
    driving = sc.get("driving", "stochastic")
    mix = mixture_from_section(case["mixture"])
    if opts["particles_per_area"] is None:  # default: 10 for the thermostat, sized by the cooling number if free
        opts["particles_per_area"] = 0.0 if driving == "free" else 10.0
    opts["particles_per_area_from"] = "given"
    if float(opts["particles_per_area"]) == 0.0:
        opts["particles_per_area"] = particles_for_cooling_number(mix, float(opts["cooling_number"]),
                                                                  sc.get("approximation", "maxwellian"))
        opts["particles_per_area_from"] = "cooling_number"
    setup = ColumnSetup(mix, driving,
                        float(opts["particles_per_area"]), float(opts["gravity"]), str(opts["top"]),
                        float(opts["temperature_ratio"]), sc.get("approximation", "maxwellian"),
                        sc.get("height"))
    K = setup.depth
    if opts["check_interval"] <= 0:  # ~ a fraction of the diffusive relaxation time ~ K/v0
        opts["check_interval"] = max(2.0, 2.5 * K)
    if opts["t_max"] <= 0:
        opts["t_max"] = max(2000.0, 400.0 * K)
    return setup, opts


def initial_state(cp: ColumnParameters) -> np.ndarray:
    """Mixed column at rest: x_1 uniform (the column mean), T linear between the walls (uniform for an
    adiabatic top), total density in hydrostatic balance for that T at the mean molar mass."""
    s = cp.setup
    z = cp.z
    xbar = float(s.mixture.x_1)
    T = 1.0 + (cp.params[6] - 1.0) * z if s.top == "fixed" else np.ones_like(z)
    Xbar = xbar * float(s.mixture.mass_ratio) + (1.0 - xbar)
    w = np.exp(-Xbar * s.gravity * (np.cumsum(1.0 / T) - 0.5 / T) * cp.dz) / T
    w /= np.sum(w) * cp.dz
    return np.array([xbar * w, (1.0 - xbar) * w, np.zeros_like(z), T])


@dataclass
class SteadyRun:
    """Outcome of :func:`integrate_to_steady`."""

    y: np.ndarray
    t: float
    reached: bool
    criterion: float
    criterion_rows: dict
    history: dict
    wall_time: float
    rhs_evaluations: int
    relaxation_rate: float | None
    distance_estimate: float | None
    totals_drift: dict = field(default_factory=dict)
    compile_time: float = 0.0  # numba compile (or disk-cache load) of the kernel, before wall_time


def integrate_to_steady(cp: ColumnParameters, *, t_max: float, check_interval: float, steady_tol: float,
                        steady_window: int = 3, rtol: float = 1e-7, atol: float = 1e-10, method: str = "BDF",
                        y0: np.ndarray | None = None, storage_path=None, info: dict | None = None,
                        jacobian: str = "coloured", t_start: float = 0.0, append: bool = False,
                        clock: RunClock | None = None) -> SteadyRun:
    """Integrate with py-pde's scipy solver (BDF, banded jac_sparsity) until R < steady_tol at
    ``steady_window`` consecutive checks, or t_max.

    ``jacobian``: "coloured" (default; :func:`.column_equations.jacobian_fd` passed as ``jac``) or
    "sparsity" (scipy's own finite differences with ``jac_sparsity``; erratic at tight atol because
    its increments for the momentum row near u = 0 are tied to atol -- measured in bench_column).
    ``clock``: the run's :class:`granhydro._compile_clock.RunClock` (started with the run, so that any
    numba compilation in its setup counts as compile time); a new one if None.
    """
    clock = RunClock() if clock is None else clock
    eq = ColumnPDE(cp)
    y0 = initial_state(cp) if y0 is None else np.array(y0, dtype=float)
    grid = compat.bounded_grid_1d(1.0, cp.n_cells)
    state = compat.state_collection(grid, y0, FIELD_NAMES)
    tot0 = y0[:2].sum(axis=1) * cp.dz

    def drift(i):
        return lambda y: float(abs((y[:2].sum(axis=1) * cp.dz)[i] - tot0[i]) / tot0[i])

    steady = SteadyStateTracker(lambda y: steady_rate(eq.rate(y), y, cp)[0], steady_tol, steady_window, check_interval,
                                measures={"n1_total_drift": drift(0), "n2_total_drift": drift(1)})
    hist = steady.history
    trackers = []
    if storage_path is not None:
        if append:  # resume: the frame at t_start is written again
            compat.drop_frames_from(storage_path, t_start)
        else:
            pathlib.Path(storage_path).unlink(missing_ok=True)
        trackers.append(compat.file_storage(storage_path, info or {}, append=append)
                        .tracker(interrupts=float(check_interval)))
    # NaN, n_i < 0 or T <= 0: stop, frames kept; then the steady-state criterion
    trackers += [BlowUpTracker(FIELD_NAMES, cp.dz, check_interval, as_float=True), steady]
    clock.warm_up_start()  # compile (or load from the disk cache) before the timed integration
    eq.rate(y0)
    clock.warm_up_end()
    clock.stepping_start()
    N = cp.n_cells
    typical = rate_scales(y0, cp)

    def rhs_flat(v):
        return eq.rate(v.reshape(4, N)).ravel()

    def jac(t, v):  # coloured FD Jacobian, banded (see column_equations.jacobian_fd)
        return jacobian_fd(rhs_flat, np.asarray(v, dtype=float), N, typical)

    extra = {"jac": jac} if jacobian == "coloured" else {"jac_sparsity": jacobian_sparsity(N)}
    with runs.interrupt_guard() as stop:
        trackers.append(InterruptTracker(stop, check_interval))
        final, sinfo = solve(eq, state, t_max, solver="scipy", dt=None, trackers=trackers, method=method, stop=stop,
                             rtol=rtol, atol=atol, t_start=t_start, **extra)
    clock.stepping_end()
    wall, compile_s = clock.stepping_s, clock.compile_s
    if compat.was_interrupted(sinfo):
        t_last = hist["t"][-1] if hist["t"] else t_start
        raise runs.Interrupted(f"interrupted at t = {t_last:.6g}")
    y = np.array(final.data)
    runs.check_state(y, float(hist["t"][-1]) if hist["t"] else float(t_max), FIELD_NAMES, cp.dz)
    R, rows = steady_rate(eq.rate(y), y, cp)
    t_arr, R_arr = np.array(hist["t"]), np.array(hist["R"])
    lam = dist = None
    sel = (R_arr > 0) & (t_arr > 0)
    if sel.sum() >= 4:  # late decay rate of R: slope of log R over the second half of the checks
        tt, rr = t_arr[sel], np.log(R_arr[sel])
        half = len(tt) // 2
        slope = np.polyfit(tt[half:], rr[half:], 1)[0]
        if slope < 0:
            lam = float(-slope)
            dist = float(R / lam)
    tot = y[:2].sum(axis=1) * cp.dz
    drift = {"n1": float(abs(tot[0] - tot0[0]) / tot0[0]), "n2": float(abs(tot[1] - tot0[1]) / tot0[1]),
             "n1_max_over_run": float(max(hist["n1_total_drift"], default=0.0)),
             "n2_max_over_run": float(max(hist["n2_total_drift"], default=0.0))}
    solver_info = sinfo.get("solver", {}) if isinstance(sinfo, dict) else {}
    return SteadyRun(y=y, t=float(hist["t"][-1]) if hist["t"] else float(t_max), reached=steady.reached,
                     criterion=R, criterion_rows=dict(zip(FIELD_NAMES, map(float, rows))), history=hist,
                     wall_time=wall, rhs_evaluations=int(solver_info.get("steps", 0)), relaxation_rate=lam,
                     distance_estimate=dist, totals_drift=drift, compile_time=compile_s)


def hydrostatic_residual(prof: dict, cp: ColumnParameters) -> float:
    """max|dp/dz + rho g| / max|rho g| on the scheme's face stencil: (p_{i+1} - p_i)/dz + g (rho_i + rho_{i+1})/2."""
    m1, g = cp.params[2], cp.params[4]
    rho = m1 * prof["n1"] + prof["n2"]
    res = np.diff(prof["p"]) / cp.dz + 0.5 * g * (rho[1:] + rho[:-1])
    scale = g * np.max(rho) if g > 0 else np.max(prof["p"])
    return float(np.max(np.abs(res)) / scale)


def knudsen(prof: dict, setup: ColumnSetup) -> dict:
    """Knudsen numbers as in column.steady: max l/H and max l |d ln T/dz|, l = 1/(K n) (units H)."""
    n = prof["n1"] + prof["n2"]
    mfp = 1.0 / (setup.depth * n)
    dlnT = np.gradient(np.log(prof["T"]), prof["z"])
    return {"knudsen": float(np.max(mfp)), "knudsen_T": float(np.max(mfp * np.abs(dlnT))),
            "height_in_bottom_mfp": float(setup.depth * n[0])}


def compare_routes(prof: dict, bvp) -> dict:
    """Max |time-dependent - BVP| at the cell centres, absolute, per field (BVP interpolant)."""
    ref = bvp.interpolate(prof["z"])
    keys = ("n1", "n2", "x1", "T", "p")
    out = {k: float(np.max(np.abs(prof[k] - ref[k]))) for k in keys}
    out["max_relative"] = float(max(out[k] / np.max(np.abs(ref[k])) for k in keys))
    return out


@dataclass
class ColumnRun:
    summary: dict
    profiles: dict
    steady: SteadyRun
    bvp: object = None


def _jsonable(x):
    """Strict JSON (non-finite floats -> null), as summary.json of a column always was."""
    return jsonable(x, nonfinite="null")


def _scale_heights(setup: ColumnSetup) -> float:
    """X g~ / min(1, T_top): H over the isothermal scale height T/(X g) of the mean molar mass
    X = x_1 m_1 + x_2 m_2 at the colder wall (units of column.steady)."""
    x1 = float(setup.mixture.x_1)
    X = x1 * float(setup.mixture.mass_ratio) + (1.0 - x1)
    t_cold = min(1.0, setup.temperature_ratio) if setup.top == "fixed" else 1.0
    return X * setup.gravity / t_cold


def run_column(case: dict, out=None, *, figures: bool = True, bvp: bool = True,
               resume: runs.ResumePoint | None = None, overwrite: bool = False) -> ColumnRun:
    """The ``column`` scene: integrate to steady state, compare with the BVP, judge the segregation.

    ``resume`` continues from a stored frame of an interrupted run (fields.h5 is appended to);
    Ctrl-C/SIGTERM raise :class:`.runs.Interrupted` after writing summary.json (status interrupted).
    An existing non-empty ``out`` is refused (FileExistsError) unless ``overwrite`` or ``resume``.
    ``scene.model = "dsmc"``: the Boltzmann equation of the same column by DSMC (:mod:`.column_dsmc`);
    the ColumnRun has steady = None there.
    """
    runs.check_output_dir(out, overwrite or resume is not None)
    clock = RunClock()  # every numba compilation of the run goes into the printed compile time
    if case["scene"].get("model", "navier_stokes") == "dsmc":
        from .column_dsmc import run_column_dsmc_scene
        if resume is not None:
            raise ValueError("--resume is not supported for scene.model = 'dsmc' (rerun with the same dsmc.seed)")
        summary, prof, sol = run_column_dsmc_scene(case, out, figures=figures)
        return ColumnRun(summary=summary, profiles=prof, steady=None, bvp=sol)
    setup, opts = setup_from_case(case)
    cp = column_parameters(setup, int(opts["n_cells"]))
    out = None if out is None else pathlib.Path(out)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    info = {"scene": "column", "fields": list(FIELD_NAMES), "units": "column.steady units; G at faces"}
    if out is not None:
        runs.start_record(out, case, resumed_from=None if resume is None else resume.t)
    try:
        sr = integrate_to_steady(cp, t_max=float(opts["t_max"]), check_interval=float(opts["check_interval"]),
                                 steady_tol=float(opts["steady_tol"]), steady_window=int(opts["steady_window"]),
                                 rtol=float(opts["rtol"]), atol=float(opts["atol"]), method=str(opts["method"]),
                                 storage_path=None if out is None else out / "fields.h5", info=info,
                                 y0=None if resume is None else resume.state,
                                 t_start=0.0 if resume is None else resume.t, append=resume is not None,
                                 clock=clock)
    except runs.Interrupted as exc:
        message = f"{exc}; continue with granhydro run --resume {out}"
        if out is not None:
            runs.write_json_atomic(out / "summary.json", {"scene": "column", "status": "interrupted",
                                                          "message": message})
            runs.finish_record(out, case, "interrupted", message)
        raise runs.Interrupted(message) from None
    except (runs.BlowUp, FloatingPointError, *compat.SolverFailure, RuntimeError) as exc:  # RuntimeError: py-pde NaN check
        hint = ""
        heights = _scale_heights(setup)
        if isinstance(exc, runs.BlowUp) and "is negative" in str(exc):
            hint = (f"; the central face fluxes lose positivity where a species' drift across one cell beats its "
                    f"diffusion (cell Peclet number > 2, strong segregation): refine the grid (scene.n_cells = "
                    f"{cp.n_cells} -> {2 * cp.n_cells}) or lower scene.gravity")
        elif heights > 10.0:
            hint = (f"; the column spans {heights:.3g} isothermal scale heights of the mean molar mass (density "
                    f"contrast ~ e^{heights:.0f}, a nearly empty, collisionless top): lower scene.gravity")
        elif setup.driving == "free":
            hint = ("; a steady free-cooling column exists only while conduction carries the bulk cooling: lower the "
                    "cooling number P = (d/2) zeta* K^2/lambda* (here "
                    f"{cooling_number(setup.mixture, setup.particles_per_area, setup.approximation):.3g}; "
                    "scene.particles_per_area = 0 sizes the column by scene.cooling_number)")
        message = f"column run failed: {str(exc).splitlines()[0]}{hint}"
        if out is not None:
            runs.write_json_atomic(out / "summary.json", {"scene": "column", "status": "failed", "message": message,
                                                          "inputs": {"mixture": setup.mixture.as_dict(),
                                                                     "driving": setup.driving, "top": setup.top}})
        raise runs.BlowUp(message) from None
    prof = profiles(sr.y, cp)
    # one BVP-style table for the verdict and the BVP, on the valid range the hydro table already found
    steady_table = combination_table(setup.mixture, setup.driving, setup.approximation, valid=cp.table.valid_range)
    verdict = segregation_verdict(prof["z"], prof["n1"], prof["n2"], prof["T"], prof["p"], setup.mixture,
                                  driving=setup.driving, approximation=setup.approximation, gravity=setup.gravity,
                                  table=steady_table)
    compile_s = clock.compile_s  # every numba compilation of the run so far (RunClock)
    summary = {
        "scene": "column",
        "inputs": {"mixture": setup.mixture.as_dict(), "driving": setup.driving, "top": setup.top,
                   "particles_per_area": setup.particles_per_area, "gravity": setup.gravity,
                   "temperature_ratio": setup.temperature_ratio, "approximation": setup.approximation,
                   "depth_K": setup.depth, "n_cells": cp.n_cells,
                   "particles_per_area_from": opts["particles_per_area_from"],
                   "cooling_number": (cooling_number(setup.mixture, setup.particles_per_area, setup.approximation)
                                      if setup.driving == "free" else None)},
        "units": "m_2 = 1, T_bottom = 1, length H, time H/(T_bottom/m_2)^(1/2); n_i in N/H (see column.steady)",
        "steady_state": {
            "criterion": "R = max_rows max_i |d_t f|/scale_f (rows n1, n2, G, T; scales max n1, max n2, "
                         "max rho T^(1/2), max T) < steady_tol at steady_window consecutive checks",
            "reached": sr.reached, "value": sr.criterion, "rows": sr.criterion_rows,
            "steady_tol": float(opts["steady_tol"]), "steady_window": int(opts["steady_window"]),
            "check_interval": float(opts["check_interval"]), "t": sr.t, "t_max": float(opts["t_max"]),
            "relaxation_rate": sr.relaxation_rate, "distance_estimate": sr.distance_estimate,
        },
        "solver": {"name": "scipy", "method": opts["method"], "rtol": opts["rtol"], "atol": opts["atol"],
                   "jacobian": "coloured finite differences, banded (bandwidth 2 per field block), passed as jac", "rhs_evaluations": sr.rhs_evaluations},
        "species_totals_drift": sr.totals_drift,
        "hydrostatic_residual": hydrostatic_residual(prof, cp),
        "knudsen": knudsen(prof, setup),
        "segregation": verdict.summary(),
        "composition": composition_validity(prof["x1"], cp.table.valid_range, cp.table.clamp),
        "segregation_details": {"Lambda_12_mid": verdict.Lambda_12_mid, "g_star_mid": verdict.g_star_mid,
                                "regime": verdict.regime, "theory_enriched_at_top": verdict.theory_enriched_at_top,
                                "effect_eq_9_4": verdict.effect_eq_9_4, "threshold": verdict.threshold,
                                "x1_mean_finite_volume": float(np.sum(prof["n1"]) / np.sum(prof["n1"] + prof["n2"])),
                                "note": "verdict evaluated on cell-centre profiles (z from dz/2 to 1 - dz/2): "
                                        "x1_bottom/x1_top are the wall-cell values and x1_mean a Simpson mean "
                                        "over the centres; x1_mean_finite_volume is the exact column mean"},
        "compile_time_s": compile_s, "numba_compile_s": clock.numba_compile_s,
        "wall_time_s": {"compile": compile_s, "time_dependent": sr.wall_time},
    }
    sol = None
    if bvp:
        try:
            sol = solve_column(setup.mixture, driving=setup.driving, particles_per_area=setup.particles_per_area,
                               gravity=setup.gravity, top=setup.top, temperature_ratio=setup.temperature_ratio,
                               approximation=setup.approximation, height=setup.height, table=steady_table,
                               initial_profiles={k: prof[k] for k in ("z", "n1", "n2", "T")})
            summary["bvp"] = {"diagnostics": sol.diagnostics.as_dict(),
                              "segregation_x1_bottom": float(sol.x1[0]), "segregation_x1_top": float(sol.x1[-1]),
                              "difference_max_abs": compare_routes(prof, sol)}
            summary["route_difference_max"] = summary["bvp"]["difference_max_abs"]["max_relative"]
            summary["wall_time_s"]["bvp"] = sol.diagnostics.wall_time
        except Exception as exc:  # noqa: BLE001 - the BVP is a cross-check; report its failure, keep the run
            log.warning("BVP route failed: %s", exc)
            summary["bvp"] = {"error": str(exc)}
    summary["status"] = "ok"
    summary["trust"] = navier_stokes_trust(summary)
    if summary["trust"]["stop"]:
        summary["status"] = "knudsen"
        summary["message"] = summary["trust"]["stop"]
    summary["warnings"] = summary["trust"]["warnings"]
    summary["resumed_from_t"] = None if resume is None else resume.t
    summary = _jsonable(summary)
    if out is not None:
        _write(out, prof, sr, summary, verdict, sol, figures)
        runs.finish_record(out, case, summary["status"], summary.get("message", ""), sr.t)
    return ColumnRun(summary=summary, profiles=prof, steady=sr, bvp=sol)


# Where the column's Navier-Stokes description stops being trustworthy (issue 16 part 4).  Thresholds from
# the DSMC comparison (docs/guide/dsmc-column.md, benchmarks/dsmc_column_compare.json): the DSMC x1 and T
# profiles leave the Navier-Stokes ones by more than a few per cent once max l/H exceeds ~0.1, and
# by tens of per cent (or no steady profile at all) beyond l/H ~ 1; a time-dependent/BVP disagreement
# beyond the O(dz^2) level (~1e-3 at 64 cells) means the continuum solution is itself ill-conditioned.
KNUDSEN_WARN, KNUDSEN_STOP = 0.1, 1.0      # max l/H, l = 1/(n sigma_12^(d-1))
ROUTE_WARN, ROUTE_STOP = 0.01, 0.05        # max relative difference, time-dependent vs BVP


def navier_stokes_trust(summary: dict) -> dict:
    """Warnings and a stop message from the run's own diagnostics (Knudsen number, route difference)."""
    kn = summary["knudsen"]["knudsen"]
    route = summary.get("route_difference_max")
    warn, stop = [], None
    if kn > KNUDSEN_STOP:
        stop = (f"Navier-Stokes not valid here: max l/H = {kn:.3g} > {KNUDSEN_STOP:g} (the column is rarefied; a DSMC "
                f"of the Boltzmann equation, scene.model = 'dsmc', describes it)")
    elif kn > KNUDSEN_WARN:
        warn.append(f"Knudsen number max l/H = {kn:.3g} > {KNUDSEN_WARN:g}: expect Navier-Stokes errors of a few per "
                    f"cent and more (check with scene.model = 'dsmc')")
    if route is not None and route > ROUTE_STOP:
        msg = (f"the time-dependent and BVP routes differ by {route:.3g} > {ROUTE_STOP:g}: the Navier-Stokes "
               f"steady state is not well defined here")
        stop = stop or msg
        if stop != msg:
            warn.append(msg)
    elif route is not None and route > ROUTE_WARN:
        warn.append(f"the time-dependent and BVP routes differ by {route:.3g} > {ROUTE_WARN:g}")
    if stop:
        warn.insert(0, stop)
    return {"knudsen": kn, "route_difference": route, "warnings": warn, "stop": stop,
            "thresholds": {"knudsen_warn": KNUDSEN_WARN, "knudsen_stop": KNUDSEN_STOP, "route_warn": ROUTE_WARN,
                           "route_stop": ROUTE_STOP}}


PROFILE_KEYS = ("z", "n1", "n2", "x1", "T", "p", "j1", "q")


def _write(out: pathlib.Path, prof, sr, summary, verdict, sol, figures: bool) -> None:
    import h5py
    with h5py.File(out / "profiles.h5", "w") as f:
        for k in (*PROFILE_KEYS, "u"):
            f[k] = prof[k]
        g = f.create_group("faces")
        g["z"], g["j1"], g["q"] = prof["z_faces"], prof["j1_faces"], prof["q_faces"]
        f.attrs["units"] = summary["units"]
        f.attrs["note"] = "cell centres; j1 (mass flux) and q averaged from the faces (raw face values in /faces)"
        if sol is not None:
            b = f.create_group("bvp")
            for k in PROFILE_KEYS:
                b[k] = getattr(sol, k)
    with open(out / "profiles.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(PROFILE_KEYS)
        for row in zip(*(prof[k] for k in PROFILE_KEYS)):
            w.writerow([f"{v:.12g}" for v in row])
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if figures:
        _figures(out, prof, sr, verdict, sol, summary["composition"])


def _figures(out, prof, sr, verdict, sol, comp: dict) -> None:
    from .figures_column import save_column_figures
    save_column_figures(out, prof, sr, verdict, sol, comp)
