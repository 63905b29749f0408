"""Navier-Stokes transport coefficients of a dilute binary granular mixture, first Sonine order.

Constitutive equations (review Eqs. 4.3-4.5, no external forces):
    j_1 = -(m_1 m_2 n/rho) D grad x_1 - (rho/p) D_p grad p - (rho/T) D' grad T = -j_2,
    P   = p I - eta [grad u + (grad u)^T - (2/d)(div u) I],
    q   = -T^2 D'' grad x_1 - L grad p - lambda grad T      (total heat flux, Eq. 2.13).
Reduced forms (Eqs. 8.18, 8.26, 8.27):
    D* = nu0 D/(n v0^2),  D_p* = rho^2 nu0 D_p/(m_1 m_2 n^2 v0^2), D'* likewise,
    eta* = nu0 eta/(rho v0^2),  D''* = nu0 T D''/(n v0^2),  L* = nu0 L/v0^2,
    lambda* = nu0 lambda/(n v0^2).

The integral equations (4.13)-(4.16) are solved by the standard (triangular) first Sonine
truncation (Garzo & Dufty, Phys. Fluids 14, 1476 (2002); Garzo & Montanero, J. Stat. Phys.
129, 27 (2007) for d dimensions; Garzo, Montanero & Dufty, Phys. Fluids 18, 083305 (2006)):
    mass flux   A_i, B_i, C_i  ->  f_iM V                       projected on m_i V,
    momentum    D_i            ->  f_iM R_i                     projected on R_i,
    heat flux   A_i, B_i, C_i  ->  f_iM (a_i V + b_i S_i)       projected on S_i,
with a_i fixed by the mass-flux solution, and f_i^(0) -> f_iM (Maxwellian at T_i) inside
the linearised operators L_i, M_i.  Free cooling: c_zeta = zeta, F_i^(0) = 0; driven:
c_zeta = 0 and F_i^(0) from Eq. (4.16.3) (Gaussian) or (4.16.4) (stochastic).  The
``sonine`` reading changes gamma, zeta*, (d zeta*/d x_1) and the f^(0)-moment sources of the
heat flux only (see :func:`transport_coefficients`); collision frequencies stay Maxwellian.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from . import collision
from .homogeneous import HomogeneousState, homogeneous_state
from .mixture import Mixture

__all__ = ["TransportCoefficients", "TransportWarning", "transport_coefficients", "DimensionalCoefficients",
           "dimensional_coefficients"]

HEAT_MARGIN_WARN = 0.2


class TransportWarning(RuntimeWarning):
    """The first Sonine approximation is near or past a singular denominator."""


def _solve2(a11, a12, a21, a22, b1, b2):
    det = a11 * a22 - a12 * a21
    return (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det


def _eig2_min_real(a11, a12, a21, a22):
    """Smallest real part of the eigenvalues of a 2x2 matrix (vectorised)."""
    tr = 0.5 * (a11 + a22)
    disc = tr**2 - (a11 * a22 - a12 * a21)
    root = np.sqrt(np.abs(disc))
    return np.where(disc >= 0, tr - root, tr)


@dataclass(frozen=True)
class TransportCoefficients:
    """Reduced Navier-Stokes coefficients (Eqs. 8.18, 8.26, 8.27) and their diagnostics.

    ``valid`` is False where a first-Sonine denominator has reached or crossed zero (the
    numbers there are not physical); ``heat_flux_margin`` = min Re(g - g_c)/g over the
    eigenvalues g of the heat-flux frequency matrix, with g_c = 2 zeta* (free cooling),
    (3/2) zeta_i* (Gaussian thermostat) or 0 (stochastic).
    """

    state: HomogeneousState = field(repr=False)
    D_star: np.ndarray
    D_p_star: np.ndarray
    D_prime_star: np.ndarray
    eta_star: np.ndarray
    D_dprime_star: np.ndarray
    L_star: np.ndarray
    lambda_star: np.ndarray
    nu_D_star: np.ndarray
    heat_flux_margin: np.ndarray
    valid: np.ndarray

    @property
    def mixture(self) -> Mixture:
        return self.state.mixture

    def as_dict(self) -> dict:
        return {
            "D": self.D_star,
            "D_p": self.D_p_star,
            "D_prime": self.D_prime_star,
            "eta": self.eta_star,
            "D_dprime": self.D_dprime_star,
            "L": self.L_star,
            "lambda": self.lambda_star,
        }


def _invalid_message(mix: Mixture, mask: np.ndarray, what: str) -> str:
    idx = tuple(np.argwhere(mask)[0]) if np.ndim(mask) else ()
    pick = ", ".join(f"{k}={float(np.asarray(v)[idx]):.6g}" for k, v in mix.as_dict().items() if k != "dim")
    n = int(np.count_nonzero(mask))
    return f"first Sonine approximation {what} at {n} point(s), e.g. dim={mix.dim}, {pick}"


def transport_coefficients(
    mixture: Mixture | HomogeneousState,
    driving: str = "free",
    approximation: str = "maxwellian",
    on_invalid: str = "warn",
) -> TransportCoefficients:
    """First Sonine Navier-Stokes coefficients, vectorised over the mixture's arrays.

    ``mixture`` may also be a precomputed :class:`HomogeneousState` (then ``driving`` and
    ``approximation`` are taken from it).  ``on_invalid``: "warn" (TransportWarning naming
    the parameters, mask in ``valid``), "raise" (ArithmeticError) or "ignore".

    Where c_i enter (``approximation="sonine"``): gamma, zeta*, (d zeta*/dx_1)_{p,T} and the
    heat-flux sources s^A_i = -d ln gamma_i/dx_1 - (c_i/2) d ln(x_i gamma_i^2)/dx_1 - (1/2)
    dc_i/dx_1, s^B_i = -c_i/(2p), s^C_i = -(1 + c_i/2)/T (projections of Eqs. 4.17-4.19 on
    S_i).  The mass-flux and viscosity sources do not depend on c_i.
    """
    state = mixture if isinstance(mixture, HomogeneousState) else homogeneous_state(mixture, driving, approximation)
    mix, drv = state.mixture, state.driving
    P = state.pairs
    d = mix.dim
    x1, x2 = mix.x_1, mix.x_2
    m1, m2 = mix.mu_12, mix.mu_21
    rho = mix.mass_density
    T = 0.5 * m1 * m2  # reduced units: n = v0 = 1, m_1 + m_2 = 1
    p = T
    g, g1, g2 = state.temperature_ratio, state.gamma_1, state.gamma_2
    T1, T2 = g1 * T, g2 * T
    zeta = state.zeta_star
    zi = (state.zeta_1_star, state.zeta_2_star)
    free, gauss = drv == "free", drv == "gaussian"
    cz = zeta if free else 0.0 * zeta  # c_zeta^(0)
    dcz = state.dzeta_star_dx1 if free else 0.0 * zeta
    tV = 0.5 * zeta if gauss else 0.0 * zeta

    with np.errstate(divide="ignore", invalid="ignore"):
        # ---- mass flux: Eqs. (4.13)-(4.15) projected on m_1 V ----
        nu = collision.nu_D(P)
        gp = state.dgamma_dx1
        den = x1 * g + x2
        dx1g1 = (g + x1 * x2 * gp) / den**2  # d(x_1 gamma_1)/dx_1
        XB, XC = _solve2(nu - 1.5 * cz - tV, -(T / p) * cz, (p / (2 * T)) * cz, nu - tV,
                         -(x1 / p) * (T1 - m1 * p / rho), 0.0 * nu)
        XA = (-p * dx1g1 + dcz * (p * XB + T * XC)) / (nu - 0.5 * cz - tV)
        D = -rho * XA / (m1 * m2)
        D_p = -rho * p * XB / (m1 * m2)
        D_prime = -rho * T * XC / (m1 * m2)

        # ---- shear viscosity: Eq. (4.16) projected on R_i ----
        tau = collision.tau_matrix(P)
        t_eta = zi if gauss else (0.0, 0.0)
        rhs = [x1 * g1 * m1 * m2 / (2 * rho), x2 * g2 * m1 * m2 / (2 * rho)]
        e1, e2 = _solve2(tau[0][0] - 0.5 * cz - t_eta[0], tau[0][1], tau[1][0], tau[1][1] - 0.5 * cz - t_eta[1],
                         rhs[0], rhs[1])
        eta = e1 + e2

        # ---- heat flux: projections on S_i, scaled unknowns beta_i = x_i b_i ----
        G, W = collision.heat_matrices(P)
        ta, tb = (zi, (1.5 * zi[0], 1.5 * zi[1])) if gauss else ((zi, (0.0, 0.0)) if drv == "stochastic"
                                                                  else ((0.0, 0.0), (0.0, 0.0)))
        Ts = (T1, T2)
        xs = (x1, x2)
        alpha = {X: (XX / T1, -XX / T2) for X, XX in (("A", XA), ("B", XB), ("C", XC))}  # x_i a_i
        c = (state.c_1, state.c_2)
        dlng2 = -(g - 1.0 + x1 * gp) / den
        dlng = (gp / g + dlng2, dlng2)
        dc = (state.dc_1_dx1, state.dc_2_dx1)
        dxi = (1.0, -1.0)
        src = {
            "A": [-xs[i] * dlng[i] - 0.5 * c[i] * (dxi[i] + 2 * xs[i] * dlng[i]) - 0.5 * xs[i] * dc[i] for i in (0, 1)],
            "B": [-xs[i] * c[i] / (2 * p) for i in (0, 1)],
            "C": [-xs[i] * (1.0 + 0.5 * c[i]) / T for i in (0, 1)],
        }

        def rhs_of(X):
            a = alpha[X]
            return [src[X][i] - (W[i][0] * a[0] + W[i][1] * a[1]) + (cz + ta[i]) * a[i] for i in (0, 1)]

        # B and C jointly (coupled through c_zeta in free cooling): 4x4 system
        rB, rC = rhs_of("B"), rhs_of("C")
        shape = np.broadcast(x1, zeta, G[0][0]).shape
        Mat = np.zeros(shape + (4, 4))
        vec = np.zeros(shape + (4,))
        for i in (0, 1):
            for j in (0, 1):
                Mat[..., i, j] = G[i][j]
                Mat[..., 2 + i, 2 + j] = G[i][j]
            Mat[..., i, i] -= 2.5 * cz + tb[i]
            Mat[..., 2 + i, 2 + i] -= cz + tb[i]
            Mat[..., i, 2 + i] = -(T / p) * cz  # K^B = (T zeta/p) b^C, moved left
            Mat[..., 2 + i, i] = (p / (2 * T)) * cz  # K^C = -(p zeta/2T) b^B, moved left
            vec[..., i] = rB[i]
            vec[..., 2 + i] = rC[i]
        bad_mat = ~np.isfinite(Mat).all(axis=(-1, -2)) | ~np.isfinite(vec).all(axis=-1)
        Mat[bad_mat] = np.eye(4)
        sol = np.linalg.solve(Mat, vec[..., None])[..., 0]
        sol[bad_mat] = np.nan
        bB = (sol[..., 0], sol[..., 1])
        bC = (sol[..., 2], sol[..., 3])
        rA = rhs_of("A")
        rA = [rA[i] + dcz * (p * bB[i] + T * bC[i]) for i in (0, 1)]
        bA = _solve2(G[0][0] - 1.5 * cz - tb[0], G[0][1], G[1][0], G[1][1] - 1.5 * cz - tb[1], rA[0], rA[1])

        def Q(a, b):  # Q^X = sum_i (d+2) n_i T_i^2 (a_i + b_i)/(2 m_i)
            return sum((d + 2) * Ts[i] ** 2 * (a[i] + b[i]) / (2 * (m1, m2)[i]) for i in (0, 1))

        D_dprime = -Q(alpha["A"], bA) / T  # -T^2 D'' = Q^A, D''* = T D''
        L = -Q(alpha["B"], bB)
        lam = -Q(alpha["C"], bC)

        # ---- diagnostics: first-Sonine denominators (scheme notes Sec. 6) ----
        gc = (2.0 * zeta, 2.0 * zeta) if free else (tb if gauss else (0.0, 0.0))
        gmin = _eig2_min_real(G[0][0] - gc[0], G[0][1], G[1][0], G[1][1] - gc[1])
        gscale = _eig2_min_real(G[0][0], G[0][1], G[1][0], G[1][1])
        margin = gmin / np.abs(gscale)
        vmin = _eig2_min_real(tau[0][0] - 0.5 * cz - t_eta[0], tau[0][1], tau[1][0], tau[1][1] - 0.5 * cz - t_eta[1])
        mass_ok = (nu - (zeta if free else 0.0) > 0) & (nu - 0.5 * cz - tV > 0)
        finite = np.isfinite(D) & np.isfinite(D_p) & np.isfinite(eta) & np.isfinite(lam) & np.isfinite(L) \
            & np.isfinite(D_dprime)
        valid = (margin > 0) & (vmin > 0) & mass_ok & finite & (D > 0) & (eta > 0) & (lam > 0) & (lam + L > 0)

    shape = mix.shape

    def arr(a):
        return np.broadcast_to(np.asarray(a, dtype=float), shape).copy()

    tc = TransportCoefficients(
        state=state, D_star=arr(D), D_p_star=arr(D_p), D_prime_star=arr(D_prime), eta_star=arr(eta),
        D_dprime_star=arr(D_dprime), L_star=arr(L), lambda_star=arr(lam), nu_D_star=arr(nu),
        heat_flux_margin=arr(margin), valid=arr(valid).astype(bool),
    )
    if on_invalid != "ignore":
        invalid = ~tc.valid
        if invalid.any():
            msg = _invalid_message(mix, invalid, "breaks down (a collision frequency minus its zeta* shift "
                                   "reached zero, or a coefficient lost its sign)")
            if on_invalid == "raise":
                raise ArithmeticError(msg)
            warnings.warn(msg, TransportWarning, stacklevel=2)
        near = tc.valid & (tc.heat_flux_margin < HEAT_MARGIN_WARN)
        if near.any():
            warnings.warn(_invalid_message(mix, near, f"is near its heat-flux singularity (margin < "
                                           f"{HEAT_MARGIN_WARN})"), TransportWarning, stacklevel=2)
    return tc


@dataclass(frozen=True)
class DimensionalCoefficients:
    """Dimensional coefficients of Eqs. (4.3)-(4.5) at local fields, plus the cooling rate."""

    D: np.ndarray
    D_p: np.ndarray
    D_prime: np.ndarray
    eta: np.ndarray
    D_dprime: np.ndarray
    L: np.ndarray
    lambda_: np.ndarray
    zeta: np.ndarray
    nu_0: np.ndarray


def dimensional_coefficients(
    dim: int, m_1, m_2, sigma_1, sigma_2, alpha_11, alpha_22, alpha_12, n_1, n_2, T,
    driving: str = "free", approximation: str = "maxwellian", on_invalid: str = "warn",
) -> DimensionalCoefficients:
    """Coefficients at local fields (n_1, n_2, T) in the user's units (m, sigma, T consistent).

    Inverts Eqs. (8.18), (8.26), (8.27) with local v0 = [2T(m_1+m_2)/(m_1 m_2)]^(1/2) and
    nu0 = n sigma_12^(d-1) v0; for fields given as (x_1, p, T) use n = p/T, n_1 = x_1 n.
    """
    n_1, n_2, T = (np.asarray(a, dtype=float) for a in (n_1, n_2, T))
    n = n_1 + n_2
    mix = Mixture(dim, np.asarray(m_1, float) / np.asarray(m_2, float), np.asarray(sigma_1, float) /
                  np.asarray(sigma_2, float), alpha_11, alpha_22, alpha_12, n_1 / n)
    tc = transport_coefficients(mix, driving, approximation, on_invalid)
    m_1, m_2 = np.asarray(m_1, float), np.asarray(m_2, float)
    rho = m_1 * n_1 + m_2 * n_2
    v0sq = 2.0 * T * (m_1 + m_2) / (m_1 * m_2)
    s12 = 0.5 * (np.asarray(sigma_1, float) + np.asarray(sigma_2, float))
    nu0 = n * s12 ** (dim - 1) * np.sqrt(v0sq)
    return DimensionalCoefficients(
        D=tc.D_star * n * v0sq / nu0,
        D_p=tc.D_p_star * m_1 * m_2 * n**2 * v0sq / (rho**2 * nu0),
        D_prime=tc.D_prime_star * m_1 * m_2 * n**2 * v0sq / (rho**2 * nu0),
        eta=tc.eta_star * rho * v0sq / nu0,
        D_dprime=tc.D_dprime_star * n * v0sq / (nu0 * T),
        L=tc.L_star * v0sq / nu0,
        lambda_=tc.lambda_star * n * v0sq / nu0,
        zeta=tc.state.zeta_star * nu0,
        nu_0=nu0,
    )
