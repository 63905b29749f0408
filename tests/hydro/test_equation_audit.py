"""The 2D box equations against an independent transcription of the review, term by term (issue 14).

The reference below is written from the review alone, in DIMENSIONAL variables (n_1, n_2, u, T in
units with m_2 = 1, sigma_2 = 1, an arbitrary n_H and T_H), and knows nothing of the scaled rows of
the box:

* balance equations (2.9)-(2.11) (no forces, xi = 0):
  d_t n_i = -div(n_i u) - div(j_i)/m_i,   d_t u = -(u.grad) u - div(P)/rho,
  d_t T = -u.grad T + (T/n) sum_i div(j_i)/m_i - (2/(d n)) (div q + P:grad u) - zeta T;
* fluxes (4.3)-(4.5): j_1 = -(m_1 m_2 n/rho) D grad x_1 - (rho/p) D_p grad p - (rho/T) D' grad T = -j_2,
  P = p I - eta (grad u + grad u^T - (2/d) div u I),  q = -T^2 D'' grad x_1 - L grad p - lambda grad T
  (q the total heat flux of Eq. 2.13, so no separate enthalpy term), p = n T;
* every coefficient at the LOCAL state: the reduced values of the kinetic core at the local x_1
  (not the box's spline table) turned dimensional by inverting Eqs. (8.18), (8.26), (8.27) with the
  local v0 = [2T(m_1+m_2)/(m_1 m_2)]^(1/2) and nu0 = n sigma_12^(d-1) v0; zeta = zeta*(x_1) nu0;
* derivatives by 8th-order central differences on the grid (not Fourier, not finite volumes);
* the change to the box variables of Eq. (8.13): tau = int nu0H dt, s = r nu0H/v0H, n~_i = n_i/n_H,
  w = u/v0H, T~ = T/T_H, g = rho~ w, with dT_H/dt = -zeta_H T_H, dv0H/dt = -(zeta_H/2) v0H.

It is compared with every discretization's numpy rate (finite volumes: second order, checked by the
error ratio between two grids; Fourier: to ~1e-8) and with the compiled finite-volume kernel, on a
smooth random trigonometric field with 30 % density and temperature contrasts, for the review's Fig. 7
mixture (d = 3), a d = 2 mixture, and equal elastic species.  Each term of the reference can be scaled
(``scale``): the last test checks that changing any one term by 5 % moves the reference away from the
box by far more than the agreement, so the comparison fails if a term is dropped or mis-scaled.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pde")

from granhydro.hydro.boxes import box_parameters_2d  # noqa: E402
from granhydro.hydro.finite_volume.equations_2d import rhs_numpy_2d  # noqa: E402
from granhydro.hydro.spectral.equations import rhs_numpy as rhs_spectral  # noqa: E402
from granhydro.hydro.spectral.equations_log import rate_chain_rule, rhs_log_numpy, to_log  # noqa: E402
from granhydro.kinetic import Mixture, transport_coefficients  # noqa: E402

TERMS = ("advection", "pressure", "D", "D_p", "D_prime", "eta", "D_dprime", "L", "lambda", "work", "heating",
         "species_T", "cooling")

MIXTURES = {  # (dim, m1/m2, sigma1/sigma2, alpha, x_1H)
    "fig7": (3, 4.0, 1.0, 0.9, 0.2),
    "disks": (2, 0.5, 1.6, 0.8, 0.6),
    "equal_elastic": (3, 1.0, 1.0, 1.0, 0.3),
}
L_BOX = 20.0  # scaled box side [HCS mean free paths]


def _d8(a, h, axis):
    """8th-order central first derivative, periodic."""
    c = (4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0)
    return sum(ck * (np.roll(a, -k - 1, axis) - np.roll(a, k + 1, axis)) for k, ck in enumerate(c)) / h


def scaled_field(N: int, x_1H: float, seed: int = 3):
    """Smooth random fields on the N^2 box grid: n~, x_1, w_x, w_y, T~ (modes |m_x|, |m_y| <= 1)."""
    rng = np.random.default_rng(seed)
    s = (np.arange(N) + 0.5) * L_BOX / N
    SX, SY = np.meshgrid(s, s, indexing="ij")
    k = 2.0 * np.pi / L_BOX

    def f():
        out = np.zeros_like(SX)
        for mx, my in ((1, 0), (0, 1), (1, 1), (1, -1)):
            out += rng.uniform(0.4, 1.0) * np.cos(k * (mx * SX + my * SY) + rng.uniform(0, 2 * np.pi))
        return out / 2.5

    dx1 = 0.25 * min(x_1H, 1.0 - x_1H)
    return 1.0 + 0.3 * f(), x_1H + dx1 * f(), 0.25 * f(), 0.25 * f(), 1.0 + 0.3 * f()


def reference_rate(mixture: tuple, fields, N: int, scale: dict | None = None) -> np.ndarray:
    """d y/d tau of the box rows (n~1, n~2, g_x, g_y, T~) from the dimensional review equations (module doc)."""
    sc = {t: 1.0 for t in TERMS}
    sc.update(scale or {})
    dim, mu, w, alpha, x_1H = mixture
    m1, m2, s1, s2 = mu, 1.0, w, 1.0
    s12 = 0.5 * (s1 + s2)
    n_H, T_H = 0.37, 2.3  # arbitrary units: the scaled rates must not depend on them
    v0H = np.sqrt(2.0 * T_H * (m1 + m2) / (m1 * m2))
    nu0H = n_H * s12 ** (dim - 1) * v0H
    ell = v0H / nu0H
    h = ell * L_BOX / N
    nt, x1, wx, wy, Tt = fields
    n, T = n_H * nt, T_H * Tt
    n1, n2 = x1 * n, (1.0 - x1) * n
    u = [v0H * wx, v0H * wy]
    rho, p = m1 * n1 + m2 * n2, n * T

    tc = transport_coefficients(Mixture.create(dim, mu, w, alpha, x1), "free", "maxwellian", on_invalid="ignore")
    zeta_H = float(transport_coefficients(Mixture.create(dim, mu, w, alpha, x_1H), "free", "maxwellian",
                                          on_invalid="ignore").state.zeta_star) * nu0H
    v0sq = 2.0 * T * (m1 + m2) / (m1 * m2)
    nu0 = n * s12 ** (dim - 1) * np.sqrt(v0sq)
    D = tc.D_star * n * v0sq / nu0  # Eq. (8.26) at the local state
    Dp = tc.D_p_star * m1 * m2 * n**2 * v0sq / (rho**2 * nu0)
    Dq = tc.D_prime_star * m1 * m2 * n**2 * v0sq / (rho**2 * nu0)
    eta = tc.eta_star * rho * v0sq / nu0  # Eq. (8.18)
    Ddd = tc.D_dprime_star * n * v0sq / (nu0 * T)  # Eq. (8.27)
    Lc = tc.L_star * v0sq / nu0
    lam = tc.lambda_star * n * v0sq / nu0
    zeta = tc.state.zeta_star * nu0

    def grad(a):
        return [_d8(a, h, 0), _d8(a, h, 1)]

    def div(v):
        return _d8(v[0], h, 0) + _d8(v[1], h, 1)

    gx1, gp, gT = grad(x1), grad(p), grad(T)
    du = [[_d8(u[c], h, a) for c in (0, 1)] for a in (0, 1)]  # du[a][c] = d_a u_c
    divu = du[0][0] + du[1][1]
    j1 = [-(sc["D"] * m1 * m2 * n / rho * D * gx1[a] + sc["D_p"] * rho / p * Dp * gp[a]
            + sc["D_prime"] * rho / T * Dq * gT[a]) for a in (0, 1)]  # Eq. (4.3)
    j2 = [-j1[a] for a in (0, 1)]
    visc = [[sc["eta"] * eta * (du[a][c] + du[c][a] - (2.0 / dim) * (a == c) * divu) for c in (0, 1)] for a in (0, 1)]
    P = [[sc["pressure"] * p * (a == c) - visc[a][c] for c in (0, 1)] for a in (0, 1)]  # Eq. (4.4)
    q = [-(sc["D_dprime"] * T**2 * Ddd * gx1[a] + sc["L"] * Lc * gp[a] + sc["lambda"] * lam * gT[a])
         for a in (0, 1)]  # Eq. (4.5)
    # P:grad u = p div u - viscous heating (split so that each can be scaled)
    work = sc["work"] * p * divu - sc["heating"] * sum(visc[a][c] * du[a][c] for a in (0, 1) for c in (0, 1))

    def adv(a):
        return sc["advection"] * (u[0] * _d8(a, h, 0) + u[1] * _d8(a, h, 1))

    # Eq. (2.9), D_t n_i + n_i div u = d_t n_i + div(n_i u)
    dn1 = -(adv(n1) + sc["advection"] * n1 * divu) - div(j1) / m1
    dn2 = -(adv(n2) + sc["advection"] * n2 * divu) - div(j2) / m2
    divP = [_d8(P[0][c], h, 0) + _d8(P[1][c], h, 1) for c in (0, 1)]
    du_t = [-adv(u[c]) - divP[c] / rho for c in (0, 1)]  # Eq. (2.10)
    dT = (-adv(T) + sc["species_T"] * (T / n) * (div(j1) / m1 + div(j2) / m2)
          - 2.0 / (dim * n) * (div(q) + work) - sc["cooling"] * zeta * T)  # Eq. (2.11)
    drho = m1 * dn1 + m2 * dn2
    # to the box rows: masses in units of m1 + m2 (Eq. 8.13 scaling), g = rho~ w
    M = m1 + m2
    out = np.empty((5,) + nt.shape)
    out[0], out[1] = dn1 / (n_H * nu0H), dn2 / (n_H * nu0H)
    for c in (0, 1):
        dmom = rho * du_t[c] + u[c] * drho  # d_t (rho u_c)
        g = rho * u[c] / (n_H * M * v0H)
        out[2 + c] = dmom / (n_H * M * v0H * nu0H) + 0.5 * (zeta_H / nu0H) * g
    out[4] = dT / (T_H * nu0H) + (zeta_H / nu0H) * Tt
    return out


def box_state(mixture: tuple, fields) -> tuple[np.ndarray, object]:
    """The box rows of ``fields`` and the box parameters (flux "central")."""
    dim, mu, w, alpha, x_1H = mixture
    nt, x1, wx, wy, Tt = fields
    N = nt.shape[0]
    bp = box_parameters_2d(Mixture.create(dim, mu, w, alpha, x_1H), L_BOX / N, L_BOX / N)
    m1, m2 = bp.params[2], bp.params[3]
    n1, n2 = x1 * nt, (1.0 - x1) * nt
    rho = m1 * n1 + m2 * n2
    return np.array([n1, n2, rho * wx, rho * wy, Tt]), bp


def _err(a, ref):
    """Max over rows of max|a - ref| / max|ref| (a row that vanishes identically is skipped)."""
    e = [np.max(np.abs(a[r] - ref[r])) / np.max(np.abs(ref[r])) for r in range(5) if np.max(np.abs(ref[r])) > 1e-12]
    return max(e)


@pytest.mark.parametrize("name", list(MIXTURES))
def test_spectral_rates_equal_the_review_transcription(name):
    """Both Fourier forms (conservative rows and log rows) equal the independent transcription to
    1e-7 (the limit of the 8th-order differences and the spline table on this smooth field).  Measured at
    96^2: 8.7e-11 / 6.8e-10 (fig7, conservative / log), 4.1e-11 / 1.4e-10 (disks), 1.2e-11 / 3.3e-11
    (equal elastic)."""
    mix = MIXTURES[name]
    N = 96
    fields = scaled_field(N, mix[4])
    ref = reference_rate(mix, fields, N)
    y, bp = box_state(mix, fields)
    assert _err(rhs_spectral(y, bp), ref) < 1e-7
    z = to_log(y, bp.params[2], bp.params[3])
    zr = rate_chain_rule(y, ref, bp.params[2], bp.params[3])
    assert _err(rhs_log_numpy(z, bp), zr) < 1e-7


@pytest.mark.parametrize("name", ["fig7", "disks"])
def test_finite_volume_rate_converges_to_the_review_transcription(name):
    """The finite-volume rate (numpy and compiled, central flux) converges to the transcription at
    second order: a dropped or mis-scaled term would leave an O(1) error that does not shrink.  Measured
    (fig7): 5.7e-3, 1.43e-3, 3.6e-4 at 48^2, 96^2, 192^2 (ratio 4.00); disks 5.1e-3, 1.27e-3, 3.2e-4."""
    mix = MIXTURES[name]
    errs = []
    for N in (48, 96):
        fields = scaled_field(N, mix[4])
        ref = reference_rate(mix, fields, N)
        y, bp = box_state(mix, fields)
        r = rhs_numpy_2d(y, bp)
        errs.append(_err(r, ref))
        if N == 96:
            from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d

            rc = rhs_hcs_2d(np.ascontiguousarray(y), bp.params, np.ascontiguousarray(bp.table.coefficients))
            assert np.max(np.abs(rc - r)) < 1e-10 * np.max(np.abs(r))
    ratio = errs[0] / errs[1]
    assert 3.3 < ratio < 4.7, (errs, ratio)
    assert errs[1] < 2e-2


@pytest.mark.parametrize("name", ["fig7", "disks", "equal_elastic"])
def test_every_term_is_seen_by_the_comparison(name):
    """Changing any one term of the reference by 5 % moves it from the spectral box rate by > 100x the
    agreement above (terms that vanish for the mixture -- D_p, D', D'', L, zeta and the T-row species
    term for equal elastic species -- are reported, and must then vanish: their change moves nothing)."""
    mix = MIXTURES[name]
    N = 64
    fields = scaled_field(N, mix[4])
    y, bp = box_state(mix, fields)
    box = rhs_spectral(y, bp)
    base = reference_rate(mix, fields, N)
    agreement = _err(box, base)
    assert agreement < 1e-7
    vanishing = []
    for term in TERMS:
        moved = _err(box, reference_rate(mix, fields, N, {term: 1.05}))
        if moved < 100 * max(agreement, 1e-12):
            vanishing.append(term)
    expected = {"equal_elastic": {"D_p", "D_prime", "D_dprime", "L", "species_T", "cooling"}}.get(name, set())
    assert set(vanishing) == expected, vanishing


@pytest.mark.parametrize("alpha, closed_form", [(0.9, 0.12269938650306743), (0.7, 0.35502958579881655)])
def test_pressure_heat_coefficient_of_equal_species_is_the_one_component_one(alpha, closed_form):
    """Sign and size of L* (the grad p heat-flux coefficient of Eq. 4.5): for mechanically equivalent
    species q = -lambda grad T - L grad p = -kappa grad T - mu grad n with kappa = lambda + n L, mu = T L, so
    L*/(lambda* + L*) = n mu/(T kappa) must be the one-component first-Sonine ratio mu*/kappa*, with
    zeta* = (d+2)(1 - alpha^2)/(4d), nu_kappa* = (1+alpha)/d [(d-1)/2 + 3(d+8)(1-alpha)/16],
    kappa* = 2(d-1)/(d+2)/(nu_kappa* - 2 zeta*), mu* = 2 zeta* kappa*/(2 nu_kappa* - 3 zeta*) (d = 3;
    values in the parametrisation, evaluated by hand from these forms).  Positive: heat flows down the
    density gradient."""
    d = 3
    z = (d + 2) * (1 - alpha**2) / (4 * d)
    nk = (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16)
    k = 2 * (d - 1) / (d + 2) / (nk - 2 * z)
    assert abs(2 * z * k / (2 * nk - 3 * z) / k - closed_form) < 1e-12
    for x1 in (0.2, 0.7):
        tc = transport_coefficients(Mixture.create(3, 1.0, 1.0, alpha, x1))
        L, lam = float(tc.L_star), float(tc.lambda_star)
        assert L > 0 and abs(L / (lam + L) - closed_form) < 1e-10
        assert abs(float(tc.D_dprime_star)) < 1e-12  # no Dufour effect between identical species
