"""Scene ``hcs_1d``: a periodic 1D box around the HCS; single-mode growth against Sec. 8 theory.

Units: s in HCS mean free paths l = v0H/nu0H, tau in HCS collision times (Eq. 8.13), fields scaled
as in :mod:`.equations`.  Perturbations go as exp(i k s + s tau), growth rate = Re s.

Initial conditions ([initial].mode):
* "transverse": w_y = amplitude cos(k s) (the shear mode, Eq. 8.17), k = 2 pi n/L.
* "longitudinal": (rho, theta, Pi, w_x) = Re[amplitude v exp(i k s)] with v the eigenvector of
  branch ``branch`` (0 = largest Re s, as in :func:`granhydro.linear.longitudinal_modes`) of the
  *semi-discrete* matrix M_h(k) (equations.discrete_matrices), which differs from the eigenvector
  of M(k) (Eq. 8.28) by O((k dx)^2); seeding the operator's own eigenvector keeps the run a pure
  mode.  Mapped to the state by x_1 = x_1H (1 + rho), T~ = 1 + theta, n~ = (1 + Pi)/(1 + theta).
* "noise": every field perturbed by amplitude * N(0, 1) per cell (explicit numpy Generator, seed).
* "file": the state file ``initial.path`` (layout and resampling: :mod:`..states`); its ``length``
  is L when ``scene.length`` = 0 and must agree with a nonzero one; ``scene.transverse`` defaults
  to whether the file carries ``wy``.

Growth measurement.  Every output interval the tracker records the Fourier amplitude at k,
z_k = (1/N) sum_j z(s_j) exp(-i k s_j), projected on the branch's left eigenvector of M_h(k)
(transverse: w_y,k itself).  The simulated rate is the least-squares slope of log|a(tau)| over the
stated window ``run.fit_window`` (fractions of t_end, default the last 3/4 of the run).

Finite-difference contribution (modified wavenumber, see :mod:`.equations`): the semi-discrete
rate is the eigenvalue of M_h(k) with k_1 = sin(k dx)/dx (first derivatives) and
k_2 = 2 sin(k dx/2)/dx (fluxes); e.g. s_perp,h - s_perp = eta* (k^2 - k_2^2) ~ eta* k^4 dx^2/12.
summary.json reports both ``theory`` (Eq. 8.20 / 8.28 at k) and ``theory_grid`` (at the modified
wavenumbers), with ``relative_error`` against the former and ``relative_error_grid`` against
the latter (the remaining time-stepping, nonlinear and fit error).

Discretization (``scene.discretization``, default "spectral"; cases naming a finite-volume solver
keep "finite_volume"): "finite_volume" (:mod:`..finite_volume`, solver granhydro-rk4 etc.) or the
Fourier pseudo-spectral box (:mod:`..spectral`, solver granhydro-spectral, ETDRK4 with the HCS
linear operator).  For the spectral box there is no modified wavenumber: ``theory_grid`` is the
continuum eigenvalue and ``relative_error`` is time-stepping, nonlinear and fit error alone.
"""

from __future__ import annotations

import json
import logging
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from ..._compile_clock import RunClock
from ...linear import critical_wavenumbers, dispersion_matrices, longitudinal_modes, transverse_mode
from .. import _pde_compat as compat
from .. import runs, states
from ..tables import hcs_reference
from ...cases import discretization_of
from ..boxes import box_parameters, check_well_posed, grid_matrices, grid_wavenumbers, state_from_linear
from ..finite_volume.equations_1d import discrete_matrices, discrete_wavenumbers
from ..finite_volume.pde_1d import HCSBox1D
from ..solvers import StepPlan, solve, solver_class
from ..trackers import BlowUpTracker, GrowthTracker, InterruptTracker, fit_growth

__all__ = ["BoxResult", "BoxSetup", "run_box_1d", "box_length", "linear_variables", "fit_growth"]

log = logging.getLogger(__name__)

RK4_RADIUS = 2.78  # RK4 stability limit on the negative real axis (|lambda dt|)
MAX_STEPS = 1e8  # explicit steps refused beyond this (hours of run time): a stiff grid wants BDF
DEFAULT_SOLVER = {"spectral": "granhydro-spectral", "finite_volume": "granhydro-rk4"}  # run.solver absent
SCIPY_DEFAULTS = {"method": "BDF", "rtol": 1e-9, "atol": 1e-13}  # run.solver = "scipy" in this scene


@dataclass
class BoxResult:
    """Outcome of :func:`run_box_1d` (``summary`` is what summary.json holds)."""

    summary: dict
    times: np.ndarray
    amplitudes: np.ndarray
    final_state: np.ndarray = field(repr=False)


def linear_variables(y: np.ndarray, m1: float, m2: float, x_1H: float) -> np.ndarray:
    """(rho, theta, Pi, w_x[, w_y]) of Eq. (8.15) from a state y = (n1, n2, gx[, gy], T)."""
    n = y[0] + y[1]
    rho_m = m1 * y[0] + m2 * y[1]
    # x_1H = 0 (pure species 2): n_1 = 0 and rho is undefined; the one-component modes' left
    # eigenvectors have no rho component there, so 0 loses nothing (see pure_composition_check)
    rho = y[0] / n / x_1H - 1.0 if x_1H > 0.0 else np.zeros_like(n)
    out = [rho, y[-1] - 1.0, n * y[-1] - 1.0, y[2] / rho_m]
    if y.shape[0] == 5:
        out.append(y[3] / rho_m)
    return np.array(out)


def _relative(value: float, reference: float) -> float:
    """|value - reference|/|reference|; inf at reference = 0 (a mode exactly at k_c)."""
    return abs(value - reference) / abs(reference) if reference != 0 else math.inf


@dataclass(frozen=True)
class BoxSetup:
    """What a validated ``hcs_1d`` case resolves to before anything is built (:func:`_setup`)."""

    mixture: object  # granhydro.kinetic.Mixture
    transport: object  # HCS transport coefficients (granhydro.kinetic.transport_coefficients)
    approximation: str
    mode: str  # initial.mode
    n_mode: int  # initial.n: the seeded mode sits at k = 2 pi n/L
    n_cells: int
    transverse: bool  # the state carries g_y
    length: float  # L [mean free paths]
    dx: float
    warnings: list  # kinetic-theory warnings, as messages
    initial: dict  # the case's [initial] section
    run: dict  # the case's [run] section


def _setup(case: dict) -> BoxSetup:
    scene, init, run = case["scene"], case.get("initial", {}), case.get("run", {})
    mix, tc, approximation, kin_warnings = hcs_reference(case)
    mode = init.get("mode", "transverse")
    n_mode = int(init.get("n", 1))
    N = int(scene.get("n_cells", 128))
    transverse = bool(scene.get("transverse", mode in ("transverse", "noise")
                                or (mode == "file" and states.file_has_wy(init["path"]))))
    if mode == "transverse" and not transverse:
        raise ValueError("initial.mode = 'transverse' needs scene.transverse = true")
    L = float(scene.get("length", 0.0))
    if mode == "file":
        L = states.check_length(init["path"], L)
    if L <= 0.0:  # size the box so that mode n sits at k = k_over_kc * k_c of the seeded branch
        kc = critical_wavenumbers(tc)
        k_c = float(kc.longitudinal if mode == "longitudinal" else kc.transverse)
        if not (np.isfinite(k_c) and k_c > 0):
            k_c = float(kc.transverse)
        if np.isfinite(k_c) and k_c > 2.0 * math.pi:
            raise ValueError(f"the HCS of this mixture is unstable down to wavelengths 2 pi/k_c = {2 * math.pi / k_c:.3g} "
                             f"mean free paths (k_c = {k_c:.3g}, lambda* = {float(tc.lambda_star):.3g}): shorter than a "
                             f"mean free path, outside Navier-Stokes hydrodynamics (k l << 1); nothing to resolve")
        if not (np.isfinite(k_c) and k_c > 0):
            raise ValueError(f"scene.length = 0 (auto) sizes the box from the unstable band, but this mixture has none "
                             f"(k_c = {k_c:g}, zeta* = {float(tc.state.zeta_star):.3g}); give scene.length > 0")
        L = 2.0 * math.pi * n_mode / (float(scene.get("k_over_kc", 0.5)) * k_c)
        if not (np.isfinite(L) and L > 0):
            raise ValueError(f"scene.k_over_kc = {scene.get('k_over_kc')} gives a box length L = {L:g}; "
                             f"use a moderate k_over_kc (e.g. 0.1-0.9)")
    dx = L / N
    return BoxSetup(mix, tc, approximation, mode, n_mode, N, transverse, L, dx, kin_warnings, init, run)


def box_length(case: dict) -> float:
    """The box length L [mean free paths] the runner uses for a validated case (scene.length = 0: auto)."""
    return float(_setup(case).length)


def _initial_state(mode, init, bp, s, k, vec, transverse, rng, perturbation=None):
    N = s.size
    x1H, (m1, m2) = bp.x_1H, bp.params[2:4]
    amp = float(init.get("amplitude", 1e-4))
    rho = theta = Pi = wx = wy = np.zeros(N)
    if mode == "file":
        return states.initial_rows(init["path"], 1, N, m1, m2, x1H, transverse=transverse)
    if mode == "transverse":
        wy = amp * np.cos(k * s)
    elif mode == "longitudinal":
        rho, theta, Pi, wx = (np.real(amp * v * np.exp(1j * k * s)) for v in vec)
    elif perturbation is not None:  # caller-given (rho, theta, Pi, w_x, w_y)(s), e.g. grid-independent noise
        rho, theta, Pi, wx, wy = np.asarray(perturbation(s), dtype=float)
    else:
        rho, theta, Pi, wx, wy = (amp * rng.standard_normal(N) for _ in range(5))
    return state_from_linear(x1H, m1, m2, rho, theta, Pi, (wx, wy) if transverse else (wx,))


def _survives_pure_gas(M_h: np.ndarray, s: complex, vec: np.ndarray) -> bool:
    """At x_1 = 0 or 1 the seeded state has no composition perturbation (rho := 0); True if the mode's
    vector with rho removed is still an eigenvector of M_h at s (the one-component modes), False for
    the concentration (tracer diffusion) mode, which a pure gas cannot carry."""
    v = np.array(vec, dtype=complex)
    v[0] = 0.0
    nv = np.linalg.norm(v)
    scale = np.max(np.abs(M_h)) + abs(s) + 1e-300
    # rows 1: only -- the rho row is the undefined composition of an absent species 1 at x_1 = 0 (and
    # decoupled at x_1 = 1); theta, Pi, w must evolve as the mode
    return bool(nv > 1e-6 and np.linalg.norm((M_h @ v - s * v)[1:]) < 1e-8 * scale * nv)


def _stable_dt(mats, L: float, N: int, dx: float, eta: float, cfl: float) -> float:
    km = 2.0 * math.pi * np.arange(1, N // 2 + 1) / L
    lam = float(np.max(np.abs(np.linalg.eigvals(discrete_matrices(mats, km[:, None, None], dx)))))
    k2 = discrete_wavenumbers(km[-1], dx)[1]
    lam = max(lam, eta * k2**2)
    return cfl * RK4_RADIUS / lam


def run_box_1d(case: dict, out_dir=None, perturbation=None, resume: runs.ResumePoint | None = None,
               extra_trackers=(), overwrite: bool = False) -> BoxResult:
    """Run scene ``hcs_1d`` for a validated case dict; write fields.h5 and summary.json to out_dir.

    ``perturbation`` (noise mode only): callable s -> (5, N) array of (rho, theta, Pi, w_x, w_y)
    replacing the per-cell white noise (granhydro.analysis.convergence uses grid-independent noise).
    ``resume``: continue from a stored frame (see :mod:`.runs`); frames are appended to fields.h5.
    A blow-up raises :class:`.runs.BlowUp`, an interrupt :class:`.runs.Interrupted`, each after
    writing summary.json (status "blow_up" / "interrupted") and keeping the frames so far.
    An existing non-empty ``out_dir`` is refused (FileExistsError) unless ``overwrite`` or ``resume``.
    """
    clock = RunClock()  # every numba compilation of the run goes into the printed compile time
    runs.check_output_dir(out_dir, overwrite or resume is not None)
    su = _setup(case)
    mix, tc, approximation, mode, n_mode, N = su.mixture, su.transport, su.approximation, su.mode, su.n_mode, su.n_cells
    transverse, L, dx, kin_warnings, init, run = su.transverse, su.length, su.dx, su.warnings, su.initial, su.run
    bp = box_parameters(mix, dx, approximation=approximation)
    disc = discretization_of(case)
    eq = _equation(disc, bp, N, transverse, case)
    grid = compat.periodic_grid_1d(L, N)
    s = (np.arange(N) + 0.5) * dx
    k = 2.0 * math.pi * n_mode / L
    mats = dispersion_matrices(tc)
    try:
        check_well_posed(mats, dx, kin_warnings, discretization=disc)
    except ValueError:  # say it again with the critical wavenumbers and the grid spacing that would do
        kc = critical_wavenumbers(tc)
        k_perp, k_par = float(np.nan_to_num(kc.transverse)), float(np.nan_to_num(kc.longitudinal))
        check_well_posed(mats, dx, kin_warnings, detail=f" (k_perp_c = {float(kc.transverse):.3g}, k_par_c = "
                         f"{float(kc.longitudinal):.3g});",
                         advice=f"use more cells or a smaller box, dx < ~{2.0 / max(k_perp, k_par, 1e-300):.3g}",
                         discretization=disc)
    branch = int(init.get("branch", 0))
    vec, left, records = None, None, []
    if mode == "longitudinal":
        M_h = grid_matrices(mats, k, dx, disc)  # spectral: M(k) itself
        w_h, V = np.linalg.eig(M_h)
        s_exact = complex(longitudinal_modes(tc, k).eigenvalues[branch])
        j = int(np.argmin(np.abs(w_h - s_exact)))  # the grid branch continuing branch `branch`
        vec = V[:, j] / V[np.argmax(np.abs(V[:, j])), j]
        vec = vec / np.linalg.norm(vec)
        left = np.linalg.inv(V)[j]  # row: left eigenvector, left @ V[:, j] = 1
        theory, theory_grid = s_exact.real, float(w_h[j].real)
        if bp.x_1H in (0.0, 1.0) and not _survives_pure_gas(M_h, w_h[j], vec):
            raise ValueError(f"initial.branch = {branch} is the concentration (tracer diffusion) mode, s = "
                             f"{s_exact.real:.6g}; a pure species (mixture.x1 = {bp.x_1H:g}) has no composition "
                             f"perturbation to seed it: choose another branch")
    elif mode == "transverse":
        theory = float(transverse_mode(tc, k))
        theory_grid = float(0.5 * bp.zeta_H - tc.eta_star * grid_wavenumbers(k, dx, disc)[1] ** 2)
        branch = "transverse"
    rng = np.random.default_rng(int(init.get("seed", 0)))
    y0 = _initial_state(mode, init, bp, s, k, vec, transverse, rng, perturbation)
    t_start = 0.0
    if resume is not None:
        y0, t_start = resume.start(y0)
    state = compat.state_collection(grid, y0, eq.labels)

    t_end = float(run.get("t_end", 20.0))
    if mode == "file" and resume is None:  # a state file's tau starts the clock
        t_start = states.check_start(init["path"], t_end)
    n_samples = int(run.get("n_samples", 200))
    interval = t_end / n_samples
    solver = str(run.get("solver", DEFAULT_SOLVER[disc]))
    stepper = solver_class(solver)
    cfl = float(run.get("cfl", 0.5))
    steps = StepPlan(interval, {"explicit": lambda: _stable_dt(mats, L, N, dx, float(tc.eta_star), cfl),
                                "implicit": lambda: _spectral_dt(eq, y0, dx, cfl, interval)},
                     scipy=SCIPY_DEFAULTS, jac_sparsity=lambda: jacobian_sparsity(len(eq.labels), N))
    dt, kwargs = stepper.plan(run, steps)  # dt: a whole number of steps per output interval (None: scipy's own)
    if dt is not None and t_end / dt > MAX_STEPS:
        raise ValueError(f"solver {solver} would need {t_end / dt:.3g} steps (dt = {dt:.3g}: explicit steps are "
                         f"limited by diffusion, dt ~ dx^2 at dx = {dx:.3g}); use run.solver = 'scipy' (BDF) "
                         f"or fewer cells (> {MAX_STEPS:.0e} steps refused)")
    m1, m2 = bp.params[2], bp.params[3]
    phase = np.exp(-1j * k * s) / N
    n_frames = int(case.get("output", {}).get("snapshots", 20))
    frame_dt = t_end / max(n_frames, 1)
    hist_path = None if out_dir is None else pathlib.Path(out_dir) / "history.json"
    names = ["n1", "n2", "gx"] + (["gy"] if transverse else []) + ["T"]

    def amplitude(y):  # the seeded mode's amplitude: w_y,k (transverse, noise) or the branch's left projection
        z = linear_variables(y, m1, m2, bp.x_1H) @ phase
        return z[-1] if mode == "transverse" else (left @ z[:4] if mode == "longitudinal" else z[-1])

    def momentum(y, t):
        g = y[2:4] if transverse else y[2:3]
        return g.sum(axis=1) * dx * math.exp(-0.5 * bp.zeta_H * t)

    def momentum_abs(y, t):
        g = y[2:4] if transverse else y[2:3]
        return np.abs(g).sum() * dx * math.exp(-0.5 * bp.zeta_H * t)

    growth = GrowthTracker(amplitude, interval, history_path=hist_path, frame_dt=frame_dt, measures={
        "mass": lambda y, t: [y[0].sum() * dx, y[1].sum() * dx], "mom": momentum, "mom_abs": momentum_abs})
    if resume is not None:  # samples taken before the stored frame
        growth.restore(resume.history, t_start)
    times, amps = growth.times, growth.amplitudes
    trackers = [BlowUpTracker(names, dx, interval), growth, *extra_trackers]
    info_meta = {"case": json.dumps(case), "parameters": json.dumps({
        "length": L, "n_cells": N, "dx": dx, "dt": dt, "solver": solver, "k": k, "zeta_H": bp.zeta_H,
        "x_1H": bp.x_1H, "fields": list(eq.labels), "py_pde": compat.PDE_VERSION, "discretization": disc,
        "units": "s in l = v0H/nu0H, tau in 1/nu0H; n_i/n_H, g = rho w/(n_H (m1+m2) v0H), T/T_H"})}
    if out_dir is not None:
        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        if resume is None:
            (out / "fields.h5").unlink(missing_ok=True)
        else:  # the frame at t_start is written again by the storage tracker
            compat.drop_frames_from(out / "fields.h5", t_start)
        storage = compat.file_storage(out / "fields.h5", info_meta, append=resume is not None)
        trackers.append(storage.tracker(frame_dt))
        runs.start_record(out, case, resumed_from=None if resume is None else t_start)

    # compile (or load from the disk cache) outside the timed stepping: the discretization's, then the solver's
    clock.warm_up_start()
    eq.warm_up(state)
    stepper.warm_up(eq, state)
    clock.warm_up_end()
    clock.stepping_start()
    status, message = "ok", ""
    try:
        with runs.interrupt_guard() as stop:
            trackers.append(InterruptTracker(stop, interval))
            final, info = solve(eq, state, t_end, solver=solver, dt=dt, trackers=trackers, t_start=t_start, stop=stop,
                                **kwargs)
    except runs.BlowUp as exc:
        status, message, final, info = "blow_up", str(exc), state, dict(getattr(eq, "diagnostics", {}))
    except compat.SolverFailure as exc:
        t_fail = float(times[-1]) if times else t_start
        hint = getattr(stepper, "failure_hint", "")
        status, message, final = "blow_up", f"solver {solver} failed after tau = {t_fail:.6g}: {exc}{hint}", state
        info = dict(getattr(eq, "diagnostics", {}))
    clock.stepping_end()
    compile_s, stepping_s = clock.compile_s, clock.stepping_s
    t_reached = float(times[-1]) if times else t_start
    if status == "ok" and compat.was_interrupted(info):
        status = "interrupted"
        message = (f"interrupted at tau = {t_reached:.6g} (last stored frame at tau = "
                   f"{frame_dt * math.floor(t_reached / frame_dt + 1e-9):.6g}); continue with "
                   f"granhydro run --resume {out_dir}")
    if status != "ok":
        summary = {"scene": "hcs_1d", "status": status, "message": message, "t_reached": t_reached,
                   "mixture": mix.as_dict(), "compile_time_s": compile_s, "stepping_time_s": stepping_s,
                   "numba_compile_s": clock.numba_compile_s}
        if out_dir is not None:
            runs.write_json_atomic(pathlib.Path(out_dir) / "summary.json", summary)
            runs.finish_record(out_dir, case, status, message, t_reached)
        raise (runs.BlowUp if status == "blow_up" else runs.Interrupted)(message)

    times_a, amps_a = np.array(times), np.array(amps)
    mass_a, mom_a, mom_abs = np.array(growth.samples["mass"]), np.array(growth.samples["mom"]), growth.samples["mom_abs"]
    window_frac = run.get("fit_window", [0.25, 1.0])
    window = [float(window_frac[0]) * t_end, float(window_frac[1]) * t_end]
    if mode in ("transverse", "longitudinal"):
        sim = growth.rate(window)
        records.append({"branch": branch, "k": k, "n": n_mode, "simulated": sim, "theory": theory,
                        "relative_error": _relative(sim, theory), "theory_grid": theory_grid,
                        "relative_error_grid": _relative(sim, theory_grid)})
    summary = {
        "scene": "hcs_1d", "status": "ok", "resumed_from_tau": None if resume is None else t_start, "mode": mode, "mixture": mix.as_dict(), "approximation": approximation,
        "grid": {"length": L, "n_cells": N, "dx": dx, "k_dx": k * dx},
        "run": {"solver": solver, "dt": dt, "t_end": t_end,
                "steps": int(info.get("solver", {}).get("steps", 0)), "discretization": disc,
                **({"scheme": eq.core.scheme, "dealias": eq.core.dealias,
                     "variables": getattr(eq.core, "variables", "conservative")} if disc == "spectral" else {})},
        "fit_window": window, "growth": records,
        "compile_time_s": compile_s, "stepping_time_s": stepping_s, "numba_compile_s": clock.numba_compile_s,
        "conservation": {
            "n1_max_relative_drift": runs.relative_drift(mass_a[:, 0], mass_a[0].sum()),
            "n2_max_relative_drift": runs.relative_drift(mass_a[:, 1], mass_a[0].sum()),
            "momentum_max_drift": float(np.max(np.abs(mom_a - mom_a[0]))),
            "momentum_max_drift_relative_to_L1": float(np.max(np.abs(mom_a - mom_a[0])) / max(max(mom_abs), 1e-300)),
            "note": "momentum as int g ds * exp(-zeta_H tau/2), Eq. (2.10) scaled; relative to max int |g| ds",
        },
        "zeta_star_H": bp.zeta_H, "warnings": kin_warnings,
        "units": "k in 1/l (l = v0H/nu0H), rates in nu0H; perturbations ~ exp(i k s + s tau)",
    }
    if out_dir is not None:
        runs.write_json_atomic(pathlib.Path(out_dir) / "summary.json", summary)
        runs.finish_record(out_dir, case, "ok", "", t_end)
    return BoxResult(summary=summary, times=times_a, amplitudes=amps_a, final_state=np.array(final.data))


def _equation(disc: str, bp, N: int, transverse: bool, case: dict):
    """The PDE object of the chosen discretization (finite volume: HCSBox1D; spectral: SpectralBox, Ny = 1)."""
    if disc != "spectral":
        return HCSBox1D(bp, transverse=transverse)
    from ..boxes import Box2DParameters
    from ..spectral import SpectralBox
    from ..spectral.stepping_log import LogSpectralBox
    from ...cases import variables_of

    bp2 = Box2DParameters(box=bp, params=np.ascontiguousarray(np.append(bp.params, bp.params[0])))
    cls = LogSpectralBox if variables_of(case) == "log" else SpectralBox
    return cls(bp2, (N, 1), transverse, scheme=str(case.get("run", {}).get("scheme", "etdrk4")),
               dealias=str(case["scene"].get("dealias", "2/3")))


def _spectral_dt(eq, y0: np.ndarray, dx: float, cfl: float, interval: float) -> float:
    """Default spectral step: the linear part is propagated exactly (ETDRK4) or implicitly (SBDF2), so
    only the nonlinear remainder limits dt: cfl dx/max(|w| + c_s) times 4 (ETDRK4, four stages) or 1,
    at most the output interval."""
    with np.errstate(invalid="ignore", divide="ignore"):
        speed = eq.max_signal_speed(eq.to5(y0))
    speed = speed if np.isfinite(speed) and speed > 0 else 1.0
    return min(interval, (4.0 if eq.core.scheme == "etdrk4" else 1.0) * cfl * dx / speed)


def jacobian_sparsity(n_fields: int, n_cells: int):
    """Sparsity of d(rhs)/d(y) for the 3-point flux stencil: every field couples to every field
    in cells i-1, i, i+1 (periodic); flattened in py-pde's (field, cell) order."""
    from scipy.sparse import lil_matrix

    S = lil_matrix((n_fields * n_cells, n_fields * n_cells), dtype=np.int8)
    for a in range(n_fields):
        for b in range(n_fields):
            for i in range(n_cells):
                for o in (-1, 0, 1):
                    S[a * n_cells + i, b * n_cells + (i + o) % n_cells] = 1
    return S.tocsr()
