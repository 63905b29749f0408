"""The cluster regime of the 2D box: numpy = compiled and conservation for every upwind flux; the
positivity-preserving MUSCL-Rusanov flux (positivity on a violent state, smooth-flow accuracy), the clean stops and the "auto"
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
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402

from box2d_cases import FIG7, MIXTURES, noise_case, shear_growth, violent_state  # noqa: E402


@pytest.mark.parametrize("flux", ["muscl", "weno5z", "weno5z-cu"])
@pytest.mark.parametrize("mix", MIXTURES)
def test_upwind_fluxes_numpy_and_compiled_agree_and_conserve(mix, flux, rng):
    bp = box_parameters_2d(mix, 0.37, 0.29, flux=flux)
    y, _ = violent_state(mix, 12, rng)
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
        y, a = violent_state(mix, 32, rng)
        dt = 0.2 * dx / a
        new = {}
        for flux in ("muscl", "central"):
            bp = box_parameters_2d(mix, dx, dx, flux=flux)
            new[flux] = y + dt * rhs_hcs_2d(y, bp.params, bp.table.coefficients)
        for row in (0, 1, 4):
            assert np.all(new["muscl"][row] > 0.25 * y[row]), (trial, row)
        assert min(new["central"][r].min() for r in (0, 1, 4)) < 0


def test_muscl_shear_mode_converges_at_second_order_or_better():
    """Measured: relative error 2.5e-2, 2.6e-3, 1.9e-4, 9e-6 at N = 16, 32, 64, 128 (the Rusanov jumps
    of a centred reconstruction are O(dx^3)); the central scheme: 4.3e-3 ... 6.7e-5 (O(dx^2))."""
    err = []
    for N in (16, 32, 64):
        sim, theory = shear_growth(FIG7, N, "muscl")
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
    assert "scene.min_cluster_cells = 1 " in s["message"] and "cells wide" in s["message"]  # the default
    assert "scene.cluster_stop_persist = 0.2)" in s["message"]  # the finite-volume default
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


def test_cluster_stop_waits_until_the_width_has_stayed_below_the_threshold(tmp_path):
    """scene.cluster_stop_persist: with 0 the run stops at the first narrow sample; with the default 0.2 it
    stops at the first sample 0.2 tau after the start of an unbroken run of narrow samples (every sample in
    between narrower than min_cluster_cells), which the message names.  Fails if the persistence were not
    reset by a wide sample, or not applied."""
    import re
    base = ("[mixture]\ndim = 3\nmass_ratio = 4.0\nsize_ratio = 1.0\nalpha = 0.9\nx1 = 0.2\n"
            "[scene]\nkind = \"hcs_2d\"\nn_cells = 32\nlength = 40.0\n{extra}"
            "[initial]\nmode = \"noise\"\namplitude = 0.08\nseed = 2\n"
            "[run]\nt_end = 60.0\nn_samples = 600\n[output]\nsnapshots = 2\nfigures = false\n")
    got = {}
    for label, extra in (("first", "cluster_stop_persist = 0.0\n"), ("default", "")):
        (tmp_path / f"{label}.toml").write_text(base.format(extra=extra))
        assert main(["run", str(tmp_path / f"{label}.toml"), "--out", str(tmp_path / label)]) == 0
        got[label] = json.loads((tmp_path / label / "summary.json").read_text())
    first, dflt = got["first"], got["default"]
    assert first["status"] == dflt["status"] == "unresolved"
    assert "cluster_stop_persist" not in first["message"]
    since = float(re.search(r"since tau = ([0-9.]+)", dflt["message"]).group(1))
    assert since >= first["t_reached"] - 1e-3  # the message prints 6 significant digits
    h = dflt["history"]
    t, w, c = (np.asarray(h[k]) for k in ("tau", "cluster_width_cells", "density_contrast_max"))
    assert dflt["t_reached"] >= since + 0.2 - 1e-3 and t[-2] < since + 0.2 - 1e-3  # the first sample 0.2 after
    run = (t >= since - 1e-3) & (t <= dflt["t_reached"] + 1e-9)
    assert np.all((w[run] < 1.0) & (c[run] > 2.0))
    before = np.nonzero(t < since - 1e-3)[0][-1]
    assert not (w[before] < 1.0 and c[before] > 2.0)  # the run of narrow samples starts at `since`


def test_cluster_width_of_cell_averaged_gaussians_reads_wide_and_floors_at_one_over_sqrt2():
    """The stop's sigma (box2d.cluster_width, 3-point Hessian) on the cell averages of a Gaussian peak of
    standard deviation s cells: within 5 % of s from 2 cells up, 1.0 at s = 0.8, 0.9 at s ~ 0.67, and
    never below 1/sqrt(2) (a one-cell spike): the default MIN_CLUSTER_CELLS = 1 stops where a WENO5-Z
    cluster's width is pinned at the grid (box2d docstring), a true width of ~0.8 cells."""
    from scipy.special import erf

    from granhydro.hydro.scenes import box2d

    def averaged(s, N=48):
        e = np.arange(N + 1) - N / 2 - 0.5  # cell edges, the peak at the centre of cell N/2
        c = np.sqrt(np.pi / 2) * s * np.diff(erf(e / (np.sqrt(2) * s)))  # cell average of exp(-x^2/2s^2)
        return 1.0 + 10.0 * np.outer(c, c)

    got = {s: box2d.cluster_width(averaged(s), 1.0) for s in (4.0, 2.0, 1.0, 0.8, 0.67, 0.5, 0.2)}
    assert all(abs(got[s] / s - 1) < 0.05 for s in (4.0, 2.0)), got
    assert got[0.8] == pytest.approx(1.0, abs=0.01) and got[0.67] == pytest.approx(0.9, abs=0.015), got
    assert got[1.0] > 1.1 and all(1 / math.sqrt(2) - 1e-3 < got[s] < 0.81 for s in (0.5, 0.2)), got
    assert box2d.MIN_CLUSTER_CELLS == {"finite_volume": 1.0, "spectral": 1.0}


def test_knudsen_and_mach_stops_are_options():
    res = run_box_2d(noise_case(max_knudsen=0.05, min_cluster_cells=0.0))
    assert res.summary["status"] == "knudsen" and "scene.max_knudsen = 0.05" in res.summary["message"]
    res = run_box_2d(noise_case(max_mach=0.3, min_cluster_cells=0.0))
    assert res.summary["status"] == "stopped" and "scene.max_mach = 0.3" in res.summary["message"]


def test_auto_flux_switches_from_central_to_weno5z_cu_at_the_first_supersonic_check():
    """scene.flux = "auto" (default): the central flux while subsonic (its smooth-flow accuracy),
    AUTO_UPWIND = "weno5z-cu" from the first check with local Mach > FLUX_SWITCH_MACH on; the switch is
    recorded.  A low threshold forces the switch within a short run; the run then keeps conservation."""
    from granhydro.hydro.scenes import box2d

    case = noise_case(amplitude=0.05, run={"t_end": 4.0, "n_samples": 8}, output={"figures": False})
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


def test_spectral_tail_is_tiny_for_resolved_fields_and_grows_as_a_peak_narrows(rng):
    """spectral_tail (ln n's power in the outer fifth of the 2/3 band): < 1e-12 for 1 % band-limited noise,
    and for a Gaussian density peak (height 10 n_H, 64^2) it rises steeply as sigma narrows: measured 3.0e-10,
    1.5e-5, 1.3e-3, 0.145 at sigma = 4, 2, 1, 0.5 cells."""
    from granhydro.hydro.scenes.box2d import spectral_tail

    N = 64
    m = np.fft.fftfreq(N) * N
    spec = (rng.standard_normal((N, N)) + 1j * rng.standard_normal((N, N))) * ((m[:, None] ** 2 + m[None, :] ** 2) <= 36)
    noise = np.real(np.fft.ifft2(spec))
    assert spectral_tail(1.0 + 0.01 * noise / noise.std()) < 1e-12  # 4.6e-15: harmonics of ln(1 + f)
    s = np.arange(N) - N / 2 + 0.5
    r2 = s[:, None] ** 2 + s[None, :] ** 2
    tails = [spectral_tail(1.0 + 10.0 * np.exp(-r2 / (2.0 * sig**2))) for sig in (4.0, 2.0, 1.0, 0.5)]
    assert all(a < b for a, b in zip(tails, tails[1:])), tails
    assert tails[0] < 1e-8 and 1e-4 < tails[2] < 1e-2 and tails[-1] > 0.05, tails
    assert spectral_tail(np.ones((N, N))) == 0.0


def test_spectral_tail_stop_ends_a_fourier_run_cleanly():
    """scene.max_spectral_tail: status 'unresolved', a message naming the key, the tail recorded."""
    res = run_box_2d(noise_case(n_cells=64, discretization="spectral", min_cluster_cells=0.0, max_spectral_tail=1e-2,
                                run={"t_end": 60.0, "n_samples": 60}))
    s = res.summary
    assert s["status"] == "unresolved" and "scene.max_spectral_tail = 0.01" in s["message"], s["message"]
    assert s["history"]["spectral_tail"][-1] > 1e-2 > s["history"]["spectral_tail"][0] and s["t_reached"] > 5.0


def test_an_arithmetic_error_in_a_spectral_step_is_a_blow_up_with_its_time(monkeypatch):
    """The compiled pointwise fluxes raise ZeroDivisionError once n~ or T~ underflow (seen on an early-
    collapsing noise state at 128^2, tau = 53.4): the run must end as a blow-up that names tau, not as
    'bad input'."""
    from granhydro.hydro.spectral.stepping_log import LogSpectralCore

    real, calls = LogSpectralCore.advance, []

    def failing(self, U, dt, steps):
        calls.append(dt)
        if len(calls) > 3:
            raise ZeroDivisionError("division by zero")
        return real(self, U, dt, steps)

    monkeypatch.setattr(LogSpectralCore, "advance", failing)
    from granhydro.hydro.runs import BlowUp

    with pytest.raises(BlowUp, match=r"division by zero .*from tau = |from tau = .*division by zero"):
        run_box_2d(noise_case(discretization="spectral", min_cluster_cells=0.0, run={"t_end": 2.0, "n_samples": 20}))
