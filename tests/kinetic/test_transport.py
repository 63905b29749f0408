"""Transport coefficients: limits, reference values, symmetries, closed forms."""

import math
import warnings

import numpy as np
import pytest

from granhydro.kinetic import (Mixture, TransportWarning, homogeneous_state, transport_coefficients)
from granhydro.kinetic import collision

DRIVINGS = ("free", "gaussian", "stochastic")
APPROX = ("maxwellian", "sonine", "modified_sonine")
KEYS = ("D_star", "D_p_star", "D_prime_star", "eta_star", "D_dprime_star", "L_star", "lambda_star")


# --- reference values ---------------------------------------------------------------------
def test_fig7_worked_example():
    """Scheme notes Sec. 10 (independent implementation), d=3, alpha=0.9, x1=0.2, w=1, mu=4."""
    m = Mixture.create(dim=3, mass_ratio=4, size_ratio=1, alpha=0.9, x_1=0.2)
    tc = transport_coefficients(m)
    assert tc.state.temperature_ratio == pytest.approx(1.1593071634, rel=1e-9)
    assert tc.state.zeta_star == pytest.approx(0.2520057321, rel=1e-9)
    assert tc.eta_star == pytest.approx(0.0958452671, rel=1e-8)
    assert tc.D_star == pytest.approx(0.1370961956, rel=1e-8)
    k_perp = math.sqrt(tc.state.zeta_star / (2 * tc.eta_star))  # Eq. (8.21)
    assert k_perp == pytest.approx(1.1465813567, rel=1e-8)


# --- elastic limit --------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("drv", DRIVINGS)
@pytest.mark.parametrize("mu,w,x", [(4.0, 1.0, 0.2), (0.3, 2.5, 0.7), (10.0, 0.5, 0.5)])
def test_elastic_limit(dim, drv, mu, w, x):
    m = Mixture.create(dim=dim, mass_ratio=mu, size_ratio=w, alpha=1.0, x_1=x)
    tc = transport_coefficients(m, drv, "sonine")
    st = tc.state
    assert st.temperature_ratio == pytest.approx(1.0, abs=1e-12)
    assert abs(st.zeta_star) < 1e-13 and abs(st.c_1) < 1e-12 and abs(st.c_2) < 1e-12
    assert abs(tc.D_prime_star) < 1e-13
    # Chapman-Cowling [D_12]_1: D* = d Gamma(d/2)/(8 pi^((d-1)/2)) for all masses, sizes, x1
    assert tc.D_star == pytest.approx(dim * math.gamma(dim / 2) / (8 * math.pi ** ((dim - 1) / 2)), rel=1e-12)
    # D_p* = x1 x2 (m2 - m1)(n/rho) D*  (C_p = 0), reduced units m1 + m2 = 1
    X = m.mass_density
    assert tc.D_p_star == pytest.approx(x * (1 - x) * (m.mu_21 - m.mu_12) / X * tc.D_star, rel=1e-10, abs=1e-14)


def _hcb_viscosity(mu, w, x):
    """Hirschfelder-Curtiss-Bird [eta_mix]_1 for hard spheres (Eqs. 8.2-22..25, Omega* = A* = 1),
    in units n = v0 = sigma_12 = 1, m1 + m2 = 1, kT = m1 m2 / 2."""
    m = np.array([mu / (1 + mu), 1 / (1 + mu)])
    s = np.array([2 * w / (1 + w), 2 / (1 + w)])
    xs = np.array([x, 1 - x])
    kT = m[0] * m[1] / 2

    def eta_pair(i, j):
        red = m[i] * m[j] / (m[i] + m[j])
        sij = 0.5 * (s[i] + s[j])
        return 5 / 16 * math.sqrt(2 * math.pi * red * kT) / (math.pi * sij**2)

    H = np.zeros((2, 2))
    for i in range(2):
        k = 1 - i
        f = m[i] * m[k] / (m[i] + m[k]) ** 2
        H[i, i] = xs[i] ** 2 / eta_pair(i, i) + 2 * xs[i] * xs[k] / eta_pair(i, k) * f * (5 / 3 + m[k] / m[i])
        H[i, k] = -2 * xs[i] * xs[k] / eta_pair(i, k) * f * (5 / 3 - 1)
    return xs @ np.linalg.solve(H, xs)


@pytest.mark.parametrize("mu,w,x", [(4.0, 1.0, 0.2), (0.3, 2.5, 0.7), (10.0, 0.5, 0.5), (1.0, 1.0, 0.4)])
def test_elastic_viscosity_is_chapman_cowling(mu, w, x):
    m = Mixture.create(dim=3, mass_ratio=mu, size_ratio=w, alpha=1.0, x_1=x)
    tc = transport_coefficients(m)
    assert tc.eta_star * m.mass_density == pytest.approx(_hcb_viscosity(mu, w, x), rel=1e-12)


# --- mechanically equivalent species: one-component gas (Brey, Dufty, Kim & Santos 1998) ----
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.95, 0.8, 0.5, 0.2])
@pytest.mark.parametrize("x", [0.0, 0.3, 0.9, 1.0])
def test_mechanically_equivalent_maxwellian(dim, alpha, x):
    m = Mixture.create(dim=dim, alpha=alpha, x_1=x)
    tc = transport_coefficients(m, on_invalid="ignore")
    K = m.K_d
    z = K * (1 - alpha**2)
    nuD, nue = K * (1 + alpha), K * (1 + alpha) * (2 * dim + 3 - 3 * alpha) / (dim + 2)
    nuk = 4 * K * (1 + alpha) / (dim + 2) * ((dim - 1) / 2 + 3 * (dim + 8) * (1 - alpha) / 16)
    kappa = (dim + 2) / (8 * (nuk - 2 * z))
    assert tc.state.temperature_ratio == pytest.approx(1.0, abs=1e-12)
    assert tc.state.zeta_star == pytest.approx(z, rel=1e-12)
    assert tc.D_star == pytest.approx(1 / (4 * (nuD - z / 2)), rel=1e-12)
    assert tc.eta_star == pytest.approx(1 / (4 * (nue - z / 2)), rel=1e-12)
    assert tc.lambda_star + tc.L_star == pytest.approx(kappa, rel=1e-11)
    assert tc.L_star == pytest.approx(z * kappa / (nuk - 1.5 * z), rel=1e-10, abs=1e-14)
    for k in ("D_p_star", "D_prime_star", "D_dprime_star"):
        assert abs(getattr(tc, k)) < 1e-12


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.9, 0.6])
@pytest.mark.parametrize("drv", ["free", "stochastic"])
def test_mechanically_equivalent_sonine(dim, alpha, drv):
    """van Noije-Ernst cumulant; zeta*(1 + 3c/32); free cooling kappa*(1 + c), L* with c."""
    m = Mixture.create(dim=dim, alpha=alpha, x_1=0.35)
    tc = transport_coefficients(m, drv, "sonine")
    a, d = alpha, dim
    if drv == "free":
        c = 32 * (1 - a) * (1 - 2 * a * a) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a * a * (1 - a))
    else:
        c = 32 * (1 - a) * (1 - 2 * a * a) / (73 + 56 * d - 3 * a * (35 + 8 * d) + 30 * a * a * (1 - a))
    assert tc.state.c_1 == pytest.approx(c, rel=1e-10) and tc.state.c_2 == pytest.approx(c, rel=1e-10)
    z = m.K_d * (1 - a * a) * (1 + 3 * c / 32)
    assert tc.state.zeta_star == pytest.approx(z, rel=1e-12)
    if drv == "free":
        K = m.K_d
        nuk = 4 * K * (1 + a) / (d + 2) * ((d - 1) / 2 + 3 * (d + 8) * (1 - a) / 16)
        kappa = (d + 2) * (1 + c) / (8 * (nuk - 2 * z))
        assert tc.lambda_star + tc.L_star == pytest.approx(kappa, rel=1e-10)
        assert tc.L_star == pytest.approx((z * kappa + (d + 2) * c / 16) / (nuk - 1.5 * z), rel=1e-10)
    assert abs(tc.D_dprime_star) < 1e-12 and abs(tc.D_p_star) < 1e-12


# --- relabelling 1 <-> 2 ------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("drv", DRIVINGS)
@pytest.mark.parametrize("approx", APPROX)
def test_relabelling(dim, drv, approx):
    m = Mixture(dim, 3.0, 1.7, 0.8, 0.65, 0.9, 0.3)
    a, b = transport_coefficients(m, drv, approx), transport_coefficients(m.swapped(), drv, approx)
    assert b.state.temperature_ratio == pytest.approx(1 / a.state.temperature_ratio, rel=1e-11)
    assert b.state.zeta_star == pytest.approx(a.state.zeta_star, rel=1e-11)
    assert b.state.dzeta_star_dx1 == pytest.approx(-a.state.dzeta_star_dx1, rel=1e-8)
    for k in ("D_star", "eta_star", "L_star", "lambda_star"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-9), k
    for k in ("D_p_star", "D_prime_star", "D_dprime_star"):
        assert getattr(b, k) == pytest.approx(-getattr(a, k), rel=1e-9), k


# --- tracer limit and pure species ----------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("drv", DRIVINGS)
@pytest.mark.parametrize("edge", [0.0, 1.0])
def test_tracer_limit_is_continuous(dim, drv, edge):
    base = dict(dim=dim, mass_ratio=5.0, size_ratio=2.0, alpha_11=0.8, alpha_22=0.9, alpha_12=0.85)
    exact = transport_coefficients(Mixture.create(x_1=edge, **base), drv, "sonine")
    near = transport_coefficients(Mixture.create(x_1=abs(edge - 1e-8), **base), drv, "sonine")
    for k in KEYS:
        assert np.isfinite(getattr(exact, k))
        assert getattr(exact, k) == pytest.approx(getattr(near, k), rel=1e-5, abs=1e-7), k


# --- closed forms of the collision frequencies ----------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
def test_cooling_rates_and_nu_D_closed_forms(dim):
    m = Mixture(dim, 2.5, 0.6, 0.7, 0.8, 0.75, 0.4)
    st = homogeneous_state(m, "stochastic")
    P = st.pairs
    K = m.K_d
    th = (P.th1, P.th2)
    mu = ((0.5, m.mu_21), (m.mu_12, 0.5))  # mu_ji indexed [i][j]
    sig = ((m.sigma_1, 1.0), (1.0, m.sigma_2))
    alpha = ((m.alpha_11, m.alpha_12), (m.alpha_12, m.alpha_22))
    x = (m.x_1, m.x_2)
    for i in (0, 1):  # Eq. (3.7.1)
        z = 0.0
        for j in (0, 1):
            s = th[i] + th[j]
            z += 4 * K * x[j] * mu[i][j] * sig[i][j] ** (dim - 1) * math.sqrt(s / (th[i] * th[j])) * (
                1 + alpha[i][j]) * (1 - 0.5 * mu[i][j] * (1 + alpha[i][j]) * s / th[j])
        assert (st.zeta_1_star, st.zeta_2_star)[i] == pytest.approx(z, rel=1e-12)
    nu = 2 * K * (1 + m.alpha_12) * math.sqrt((th[0] + th[1]) / (th[0] * th[1])) * (
        m.x_2 * m.mu_21 + m.x_1 * m.mu_12)  # Eq. (9.8)
    assert collision.nu_D(P) == pytest.approx(nu, rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_tau_closed_forms(dim):
    """Viscosity frequencies against the d-dimensional closed forms (scheme notes Sec. 3)."""
    m = Mixture(dim, 0.4, 1.8, 0.6, 0.9, 0.7, 0.55)
    P = homogeneous_state(m).pairs
    th, x = (P.th1, P.th2), (P.x1, P.x2)
    Pd = 2 * math.pi ** ((dim - 1) / 2) / (dim * (dim + 2) * math.gamma(dim / 2))
    mu = ((0.5, m.mu_21), (m.mu_12, 0.5))
    muij = ((0.5, m.mu_12), (m.mu_21, 0.5))
    sig = ((m.sigma_1, 1.0), (1.0, m.sigma_2))
    al = ((m.alpha_11, m.alpha_12), (m.alpha_12, m.alpha_22))
    t11, t12, t21, t22 = collision.tau_matrix(P)
    tau = ((t11, t12), (t21, t22))
    for i in (0, 1):
        j = 1 - i
        s = th[i] + th[j]
        beta = muij[i][j] * th[j] - mu[i][j] * th[i]
        aii, aij = al[i][i], al[i][j]
        tii = Pd * (x[i] * sig[i][i] ** (dim - 1) * (1 + aii) * (2 * dim + 3 - 3 * aii) * (2 * th[i]) ** -0.5
                    + x[j] * sig[i][j] ** (dim - 1) * mu[i][j] * (1 + aij) * th[i] ** 1.5 * th[j] ** -0.5
                    * (2 * (dim + 3) * beta / (th[i] ** 2 * s**0.5) + mu[i][j] * (2 * dim + 3 - 3 * aij) * s**0.5
                       / th[i] ** 2 + 2 * (dim + 2) / (th[i] * s**0.5)))
        tij = Pd * x[i] * sig[i][j] ** (dim - 1) * muij[i][j] * (1 + aij) * (th[j] / th[i]) ** 0.5 * s**-0.5 * (
            2 - 3 * mu[i][j] * (1 + aij) * s / th[j])
        assert tau[i][i] == pytest.approx(tii, rel=1e-12)
        assert tau[i][j] == pytest.approx(tij, rel=1e-12)


def test_heat_frequency_identity():
    """Exact identity Gamma_ij = T_j d Omega_ij/d T_j - Omega_ij (i != j; T_i, n fixed)."""
    for dim in (2, 3):
        m = Mixture(dim, 2.0, 1.5, 0.7, 0.8, 0.75, 0.4)
        base = homogeneous_state(m).pairs

        def mats(theta_2):
            return collision.heat_matrices(base._replace(th2=theta_2))

        th2 = base.th2
        h = 1e-30
        G = mats(th2)
        Wc = mats(th2 + 1j * h)
        # T_2 d/dT_2 = -theta_2 d/dtheta_2 ; entries 1 and 5 are x_1 Gamma_12/x_2 and x_1 Omega_12/x_2
        dW = -th2 * np.imag(Wc[5]) / h
        assert G[1] == pytest.approx(dW - G[5], rel=1e-11)


# --- driven closed forms -----------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
def test_stochastic_pressure_diffusion_eq_9_7(dim):
    m = Mixture(dim, 3.0, 2.0, 0.7, 0.7, 0.7, np.array([0.1, 0.5, 0.8]))
    tc = transport_coefficients(m, "stochastic")
    g = tc.state.temperature_ratio
    x1, x2 = m.x_1, m.x_2
    Dp = x1 * x2 * m.mu_12 * (g / m.mass_ratio - 1) / (2 * (x2 + x1 * g) * tc.nu_D_star)
    np.testing.assert_allclose(tc.D_p_star, Dp, rtol=1e-12)
    np.testing.assert_allclose(tc.D_prime_star, 0.0, atol=1e-15)


def test_gaussian_shares_the_hcs_temperature_ratio():
    m = Mixture(3, 5.0, 0.7, 0.6, 0.85, 0.7, 0.3)
    for approx in APPROX:
        a, b = homogeneous_state(m, "free", approx), homogeneous_state(m, "gaussian", approx)
        assert a.temperature_ratio == pytest.approx(b.temperature_ratio, rel=1e-13)
        assert a.c_1 == pytest.approx(b.c_1, rel=1e-12)


# --- derivative along the branch --------------------------------------------------------------
@pytest.mark.parametrize("approx", APPROX)
@pytest.mark.parametrize("drv", DRIVINGS)
def test_dzeta_dx1_matches_finite_differences_of_the_solution(approx, drv):
    m = Mixture(3, 4.0, 1.3, 0.75, 0.9, 0.8, 0.3)
    st = homogeneous_state(m, drv, approx)
    h = 1e-5
    zp = homogeneous_state(m.with_x_1(0.3 + h), drv, approx)
    zm = homogeneous_state(m.with_x_1(0.3 - h), drv, approx)
    assert st.dzeta_star_dx1 == pytest.approx((zp.zeta_star - zm.zeta_star) / (2 * h), rel=1e-6)
    assert st.dgamma_dx1 == pytest.approx((zp.temperature_ratio - zm.temperature_ratio) / (2 * h), rel=1e-6)
    if approx == "sonine":
        assert st.dc_1_dx1 == pytest.approx((zp.c_1 - zm.c_1) / (2 * h), rel=1e-5)


def test_k0_spectrum_eq_8_29():
    """M^(0) of Eq. (8.23), built from zeta* and x1 dzeta*/dx1, has eigenvalues (0, 0, -zeta*/2, zeta*/2)."""
    for dim in (2, 3):
        m = Mixture(dim, 4.0, 1.0, 0.9, 0.9, 0.9, 0.2)
        st = homogeneous_state(m)
        z, dz = float(st.zeta_star), float(st.dzeta_star_dx1)
        M0 = np.array([[0, 0, 0, 0], [-0.2 * dz, z / 2, -z, 0], [-0.2 * dz, z / 2, -z, 0], [0, 0, 0, z / 2]])
        ev = np.sort(np.linalg.eigvals(M0).real)
        np.testing.assert_allclose(ev, np.sort([0, 0, -z / 2, z / 2]), atol=1e-14)


# --- vectorisation ------------------------------------------------------------------------
def test_broadcast_equals_pointwise(rng):
    mu = rng.uniform(0.2, 8, 7)
    w = rng.uniform(0.5, 3, 7)
    a = rng.uniform(0.6, 1.0, 7)
    x = rng.uniform(0.0, 1.0, 7)
    for drv in DRIVINGS:
        vec = transport_coefficients(Mixture(2, mu, w, a, a, a, x), drv, "sonine", on_invalid="ignore")
        for i in range(7):
            one = transport_coefficients(Mixture(2, mu[i], w[i], a[i], a[i], a[i], x[i]), drv, "sonine",
                                         on_invalid="ignore")
            for k in KEYS:
                assert getattr(vec, k)[i] == pytest.approx(float(getattr(one, k)), rel=1e-10, abs=1e-14)


# --- breakdown of the first Sonine approximation ----------------------------------------------
def test_heat_flux_breakdown_is_reported():
    m = Mixture.create(dim=3, mass_ratio=27, size_ratio=3, alpha=0.6, x_1=0.05)
    with pytest.warns(TransportWarning, match="mass_ratio=27"):
        tc = transport_coefficients(m)
    assert not tc.valid and tc.lambda_star < 0
    with pytest.raises(ArithmeticError, match="size_ratio=3"):
        transport_coefficients(m, on_invalid="raise")


def test_ordinary_mixture_is_valid_and_silent():
    m = Mixture.create(dim=3, mass_ratio=2, size_ratio=1.2, alpha=0.9, x_1=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tc = transport_coefficients(m)
    assert tc.valid and tc.heat_flux_margin > 0.2


def test_dimensional_coefficients_scale_with_temperature():
    from granhydro.kinetic import dimensional_coefficients

    args = (3, 2.0, 1.0, 1.5, 1.0, 0.8, 0.8, 0.8)
    a = dimensional_coefficients(*args, n_1=0.3, n_2=0.7, T=1.0)
    b = dimensional_coefficients(*args, n_1=0.6, n_2=1.4, T=4.0)
    # D, eta, lambda ~ T^(1/2) (independent of n), zeta ~ n T^(1/2), D'' ~ T^(-1/2)
    assert b.D == pytest.approx(a.D * 2) and b.eta == pytest.approx(a.eta * 2)
    assert b.lambda_ == pytest.approx(a.lambda_ * 2) and b.zeta == pytest.approx(a.zeta * 4)
    assert b.D_dprime == pytest.approx(a.D_dprime * 0.5)
    tc = transport_coefficients(Mixture(3, 2.0, 1.5, 0.8, 0.8, 0.8, 0.3))
    rho, n, T, s12 = 2.0 * 0.3 + 0.7, 1.0, 1.0, 1.25
    v0 = math.sqrt(2 * T * 3.0 / 2.0)
    nu0 = n * s12**2 * v0
    assert a.eta == pytest.approx(tc.eta_star * rho * v0**2 / nu0, rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("drv", ["free", "gaussian"])
def test_mass_flux_closed_forms(dim, drv):
    """Scheme notes, mass-flux table: D_p*, D'*, D* for free cooling and the Gaussian thermostat."""
    m = Mixture(dim, 2.5, 1.4, 0.7, 0.8, 0.75, np.array([0.15, 0.5, 0.85]))
    tc = transport_coefficients(m, drv, "sonine")
    st = tc.state
    nu, z, X, x1, x2 = tc.nu_D_star, st.zeta_star, m.mass_density, m.x_1, m.x_2
    g, gp = st.temperature_ratio, st.dgamma_dx1
    dx1g1 = (g + x1 * x2 * gp) / (x1 * g + x2) ** 2
    if drv == "free":
        Delta = (nu - z) * (2 * nu - z) / (2 * nu)
        Dp = 0.5 * x1 * (X * st.gamma_1 - m.mu_12) / Delta
        Dq = -z * Dp / (2 * nu)
        D = (0.5 * X * dx1g1 + st.dzeta_star_dx1 * (Dp + Dq)) / (nu - z / 2)
    else:
        Dp = 0.5 * x1 * (X * st.gamma_1 - m.mu_12) / (nu - z / 2)
        Dq = 0.0 * Dp
        D = 0.5 * X * dx1g1 / (nu - z / 2)
    np.testing.assert_allclose(tc.D_p_star, Dp, rtol=1e-12)
    np.testing.assert_allclose(tc.D_prime_star, Dq, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(tc.D_star, D, rtol=1e-12)
