"""Spatial DSMC along one axis: one particle store, cells, walls or periodic ends, drivings, diagnostics.

The Boltzmann equation (2.1) of a multi-species gas of smooth inelastic hard disks (d = 2) or
spheres (d = 3), homogeneous in the d - 1 transverse directions and resolved along one axis
(the column's z, the periodic box's x).  Compiled kernels: :mod:`._spatial_kernel` (numba,
``nogil``: replicas run in parallel threads).  Imports numpy, numba and granhydro.kinetic only.

Store.  ``pos[N]`` (position along the axis, in [0, L)), ``vel[N, 3]`` (component 0 along the axis;
for d = 2 component 2 is exactly 0), ``spec[N]`` (species index 0..S-1).  Velocities are stored as
u = v/s with a global scale s (:attr:`scale`; s = 1 except in the scaled frame).  The arrays are
kept sorted by (cell, species) after every step (a counting sort).

Units.  Any consistent units: lengths along the axis in a unit Lz, velocities in a unit V, time in
Lz/V, masses in a unit M, temperatures in M V^2, diameters sigma in a transverse unit s0.
``weight`` = (real particles per simulated particle)/(transverse area), in s0^(1-d): the local
number density of species k is n_k = N_k(cell) weight/dz (real particles per Lz s0^(d-1)), and a
simulated particle of species i collides with species j at the Boltzmann frequency
n_j sigma_ij^(d-1) B_d <|g|> (B_d = pi^((d-1)/2)/Gamma((d+1)/2): 2 for disks, pi for spheres;
Eq. 2.2).  Column (:mod:`.column`): Lz = H, m_2 = 1, T_bottom = 1, s0 = sigma_2, weight = N/Np
with N = scene.particles_per_area.  Box in the kinetic core's units (n = 1, sigma_12 = 1, length in
mean free paths 1/(n sigma_12^(d-1))): weight = L/Np.

Step (:meth:`SpatialDSMC.run`): for each of ``n_steps`` steps of length dt (scaled time, see below):
  1. stream: exact parabolic flights under the constant acceleration ``acceleration[k]`` along the
     axis (<= 0: towards the low end), with exact wall-hit times and, at each end, the rule
     ``"diffuse"`` (thermal wall at its temperature: normal component from the flux-weighted
     Maxwellian of the species' mass, m v_n exp(-m v_n^2/2T), tangential ones Maxwellian),
     ``"specular"`` (v_n -> -v_n) or ``"periodic"`` (both ends);
  2. sort into ``n_cells`` equal cells;
  3. collide cell by cell (:func:`._kernel.collide_cell`, the one collision loop: exact majorant per cell);
  4. drive: ``"free"`` nothing; ``"stochastic"``: the energy each cell's collisions dissipated in
     the step is returned to the cell's particles as white-noise kicks of one common variance for
     every species (the same acceleration variance of Eq. 3.6), the cell momentum unchanged
     (:func:`._spatial_kernel.kick_cell`; ``kicks="expected"`` or ``"exact"``), so that heating
     balances cooling cell by cell (xi = zeta locally).  ``split="lie"``: all of it here;
     ``split="strang"``: half of it here, and the other half to the particles in the cell after the next
     flight, just before the next collisions (step 3 is then preceded by that half-kick).  The step is
     a splitting of the Boltzmann-Fokker-Planck operator into flight S, collisions C and heating K:
     "lie" repeats S C K, whose K-C order is first order in dt (measured: the bundled column's dz_cm
     moves linearly in dt, by 1.2 % at the former default dt, ``benchmarks/dsmc_column_convergence_lie.json``);
     "strang" repeats S K/2 C K/2, a time-symmetric composition (Strang splitting), whose steady state is
     second order; "paired" repeats the pair (S C)(S K C K), each K returning one step's dissipation (the
     first step's after the second flight, the second's right after its collisions): symmetric about each of
     its two C stages, so second order too, with one kick pass per step on average (strang: two).  Its
     sample is the mean of the states just before and just after the second step's collisions (a symmetric
     point; ``sample_every`` must be even);
  5. sample (every ``sample_every`` steps) into :attr:`acc`.

Scaled frame (``scaled=True``, free cooling of the HCS box): after every step the velocities are
multiplied by f = (E_ref/E)^(1/2), E the kinetic energy in u units and E_ref its initial value,
and s -> s/f, so the true velocities v = s u are unchanged while u keeps a constant energy.
dt is then a step in the scaled time tau (d tau = s dt_true): flights move u dtau, collisions use
|g_u| dtau, and the true time advances by dtau/s (:attr:`time`; :attr:`tau` is the scaled time).
With T(t) the true granular temperature, s^2 = T(t)/T(0).  An acceleration is divided by s^2 in
u units; it must be zero for the scaled frame in practice (the HCS has no force).

Diagnostics.  :attr:`acc` [cell, species, field] sums over samples (fields ``FIELDS``: n, u_0,
u_1, u_2, u_0^2, u_1^2, u_2^2, u_0 u_1, pos) in u units; :meth:`cell_profiles` turns them into
densities, velocities and temperatures; :attr:`wall` ([end, (hits, energy into the gas, momentum
to the wall)]), :attr:`energy_lost`, :attr:`energy_injected`, :meth:`kinetic_energy`,
:meth:`momentum` for the bookkeeping.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..kinetic.mixture import ParameterError
from . import _spatial_kernel as SK
from ._rng import seed_state

__all__ = ["SpatialDSMC", "FIELDS", "BOUNDARIES", "DRIVINGS", "KICKS", "collision_kernel_constant",
           "compile_spatial_kernels"]

FIELDS = ("n", "u0", "u1", "u2", "uu0", "uu1", "uu2", "u01", "pos")
BOUNDARIES = {"diffuse": SK.BC_DIFFUSE, "specular": SK.BC_SPECULAR, "periodic": SK.BC_PERIODIC}
DRIVINGS = {"free": SK.DRIVE_FREE, "stochastic": SK.DRIVE_STOCHASTIC}
KICKS = {"expected": SK.KICKS_EXPECTED, "exact": SK.KICKS_EXACT}
SPLITS = {"lie": SK.SPLIT_LIE, "strang": SK.SPLIT_STRANG, "paired": SK.SPLIT_PAIRED}


def collision_kernel_constant(dim: int) -> float:
    """B_d = pi^((d-1)/2)/Gamma((d+1)/2): 2 (d = 2), pi (d = 3) (same as dsmc.engine)."""
    return math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)


class SpatialDSMC:
    """One replica of the spatial DSMC (see the module docstring for units, the step and diagnostics).

    Parameters
    ----------
    masses, diameters: per species (length S).
    alpha: (S, S) symmetric coefficients of normal restitution alpha_ij.
    dim: 2 or 3.
    counts: simulated particles per species (length S).
    length: L, the axis extent; n_cells: equal cells on [0, L).
    weight: real particles per simulated particle per unit transverse area (module docstring).
    boundaries: (low, high) rules, each "diffuse", "specular" or "periodic" (periodic: both).
    wall_temperatures: (T_low, T_high) of diffuse ends (ignored elsewhere).
    acceleration: along the axis, scalar or per species, <= 0 (e.g. -g for gravity).
    driving: "free" or "stochastic" (locally balanced white noise); kicks: "expected" or "exact";
    split: when the dissipated energy is returned: "lie" (all of it right after the collisions of the step),
    "strang" (half then, half after the next flight, before the next collisions) or "paired" (in pairs of
    steps; module docstring).
    scaled: follow free cooling in the scaled frame (module docstring).
    seed: int or numpy SeedSequence.
    Positions and velocities start empty: call :meth:`set_state` or :meth:`init_profile`.
    """

    def __init__(self, masses, diameters, alpha, dim: int, counts, length: float, n_cells: int, weight: float, *,
                 boundaries=("diffuse", "diffuse"), wall_temperatures=(1.0, 1.0), acceleration=0.0,
                 driving: str = "free", kicks: str = "expected", split: str = "lie", scaled: bool = False, seed=0):
        self.masses = np.asarray(masses, dtype=float).ravel()
        self.diameters = np.asarray(diameters, dtype=float).ravel()
        S = self.masses.size
        self.n_species = S
        self.alpha = np.asarray(alpha, dtype=float).reshape(S, S)
        if dim not in (2, 3):
            raise ParameterError(f"dim must be 2 or 3, got {dim!r}")
        self.dim = int(dim)
        self.counts = np.asarray(counts, dtype=np.int64).ravel()
        if self.counts.size != S or self.diameters.size != S or np.any(self.counts < 0):
            raise ParameterError("masses, diameters and counts need one entry per species (counts >= 0)")
        if np.any(self.masses <= 0) or np.any(self.diameters <= 0):
            raise ParameterError("masses and diameters must be > 0")
        if np.any(self.alpha < 0) or np.any(self.alpha > 1) or not np.allclose(self.alpha, self.alpha.T):
            raise ParameterError("alpha must be symmetric with entries in [0, 1]")
        if not (length > 0 and math.isfinite(length)):
            raise ParameterError(f"length must be > 0, got {length!r}")
        if not (isinstance(n_cells, (int, np.integer)) and n_cells >= 1):
            raise ParameterError(f"n_cells must be an integer >= 1, got {n_cells!r}")
        if not weight > 0:
            raise ParameterError(f"weight must be > 0, got {weight!r}")
        self.length, self.n_cells, self.weight = float(length), int(n_cells), float(weight)
        bnd = tuple(boundaries)
        if len(bnd) != 2 or any(b not in BOUNDARIES for b in bnd):
            raise ParameterError(f"boundaries must be two of {', '.join(BOUNDARIES)}, got {boundaries!r}")
        if ("periodic" in bnd) and bnd != ("periodic", "periodic"):
            raise ParameterError("a periodic axis is periodic at both ends")
        self.boundaries = bnd
        self.bc = np.array([BOUNDARIES[b] for b in bnd], dtype=np.int64)
        self.wall_temperatures = np.asarray(wall_temperatures, dtype=float).ravel()
        if self.wall_temperatures.size != 2 or np.any(self.wall_temperatures <= 0):
            raise ParameterError(f"wall_temperatures must be two positive numbers, got {wall_temperatures!r}")
        self.sdev = np.sqrt(self.wall_temperatures[:, None] / self.masses[None, :])  # (end, species)
        acc = np.broadcast_to(np.asarray(acceleration, dtype=float), (S,)).copy()
        if np.any(acc > 0) or not np.all(np.isfinite(acc)):
            raise ParameterError(f"acceleration must be <= 0 (towards the low end), got {acceleration!r}")
        self.accel = acc
        if driving not in DRIVINGS:
            raise ParameterError(f"driving must be one of {', '.join(DRIVINGS)}, got {driving!r}")
        if kicks not in KICKS:
            raise ParameterError(f"kicks must be one of {', '.join(KICKS)}, got {kicks!r}")
        if split not in SPLITS:
            raise ParameterError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
        self.driving, self.kicks, self.split, self.scaled = driving, kicks, split, bool(scaled)
        self._build_pairs()
        n = int(self.counts.sum())
        self.n_particles = n
        self.spec = np.repeat(np.arange(S, dtype=np.int64), self.counts)
        self.pos = np.zeros(n)
        self.vel = np.zeros((n, 3))
        seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        k_seq, v_seq = seq.spawn(2)
        self.rng_state = seed_state(k_seq)
        self.generator = np.random.default_rng(v_seq)  # initial conditions only
        self.sc = np.zeros(SK.N_SCALARS)
        self.sc[SK.SCALE] = 1.0
        self.cnt = np.zeros(SK.N_COUNTERS, dtype=np.int64)
        self.pair_cnt = np.zeros(max(self.pa.size, 1), dtype=np.int64)
        self.wall = np.zeros((2, 3))
        self.cs = np.zeros(self.n_cells * S + 1, dtype=np.int64)
        self.acc = np.zeros((self.n_cells, S, SK.N_FIELDS))
        self._work = SK.collision_scratch(n, S, self.pa.size)
        self._bufs = SK.step_buffers(n, S, self.n_cells)

    # ---- set-up ----
    def _build_pairs(self) -> None:
        S, d = self.n_species, self.dim
        bd = collision_kernel_constant(d)
        dz = self.length / self.n_cells
        rows = []
        for i in range(S):
            for j in range(i, S):
                sij = 0.5 * (self.diameters[i] + self.diameters[j])
                mi, mj = self.masses[i], self.masses[j]
                rows.append((i, j, self.weight * sij ** (d - 1) * bd / dz, self.alpha[i, j], mj / (mi + mj),
                             mi / (mi + mj), mi * mj / (mi + mj)))
        cols = list(zip(*rows))
        self.pa = np.array(cols[0], dtype=np.int64)
        self.pb = np.array(cols[1], dtype=np.int64)
        self.pref, self.alpha_p = np.array(cols[2]), np.array(cols[3])
        self.mua, self.mub, self.mred = np.array(cols[4]), np.array(cols[5]), np.array(cols[6])

    def set_state(self, pos, vel) -> None:
        """Positions (N,) in [0, L) and true velocities (N, d) of the particles, in species order
        (the first counts[0] are species 0, ...).  Velocities are stored as u = v/s with s = scale."""
        pos = np.asarray(pos, dtype=float).ravel()
        vel = np.asarray(vel, dtype=float)
        n, d = self.n_particles, self.dim
        if pos.shape != (n,) or vel.shape != (n, d):
            raise ParameterError(f"set_state needs pos ({n},) and vel ({n}, {d}), got {pos.shape} and {vel.shape}")
        if np.any(pos < 0) or np.any(pos >= self.length):
            raise ParameterError("positions must lie in [0, length)")
        self.spec = np.repeat(np.arange(self.n_species, dtype=np.int64), self.counts)
        self.pos = pos.copy()
        self.vel = np.zeros((n, 3))
        self.vel[:, :d] = vel / self.sc[SK.SCALE]
        self._reference_energy()

    def init_profile(self, z, densities, temperatures, drift=None) -> None:
        """Positions drawn from per-species density profiles and Maxwellian velocities at the local T.

        z: (M,) increasing grid spanning [0, L] (or inside it); densities: (S, M) shapes (any
        normalisation, per species); temperatures: (M,) or (S, M); drift: optional (M,) mean
        velocity along the axis.  Piecewise-linear interpolation, inverse-CDF sampling."""
        z = np.asarray(z, dtype=float)
        dens = np.atleast_2d(np.asarray(densities, dtype=float))
        T = np.broadcast_to(np.asarray(temperatures, dtype=float), (self.n_species, z.size))
        g = self.generator
        pos = np.empty(self.n_particles)
        vel = np.empty((self.n_particles, self.dim))
        start = 0
        for k in range(self.n_species):
            nk = int(self.counts[k])
            w = np.maximum(dens[k], 0.0)
            cdf = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(z))])
            if cdf[-1] <= 0:
                raise ParameterError(f"density profile of species {k} is not positive")
            zk = np.interp(g.random(nk) * cdf[-1], cdf, z)
            zk = np.clip(zk, 0.0, np.nextafter(self.length, 0.0))
            Tk = np.interp(zk, z, T[k])
            vk = g.standard_normal((nk, self.dim)) * np.sqrt(Tk / self.masses[k])[:, None]
            if drift is not None:
                vk[:, 0] += np.interp(zk, z, np.asarray(drift, dtype=float))
            pos[start:start + nk], vel[start:start + nk] = zk, vk
            start += nk
        self.set_state(pos, vel)

    def remove_drift(self) -> None:
        """Subtract the centre-of-mass velocity (all components; use for periodic boxes)."""
        m = self.masses[self.spec][:, None]
        self.vel -= (m * self.vel).sum(axis=0) / m.sum()
        self._reference_energy()

    def _reference_energy(self) -> None:
        self.sc[SK.E_REF] = float(0.5 * np.sum(self.masses[self.spec] * np.sum(self.vel ** 2, axis=1)))

    # ---- stepping ----
    def run(self, n_steps: int, dt: float, sample_every: int = 0) -> None:
        """``n_steps`` steps of length dt (scaled time in the scaled frame); sample into :attr:`acc`
        after every ``sample_every``-th step counted from the start of the replica (0: no samples)."""
        if n_steps <= 0:
            return
        if not dt > 0:
            raise ParameterError(f"dt must be > 0, got {dt!r}")
        if self.split == "paired" and self.driving == "stochastic" and sample_every % 2:
            raise ParameterError(f"split 'paired' samples once per pair of steps: sample_every must be even, got "
                                 f"{sample_every}")
        SK.run_steps(self.pos, self.vel, self.spec, self.masses, self.n_species, self.pa, self.pb, self.pref,
                     self.alpha_p, self.mua, self.mub, self.mred, self.dim, self.length, self.n_cells, self.accel,
                     self.bc, self.sdev, DRIVINGS[self.driving], KICKS[self.kicks], SPLITS[self.split], self.scaled,
                     float(dt),
                     int(n_steps), int(sample_every), self.acc, self.rng_state, self.sc, self.cnt, self.pair_cnt,
                     self.wall, self.cs, self._work, self._bufs)

    def reset_samples(self) -> None:
        self.acc[...] = 0.0
        self.cnt[SK.SAMPLES] = 0

    # ---- state access ----
    @property
    def time(self) -> float:
        """True time."""
        return float(self.sc[SK.T_REAL])

    @property
    def tau(self) -> float:
        """Scaled time (sum of the steps dt); equals :attr:`time` unless ``scaled``."""
        return float(self.sc[SK.TAU])

    @property
    def scale(self) -> float:
        """s: true velocity v = s u (1 unless ``scaled``)."""
        return float(self.sc[SK.SCALE])

    @property
    def collisions(self) -> int:
        return int(self.cnt[SK.COLLISIONS])

    @property
    def candidates(self) -> int:
        return int(self.cnt[SK.CANDIDATES])

    @property
    def samples(self) -> int:
        return int(self.cnt[SK.SAMPLES])

    @property
    def energy_lost(self) -> float:
        """Kinetic energy dissipated by collisions so far (true units)."""
        return float(self.sc[SK.E_LOST])

    @property
    def energy_injected(self) -> float:
        """Kinetic energy injected by the stochastic driving so far (true units)."""
        return float(self.sc[SK.E_INJECTED])

    @property
    def energy_pending(self) -> float:
        """Dissipated energy not yet returned: the half (``split="strang"``) or all (``"paired"``, after the
        first step of a pair) of the last step's loss that the next step returns before its collisions (true
        units; 0 with ``"lie"``)."""
        return float(np.sum(self._bufs[SK.BUF_PENDING])) * self.scale ** 2

    @property
    def energy_unreturned(self) -> float:
        """Dissipated energy in cells with a single particle, which no momentum-conserving kick can return."""
        return float(self.sc[SK.E_UNRETURNED])

    def velocities(self) -> np.ndarray:
        """True velocities (N, d), cell-sorted order (species in :attr:`spec`)."""
        return self.vel[:, :self.dim] * self.scale

    def kinetic_energy(self) -> float:
        return float(0.5 * np.sum(self.masses[self.spec] * np.sum(self.vel ** 2, axis=1))) * self.scale ** 2

    def potential_energy(self) -> float:
        """sum m_k |a_k| pos (gravity along the axis)."""
        return float(np.sum(self.masses[self.spec] * (-self.accel[self.spec]) * self.pos))

    def momentum(self) -> np.ndarray:
        return (self.masses[self.spec][:, None] * self.vel[:, :self.dim]).sum(axis=0) * self.scale

    def cell_profiles(self, acc=None) -> dict:
        """Per-cell, per-species averages from sample sums (default :attr:`acc`), in u units.

        Returns z (cell centres), dz, n [S, cells] (mean simulated count per cell / (dz) * weight:
        real number density), count [S, cells] (mean simulated count), u [S, cells, 3], T [S, cells]
        (m_k <|u - u_k|^2>/d), Tzz [S, cells] (m_k <(u_0 - u_k0)^2>), pos_mean [S, cells]."""
        a = self.acc if acc is None else acc
        ns = max(self.samples if acc is None else 1, 1)
        dz = self.length / self.n_cells
        z = (np.arange(self.n_cells) + 0.5) * dz
        N = a[:, :, SK.F_N].T  # (S, cells)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.stack([a[:, :, SK.F_U0].T, a[:, :, SK.F_U1].T, a[:, :, SK.F_U2].T], axis=-1) / N[..., None]
            uu = np.stack([a[:, :, SK.F_UU0].T, a[:, :, SK.F_UU1].T, a[:, :, SK.F_UU2].T], axis=-1) / N[..., None]
            var = uu - u ** 2
            T = self.masses[:, None] * var.sum(axis=-1) / self.dim
            Tzz = self.masses[:, None] * var[..., 0]
            pm = a[:, :, SK.F_POS].T / N
        return {"z": z, "dz": dz, "count": N / ns, "n": N / ns * self.weight / dz, "u": u, "T": T, "Tzz": Tzz,
                "pos_mean": pm}


def compile_spatial_kernels() -> float:
    """Compile (or load from cache) the kernels on a tiny system; returns the seconds it took."""
    t0 = time.perf_counter()
    for bnd in (("diffuse", "specular"), ("periodic", "periodic")):
        sim = SpatialDSMC([1.0, 2.0], [1.0, 1.2], [[0.9, 0.9], [0.9, 0.9]], 3, [8, 8], 1.0, 2, 0.1,
                          boundaries=bnd, acceleration=-1.0 if bnd[0] != "periodic" else 0.0,
                          driving="stochastic", scaled=bnd[0] == "periodic")
        sim.init_profile([0.0, 1.0], [[1.0, 1.0], [1.0, 1.0]], [1.0, 1.0])
        sim.run(2, 0.01, 1)
    return time.perf_counter() - t0
