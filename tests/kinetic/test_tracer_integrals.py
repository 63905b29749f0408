"""Checks of the generated tracer monomial integrals (``kinetic/_tracer_integrals.py``).

I[a, b, q](ta, tb, c) = int phi_a phi_b int dsigma Theta (sigma.g) [psi_a(v1'') - psi_a(v1)] . v1
                        (ta v1^2)^b (tb v2^2)^q,   psi_a(v) = v (ta v^2)^a.

Three independent checks:
  * the lowest ones are combinations of the first Sonine integrals of ``_collision_integrals``
    (themselves checked by Monte Carlo in test_collision_monte_carlo.py), to round-off;
  * exact ladder identities from ta d/dta phi_ta = (d/2 - ta v^2) phi_ta (same for tb), evaluated
    by complex-step differentiation of the generated code:
        I[a, b+1, q] = (d/2 + a + b) I[a, b, q] - ta dI[a, b, q]/dta,
        I[a, b, q+1] = (d/2 + q) I[a, b, q] - tb dI[a, b, q]/dtb;
  * Monte Carlo of every monomial with the independent sampler of ``mc_collision`` (v1 ~ phi_a,
    v2 ~ phi_b, sigma cosine-weighted about g_hat): |I - I_mc| < 5 SE + 2e-3 |I|.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:
    sys.path.insert(0, str(_HERE))

import mc_collision as mc  # noqa: E402
from granhydro.kinetic import _collision_integrals as ci  # noqa: E402
from granhydro.kinetic._tracer_integrals import KEYS, monomials  # noqa: E402

POINTS = ((1.3, 0.6, 0.9), (0.45, 2.2, 1.4), (11.0, 1.1, 0.17))  # (ta, tb, c); the last ~ m1/m2 = 10


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("point", POINTS)
def test_lowest_monomials_match_first_sonine_integrals(d, point):
    ta, tb, c = point
    m = monomials(d, ta, tb, c)
    h = (d + 2) / 2
    V_V0, _ = ci.momentum(d, ta, tb, c)
    S_S0, _, S_V0, _ = ci.heat(d, ta, tb, c)
    np.testing.assert_allclose(m[(0, 0, 0)], V_V0, rtol=1e-12)
    np.testing.assert_allclose(m[(1, 0, 0)] - h * m[(0, 0, 0)], S_V0, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(m[(1, 1, 0)] - h * (m[(1, 0, 0)] + m[(0, 1, 0)]) + h * h * m[(0, 0, 0)], S_S0,
                               rtol=1e-11)


def _complex_step(d, ta, tb, c, which, h=1e-30):
    if which == "ta":
        return {k: np.imag(v) / h for k, v in monomials(d, ta + 1j * h, tb + 0j, c + 0j).items()}
    return {k: np.imag(v) / h for k, v in monomials(d, ta + 0j, tb + 1j * h, c + 0j).items()}


@pytest.mark.parametrize("d", (2, 3))
@pytest.mark.parametrize("point", POINTS)
def test_ladder_identities(d, point):
    ta, tb, c = point
    m = monomials(d, ta, tb, c)
    dta = _complex_step(d, ta, tb, c, "ta")
    dtb = _complex_step(d, ta, tb, c, "tb")
    n_checked = 0
    for (a, b, q) in KEYS:
        if (a, b + 1, q) in m:
            expect = (d / 2 + a + b) * m[(a, b, q)] - ta * dta[(a, b, q)]
            np.testing.assert_allclose(m[(a, b + 1, q)], expect, rtol=1e-9, atol=1e-12 * abs(m[(a, b, q)]))
            n_checked += 1
        if (a, b, q + 1) in m:
            expect = (d / 2 + q) * m[(a, b, q)] - tb * dtb[(a, b, q)]
            np.testing.assert_allclose(m[(a, b, q + 1)], expect, rtol=1e-9, atol=1e-12 * abs(m[(a, b, q)]))
            n_checked += 1
    assert n_checked >= 30


@pytest.mark.parametrize("d", (2, 3))
def test_monte_carlo(d):
    """Every monomial by plain Monte Carlo (2^20 collisions, 32 batches), independent of sympy."""
    ta, tb, c = 1.3, 0.6, 0.9
    rng = np.random.default_rng(811 + d)
    exact = monomials(d, ta, tb, c)
    n_batches, n = 32, 2**15
    sums = {k: [] for k in KEYS}
    for _ in range(n_batches):
        col = mc.sample_collisions(rng, d, ta, tb, n)
        vpp = col.post(c)
        x1 = ta * np.einsum("ni,ni->n", col.v1, col.v1)
        xpp = ta * np.einsum("ni,ni->n", vpp, vpp)
        x2 = tb * np.einsum("ni,ni->n", col.v2, col.v2)
        dot_pp = np.einsum("ni,ni->n", vpp, col.v1)
        v1sq = x1 / ta
        weight = mc.hemisphere_weight(d) * col.gnorm
        for (a, b, q) in KEYS:
            y = weight * (xpp**a * dot_pp - x1**a * v1sq) * x1**b * x2**q
            sums[(a, b, q)].append(y.mean())
    for k in KEYS:
        means = np.asarray(sums[k])
        est, se = means.mean(), means.std(ddof=1) / np.sqrt(n_batches)
        assert abs(est - exact[k]) < 5 * se + 2e-3 * abs(exact[k]), (k, est, se, exact[k])
