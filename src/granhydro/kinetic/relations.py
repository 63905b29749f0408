"""Derived relations of the review: Einstein ratios, Onsager coefficients, thermal diffusion.

Units: Onsager coefficients are returned in the reduced units of the kinetic core
(n = sigma_12 = v0 = 1, m_1 + m_2 = 1, hence T = p = m_1 m_2/2 and nu0 = 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .homogeneous import homogeneous_state
from .mixture import Mixture
from .transport import TransportCoefficients, transport_coefficients

__all__ = ["EinsteinRatios", "einstein_ratios", "OnsagerCoefficients", "onsager_coefficients",
           "thermal_diffusion_factor", "bne_control_parameter", "segregation_effect"]

TRACER_X = 1e-9


@dataclass(frozen=True)
class EinsteinRatios:
    """Tracer-limit Einstein ratios: epsilon' (Eq. 6.2, with T) and epsilon (Eq. 6.3, with T_1).

    In the first Sonine scheme D and chi_11 are projected with the same weight f_1M V and
    frequency nu_D (Eq. 9.8):  chi_11 = n_1/(nu_D + c_zeta/2 - t_V) and
    m_1 x_1 D = n_1 T_1/(nu_D - c_zeta/2 - t_V), with c_zeta = zeta (free cooling) or 0, and
    t_V = zeta/2 for the Gaussian thermostat.  Hence epsilon = (nu_D + zeta/2)/(nu_D - zeta/2)
    in free cooling and epsilon = 1 *exactly* for both thermostats, in either Sonine reading;
    the small deviations drawn in the review's Figs. 5-6 are second-Sonine effects of the
    cumulants c_i and are not reproduced at this order.
    """

    epsilon: np.ndarray
    epsilon_prime: np.ndarray
    temperature_ratio: np.ndarray


def einstein_ratios(mixture: Mixture, driving: str = "free", approximation: str = "maxwellian") -> EinsteinRatios:
    """Einstein ratios in the tracer limit x_1 -> 0 (species 1 is the impurity)."""
    tracer = mixture.with_x_1(np.zeros_like(mixture.x_1))
    st = homogeneous_state(tracer, driving, approximation)
    from . import collision

    nu = collision.nu_D(st.pairs)
    z = st.zeta_star
    cz = z if driving == "free" else 0.0 * z
    tV = 0.5 * z if driving == "gaussian" else 0.0 * z
    eps = (nu + 0.5 * cz - tV) / (nu - 0.5 * cz - tV)
    return EinsteinRatios(epsilon=eps, epsilon_prime=eps * st.gamma_1, temperature_ratio=st.temperature_ratio)


@dataclass(frozen=True)
class OnsagerCoefficients:
    """Eqs. (7.6)-(7.9): L_11 = -L_12 = -L_21, L_1q, L_q1 = -L_q2, L_qq, C_p, C_p' (reduced units)."""

    L_11: np.ndarray
    L_1q: np.ndarray
    L_q1: np.ndarray
    L_qq: np.ndarray
    C_p: np.ndarray
    C_p_prime: np.ndarray


def onsager_coefficients(tc: TransportCoefficients) -> OnsagerCoefficients:
    """Onsager phenomenological coefficients from the Navier-Stokes coefficients (Eqs. 7.6-7.9).

    Not exact in the first Sonine truncation: L_1q = L_q1 holds at alpha = 1 only to the
    order of the approximation (D' = 0 there, while the Dufour coefficient keeps the diffusion
    coupling).  For mechanically equivalent species L_1q = L_q1 = C_p = 0, but C_p' = L != 0
    for alpha < 1 (exactly; contrary to a remark in the review's Sec. 7).
    """
    mix = tc.mixture
    d = mix.dim
    m1, m2 = mix.mu_12, mix.mu_21
    x1, x2 = mix.x_1, mix.x_2
    n = 1.0
    rho = mix.mass_density
    r1, r2 = m1 * x1, m2 * x2
    T = 0.5 * m1 * m2
    p = n * T
    D = tc.D_star  # nu0 D/(n v0^2)
    D_p = m1 * m2 * n**2 * tc.D_p_star / rho**2
    D_prime = m1 * m2 * n**2 * tc.D_prime_star / rho**2
    D_dd = tc.D_dprime_star / T
    L = tc.L_star
    lam = n * tc.lambda_star
    L_11 = m1 * m2 * r1 * r2 * D / rho**2  # Eq. (7.6)
    L_1q = rho * T * D_prime
    L_q1 = T**2 * r1 * r2 * D_dd / (n * rho) - 0.5 * (d + 2) * T * r1 * r2 * (m2 - m1) * D / rho**2  # Eq. (7.7)
    L_qq = lam - 0.5 * (d + 2) * rho * (m2 - m1) * D_prime / (m1 * m2)  # Eq. (7.7.1)
    C_p = rho * D_p / p - r1 * r2 * (m2 - m1) * D / (p * rho**2)  # Eq. (7.8)
    C_pp = L - 0.5 * (d + 2) * (T / p) * (m2 - m1) * C_p / (m1 * m2) \
        - (x1 * x2 * n / (p * rho)) * T**2 * (m2 - m1) * D_dd  # Eq. (7.9), n_1 n_2/n = x_1 x_2 n
    return OnsagerCoefficients(L_11=L_11, L_1q=L_1q, L_q1=L_q1, L_qq=L_qq, C_p=C_p, C_p_prime=C_pp)


def bne_control_parameter(mixture: Mixture, driving: str = "stochastic", approximation: str = "maxwellian"):
    """theta = m_2 T_1/(m_1 T_2) = gamma/mu (Eq. 9.10): theta > 1 -> BNE, theta < 1 -> RBNE
    (driven case, sigma_1 > sigma_2, where D' = 0 and sign Lambda_12 = sign D_p)."""
    return homogeneous_state(mixture, driving, approximation).theta_bne


def thermal_diffusion_factor(
    mixture: Mixture, reduced_gravity, driving: str = "stochastic", approximation: str = "maxwellian",
    on_invalid: str = "warn",
) -> np.ndarray:
    """Thermal diffusion factor Lambda_12 (Eq. 9.5) at reduced gravity g* (Eq. 9.6, g* < 0).

    Lambda_12 = (n rho^2/(rho_1 rho_2)) (D' - D_p g*)/D = (D'* - D_p* g*)/(x_1 x_2 D*).
    At x_1 = 0 or 1 exactly the tracer limit is taken (x_1 = 1e-9 or 1 - 1e-9).
    Lambda_12 > 0: species 1 enriched at the cold (top) plate (BNE when sigma_1 > sigma_2).
    """
    g = np.asarray(reduced_gravity, dtype=float)
    x = np.clip(mixture.x_1, TRACER_X, 1.0 - TRACER_X)
    tc = transport_coefficients(mixture.with_x_1(x), driving, approximation, on_invalid)
    return (tc.D_prime_star - tc.D_p_star * g) / (x * (1.0 - x) * tc.D_star)


def segregation_effect(mixture: Mixture, reduced_gravity, driving: str = "stochastic",
                       approximation: str = "maxwellian") -> np.ndarray:
    """'BNE' where the larger species (by diameter; by mass if equal) rises, 'RBNE' where it sinks."""
    lam = thermal_diffusion_factor(mixture, reduced_gravity, driving, approximation)
    larger_is_1 = np.where(mixture.size_ratio != 1.0, mixture.size_ratio > 1.0, mixture.mass_ratio > 1.0)
    rises_1 = lam > 0
    return np.where(larger_is_1 == rises_1, "BNE", "RBNE")
