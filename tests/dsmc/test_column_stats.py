"""Control variates of the DSMC column (granhydro.dsmc.stats.control_variate_fit,
granhydro.dsmc.column.energy_noise_controls): exact zero mean, unbiased correction, honest SE."""

import numpy as np
import pytest

from granhydro.dsmc.column import _estimate, _se, energy_noise_controls
from granhydro.dsmc.stats import control_variate_fit


def _ou_column(rng, blocks=32, sub=16, h=0.25, relax=1.5, local=0.02, response=0.05):
    """A synthetic 'column': energy noise dD (white), the column energy E relaxing with time `relax` and
    driven by dD, a block observable y_b = 0.75 + response x <E>_block + local noise.  E[y_b] = 0.75."""
    noise, y = [], []
    E = 0.0
    for _ in range(blocks):
        dD = rng.normal(0.0, np.sqrt(h), sub)
        acc = 0.0
        for k in range(sub):
            En = E * np.exp(-h / relax) + dD[k]
            acc += 0.5 * (E + En)
            E = En
        noise.append(np.column_stack([np.ones(sub), dD]))  # one 'step' of length h per sub-interval
        y.append(0.75 + response * acc / sub + rng.normal(0.0, local))
    return noise, np.array(y)


def test_energy_noise_controls_filter_a_single_increment_exactly():
    """One increment D at the end of the first sub-interval, tau = 1: F = D exp(-(t - h)/tau) afterwards."""
    h, D, tau = 0.5, 2.0, 1.0
    rec = np.array([[1, D], [1, 0.0], [1, 0.0]])
    c = energy_noise_controls([rec], h, [tau])
    # trapezoid averages: (0 + D)/2, (D + D e^-h)/2, (D e^-h + D e^-2h)/2 over 3 sub-intervals
    e = np.exp(-h / tau)
    assert c[0, 0] == pytest.approx((0.5 * D + 0.5 * D * (1 + e) + 0.5 * D * (e + e * e)) / 3.0, rel=1e-12)


def test_energy_noise_controls_have_zero_mean():
    """Filtered martingale increments: the mean over many independent histories is zero within its SE."""
    rng = np.random.default_rng(3)
    c = np.array([energy_noise_controls([np.column_stack([np.ones(16), rng.normal(0.3 * 0, 1.0, 16)])
                                         for _ in range(3)], 0.1, [0.2, 1.0, 5.0]) for _ in range(400)])
    m = c.reshape(-1, 3).mean(axis=0)
    se = c.reshape(-1, 3).std(axis=0, ddof=1) / np.sqrt(c.reshape(-1, 3).shape[0])  # upper bound: blocks correlate
    assert np.all(np.abs(m) < 4.0 * se * np.sqrt(3.0))
    # a drift in the increments (a thermostat that does not return the dissipated energy) shows up
    drift = np.array([energy_noise_controls([np.column_stack([np.ones(16), rng.normal(0.3, 1.0, 16)])],
                                            0.1, [1.0]) for _ in range(200)]).ravel()
    assert drift.mean() > 10 * drift.std(ddof=1) / np.sqrt(drift.size)


def test_control_variate_fit_recovers_a_known_slope_and_removes_its_variance():
    rng = np.random.default_rng(7)
    B = 200
    c = rng.normal(size=(B, 2))
    y = 1.5 + c @ np.array([0.8, -0.3]) + rng.normal(0.0, 0.1, B)
    fit = control_variate_fit(y, c)
    assert fit.beta == pytest.approx([0.8, -0.3], abs=0.03)
    assert fit.variance_ratio < 0.05
    est = y.mean() - fit.shift
    assert abs(est - 1.5) < 4.0 * 0.1 / np.sqrt(B)
    # profiles: one regression per cell, non-finite cells left as they are
    Y = np.column_stack([y, 2 * y, np.full(B, np.nan)])
    fp = control_variate_fit(Y, c)
    assert fp.beta[:, 1] == pytest.approx(2 * fit.beta, rel=1e-10)
    assert np.all(fp.beta[:, 2] == 0.0)
    with pytest.raises(ValueError, match="blocks"):
        control_variate_fit(y[:4], c[:4])


def test_controlled_estimate_is_unbiased_and_its_se_is_honest():
    """150 independent synthetic columns: (estimate - 0.75)/SE has mean ~0 and std ~1 with the controls,
    and the controls cut the SE.  Fails if the shift had the wrong sign (the correction then adds the
    response instead of removing it: the SE from the residuals is far too small, std of z >> 1) or if the
    controls were not of mean zero (a bias in z)."""
    rng = np.random.default_rng(11)
    z_cv, z_plain, ratio = [], [], []
    for _ in range(150):
        noise, y = _ou_column(rng)
        ctrl = energy_noise_controls(noise, 0.25, [1.5])  # the relaxation time of the synthetic column
        v, e, fit = _estimate(y, float(y.mean()), ctrl)
        z_cv.append((v - 0.75) / e)
        z_plain.append((y.mean() - 0.75) / _se(y))
        ratio.append(e / _se(y))
    z_cv = np.array(z_cv)
    assert abs(z_cv.mean()) < 0.25
    assert 0.8 < z_cv.std() < 1.2
    assert np.median(ratio) < 0.6  # most of the variance is the column's response to the energy noise
    assert 0.7 < np.std(z_plain) < 1.3
    # no controls -> the plain estimate
    v, e, fit = _estimate(y, float(y.mean()), None)
    assert fit is None and v == y.mean() and e == _se(y)


def test_wall_clock_cap_stops_adaptive_sampling_and_controls_are_reported():
    """A tiny stochastic column: max_wall stops the run-to-target loop after the minimum blocks, and the
    summary carries the controlled and the plain estimates (a free column: no controls)."""
    from granhydro.dsmc.column import run_column_dsmc
    from granhydro.kinetic import Mixture
    mix = Mixture.create(dim=2, mass_ratio=2.0, size_ratio=1.4, alpha=0.8, x_1=0.35)
    opts = {"cells": 20, "particles": 1000, "replicas": 2, "threads": 2, "dt": 0.005, "transient": 0.5,
            "block": 0.2, "blocks": 7, "max_sampling": 50.0, "max_wall": 1e-3, "target_se_x1": 1e-6, "seed": 2}
    s = run_column_dsmc(mix, driving="stochastic", particles_per_area=3.0, gravity=1.0, top="fixed",
                        temperature_ratio=0.6, options=opts).summary
    num = s["numerics"]
    assert num["stopped_by_wall_clock"] and num["blocks_per_replica"] == 7 and not num["target_se_reached"]
    assert s["control_variates"]["used"]
    for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"):
        assert k + "_plain" in s and s[k + "_se"] > 0
    f = run_column_dsmc(mix, driving="free", particles_per_area=3.0, gravity=1.0, top="fixed", temperature_ratio=0.6,
                        options={**opts, "max_wall": 0.0, "sampling": 1.4}).summary
    assert not f["control_variates"]["used"] and "T_mid_plain" not in f


def test_replica_level_catches_what_the_blocking_ladder_cannot_see():
    """Four replicas of 40 blocks: i.i.d. blocks within each replica plus a constant offset per replica
    (a correlation longer than any block level of 12 or more groups sees).  The true standard deviation
    of the grand mean is (s_w^2/160 + s_b^2/4)^(1/2).  Blocking alone gives a root-mean-square SE far
    below it; with the replica level (column.SE_REPLICA_LEVEL) the rms SE matches it (the check of
    scripts/dsmc_column_seeds.py).  With no offset the replica level must not inflate the SE much (its
    R - 1 = 3 degrees of freedom make the max of the two ~1.2x the blocking SE on average)."""
    from granhydro.dsmc import column
    rng = np.random.default_rng(21)
    rep = np.repeat(np.arange(4), 40)

    def rms_se(offset, use_replica_level):
        ses, means = [], []
        for _ in range(400):
            vals = rng.normal(0.0, 1.0, 160) + np.repeat(rng.normal(0.0, offset, 4), 40)
            keep = column.SE_REPLICA_LEVEL
            try:
                if not use_replica_level:
                    column.SE_REPLICA_LEVEL = 10 ** 9
                ses.append(float(_se(vals, rep)))
            finally:
                column.SE_REPLICA_LEVEL = keep
            means.append(vals.mean())
        true_sd = np.sqrt(1.0 / 160 + offset ** 2 / 4)
        return np.sqrt(np.mean(np.square(ses))) / true_sd, np.std(means) / true_sd

    old, check = rms_se(0.2, False)
    assert 0.9 < check < 1.1  # the synthetic truth
    assert old < 0.75, old  # the blocking ladder alone: error bars ~0.6x too small
    new, _ = rms_se(0.2, True)
    assert 0.85 < new < 1.25, new
    none, _ = rms_se(0.0, True)
    assert 0.95 < none < 1.3, none


def test_energy_noise_controls_cache_gives_the_same_numbers_block_by_block():
    """The run-to-target loop calls the controls after every block round with a growing noise list; the
    per-replica cache (filter state + rows done) must give exactly what a fresh computation gives."""
    rng = np.random.default_rng(4)
    noise = []
    cache = {}
    for b in range(12):
        noise.append(np.column_stack([np.full(8, 5.0), rng.normal(0.0, 1.0, 8)]))
        got = energy_noise_controls(noise, 0.01, [0.3, 1.0], cache=cache)
        np.testing.assert_array_equal(got, energy_noise_controls(noise, 0.01, [0.3, 1.0]))
    # another dt or filter: the cache is not used
    np.testing.assert_array_equal(energy_noise_controls(noise, 0.02, [0.3, 1.0], cache=cache),
                                  energy_noise_controls(noise, 0.02, [0.3, 1.0]))
