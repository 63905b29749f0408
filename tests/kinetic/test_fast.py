"""The compiled per-point path (numba) agrees with the numpy reference to round-off."""

import numpy as np
import pytest

from granhydro.kinetic import Mixture, transport_coefficients
from granhydro.kinetic import fast

pytestmark = pytest.mark.skipif(not fast.available(), reason="numba not installed")
KEYS = ("D_star", "D_p_star", "D_prime_star", "eta_star", "D_dprime_star", "L_star", "lambda_star")


@pytest.mark.parametrize("dim", [2, 3])
def test_numba_matches_numpy(dim, rng):
    n = 400
    m = Mixture(dim, np.exp(rng.uniform(-2, 2, n)), np.exp(rng.uniform(-1, 1, n)), rng.uniform(0.5, 1, n),
                rng.uniform(0.5, 1, n), rng.uniform(0.5, 1, n), rng.uniform(0, 1, n))
    for drv in ("free", "gaussian", "stochastic"):
        for approx in ("maxwellian", "sonine", "modified_sonine"):
            a = transport_coefficients(m, drv, approx, on_invalid="ignore")
            b = transport_coefficients(m, drv, approx, on_invalid="ignore", backend="numba")
            np.testing.assert_allclose(b.state.temperature_ratio, a.state.temperature_ratio, rtol=1e-11)
            np.testing.assert_allclose(b.state.dzeta_star_dx1, a.state.dzeta_star_dx1, rtol=1e-8, atol=1e-12)
            np.testing.assert_array_equal(b.valid, a.valid)
            for k in KEYS:
                x, y = getattr(a, k), getattr(b, k)
                np.testing.assert_allclose(y, x, rtol=1e-8, atol=1e-10 * np.abs(x).max(), err_msg=f"{drv} {approx} {k}")
