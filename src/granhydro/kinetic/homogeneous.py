"""Homogeneous reference states of a dilute binary granular mixture (review Sec. 3).

The temperature ratio gamma = T_1/T_2 is fixed by
  * free cooling (HCS) and the Gaussian thermostat (3.5): zeta_1 = zeta_2, Eq. (3.3.1);
  * the stochastic thermostat (3.6): T_1 zeta_1/m_1 = T_2 zeta_2/m_2, Eq. (3.7).
gamma_i = T_i/T follow from Eq. (3.3.2); the reduced cooling rate is
zeta* = zeta/nu0 = sum_i x_i gamma_i zeta_i* (Eq. 2.7.2), with nu0 = n sigma_12^(d-1) v0 and
v0 = [2T(m_1+m_2)/(m_1 m_2)]^(1/2).  For the stochastic thermostat zeta* equals the heating
rate xi* that keeps the state steady.

Two readings of the distribution Phi_i (Eq. 3.4, with the erratum theta_i^2 v*^4):
  * ``"maxwellian"`` (the default everywhere downstream): c_i = 0 and the Maxwellian cooling
    rates of Eq. (3.7.1).  This is what the review's Fig. 1 uses.
  * ``"sonine"``: the cumulants c_1, c_2 are fixed by the fourth moment of the homogeneous
    Boltzmann equation, linearised in c (products c_i c_k dropped; Garzo & Dufty, PRE 60,
    5706 (1999)):  -2 zeta_i M_i (1 + c_i/2) = Q_i (free cooling, Gaussian thermostat) and
    -2 zeta_i M_i = Q_i (stochastic), with M_i = n_i d(d+2)(T_i/m_i)^2, Q_i = sum_j int V^4
    J_ij, zeta_i = zeta_i^0 + sum_k Z_ik c_k.  The species' own zeta_i (not the mixture's zeta)
    is used in species i's equation: an equally valid O(c) choice, fixed here.  The corrected
    zeta_i enter the gamma condition, zeta*, and (d zeta*/d x_1)_{p,T}.
  * ``"modified_sonine"``: the same homogeneous state as ``"sonine"`` (it differs only in the
    transport collision frequencies, :mod:`granhydro.kinetic.modified_sonine`).

(d zeta*/d x_1)_{p,T} (needed by Eq. 8.23 and the free-cooling transport equations) is the
total derivative along the branch F(gamma, x_1) = 0, evaluated by complex-step
differentiation of the explicit functions (never by differencing the root finder).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import collision
from ._roots import RootError, bracketed_root
from .mixture import APPROXIMATIONS, CUMULANT_APPROXIMATIONS, DRIVINGS, Mixture, ParameterError

__all__ = ["HomogeneousState", "homogeneous_state", "RootError"]

_H = 1e-30  # complex-step size


def _check_options(driving: str, approximation: str) -> None:
    if driving not in DRIVINGS:
        raise ParameterError(f"driving must be one of {', '.join(DRIVINGS)}, got {driving!r}")
    if approximation not in APPROXIMATIONS:
        raise ParameterError(f"approximation must be one of {', '.join(APPROXIMATIONS)}, got {approximation!r}")


@dataclass(frozen=True)
class _Par:
    """Flattened mixture arrays (so that the root finder can evaluate subsets)."""

    dim: int
    mu_12: np.ndarray
    sigma_1: np.ndarray
    sigma_2: np.ndarray
    alpha_11: np.ndarray
    alpha_22: np.ndarray
    alpha_12: np.ndarray

    @classmethod
    def of(cls, mix: Mixture) -> "_Par":
        return cls(mix.dim, *(np.ravel(a) for a in (mix.mu_12, mix.sigma_1, mix.sigma_2, mix.alpha_11,
                                                    mix.alpha_22, mix.alpha_12)))

    def take(self, idx) -> "_Par":
        return _Par(self.dim, self.mu_12[idx], self.sigma_1[idx], self.sigma_2[idx], self.alpha_11[idx],
                    self.alpha_22[idx], self.alpha_12[idx])


_KEYS = ("F", "zeta", "gamma_1", "gamma_2", "zeta_1", "zeta_2", "c_1", "c_2")


def _local(mix: _Par, x_1, t, driving: str, approximation: str) -> dict:
    """Explicit state functions at composition x_1 and ln(gamma) = t (complex-safe)."""
    out = collision.state_functions(mix.dim, collision.DRIVING_CODES[driving], approximation in CUMULANT_APPROXIMATIONS, x_1, t,
                                    mix.mu_12, mix.sigma_1, mix.sigma_2, mix.alpha_11, mix.alpha_22, mix.alpha_12)
    res = dict(zip(_KEYS, out))
    res["gamma"] = np.exp(t)
    return res


@dataclass(frozen=True)
class HomogeneousState:
    """A homogeneous reference state; all rates reduced by nu0, all fields arrays.

    Fields: temperature_ratio gamma = T_1/T_2; gamma_1, gamma_2 = T_i/T (Eq. 3.3.2);
    zeta_star (Eq. 2.7.2), zeta_1_star, zeta_2_star (Eq. 2.7.1); c_1, c_2 (Eq. 3.4; zero
    in the Maxwellian reading); dgamma_dx1, dzeta_star_dx1 and dc_i_dx1: derivatives with
    respect to x_1 at constant p, T along the branch; theta_bne = m_2 T_1/(m_1 T_2) (Eq. 9.10).
    """

    mixture: Mixture
    driving: str
    approximation: str
    temperature_ratio: np.ndarray
    gamma_1: np.ndarray
    gamma_2: np.ndarray
    zeta_star: np.ndarray
    zeta_1_star: np.ndarray
    zeta_2_star: np.ndarray
    c_1: np.ndarray
    c_2: np.ndarray
    dgamma_dx1: np.ndarray
    dzeta_star_dx1: np.ndarray
    dc_1_dx1: np.ndarray
    dc_2_dx1: np.ndarray

    @property
    def theta_bne(self) -> np.ndarray:
        """theta = m_2 T_1/(m_1 T_2) = gamma/mu, the BNE/RBNE control parameter (Eq. 9.10)."""
        return self.temperature_ratio / self.mixture.mass_ratio

    @property
    def pairs(self) -> collision.Pairs:
        """Per-pair collision data (theta_i, c_ij, ...) at this state."""
        m = self.mixture
        return collision.pairs(m.dim, m.x_1, m.mu_12, m.sigma_1, m.sigma_2, m.alpha_11, m.alpha_22, m.alpha_12,
                               self.gamma_1, self.gamma_2)

    @property
    def cumulants(self) -> tuple[np.ndarray, np.ndarray]:
        return self.c_1, self.c_2


def homogeneous_state(mixture: Mixture, driving: str = "free", approximation: str = "maxwellian") -> HomogeneousState:
    """Solve for the homogeneous state of ``mixture`` (vectorised over its arrays).

    driving: ``"free"`` (HCS, Eq. 3.3.1), ``"gaussian"`` (Eq. 3.5; same gamma and c_i as the
    HCS) or ``"stochastic"`` (Eq. 3.7).  approximation: ``"maxwellian"``, ``"sonine"`` or ``"modified_sonine"`` (same state as sonine).
    Raises RootError (naming the parameters) where no temperature ratio exists.
    """
    _check_options(driving, approximation)
    mix = mixture
    shape = mix.shape
    par = _Par.of(mix)
    x = np.ravel(mix.x_1)

    def cond(t, idx):
        return _local(par.take(idx), x[idx], t, driving, approximation)["F"]

    if approximation in CUMULANT_APPROXIMATIONS:
        # the cumulant-corrected condition can have spurious far roots and poles (where the
        # linear cumulant system turns singular): follow the branch that continues the
        # Maxwellian root, i.e. the sign change nearest to it
        def cond_m(t, idx):
            return _local(par.take(idx), x[idx], t, driving, "maxwellian")["F"]

        t_m, ok = bracketed_root(cond_m, x.size)
        t, ok = bracketed_root(cond, x.size, center=np.where(ok, t_m, 0.0), start=0.125)
    else:
        t, ok = bracketed_root(cond, x.size)
    if not np.all(ok):
        bad = int(np.argmin(ok))
        pick = {k: float(np.ravel(np.broadcast_to(v, shape))[bad]) for k, v in mix.as_dict().items() if k != "dim"}
        raise RootError(f"no temperature ratio found (|ln T1/T2| < 64) for dim={mix.dim}, {pick}")
    s = _local(par, x, t, driving, approximation)
    # complex-step partial derivatives of the explicit functions, then chain along F = 0
    sx = _local(par, x + 1j * _H, t + 0j, driving, approximation)
    st = _local(par, x + 0j, t + 1j * _H, driving, approximation)

    def dx(key):
        return np.imag(sx[key]) / _H

    def dt(key):
        return np.imag(st[key]) / _H

    dt_dx = -dx("F") / dt("F")
    total = {k: dx(k) + dt_dx * dt(k) for k in ("zeta", "c_1", "c_2")}

    def shaped(a):
        return np.reshape(np.broadcast_to(a, x.shape), shape).copy()
    return HomogeneousState(
        mixture=mix,
        driving=driving,
        approximation=approximation,
        temperature_ratio=shaped(s["gamma"]),
        gamma_1=shaped(s["gamma_1"]),
        gamma_2=shaped(s["gamma_2"]),
        zeta_star=shaped(s["zeta"]),
        zeta_1_star=shaped(s["zeta_1"]),
        zeta_2_star=shaped(s["zeta_2"]),
        c_1=shaped(s["c_1"]),
        c_2=shaped(s["c_2"]),
        dgamma_dx1=shaped(s["gamma"] * dt_dx),
        dzeta_star_dx1=shaped(total["zeta"]),
        dc_1_dx1=shaped(total["c_1"]),
        dc_2_dx1=shaped(total["c_2"]),
    )
