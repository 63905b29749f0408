"""Transport coefficients measured by DSMC: tracer diffusion and mobility, uniform shear flow.

Three measurements on the homogeneous DSMC of :mod:`granhydro.dsmc._transport_kernels`:

* :func:`tracer_transport` -- a tracer species 1 (x_1 -> 0, exact limit: test particles that
  never act back on the gas) in the homogeneous steady state of species 2 under the Gaussian
  (Eq. 3.5) or stochastic (Eq. 3.6) thermostat. D from the mean-square displacement and, as a
  check, from the Green-Kubo integral of the velocity autocorrelation; the mobility chi_11 from
  the mean drift under a constant force F_1 on the tracer only (Eq. 6.1), extrapolated to
  F_1 -> 0 by a weighted fit chi(F) = chi_0 + b F^2 + c F^4; hence the Einstein ratios epsilon'
  (Eq. 6.2) and epsilon (Eq. 6.3). ``driving="free"``: the HCS seen in the scaled velocity
  c = v/v0(t) and the collision-count time ds = nu0(t) dt is the Gaussian-thermostat dynamics
  (review remark below Eq. 3.5), so D* of the HCS equals the Gaussian D* and is measured that
  way; the HCS mobility under a constant physical force is not a steady quantity and is not
  measured (chi, epsilon are nan).
* :func:`shear_flow` -- steady uniform shear flow of the full mixture without thermostat
  (review Sec. 10): dV_x/dt = -a V_y in the Lagrangian frame, viscous heating balancing the
  collisional cooling. Measured T_1/T_2, a*, p* (Eq. 10.12), eta* (Eq. 10.13) and the normal
  stress differences, as :func:`granhydro.kinetic.shear_flow.shear_flow_state` reports them.
* :func:`shear_viscosity` -- the Navier-Stokes eta* (Eq. 8.26) from weak shear: in the HCS
  (free cooling at a fixed physical shear rate, seen in scaled variables: the reduced shear
  rate grows as a* ~ 1/v0(t)) or under the Gaussian thermostat (constant a*), from
  eta* = lim P_xy*/a* (review Eq. 5.3), extrapolated in a*^2.

Reduced units are those of :mod:`granhydro.kinetic` (Eqs. 8.18, 8.26): D* = nu0 D/(n v0^2),
chi* = nu0 T chi_11/(m_1 x_1 n v0^2), eta* = nu0 eta/(rho v0^2), v0^2 = 2T(m_1+m_2)/(m_1 m_2),
nu0 = n sigma_12^(d-1) v0; in the tracer limit n = n_2 and T = T_2. Hence epsilon' = D*/chi*
and epsilon = epsilon'/(T_1/T_2).

Statistical errors: each run is cut into blocks much longer than the relaxation times; a
quantity's error is the standard error of its block estimates over all blocks of all replicas
(independent seeds). Tests check that it covers the seed-to-seed scatter.

Simulation units: m_2 = 1, sigma_12 = 1, n_2 = 1 (tracer) or n = 1 (mixture), initial T = 1.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from granhydro.kinetic.mixture import Mixture, ParameterError

__all__ = ["TracerTransport", "ShearFlowMeasurement", "ShearViscosityMeasurement", "tracer_transport",
           "shear_flow", "shear_viscosity", "TRACER_DRIVINGS"]

logger = logging.getLogger(__name__)

TRACER_DRIVINGS = ("free", "gaussian", "stochastic")
_DRIVING_CODE = {"free": 0, "gaussian": 1, "stochastic": 2}
_TRACER_X = 1e-9


def _kernels():
    from . import _transport_kernels as k  # numba is imported lazily (layering)

    return k


def _b_d(dim: int) -> float:
    """Cosine-weighted solid angle B_d = pi^((d-1)/2)/Gamma((d+1)/2): pi (3D), 2 (2D)."""
    return math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)


def _scalar_mixture(mixture: Mixture) -> Mixture:
    if mixture.shape != ():
        raise ParameterError("DSMC measurements take a scalar mixture (one parameter point), got arrays")
    return mixture


def _mean_error(values) -> tuple[float, float]:
    a = np.asarray(values, dtype=float)
    if a.size < 2:
        return float(a.mean()), float("nan")
    return float(a.mean()), float(a.std(ddof=1) / math.sqrt(a.size))


def _progress(total: int, desc: str, show: bool | None):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return None
    import sys

    disable = (not sys.stderr.isatty()) if show is None else (not show)
    return tqdm(total=total, desc=desc, disable=disable, file=sys.stderr, leave=False)


# ---------------------------------------------------------------------------------------------
# tracer diffusion and mobility
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TracerTransport:
    """Tracer diffusion and mobility from DSMC, reduced as in :mod:`granhydro.kinetic` [-].

    D_star (MSD) and D_star_green_kubo: nu0 D/(n v0^2) with n = n_2, T = T_2 (Eq. 8.26);
    chi_star: nu0 T chi_11/(m_1 x_1 n v0^2) at F -> 0; eps_prime = D*/chi* (Eq. 6.2);
    eps = eps_prime/(T_1/T_2) (Eq. 6.3). Every value has a ``*_error`` (one standard error).
    forces_star: the forces F_1 sigma_12/T_2 used for chi (with n_2 sigma_12^(d-1) = 1);
    chi_at_force(_error): chi*(F); chi_fit_slope: b of chi(F) = chi_0 + b F^2.
    theory: the kinetic core's first-Sonine values (and higher orders where importable).
    """

    mixture: dict
    driving: str
    D_star: float
    D_star_error: float
    D_star_green_kubo: float
    D_star_green_kubo_error: float
    chi_star: float
    chi_star_error: float
    eps_prime: float
    eps_prime_error: float
    eps: float
    eps_error: float
    temperature_ratio: float
    temperature_ratio_error: float
    forces_star: tuple
    chi_at_force: tuple
    chi_at_force_error: tuple
    chi_fit_slope: float
    collisions: int
    wall_time_s: float
    inputs: dict = field(default_factory=dict)
    theory: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out["forces_star"] = list(self.forces_star)
        out["chi_at_force"] = list(self.chi_at_force)
        out["chi_at_force_error"] = list(self.chi_at_force_error)
        return out


def tracer_theory(mixture: Mixture, driving: str) -> dict:
    """Kinetic-theory D*, chi*, eps', eps and T_1/T_2 of the tracer at first Sonine order.

    First Sonine (Sec. 9 of the scheme notes): D* = (mu_21/2) gamma/(nu_D* - c_zeta/2 - t_V),
    chi* = (mu_21/2)/(nu_D* + c_zeta/2 - t_V) in the tracer limit. Temperature ratio and zeta*
    from the ``sonine`` homogeneous state (the DSMC measures the true cumulants). Uses
    ``granhydro.kinetic.tracer_diffusion`` (order 2) when it is importable.
    """
    from granhydro import kinetic

    tracer = mixture.with_x_1(_TRACER_X)
    theory: dict = {}
    approximations = [a for a in ("maxwellian", "sonine", "modified_sonine") if a in kinetic.APPROXIMATIONS]
    for approx in approximations:
        try:
            tc = kinetic.transport_coefficients(tracer, driving, approx, on_invalid="ignore")
            er = kinetic.einstein_ratios(mixture, driving, approx)
        except Exception as exc:  # a sibling approximation under construction must not break DSMC
            logger.warning("theory %s failed: %r", approx, exc)
            continue
        d = float(tc.D_star)
        eps_p = float(er.epsilon_prime)
        theory[f"order1_{approx}"] = {
            "D_star": d, "chi_star": d / eps_p, "eps_prime": eps_p, "eps": float(er.epsilon),
            "temperature_ratio": float(tc.state.temperature_ratio), "zeta_star": float(tc.state.zeta_star),
        }
    fn = getattr(kinetic, "tracer_diffusion", None)
    if fn is not None:
        for order in (1, 2):
            try:
                res = fn(mixture, driving, order=order)
            except Exception as exc:
                logger.warning("tracer_diffusion(order=%d) failed: %r", order, exc)
                continue
            theory[f"tracer_order{order}"] = {k: float(np.asarray(getattr(res, k))) for k in
                                              ("D", "chi", "eps_prime", "eps") if hasattr(res, k)}
    return theory


class _TracerSystem:
    """Gas (species 2) plus tracers (species 1) in simulation units m_2 = n_2 = sigma_12 = 1."""

    def __init__(self, mixture: Mixture, driving: str, n_tracers: int, n_gas: int, dt_fraction: float,
                 rng: np.random.Generator, t1_guess: float, xi2: float):
        k = _kernels()
        self.k = k
        d = mixture.dim
        self.dim = d
        self.n1, self.n2 = int(n_tracers), int(n_gas)
        m1 = float(mixture.mass_ratio)
        self.masses = np.array([m1, 1.0])
        s1, s2 = float(mixture.sigma_1), float(mixture.sigma_2)
        sig = np.array([[s1, 1.0], [1.0, s2]])
        self.sigma_pow = sig ** (d - 1)
        self.alpha = np.array([[float(mixture.alpha_11), float(mixture.alpha_12)],
                               [float(mixture.alpha_12), float(mixture.alpha_22)]])
        self.weights = np.array([[0.0, 1.0 / self.n2], [1.0 / self.n2, 1.0 / (self.n2 - 1)]])
        self.b_d = _b_d(d)
        self.driving = _DRIVING_CODE[driving]
        if driving == "free":
            self.driving = _DRIVING_CODE["gaussian"]
        self.xi2 = xi2
        # the fastest collision rate sets dt: gas-gas ~ B_d s2^(d-1) <g>, tracer ~ B_d <g_12>
        g22 = math.sqrt(4.0 * 2.0 / math.pi * 1.0)  # <g> ~ sqrt(2) <v>, T = 1, m = 1
        g12 = math.sqrt(8.0 / math.pi * (t1_guess / m1 + 1.0))
        rate = self.b_d * max(self.sigma_pow[1, 1] * g22, g12)
        self.dt = dt_fraction / rate
        self.rng = rng
        self.v = np.empty((self.n1 + self.n2, d))
        self.v[: self.n1] = rng.standard_normal((self.n1, d)) * math.sqrt(t1_guess / m1)
        self.v[self.n1:] = rng.standard_normal((self.n2, d))
        self.v[self.n1:] -= self.v[self.n1:].mean(axis=0)
        self.r = np.zeros((self.n1, d))
        self.carry = np.zeros(3)
        self.stats = np.zeros(k.N_STATS)

    def advance(self, steps: int, force: float = 0.0) -> None:
        k = self.k
        empty_hist = np.zeros((1, self.n1, self.dim))
        state = np.zeros(3, dtype=np.int64)
        # a sampling call with one sample per 'steps' and no lag accumulation beyond lag 0
        k.run_tracer(self.v, self.r, self.n1, self.n2, self.dim, self.masses, self.sigma_pow, self.alpha,
                     self.weights, self.b_d, self.dt, self.carry, self.driving, 1.0, self.xi2, force, steps, 1,
                     1 << 30, empty_hist, empty_hist.copy(), state, np.zeros(1), np.zeros(1), np.zeros(1),
                     np.zeros(4), self.rng, self.stats)

    def sample(self, steps_per_sample: int, n_samples: int, stride: int, r_hist, v_hist, state, force: float):
        k = self.k
        kk = r_hist.shape[0]
        msd, vacf, cnt, sums = np.zeros(kk), np.zeros(kk), np.zeros(kk), np.zeros(4)
        k.run_tracer(self.v, self.r, self.n1, self.n2, self.dim, self.masses, self.sigma_pow, self.alpha,
                     self.weights, self.b_d, self.dt, self.carry, self.driving, 1.0, self.xi2, force,
                     steps_per_sample, n_samples, stride, r_hist, v_hist, state, msd, vacf, cnt, sums, self.rng,
                     self.stats)
        return msd, vacf, cnt, sums

    @property
    def collisions(self) -> int:
        k = self.k
        return int(self.stats[k.STAT_COLL_11] + self.stats[k.STAT_COLL_12] + self.stats[k.STAT_COLL_22])


def _diffusion_from_block(msd, vacf, cnt, lag_dt: float, dim: int) -> tuple[float, float]:
    """D_F = D/n_2 from one block: MSD slope over the last half of the lags; Green-Kubo integral.

    MSD: <|dr|^2>(tau) = 2 d D_F tau - const for tau beyond the velocity relaxation time, so a
    least-squares line over tau in [tau_max/2, tau_max] gives D_F. Green-Kubo:
    D_F = (1/d) int_0^inf <v(0).v(t)> dt by the trapezoidal rule to tau_max (the sampling
    interval, ~0.05/lambda, makes its quadrature error ~2e-4 relative).
    """
    ok = cnt > 0
    m = msd[ok] / cnt[ok]
    c = vacf[ok] / cnt[ok]
    tau = lag_dt * np.arange(m.size)
    half = m.size // 2
    slope = np.polyfit(tau[half:], m[half:], 1)[0]
    d_msd = slope / (2.0 * dim)
    d_gk = np.trapezoid(c, tau) / dim  # truncated at tau_max = lag_relaxations/lambda (tail ~ e^-12)
    return d_msd, d_gk


def tracer_transport(
    mixture: Mixture,
    driving: str = "gaussian",
    *,
    n_tracers: int = 2000,
    n_gas: int = 2000,
    blocks: int = 8,
    block_relaxations: float = 60.0,
    forces: tuple = (0.25, 0.5, 0.75),
    measure_mobility: bool = True,
    dt_fraction: float = 0.05,
    sample_fraction: float = 0.05,
    lag_relaxations: float = 12.0,
    stride: int = 8,
    replicas: int = 1,
    seed: int = 0,
    progress: bool | None = None,
) -> TracerTransport:
    """Tracer D, chi_11 and Einstein ratios of species 1 at x_1 -> 0 by DSMC.

    Args:
        mixture: the mixture (scalar parameters; x_1 is ignored, the tracer limit is exact).
        driving: "gaussian" (Eq. 3.5), "stochastic" (Eq. 3.6, common noise covariance as in
            Eq. 3.7) or "free" (HCS in scaled variables: D only; see the module docstring).
        n_tracers, n_gas: simulated tracers and gas particles.
        blocks: blocks per replica and per force; block_relaxations: block length in units of
            the tracer's velocity relaxation time 1/lambda, lambda = nu_D - c_zeta/2 - t_V (first
            Sonine estimate, used only to size the run).
        forces: drifts delta = F/(sqrt(m_1 T_1) lambda) of the mobility runs (each run's
            drift is ~delta thermal speeds); chi(F) is fitted by chi_0 + b F^2 (+ c F^4 with
            three or more forces).
        dt_fraction: time step as a fraction of the fastest mean collision time.
        sample_fraction: sampling interval in units of 1/lambda; lag_relaxations: longest lag
            of the MSD/VACF; stride: lag sums every ``stride``-th sample.
        replicas, seed: independent runs with seeds spawned from ``seed``.

    Returns a :class:`TracerTransport`.
    """
    _scalar_mixture(mixture)
    if driving not in TRACER_DRIVINGS:
        raise ParameterError(f"driving must be one of {TRACER_DRIVINGS}, got {driving!r}")
    for name, val, lo in (("n_tracers", n_tracers, 1), ("n_gas", n_gas, 3), ("blocks", blocks, 2),
                          ("replicas", replicas, 1)):
        if int(val) < lo:
            raise ParameterError(f"{name} must be >= {lo}, got {val!r}")
    t0 = time.perf_counter()
    from granhydro.kinetic import homogeneous_state
    from granhydro.kinetic import collision

    d = mixture.dim
    tracer = mixture.with_x_1(_TRACER_X)
    kin_driving = "gaussian" if driving == "free" else driving
    st = homogeneous_state(tracer, kin_driving, "sonine")
    gamma = float(st.temperature_ratio)
    nu_d = float(collision.nu_D(st.pairs))
    zeta = float(st.zeta_star)
    lam_star = nu_d - 0.5 * zeta if kin_driving == "gaussian" else nu_d
    m1 = float(mixture.mass_ratio)
    v0 = math.sqrt(2.0 * (m1 + 1.0) / m1)  # at T_2 = 1
    nu0 = v0
    lam = lam_star * nu0
    xi2 = float(st.zeta_2_star) * nu0 if kin_driving == "stochastic" else 0.0  # T_2 zeta_2/m_2
    theory = tracer_theory(mixture, driving)

    ss = np.random.SeedSequence(seed)
    rngs = [np.random.default_rng(s) for s in ss.spawn(replicas)]
    sample_dt_target = sample_fraction / lam
    d_msd_blocks, d_gk_blocks, gamma_blocks, t2_blocks = [], [], [], []
    chi_blocks: dict[float, list] = {f: [] for f in forces}
    collisions = 0
    n_force_runs = len(forces) if (measure_mobility and driving != "free") else 0
    bar = _progress(replicas * blocks * (1 + n_force_runs), f"dsmc tracer {driving}", progress)
    for rng in rngs:
        sys_ = _TracerSystem(tracer, kin_driving, n_tracers, n_gas, dt_fraction, rng, gamma, xi2)
        steps_per_sample = max(1, int(round(sample_dt_target / sys_.dt)))
        lag_dt = steps_per_sample * sys_.dt
        n_lags = max(8, int(math.ceil(lag_relaxations / (lam * lag_dt))))
        samples_per_block = max(n_lags + 1, int(round(block_relaxations / (lam * lag_dt))))
        coll_time = sys_.dt / dt_fraction
        warm = int(round((10.0 / lam + 40.0 * coll_time) / sys_.dt))
        sys_.advance(warm)
        hist_r = np.zeros((n_lags + 1, n_tracers, d))
        hist_v = np.zeros_like(hist_r)
        state = np.zeros(3, dtype=np.int64)
        for _ in range(blocks):
            msd, vacf, cnt, sums = sys_.sample(steps_per_sample, samples_per_block, stride, hist_r, hist_v, state,
                                               0.0)
            t1, t2 = sums[1] / sums[3], sums[2] / sums[3]
            v0b = math.sqrt(2.0 * t2 * (m1 + 1.0) / m1)
            dm, dg = _diffusion_from_block(msd, vacf, cnt, lag_dt, d)
            d_msd_blocks.append(dm / v0b)  # D* = nu0 D_F / v0^2 = D_F / v0 (n_2 = sigma_12 = 1)
            d_gk_blocks.append(dg / v0b)
            gamma_blocks.append(t1 / t2)
            t2_blocks.append(t2)
            if bar is not None:
                bar.update(1)
        for delta in forces[:n_force_runs]:
            force = delta * math.sqrt(m1 * gamma) * lam
            sys_f = sys_  # continue from the unforced state: the drift relaxes in ~1/lambda
            sys_f.advance(int(round(10.0 / lam / sys_f.dt)), force)
            dummy_r = np.zeros((n_lags + 1, n_tracers, d))
            for _ in range(blocks):
                st_f = np.zeros(3, dtype=np.int64)
                st_f[2] = 1  # never accumulate lags (stride never divides the counter)
                _, _, _, sums = sys_f.sample(steps_per_sample, samples_per_block, 1 << 40, dummy_r, dummy_r,
                                             st_f, force)
                u1 = sums[0] / sums[3]
                t2 = sums[2] / sums[3]
                v0b = math.sqrt(2.0 * t2 * (m1 + 1.0) / m1)
                chi_blocks[delta].append(t2 * u1 / (force * v0b))  # chi* = nu0 T u_1/(F v0^2)
                if bar is not None:
                    bar.update(1)
            sys_.advance(int(round(10.0 / lam / sys_.dt)), 0.0)
        collisions += sys_.collisions
    if bar is not None:
        bar.close()
    d_star, d_err = _mean_error(d_msd_blocks)
    d_gk, d_gk_err = _mean_error(d_gk_blocks)
    g_mean, g_err = _mean_error(gamma_blocks)
    t2_mean = float(np.mean(t2_blocks))
    forces_star, chi_f, chi_fe = [], [], []
    chi0 = chi0_err = slope = float("nan")
    if n_force_runs:
        for delta in forces:
            c, ce = _mean_error(chi_blocks[delta])
            chi_f.append(c)
            chi_fe.append(ce)
            forces_star.append(delta * math.sqrt(m1 * gamma) * lam)  # F sigma_12/T_2 (T_2 = 1)
        chi0, chi0_err, slope = _extrapolate_zero_force(np.array(forces_star), np.array(chi_f), np.array(chi_fe))
    eps_p = d_star / chi0 if n_force_runs else float("nan")
    eps_p_err = abs(eps_p) * math.hypot(d_err / d_star, chi0_err / chi0) if n_force_runs else float("nan")
    eps = eps_p / g_mean if n_force_runs else float("nan")
    eps_err = abs(eps) * math.hypot(eps_p_err / eps_p, g_err / g_mean) if n_force_runs else float("nan")
    inputs = {"n_tracers": n_tracers, "n_gas": n_gas, "blocks": blocks, "block_relaxations": block_relaxations,
              "forces_drift": list(forces), "dt_fraction": dt_fraction, "sample_fraction": sample_fraction,
              "lag_relaxations": lag_relaxations, "replicas": replicas, "seed": seed,
              "mean_T2": t2_mean, "relaxation_rate_star": lam_star}
    return TracerTransport(
        mixture=mixture.as_dict(), driving=driving, D_star=d_star, D_star_error=d_err, D_star_green_kubo=d_gk,
        D_star_green_kubo_error=d_gk_err, chi_star=chi0, chi_star_error=chi0_err, eps_prime=eps_p,
        eps_prime_error=eps_p_err, eps=eps, eps_error=eps_err, temperature_ratio=g_mean,
        temperature_ratio_error=g_err, forces_star=tuple(forces_star), chi_at_force=tuple(chi_f),
        chi_at_force_error=tuple(chi_fe), chi_fit_slope=slope, collisions=collisions,
        wall_time_s=time.perf_counter() - t0, inputs=inputs, theory=theory,
    )


def _extrapolate_zero_force(f: np.ndarray, chi: np.ndarray, err: np.ndarray) -> tuple[float, float, float]:
    """Weighted least squares chi(F) = chi_0 + b F^2 [+ c F^4] (chi is even in F); returns chi_0, error, b.

    Two forces: the line in F^2. Three or more: the parabola in F^2 (exact through three
    points). The line is biased at the drifts needed for small errors: for the elastic tracer
    (m_1 = m_2, drifts 0.5-1.1 thermal speeds) it puts chi_0 2 % low, the parabola 1 % (tested
    ratio eps = 1 at alpha = 1). With more points than parameters the covariance is scaled by
    the reduced chi-square when that exceeds 1. One force: chi(F) itself.
    """
    if f.size == 1:
        return float(chi[0]), float(err[0]), float("nan")
    w = 1.0 / np.where(np.isfinite(err) & (err > 0), err, np.nanmax(err)) ** 2
    x = f**2
    cols = [np.ones_like(x), x] + ([x**2] if f.size >= 3 else [])
    a = np.stack(cols, axis=1)
    aw = a * w[:, None]
    cov = np.linalg.inv(a.T @ aw)
    coef = cov @ (aw.T @ chi)
    dof = f.size - a.shape[1]
    if dof > 0:
        resid = chi - a @ coef
        chi2 = float(np.sum(w * resid**2) / dof)
        cov = cov * max(1.0, chi2)
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(coef[1])


# ---------------------------------------------------------------------------------------------
# full mixture: uniform shear flow and shear viscosity
# ---------------------------------------------------------------------------------------------
class _MixtureSystem:
    """Full binary mixture (both species interacting), n = sigma_12 = m_2 = 1."""

    def __init__(self, mixture: Mixture, n_particles: int, dt_fraction: float, rng: np.random.Generator,
                 gamma_guess: float = 1.0):
        k = _kernels()
        self.k = k
        d = mixture.dim
        self.dim = d
        x1 = float(mixture.x_1)
        n1 = int(round(x1 * n_particles))
        n2 = int(n_particles) - n1
        if n1 < 2 or n2 < 2:
            raise ParameterError(f"x_1 * n_particles must leave >= 2 particles of each species (x_1={x1:g})")
        self.n1, self.n2, self.n = n1, n2, n1 + n2
        self.x1 = n1 / self.n
        m1 = float(mixture.mass_ratio)
        self.masses = np.array([m1, 1.0])
        s1, s2 = float(mixture.sigma_1), float(mixture.sigma_2)
        sig = np.array([[s1, 1.0], [1.0, s2]])
        self.sigma_pow = sig ** (d - 1)
        self.alpha = np.array([[float(mixture.alpha_11), float(mixture.alpha_12)],
                               [float(mixture.alpha_12), float(mixture.alpha_22)]])
        nn = float(self.n)
        self.weights = np.array([[(n1 / nn) / (n1 - 1), 1.0 / nn], [1.0 / nn, (n2 / nn) / (n2 - 1)]])
        self.b_d = _b_d(d)
        # temperatures: mixture T = 1 split by gamma
        t2 = 1.0 / (self.x1 * gamma_guess + (1 - self.x1))
        t1 = gamma_guess * t2
        g = math.sqrt(8.0 / math.pi * 2.0 * max(t1 / m1, t2))
        smax = max(sig[0, 0], 1.0, sig[1, 1]) ** (d - 1)
        self.dt = dt_fraction / (self.b_d * smax * g)
        self.rng = rng
        self.v = np.empty((self.n, d))
        self.v[:n1] = rng.standard_normal((n1, d)) * math.sqrt(t1 / m1)
        self.v[n1:] = rng.standard_normal((n2, d)) * math.sqrt(t2)
        mass = np.where(np.arange(self.n) < n1, m1, 1.0)[:, None]
        self.v -= (mass * self.v).sum(axis=0) / mass.sum()
        self.carry = np.zeros(3)
        self.stats = np.zeros(k.N_STATS)
        self.mass_vec = mass[:, 0]

    def run(self, steps_per_sample: int, n_samples: int, driving: int, shear: float, shear_grows: bool,
            t_target: float = 1.0):
        k = self.k
        pressure = np.zeros((2, self.dim, self.dim))
        sums = np.zeros(4)
        shear = k.run_mixture(self.v, self.n1, self.n2, self.dim, self.masses, self.sigma_pow, self.alpha,
                              self.weights, self.b_d, self.dt, self.carry, driving, t_target, 0.0, shear,
                              shear_grows, steps_per_sample, n_samples, pressure, sums, self.rng, self.stats)
        return shear, pressure / sums[2], sums

    def energy(self) -> float:
        return float(0.5 * np.sum(self.mass_vec[:, None] * self.v**2))

    @property
    def collisions(self) -> int:
        k = self.k
        return int(self.stats[k.STAT_COLL_11] + self.stats[k.STAT_COLL_12] + self.stats[k.STAT_COLL_22])


@dataclass(frozen=True)
class ShearFlowMeasurement:
    """Steady USF from DSMC, reduced as in :class:`granhydro.kinetic.shear_flow.ShearFlowState` [-].

    temperature_ratio T_1/T_2; shear_rate_star a* = a/nu0; pressure_star p* (Eq. 10.12);
    viscosity_star eta* (Eq. 10.13); normal_stress_1 (P_xx - P_yy)/p; normal_stress_2
    (P_yy - P_zz)/p (nan for d = 2); P: the total pressure tensor P/p (d x d). Each scalar
    has ``*_error``. grad: the same fields from Grad's solution at the mixture.
    """

    mixture: dict
    temperature_ratio: float
    temperature_ratio_error: float
    shear_rate_star: float
    shear_rate_star_error: float
    pressure_star: float
    pressure_star_error: float
    viscosity_star: float
    viscosity_star_error: float
    normal_stress_1: float
    normal_stress_1_error: float
    normal_stress_2: float
    normal_stress_2_error: float
    P: tuple
    collisions: int
    wall_time_s: float
    inputs: dict = field(default_factory=dict)
    grad: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _usf_reduced(p1: np.ndarray, p2: np.ndarray, temp: float, shear: float, x1: float, m1: float, dim: int,
                 k_d: float) -> dict:
    """Reduced USF observables from partial pressure tensors (per unit volume, n = 1)."""
    p = temp  # n T with n = 1
    total = (p1 + p2) / p
    t1 = np.trace(p1) / (dim * x1)
    t2 = np.trace(p2) / (dim * (1.0 - x1))
    v0 = math.sqrt(2.0 * temp * (m1 + 1.0) / m1)
    a_star = shear / v0  # nu0 = n sigma_12^(d-1) v0 = v0
    nu_ratio = dim * k_d  # nu/nu0 below Eq. (10.13)
    p_star = (temp / (x1 * m1 * v0**2)) * nu_ratio**2 / a_star**2  # Eq. (10.12)
    return {
        "temperature_ratio": t1 / t2,
        "shear_rate_star": a_star,
        "pressure_star": p_star,
        "viscosity_star": -total[0, 1] * p_star,  # Eq. (10.13)
        "normal_stress_1": total[0, 0] - total[1, 1],
        "normal_stress_2": total[1, 1] - total[2, 2] if dim == 3 else float("nan"),
        "P": total,
    }


def shear_flow(
    mixture: Mixture,
    *,
    n_particles: int = 4000,
    blocks: int = 8,
    block_collisions: float = 60.0,
    warmup_collisions: float = 60.0,
    dt_fraction: float = 0.05,
    replicas: int = 1,
    seed: int = 0,
    progress: bool | None = None,
) -> ShearFlowMeasurement:
    """Steady uniform shear flow of the mixture by DSMC, without thermostat (review Sec. 10).

    The physical shear rate a is set from Grad's steady a* at the initial temperature T = 1;
    the temperature then relaxes to the DSMC's own steady state, where a* = a/nu0(T) is
    measured. Block lengths are in mean collision times per particle (block_collisions).
    """
    _scalar_mixture(mixture)
    from granhydro.kinetic.shear_flow import shear_flow_state

    t0 = time.perf_counter()
    grad_state = shear_flow_state(mixture)
    grad = {k: float(np.asarray(getattr(grad_state, k))) for k in
            ("temperature_ratio", "shear_rate_star", "pressure_star", "viscosity_star", "normal_stress_1",
             "normal_stress_2")}
    d = mixture.dim
    m1 = float(mixture.mass_ratio)
    v0 = math.sqrt(2.0 * (m1 + 1.0) / m1)
    shear = grad["shear_rate_star"] * v0
    ss = np.random.SeedSequence(seed)
    blocks_out: list[dict] = []
    collisions = 0
    bar = _progress(replicas * blocks, "dsmc usf", progress)
    for rng in [np.random.default_rng(s) for s in ss.spawn(replicas)]:
        sys_ = _MixtureSystem(mixture, n_particles, dt_fraction, rng, grad["temperature_ratio"])
        coll_time = sys_.dt / dt_fraction
        sys_.run(1, int(round(warmup_collisions * coll_time / sys_.dt)), 0, shear, False)
        for _ in range(blocks):
            n_samples = int(round(block_collisions * coll_time / sys_.dt / 5))
            _, pressure, sums = sys_.run(5, n_samples, 0, shear, False)
            temp = sums[1] / sums[2]
            blocks_out.append(_usf_reduced(pressure[0], pressure[1], temp, shear, sys_.x1, m1, d, mixture.K_d))
            if bar is not None:
                bar.update(1)
        collisions += sys_.collisions
    if bar is not None:
        bar.close()
    res = {}
    for key in ("temperature_ratio", "shear_rate_star", "pressure_star", "viscosity_star", "normal_stress_1",
                "normal_stress_2"):
        res[key], res[key + "_error"] = _mean_error([b[key] for b in blocks_out])
    p_mean = np.mean([b["P"] for b in blocks_out], axis=0)
    return ShearFlowMeasurement(
        mixture=mixture.as_dict(), P=tuple(map(tuple, p_mean.tolist())), collisions=collisions,
        wall_time_s=time.perf_counter() - t0,
        inputs={"n_particles": n_particles, "blocks": blocks, "block_collisions": block_collisions,
                "warmup_collisions": warmup_collisions, "dt_fraction": dt_fraction, "replicas": replicas,
                "seed": seed, "shear_rate": shear},
        grad=grad, **res)


@dataclass(frozen=True)
class ShearViscosityMeasurement:
    """Navier-Stokes shear viscosity eta* = nu0 eta/(rho v0^2) (Eq. 8.26) from weak shear [-].

    eta_star (+ error) is the a* -> 0 extrapolation (linear in a*^2) of eta*(a*) measured at
    ``shear_rates_star``. theory: first-Sonine eta* of the kinetic core per approximation.
    """

    mixture: dict
    driving: str
    eta_star: float
    eta_star_error: float
    shear_rates_star: tuple
    eta_at_shear: tuple
    eta_at_shear_error: tuple
    collisions: int
    wall_time_s: float
    inputs: dict = field(default_factory=dict)
    theory: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def viscosity_theory(mixture: Mixture, driving: str) -> dict:
    """First-Sonine eta* for each approximation the kinetic core accepts (MSA when available)."""
    from granhydro import kinetic

    out = {}
    for approx in ("maxwellian", "sonine", "sonine_full", "modified_sonine"):
        if approx not in kinetic.APPROXIMATIONS:
            continue
        try:
            tc = kinetic.transport_coefficients(mixture, driving, approx, on_invalid="ignore")
        except Exception as exc:
            logger.warning("eta theory %s/%s failed: %r", approx, driving, exc)
            continue
        out[approx] = float(tc.eta_star)
    return out


def shear_viscosity(
    mixture: Mixture,
    driving: str = "free",
    *,
    shear_rates_star: tuple = (0.04, 0.08),
    n_particles: int = 4000,
    blocks: int = 8,
    block_collisions: float = 100.0,
    dt_fraction: float = 0.05,
    replicas: int = 1,
    seed: int = 0,
    progress: bool | None = None,
) -> ShearViscosityMeasurement:
    """Shear viscosity of the HCS (driving="free") or of the Gaussian-thermostatted gas by DSMC.

    The velocities are rescaled every step to keep T fixed (the HCS in scaled variables, or the
    Gaussian thermostat). "gaussian": constant a*, eta* = -P_xy*/(a* ...) (review Eq. 5.3).
    "free": a fixed *physical* shear rate in a cooling gas, i.e. a*(s) = a/nu0(t) grows with the
    rescaling factor; each cycle restarts a* below the given value, discards 10 collision times
    (by then a* has grown to about the given value) and samples until a* is 1.5 times it. The normal (Chapman-Enskog) solution then
    gives P_xy = -eta a with the HCS eta (the c_zeta T d/dT term of Eq. 4.14).
    """
    _scalar_mixture(mixture)
    if driving not in ("free", "gaussian"):
        raise ParameterError(f"driving must be 'free' or 'gaussian' for shear_viscosity, got {driving!r}")
    t0 = time.perf_counter()
    d = mixture.dim
    m1 = float(mixture.mass_ratio)
    x1 = float(mixture.x_1)
    v0 = math.sqrt(2.0 * (m1 + 1.0) / m1)  # T = 1
    theory = viscosity_theory(mixture, driving)
    from granhydro.kinetic import homogeneous_state

    # HCS cooling rate per unit time at T = 1 (sizes the restart of the growing a*; not a result)
    zeta_rate = float(homogeneous_state(mixture, "free", "sonine").zeta_star) * v0
    ss = np.random.SeedSequence(seed)
    rngs = [np.random.default_rng(s) for s in ss.spawn(replicas)]
    eta_blocks: dict[float, list] = {a: [] for a in shear_rates_star}
    collisions = 0
    bar = _progress(replicas * blocks * len(shear_rates_star), f"dsmc eta {driving}", progress)
    for rng in rngs:
        sys_ = _MixtureSystem(mixture, n_particles, dt_fraction, rng, 1.0)
        x1_sim = sys_.x1
        rho = x1_sim * m1 + (1.0 - x1_sim)
        coll_time = sys_.dt / dt_fraction
        sys_.run(1, int(round(30 * coll_time / sys_.dt)), 1, 0.0, False)
        for a_star in shear_rates_star:
            a0 = a_star * v0
            for _ in range(blocks):
                if driving == "gaussian":
                    sys_.run(1, int(round(10 * coll_time / sys_.dt)), 1, a0, False)
                    n_samples = int(round(block_collisions * coll_time / sys_.dt / 5))
                    _, _, sums = sys_.run(5, n_samples, 1, a0, False)
                    k_ratio = -sums[3] / sums[2]
                else:
                    acc, cnt = 0.0, 0.0
                    target = block_collisions * coll_time
                    done = 0.0
                    t_warm = 10 * coll_time
                    a_start = a0 * math.exp(-0.5 * zeta_rate * t_warm)  # reaches ~a0 after the transient
                    n_chunk = max(1, int(round(2 * coll_time / sys_.dt / 5)))
                    while done < target:
                        a_now, _, _ = sys_.run(1, int(round(t_warm / sys_.dt)), 1, a_start, True)
                        first = True
                        while (first or a_now < 1.5 * a0) and done < target:
                            first = False
                            a_now, _, sums = sys_.run(5, n_chunk, 1, a_now, True)
                            acc += sums[3]
                            cnt += sums[2]
                            done += 5 * n_chunk * sys_.dt
                    k_ratio = -acc / cnt
                # eta = K n T, eta* = nu0 eta/(rho v0^2) with n = T = 1, nu0 = v0
                eta_blocks[a_star].append(k_ratio / (rho * v0))
                if bar is not None:
                    bar.update(1)
        collisions += sys_.collisions
    if bar is not None:
        bar.close()
    rates, vals, errs = [], [], []
    for a_star in shear_rates_star:
        m, e = _mean_error(eta_blocks[a_star])
        rates.append(a_star)
        vals.append(m)
        errs.append(e)
    eta0, eta0_err, _ = _extrapolate_zero_force(np.array(rates), np.array(vals), np.array(errs))
    del x1
    return ShearViscosityMeasurement(
        mixture=mixture.as_dict(), driving=driving, eta_star=eta0, eta_star_error=eta0_err,
        shear_rates_star=tuple(rates), eta_at_shear=tuple(vals), eta_at_shear_error=tuple(errs),
        collisions=collisions, wall_time_s=time.perf_counter() - t0,
        inputs={"n_particles": n_particles, "blocks": blocks, "block_collisions": block_collisions,
                "dt_fraction": dt_fraction, "replicas": replicas, "seed": seed},
        theory=theory)
