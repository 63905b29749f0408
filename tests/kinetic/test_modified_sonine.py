"""The modified Sonine approximation (MSA): integrals, limits, symmetries, one-component formulas.

* the generated cumulant-linear integrals (``_msa_integrals``) against tensor-product quadrature
  (sharp, ~1e-12) and randomised quasi-Monte Carlo (independent sampler, a few 1e-3);
* all c_i = 0 gives the first Sonine values exactly (the MSA differs only through c_i);
* mechanically equivalent species reproduce the printed one-component MSA of Garzo, Santos &
  Montanero, Physica A 376, 94 (2007): nu_eta* (1 + 7 a2/16), nu_kappa* with
  (296 + 217 d - 3(160 + 11 d) alpha) a2/256, kappa*, mu* (L* = mu/T) and the self-diffusion
  coefficient (nu_D (1 + 3 a2/16)), a2 = c/2, converted to the units nu0 = n sigma^(d-1) v0;
* relabelling 1 <-> 2 and continuity into the tracer limit, for the three drivings.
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

import mc_collision as mc  # noqa: E402
from granhydro.kinetic import Mixture, homogeneous_state, transport_coefficients  # noqa: E402
from granhydro.kinetic import collision, first_sonine, modified_sonine  # noqa: E402
from granhydro.kinetic._msa_integrals import TABLE  # noqa: E402
from granhydro.kinetic.mixture import APPROXIMATION_CODES  # noqa: E402

DIMS = (2, 3)
POINTS = ((1.3, 0.6, 0.9), (0.5, 2.0, 1.3), (2.4, 0.7, 1.1))  # (ta, tb, c), ta != tb
NAMES = sorted({name for (_, name) in TABLE})
KEYS = ("D_star", "D_p_star", "D_prime_star", "eta_star", "D_dprime_star", "L_star", "lambda_star")
DRIVINGS = ("free", "gaussian", "stochastic")


# --------------------------------------------------------------- independent integrands
def _weight_parts(w: str, idx: int, col: mc.Collisions, P: mc._Pieces):
    """(tensor factor or None, scalar Sonine factor or 1) of one particle's weight."""
    d = col.d
    v, t = (col.v1, col.ta) if idx == 0 else (col.v2, col.tb)
    son = (P.son1 if idx == 0 else P.son2) if w.endswith("s") else 1.0
    letter = w[:-1] if w.endswith("s") else w
    if letter in ("", "0"):
        return None, son
    return {"V": v, "R": mc._R(v, d), "S": mc._S(t, v, d)}[letter], son


def msa_integrand(name: str, col: mc.Collisions, c: float, pieces: mc._Pieces | None = None) -> np.ndarray:
    """sum_k [psi_k(v1'') - psi_k(v1)] W_k for the three-part MSA names (psi_w1_w2)."""
    P = pieces if pieces is not None else mc._Pieces(col, c)
    psi, w1, w2 = name.split("_")
    (t1, s1), (t2, s2) = _weight_parts(w1, 0, col, P), _weight_parts(w2, 1, col, P)
    tens = t1 if t1 is not None else t2
    if psi == "V":
        y = mc._dot(P.vp - col.v1, tens)
    elif psi == "R":
        y = mc._Rdot(P.dR, tens)
    else:
        y = mc._dot(P.dS, tens)
    return y * s1 * s2


def _dispatch(name, col, c, pieces=None, _orig=mc.named_integrand):
    return msa_integrand(name, col, c, pieces) if name.count("_") == 2 else _orig(name, col, c, pieces)


@functools.lru_cache(maxsize=None)
def _cubature(d, point):
    # the integrands have degree <= 11 in the centre-of-mass velocity: 6 Gauss-Hermite nodes
    saved = mc.named_integrand
    mc.named_integrand = _dispatch
    try:
        return mc.cubature(d, *point, NAMES, n_gh=6)
    finally:
        mc.named_integrand = saved


def test_names_are_those_the_closure_needs():
    assert set(NAMES) == {"V_Vs_0", "V_V_s", "V_s_V", "V_0_Vs", "R_Rs_0", "R_R_s", "R_s_R", "R_0_Rs",
                          "S_Ss_0", "S_S_s", "S_s_S", "S_0_Ss", "S_Vs_0", "S_V_s", "S_s_V", "S_0_Vs"}
    assert set(TABLE) == {(d, n) for d in DIMS for n in NAMES}


@pytest.mark.parametrize("point", [POINTS[0], pytest.param(POINTS[1], marks=pytest.mark.slow),
                                   pytest.param(POINTS[2], marks=pytest.mark.slow)])
@pytest.mark.parametrize("d", DIMS)
def test_msa_integrals_vs_cubature(d, point):
    cub = _cubature(d, point)
    bad = {n: (TABLE[(d, n)](*point), cub[n]) for n in NAMES
           if abs(TABLE[(d, n)](*point) - cub[n]) > 1e-10 * max(abs(cub[n]), 1e-3)}
    assert not bad
    # and the comparison can fail: a 1e-6 change of c is seen in every integral
    for n in NAMES:
        assert abs(TABLE[(d, n)](point[0], point[1], (1 + 1e-6) * point[2]) - cub[n]) > 1e-10 * abs(cub[n]), n


@pytest.mark.parametrize("d", DIMS)
def test_msa_integrals_vs_quasi_monte_carlo(d):
    """An independent sampler (scrambled Sobol, batch-mean errors) agrees within 5 SE + 1 %."""
    point = POINTS[0]
    integrands = {n: functools.partial(msa_integrand, n) for n in NAMES}
    est = mc.estimate(d, *point, integrands, n_samples=2**16, n_batches=16, seed=8080 + d, method="rqmc")
    bad = {n: (TABLE[(d, n)](*point), est[n].mean, est[n].se) for n in NAMES
           if abs(TABLE[(d, n)](*point) - est[n].mean) > 5 * est[n].se + 1e-2 * abs(TABLE[(d, n)](*point))}
    assert not bad


@pytest.mark.parametrize("d", DIMS)
def test_sonine_weight_identity_for_scalar_partner(d):
    """phi_t s(t, v) = (t^2 d_t^2 + 2 t d_t) phi_t: a Sonine weight on particle 2 alone (its
    own t appears nowhere else) is that operator in tb applied to the Maxwellian integral."""
    from granhydro.kinetic._collision_integrals import TABLE as MAXW

    h = 1e-2
    for ta, tb, c in POINTS:
        for msa_name, base in (("V_V_s", "V_V0"), ("R_R_s", "R_R0"), ("S_S_s", "S_S0"), ("S_V_s", "S_V0")):
            f = [MAXW[(d, base)](ta, tb * math.exp(k * h), c) for k in (-2, -1, 0, 1, 2)]
            d1 = (f[0] - 8 * f[1] + 8 * f[3] - f[4]) / (12 * h)
            d2 = (-f[0] + 16 * f[1] - 30 * f[2] + 16 * f[3] - f[4]) / (12 * h * h)
            assert TABLE[(d, msa_name)](ta, tb, c) == pytest.approx(d1 + d2, rel=1e-7, abs=1e-9), msa_name


# ------------------------------------------------------------------ reductions and limits
def _kernel(state, approx, zero_c=False):
    m = state.mixture
    c1, c2 = (0.0 * state.c_1, 0.0 * state.c_2) if zero_c else (state.c_1, state.c_2)
    return first_sonine.transport_kernel(
        m.dim, collision.DRIVING_CODES[state.driving], APPROXIMATION_CODES[approx], m.x_1, m.mu_12, m.sigma_1,
        m.sigma_2, m.alpha_11, m.alpha_22, m.alpha_12, state.temperature_ratio, state.gamma_1, state.gamma_2,
        state.zeta_star, state.zeta_1_star, state.zeta_2_star, c1, c2, state.dgamma_dx1, state.dzeta_star_dx1,
        state.dc_1_dx1, state.dc_2_dx1)


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("drv", DRIVINGS)
def test_zero_cumulants_give_first_sonine_exactly(d, drv):
    """With c_i = 0 the MSA kernel is the first Sonine kernel, at an inelastic state."""
    st = homogeneous_state(Mixture(d, 3.0, 1.6, 0.7, 0.8, 0.6, 0.35), drv, "sonine")
    a = _kernel(st, "sonine", zero_c=True)
    b = _kernel(st, "modified_sonine", zero_c=True)
    np.testing.assert_array_equal(np.asarray(b), np.asarray(a))
    # while the true cumulants move every coefficient
    c = _kernel(st, "modified_sonine")
    assert all(abs(x / y - 1) > 1e-5 for x, y in zip(c[:7], _kernel(st, "sonine")[:7]) if abs(y) > 1e-12)


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("drv", DRIVINGS)
def test_elastic_limit_is_first_sonine(d, drv):
    m = Mixture(d, 0.3, 2.2, 1.0, 1.0, 1.0, 0.4)
    a = transport_coefficients(m, drv, "maxwellian")
    b = transport_coefficients(m, drv, "modified_sonine")
    assert abs(b.state.c_1) < 1e-12 and abs(b.state.c_2) < 1e-12  # zero up to the root solve
    for k in KEYS:
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-11, abs=1e-13), k


def _one_component_msa(d, alpha, c, K_d):
    """Garzo, Santos & Montanero (2007), modified first Sonine, free cooling, a2 = c/2.

    Their frequencies are in units of nu0' = p/eta_0; here nu0 = n sigma^(d-1) v0 (v0^2 = 4T/m),
    and nu* (here) = [4 d K_d/(d+2)] nu* (there).  Returns (zeta*, D*, eta*, kappa*, L*).
    """
    a2 = c / 2
    u = 4 * d * K_d / (d + 2)
    zeta = u * (d + 2) / (4 * d) * (1 - alpha**2) * (1 + 3 * a2 / 16)
    nu_eta = u * 3 / (4 * d) * (1 - alpha + 2 * d / 3) * (1 + alpha) * (1 + 7 * a2 / 16)
    nu_kappa = u * (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16
                                      + (296 + 217 * d - 3 * (160 + 11 * d) * alpha) * a2 / 256)
    nu_D = K_d * (1 + alpha) * (1 + 3 * a2 / 16)  # self-diffusion, Eq. (9.8) at equal species
    # D* = nu0 D/(n v0^2), eta* = nu0 eta/(rho v0^2): D = (T/m)/(nu_D - zeta/2), eta = p/(nu_eta - zeta/2)
    D = 1 / (4 * (nu_D - zeta / 2))
    eta = 1 / (4 * (nu_eta - zeta / 2))
    # kappa = lambda + L = (d-1)/d (1 + 2 a2)/(nu_kappa - 2 zeta) in kappa_0 units (GSM Eq. for kappa*),
    # mu* = 2 zeta (kappa* + (d-1) a2/(d zeta))/(2 nu_kappa - 3 zeta); converted as in the notes
    kappa = (d + 2) * (1 + 2 * a2) / (8 * (nu_kappa - 2 * zeta))
    L = (zeta * kappa + (d + 2) * 2 * a2 / 16) / (nu_kappa - 1.5 * zeta)
    return zeta, D, eta, kappa, L


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("alpha", [0.5, 0.7, 0.9, 0.95])
def test_mechanically_equivalent_is_one_component_msa(d, alpha):
    m = Mixture.create(dim=d, alpha=alpha, x_1=0.35)
    tc = transport_coefficients(m, "free", "modified_sonine")
    c = float(tc.state.c_1)
    zeta, D, eta, kappa, L = _one_component_msa(d, alpha, c, m.K_d)
    assert tc.state.zeta_star == pytest.approx(zeta, rel=1e-12)
    assert tc.D_star == pytest.approx(D, rel=1e-12)
    assert tc.eta_star == pytest.approx(eta, rel=1e-12)
    assert tc.lambda_star + tc.L_star == pytest.approx(kappa, rel=1e-11)
    assert tc.L_star == pytest.approx(L, rel=1e-11)
    for k in ("D_p_star", "D_prime_star", "D_dprime_star"):
        assert abs(getattr(tc, k)) < 1e-12
    # the check has teeth: the standard first Sonine values differ beyond round-off
    son = transport_coefficients(m, "free", "sonine")
    assert abs(son.lambda_star + son.L_star - kappa) > 1e-6 * kappa
    assert abs(son.eta_star - eta) > 1e-8 * eta


@pytest.mark.parametrize("d", DIMS)
def test_self_diffusion_closed_form(d):
    """D* = 1/[2 K_d (1+alpha)^2 (1 + 3 a2/16)]: nu_D and zeta carry the same factor."""
    for alpha in (0.6, 0.8):
        m = Mixture.create(dim=d, alpha=alpha, x_1=0.5)
        tc = transport_coefficients(m, "free", "modified_sonine")
        a2 = float(tc.state.c_1) / 2
        assert tc.D_star == pytest.approx(1 / (2 * m.K_d * (1 + alpha) ** 2 * (1 + 3 * a2 / 16)), rel=1e-12)


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("drv", DRIVINGS)
def test_relabelling(d, drv):
    m = Mixture(d, 3.0, 1.7, 0.8, 0.65, 0.9, 0.3)
    a = transport_coefficients(m, drv, "modified_sonine")
    b = transport_coefficients(m.swapped(), drv, "modified_sonine")
    for k, sign in zip(KEYS, (1, -1, -1, 1, -1, 1, 1)):
        assert getattr(b, k) == pytest.approx(sign * getattr(a, k), rel=1e-9, abs=1e-14), k
    P, Q = a.state.pairs, b.state.pairs
    assert float(modified_sonine.nu_D(Q, b.state.c_1, b.state.c_2)) == pytest.approx(
        float(modified_sonine.nu_D(P, a.state.c_1, a.state.c_2)), rel=1e-12)


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("drv", DRIVINGS)
@pytest.mark.parametrize("edge", [0.0, 1.0])
def test_tracer_limit_is_continuous(d, drv, edge):
    base = dict(dim=d, mass_ratio=5.0, size_ratio=2.0, alpha_11=0.8, alpha_22=0.9, alpha_12=0.85)
    exact = transport_coefficients(Mixture.create(x_1=edge, **base), drv, "modified_sonine")
    for eps in (1e-8, 1e-5):
        near = transport_coefficients(Mixture.create(x_1=abs(edge - eps), **base), drv, "modified_sonine")
        for k in KEYS:
            assert np.isfinite(getattr(exact, k))
            assert getattr(exact, k) == pytest.approx(getattr(near, k), rel=2e3 * eps, abs=max(1e-7, 5 * eps)), (k, eps)


def test_msa_moves_coefficients_by_a_cumulant_sized_amount():
    """At the Fig. 7 mixture (alpha = 0.9, |c| ~ 0.03) MSA and first Sonine differ by < 5 %."""
    m = Mixture(3, 4.0, 1.0, 0.9, 0.9, 0.9, 0.2)
    a = transport_coefficients(m, "free", "sonine")
    b = transport_coefficients(m, "free", "modified_sonine")
    for k in KEYS:
        assert abs(getattr(b, k) / getattr(a, k) - 1) < 0.05, k


# ------------------------------------------------------------------ property tests
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_mixtures = st.builds(
    lambda d, lmu, lw, a11, a22, a12, x: Mixture(d, 10.0**lmu, 10.0**lw, a11, a22, a12, x),
    st.sampled_from([2, 3]), st.floats(-1, 1), st.floats(-0.3, 0.5), st.floats(0.5, 1.0), st.floats(0.5, 1.0),
    st.floats(0.5, 1.0), st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, 1.0, 1e-4, 1 - 1e-4])),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_mixtures, st.sampled_from(DRIVINGS))
def test_msa_relabelling_everywhere(mix, drv):
    a = transport_coefficients(mix, drv, "modified_sonine", on_invalid="ignore")
    b = transport_coefficients(mix.swapped(), drv, "modified_sonine", on_invalid="ignore")
    if b.valid != a.valid:  # only on a breakdown boundary
        assert min(abs(float(a.lambda_star)), abs(float(a.heat_flux_margin))) < 1e-9
        return
    if not a.valid:
        return
    for k, sign in zip(KEYS, (1, -1, -1, 1, -1, 1, 1)):
        assert getattr(b, k) == pytest.approx(sign * getattr(a, k), rel=1e-7, abs=1e-9), k


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("drv", DRIVINGS)
def test_tracer_D_equals_f0_weighted_first_order_tracer_theory(d, drv):
    """Cross-implementation check (active once granhydro.kinetic.tracer_diffusion, issue 8 part 1,
    is merged): the MSA mutual D* at x1 = 0 is the order-1 tracer D with f^(0)-weighted trial
    and gas cumulant inside the collision integral (same closure, independent integrals)."""
    import granhydro.kinetic as K

    if not hasattr(K, "tracer_diffusion"):
        pytest.skip("tracer_diffusion (issue 8 part 1) not on this branch")
    for mu, w, a12, a22 in ((4.0, 1.0, 0.7, 0.7), (0.5, 1.5, 0.8, 0.6), (10.0, 2.0, 0.6, 0.9)):
        m = Mixture(d, mu, w, 0.8, a22, a12, 0.0)
        ref = K.tracer_diffusion(m, drv, order=1, gas_cumulant=True, trial_weight="reference").D
        assert transport_coefficients(m, drv, "modified_sonine").D_star == pytest.approx(float(ref), rel=1e-10)


# ---------------------------------------------- assembly check from the definitions
class _Exact:
    """Stand-in for an estimate: an exact generic integral (verified against quadrature above)."""

    def __init__(self, value):
        self.mean, self.se = float(value), 0.0


def _pair_integrals(d, ti, tk, c):
    """For a pair (particle 1 of species i at theta_i, particle 2 of species k at theta_k): the
    weighted integrals E[(psi, weight, particle carrying the Sonine factor)] the MSA needs."""
    names = {("S", "S1", 1): "S_Ss_0", ("S", "S1", 2): "S_S_s", ("S", "S2", 1): "S_s_S", ("S", "S2", 2): "S_0_Ss",
             ("S", "V1", 1): "S_Vs_0", ("S", "V1", 2): "S_V_s", ("S", "V2", 1): "S_s_V", ("S", "V2", 2): "S_0_Vs",
             ("R", "R1", 1): "R_Rs_0", ("R", "R1", 2): "R_R_s", ("R", "R2", 1): "R_s_R", ("R", "R2", 2): "R_0_Rs"}
    return {k: _Exact(TABLE[(d, n)](ti, tk, c)) for k, n in names.items()}


@pytest.mark.parametrize("d", DIMS)
def test_msa_assembly_from_definitions(d):
    """d(Gamma_ij, Omega_ij, tau_ij)/dc_m assembled here from the definitions (L_i, M_i of Eqs.
    4.n3-4.n4 with f^(0) = f_M(1 + c s/4) on the trial and the partners, normalised by N_i or
    (d-1)(d+2)n_jT_j^2, species by species), against modified_sonine (Gram part removed).
    Mechanically different species and c_1 != c_2: catches a c_1 <-> c_2 or pair mix-up that the
    one-component and relabelling tests cannot see."""
    m = Mixture(d, 3.0, 1.6, 0.7, 0.8, 0.6, 0.35)
    st = homogeneous_state(m, "free", "sonine")
    P = st.pairs
    th = {1: float(P.th1), 2: float(P.th2)}
    x = {1: float(P.x1), 2: float(P.x2)}
    mass = {1: float(P.m1), 2: float(P.m2)}
    w = {(1, 1): float(P.w11), (2, 2): float(P.w22), (1, 2): 1.0, (2, 1): 1.0}
    cc = {(1, 1): float(P.c11), (1, 2): float(P.c12), (2, 1): float(P.c21), (2, 2): float(P.c22)}
    E = {pair: _pair_integrals(d, th[pair[0]], th[pair[1]], cc[pair]) for pair in cc}
    N = {i: x[i] * d * (d + 2) / (4 * th[i]) for i in (1, 2)}

    def dK(i, k, psi, w_, mcoef):
        """d/dc_m of <psi_i|J_ik[F, G]> / (n_i n_k sigma_ik^(d-1)): s-factor 1/4 on the particles of species m."""
        e, se = 0.0, 0.0
        for s_on, species in ((1, i), (2, k)):
            if species == mcoef:
                r = E[(i, k)][(psi, w_, s_on)]
                e, se = e + 0.25 * r.mean, math.hypot(se, 0.25 * r.se)
        return e, se

    ref, err = {}, {}
    for mcoef in (1, 2):
        for i in (1, 2):
            j = 3 - i
            # heat: Gamma_ii from L_i f_i S_i, Gamma_ij from M_i f_j S_j; scaled G_ij = x_i Gamma_ij / x_j
            for name, wt in (("G", "S"), ("W", "V")):
                a = [dK(i, i, "S", wt + "1", mcoef), dK(i, i, "S", wt + "2", mcoef), dK(i, j, "S", wt + "1", mcoef)]
                diag = -(x[i] * x[i] * w[(i, i)] * (a[0][0] + a[1][0]) + x[i] * x[j] * a[2][0]) / N[i]
                sd = math.hypot(x[i] * x[i] * w[(i, i)] * math.hypot(a[0][1], a[1][1]), x[i] * x[j] * a[2][1]) / N[i]
                off, so = dK(i, j, "S", wt + "2", mcoef)
                ref[(name, i, i, mcoef)], err[(name, i, i, mcoef)] = diag, sd
                ref[(name, i, j, mcoef)] = -(x[i] * x[j] * off / N[i]) * x[i] / x[j]
                err[(name, i, j, mcoef)] = abs(x[i] * x[j] * so / N[i]) * x[i] / x[j]
            # viscosity: tau_ii, tau_ij (R_i = m_i(vv - v^2 I/d), T_j = m_j/(2 theta_j))
            norm = {k: (d - 1) * (d + 2) * x[k] * mass[k] ** 2 / (4 * th[k] ** 2) for k in (1, 2)}
            a = [dK(i, i, "R", "R1", mcoef), dK(i, i, "R", "R2", mcoef), dK(i, j, "R", "R1", mcoef)]
            ref[("t", i, i, mcoef)] = -mass[i] ** 2 * (x[i] ** 2 * w[(i, i)] * (a[0][0] + a[1][0])
                                                     + x[i] * x[j] * a[2][0]) / norm[i]
            err[("t", i, i, mcoef)] = mass[i] ** 2 * math.hypot(x[i] ** 2 * w[(i, i)] * math.hypot(a[0][1], a[1][1]),
                                                                x[i] * x[j] * a[2][1]) / norm[i]
            off, so = dK(i, j, "R", "R2", mcoef)
            ref[("t", i, j, mcoef)] = -mass[i] * mass[j] * x[i] * x[j] * off / norm[j]
            err[("t", i, j, mcoef)] = mass[i] * mass[j] * x[i] * x[j] * so / norm[j]

    # the code: linear in c, so the derivative is a difference; add back the Gram terms
    def code(c1, c2):
        h = modified_sonine.heat_matrices(P, c1, c2)
        t = modified_sonine.tau_matrix(P, c1, c2)
        return {**{("G",) + ij: float(v) for ij, v in zip(((1, 1), (1, 2), (2, 1), (2, 2)), h[:4])},
                **{("W",) + ij: float(v) for ij, v in zip(((1, 1), (1, 2), (2, 1), (2, 2)), h[4:])},
                **{("t",) + ij: float(v) for ij, v in zip(((1, 1), (1, 2), (2, 1), (2, 2)), t)}}
    base = code(0.0, 0.0)
    gs, gv = modified_sonine.gram_ss(d), modified_sonine.gram_vs(d)
    bad = {}
    for mcoef, args in ((1, (1.0, 0.0)), (2, (0.0, 1.0))):
        got = code(*args)
        for (name, i, j), v in got.items():
            deriv = v - base[(name, i, j)]
            if j == mcoef:  # undo the Gram correction of column j
                deriv += {"G": gs * base[("G", i, j)] + gv * base[("W", i, j)], "W": 0.5 * base[("G", i, j)],
                          "t": 0.5 * base[("t", i, j)]}[name]
            key = (name, i, j, mcoef)
            if abs(deriv - ref[key]) > 1e-10 * (abs(ref[key]) + 1e-3):
                bad[key] = (deriv, ref[key], err[key])
    assert not bad
