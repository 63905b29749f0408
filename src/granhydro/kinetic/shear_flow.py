"""Steady uniform shear flow (USF) of a dilute binary granular mixture by Grad's method.

Review Sec. 10. In the Lagrangian frame the USF, u_x = a y, is homogeneous and its partial
pressure tensors P_i obey the second-moment balances (10.4),

    a_km P_i,ml + a_lm P_i,mk = sum_j A_ij,kl,      a_kl = a delta_kx delta_ly,

with the collisional moments A_ij of Grad's trial function (10.7), Eqs. (10.9)-(10.10).
Writing C_i = P_i/p_i - 1 (10.7.1, traceless), the moments take the form

    sum_j A_ij / p_i = -zeta_i 1 - sum_k N_ik C_k,

where zeta_i is the Maxwellian partial cooling rate (2.7.1), (3.7.1) and N the 2x2 matrix of
the traceless parts. The components of (10.4) then read, per species,

    yy (and zz, d = 3):  0 = -zeta_i - sum_k N_ik C_k,yy
    xy:                  a P_i,yy/p_i = -sum_k N_ik P_k,xy/p_k
    trace:               a P_i,xy = -(d/2) p_i zeta_i                       (10.6)

so that P_i,xy/p_i = -a u_i with u = N^-1 (P_yy/p_i). The two partial balances (10.6) fix
gamma = T_1/T_2 through u_1 zeta_2 = u_2 zeta_1 (the closed equation 10.11), and the total
balance a P_xy = -(d/2) p zeta (11.1) fixes a^2 = (d/2) sum_i x_i gamma_i zeta_i /
sum_i x_i gamma_i u_i.  P_xx follows from Tr P_i = d n_i T_i.

Deviation from the printed review (erratum, /work/shared/physics/first_sonine_scheme.md
Sec. 7 item 2): in Eqs. (10.9) and (10.10) (T_j - T_i) is read as (T_i - T_j). Only then is
Tr A_ij = -d n_i T_i zeta_ij with the zeta_ij of Eq. (3.7.1); the corrected form also agrees
with the exact Maxwellian integrals of :mod:`granhydro.kinetic._collision_integrals`.

Units: the reduced units of :mod:`granhydro.kinetic.mixture` (n = sigma_12 = m_1 + m_2 =
v0 = 1, so nu_0 = n sigma_12^(d-1) v0 = 1). Every rate below is in units of nu_0.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from granhydro.kinetic.mixture import Mixture, ParameterError

__all__ = ["GradPairMoment", "ShearFlowState", "grad_pair_moment", "shear_flow_state"]

logger = logging.getLogger(__name__)

# ln(gamma) grid scanned for sign changes of the temperature-ratio condition, then bisected.
_LN_GAMMA_GRID = np.linspace(-30.0, 30.0, 241)
_BISECTIONS = 60  # cell width 0.25 -> 0.25 / 2**60 ~ 2e-19 in ln(gamma)


@dataclass(frozen=True)
class GradPairMoment:
    """Collisional moment A_ij of Eq. (10.9) divided by p_i, in units of nu_0 [-].

    A_ij / p_i = -zeta_ij 1 - self_coefficient C_i - cross_coefficient C_j.
    """

    zeta_ij: np.ndarray
    self_coefficient: np.ndarray
    cross_coefficient: np.ndarray


@dataclass(frozen=True)
class ShearFlowState:
    """Steady USF of a binary mixture (Grad's method), all quantities reduced [-].

    Fields (arrays of the mixture's broadcast shape S; tensors have shape S + (d, d)):
        temperature_ratio: gamma = T_1/T_2, from Eq. (10.11), or the value imposed.
        shear_rate_star:   a* = a/nu_0, nu_0 = n sigma_12^(d-1) v0, from Eq. (11.1).
        pressure_star:     p* = p nu^2/(rho_1 v0^2 a^2), Eq. (10.12).
        viscosity_star:    eta* = eta nu^2/(rho_1 v0^2 a), eta = -P_xy/a, Eq. (10.13);
                           nu = [pi^((d-1)/2)/Gamma(d/2)] n sigma_12^(d-1) v0 = d K_d nu_0.
        P1, P2:            partial pressure tensors P_i/p, p = nT (so Tr P_i/p = d x_i gamma_i).
        P:                 total pressure tensor (P_1 + P_2)/p.
        normal_stress_1:   (P_xx - P_yy)/p.
        normal_stress_2:   (P_yy - P_zz)/p (0 in Grad's solution for d = 3; nan for d = 2).
        zeta_1_star, zeta_2_star: partial cooling rates zeta_i/nu_0, Eqs. (2.7.1), (3.7.1).
        zeta_star:         total cooling rate zeta/nu_0, Eq. (2.7.2).
    """

    temperature_ratio: np.ndarray
    shear_rate_star: np.ndarray
    pressure_star: np.ndarray
    viscosity_star: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    P: np.ndarray
    normal_stress_1: np.ndarray
    normal_stress_2: np.ndarray
    zeta_1_star: np.ndarray
    zeta_2_star: np.ndarray
    zeta_star: np.ndarray


def _temperatures(mixture: Mixture, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Partial temperatures T_i = gamma_i T, Eq. (3.3.2), with T = mu_12 mu_21/2 (v0 = 1)."""
    temperature = 0.5 * mixture.mu_12 * mixture.mu_21
    denominator = mixture.x_1 * gamma + mixture.x_2
    return temperature * gamma / denominator, temperature / denominator


def grad_pair_moment(mixture: Mixture, i: int, j: int, temperature_ratio: ArrayLike) -> GradPairMoment:
    """Grad collisional moment A_ij/p_i of species i colliding with j, Eqs. (10.9)-(10.10).

    A_ij = -2K_d m_i n_i n_j mu_ji sigma_ij^(d-1) w^3 (1 + alpha_ij)
           x { mu_ji [X_ij + (1 - alpha_ij)/2] 1
               + [(C_i - C_j) r/(1 + r) + (d+3)/(2(d+2)) lambda_ij (C_i + r C_j)]/(1 + r) },
    w^2 = 2T_i/m_i + 2T_j/m_j,  r = m_i T_j/(m_j T_i),  X_ij = (T_i - T_j)/[(m_j/m_i) T_i + T_j],
    lambda_ij = 2 mu_ji X_ij + mu_ji (2d + 3 - 3 alpha_ij)/(d + 3).

    Implements Eqs. (10.9)-(10.10) with the erratum (T_j - T_i) -> (T_i - T_j); note
    2 pi^((d-1)/2)/[d Gamma(d/2)] = 2 K_d and 1/[1 + m_j T_i/(m_i T_j)] = r/(1 + r).

    Args:
        mixture: the mixture; i, j: species indices 1 or 2.
        temperature_ratio: gamma = T_1/T_2 > 0 [-], broadcast against the mixture.
    """
    if i not in (1, 2) or j not in (1, 2):
        raise ParameterError(f"species indices i, j must be 1 or 2, got i={i!r}, j={j!r}")
    gamma = np.asarray(temperature_ratio, dtype=float)
    if np.any(~(gamma > 0)) or not np.all(np.isfinite(gamma)):
        raise ParameterError("temperature_ratio must be finite and > 0")
    d = mixture.dim
    masses = (mixture.mu_12, mixture.mu_21)
    fractions = (mixture.x_1, mixture.x_2)
    temperatures = _temperatures(mixture, gamma)
    sigma_ij = {(1, 1): mixture.sigma_1, (2, 2): mixture.sigma_2}.get((i, j), 1.0)
    alpha = {(1, 1): mixture.alpha_11, (2, 2): mixture.alpha_22}.get((i, j), mixture.alpha_12)
    m_i, m_j = masses[i - 1], masses[j - 1]
    t_i, t_j = temperatures[i - 1], temperatures[j - 1]
    mu_ji = m_j / (m_i + m_j)
    w3 = (2.0 * t_i / m_i + 2.0 * t_j / m_j) ** 1.5
    # Eq. (10.9) prefactor divided by p_i = n_i T_i (n = 1, so n_j = x_j)
    rate = 2.0 * mixture.K_d * m_i * fractions[j - 1] * mu_ji * sigma_ij ** (d - 1) * w3 * (1.0 + alpha) / t_i
    r = m_i * t_j / (m_j * t_i)
    x_ij = (t_i - t_j) / (m_j / m_i * t_i + t_j)  # erratum: (T_i - T_j)
    lam = 2.0 * mu_ji * x_ij + mu_ji * (2 * d + 3 - 3.0 * alpha) / (d + 3)  # Eq. (10.10), erratum
    kappa = (d + 3) / (2.0 * (d + 2))
    return GradPairMoment(
        zeta_ij=rate * mu_ji * (x_ij + 0.5 * (1.0 - alpha)),
        self_coefficient=rate / (1.0 + r) * (r / (1.0 + r) + kappa * lam),
        cross_coefficient=rate / (1.0 + r) * (-r / (1.0 + r) + kappa * lam * r),
    )


def _solve2(n: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve the 2x2 systems n[:, :, ...] y = b[:, ...] elementwise (Cramer's rule)."""
    det = n[0, 0] * n[1, 1] - n[0, 1] * n[1, 0]
    return np.stack([n[1, 1] * b[0] - n[0, 1] * b[1], n[0, 0] * b[1] - n[1, 0] * b[0]]) / det


def _balances(mixture: Mixture, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """zeta_i, P_i,yy/p_i and u_i (P_i,xy/p_i = -a u_i) from Eq. (10.4) at a given gamma."""
    m = {(i, j): grad_pair_moment(mixture, i, j, gamma) for i in (1, 2) for j in (1, 2)}
    zeta = np.stack([m[1, 1].zeta_ij + m[1, 2].zeta_ij, m[2, 1].zeta_ij + m[2, 2].zeta_ij])  # Eq. (2.7.1)
    # N_ik: coefficient of C_k in -sum_j A_ij/p_i (the j = i pair carries C_i twice)
    n11, n12, n21, n22 = np.broadcast_arrays(
        m[1, 1].self_coefficient + m[1, 1].cross_coefficient + m[1, 2].self_coefficient,
        m[1, 2].cross_coefficient,
        m[2, 1].cross_coefficient,
        m[2, 1].self_coefficient + m[2, 2].self_coefficient + m[2, 2].cross_coefficient,
    )
    n_matrix = np.stack([np.stack([n11, n12]), np.stack([n21, n22])])
    p_yy = 1.0 - _solve2(n_matrix, zeta)  # Eq. (10.4), yy: C_yy = -N^-1 zeta
    u = _solve2(n_matrix, p_yy)  # Eq. (10.4), xy
    return zeta, p_yy, u


def _condition(mixture: Mixture, ln_gamma: np.ndarray) -> np.ndarray:
    """Normalised residual of Eq. (10.11), (u_1 zeta_2 - u_2 zeta_1)/(|u_1 zeta_2| + |u_2 zeta_1|)."""
    zeta, _, u = _balances(mixture, np.exp(ln_gamma))
    a, b = u[0] * zeta[1], u[1] * zeta[0]
    return (a - b) / (np.abs(a) + np.abs(b))


def _solve_temperature_ratio(mixture: Mixture) -> np.ndarray:
    """gamma from Eq. (10.11): scan ln(gamma) on a grid, bisect the first sign change."""
    shape = mixture.shape
    grid = _LN_GAMMA_GRID.reshape((-1,) + (1,) * len(shape))
    values = _condition(mixture, np.broadcast_to(grid, grid.shape[:1] + shape))
    change = np.signbit(values[:-1]) != np.signbit(values[1:])
    if not np.all(change.any(axis=0)):
        raise ParameterError("no steady USF temperature ratio in ln(gamma) in [-30, 30] for some parameters")
    if np.any(change.sum(axis=0) > 1):
        logger.warning("Eq. (10.11) changes sign more than once for %d parameter points; "
                       "taking the smallest gamma", int(np.sum(change.sum(axis=0) > 1)))
    first = np.argmax(change, axis=0)
    lo, hi = _LN_GAMMA_GRID[first], _LN_GAMMA_GRID[first + 1]
    f_lo = np.take_along_axis(values, first[None], axis=0)[0]
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        f_mid = _condition(mixture, mid)
        same = np.signbit(f_mid) == np.signbit(f_lo)
        lo, f_lo, hi = np.where(same, mid, lo), np.where(same, f_mid, f_lo), np.where(same, hi, mid)
    root = 0.5 * (lo + hi)
    if np.any(np.abs(_condition(mixture, root)) > 1e-8):
        raise ParameterError("Eq. (10.11) has a pole, not a root, in its first sign change for some parameters")
    return np.exp(root)


def _tensor(d: int, xx: np.ndarray, yy: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Symmetric d x d tensor with the USF structure (zz = yy for d = 3), shape S + (d, d)."""
    out = np.zeros(xx.shape + (d, d))
    out[..., 0, 0], out[..., 1, 1], out[..., 0, 1], out[..., 1, 0] = xx, yy, xy, xy
    if d == 3:
        out[..., 2, 2] = yy
    return out


def shear_flow_state(
    mixture: Mixture,
    temperature_ratio: ArrayLike | None = None,
    energy_balance: Literal["total", "species_1", "species_2"] = "total",
) -> ShearFlowState:
    """Steady USF of the mixture by Grad's method, Eqs. (10.4), (10.9)-(10.13), (11.1).

    Args:
        mixture: the mixture (arrays broadcast; x_1 = 0 gives infinite p*, eta*, which are
            normalised by rho_1).
        temperature_ratio: None to solve Eq. (10.11) for gamma = T_1/T_2; or an imposed gamma
            (e.g. 1, or the stochastic-thermostat value, as in the review's Figs. 12-13).
        energy_balance: which balance fixes a* when gamma is imposed: "total" (Eq. 11.1,
            symmetric under 1 <-> 2) or the partial balance (10.6) of one species. With an
            imposed gamma the three differ and the other balances do not hold; at the
            solution of Eq. (10.11) they coincide and this argument has no effect. The review
            does not say which one its gamma = 1 curves use; "species_1" reproduces its
            description of Figs. 12-13 (p* increasing with mu, eta* non-monotonic).

    Returns:
        A :class:`ShearFlowState` in reduced units (see its docstring).
    """
    if np.any((mixture.alpha_11 == 1) & (mixture.alpha_22 == 1) & (mixture.alpha_12 == 1)):
        raise ParameterError("steady USF needs dissipation: alpha_11, alpha_22, alpha_12 must not all be 1")
    if temperature_ratio is None:
        gamma = _solve_temperature_ratio(mixture)
    else:
        gamma = np.broadcast_to(np.asarray(temperature_ratio, dtype=float), mixture.shape).copy()
    d = mixture.dim
    zeta, p_yy, u = _balances(mixture, gamma)
    weights = np.stack([mixture.x_1 * gamma, mixture.x_2]) / (mixture.x_1 * gamma + mixture.x_2)  # p_i/p
    zeta_total = np.sum(weights * zeta, axis=0)  # Eq. (2.7.2)
    if energy_balance == "total":
        a2 = 0.5 * d * zeta_total / np.sum(weights * u, axis=0)  # Eq. (11.1)
    elif energy_balance in ("species_1", "species_2"):
        k = int(energy_balance[-1]) - 1
        a2 = 0.5 * d * zeta[k] / u[k]  # Eq. (10.6) for species k + 1
    else:
        raise ParameterError(f"energy_balance must be 'total', 'species_1' or 'species_2', got {energy_balance!r}")
    if np.any(~(a2 > 0)):
        raise ParameterError("no steady USF (a^2 <= 0) for some parameters or imposed temperature_ratio")
    a = np.sqrt(a2)
    p_xy = -a * u  # Eq. (10.4), xy, per p_i
    p_xx = d - (d - 1) * p_yy  # Tr P_i = d p_i, P_zz = P_yy
    partial = [_tensor(d, *(weights[s] * comp[s] for comp in (p_xx, p_yy, p_xy))) for s in (0, 1)]
    total = partial[0] + partial[1]
    nu = d * mixture.K_d  # nu/nu_0, below Eq. (10.13)
    with np.errstate(divide="ignore"):
        p_over_rho1 = mixture.mu_21 / (2.0 * mixture.x_1)  # p/(rho_1 v0^2) = T/(x_1 m_1)
    pressure_star = p_over_rho1 * nu**2 / a2  # Eq. (10.12)
    viscosity_star = -total[..., 0, 1] * pressure_star  # Eq. (10.13): eta* = -(P_xy/p) p*
    n2 = np.zeros_like(a) if d == 3 else np.full_like(a, np.nan)
    return ShearFlowState(
        temperature_ratio=gamma,
        shear_rate_star=a,
        pressure_star=pressure_star,
        viscosity_star=viscosity_star,
        P1=partial[0],
        P2=partial[1],
        P=total,
        normal_stress_1=total[..., 0, 0] - total[..., 1, 1],
        normal_stress_2=n2,
        zeta_1_star=zeta[0],
        zeta_2_star=zeta[1],
        zeta_star=zeta_total,
    )
