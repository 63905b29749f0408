"""Einstein ratios, Onsager coefficients, thermal diffusion factor (Secs. 6, 7, 9)."""

import numpy as np
import pytest

from granhydro.kinetic import (Mixture, bne_control_parameter, einstein_ratios, homogeneous_state,
                               onsager_coefficients, segregation_effect, thermal_diffusion_factor,
                               transport_coefficients)
from granhydro.kinetic import collision


@pytest.mark.parametrize("approx", ["maxwellian", "sonine"])
@pytest.mark.parametrize("drv", ["gaussian", "stochastic"])
def test_modified_einstein_ratio_is_one_for_thermostats(drv, approx):
    m = Mixture(3, np.array([5.0, 0.5, 10.0]), 1.0, np.array([0.7, 0.7, 0.5]), np.array([0.7, 0.7, 0.5]),
                np.array([0.7, 0.7, 0.6]), 0.3)
    er = einstein_ratios(m, drv, approx)
    np.testing.assert_allclose(er.epsilon, 1.0, rtol=1e-14)
    np.testing.assert_allclose(er.epsilon_prime, er.temperature_ratio, rtol=1e-12)


def test_einstein_ratio_free_cooling():
    m = Mixture(2, 5.0, 1.0, 0.8, 0.8, 0.8, 0.4)
    er = einstein_ratios(m, "free")
    st = homogeneous_state(m.with_x_1(0.0), "free")
    nu, z = collision.nu_D(st.pairs), st.zeta_star
    assert er.epsilon == pytest.approx((nu + z / 2) / (nu - z / 2), rel=1e-13)
    assert er.epsilon > 1
    el = einstein_ratios(Mixture(2, 5.0, 1.0, 1.0, 1.0, 1.0, 0.4), "free")
    assert el.epsilon == pytest.approx(1.0) and el.epsilon_prime == pytest.approx(1.0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.9, 0.6])
def test_onsager_mechanically_equivalent(dim, alpha):
    tc = transport_coefficients(Mixture.create(dim=dim, alpha=alpha, x_1=0.4))
    o = onsager_coefficients(tc)
    assert abs(o.L_1q) < 1e-14 and abs(o.L_q1) < 1e-14 and abs(o.C_p) < 1e-14
    # C_p' = L (= mu/T of the one-component gas), nonzero for alpha < 1 (review Sec. 7, remark (ii), is wrong)
    assert o.C_p_prime == pytest.approx(float(tc.L_star), rel=1e-12)
    assert o.C_p_prime > 0


@pytest.mark.parametrize("dim", [2, 3])
def test_onsager_elastic_what_the_scheme_makes_exact(dim):
    """At alpha = 1: L_12 = L_21 (exact), C_p = 0 and L_1q = 0 (D' = 0) exactly; L_q1 is *not* zero
    in the first Sonine truncation (the Dufour coefficient keeps the diffusion coupling)."""
    tc = transport_coefficients(Mixture(dim, 4.0, 1.5, 1.0, 1.0, 1.0, 0.3))
    o = onsager_coefficients(tc)
    assert abs(o.C_p) < 1e-13 and abs(o.L_1q) < 1e-14 and abs(o.C_p_prime) < 1e-13
    m = tc.mixture
    T, rho = m.mu_12 * m.mu_21 / 2, m.mass_density
    r1, r2 = m.mu_12 * m.x_1, m.mu_21 * m.x_2
    t1 = T**2 * r1 * r2 * (tc.D_dprime_star / T) / rho  # the two terms of Eq. (7.7)
    t2 = 0.5 * (dim + 2) * T * r1 * r2 * (m.mu_21 - m.mu_12) * tc.D_star / rho**2
    rest = float(abs(o.L_q1) / (abs(t1) + abs(t2)))
    # measured: 0.128 (d=2), 0.083 (d=3) for this mixture -- the size of the truncation's asymmetry
    assert 0.02 < rest < 0.3


def test_stochastic_sign_of_thermal_diffusion_is_sign_of_theta_minus_one():
    mu = np.geomspace(0.05, 20, 40)
    m = Mixture(3, mu, 2.0, 0.7, 0.7, 0.7, 0.3)
    theta = bne_control_parameter(m, "stochastic")
    lam = thermal_diffusion_factor(m, -2.0, "stochastic")
    assert np.all(np.sign(lam) == np.sign(theta - 1))
    assert set(segregation_effect(m, -2.0)) == {"BNE", "RBNE"}


def test_thermal_diffusion_tracer_limit_is_finite():
    m = Mixture(3, 2.0, 1.5, 0.8, 0.8, 0.8, np.array([0.0, 1e-6, 1.0]))
    lam = thermal_diffusion_factor(m, -1.0, "free")
    assert np.all(np.isfinite(lam))
    assert lam[0] == pytest.approx(lam[1], rel=1e-4)


def test_relabelling_flips_thermal_diffusion_factor():
    m = Mixture(3, 3.0, 2.0, 0.7, 0.8, 0.75, 0.3)
    for drv in ("free", "stochastic"):
        a = thermal_diffusion_factor(m, -1.5, drv)
        b = thermal_diffusion_factor(m.swapped(), -1.5, drv)
        assert b == pytest.approx(-a, rel=1e-9)
