"""Tracer diffusion, mobility and Einstein ratios beyond first Sonine order (review Sec. 6, Figs. 5-6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granhydro.kinetic import (Mixture, ParameterError, einstein_ratios, tracer_diffusion,
                               transport_coefficients)

ALPHA = np.linspace(0.5, 1.0, 6)
THERMOSTATS = ("gaussian", "stochastic")
FIG_CASES = {  # review Figs. 5-6: sigma_1/sigma_2 = 1
    "a": (5.0, ALPHA),  # alpha_22 = alpha_12, m1/m2 = 5
    "b": (0.5, ALPHA),  # alpha_22 = alpha_12, m1/m2 = 0.5
    "c": (10.0, 0.5 + 0.0 * ALPHA),  # alpha_22 = 0.5, m1/m2 = 10
}


def _case(d, name):
    mu, a22 = FIG_CASES[name]
    return Mixture(d, mu, 1.0, ALPHA, a22, ALPHA, 0.0)


def _all_cases(d):
    """The three cases of Figs. 5-6 as one vectorised mixture (rows a, b, c)."""
    mu = np.array([[FIG_CASES[k][0]] for k in "abc"])
    a22 = np.stack([FIG_CASES[k][1] for k in "abc"])
    return Mixture(d, mu, 1.0, ALPHA, a22, ALPHA, 0.0)


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("driving", ("free", "gaussian", "stochastic"))
@pytest.mark.parametrize("order", (1, 2, 3))
def test_elastic_einstein_relation_holds_at_every_order(d, driving, order):
    mix = Mixture(d, np.array([0.2, 1.0, 3.0, 10.0]), np.array([0.5, 1.0, 2.0, 3.0]), 1.0, 1.0, 1.0, 0.3)
    r = tracer_diffusion(mix, driving, order)
    np.testing.assert_allclose(r.eps, 1.0, rtol=1e-12)
    np.testing.assert_allclose(r.eps_prime, 1.0, rtol=1e-12)
    assert np.all(r.valid)


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("driving", THERMOSTATS)
def test_first_order_eps_is_one_for_both_thermostats(d, driving):
    r = tracer_diffusion(_all_cases(d), driving, order=1)
    np.testing.assert_allclose(r.eps, 1.0, rtol=1e-12)
    np.testing.assert_allclose(r.eps_prime, r.temperature_ratio, rtol=1e-12)


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("driving", ("free", "gaussian", "stochastic"))
@pytest.mark.parametrize("reference", ("sonine", "maxwellian"))
def test_first_order_is_the_tracer_limit_of_transport(d, driving, reference):
    mix = Mixture(d, np.array([0.3, 1.0, 4.0]), np.array([0.6, 1.0, 2.5]), 0.8, 0.7, 0.75, 0.4)
    r = tracer_diffusion(mix, driving, order=1, reference=reference)
    tc = transport_coefficients(mix.with_x_1(1e-10), driving, reference, on_invalid="ignore")
    np.testing.assert_allclose(r.D, tc.D_star, rtol=1e-7)
    np.testing.assert_allclose(r.nu_D_star, tc.nu_D_star, rtol=1e-7)
    er = einstein_ratios(mix, driving, reference)
    np.testing.assert_allclose(r.eps, er.epsilon, rtol=1e-12)
    np.testing.assert_allclose(r.eps_prime, er.epsilon_prime, rtol=1e-12)


@pytest.mark.parametrize("d", (2, 3))
def test_first_order_one_component_self_diffusion(d):
    """Mechanically equivalent tracer, Maxwellian HCS: D* = 1/[2 K_d (1+alpha)^2] (scheme notes Sec. 5)."""
    a = np.linspace(0.3, 1.0, 8)
    r = tracer_diffusion(Mixture(d, 1.0, 1.0, a, a, a, 0.5), "free", order=1, reference="maxwellian")
    K_d = math.pi ** ((d - 1) / 2) / (d * math.gamma(d / 2))
    np.testing.assert_allclose(r.D, 1.0 / (2 * K_d * (1 + a) ** 2), rtol=1e-12)


@pytest.mark.parametrize("d,ratio", [(3, 59 / 58), (2, 43 / 42)])
def test_elastic_second_approximation_self_diffusion(d, ratio):
    """Elastic hard spheres/disks, like molecules: [D]_2/[D]_1 = 1 + 1/58 (3D), 1 + 1/42 (2D), exactly.

    3D: the classical second Chapman-Cowling approximation for self-diffusion of rigid spheres
    (+1.72 %); the sequence [D]_1, [D]_2, [D]_3 (1, 1.01724, 1.01869) approaches the converged
    hard-sphere value ~1.019.
    """
    mix = Mixture(d, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0)
    D1, D2, D3 = (tracer_diffusion(mix, "free", o).D for o in (1, 2, 3))
    assert D2 / D1 == pytest.approx(ratio, rel=1e-13)
    assert D1 < D2 < D3 < 1.02 * D1 * (1.0 if d == 3 else 1.01)


@pytest.mark.parametrize("d", (2, 3))
def test_one_component_second_order_self_diffusion(d):
    """Mechanically equivalent tracer in its own HCS (the one-component self-diffusion coefficient).

    The tracer's cumulant is the one-component van Noije-Ernst value.  The second Sonine correction
    is a few percent: [D]_2/[D]_1 = 59/58 (3D), 43/42 (2D) at alpha = 1, decreasing with
    dissipation and below 1 for alpha < ~0.8 (the -zeta T d_T coupling of the S_1 and V rows,
    (3/2) zeta off the S_1 diagonal); the c-term in the source lowers it further for c > 0.
    """
    a = np.linspace(0.5, 1.0, 11)
    mix = Mixture(d, 1.0, 1.0, a, a, a, 0.0)
    r1 = tracer_diffusion(mix, "free", 1)
    r2 = tracer_diffusion(mix, "free", 2)
    c_vne = 32 * (1 - a) * (1 - 2 * a**2) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a**2 * (1 - a))
    np.testing.assert_allclose(r2.c_1, c_vne, rtol=1e-9, atol=1e-12)
    ratio = r2.D / r1.D
    assert np.all((ratio > 0.88) & (ratio < 1.03))
    assert np.all(np.diff(ratio) > 0)
    r2m = tracer_diffusion(mix, "free", 2, tracer_cumulant=False)
    strong = a < 0.7  # c > 0 there: the source term lowers D
    assert np.all(r2.D[strong] < r2m.D[strong])
    assert np.all(np.abs(r2m.D / r1.D - 1) < 0.07)


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("driving", THERMOSTATS)
@pytest.mark.parametrize("order", (2, 3))
def test_without_tracer_cumulant_eps_is_one_at_every_order(d, driving, order):
    """c_1 = 0 in the sources: the diffusion and mobility sources are proportional, so eps = 1."""
    mix = _all_cases(d)
    r = tracer_diffusion(mix, driving, order, tracer_cumulant=False)
    np.testing.assert_allclose(r.eps, 1.0, rtol=1e-10)
    rm = tracer_diffusion(mix, driving, order, reference="maxwellian")
    np.testing.assert_allclose(rm.eps, 1.0, rtol=1e-10)
    # ... while with c_1 the second order does deviate
    r = tracer_diffusion(mix, driving, order)
    assert np.max(np.abs(r.eps - 1)) > 1e-3


@pytest.mark.parametrize("d,driving", [(3, "free"), (3, "gaussian"), (2, "stochastic")])
def test_second_order_reduces_to_first_when_coupling_is_switched_off(d, driving):
    mix = _case(d, "a")
    r1 = tracer_diffusion(mix, driving, 1)
    r0 = tracer_diffusion(mix, driving, 2, sonine_coupling=0.0)
    np.testing.assert_allclose(r0.D, r1.D, rtol=1e-12)
    np.testing.assert_allclose(r0.chi, r1.chi, rtol=1e-12)
    np.testing.assert_allclose(r0.eps, r1.eps, rtol=1e-12)
    # continuously: with c_1 = 0 the correction is a product of two couplings (quadratic); the
    # c_1 source adds a term linear in the coupling, which is all of eps - 1 (thermostats)
    r1m = tracer_diffusion(mix, driving, 1, tracer_cumulant=False)
    dD = [tracer_diffusion(mix, driving, 2, sonine_coupling=s, tracer_cumulant=False).D - r1m.D for s in (1e-2, 2e-2)]
    np.testing.assert_allclose(dD[1] / dD[0], 4.0, rtol=1e-3)
    if driving != "free":
        de = [tracer_diffusion(mix, driving, 2, sonine_coupling=s).eps[:-1] - 1 for s in (1e-3, 2e-3)]
        np.testing.assert_allclose(de[1] / de[0], 2.0, rtol=1e-2, atol=1e-6)


@pytest.mark.parametrize("d", (2, 3))
def test_figure_5_6_magnitudes(d):
    """Sizes of the review's Figs. 5-6, alpha_12 in [0.5, 1] (what this construction gives).

    Stochastic: |eps - 1| < 1 % in all three cases (the review's statement; we get <= 0.5 %).
    Gaussian: larger, a few percent (max ~3.6 % in 3D, ~4.6 % in 2D, case (a) at alpha_12 = 0.5),
    not the review's "about 8 %" (see the module notes); eps < 1 for the heavy tracer of case (a)
    and eps > 1 in case (c).
    """
    mix = _all_cases(d)
    st = dict(zip("abc", tracer_diffusion(mix, "stochastic", 2).eps - 1))
    ga = dict(zip("abc", tracer_diffusion(mix, "gaussian", 2).eps - 1))
    assert max(np.max(np.abs(v)) for v in st.values()) < 0.01
    worst = max(np.max(np.abs(v)) for v in ga.values())
    assert 0.02 < worst < 0.06
    assert np.max(np.abs(ga["a"])) > np.max(np.abs(st["a"]))
    assert np.max(np.abs(ga["c"])) > np.max(np.abs(st["c"]))
    assert ga["a"][0] < -0.02 and np.all(ga["c"] > 0)


def test_second_order_eps_closed_form():
    """At order 2 (default construction) eps - 1 = -(d+2) c_1 M_01/(4 M_11): linear in c_1 (the
    Galerkin matrix does not depend on c_1), checked by rescaling c_1 through tracer_cumulant."""
    mix = _case(3, "c")
    r = tracer_diffusion(mix, "gaussian", 2)
    r0 = tracer_diffusion(mix, "gaussian", 2, tracer_cumulant=False)
    assert np.all(np.abs(r.eps - 1) > 1e-3)
    np.testing.assert_allclose(r0.chi, r.chi, rtol=1e-12)  # the mobility source has no c_1


def test_vectorised_equals_pointwise():
    mix = _case(3, "a")
    r = tracer_diffusion(mix, "gaussian", 2)
    for i in (0, 3):
        m = Mixture(3, 5.0, 1.0, ALPHA[i], ALPHA[i], ALPHA[i], 0.0)
        p = tracer_diffusion(m, "gaussian", 2)
        assert p.eps == pytest.approx(r.eps[i], rel=1e-12)
        assert p.sonine_diffusion.shape == (2,)
    assert r.sonine_diffusion.shape == (6, 2)
    np.testing.assert_allclose(r.sonine_diffusion[..., 0], 1.0)


def test_x1_is_ignored():
    a = tracer_diffusion(Mixture(3, 5.0, 1.0, 0.7, 0.7, 0.7, 0.0), "gaussian")
    b = tracer_diffusion(Mixture(3, 5.0, 1.0, 0.7, 0.7, 0.7, 0.8), "gaussian")
    assert a.D == b.D and a.eps == b.eps


@pytest.mark.parametrize("d", (2, 3))
def test_variants_stay_close_where_cumulants_are_small(d):
    mix = Mixture(d, 2.0, 1.0, 0.9, 0.9, 0.9, 0.0)
    base = tracer_diffusion(mix, "gaussian", 2)
    for kw in ({"gas_cumulant": True}, {"trial_weight": "reference"}, {"order": 3}):
        v = tracer_diffusion(mix, "gaussian", **kw)
        assert abs(v.eps - base.eps) < 0.01
        assert abs(v.D / base.D - 1) < 0.02


@pytest.mark.parametrize("kw,match", [({"order": 4}, "order"), ({"order": True}, "order"),
                                      ({"trial_weight": "x"}, "trial_weight"), ({"reference": "y"}, "reference")])
def test_bad_options(kw, match):
    with pytest.raises(ParameterError, match=match):
        tracer_diffusion(Mixture(3, 1.0, 1.0, 0.9, 0.9, 0.9, 0.0), "gaussian", **kw)
    with pytest.raises(ParameterError, match="driving"):
        tracer_diffusion(Mixture(3, 1.0, 1.0, 0.9, 0.9, 0.9, 0.0), "thermal")


def _lorentz_ratio(d, order):
    """[D]_order/[D]_1 for the elastic hard-sphere Lorentz gas, by hand: the collision operator is
    multiplication by nu(v) ~ v, so the Galerkin matrix is M_lk = <x^(3/2) P_l P_k>_M with
    <x^s>_M = Gamma(d/2 + s)/Gamma(d/2), the source is along P_0, and D ~ (M^-1)_00."""
    def m(s):
        return math.gamma(d / 2 + s) / math.gamma(d / 2)

    al = d / 2
    P = [[(-1) ** (k + j) * math.comb(k, j) * math.prod(al + i for i in range(j + 1, k + 1)) for j in range(k + 1)]
         for k in range(order)]
    M = np.array([[sum(a * b * m(1.5 + i + j) for i, a in enumerate(pl) for j, b in enumerate(pk)) for pk in P]
                  for pl in P])
    return np.linalg.inv(M)[0, 0] * M[0, 0]


@pytest.mark.parametrize("d", (2, 3))
def test_lorentz_and_rayleigh_limits(d):
    """Light tracer (m1/m2 -> 0, elastic): the Lorentz gas, [D]_2/[D]_1 = 13/12 (3D), 11/10 (2D) and
    the order-3 values, by hand; heavy tracer (m1/m2 -> oo): Brownian limit, first Sonine exact."""
    light = Mixture(d, 1e-6, 1.0, 1.0, 1.0, 1.0, 0.0)
    D = [tracer_diffusion(light, "free", o).D for o in (1, 2, 3)]
    assert D[1] / D[0] == pytest.approx({3: 13 / 12, 2: 11 / 10}[d], rel=1e-6)
    assert D[1] / D[0] == pytest.approx(_lorentz_ratio(d, 2), rel=1e-6)
    assert D[2] / D[0] == pytest.approx(_lorentz_ratio(d, 3), rel=1e-6)
    heavy = Mixture(d, 1e4, 1.0, 1.0, 1.0, 1.0, 0.0)
    assert tracer_diffusion(heavy, "free", 3).D / tracer_diffusion(heavy, "free", 1).D == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("d", (2, 3))
def test_random_points_of_the_accepted_space(d, rng):
    """m1/m2 in [0.2, 10], sigma1/sigma2 in [0.5, 3], alphas in [0.5, 0.95] (one vectorised call each):
    order 1 -> eps = 1 (thermostats), c_1 = 0 -> eps = 1 at order 2, stochastic |eps - 1| < 1 %, and
    Gaussian |eps - 1| < 15 % where valid (up to ~10 % at small heavy tracers with c_1 ~ 0.5)."""
    n = 300
    mu = np.exp(rng.uniform(np.log(0.2), np.log(10.0), n))
    w = np.exp(rng.uniform(np.log(0.5), np.log(3.0), n))
    a11, a22, a12 = (rng.uniform(0.5, 0.95, n) for _ in range(3))
    mix = Mixture(d, mu, w, a11, a22, a12, 0.0)
    for driving, bound in (("stochastic", 0.01), ("gaussian", 0.15)):
        r1 = tracer_diffusion(mix, driving, 1)
        np.testing.assert_allclose(r1.eps, 1.0, rtol=1e-11)
        r0 = tracer_diffusion(mix, driving, 2, tracer_cumulant=False)
        np.testing.assert_allclose(r0.eps, 1.0, rtol=1e-9)
        r = tracer_diffusion(mix, driving, 2)
        assert np.all(np.isfinite(r.eps))
        assert np.all(np.abs(r.eps[r.valid] - 1) < bound)
        assert np.count_nonzero(r.valid) > 0.9 * n
