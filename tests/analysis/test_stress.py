"""Stress runner: pure species reduce to the one-component closed forms; outcomes are classified."""

import pytest

from granhydro.analysis import stress


def test_pure_species_match_one_component_closed_forms(root):
    for name in ("kinetic_pure_species", "kinetic_pure_species_2d"):
        rows = stress.run_case(root / "cases" / "stress" / f"{name}.toml")
        pure = [r for r in rows if r.variant in ("x1=0.0", "x1=1.0")]
        assert len(pure) == 2 and all(r.outcome == "ok" and r.error < 1e-12 for r in pure), pure
        assert all(r.outcome != "crash" for r in rows)


def test_one_component_reference_is_the_mechanically_equivalent_gas():
    ref = stress.one_component_reference(3, 0.8, 1.0, 1.0, 1)
    assert ref == stress.one_component_reference(3, 0.8, 1.0, 1.0, 2)
    assert ref["eta"] > 0 and ref["kappa"] > 0 and ref["zeta"] == pytest.approx(
        float(stress.Mixture.create(dim=3, alpha=1.0).K_d) * (1 - 0.64))


def test_bad_stress_section_is_a_failed_row(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[mixture]\n[stress]\nsweep_key = "alpha"\nsweep_values = [0.5]\n')
    (row,) = stress.run_case(bad)
    assert row.outcome == "failed" and "stress.sweep_key" in row.message
