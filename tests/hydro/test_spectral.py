"""Fourier pseudo-spectral boxes (scene.discretization = "spectral"): reference vs compiled rate,
growth against the continuum eigenvalues (no modified wavenumber), conservation, relabelling
1 <-> 2, pure species, agreement with the finite-volume box, and compile time outside stepping."""

import gc
import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.hydro import runs  # noqa: E402
from granhydro.hydro import _pde_compat as compat  # noqa: E402
from granhydro.hydro.boxes import box_parameters_2d  # noqa: E402
from granhydro.hydro.scenes import box1d  # noqa: E402
from granhydro.hydro.scenes.box1d import run_box_1d  # noqa: E402
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402
from granhydro.hydro.spectral import SpectralCore  # noqa: E402
from granhydro.hydro.spectral.equations import rhs_numpy  # noqa: E402
from granhydro.hydro.solvers.spectral import positivity_limit  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import longitudinal_modes  # noqa: E402

FIG7 = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def _mixture(x1=0.2, mass_ratio=4.0):
    return Mixture.create(dim=3, mass_ratio=mass_ratio, size_ratio=1.0, alpha=0.9, x_1=x1)


def _smooth_state(N, Ny, L, x1H, m1, m2, amp=0.02, seed=0):
    """A band-limited (|m| <= 3) perturbed HCS state (5, N, Ny)."""
    rng = np.random.default_rng(seed)
    s = (np.arange(N) + 0.5) * L / N
    t = (np.arange(Ny) + 0.5) * L / max(Ny, 1)
    X, Y = np.meshgrid(s, t, indexing="ij")
    f = []
    for _ in range(5):
        a = np.zeros_like(X)
        for mx in range(-3, 4):
            for my in (range(-3, 4) if Ny > 1 else (0,)):
                a += rng.standard_normal() * np.cos(2 * math.pi * (mx * X + my * Y) / L + rng.uniform(0, 2 * math.pi))
        f.append(amp * a / np.std(a))
    x1 = x1H * (1 + f[0]) if 0 < x1H < 1 else np.full_like(X, x1H)
    T = 1 + f[1]
    n = (1 + f[2]) / T
    n1, n2 = x1 * n, (1 - x1) * n
    r = m1 * n1 + m2 * n2
    return np.array([n1, n2, r * f[3], r * f[4] if Ny > 1 else r * f[4], T])


def _case1d(mode, N=16, t_end=10.0, mixture=FIG7, **initial):
    return {"mixture": dict(mixture), "scene": {"kind": "hcs_1d", "n_cells": N, "transverse": mode != "longitudinal",
                                                "discretization": "spectral"},
            "initial": {"mode": mode, **initial}, "run": {"t_end": t_end, "n_samples": 20}}


@pytest.mark.parametrize("Ny", [1, 16])
def test_compiled_rate_equals_numpy_reference(Ny):
    """The compiled Fourier-space rate (no dealiasing) equals the readable numpy rate to round-off,
    in 1D (Ny = 1) and 2D."""
    mix = _mixture()
    bp = box_parameters_2d(mix, 40.0 / 16)
    y = _smooth_state(16, Ny, 40.0, 0.2, bp.params[2], bp.params[3])
    core = SpectralCore(bp, (16, Ny), dealias="none")
    U = core.hat(y)  # without the Nyquist modes (which carry no first derivative)
    fast = core.phys(core.rate(U))
    ref = core.phys(core.hat(rhs_numpy(core.phys(U), bp)))
    assert np.max(np.abs(fast - ref)) < 1e-12 * np.max(np.abs(ref))
    # the HCS is a fixed point
    yH = np.zeros_like(y)
    yH[0], yH[1], yH[4] = 0.2, 0.8, 1.0
    assert np.max(np.abs(rhs_numpy(yH, bp))) < 1e-15


def test_linear_operator_has_the_continuum_eigenvalues():
    """L(k) = A0 + i k A1 + k^2 A2 from the rate: its eigenvalues are those of Eq. (8.28) and s_perp (Eq. 8.20)."""
    mix = _mixture()
    bp = box_parameters_2d(mix, 1.0)
    A0, A1, A2 = SpectralCore(bp, (8, 1)).coeffs
    tc = transport_coefficients(mix, "free", "maxwellian")
    for k in (0.05, 0.3, 0.8):
        ev = np.linalg.eigvals(A0 + 1j * k * A1 + k * k * A2)
        want = list(longitudinal_modes(tc, k).eigenvalues) + [0.5 * tc.state.zeta_star - tc.eta_star * k * k]
        for w in want:
            assert np.min(np.abs(ev - w)) < 1e-7 * max(1.0, abs(w))


@pytest.mark.parametrize("mode", ["transverse", "longitudinal"])
def test_growth_is_the_continuum_eigenvalue(mode):
    """16 cells suffice: theory_grid is the continuum eigenvalue and the error (time stepping, the
    amplitude-1e-4 nonlinearity, fit) is < 1e-6; conservation to round-off."""
    s = run_box_1d(_case1d(mode)).summary
    g = s["growth"][0]
    assert g["theory_grid"] == pytest.approx(g["theory"], rel=1e-9)
    assert g["relative_error"] < 1e-6
    c = s["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    assert s["run"]["discretization"] == "spectral" and s["run"]["scheme"] == "etdrk4"


@pytest.mark.parametrize("scheme", ["etdrk4", "sbdf2"])
def test_noise_conserves_species_and_momentum(scheme):
    case = _case1d("noise", N=32, t_end=5.0, amplitude=1e-2)
    case["run"]["scheme"] = scheme
    c = run_box_1d(case).summary["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    assert c["momentum_max_drift_relative_to_L1"] < 1e-12


def test_relabelling_species_gives_the_same_rate():
    """Swapping the labels 1 <-> 2 (x1 -> 1 - x1, m1/m2 -> m2/m1, rows n1 <-> n2) swaps the rate's rows."""
    a = box_parameters_2d(_mixture(0.2, 4.0), 2.5)
    b = box_parameters_2d(_mixture(0.8, 0.25), 2.5)
    y = _smooth_state(16, 16, 40.0, 0.2, a.params[2], a.params[3])
    yb = y[[1, 0, 2, 3, 4]]
    ra = SpectralCore(a, (16, 16)).rate(SpectralCore(a, (16, 16)).hat(y))
    cb = SpectralCore(b, (16, 16))
    rb = cb.rate(cb.hat(yb))
    assert np.max(np.abs(ra[[1, 0, 2, 3, 4]] - rb)) < 1e-11 * np.max(np.abs(ra))


@pytest.mark.parametrize("x1", [0.0, 1.0])
def test_pure_species_is_the_one_component_gas(x1):
    """x1 = 0 or 1 exactly: the absent species stays exactly absent and the shear mode grows at Eq. 8.20."""
    res = run_box_1d(_case1d("transverse", mixture={**FIG7, "x1": x1}))
    absent = 0 if x1 == 0.0 else 1
    assert np.max(np.abs(res.final_state[absent])) < 1e-13
    assert res.summary["growth"][0]["relative_error"] < 1e-6


def test_positivity_limit_is_conservative():
    y = np.ones((5, 8, 8))
    y[0, 3, 3] = -0.1
    y[4, 1, 1] = 1e-6
    total = y[0].sum()
    assert positivity_limit(y, 1e-3) == 2
    assert y[0].min() >= 1e-3 * y[0].mean() - 1e-15 and y[4].min() > 0
    assert abs(y[0].sum() - total) < 1e-13 * total


def _box2d(disc, N, t_end):
    return {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "n_cells": N, "length": 40.0, "discretization": disc},
            "initial": {"mode": "noise", "amplitude": 0.02, "seed": 3}, "run": {"t_end": t_end, "n_samples": 10},
            "output": {"figures": False}}


def test_spectral_and_finite_volume_2d_follow_the_same_trajectory():
    """Short 2D noise run (64^2, L = 40, tau = 8): kinetic energy and vorticity histories of the two
    discretizations agree within 8 % (the finite-volume O(dx^2) error on the decaying |k| ~ 2 k_c
    noise: 25 % at 32^2, 2-7 % at 64^2) with the central flux; conservation to round-off.  The
    default MUSCL-Rusanov flux is not compared here: its limiter acts on noise at k dx ~ 1.4 (64^2)
    and damps it by up to 20 % over tau = 8 (it converges with N; see the README's cluster numbers)."""
    case = _box2d("finite_volume", 64, 8.0)
    case["scene"]["flux"] = "central"
    fv = run_box_2d(case).summary
    case_sp = _box2d("spectral", 64, 8.0)
    case_sp["scene"]["variables"] = "conservative"  # species numbers to round-off (the log rows: test_spectral_log.py)
    sp = run_box_2d(case_sp).summary
    for key in ("kinetic_energy", "vorticity_rms"):
        a, b = np.array(fv["history"][key]), np.array(sp["history"][key])
        assert np.max(np.abs(a - b) / np.abs(b)) < 0.08, key
    c = sp["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    assert sp["run"]["discretization"] == "spectral"


def _signatures() -> int:
    from numba.core.registry import CPUDispatcher

    return sum(len(o.signatures) for o in gc.get_objects() if issubclass(type(o), CPUDispatcher))  # no weakproxy access


@pytest.mark.parametrize("disc", ["spectral", "finite_volume"])
def test_no_compilation_inside_the_timed_stepping(disc, monkeypatch):
    """compile_time_s is the whole compile: no numba signature is added inside the timed stepping
    (the solve call, py-pde's controller included) -- counted before and after it."""
    case = _case1d("transverse", N=24, t_end=2.0)
    case["scene"]["discretization"] = disc
    case["scene"]["n_cells"] = 24 + (disc == "finite_volume") * 8 + 2  # a grid size not seen before
    counts = []
    solve = box1d.solve

    def counted(*args, **kwargs):
        counts.append(_signatures())
        out = solve(*args, **kwargs)
        counts.append(_signatures())
        return out

    monkeypatch.setattr(box1d, "solve", counted)
    run_box_1d(case)
    assert len(counts) == 2 and counts[0] == counts[1]


def test_negative_density_is_reported_as_a_blow_up():
    """A state with a negative density is reported at tau = 0, naming field and cell (as the finite-volume box)."""
    y0 = _smooth_state(32, 32, 40.0, 0.2, 0.8, 0.2)
    y0[0, 2, 2] = -1.0
    with pytest.raises(runs.BlowUp, match="n1 is negative"):
        run_box_2d(_box2d("spectral", 32, 1.0), resume=runs.ResumePoint(t=0.0, state=y0))


def test_phi_functions_match_the_augmented_exponential():
    """Eigendecomposition phi_j(A) (the fast path) equals the augmented-matrix exponential."""
    import scipy.linalg

    from granhydro.hydro.spectral.stepping import phi_functions

    rng = np.random.default_rng(2)
    A = rng.standard_normal((3, 5, 5)) * np.array([0.01, 1.0, 30.0])[:, None, None]
    got = phi_functions(A)
    W = np.zeros((3, 20, 20))
    W[:, :5, :5] = A
    for b in range(3):
        W[:, 5 * b:5 * b + 5, 5 * b + 5:5 * b + 10] = np.eye(5)
    E = scipy.linalg.expm(W)
    for b in range(4):
        want = E[:, :5, 5 * b:5 * b + 5]
        assert np.max(np.abs(got[b] - want)) < 1e-9 * max(1.0, np.max(np.abs(want)))


@pytest.mark.parametrize("scene, run, word", [
    ({"discretization": "chebyshev"}, {}, "scene.discretization"),
    ({"discretization": "spectral", "dealias": "1/2"}, {}, "scene.dealias"),
    ({"discretization": "spectral"}, {"scheme": "rk4"}, "run.scheme"),
    ({"discretization": "finite_volume", "dealias": "2/3"}, {}, "scene.dealias"),
])
def test_case_validation_names_the_key(scene, run, word):
    from granhydro.cases import CaseError, validate

    data = {"mixture": dict(FIG7), "scene": {"kind": "hcs_1d", "driving": "free", **scene},
            "initial": {"mode": "transverse"}, "run": dict(run)}
    with pytest.raises(CaseError, match=word):
        validate(data)


def test_explicit_spectral_discretization_replaces_a_finite_volume_solver():
    """The bundled 1D cases name granhydro-rk4; --set scene.discretization=spectral alone must run the
    spectral box (its only solver), not stop at the case's finite-volume solver."""
    from granhydro.cases import validate

    data = {"mixture": dict(FIG7), "scene": {"kind": "hcs_1d", "driving": "free", "discretization": "spectral"},
            "initial": {"mode": "transverse"}, "run": {"solver": "granhydro-rk4", "method": "BDF"}}
    run = validate(data)["run"]
    assert run["solver"] == "granhydro-spectral" and "method" not in run


def test_bundled_case_runs_spectral_with_one_override(tmp_path, root):
    from granhydro.cases import load_case
    from granhydro.hydro import run_box_1d

    case = load_case(root / "cases/hcs_1d_longitudinal.toml", ["scene.discretization=spectral", "scene.n_cells=16"]).data
    g = run_box_1d(case, tmp_path / "sp").summary["growth"][0]
    assert g["theory_grid"] == pytest.approx(g["theory"], rel=1e-12) and g["relative_error"] < 1e-6


def test_default_discretization_per_scene():
    from granhydro.cases import discretization_of

    assert discretization_of({"scene": {"kind": "hcs_1d"}}) == "spectral"
    assert discretization_of({"scene": {"kind": "hcs_2d"}}) == "finite_volume"
    assert discretization_of({"scene": {"kind": "hcs_1d"}, "run": {"solver": "granhydro-rk4"}}) == "finite_volume"


def test_relabelled_run_is_the_same_run():
    """A 1D noise run of (x1 = 0.2, m1/m2 = 4) and of the relabelled mixture (x1 = 0.8, m1/m2 = 1/4) from
    the relabelled initial state end in relabelled states (to round-off of the stepping)."""
    a = _case1d("noise", N=16, t_end=2.0, amplitude=1e-2, seed=4)
    b = _case1d("noise", N=16, t_end=2.0, mixture={**FIG7, "x1": 0.8, "mass_ratio": 0.25}, amplitude=1e-2, seed=4)
    ra = run_box_1d(a)
    y0 = ra.final_state  # start b from a's state relabelled, run both on for the same time
    yb = y0[[1, 0, 2, 3, 4]]
    a2 = run_box_1d(a, resume=runs.ResumePoint(t=0.0, state=y0)).final_state
    b2 = run_box_1d(b, resume=runs.ResumePoint(t=0.0, state=yb)).final_state
    assert np.max(np.abs(a2[[1, 0, 2, 3, 4]] - b2)) < 1e-11 * np.max(np.abs(a2))
