"""The column comparison scripts: the Kn -> 0 fit recovers a known intercept, and the closure
comparison rebuilds each stored point's Navier-Stokes column exactly."""

import json
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_knudsen_fit_recovers_intercept_and_slope(load_script):
    L = load_script("column_knudsen_layers")
    rng = np.random.default_rng(3)
    pts = []
    for kn in (0.05, 0.09, 0.2, 0.4):
        p = {"knudsen": kn}
        for k in L.SCALARS:
            se = 0.001
            p[k] = {"diff": 0.01 + 0.05 * kn + se * rng.standard_normal(), "se": se, "ns": 0.3, "dsmc": 0.0}
        pts.append(p)
    fit = L.fit_in_kn(pts)
    for k in L.SCALARS:
        f = fit[k]
        assert abs(f["intercept"] - 0.01) < 4 * f["intercept_se"] and f["intercept_se"] < 0.002
        assert abs(f["slope"] - 0.05) < 4 * f["slope_se"]
    # a pure O(Kn) difference (rarefaction) has an intercept consistent with zero
    for p in pts:
        for k in L.SCALARS:
            p[k]["diff"] -= 0.01
    f = L.fit_in_kn(pts)["x1_top10"]
    assert abs(f["intercept_in_se"]) < 4


def test_closure_script_rebuilds_a_stored_navier_stokes_column(load_script):
    C = load_script("compare_column_closures")
    rows = json.loads((ROOT / "benchmarks" / "dsmc_column_compare.json").read_text())["rows"]
    r = next(r for r in rows if r["name"] == "benchmarks/dsmc_column_bundled")
    ns = C.columns(r, "maxwellian")
    for k in C.KEYS:
        assert ns[k] == pytest.approx(r["ns_" + k], rel=1e-6)
    assert ns["effect"] == r["ns_effect"]
