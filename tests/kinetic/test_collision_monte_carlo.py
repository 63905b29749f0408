"""Monte Carlo cross-check of the generated Maxwellian collision integrals.

``granhydro.kinetic._collision_integrals.TABLE`` (from scripts/derive_collision_integrals.py)
is compared, for every name and d = 2, 3 at several (ta != tb, c) points, with the
independent estimator of ``mc_collision``: |K_exact - K_mc| < 5 SE + 1e-3 |K_exact|.

The Sonine-weighted integrals (E_s0, E_0s, F_s0, F_0s) are small differences of large
fluctuations, so their MC error is a few percent at any affordable sample size (S_* ~1%).
Two sharp checks back them up:
  * ``mc.cubature``: the same integral by tensor-product Gauss quadrature (numerical, shares
    only ``named_integrand`` with the MC), converged to ~1e-14; TABLE must match to 1e-10;
  * an exact identity: Son(t, v) phi_t(v) = (t^2 d^2/dt^2 + 2 t d/dt) phi_t(v), hence
    E_s0 = (ta^2 d_ta^2 + 2 ta d_ta) E_00 (E_0s with tb; F likewise from F_00).
E_00, V_V0, V_0V are also checked against closed forms derived by hand.

Default run: ~10 s.  ``pytest -m slow`` runs the larger, tighter versions (8x the samples,
both samplers, 3e-4 relative slack; a few minutes).
"""

from __future__ import annotations

import functools
import math
import sys
from pathlib import Path

import numpy as np
import pytest

_HERE = Path(__file__).resolve().parent
if str(_HERE) not in sys.path:
    sys.path.insert(0, str(_HERE))
try:
    import granhydro  # noqa: F401  (installed, or on PYTHONPATH)
except ImportError:
    sys.path.append(str(_HERE.parents[1] / "src"))

import mc_collision as mc  # noqa: E402
from granhydro.kinetic._collision_integrals import TABLE  # noqa: E402

DIMS = (2, 3)
POINTS = ((1.3, 0.6, 0.9), (0.5, 2.0, 1.3), (2.4, 0.7, 1.1))  # (ta, tb, c), ta != tb
NAMES = sorted({name for (_, name) in TABLE})
N_FAST = 2**20  # per (d, point), shared by all 14 integrands: ~0.7 s (2D), ~1 s (3D)
N_SLOW = 2**23
REL = 1e-3


@functools.lru_cache(maxsize=None)
def _mc(d, point, method, n, seed=20240611):
    ta, tb, c = point
    seed += 100 * d + POINTS.index(point)  # independent streams per (d, point)
    return mc.estimate(d, ta, tb, c, mc.NAMES, n_samples=n, n_batches=32, seed=seed, method=method)


@functools.lru_cache(maxsize=None)
def _cub(d, point):
    return mc.cubature(d, *point)


def _check(exact, est, rel=REL):
    return abs(exact - est.mean) < 5.0 * est.se + rel * abs(exact)


def test_table_names_are_covered():
    assert set(mc.NAMES) == set(NAMES)
    assert set(TABLE) == {(d, n) for d in DIMS for n in NAMES}


# ----------------------------------------------------------------- the estimator itself
@pytest.mark.parametrize("d", DIMS)
def test_hemisphere_weight(d):
    assert mc.hemisphere_weight(d) == pytest.approx({2: 2.0, 3: math.pi}[d], rel=1e-14)
    # independent MC: uniform directions on the sphere, Omega_d * E[max(sigma.e, 0)]
    rng = np.random.default_rng(1)
    z = rng.standard_normal((1_000_000, d))
    t = z[:, -1] / np.linalg.norm(z, axis=1)
    omega = 2 * math.pi ** (d / 2) / math.gamma(d / 2)
    y = omega * np.maximum(t, 0.0)
    assert abs(y.mean() - mc.hemisphere_weight(d)) < 5 * y.std() / math.sqrt(y.size)


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("sampler", ["iid", "uniforms"])
def test_sigma_sampler(d, sampler):
    """sigma is a unit vector on the g_hat hemisphere with density (sigma.g_hat)/B_d."""
    rng = np.random.default_rng(7)
    n = 200_000
    if sampler == "iid":
        ghat = rng.standard_normal((n, d))
        ghat /= np.linalg.norm(ghat, axis=1, keepdims=True)
        sigma, t = mc.sample_sigma(rng, ghat)
    else:
        col = mc.collisions_from_uniforms(rng.random((n, mc.n_uniforms(d))), d, 1.0, 1.0)
        ghat = (col.v1 - col.v2) / col.gnorm[:, None]
        sigma, t = col.sigma, col.sg / col.gnorm
    np.testing.assert_allclose(np.linalg.norm(sigma, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(sigma * ghat, axis=1), t, atol=1e-12)
    assert np.all(t > 0)
    # reference: uniform sphere directions about e_d, reweighted by max(t, 0) / B_d
    z = rng.standard_normal((2 * n, d))
    zu = z / np.linalg.norm(z, axis=1, keepdims=True)
    wt = np.maximum(zu[:, -1], 0.0) * (2 * math.pi ** (d / 2) / math.gamma(d / 2)) / mc.hemisphere_weight(d)
    # test functions of (t, transverse part along a fixed direction of the ghat frame)
    perp = sigma - t[:, None] * ghat
    e1 = mc._perp_frame(ghat)[0]
    s1 = np.sum(perp * e1, axis=1)
    tests = {
        "t": (t, zu[:, -1]),
        "t^2": (t**2, zu[:, -1] ** 2),
        "t^5": (t**5, zu[:, -1] ** 5),
        "s1^2": (s1**2, zu[:, 0] ** 2),
        "t^2 s1^2": (t**2 * s1**2, zu[:, -1] ** 2 * zu[:, 0] ** 2),
        "s1^4": (s1**4, zu[:, 0] ** 4),
        "t s1": (t * s1, zu[:, -1] * zu[:, 0]),
        "s1^3": (s1**3, zu[:, 0] ** 3),
    }
    for label, (x, xref) in tests.items():
        yref = wt * xref
        err = math.hypot(x.std() / math.sqrt(n), yref.std() / math.sqrt(yref.size))
        assert abs(x.mean() - yref.mean()) < 5 * err, label
    assert abs(np.mean(t**2) - 2 / (d + 1)) < 5 * np.std(t**2) / math.sqrt(n)


def _E00_by_hand(d, ta, tb, c):
    """Closed form of E_00 derived by hand (independent of the generator).

    Delta(v^2) = c^2 (sigma.g)^2 - 2 c (sigma.g)(sigma.v1), v1 = G + (tb/s) g; the G part
    averages out, the hemisphere gives B_d <t^2> = B_d 2/(d+1), and for a Gaussian g with
    weight exp(-B g^2), B = ta tb / s: <|g|^3> = Gamma((d+3)/2)/Gamma(d/2) B^(-3/2).
    """
    s = ta + tb
    m3 = mc.hemisphere_weight(d) * 2 / (d + 1) * math.gamma((d + 3) / 2) / math.gamma(d / 2)
    m3 *= (ta * tb / s) ** -1.5
    return m3 * (c * c - 2 * c * tb / s), -c * tb / s * m3, c * ta / s * m3  # E_00, V_V0, V_0V


HAND_POINTS = POINTS + ((1.0, 1.0, 1.0), (0.8, 0.8, 0.7))  # (1, 1, 1): elastic, E_00 = 0


@pytest.mark.parametrize("d", DIMS)
def test_E00_V_hand_closed_form_matches_table(d):
    for ta, tb, c in HAND_POINTS:
        e00, vv0, v0v = _E00_by_hand(d, ta, tb, c)
        assert TABLE[(d, "E_00")](ta, tb, c) == pytest.approx(e00, rel=1e-12, abs=1e-12)
        assert TABLE[(d, "V_V0")](ta, tb, c) == pytest.approx(vv0, rel=1e-12)
        assert TABLE[(d, "V_0V")](ta, tb, c) == pytest.approx(v0v, rel=1e-12)


@pytest.mark.parametrize("d", DIMS)
def test_cooling_rate_of_hand_closed_form(d):
    """zeta* = -(2/d) E_00(1, 1, (1+alpha)/2) = sqrt(2) pi^((d-1)/2) / (d Gamma(d/2)) (1 - alpha^2)."""
    for alpha in (0.5, 0.8, 0.95, 1.0):
        zeta = -2.0 / d * _E00_by_hand(d, 1.0, 1.0, (1 + alpha) / 2)[0]
        ref = math.sqrt(2) * math.pi ** ((d - 1) / 2) / (d * math.gamma(d / 2)) * (1 - alpha**2)
        assert zeta == pytest.approx(ref, rel=1e-13, abs=1e-15)


@pytest.mark.parametrize("method", ["mc", "rqmc"])
@pytest.mark.parametrize("d", DIMS)
def test_estimator_known_answer(d, method):
    """Both samplers reproduce the hand closed forms (E_00, V_V0, V_0V) and a zero integral."""
    integrands = {
        "E_00": lambda col, c: mc.named_integrand("E_00", col, c),
        "V_V0": lambda col, c: mc.named_integrand("V_V0", col, c),
        "V_0V": lambda col, c: mc.named_integrand("V_0V", col, c),
        # psi = v, W = 1 contracted with a fixed unit vector: exactly zero by g -> -g parity
        "zero": lambda col, c: (col.post(c) - col.v1)[:, 0],
    }
    for ta, tb, c in ((1.3, 0.6, 0.9), (1.0, 1.0, 1.0)):
        est = mc.estimate(d, ta, tb, c, integrands, n_samples=2**17, seed=99, method=method)
        e00, vv0, v0v = _E00_by_hand(d, ta, tb, c)
        for key, ref in (("E_00", e00), ("V_V0", vv0), ("V_0V", v0v), ("zero", 0.0)):
            assert _check(ref, est[key], rel=0.0), (key, ta, tb, c, ref, est[key].mean, est[key].se)


# ------------------------------------------------- deterministic cubature (sharp, no MC)
@pytest.mark.parametrize("d", DIMS)
def test_cubature_known_answer(d):
    for ta, tb, c in HAND_POINTS:
        cub = mc.cubature(d, ta, tb, c, ("E_00", "V_V0", "V_0V"))
        for key, ref in zip(("E_00", "V_V0", "V_0V"), _E00_by_hand(d, ta, tb, c)):
            assert cub[key] == pytest.approx(ref, rel=1e-11, abs=1e-11), key


@pytest.mark.parametrize("point", POINTS)
@pytest.mark.parametrize("d", DIMS)
def test_table_vs_cubature(d, point):
    """Every generated integral equals the quadrature value to ~1e-12 (converged to ~1e-14)."""
    cub = _cub(d, point)
    bad = {}
    for n in NAMES:
        exact = TABLE[(d, n)](*point)
        if abs(exact - cub[n]) > 1e-10 * abs(cub[n]):
            bad[n] = (exact, cub[n], exact / cub[n] - 1)
    assert not bad


# ------------------------------------------------------------- exact identities (no MC)
def _d_log(f, x, h=1e-2):
    """(d/dlam, d^2/dlam^2) of f(e^lam) at lam = ln x, 5-point stencils."""
    fm2, fm1, f0, fp1, fp2 = (f(x * math.exp(k * h)) for k in (-2, -1, 0, 1, 2))
    d1 = (fm2 - 8 * fm1 + 8 * fp1 - fp2) / (12 * h)
    d2 = (-fm2 + 16 * fm1 - 30 * f0 + 16 * fp1 - fp2) / (12 * h * h)
    return d1, d2


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("psi", ["E", "F"])
def test_sonine_weight_identity(d, psi):
    """K[psi; Son_a, 1] = (ta^2 d_ta^2 + 2 ta d_ta) K[psi; 1, 1] (= (d_lam^2 + d_lam) in lam = ln ta)."""
    base = TABLE[(d, f"{psi}_00")]
    for ta, tb, c in POINTS:
        d1, d2 = _d_log(lambda x: base(x, tb, c), ta)
        scale = abs(base(ta, tb, c)) + abs(d1) + abs(d2)
        assert abs(TABLE[(d, f"{psi}_s0")](ta, tb, c) - (d2 + d1)) < 1e-8 * scale
        d1, d2 = _d_log(lambda x: base(ta, x, c), tb)
        scale = abs(base(ta, tb, c)) + abs(d1) + abs(d2)
        assert abs(TABLE[(d, f"{psi}_0s")](ta, tb, c) - (d2 + d1)) < 1e-8 * scale


@pytest.mark.parametrize("d", DIMS)
def test_energy_momentum_identity(d):
    """Delta v1^2 = 2 v1.Delta v1 + |Delta v1|^2 and Delta v1 . g = -c (sigma.g)^2 give
    E_00 = 2 V_V0 - c (V_V0 - V_0V)."""
    for ta, tb, c in POINTS:
        vv0, v0v = TABLE[(d, "V_V0")](ta, tb, c), TABLE[(d, "V_0V")](ta, tb, c)
        assert TABLE[(d, "E_00")](ta, tb, c) == pytest.approx(2 * vv0 - c * (vv0 - v0v), rel=1e-12)


# ------------------------------------------------------------------ MC vs generated TABLE
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("point", POINTS)
@pytest.mark.parametrize("d", DIMS)
def test_table_vs_monte_carlo(d, point, name):
    est = _mc(d, point, "rqmc", N_FAST)[name]
    exact = TABLE[(d, name)](*point)
    assert _check(exact, est), (exact, est.mean, est.se)


@pytest.mark.parametrize("d", DIMS)
def test_table_vs_iid_monte_carlo(d):
    """The plain iid estimator (one point, fewer samples) agrees too."""
    point = POINTS[0]
    est = _mc(d, point, "mc", 2**19)
    bad = [n for n in NAMES if not _check(TABLE[(d, n)](*point), est[n])]
    assert not bad


# Integrals whose MC test rejects a 1% mis-scaling of c at every default point (the others
# are too noisy, or move by less than the 1e-3 slack; the cubature test catches those).
SENSITIVE = ("E_00", "F_00", "V_V0", "V_0V")


@pytest.mark.parametrize("point", POINTS)
@pytest.mark.parametrize("d", DIMS)
def test_detects_one_percent_error_in_c(d, point):
    """The comparisons above are able to fail: put c -> 1.01 c on the 'exact' side."""
    ta, tb, c = point
    est = _mc(d, point, "rqmc", N_FAST)
    rejected = {n for n in NAMES if not _check(TABLE[(d, n)](ta, tb, 1.01 * c), est[n])}
    assert set(SENSITIVE) <= rejected, sorted(set(SENSITIVE) - rejected)
    # swapping the two temperatures is caught as well
    rejected = {n for n in NAMES if not _check(TABLE[(d, n)](tb, ta, c), est[n])}
    assert len(rejected) >= 10, sorted(rejected)
    # and the cubature comparison rejects c -> (1 + 1e-6) c for every integral
    cub = _cub(d, point)
    for n in NAMES:
        assert abs(TABLE[(d, n)](ta, tb, (1 + 1e-6) * c) - cub[n]) > 1e-10 * abs(cub[n]), n


# ------------------------------------------------------------------------- slow versions
@pytest.mark.slow
@pytest.mark.parametrize("method", ["rqmc", "mc"])
@pytest.mark.parametrize("point", POINTS)
@pytest.mark.parametrize("d", DIMS)
def test_table_vs_monte_carlo_slow(d, point, method):
    est = _mc(d, point, method, N_SLOW, seed=777)
    exact = {n: TABLE[(d, n)](*point) for n in NAMES}
    bad = {n: (exact[n], est[n].mean, est[n].se) for n in NAMES if not _check(exact[n], est[n], rel=3e-4)}
    assert not bad
