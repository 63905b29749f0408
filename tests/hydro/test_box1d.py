"""hcs_1d runs: conservation, growth of single modes vs Sec. 8 theory, one kernel for all mixtures."""

import json
import time

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.cases import CaseError, load_case  # noqa: E402
from granhydro.cli import main  # noqa: E402
from granhydro.hydro.finite_volume import _kernels_1d as _kernels  # noqa: E402
from granhydro.hydro.scenes.box1d import run_box_1d  # noqa: E402
from granhydro.hydro.finite_volume.equations_1d import box_parameters  # noqa: E402
from granhydro.kinetic import Mixture  # noqa: E402

FIG7 = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def _case(mode, N=64, t_end=10.0, mixture=FIG7, **initial):
    return {"mixture": dict(mixture), "scene": {"kind": "hcs_1d", "n_cells": N, "transverse": mode != "longitudinal",
                                                "discretization": "finite_volume"},
            "initial": {"mode": mode, **initial}, "run": {"t_end": t_end, "n_samples": 50}}


@pytest.mark.parametrize("mode", ["transverse", "longitudinal"])
def test_single_mode_growth_matches_theory(mode, tmp_path):
    """Small grid, short run: |s_sim - Re s| / |Re s| < 1e-3 (Eq. 8.20 / 8.28), and ~1e-7 against
    the grid theory at the modified wavenumbers; conservation to round-off; files written."""
    res = run_box_1d(_case(mode), tmp_path)
    g = res.summary["growth"][0]
    assert g["relative_error"] < 1e-3
    assert g["relative_error_grid"] < 1e-6
    c = res.summary["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    assert c["momentum_max_drift_relative_to_L1"] < 1e-13
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {"branch", "k", "simulated", "theory", "relative_error"} <= set(summary["growth"][0])
    assert summary["compile_time_s"] >= 0 and summary["stepping_time_s"] > 0
    assert (tmp_path / "fields.h5").stat().st_size > 0


def test_noise_conserves_species_and_momentum():
    res = run_box_1d(_case("noise", N=48, t_end=5.0, amplitude=1e-3, seed=7))
    c = res.summary["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    assert c["momentum_max_drift_relative_to_L1"] < 1e-12
    assert res.summary["growth"] == []


def test_second_mixture_reuses_the_compiled_kernel():
    """Parameters and tables are data: a new mixture (and grid) adds no compiled signature."""
    y = np.ones((5, 40))
    bp1 = box_parameters(Mixture.create(dim=3, mass_ratio=4.0, alpha=0.9, x_1=0.2), 0.3)
    t0 = time.perf_counter()
    _kernels.rk4_steps(y.copy(), bp1.params, bp1.table.coefficients, 1e-3, 1)
    first = time.perf_counter() - t0
    n_sig = len(_kernels.rk4_steps.signatures)
    bp2 = box_parameters(Mixture.create(dim=2, mass_ratio=0.3, size_ratio=2.0, alpha=0.7, x_1=0.6), 0.21)
    t0 = time.perf_counter()
    _kernels.rk4_steps(np.ones((5, 70)), bp2.params, bp2.table.coefficients, 1e-3, 1)
    second = time.perf_counter() - t0
    assert len(_kernels.rk4_steps.signatures) == n_sig
    assert second < 2.0, (first, second)  # a recompilation takes ~10 s; generous for a loaded CI machine


def test_cli_runs_bundled_case_with_overrides(root, tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["run", str(root / "cases" / "hcs_1d_transverse.toml"), "--out", str(out),
               "--set", "scene.n_cells=64", "--set", "run.t_end=8.0", "--set", "mixture.alpha=[0.95,0.6,0.8]",
               "--set", "mixture.dim=2"])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["growth"][0]["relative_error"] < 1e-3
    assert "relative_error" in capsys.readouterr().out


@pytest.mark.parametrize("override, word", [("scene.driving=gaussian", "scene.driving"),
                                            ("initial.mode=sideways", "initial.mode"),
                                            ("run.solver=leapfrog", "run.solver"),
                                            ("run.fit_window=[0.9,0.1]", "run.fit_window"),
                                            ("initial.bogus=1", "initial.bogus")])
def test_case_validation_names_the_key(root, override, word):
    with pytest.raises(CaseError, match=word.replace(".", r"\.")):
        load_case(root / "cases" / "hcs_1d_longitudinal.toml", [override])


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hcs_1d_transverse", "hcs_1d_longitudinal"])
def test_bundled_cases_reach_1e_4(root, name, tmp_path):
    case = load_case(root / "cases" / f"{name}.toml")
    assert run_box_1d(case.data, tmp_path).summary["growth"][0]["relative_error"] < 1e-4


@pytest.mark.parametrize("x1", [0.0, 1.0])
@pytest.mark.parametrize("mode", ["transverse", "longitudinal"])
def test_pure_species_box_is_the_one_component_gas(mode, x1):
    """x1 = 0 or 1 exactly: the box runs the one-component gas (the absent species stays at round-off,
    no division by x1), its growth matches the theory, and the theory is the x1 -> 0/1 limit."""
    mix = {**FIG7, "x1": x1}
    res = run_box_1d(_case(mode, mixture=mix))
    g = res.summary["growth"][0]
    assert g["relative_error"] < 1e-3 and g["relative_error_grid"] < 1e-6
    c = res.summary["conservation"]
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    near = run_box_1d(_case(mode, mixture={**FIG7, "x1": 1e-7 if x1 == 0.0 else 1.0 - 1e-7}))
    assert g["theory"] == pytest.approx(near.summary["growth"][0]["theory"], rel=1e-5)


def test_pure_species_refuses_the_concentration_branch():
    with pytest.raises(ValueError, match="concentration"):
        run_box_1d(_case("longitudinal", mixture={**FIG7, "x1": 0.0}, branch=1))
