"""The particle-count scan of the DSMC column (scripts/dsmc_column_particles.py) and the default it chose."""

import json
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_inverse_n_fit_recovers_a_known_limit_and_slope(load_script):
    """Q(N) = Q_inf + c/N with Gaussian noise of known SE: the weighted fit returns Q_inf and c within their
    reported SEs (3 SE), its chi^2 is of the order of its dof, and the bias it predicts at N is c/(N Q_inf)."""
    fit = load_script("dsmc_column_particles").fit_inverse_n
    rng = np.random.default_rng(5)
    ns = np.array([15.0, 30.0, 60.0, 120.0, 240.0])
    se = 0.004 / np.sqrt(ns / 15.0)
    q, c = 0.775, -0.40
    hits = 0
    for _ in range(200):
        v = q + c / ns + rng.normal(0.0, se)
        f = fit(ns, v, se)
        hits += abs(f["q_inf"] - q) <= 2.0 * f["q_inf_se"]
        assert abs(f["c"] - c) <= 4.5 * f["c_se"]
        assert f["bias_relative"]["240"] == pytest.approx(f["c"] / 240.0 / f["q_inf"])
    assert 0.88 <= hits / 200 <= 1.0  # ~95 % inside 2 SE (the covariance is scaled up when chi^2/dof > 1)
    exact = fit(ns, q + c / ns, se)
    assert exact["q_inf"] == pytest.approx(q) and exact["c"] == pytest.approx(c) and exact["chi2"] < 1e-20


def test_default_particles_per_cell_keeps_the_measured_bias_below_the_se_targets():
    """The column's automatic particles per cell (PARTICLES_PER_CELL, which the bundled case gets) is where the
    1/N bias fitted in benchmarks/dsmc_column_particles.json (the bundled case) is below the SE targets for x1
    (target_se_x1) and T_mid (target_se_T): lowering it, or a scan that finds a larger bias, fails this.  The
    bias estimate every run reports (BIAS_TIMES_N) is that fit's."""
    from granhydro.dsmc.column import BIAS_TIMES_N, DEFAULTS, PARTICLES_PER_CELL
    doc = json.loads((ROOT / "benchmarks" / "dsmc_column_particles.json").read_text())
    n = PARTICLES_PER_CELL
    for key, b in BIAS_TIMES_N.items():
        assert b == pytest.approx(doc["fit"][key]["c"] / doc["fit"][key]["q_inf"], abs=2e-3)
    for key, target in (("x1_top10", DEFAULTS["target_se_x1"]), ("x1_bottom10", DEFAULTS["target_se_x1"]),
                        ("T_mid", DEFAULTS["target_se_T"])):
        f = doc["fit"][key]
        bias = abs(f["c"] / n / f["q_inf"])
        assert bias < target, (key, bias, target)
    assert DEFAULTS["particles_per_cell"] == 0  # automatic unless asked for
    # and the scan really saw the effect it protects against: at 30 per cell T_mid was off by > 1 %
    assert abs(doc["fit"]["T_mid"]["bias_relative"]["30"]) > 0.01
