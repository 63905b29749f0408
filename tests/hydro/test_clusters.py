"""The cluster regime of the 2D box: the positivity-preserving MUSCL-Rusanov flux (numpy = compiled,
conservation, positivity on a violent state, smooth-flow accuracy), the clean stops and the "auto"
switch (the WENO5-Z fluxes: test_weno.py)."""

import json
import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.cli import main  # noqa: E402
from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d, rk4_steps_2d  # noqa: E402
from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d, rhs_numpy_2d  # noqa: E402
from granhydro.hydro.scenes.box2d import initial_state_2d, run_box_2d  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402
from granhydro.linear import critical_wavenumbers, transverse_mode  # noqa: E402

FIG7 = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
MIXTURES = [FIG7, Mixture.create(dim=2, mass_ratio=0.5, size_ratio=2.0, alpha_11=0.95, alpha_22=0.7,
                                 alpha_12=0.8, x_1=0.6)]


def _violent_state(mix, N, rng):
    """A dense cold blob (n ~ 20, T ~ 0.05) in a hot dilute gas (n ~ 0.05) with converging jets at
    Mach ~ 3-10 and a noisy composition: the central flux empties cells at any step size."""
    s = (np.arange(N) + 0.5) / N
    X, Y = np.meshgrid(s, s, indexing="ij")
    blob = (X - 0.5) ** 2 + (Y - 0.5) ** 2 < 0.04
    n = np.where(blob, 20.0, 0.05) * np.exp(0.3 * rng.standard_normal((N, N)))
    x1 = np.clip(float(mix.x_1) + 0.15 * rng.standard_normal((N, N)), 1e-3, 1 - 1e-3)
    T = np.exp(rng.standard_normal((N, N))) * np.where(blob, 0.05, 1.0)
    wx = 3.0 * np.sign(0.5 - X) * rng.random((N, N))
    wy = 3.0 * np.sign(0.5 - Y) * rng.random((N, N))
    m1, m2 = float(mix.mu_12), float(mix.mu_21)
    n1, n2 = x1 * n, (1 - x1) * n
    rho = m1 * n1 + m2 * n2
    return np.array([n1, n2, rho * wx, rho * wy, T]), float(np.max(np.hypot(wx, wy) + np.sqrt(
        (mix.dim + 2.0) / mix.dim * 0.5 * m1 * m2 * T * n / rho)))


@pytest.mark.parametrize("mix", MIXTURES)
def test_muscl_numpy_and_compiled_agree_and_conserve(mix, rng):
    bp = box_parameters_2d(mix, 0.37, 0.29, flux="muscl")
    y, _ = _violent_state(mix, 12, rng)
    y = y[:, :, :10].copy()  # Nx != Ny
    a = rhs_numpy_2d(y, bp)
    b = rhs_hcs_2d(y, bp.params, bp.table.coefficients)
    scale = np.max(np.abs(a))
    assert np.max(np.abs(a - b)) < 1e-13 * scale
    assert abs(b[0].sum()) < 1e-13 * scale and abs(b[1].sum()) < 1e-13 * scale  # species numbers
    for row in (2, 3):  # momentum: only the exact (zeta*_H/2) g source
        assert abs(b[row].sum() - 0.5 * bp.zeta_H * y[row].sum()) < 1e-12 * scale


@pytest.mark.parametrize("mix", MIXTURES)
def test_muscl_keeps_densities_and_temperature_positive_on_a_violent_state(mix, rng):
    """Forward Euler at dt = 0.2 dx/max(|w| + c_s): n_1, n_2, T stay > 0 with the MUSCL-Rusanov flux
    (and bounded diffusion velocities), while the central scheme produces negative values."""
    dx = 1.0
    for trial in range(3):
        y, a = _violent_state(mix, 32, rng)
        dt = 0.2 * dx / a
        new = {}
        for flux in ("muscl", "central"):
            bp = box_parameters_2d(mix, dx, dx, flux=flux)
            new[flux] = y + dt * rhs_hcs_2d(y, bp.params, bp.table.coefficients)
        for row in (0, 1, 4):
            assert np.all(new["muscl"][row] > 0.25 * y[row]), (trial, row)
        assert min(new["central"][r].min() for r in (0, 1, 4)) < 0


def _shear_growth(mix, N, flux):
    """Growth rate of w_y = A cos(k s_x), k = k_perp_c/2, in the 2D box (fields independent of s_y)."""
    tc = transport_coefficients(mix, "free")
    k_c = float(critical_wavenumbers(tc).transverse)
    L = 2 * math.pi / (0.5 * k_c)
    dx = L / N
    y = initial_state_2d("transverse", {"amplitude": 1e-6, "n": 1}, box_parameters_2d(mix, dx), N, L, 1.0, None)
    y = np.ascontiguousarray(y[:, :, :4])
    bp = box_parameters_2d(mix, dx, L / 4, flux=flux)
    k, s = 2 * math.pi / L, (np.arange(N) + 0.5) * dx
    m1, m2 = bp.params[2:4]
    per = max(1, math.ceil(1.0 / min(0.05, dx**2)))
    t, a = [], []
    for i in range(12):
        y = rk4_steps_2d(y, bp.params, bp.table.coefficients, 1.0 / per, per)
        t.append(i + 1.0)
        a.append(2 * np.mean(y[3] / (m1 * y[0] + m2 * y[1]) * np.cos(k * s)[:, None]))
    return float(np.polyfit(t[3:], np.log(a[3:]), 1)[0]), float(transverse_mode(tc, k))


def test_muscl_shear_mode_converges_at_second_order_or_better():
    """Measured: relative error 2.5e-2, 2.6e-3, 1.9e-4, 9e-6 at N = 16, 32, 64, 128 (the Rusanov jumps
    of a centred reconstruction are O(dx^3)); the central scheme: 4.3e-3 ... 6.7e-5 (O(dx^2))."""
    err = []
    for N in (16, 32, 64):
        sim, theory = _shear_growth(FIG7, N, "muscl")
        err.append(abs(sim - theory) / abs(theory))
    assert err[0] / err[1] > 4.0 and err[1] / err[2] > 4.0, err
    assert err[2] < 1e-3


def test_muscl_smooth_nonlinear_flow_is_second_order(rng):
    """A finite-amplitude smooth state (10 % in n, T, w, 2 % in x1; modes 1-2) evolved to tau = 1:
    the difference to a 4x finer run (sampled band-limited) falls by >= 3.4 per halving of dx."""
    from granhydro.hydro import states

    L, c = 12.0, rng.standard_normal((5, 2, 2))

    def start(N):
        s = (np.arange(N) + 0.5) * L / N
        f = [sum(c[r, m, 0] * np.cos(2 * math.pi * (m + 1) * s / L) + c[r, m, 1] * np.sin(2 * math.pi * (m + 1) * s / L)
                 for m in range(2)) for r in range(5)]
        x1, n, T, wx, wy = 0.2 + 0.02 * f[0], 1 + 0.1 * f[1], 1 + 0.1 * f[2], 0.1 * f[3], 0.1 * f[4]
        y = states.rows_from_state({"x1": x1, "n": n, "T": T, "wx": wx, "wy": wy}, 0.8, 0.2)
        return np.ascontiguousarray(np.repeat(y[:, :, None], 4, axis=2))

    def run(N):
        bp = box_parameters_2d(FIG7, L / N, L / 4, flux="muscl")
        steps = max(20, math.ceil(1.0 / (0.2 * (L / N) ** 2)))
        return rk4_steps_2d(start(N), bp.params, bp.table.coefficients, 1.0 / steps, steps)[:, :, 0]

    ref = run(128)
    err = [np.sqrt(np.mean((states.resample(ref, N, axes=(1,)) - run(N)) ** 2)) for N in (16, 32)]
    assert err[0] / err[1] > 3.4, err


def _noise_case(**scene):
    return {"mixture": {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2},
            "scene": {"kind": "hcs_2d", "n_cells": 32, "length": 40.0, "driving": "free",
                      "approximation": "maxwellian", **scene},
            "initial": {"mode": "noise", "amplitude": 0.08, "seed": 2},
            "run": {"t_end": 60.0, "n_samples": 120}, "output": {"snapshots": 2, "figures": False}}


def test_cluster_run_stops_cleanly_when_the_grid_no_longer_resolves_it(tmp_path, capsys):
    """32^2 cells, L = 40: clusters form and the run ends with status 'unresolved' (exit 0, a message
    naming the width and the key), not a blow-up; species-in-cluster diagnostics are recorded."""
    (tmp_path / "c.toml").write_text(
        "[mixture]\ndim = 3\nmass_ratio = 4.0\nsize_ratio = 1.0\nalpha = 0.9\nx1 = 0.2\n"
        "[scene]\nkind = \"hcs_2d\"\nn_cells = 32\nlength = 40.0\n"
        "[initial]\nmode = \"noise\"\namplitude = 0.08\nseed = 2\n"
        "[run]\nt_end = 60.0\nn_samples = 120\n[output]\nsnapshots = 2\nfigures = false\n")
    assert main(["run", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["status"] == "unresolved", s["message"]
    assert "scene.min_cluster_cells" in s["message"] and "cells wide" in s["message"]
    assert s["t_reached"] < 60.0 and s["peak_density"] > 2.0
    h = s["history"]
    assert h["cluster_width_cells"][-1] < 1.5 and h["density_contrast_max"][-1] > 2.0
    sic = s["species_in_clusters"]
    assert abs(sic["x1_mean"] - 0.2) < 1e-3 and 0 < sic["x1_dense"] < 1 and -1 <= sic["x1_n_correlation"] <= 1
    assert s["conservation"]["n1_max_relative_drift"] < 1e-13
    assert "cells wide" in capsys.readouterr().out
    # history.json holds every sample up to the stop, also those after the last stored frame
    hj = json.loads((tmp_path / "o" / "history.json").read_text())
    assert hj["tau"][-1] == pytest.approx(s["t_reached"]) and len(hj["tau"]) == len(h["tau"])


def test_knudsen_and_mach_stops_are_options():
    res = run_box_2d(_noise_case(max_knudsen=0.05, min_cluster_cells=0.0))
    assert res.summary["status"] == "knudsen" and "scene.max_knudsen = 0.05" in res.summary["message"]
    res = run_box_2d(_noise_case(max_mach=0.3, min_cluster_cells=0.0))
    assert res.summary["status"] == "stopped" and "scene.max_mach = 0.3" in res.summary["message"]


def test_auto_flux_switches_from_central_to_weno5z_cu_at_the_first_supersonic_check():
    """scene.flux = "auto" (default): the central flux while subsonic (its smooth-flow accuracy),
    AUTO_UPWIND = "weno5z-cu" from the first check with local Mach > FLUX_SWITCH_MACH on; the switch is
    recorded.  A low threshold forces the switch within a short run; the run then keeps conservation."""
    from granhydro.hydro.scenes import box2d

    case = {"mixture": {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2},
            "scene": {"kind": "hcs_2d", "n_cells": 32, "length": 40.0},
            "initial": {"mode": "noise", "amplitude": 0.05, "seed": 2}, "run": {"t_end": 4.0, "n_samples": 8},
            "output": {"figures": False}}
    s = box2d.run_box_2d(case).summary
    assert s["flux"] == "auto" and s["flux_switch_tau"] is None  # subsonic: stays central
    orig = box2d.FLUX_SWITCH_MACH
    try:
        box2d.FLUX_SWITCH_MACH = 1e-6
        s2 = box2d.run_box_2d(case).summary
    finally:
        box2d.FLUX_SWITCH_MACH = orig
    assert box2d.AUTO_UPWIND == "weno5z-cu"
    assert s2["flux_switch_tau"] is not None and s2["flux_switch_tau"] <= 0.5 + 1e-9
    assert s2["conservation"]["n1_max_relative_drift"] < 1e-12
    h, h2 = np.array(s["history"]["kinetic_energy"]), np.array(s2["history"]["kinetic_energy"])
    assert not np.allclose(h[2:], h2[2:], rtol=1e-6)  # the flux really changed
