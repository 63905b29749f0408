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
``modified_sonine`` also replaces the collision frequencies by their f^(0)-weighted forms.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from . import first_sonine
from .collision import DRIVING_CODES
from .homogeneous import HomogeneousState, homogeneous_state
from .mixture import APPROXIMATION_CODES, Mixture, ParameterError

__all__ = ["TransportCoefficients", "TransportWarning", "transport_coefficients", "valid_composition_range",
           "DimensionalCoefficients",
           "dimensional_coefficients"]

HEAT_MARGIN_WARN = 0.2
PURE_X = 1e-12
CUMULANT_LIMIT = 0.5  # one-component |c| < 0.4 for every alpha; larger values mean the O(c) theory fails


class TransportWarning(RuntimeWarning):
    """The first Sonine approximation is near or past a singular denominator."""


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
    backend: str = "numpy",
) -> TransportCoefficients:
    """First Sonine Navier-Stokes coefficients, vectorised over the mixture's arrays.

    ``backend="numba"`` evaluates the same formulas compiled per point (see
    :mod:`granhydro.kinetic.fast`; needs numba; for large parameter sweeps).

    ``mixture`` may also be a precomputed :class:`HomogeneousState` (then ``driving`` and
    ``approximation`` are taken from it).  ``on_invalid``: "warn" (TransportWarning naming
    the parameters, mask in ``valid``), "raise" (ArithmeticError) or "ignore".

    Where c_i enter (``approximation="sonine"``): gamma, zeta*, (d zeta*/dx_1)_{p,T} and the
    heat-flux sources s^A_i = -d ln gamma_i/dx_1 - (c_i/2) d ln(x_i gamma_i^2)/dx_1 - (1/2)
    dc_i/dx_1, s^B_i = -c_i/(2p), s^C_i = -(1 + c_i/2)/T (projections of Eqs. 4.17-4.19 on
    S_i).  The mass-flux and viscosity sources do not depend on c_i.

    ``approximation="modified_sonine"`` (Garzo, Vega Reyes & Montanero, J. Fluid Mech. 623, 387
    (2009); Garzo, Santos & Montanero, Physica A 376, 94 (2007) for one component): the same state
    and sources as ``"sonine"``, and in addition the collision frequencies nu_D, tau_ij, Gamma_ij,
    Omega_ij with f_i^(0)-weighted trial functions and f_j^(0) collision partners, linear in c_i
    (:mod:`granhydro.kinetic.modified_sonine`).  All three drivings; same validity flags.
    """
    if backend == "numba" and not isinstance(mixture, HomogeneousState):
        return _numba_path(mixture, driving, approximation, on_invalid)
    if backend not in ("numpy", "numba"):
        raise ValueError(f"backend must be 'numpy' or 'numba', got {backend!r}")
    state = mixture if isinstance(mixture, HomogeneousState) else homogeneous_state(mixture, driving, approximation)
    mix = state.mixture
    with np.errstate(divide="ignore", invalid="ignore"):
        out = first_sonine.transport_kernel(
            mix.dim, DRIVING_CODES[state.driving], APPROXIMATION_CODES[state.approximation], mix.x_1, mix.mu_12,
            mix.sigma_1, mix.sigma_2, mix.alpha_11, mix.alpha_22, mix.alpha_12, state.temperature_ratio,
            state.gamma_1, state.gamma_2, state.zeta_star, state.zeta_1_star, state.zeta_2_star, state.c_1,
            state.c_2, state.dgamma_dx1, state.dzeta_star_dx1, state.dc_1_dx1, state.dc_2_dx1)
        return _finish(state, out, on_invalid)


def _numba_path(mix: Mixture, driving: str, approximation: str, on_invalid: str) -> TransportCoefficients:
    from . import fast
    from .homogeneous import RootError, _check_options

    _check_options(driving, approximation)
    out = np.moveaxis(fast.evaluate(mix, DRIVING_CODES[driving], APPROXIMATION_CODES[approximation]), -1, 0)
    if np.isnan(out[0]).any():
        bad = np.isnan(out[0])
        raise RootError(_invalid_message(mix, bad, "has no temperature ratio (|ln T1/T2| < 64)"))
    names = ("temperature_ratio", "gamma_1", "gamma_2", "zeta_star", "zeta_1_star", "zeta_2_star", "c_1", "c_2",
             "dgamma_dx1", "dzeta_star_dx1", "dc_1_dx1", "dc_2_dx1")
    state = HomogeneousState(mixture=mix, driving=driving, approximation=approximation,
                             **{k: out[i] for i, k in enumerate(names)})
    return _finish(state, tuple(out[12:]), on_invalid)


def _finish(state: HomogeneousState, out, on_invalid: str) -> TransportCoefficients:
    """Package kernel output, judge validity, and warn or raise as asked."""
    mix = state.mixture
    D, D_p, D_prime, eta, D_dprime, L, lam, nu, margin, vmin, mass = out
    zeta = state.zeta_star
    # D_p and D' (and the a-terms of the heat flux) vanish identically for a pure species (and are
    # O(x_i) in the tracer limit), so there only D's own denominator nu_D - c_zeta/2 - t_V must
    # stay positive.  "Pure" means min(x_1, x_2) < PURE_X (symmetric under relabelling).
    pure = np.minimum(mix.x_1, mix.x_2) < PURE_X
    d_only = nu - (0.5 * zeta if state.driving in ("free", "gaussian") else 0.0 * zeta)
    mass_ok = np.where(pure, d_only > 0, mass > 0)
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(D) & np.isfinite(D_p) & np.isfinite(eta) & np.isfinite(lam) & np.isfinite(L) \
            & np.isfinite(D_dprime)
        checks = {
            "mass-flux denominator (nu_D* - zeta* in free cooling, nu_D* - zeta*/2 Gaussian) <= 0": ~mass_ok,
            "heat-flux frequency matrix minus its zeta* shift not positive (margin <= 0)": ~(margin > 0),
            "viscosity frequency matrix minus its zeta* shift not positive": ~(vmin > 0),
            "non-finite coefficient": ~finite,
            "negative D*, eta*, lambda* or lambda* + L*": finite & ~((D > 0) & (eta > 0) & (lam > 0) & (lam + L > 0)),
            f"cumulant |c_i| > {CUMULANT_LIMIT} (linearised Sonine reference state unreliable)":
                (np.abs(state.c_1) > CUMULANT_LIMIT) | (np.abs(state.c_2) > CUMULANT_LIMIT),
        }
    valid = ~np.logical_or.reduce([np.asarray(v) for v in checks.values()])
    reasons = [k for k, v in checks.items() if np.any(v)]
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
            msg = _invalid_message(mix, invalid, "breaks down (" + "; ".join(reasons) + ")")
            if on_invalid == "raise":
                raise ArithmeticError(msg)
            warnings.warn(msg, TransportWarning, stacklevel=3)
        near = tc.valid & (tc.heat_flux_margin < HEAT_MARGIN_WARN)
        if near.any():
            warnings.warn(_invalid_message(mix, near, f"is near its heat-flux singularity (margin < "
                                           f"{HEAT_MARGIN_WARN})"), TransportWarning, stacklevel=3)
    return tc


def valid_composition_range(mixture: Mixture, driving: str = "free", approximation: str = "maxwellian",
                            n_points: int = 2001, tol: float = 1e-10) -> tuple[float, float]:
    """The closed interval [lo, hi] of mole fractions x_1 around ``mixture.x_1`` where the first
    Sonine coefficients of this species pair are valid (every check of :func:`transport_coefficients`).

    Composition matters because the breakdowns are composition dependent: e.g. a heavy minority
    species in free cooling, where nu_D* - zeta* <= 0 (the denominator of Eq. (8.26)'s D_p*, D'*)
    or the heat-flux frequency matrix loses its margin over zeta* (Eq. 8.27).  Scenes whose local
    composition varies (the column, clusters) clamp their coefficient tables to this interval and
    report when a profile leaves it.  The interval is located on a uniform grid of ``n_points``
    values and its inner ends refined by bisection to ``tol``; an isolated valid point (a pure
    species next to a breakdown, x_1 = 0 or 1) does not extend it.

    Raises :class:`ParameterError` if the mixture is not scalar or its own x_1 is not valid.
    """
    if mixture.shape != ():
        raise ParameterError("valid_composition_range needs a single mixture (scalar parameters)")
    x0 = float(mixture.x_1)

    def ok(x):  # on_invalid="ignore" never warns
        return transport_coefficients(mixture.with_x_1(np.asarray(x, dtype=float)), driving, approximation,
                                      on_invalid="ignore").valid

    if not bool(ok(x0)):
        raise ParameterError(f"the first Sonine approximation breaks down at the mixture's own composition "
                             f"x_1 = {x0:g} ({driving}, {approximation}; see granhydro transport)")
    x = np.unique(np.concatenate([np.linspace(0.0, 1.0, n_points), [x0]]))
    good = ok(x)
    i0 = int(np.searchsorted(x, x0))
    lo_i, hi_i = i0, i0
    while lo_i > 0 and good[lo_i - 1]:
        lo_i -= 1
    while hi_i < x.size - 1 and good[hi_i + 1]:
        hi_i += 1

    def refine(a, b, good_at_a):  # bisection between a valid and an invalid x
        while abs(b - a) > tol:
            m = 0.5 * (a + b)
            if bool(ok(m)) == good_at_a:
                a = m
            else:
                b = m
        return a if good_at_a else b

    lo = 0.0 if lo_i == 0 else refine(x[lo_i], x[lo_i - 1], True)
    hi = 1.0 if hi_i == x.size - 1 else refine(x[hi_i], x[hi_i + 1], True)
    return float(min(lo, x0)), float(max(hi, x0))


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
