"""The pseudo-spectral box in log rows (scene.variables = "log"): the rate is the conservative rate
transformed by the chain rule, its linear operator has the continuum eigenvalues, seeded modes grow
at them, n and T stay positive where the conservative rows go negative, and (slow) the 2D cluster
collapse is followed past tau = 53."""

import math
import pathlib

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.hydro.boxes import box_parameters_2d  # noqa: E402
from granhydro.hydro.scenes.box1d import run_box_1d  # noqa: E402
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402
from granhydro.hydro.spectral import SpectralCore  # noqa: E402
from granhydro.hydro.spectral.equations import rhs_numpy  # noqa: E402
from granhydro.hydro.spectral.equations_log import (from_log, rate_chain_rule, rhs_log_numpy,  # noqa: E402
                                                    to_log)
from granhydro.hydro.spectral.stepping_log import LogSpectralCore  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import longitudinal_modes  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIG7 = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def _smooth_state(N, Ny, L, x1H, m1, m2, amp=0.02, seed=0):
    """A band-limited (|m| <= 3) perturbed HCS state (5, N, Ny) (as tests/hydro/test_spectral.py)."""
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
    x1 = x1H * (1 + f[0])
    T = 1 + f[1]
    n = (1 + f[2]) / T
    n1, n2 = x1 * n, (1 - x1) * n
    r = m1 * n1 + m2 * n2
    return np.array([n1, n2, r * f[3], r * f[4], T])


def _mixture(x1=0.2, mass_ratio=4.0, alpha=0.9):
    return Mixture.create(dim=3, mass_ratio=mass_ratio, size_ratio=1.0, alpha=alpha, x_1=x1)


@pytest.mark.parametrize("Ny", [1, 16])
def test_compiled_log_rate_equals_numpy_reference(Ny):
    """The compiled log-row rate (no dealiasing) equals the readable numpy one to round-off (1D and 2D)."""
    bp = box_parameters_2d(_mixture(), 40.0 / 16)
    y = _smooth_state(16, Ny, 40.0, 0.2, bp.params[2], bp.params[3])
    core = LogSpectralCore(bp, (16, Ny), dealias="none")
    U = core.hat(y)
    fast = core.phys_log(core.rate(U))
    ref = core.phys_log(core.hat_log(rhs_log_numpy(core.phys_log(U), bp)))
    assert np.max(np.abs(fast - ref)) < 1e-12 * np.max(np.abs(ref))
    zH = np.zeros((5, 16, Ny))
    zH[1] = 0.2
    assert np.max(np.abs(rhs_log_numpy(zH, bp))) < 1e-15  # the HCS is a fixed point


@pytest.mark.parametrize("mix", [dict(x1=0.2, mass_ratio=4.0), dict(x1=0.7, mass_ratio=0.3, alpha=0.7)])
def test_log_rate_is_the_conservative_rate_by_the_chain_rule(mix):
    """On a smooth band-limited 64^2 state the log rate equals the chain-rule transform of the
    conservative rate (rhs_numpy) to round-off: the derivation of equations_log is the same physics.
    The two differ by the pseudo-spectral product error only, which decays spectrally (at 16^2 it
    is 1e-3 of the rate, at 32^2 2e-8: measured when writing this test)."""
    N = 64
    bp = box_parameters_2d(_mixture(**mix), 40.0 / N)
    m1, m2 = bp.params[2], bp.params[3]
    y = _smooth_state(N, N, 40.0, mix["x1"], m1, m2)
    z = to_log(y, m1, m2)
    assert np.max(np.abs(from_log(z, m1, m2) - y)) < 1e-15
    want = rate_chain_rule(y, rhs_numpy(y, bp), m1, m2)
    got = rhs_log_numpy(z, bp)
    assert np.max(np.abs(got - want)) < 1e-12 * np.max(np.abs(want))


def test_log_linear_operator_has_the_continuum_eigenvalues():
    """L_z(k) of the log rows: the eigenvalues of Eq. (8.28) and s_perp (Eq. 8.20), as the conservative L(k)."""
    mix = _mixture()
    bp = box_parameters_2d(mix, 1.0)
    A0, A1, A2 = LogSpectralCore(bp, (8, 1)).coeffs
    C0, C1, C2 = SpectralCore(bp, (8, 1)).coeffs
    tc = transport_coefficients(mix, "free", "maxwellian")
    for k in (0.05, 0.3, 0.8):
        ev = np.linalg.eigvals(A0 + 1j * k * A1 + k * k * A2)
        evc = np.linalg.eigvals(C0 + 1j * k * C1 + k * k * C2)
        want = list(longitudinal_modes(tc, k).eigenvalues) + [0.5 * tc.state.zeta_star - tc.eta_star * k * k]
        for w in want:
            assert np.min(np.abs(ev - w)) < 1e-7 * max(1.0, abs(w))
            assert np.min(np.abs(evc - w)) < 1e-7 * max(1.0, abs(w))


def _case1d(mode, variables, N=16, t_end=10.0, mixture=FIG7, **initial):
    return {"mixture": dict(mixture), "scene": {"kind": "hcs_1d", "n_cells": N, "transverse": mode != "longitudinal",
                                                "discretization": "spectral", "variables": variables},
            "initial": {"mode": mode, **initial}, "run": {"t_end": t_end, "n_samples": 20}}


@pytest.mark.parametrize("mode", ["transverse", "longitudinal"])
@pytest.mark.parametrize("mixture", [FIG7, {**FIG7, "x1": 0.6, "mass_ratio": 0.5, "alpha": 0.8}])
def test_seeded_mode_grows_at_the_eigenvalue_in_log_rows(mode, mixture):
    """A seeded linear mode grows at the continuum eigenvalue in the log rows as in the conservative
    rows (both < 1e-6 with 16 cells: stepping and the amplitude-1e-4 nonlinearity only)."""
    errs = {}
    for v in ("conservative", "log"):
        s = run_box_1d(_case1d(mode, v, mixture=mixture)).summary
        assert s["run"]["variables"] == v
        errs[v] = s["growth"][0]["relative_error"]
    assert errs["log"] < 1e-6 and errs["conservative"] < 1e-6, errs


def test_shear_mode_grows_at_eq_8_20_in_the_2d_log_box():
    """2D log box (default for hcs_2d spectral), shear mode w_y = 1e-4 cos(2 pi s_x/L): the growth of
    E_perp^(1/2) is s_perp(k) of Eq. (8.20), and the same as in the conservative box to 1e-9."""
    mix = _mixture()
    tc = transport_coefficients(mix, "free", "maxwellian")
    L = 40.0
    k = 2 * math.pi / L
    want = 0.5 * tc.state.zeta_star - tc.eta_star * k * k
    got = {}
    for v in ("conservative", "log"):
        case = {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "n_cells": 32, "length": L,
                                                 "discretization": "spectral", "variables": v},
                "initial": {"mode": "transverse", "amplitude": 1e-4}, "run": {"t_end": 10.0, "n_samples": 20},
                "output": {"figures": False}}
        h = run_box_2d(case).summary["history"]
        t, e = np.array(h["tau"]), np.array(h["kinetic_energy_transverse"])
        got[v] = np.polyfit(t[5:], 0.5 * np.log(e[5:]), 1)[0]
    for v, s in got.items():  # measured 1.2e-3 for both: SBDF2 at the CFL step, the same in both rows
        assert abs(s - want) < 2e-3 * abs(want), (v, s, want)
    assert abs(got["log"] - got["conservative"]) < 1e-9 * abs(want)


def _cluster_state(N, L, m1, m2, peak=30.0, width=1.0):
    """A Gaussian density cluster (peak n = ``peak``, sigma = ``width`` mean free paths: 0.8 cells at
    N = 32, L = 40) colder where dense, with an inflow towards it: a collapse the grid cannot resolve."""
    s = (np.arange(N) + 0.5) * L / N - 0.5 * L
    X, Y = np.meshgrid(s, s, indexing="ij")
    r2 = X**2 + Y**2
    n = 0.8 + (peak - 0.8) * np.exp(-0.5 * r2 / width**2)
    T = 1.0 / (1.0 + 0.3 * (n - 0.8))
    x1 = 0.2 + 0.02 * np.exp(-0.5 * r2 / width**2)
    amp = -0.3 * np.exp(-0.5 * r2 / (3 * width) ** 2)
    rho = (m1 * x1 + m2 * (1 - x1)) * n
    return np.array([x1 * n, (1 - x1) * n, rho * amp * X / (3 * width), rho * amp * Y / (3 * width), T])


def test_log_rows_keep_n_and_T_positive_where_conservative_rows_do_not():
    """An under-resolved cluster (sigma = 0.8 cells, peak 30 n_H, cold, with inflow) on 32^2: its
    spectral projection in conservative rows already has n~ < 0 (Gibbs undershoot, measured -0.41),
    and 20 SBDF2 steps end non-finite; in log rows n~ = e^{z_0} and T~ = e^{z_4} stay positive by
    construction (measured min n~ 0.75, min T~ 0.14) and the state stays finite."""
    N, L = 32, 40.0
    bp = box_parameters_2d(_mixture(), L / N)
    y = _cluster_state(N, L, bp.params[2], bp.params[3])
    cons = SpectralCore(bp, (N, N), scheme="sbdf2")
    yc0 = cons.phys(cons.hat(y))
    assert (yc0[0] + yc0[1]).min() < 0.0  # the test can fail: the conservative rows lose positivity
    with np.errstate(all="ignore"):
        yc = cons.phys(cons.advance(cons.hat(y), 2e-3, 20))
    assert not (np.all(np.isfinite(yc)) and (yc[0] + yc[1]).min() > 0)
    core = LogSpectralCore(bp, (N, N), scheme="sbdf2")
    yl0 = core.phys(core.hat(y))
    yl = core.phys(core.advance(core.hat(y), 2e-3, 20))
    for z in (yl0, yl):
        assert np.all(np.isfinite(z))
        assert (z[0] + z[1]).min() > 0.0 and z[4].min() > 0.0
        assert z[0].min() > 0.0 and z[1].min() > 0.0  # x1 stayed inside (0, 1) here as well


def test_core_keeps_its_log_spectrum_between_intervals():
    """hat(phys(U)) is U itself (no re-projection of e^{z} per output interval): a run is the same
    whatever the output interval (fixed dt)."""
    bp = box_parameters_2d(_mixture(), 40.0 / 16)
    core = LogSpectralCore(bp, (16, 16), scheme="sbdf2")
    U = core.hat(_smooth_state(16, 16, 40.0, 0.2, bp.params[2], bp.params[3], amp=0.1))
    y = core.phys(U)
    assert np.array_equal(core.hat(y), U)
    y[0, 0, 0] += 1e-3  # a changed state is re-encoded
    assert not np.array_equal(core.hat(y), U)
    finals = []
    for n_samples in (4, 16):
        case = {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "n_cells": 32, "length": 40.0,
                                                 "discretization": "spectral", "variables": "log"},
                "initial": {"mode": "noise", "amplitude": 0.05, "seed": 1},
                "run": {"t_end": 4.0, "dt": 0.05, "n_samples": n_samples}, "output": {"figures": False}}
        finals.append(run_box_2d(case).final_state)
    assert np.max(np.abs(finals[0] - finals[1])) < 1e-12


@pytest.mark.parametrize("scene, word", [
    ({"discretization": "spectral", "variables": "primitive"}, "scene.variables"),
    ({"discretization": "finite_volume", "variables": "log"}, "scene.variables"),
])
def test_variables_key_is_validated(scene, word):
    from granhydro.cases import CaseError, validate

    data = {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "driving": "free", **scene},
            "initial": {"mode": "noise"}, "run": {}}
    with pytest.raises(CaseError, match=word):
        validate(data)


def test_default_variables_per_scene():
    from granhydro.cases import variables_of

    assert variables_of({"scene": {"kind": "hcs_1d"}}) == "conservative"
    assert variables_of({"scene": {"kind": "hcs_2d"}}) == "log"
    assert variables_of({"scene": {"kind": "hcs_2d", "variables": "conservative"}}) == "conservative"


@pytest.mark.slow
def test_log_box_follows_the_collapse_past_tau_53(tmp_path):
    """cases/hcs_2d_collapse.toml at 64^2, spectral (log rows, the hcs_2d default), the cluster-width
    stop off: the run reaches tau = 53 with n, T > 0 and a peak density above 10 n_H, where the
    conservative rows lose positivity at tau ~ 50-52.5 (README, issue 11)."""
    from granhydro.cases import load_case

    case = load_case(ROOT / "cases/hcs_2d_collapse.toml",
                     ["scene.n_cells=64", "scene.discretization=spectral", "scene.min_cluster_cells=0",
                      "run.t_end=53.0", "output.figures=false"]).data
    s = run_box_2d(case, tmp_path / "run").summary
    assert s["status"] == "ok" and s["t_reached"] == pytest.approx(53.0)
    assert s["run"]["variables"] == "log"
    assert min(s["history"]["n_min"]) > 0 and min(s["history"]["T_min"]) > 0
    assert s["peak_density"] > 10.0


def test_log_box_step_follows_the_rate_of_ln_n():
    """The log box's CFL speed is max(|w| + c_s) until the last interval's max |d ln n/d tau| times
    h/RATE_LIMIT exceeds it (dt <= cfl RATE_LIMIT/r); non-finite cells are skipped, the speed capped."""
    from granhydro.hydro.spectral.stepping_log import MAX_SPEED, RATE_LIMIT, LogSpectralBox

    bp = box_parameters_2d(_mixture(), 40.0 / 16)
    eq = LogSpectralBox(bp, (16, 16), scheme="sbdf2")
    y = _smooth_state(16, 16, 40.0, 0.2, bp.params[2], bp.params[3])
    base = eq.max_signal_speed(y)
    assert 0.1 < base < 5.0
    eq.core.change_rate = 0.1 * RATE_LIMIT  # h r/RATE_LIMIT = 0.25 < base
    assert eq.max_signal_speed(y) == base
    eq.core.change_rate = 10.0
    assert eq.max_signal_speed(y) == pytest.approx(min(2.5 * 10.0 / RATE_LIMIT, MAX_SPEED))
    y[4, 0, 0] = np.inf
    eq.core.change_rate = 0.0
    assert np.isfinite(eq.max_signal_speed(y)) and eq.max_signal_speed(y) <= MAX_SPEED


@pytest.mark.parametrize("x1", [0.0, 1.0])
def test_pure_species_in_log_rows(x1):
    """x1 = 0 or 1 exactly: the x1 row stays exactly 0 or 1 (so the absent species exactly absent) and
    the shear mode grows at Eq. 8.20 (measured 1.4e-9 and 3.3e-9)."""
    res = run_box_1d(_case1d("transverse", "log", mixture={**FIG7, "x1": x1}))
    absent = 0 if x1 == 0.0 else 1
    assert np.max(np.abs(res.final_state[absent])) < 1e-13
    assert res.summary["growth"][0]["relative_error"] < 1e-6
