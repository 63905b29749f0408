"""The DSMC particle system: one replica of a homogeneous binary granular gas.

Units are the kinetic core's reduced units (:mod:`granhydro.kinetic.mixture`): n = 1 (gas
number density), sigma_12 = 1, m_1 + m_2 = 1, and the reference temperature
T_ref = m_1 m_2/[2(m_1 + m_2)] at which v0 = 1 and nu0 = n sigma_12^(d-1) v0 = 1.  Times are
in units of 1/nu0(T_ref); velocities in units of v0(T_ref).  The "volume" is V = N_gas/n.

See :mod:`granhydro.dsmc` for the extension points (thermostats, forces, shear, tracers,
velocity and position access).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from ..kinetic.mixture import Mixture, ParameterError
from . import _kernel as K
from ._rng import seed_state

__all__ = ["Simulation", "THERMOSTATS", "collision_kernel_constant", "compile_kernels"]

log = logging.getLogger(__name__)

THERMOSTATS = ("none", "gaussian", "stochastic")
_MODES = {"none": K.MODE_NONE, "gaussian": K.MODE_GAUSSIAN, "stochastic": K.MODE_STOCHASTIC}


def thermostat_for(driving: str) -> str:
    """The engine mode that simulates a driving of :data:`granhydro.kinetic.mixture.DRIVINGS` (the one
    driving enum): ``free`` -> ``gaussian`` (the HCS in the scaled velocity c = v/v0(t) and the
    collision-count time is the Gaussian-thermostat chain, review below Eq. 3.5), ``gaussian`` -> Eq. (3.5),
    ``stochastic`` -> Eq. (3.6)."""
    from ..kinetic.mixture import DRIVINGS

    if driving not in DRIVINGS:
        raise ParameterError(f"driving must be one of {', '.join(DRIVINGS)}, got {driving!r}")
    return "stochastic" if driving == "stochastic" else "gaussian"


def collision_kernel_constant(dim: int) -> float:
    """B_d = int dsigma Theta(sigma.g)(sigma.g)/|g| = pi^((d-1)/2)/Gamma((d+1)/2): 2 (d=2), pi (d=3)."""
    return math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)


def _scalar(name: str, value) -> float:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0:
        raise ParameterError(f"{name} must be a scalar for DSMC, got shape {arr.shape}")
    return float(arr)


@dataclass(frozen=True)
class _Species:
    mass: np.ndarray       # m_k (reduced)
    diameter: np.ndarray   # sigma_k/sigma_12
    count: np.ndarray      # N_k
    passive: np.ndarray    # tracer flags
    alpha: np.ndarray      # alpha_kl (S x S)


class Simulation:
    """One DSMC replica of the homogeneous Boltzmann equation (2.1) with F_i of Sec. 3.

    Parameters
    ----------
    mixture: scalar :class:`~granhydro.kinetic.Mixture` (masses, diameters, alpha_ij, x_1).
    particles: number of gas particles N (species 1 gets round(x_1 N), at least 1 each when
        0 < x_1 < 1).
    thermostat: ``"none"`` (free evolution in true time: Haff cooling), ``"gaussian"`` (Eq. 3.5
        with the common rate zeta: the gas energy is held fixed by a global velocity factor,
        which is also the HCS in the scaled velocity c = v/v0(t)), or ``"stochastic"`` (Eq. 3.6:
        white noise with the same acceleration covariance xi2 for every species).
    noise: xi2 = T_i zeta_i/m_i [v0^2 nu0 units] for ``"stochastic"``; None = from the kinetic core's
        Maxwellian state, so that the steady temperature is close to T_ref.
    tracer_particles: if > 0, species 1 is a *passive tracer* of that many particles: it collides
        with species 2 (alpha_12, sigma_12, masses from ``mixture``) without changing it, and
        never with itself (Boltzmann-Lorentz limit x_1 -> 0); species 2 has ``particles``.
    shear_rate: a of the Lagrangian uniform shear v_x -= a v_y dt (review Sec. 10), thermostat
        ``"none"`` only.
    force: acceleration F/m (length-d vector) on species 1 (e.g. a tracer), or a (2, d) array
        for both species.
    track_positions: integrate free-flight positions (for mean-square displacements).
    temperatures: initial (T_1, T_2) in reduced units (default: both T_ref; Maxwellian).
    seed: int or numpy SeedSequence; the replica's xoshiro256 state and its initial velocities
        (drawn with a numpy Generator) come from it.
    bound: safety factor on the majorant (1 is exact without lazy streaming).
    """

    def __init__(self, mixture: Mixture, particles: int = 100_000, *, thermostat: str = "gaussian", noise=None,
                 tracer_particles: int = 0, shear_rate: float = 0.0, shear_physical: bool = False, force=None,
                 track_positions: bool = False, temperatures=None, seed=0, bound: float | None = None):
        if thermostat not in THERMOSTATS:
            raise ParameterError(f"thermostat must be one of {', '.join(THERMOSTATS)}, got {thermostat!r}")
        if not isinstance(particles, (int, np.integer)) or particles < 2:
            raise ParameterError(f"particles must be an integer >= 2, got {particles!r}")
        self.mixture = mixture
        self.dim = d = mixture.dim
        self.thermostat = thermostat
        m1 = _scalar("mass_ratio", mixture.mu_12)
        m2 = 1.0 - m1
        s1, s2 = _scalar("size_ratio", mixture.sigma_1), _scalar("size_ratio", mixture.sigma_2)
        x1 = _scalar("x_1", mixture.x_1)
        tracer = int(tracer_particles)
        if tracer < 0:
            raise ParameterError(f"tracer_particles must be >= 0, got {tracer_particles!r}")
        if tracer:
            n1, n2 = tracer, int(particles)
            passive = np.array([True, False])
        else:
            n1 = int(round(x1 * particles))
            if 0.0 < x1 < 1.0:
                n1 = min(max(n1, 1), particles - 1)
            n2 = int(particles) - n1
            passive = np.array([False, False])
        alpha = np.array([[_scalar("alpha_11", mixture.alpha_11), _scalar("alpha_12", mixture.alpha_12)],
                          [_scalar("alpha_12", mixture.alpha_12), _scalar("alpha_22", mixture.alpha_22)]])
        self._sp = _Species(np.array([m1, m2]), np.array([s1, s2]), np.array([n1, n2]), passive, alpha)
        self.n_gas = int(n1 * (not passive[0]) + n2)
        self.volume = float(self.n_gas)  # n = 1
        self.t_ref = m1 * m2 / 2.0       # v0(T_ref) = 1
        self._build_pairs()
        n = n1 + n2
        self.off = np.array([0, n1, n], dtype=np.int64)
        self.spec = np.repeat(np.array([0, 1], dtype=np.int64), [n1, n2])
        # random state: xoshiro for the kernel, numpy Generator for the initial velocities
        seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        k_seq, v_seq = seq.spawn(2)
        self.rng_state = seed_state(k_seq)
        gen = np.random.default_rng(v_seq)
        t1, t2 = (self.t_ref, self.t_ref) if temperatures is None else map(float, temperatures)
        self.vel = np.zeros((n, 3))
        for k, (tk, mk) in enumerate(((t1, m1), (t2, m2))):
            sl = slice(self.off[k], self.off[k + 1])
            self.vel[sl, :d] = gen.standard_normal((self.off[k + 1] - self.off[k], d)) * math.sqrt(tk / mk)
        self._remove_drift()
        # streaming terms
        self.accel = np.zeros((2, 3))
        if force is not None:
            f = np.asarray(force, dtype=float)
            if f.shape == (d,):
                self.accel[0, :d] = f
            elif f.shape == (2, d):
                self.accel[:, :d] = f
            else:
                raise ParameterError(f"force must have shape ({d},) or (2, {d}), got {f.shape}")
        self.xi2 = np.zeros(2)
        if thermostat == "stochastic":
            self.xi2[:] = self._default_noise() if noise is None else float(noise)
            if tracer and noise is None:
                pass  # same acceleration covariance for the tracer (Eq. 3.6 with equal T_i zeta_i/m_i)
        elif noise is not None:
            raise ParameterError("noise is only used with thermostat='stochastic'")
        if shear_rate and thermostat == "stochastic":
            raise ParameterError("shear_rate needs thermostat 'none' (steady USF) or 'gaussian' (weak shear at fixed T)")
        if shear_physical and thermostat != "gaussian":
            raise ParameterError("shear_physical (a fixed physical shear rate seen in the HCS frame) needs thermostat='gaussian'")
        if shear_rate and d < 2:
            raise ParameterError("shear_rate needs d >= 2")
        self.stream = bool(thermostat == "stochastic" or shear_rate or np.any(self.accel))
        self.track = bool(track_positions)
        self.pos = np.zeros((n, 3)) if self.track else np.zeros((1, 3))
        self.tlast = np.zeros(n)
        self.ilast = np.zeros(n)
        self.jlast = np.zeros(n)
        self.sc = np.zeros(K.N_SCALARS)
        self.sc[K.T_NEXT] = -1.0
        self.sc[K.SCALE] = 1.0
        self.sc[K.SHEAR] = float(shear_rate)
        self.sc[K.SHEAR_PHYS] = 1.0 if shear_physical else 0.0
        self.sc[K.BOUND] = (1.0 if not self.stream else 1.05) if bound is None else float(bound)
        self.cnt = np.zeros(K.PAIR0 + self.pa.size, dtype=np.int64)
        self.mode = _MODES[thermostat]
        self.vmax = np.zeros(2)
        self._mom = np.zeros((2, 6))
        self.refresh()
        self.sc[K.E_REF] = self.sc[K.E_U]  # the Gaussian thermostat holds the initial gas energy

    # ---- set-up ----
    def _build_pairs(self) -> None:
        sp, d = self._sp, self.dim
        bd = collision_kernel_constant(d)
        pa, pb, pref, al, mua, mub, mred = [], [], [], [], [], [], []
        for i in range(2):
            for j in range(i, 2):
                if sp.passive[i] and sp.passive[j]:
                    continue  # tracers never meet each other
                if sp.passive[j] and not sp.passive[i]:
                    a, b = j, i  # the passive partner is always 'a'
                else:
                    a, b = i, j
                na, nb = int(sp.count[a]), int(sp.count[b])
                if na == 0 or nb == 0 or (a == b and na < 2):
                    continue
                w = na * nb if a != b else 0.5 * na * na
                sij = 0.5 * (sp.diameter[a] + sp.diameter[b])
                ma, mb = sp.mass[a], sp.mass[b]
                pa.append(a), pb.append(b)
                pref.append(w * sij ** (d - 1) * bd / self.volume)
                al.append(sp.alpha[a, b])
                mua.append(mb / (ma + mb)), mub.append(ma / (ma + mb)), mred.append(ma * mb / (ma + mb))
        self.pa, self.pb = np.array(pa, dtype=np.int64), np.array(pb, dtype=np.int64)
        self.pref, self.alpha = np.array(pref), np.array(al)
        self.mua, self.mub, self.mred = np.array(mua), np.array(mub), np.array(mred)

    def _default_noise(self) -> float:
        """xi2 = T_2 zeta_2/m_2 of the kinetic core (Maxwellian) at T = T_ref: the steady T is close to T_ref."""
        from ..kinetic import homogeneous_state

        mix = self.mixture
        if self._sp.passive[0]:
            mix = mix.with_x_1(0.0)
        st = homogeneous_state(mix, "stochastic", "maxwellian")
        g2, z2 = float(st.gamma_2), float(st.zeta_2_star)
        return self.t_ref * g2 * z2 / self._sp.mass[1]

    def _remove_drift(self) -> None:
        """Zero the gas momentum (passive tracers keep theirs)."""
        K.remove_drift(self.vel, self.off, self._sp.mass, self._sp.passive)

    # ---- state access ----
    @property
    def time(self) -> float:
        """True time t [1/nu0(T_ref)]."""
        return float(self.sc[K.T_NOW])

    @property
    def collisions(self) -> int:
        """Collisions done so far (all pair types)."""
        return int(self.cnt[K.COLLISIONS])

    @property
    def candidates(self) -> int:
        return int(self.cnt[K.CANDIDATES])

    @property
    def species(self) -> np.ndarray:
        """Species index (0 = species 1, 1 = species 2) of every particle (sorted)."""
        return self.spec

    @property
    def counts(self) -> tuple[int, int]:
        return int(self._sp.count[0]), int(self._sp.count[1])

    @property
    def masses(self) -> np.ndarray:
        return self._sp.mass.copy()

    def sync(self) -> None:
        """Apply all pending lazy streaming so that stored velocities/positions are at time t."""
        if self.stream or self.track:
            K.sync_all(self.vel, self.pos, self.tlast, self.ilast, self.jlast, self.spec, self._sp.mass,
                       self._sp.passive, self.accel, self.xi2, self.dim, self.stream, self.track, self.rng_state,
                       self.sc)

    def velocities(self) -> np.ndarray:
        """True velocities v [v0(T_ref)] at the current time, shape (N, d) (a copy)."""
        self.sync()
        return self.vel[:, :self.dim] * self.sc[K.SCALE]

    def positions(self) -> np.ndarray:
        """Unfolded free-flight positions [1/(n sigma_12^(d-1))] (needs track_positions=True)."""
        if not self.track:
            raise ParameterError("positions need track_positions=True")
        self.sync()
        return self.pos[:, :self.dim].copy()

    def set_velocities(self, v) -> None:
        """Replace all true velocities (shape (N, d)); refreshes energy and majorant."""
        v = np.asarray(v, dtype=float)
        if v.shape != (self.vel.shape[0], self.dim):
            raise ParameterError(f"velocities must have shape {(self.vel.shape[0], self.dim)}, got {v.shape}")
        self.sync()
        self.vel[:, :self.dim] = v / self.sc[K.SCALE]
        self.refresh()

    def temperatures(self) -> np.ndarray:
        """Partial temperatures (T_1, T_2) = m_k <|v|^2>_k/d [reduced units] in the frame of the gas
        (whose momentum the thermostats keep at zero), Eq. (2.7)."""
        self.sync()
        K.species_moments(self.vel, self.off, self.dim, self._mom)
        s2 = self.sc[K.SCALE] ** 2
        out = np.full(2, np.nan)
        for k in range(2):
            nk = self.off[k + 1] - self.off[k]
            if nk:
                out[k] = self._sp.mass[k] * s2 * self._mom[k, 0] / (nk * self.dim)
        return out

    def moments(self) -> np.ndarray:
        """Per species (sum |v|^2, sum |v|^4) in true units, after a sync (array (2, 2))."""
        self.sync()
        K.species_moments(self.vel, self.off, self.dim, self._mom)
        s = self.sc[K.SCALE]
        return self._mom[:, :2] * np.array([s ** 2, s ** 4])

    # ---- evolution ----
    def refresh(self) -> None:
        """Renormalise u (s = 1 unless Gaussian), recompute gas energy and exact per-species vmax."""
        self.sync()
        s = self.sc[K.SCALE]
        rate_old = self._rate() * s if self.sc[K.T_NEXT] >= self.sc[K.T_NOW] else 0.0
        if self.mode == K.MODE_GAUSSIAN:
            pass  # keep u and s; the energy is recomputed below
        K.species_moments(self.vel, self.off, self.dim, self._mom)
        sp = self._sp
        self.sc[K.E_U] = 0.5 * sum(sp.mass[k] * self._mom[k, 0] for k in range(2) if not sp.passive[k])
        if self.mode == K.MODE_GAUSSIAN and self.sc[K.E_REF] > 0:
            # renormalise u so that s = 1 again (keeps u O(1) however long the run)
            s_new = math.sqrt(self.sc[K.E_REF] / self.sc[K.E_U])
            self.vel *= s_new
            if self.sc[K.SHEAR_PHYS]:  # a fixed physical rate in the old u units is a s_new in the new ones
                self.sc[K.SHEAR] *= s_new
            self.sc[K.E_U] *= s_new * s_new
            self.sc[K.SCALE] = 1.0
            self._mom[:, :2] *= np.array([s_new ** 2, s_new ** 4])
            self._mom[:, 5] *= s_new ** 2
        self.vmax[:] = np.sqrt(self._mom[:, 5])
        self.sc[K.E_VMAX] = self.sc[K.E_U]
        if rate_old > 0:  # keep the partial waiting time, rescaled to the new majorant
            rate_new = self._rate() * self.sc[K.SCALE]
            t = self.sc[K.T_NOW]
            self.sc[K.T_NEXT] = t + (self.sc[K.T_NEXT] - t) * rate_old / rate_new

    def _rate(self) -> float:
        cum = np.empty(self.pa.size)
        return K.majorant(self.pa, self.pb, self.pref, self.vmax, self.sc[K.BOUND], cum)

    def collision_rate(self) -> float:
        """Current majorant candidate rate R [nu0(T_ref)] (collisions/candidates gives the acceptance)."""
        return self._rate() * self.sc[K.SCALE]

    def advance(self, duration: float = math.inf, max_collisions: int | None = None) -> int:
        """Advance by ``duration`` (true time) or until ``max_collisions``; returns collisions done.

        Call :meth:`refresh` from time to time (``run_chunks`` does it): vmax only grows between
        refreshes, so the acceptance falls as a free gas cools."""
        if not math.isfinite(duration) and max_collisions is None:
            raise ParameterError("advance needs a duration or max_collisions")
        t_end = self.time + duration if math.isfinite(duration) else math.inf
        mc = np.int64(max_collisions if max_collisions is not None else np.iinfo(np.int64).max)
        sp = self._sp
        return int(K.advance(self.vel, self.pos, self.tlast, self.ilast, self.jlast, self.spec, self.off, sp.mass,
                             sp.passive, self.pa, self.pb, self.pref, self.alpha, self.mua, self.mub, self.mred,
                             self.vmax, self.accel, self.xi2, self.dim, self.mode, self.stream, self.track,
                             self.rng_state, self.sc, self.cnt, float(t_end), mc))

    def run_chunks(self, n_chunks: int, *, duration: float = math.inf, collisions: int | None = None,
                   callback=None) -> None:
        """n_chunks x advance(duration, collisions), with refresh() and ``callback(sim)`` after each.

        This is the per-step hook: e.g. record ``sim.velocities()`` for a velocity autocorrelation,
        or apply an operator to ``sim.vel`` (then call ``sim.refresh()``)."""
        for _ in range(int(n_chunks)):
            self.advance(duration, collisions)
            if self.mode != K.MODE_NONE:  # thermostats act on peculiar velocities: keep u = 0 exactly
                self.sync()
                self._remove_drift()
            self.refresh()
            if callback is not None:
                callback(self)

    # ---- diagnostics for tests ----
    def kinetic_energy(self) -> float:
        """Total gas kinetic energy (true units)."""
        v = self.velocities()
        m = self._sp.mass[self.spec]
        gas = ~self._sp.passive[self.spec]
        return float(0.5 * (m[gas] * (v[gas] ** 2).sum(axis=1)).sum())

    def set_acceleration(self, species: int, accel) -> None:
        """Set the constant acceleration F/m of one species (0 = species 1) from now on; switches the
        lazy streaming on if it was off (each particle's streaming clock starts now)."""
        self.sync()
        a = np.asarray(accel, dtype=float)
        if a.shape != (self.dim,):
            raise ParameterError(f"acceleration must have shape ({self.dim},), got {a.shape}")
        if not self.stream:
            self.tlast[:] = self.sc[K.T_NOW]
            self.ilast[:] = self.sc[K.I_INV]
            self.jlast[:] = self.sc[K.J_S]
            self.stream = True
        self.accel[species, :self.dim] = a

    @property
    def shear_rate_now(self) -> float:
        """The shear rate the velocities v feel now [nu0(T_ref)]: a, or a s(t) with ``shear_physical``
        (a fixed physical rate in a gas cooling under the HCS scaling: a* grows as 1/v0(t))."""
        return float(self.sc[K.SHEAR] * (self.sc[K.SCALE] if self.sc[K.SHEAR_PHYS] else 1.0))

    def set_shear_rate(self, rate: float) -> None:
        """Set the shear rate felt now (see :attr:`shear_rate_now`); call after :meth:`sync`."""
        self.sync()
        self.sc[K.SHEAR] = float(rate) / (self.sc[K.SCALE] if self.sc[K.SHEAR_PHYS] else 1.0)

    @property
    def streaming_work(self) -> float:
        """Work done on the gas by the streaming terms (shear, force, noise) so far (true units)."""
        return float(self.sc[K.W_ACC])

    @property
    def energy_lost(self) -> float:
        """Collisional gas energy loss accumulated so far (true units)."""
        return float(self.sc[K.DE_ACC])


def compile_kernels(thermostat: str | None = None, track_positions: bool = False) -> float:
    """Compile (or load from the disk cache) the kernels a run needs, on a tiny system; returns the seconds spent.

    ``thermostat`` (one of :data:`THERMOSTATS`) and ``track_positions``: warm up only the loop version of
    that run (:func:`._kernel.advance` has one compiled driver per version, and a fresh clone compiles only
    what it calls: the homogeneous cooling state of ``cases/dsmc_hcs.toml`` compiles the free loop alone).
    ``None``: every version (the 2D Gaussian loop, the 3D stochastic loop with positions), as before."""
    t0 = time.perf_counter()
    if thermostat is None:
        configs = ((2, "gaussian", False), (3, "stochastic", True), (3, "none", False), (3, "gaussian", True))
    else:
        if thermostat not in THERMOSTATS:
            raise ParameterError(f"thermostat must be one of {', '.join(THERMOSTATS)}, got {thermostat!r}")
        configs = ((3, thermostat, bool(track_positions)),)
    for d, th, track in configs:
        sim = Simulation(Mixture.create(dim=d, alpha=0.9), 64, thermostat=th, seed=1, track_positions=track)
        sim.run_chunks(2, collisions=32)
        sim.temperatures()
        sim.moments()
        hs, hc = np.zeros((2, 4)), np.zeros((2, 4))
        K.accumulate_histograms(sim.vel, sim.off, np.ones(2), 1.0, hs, hc)
    return time.perf_counter() - t0
