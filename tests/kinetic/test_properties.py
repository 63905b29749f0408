"""Property-based checks over the accepted parameter space (hypothesis)."""

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granhydro.kinetic import Mixture, TransportWarning, transport_coefficients

KEYS = ("D_star", "D_p_star", "D_prime_star", "eta_star", "D_dprime_star", "L_star", "lambda_star")

mixtures = st.builds(
    lambda d, lmu, lw, a11, a22, a12, x: Mixture(d, 10.0**lmu, 10.0**lw, a11, a22, a12, x),
    st.sampled_from([2, 3]), st.floats(-2, 2), st.floats(-0.7, 0.7), st.floats(0.2, 1.0), st.floats(0.2, 1.0),
    st.floats(0.2, 1.0), st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1e-4, 1 - 1e-4])),
)
drivings = st.sampled_from(["free", "gaussian", "stochastic"])
approximations = st.sampled_from(["maxwellian", "sonine", "modified_sonine"])


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mixtures, drivings, approximations)
def test_no_silent_nan_and_flags_are_honest(mix, drv, approx):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TransportWarning)
        tc = transport_coefficients(mix, drv, approx)
    st_ = tc.state
    assert np.isfinite(st_.temperature_ratio) and st_.temperature_ratio > 0
    assert np.isfinite(st_.zeta_star) and st_.zeta_star >= -1e-14
    if tc.valid:
        for k in KEYS:
            assert np.isfinite(getattr(tc, k)), k
        assert tc.D_star > 0 and tc.eta_star > 0 and tc.lambda_star > 0
    else:
        assert any(issubclass(w.category, TransportWarning) for w in caught)


@settings(max_examples=40, deadline=None)
@given(mixtures, drivings)
def test_relabelling_symmetry_everywhere(mix, drv):
    a = transport_coefficients(mix, drv, on_invalid="ignore")
    b = transport_coefficients(mix.swapped(), drv, on_invalid="ignore")
    if b.valid != a.valid:  # only on a breakdown boundary, e.g. lambda* = 0 exactly (d = 2, alpha = 0.2, pure gas)
        assert min(abs(float(a.lambda_star)), abs(float(a.heat_flux_margin))) < 1e-9
        return
    if not a.valid:
        return
    assert b.state.temperature_ratio == pytest.approx(1 / a.state.temperature_ratio, rel=1e-9)
    for k, sign in zip(KEYS, (1, -1, -1, 1, -1, 1, 1)):
        assert getattr(b, k) == pytest.approx(sign * getattr(a, k), rel=1e-7, abs=1e-9), k
