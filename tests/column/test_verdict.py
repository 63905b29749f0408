"""Segregation verdict (granhydro.column.verdict) on BVP profiles and on synthetic profiles."""

import json

import numpy as np
import pytest

from granhydro.column import segregation_verdict, solve_column
from granhydro.column.verdict import SUMMARY_KEYS
from granhydro.kinetic import Mixture, bne_control_parameter, thermal_diffusion_factor

# d = 3, alpha = 0.7, x_1 = 0.3: theta ~ 1.30 (BNE side) and ~ 0.47 (RBNE side), stochastic
SIDES = {"BNE": dict(mass_ratio=0.5, size_ratio=2.0), "RBNE": dict(mass_ratio=4.0, size_ratio=1.5)}


def _run(m, driving="stochastic", **kw):
    kw = {"gravity": 1.0, "particles_per_area": 10.0, "temperature_ratio": 0.5, **kw}
    sol = solve_column(m, driving=driving, **kw)
    v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, m, driving=driving, gravity=kw["gravity"])
    return sol, v


@pytest.mark.parametrize("side", ["BNE", "RBNE"])
@pytest.mark.parametrize("top", ["fixed", "adiabatic"])
def test_driven_both_sides_of_theta_one(side, top):
    m = Mixture.create(3, alpha=0.7, x_1=0.3, **SIDES[side])
    sol, v = _run(m, top=top)
    theta = float(bne_control_parameter(m.with_x_1(0.3)))
    assert (theta > 1.2) if side == "BNE" else (theta < 0.6)  # clearly on one side
    assert v.effect == v.theory_effect == side
    assert v.enriched_at_top == v.theory_enriched_at_top == (1 if side == "BNE" else 2)
    assert (v.theta["mid"] > 1) == (side == "BNE") and v.theta["min"] <= v.theta["mid"] <= v.theta["max"]
    assert v.eq_9_4_check < 1e-7
    assert v.regime == "thermal"
    # Lambda_12 at mid-height agrees with the kinetic core's independent Eq. (9.5)
    lam = thermal_diffusion_factor(m.with_x_1(float(sol.interpolate(0.5)["x1"])), v.g_star_mid, "stochastic")
    assert v.Lambda_12_mid == pytest.approx(float(lam), rel=1e-9)
    assert np.sign(v.Lambda_12_mid) == np.sign(v.theta["mid"] - 1.0)  # D' = 0 (Eq. 9.7)


@pytest.mark.parametrize("side", ["BNE", "RBNE"])
def test_free_cooling_agrees_with_theory(side):
    m = Mixture.create(3, alpha=0.9, x_1=0.3, **SIDES[side])
    sol, v = _run(m, driving="free", particles_per_area=1.5)
    assert v.effect == v.theory_effect == v.effect_eq_9_4 == side
    assert v.eq_9_4_check < 1e-7


def test_summary_has_exactly_the_keys_and_is_json():
    m = Mixture.create(3, alpha=0.7, x_1=0.3, **SIDES["BNE"])
    _, v = _run(m)
    s = v.summary()
    assert tuple(s) == SUMMARY_KEYS
    assert set(s["theta"]) == {"mid", "min", "max"}
    assert s["x1_mean"] == pytest.approx(0.3, abs=1e-9)
    assert s["z_cm_1"] > s["z_cm_2"]  # BNE: the large species sits higher
    json.dumps(s)


def test_relabelling_mirrors_the_verdict():
    m = Mixture.create(3, alpha=0.7, x_1=0.3, **SIDES["RBNE"])
    _, a = _run(m)
    _, b = _run(m.swapped(), gravity=4.0, particles_per_area=10.0 * 1.5**2)
    assert (a.larger_species, b.larger_species) == (1, 2)
    assert (a.enriched_at_top, b.enriched_at_top) == (2, 1)
    assert a.effect == b.effect == a.theory_effect == b.theory_effect == "RBNE"
    assert b.x1_bottom == pytest.approx(1 - a.x1_bottom, abs=1e-8)
    assert (b.z_cm_1, b.z_cm_2) == pytest.approx((a.z_cm_2, a.z_cm_1), abs=1e-8)
    assert b.theta["mid"] == pytest.approx(1.0 / a.theta["mid"], rel=1e-8)
    assert b.Lambda_12_mid == pytest.approx(-a.Lambda_12_mid, rel=1e-6)


def test_mechanically_equivalent_is_none():
    m = Mixture.create(3, mass_ratio=1.0, size_ratio=1.0, alpha=0.8, x_1=0.5)
    _, v = _run(m)
    assert v.effect == v.theory_effect == "none"
    assert v.larger_species is None


def test_isothermal_elastic_is_barometric():
    """dT/dz = 0: g* is infinite, Lambda_12 undefined; the sign of D_p decides (lighter on top)."""
    m = Mixture.create(3, mass_ratio=4.0, size_ratio=1.5, alpha=1.0, x_1=0.3)
    _, v = _run(m, temperature_ratio=1.0)
    assert v.regime == "non_thermal" and v.Lambda_12_mid is None
    assert v.enriched_at_top == v.theory_enriched_at_top == 2
    assert v.effect == v.theory_effect == "RBNE"


def test_equal_diameters_rank_by_mass_and_gravity_inferred():
    m = Mixture.create(3, mass_ratio=2.0, size_ratio=1.0, alpha=0.8, x_1=0.3)
    sol, v = _run(m)
    w = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, m, driving="stochastic")  # rho g = -dp/dz
    assert v.larger_species == 1
    assert w.summary()["theory_effect"] == v.theory_effect
    assert w.g_star_mid == pytest.approx(v.g_star_mid, rel=1e-6)


def test_eq_9_4_check_detects_inconsistent_profiles():
    m = Mixture.create(3, alpha=0.7, x_1=0.3, **SIDES["BNE"])
    sol, _ = _run(m)
    bump = 1.0 + 0.01 * np.sin(np.pi * sol.z)
    v = segregation_verdict(sol.z, sol.n1 * bump, sol.n2, sol.T, sol.p, m, gravity=1.0)
    assert v.eq_9_4_check > 1e-3


def test_figure_script_quick(tmp_path, root):
    import importlib.util

    spec = importlib.util.spec_from_file_location("fig_column_bvp", root / "scripts" / "fig_column_bvp.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main(["--quick", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "column_bvp_profiles.png").stat().st_size > 5000


@pytest.mark.parametrize("side", ["BNE", "RBNE"])
def test_intruder_limit_is_judged_by_relative_enrichment(side):
    """x1 = 1e-7 (an intruder): |x1_top - x1_bottom| ~ 1e-7 is far below an absolute 1e-6, but the
    verdict threshold scales with x1 x2, so the intruder's (strong) relative segregation is classified."""
    m = Mixture.create(3, alpha=0.7, x_1=1e-7, **SIDES[side])
    sol, v = _run(m)
    assert abs(v.x1_top - v.x1_bottom) < 1e-6
    assert v.effect == v.theory_effect == side
    assert v.threshold < 1e-12
