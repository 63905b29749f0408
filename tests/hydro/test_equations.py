"""Scaled 1D HCS-box equations: tables, numpy vs compiled RHS, fixed point, linearisation vs M(k)."""

import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.hydro.finite_volume._kernels_1d import rhs_hcs_1d, rk4_steps  # noqa: E402
from granhydro.hydro.finite_volume.equations_1d import box_parameters, discrete_matrices, rhs_numpy  # noqa: E402
from granhydro.hydro.tables import coefficient_table, evaluate_table  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import dispersion_matrices, transverse_mode  # noqa: E402

MIXTURES = [
    Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2),  # review Fig. 7
    Mixture.create(dim=2, mass_ratio=0.5, size_ratio=2.0, alpha_11=0.95, alpha_22=0.7, alpha_12=0.8, x_1=0.6),
]


def _hcs(mix, N, shear=True):
    x1 = float(mix.x_1)
    rows = [np.full(N, x1), np.full(N, 1 - x1), np.zeros(N)] + ([np.zeros(N)] if shear else []) + [np.ones(N)]
    return np.array(rows)


@pytest.mark.parametrize("mix", MIXTURES)
def test_table_interpolation_error_below_1e_9(mix, rng):
    """Cubic splines on 2049 points reproduce the kinetic core off-grid to < 1e-9 relative."""
    table = coefficient_table(mix)
    x = rng.uniform(0.01, 0.99, 200)
    tc = transport_coefficients(mix.with_x_1(x), "free", on_invalid="ignore")
    exact = np.array([tc.state.zeta_star, tc.D_star, tc.D_p_star, tc.D_prime_star, tc.eta_star,
                      tc.D_dprime_star, tc.L_star, tc.lambda_star])
    got = evaluate_table(table, x)
    scale = np.max(np.abs(exact), axis=1, keepdims=True)
    assert np.max(np.abs(got - exact) / scale) < 1e-9


@pytest.mark.parametrize("shear", [True, False])
@pytest.mark.parametrize("mix", MIXTURES)
def test_numpy_and_compiled_rhs_agree(mix, shear, rng):
    N = 48
    bp = box_parameters(mix, 0.37)
    y = _hcs(mix, N, shear) * (1 + 0.05 * rng.standard_normal((5 if shear else 4, N)))
    y[2:-1] = 0.05 * rng.standard_normal((y.shape[0] - 3, N))
    a = rhs_numpy(y, bp)
    b = rhs_hcs_1d(y, bp.params, bp.table.coefficients)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-14 * np.max(np.abs(a)))


@pytest.mark.parametrize("mix", MIXTURES)
def test_hcs_is_a_fixed_point(mix):
    """Unperturbed HCS: n_i = x_iH, w = 0, T~ = 1 stays put in scaled variables, i.e. Haff's law
    T = T_H(t) (Eq. 8.11) at constant density in real time."""
    bp = box_parameters(mix, 0.5)
    y0 = _hcs(mix, 32)
    assert np.max(np.abs(rhs_numpy(y0, bp))) < 1e-14
    y = rk4_steps(y0.copy(), bp.params, bp.table.coefficients, 0.01, 500)
    np.testing.assert_allclose(y, y0, rtol=0, atol=1e-13)


def _linearised(bp, mix, N, L, n_mode, eps=1e-7):
    """5x5 matrix of d/dtau (rho, theta, Pi, w_x, w_y)_k from central differences of rhs_numpy."""
    dx = L / N
    s = (np.arange(N) + 0.5) * dx
    k = 2 * math.pi * n_mode / L
    x1H, m1, m2 = float(mix.x_1), bp.params[2], bp.params[3]
    ph = np.exp(1j * k * s)

    def state(z):
        rho, th, Pi, wx, wy = (np.real(zz * ph) for zz in z)
        x1, T = x1H * (1 + rho), 1 + th
        n = (1 + Pi) / T
        n1, n2 = x1 * n, (1 - x1) * n
        r = m1 * n1 + m2 * n2
        return np.array([n1, n2, r * wx, r * wy, T])

    def variables(y):
        n = y[0] + y[1]
        r = m1 * y[0] + m2 * y[1]
        v = np.array([y[0] / n / x1H - 1, y[4] - 1, n * y[4] - 1, y[2] / r, y[3] / r])
        return 2 * (v * np.conj(ph)).mean(axis=1)

    M = np.zeros((5, 5), complex)
    for j in range(5):
        cols = []
        for sign in (1, -1):
            z = np.zeros(5, complex)
            z[j] = sign * eps
            y = state(z)
            r = rhs_numpy(y, bp)
            h = 1e-3
            cols.append((variables(y + h * r) - variables(y - h * r)) / (2 * h))
        M[:, j] = (cols[0] - cols[1]) / (2 * eps)
    return M, k, dx


@pytest.mark.parametrize("mix", MIXTURES)
def test_linearisation_reduces_to_eqs_8_17_to_8_28(mix):
    """Linearised numpy RHS == M_h(k) (M(k) of granhydro.linear at the stencil's modified
    wavenumbers) and s_perp,h; on a fine grid both approach M(k) and s_perp(k) (Eqs. 8.20, 8.28)."""
    tc = transport_coefficients(mix, "free")
    mats = dispersion_matrices(tc)
    for N, n_mode, tol_exact in ((64, 3, None), (1024, 1, 2e-5)):
        L = 40.0
        bp = box_parameters(mix, L / N)
        M, k, dx = _linearised(bp, mix, N, L, n_mode)
        Mh = discrete_matrices(mats, k, dx)
        scale = np.max(np.abs(Mh))
        np.testing.assert_allclose(M[:4, :4], Mh, rtol=0, atol=1e-6 * scale)
        k2 = 2 * math.sin(k * dx / 2) / dx
        assert M[4, 4].real == pytest.approx(0.5 * tc.state.zeta_star - tc.eta_star * k2**2, rel=1e-7, abs=1e-9)
        assert np.max(np.abs(M[4, :4])) < 1e-6 and np.max(np.abs(M[:4, 4])) < 1e-6  # w_perp decouples
        if tol_exact:
            np.testing.assert_allclose(M[:4, :4], mats.at(k), rtol=0, atol=tol_exact * scale)
            assert M[4, 4].real == pytest.approx(float(transverse_mode(tc, k)), rel=tol_exact)


def test_pde_class_numpy_and_numba_backends_agree(rng):
    """HCSBox1D through py-pde: evolution_rate (numpy) vs make_pde_rhs(backend='numba')."""
    from granhydro.hydro import _pde_compat as compat
    from granhydro.hydro.finite_volume.pde_1d import HCSBox1D

    mix = MIXTURES[0]
    N, L = 40, 12.0
    eq = HCSBox1D(box_parameters(mix, L / N), transverse=True)
    y = _hcs(mix, N) + 1e-2 * rng.standard_normal((5, N))
    state = compat.state_collection(compat.periodic_grid_1d(L, N), y, eq.labels)
    a = eq.evolution_rate(state).data
    b = eq.make_pde_rhs(state, backend="numba")(state.data, 0.0)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-14 * np.max(np.abs(a)))
