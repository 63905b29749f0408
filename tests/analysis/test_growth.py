"""granhydro.analysis.growth: sweep records, box length kept across k, bad input, figure."""

import json

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.analysis.growth import CSV_COLUMNS, check_sweep, sweep, theory_grid_curve, write_sweep  # noqa: E402
from granhydro.cases import CaseError, load_case  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import longitudinal_modes, transverse_mode  # noqa: E402


def _short(root, name, *extra):
    return load_case(root / "cases" / f"{name}.toml",
                     ["scene.n_cells=32", "run.t_end=6.0", "run.n_samples=30", *extra])


def test_transverse_sweep_unstable_and_stable(root, tmp_path):
    """n = 1 grows, n = 3 decays (k_c at n = 2 for k_over_kc = 0.5); both match the grid theory to
    ~1e-7 and the continuum one to O((k dx)^2); one box length for all k; files written."""
    res = sweep(_short(root, "hcs_1d_transverse"), [3, 1])
    assert [r["n"] for r in res.records] == [1, 3]
    assert res.records[0]["simulated"] > 0 > res.records[1]["simulated"]
    for r in res.records:
        assert r["k"] == pytest.approx(2 * np.pi * r["n"] / res.length)
        assert r["relative_error_grid"] < 1e-6
        assert r["relative_error"] < 0.5 * r["k_dx"] ** 2  # (k dx)^2/12-ish modified wavenumber
        assert set(CSV_COLUMNS) <= set(r)
    assert res.k_critical == pytest.approx(2 * 2 * np.pi / res.length, rel=1e-9)
    paths = write_sweep(res, tmp_path)
    rec = json.loads(paths["json"].read_text())
    assert {"branch", "k", "simulated", "theory", "theory_grid", "relative_error"} <= set(rec["growth"][0])
    assert paths["csv"].read_text().count("\n") == 3
    assert paths["png"].stat().st_size > 10_000


def test_longitudinal_branch_override(root):
    res = sweep(_short(root, "hcs_1d_longitudinal"), [1], branch="1")
    (r,) = res.records
    assert r["branch"] == 1 and r["simulated"] < 0
    assert r["relative_error_grid"] < 1e-6


def test_theory_grid_curve_tends_to_continuum():
    tc = transport_coefficients(Mixture.create(dim=3, mass_ratio=4.0, alpha=0.9, x_1=0.2), "free")
    k = np.array([0.3, 0.7])
    for branch, exact in (("transverse", transverse_mode(tc, k)),
                          (0, longitudinal_modes(tc, k).eigenvalues[:, 0].real)):
        err = [np.max(np.abs(theory_grid_curve(tc, branch, k, dx) - exact)) for dx in (0.2, 0.1)]
        assert err[1] == pytest.approx(err[0] / 4, rel=0.05)  # O(dx^2)


@pytest.mark.parametrize("args, word", [
    (([9], None), "n <= 4"),             # 32 cells: at most n = 4 (8 cells per wavelength)
    (([0], None), "n must be >= 1"),
    (([], None), "at least one"),
    (([1], "sideways"), "--branch"),
    (([1], 4), "--branch"),
])
def test_bad_sweeps_name_the_option(root, args, word):
    with pytest.raises(CaseError, match=word):
        check_sweep(_short(root, "hcs_1d_transverse"), *args)


def test_noise_case_is_rejected(root):
    with pytest.raises(CaseError, match="mode initial condition"):
        check_sweep(_short(root, "hcs_1d_transverse", 'initial.mode="noise"'), [1])
