"""The spectral filter of the log-row Fourier box (``scene.spectral_filter``; issue 14 section 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402
from granhydro.hydro.spectral.equations import FILTERS, HYPER_DT_REF, damping_rate, filter_transfer  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402

FIG7 = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}


def test_filter_transfer_functions():
    """sigma = exp(-36 eta^p) per axis: 1 at m = 0, e^-36 at the edge (N/2 for Hou-Li, N/3 for the
    exponential filters on top of the 2/3 rule), flat below 0.8 of the edge, monotone in |m_x|."""
    N = 48
    mx = np.abs(np.fft.fftfreq(N) * N)
    assert np.all(filter_transfer((N, N), "none") == 1.0)
    for name, edge, p in (("hou-li", N / 2, 36), ("exp16", N / 3, 16), ("exp36", N / 3, 36)):
        s = filter_transfer((N, N), name)
        assert s.shape == (N, N // 2 + 1) and s[0, 0] == 1.0
        col = s[:, 0]
        want = np.exp(-36.0 * (mx / edge) ** p)
        assert np.allclose(col, want, rtol=1e-12, atol=0.0)
        i = int(edge)
        assert col[i] == pytest.approx(math.exp(-36.0 * (i / edge) ** p), rel=1e-12)
        order = np.argsort(mx[: N // 2 + 1])
        assert np.all(np.diff(col[: N // 2 + 1][order]) <= 0.0)
        assert np.all(col[mx <= 0.8 * edge] > 0.99 if p == 36 else col[mx <= 0.5 * edge] > 0.99)
        assert np.allclose(s, np.outer(col, col[: N // 2 + 1]), rtol=1e-12, atol=0.0)  # product of the axes
    assert np.all(filter_transfer((N, 1), "hou-li")[:, 0] == filter_transfer((N, N), "hou-li")[:, 0])
    with pytest.raises(ValueError, match="spectral_filter"):
        filter_transfer((N, N), "boyd")
    assert "none" in FILTERS and "hou-li" in FILTERS


def test_hyperviscous_damping_rate():
    """nu(m) = (36/dtau_ref) sum_a (|m_a|/(N_a/3))^p for hyper16/hyper36: 0 at m = 0 (means kept), 36/dtau_ref
    at the 2/3 edge of one axis, exp(-nu dtau_ref) = the exp16/exp36 transfer function; zero for the
    per-step filters, whose transfer function is in turn 1 for the hyper ones."""
    N = 48
    mx = np.abs(np.fft.fftfreq(N) * N)
    assert HYPER_DT_REF == pytest.approx(9.0 / 763.0, rel=1e-12)
    for name, per_step in (("hyper16", "exp16"), ("hyper36", "exp36")):
        nu = damping_rate((N, N), name)
        assert nu.shape == (N, N // 2 + 1) and nu[0, 0] == 0.0 and np.all(nu >= 0.0)
        p = int(name[5:])
        assert np.allclose(nu[:, 0], 36.0 / HYPER_DT_REF * np.minimum((mx / (N / 3)) ** p, 1e3), rtol=1e-12, atol=0.0)
        assert nu[N // 3, 0] == pytest.approx(36.0 / HYPER_DT_REF, rel=1e-12)
        assert nu[1, 0] * HYPER_DT_REF < 1e-15  # the box mode: untouched
        assert np.allclose(np.exp(-nu * HYPER_DT_REF), filter_transfer((N, N), per_step), rtol=1e-9, atol=1e-300)
        assert np.all(filter_transfer((N, N), name) == 1.0)
        e = N // 3 + 1  # below the clip of the sum at 1e3 (36e3 / dtau_ref beyond)
        assert np.allclose(nu[:e, :e], nu[:e, :1] + nu[:1, :e], rtol=1e-12, atol=0.0)  # sum over the axes
    for name in ("none", "hou-li", "exp16", "exp36"):
        assert np.all(damping_rate((N, N), name) == 0.0)
    with pytest.raises(ValueError, match="spectral_filter"):
        damping_rate((N, N), "hyper8")


def test_hyper16_mfp_is_hyper16_at_a_fixed_physical_wavenumber():
    """hyper16-mfp: the hyper16 rate of the 256^2, L = 40 box at the same physical wavenumber k (units 1/l)
    on any grid: equal to hyper16 there; on 128^2 (L = 40) the rate of m is hyper16's 256^2 rate of the
    same m (1/2^16 of 128^2's own hyper16), on a box twice as long that of m/2; 1D boxes take one axis;
    the grid spacing is required."""
    from granhydro.hydro.spectral.equations import K_HYPER_MFP

    assert K_HYPER_MFP == pytest.approx(2 * math.pi * (256 / 3) / 40, rel=1e-15)
    h256 = damping_rate((256, 256), "hyper16")
    assert np.allclose(damping_rate((256, 256), "hyper16-mfp", (40 / 256, 40 / 256)), h256, rtol=1e-12, atol=0.0)
    m128 = damping_rate((128, 128), "hyper16-mfp", (40 / 128, 40 / 128))
    assert np.allclose(m128[:64, :65], h256[:64, :65], rtol=1e-12, atol=0.0)
    e = 128 // 3 + 1  # below the clip of hyper16's sum at 1e3
    assert np.allclose(m128[:e, :e], damping_rate((128, 128), "hyper16")[:e, :e] / 2.0**16, rtol=1e-12, atol=0.0)
    m80 = damping_rate((256, 256), "hyper16-mfp", (80 / 256, 80 / 256))
    assert m80[64, 0] == pytest.approx(h256[32, 0], rel=1e-12)
    one_d = damping_rate((64, 1), "hyper16-mfp", (40 / 64, 0.0))
    assert one_d.shape == (64, 1)
    assert one_d[10, 0] == pytest.approx(h256[10, 0], rel=1e-12)  # same L: same m, same k
    with pytest.raises(ValueError, match="spacing"):
        damping_rate((64, 64), "hyper16-mfp")
    assert np.all(filter_transfer((64, 64), "hyper16-mfp") == 1.0)


def test_log_box_default_filter_is_hyper16_mfp():
    from granhydro.hydro.scenes.box2d import DEFAULT_SPECTRAL_FILTER, spectral_filter_of

    assert DEFAULT_SPECTRAL_FILTER == "hyper16-mfp" and "hyper16-mfp" in FILTERS
    assert spectral_filter_of({"scene": {}}) == "hyper16-mfp"


@pytest.mark.parametrize("scene, word", [
    ({"discretization": "spectral", "spectral_filter": "boyd"}, "scene.spectral_filter"),
    ({"discretization": "spectral", "spectral_filter": 36}, "scene.spectral_filter"),
    ({"discretization": "spectral", "variables": "conservative", "spectral_filter": "hou-li"},
     "scene.spectral_filter"),
    ({"discretization": "finite_volume", "spectral_filter": "hou-li"}, "scene.spectral_filter"),
    ({"discretization": "spectral", "variables": "conservative", "spectral_filter": "hyper16"},
     "scene.spectral_filter"),
    ({"discretization": "spectral", "spectral_filter": "hyper8"}, "scene.spectral_filter"),
])
def test_spectral_filter_key_is_validated(scene, word):
    from granhydro.cases import CaseError, validate

    data = {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "driving": "free", **scene},
            "initial": {"mode": "noise"}, "run": {}}
    with pytest.raises(CaseError, match=word):
        validate(data)


@pytest.mark.parametrize("filt", ["hou-li", "exp16", "hyper16", "hyper16-mfp"])
def test_filter_keeps_the_shear_mode_growth(filt):
    """The filter leaves a resolved mode alone: shear mode w_y = 1e-4 cos(2 pi s_x/L) in the 32^2 log
    box grows at s_perp(k) of Eq. (8.20) as without a filter (test_spectral_log), to 2e-3."""
    mix = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
    tc = transport_coefficients(mix, "free", "maxwellian")
    L = 40.0
    k = 2 * math.pi / L
    want = 0.5 * tc.state.zeta_star - tc.eta_star * k * k
    case = {"mixture": dict(FIG7), "scene": {"kind": "hcs_2d", "n_cells": 32, "length": L,
                                             "discretization": "spectral", "variables": "log",
                                             "spectral_filter": filt},
            "initial": {"mode": "transverse", "amplitude": 1e-4}, "run": {"t_end": 10.0, "n_samples": 20},
            "output": {"figures": False}}
    s = run_box_2d(case).summary
    assert s["run"]["spectral_filter"] == filt
    assert s["run"]["dealias"] == ("none" if filt == "hou-li" else "2/3")
    h = s["history"]
    t, e = np.array(h["tau"]), np.array(h["kinetic_energy_transverse"])
    got = np.polyfit(t[5:], 0.5 * np.log(e[5:]), 1)[0]
    assert abs(got - want) < 2e-3 * abs(want), (got, want)
