"""Fully periodic 2D HCS box: numpy vs compiled RHS, reduction to 1D, conservation, shear-mode growth,
case file and CLI (including the blow-up exit)."""

import json
import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.cli import main  # noqa: E402
from granhydro.hydro.finite_volume._kernels_1d import rhs_hcs_1d  # noqa: E402
from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d, rk4_steps_2d  # noqa: E402
from granhydro.hydro.scenes.box2d import BlowUp, check_state, initial_state_2d, run_box_2d  # noqa: E402
from granhydro.hydro.finite_volume.equations_1d import box_parameters  # noqa: E402
from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d, rhs_numpy_2d  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import critical_wavenumbers, transverse_mode  # noqa: E402

MIXTURES = [
    Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2),  # review Fig. 7
    Mixture.create(dim=2, mass_ratio=0.5, size_ratio=2.0, alpha_11=0.95, alpha_22=0.7, alpha_12=0.8, x_1=0.6),
]


def _random_state(mix, shape, rng, eps=0.05):
    x1 = float(mix.x_1)
    y = np.empty((5,) + shape)
    y[0] = x1 * (1 + eps * rng.standard_normal(shape))
    y[1] = (1 - x1) * (1 + eps * rng.standard_normal(shape))
    y[2:4] = eps * rng.standard_normal((2,) + shape)
    y[4] = 1 + eps * rng.standard_normal(shape)
    return y


@pytest.mark.parametrize("mix", MIXTURES)
def test_numpy_and_compiled_rhs_agree(mix, rng):
    bp = box_parameters_2d(mix, 0.37, 0.29)  # dx != dy, Nx != Ny
    y = _random_state(mix, (24, 20), rng)
    a = rhs_numpy_2d(y, bp)
    b = rhs_hcs_2d(y, bp.params, bp.table.coefficients)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-13 * np.max(np.abs(a)))


@pytest.mark.parametrize("mix", MIXTURES)
def test_reduces_to_the_1d_kernel_for_fields_independent_of_y(mix, rng):
    bp2, bp1 = box_parameters_2d(mix, 0.37, 0.5), box_parameters(mix, 0.37)
    y1 = _random_state(mix, (30,), rng)
    y2 = np.repeat(y1[:, :, None], 6, axis=2)
    r2 = rhs_hcs_2d(y2, bp2.params, bp2.table.coefficients)
    r1 = rhs_hcs_1d(y1, bp1.params, bp1.table.coefficients)
    np.testing.assert_allclose(r2, np.repeat(r1[:, :, None], 6, axis=2), rtol=0, atol=1e-14 * np.max(np.abs(r1)))


def test_x_y_mirror_symmetry(rng):
    """Swapping x <-> y (and g_x <-> g_y, dx <-> dy) commutes with the RHS."""
    mix = MIXTURES[1]
    y = _random_state(mix, (16, 12), rng)
    a = rhs_hcs_2d(y, *(lambda b: (b.params, b.table.coefficients))(box_parameters_2d(mix, 0.4, 0.3)))
    ys = np.ascontiguousarray(y.transpose(0, 2, 1)[[0, 1, 3, 2, 4]])
    bs = box_parameters_2d(mix, 0.3, 0.4)
    b = rhs_hcs_2d(ys, bs.params, bs.table.coefficients)
    np.testing.assert_allclose(b.transpose(0, 2, 1)[[0, 1, 3, 2, 4]], a, rtol=0, atol=1e-14 * np.max(np.abs(a)))


@pytest.mark.parametrize("mix", MIXTURES)
def test_conservation_and_momentum_law(mix, rng):
    """sum of the n_i rows vanishes and sum of the g rows is (zeta*_H/2) int g, to round-off; over
    an RK4 run int n_i stays put and int g grows as exp(zeta*_H tau/2) (Eq. 2.10 integrated)."""
    bp = box_parameters_2d(mix, 0.5, 0.5)
    y = _random_state(mix, (16, 16), rng, eps=0.1)
    r = rhs_hcs_2d(y, bp.params, bp.table.coefficients)
    scale = np.max(np.abs(r)) * y[0].size
    assert abs(r[0].sum()) < 1e-13 * scale and abs(r[1].sum()) < 1e-13 * scale
    for row in (2, 3):
        assert abs(r[row].sum() - 0.5 * bp.zeta_H * y[row].sum()) < 1e-13 * scale
    y0 = y.copy()
    dt, steps = 0.01, 200
    y = rk4_steps_2d(y, bp.params, bp.table.coefficients, dt, steps)
    for row in (0, 1):
        assert abs(y[row].sum() / y0[row].sum() - 1) < 1e-13
    growth = math.exp(0.5 * bp.zeta_H * dt * steps)
    G0 = np.abs(y0[2:4]).sum()
    assert np.max(np.abs(y[2:4].sum(axis=(1, 2)) - growth * y0[2:4].sum(axis=(1, 2)))) < 1e-10 * G0


@pytest.mark.parametrize("mix", MIXTURES)
def test_transverse_mode_along_x_grows_at_s_perp(mix):
    """w_y = A cos(k s_x) in the 2D box grows at s_perp,h = zeta*/2 - eta* k_2^2 (Eq. 8.20 at the
    modified wavenumber k_2 = 2 sin(k dx/2)/dx) to < 1e-6, and at s_perp(k) to O((k dx)^2)."""
    tc = transport_coefficients(mix, "free")
    k_c = float(critical_wavenumbers(tc).transverse)
    N, L = 32, 2 * math.pi / (0.5 * k_c)
    dx = L / N
    bp = box_parameters_2d(mix, dx, dx)
    y = initial_state_2d("transverse", {"amplitude": 1e-6, "n": 1}, bp, N, L, 1.0, None)
    y = np.ascontiguousarray(y[:, :, :8])  # fields independent of s_y: 8 cells suffice
    bp = box_parameters_2d(mix, dx, L / 8)
    k = 2 * math.pi / L
    s = (np.arange(N) + 0.5) * dx
    m1, m2 = bp.params[2:4]

    def amp(y):
        wy = y[3] / (m1 * y[0] + m2 * y[1])
        return 2 * np.mean(wy * np.cos(k * s)[:, None])

    dt, n_out, per = 0.05, 20, 10
    t, a = [0.0], [amp(y)]
    for i in range(n_out):
        y = rk4_steps_2d(y, bp.params, bp.table.coefficients, dt, per)
        t.append((i + 1) * dt * per)
        a.append(amp(y))
    sim = np.polyfit(t, np.log(a), 1)[0]
    k2 = 2 * math.sin(0.5 * k * dx) / dx
    theory_grid = 0.5 * bp.zeta_H - tc.eta_star * k2**2
    theory = float(transverse_mode(tc, k))
    assert abs(sim - theory_grid) < 1e-6 * abs(theory_grid)
    assert abs(sim - theory) < 2 * tc.eta_star * k**4 * dx**2 / 12 + 1e-6 * abs(theory)


def _case(N=16, t_end=4.0, **over):
    case = {"mixture": {"dim": 2, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.8, "x1": 0.2},
            "scene": {"kind": "hcs_2d", "n_cells": N, "boxes": 1.0},
            "initial": {"mode": "noise", "amplitude": 0.02, "seed": 3},
            "run": {"t_end": t_end, "n_samples": 20}, "output": {"snapshots": 4}}
    for key, val in over.items():
        sec, name = key.split("__")
        case[sec][name] = val
    return case


@pytest.mark.parametrize("solver", ["granhydro-imex", "granhydro-rk4"])
def test_noise_run_conserves_species_and_momentum(solver):
    res = run_box_2d(_case(run__solver=solver))
    c = res.summary["conservation"]
    assert res.summary["status"] == "ok"
    assert c["n1_max_relative_drift"] < 1e-13 and c["n2_max_relative_drift"] < 1e-13
    tol = 1e-13 if solver == "granhydro-rk4" else 1e-10  # SBDF2 integrates d G/d tau = zeta G/2 to O(dt^2)
    assert c["momentum_max_drift_relative_to_L1"] < tol
    assert res.summary["compile_time_s"] >= 0 and res.summary["stepping_time_s"] > 0


def test_check_state_names_time_field_and_location():
    y = np.ones((5, 4, 4))
    y[4, 2, 3] = -0.1
    with pytest.raises(BlowUp, match=r"tau = 1\.5: T is not positive at cell \(2, 3\)"):
        check_state(y, 1.5, 0.5)
    y[4, 2, 3] = 1.0
    y[1, 0, 1] = np.nan
    with pytest.raises(BlowUp, match=r"n2 is not finite at cell \(0, 1\)"):
        check_state(y, 0.0, 0.5)


def test_cli_runs_bundled_case_and_writes_figures(root, tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["run", str(root / "cases" / "hcs_2d_clusters.toml"), "--out", str(out),
               "--set", "scene.n_cells=48", "--set", "run.t_end=3.0", "--set", "run.n_samples=12",
               "--set", "output.snapshots=3", "--set", "mixture.dim=3", "--set", "mixture.alpha=[0.95,0.6,0.8]"])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["conservation"]["n1_max_relative_drift"] < 1e-13
    assert {"kinetic_energy_transverse", "kinetic_energy_longitudinal", "vorticity_rms",
            "density_contrast_max"} <= set(s["history"])
    assert s["compile_time_s"] >= 0 and s["stepping_time_s"] > 0
    for name in ("fields.h5", "snapshots.png", "history.png"):
        assert (out / name).stat().st_size > 0
    assert "hcs_2d" in capsys.readouterr().out


def test_cli_blow_up_exits_nonzero_with_one_line(root, tmp_path, capsys):
    out = tmp_path / "boom"
    rc = None
    with pytest.raises(SystemExit) as exc:
        rc = main(["run", str(root / "cases" / "hcs_2d_clusters.toml"), "--out", str(out),
                   "--set", "scene.n_cells=64", "--set", "run.t_end=2.0", "--set", "initial.amplitude=1.5"])
    assert rc is None and exc.value.code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "blow-up at tau" in err[0] and "cell (" in err[0]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "blow_up"


@pytest.mark.slow
def test_bundled_cluster_case_develops_vortices_then_clusters(root, tmp_path):
    """The full case (256^2, ~30 s stepping): transverse energy first, then density contrast > 2."""
    from granhydro.cases import load_case

    res = run_box_2d(load_case(root / "cases" / "hcs_2d_clusters.toml").data, tmp_path)
    h = res.summary["history"]
    assert res.summary["status"] in ("ok", "stopped", "unresolved")
    assert h["kinetic_energy_transverse"][-1] > 100 * h["kinetic_energy_transverse"][0]
    assert h["kinetic_energy_transverse"][-1] > h["kinetic_energy_longitudinal"][-1]
    assert h["density_contrast_max"][-1] > 2.0
    assert res.summary["conservation"]["n1_max_relative_drift"] < 1e-12


def test_second_mixture_and_grid_reuse_the_compiled_kernel(rng):
    """Parameters and tables are data: another mixture and grid add no compiled signature."""
    y = _random_state(MIXTURES[0], (12, 10), rng)
    bp = box_parameters_2d(MIXTURES[0], 0.3, 0.4)
    rhs_hcs_2d(y, bp.params, bp.table.coefficients)
    n_sig = len(rhs_hcs_2d.signatures)
    bp2 = box_parameters_2d(MIXTURES[1], 0.21, 0.21)
    rhs_hcs_2d(_random_state(MIXTURES[1], (20, 20), rng), bp2.params, bp2.table.coefficients)
    assert len(rhs_hcs_2d.signatures) == n_sig
