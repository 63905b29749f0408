"""DSMC of the Boltzmann equation for the vertical column under gravity (issue 16 part 2; review Sec. 9).

The model is exactly the one of the Navier-Stokes column (:mod:`granhydro.column.steady`), so that
both descriptions solve the same problem:

* space z in [0, H], homogeneous horizontally; d-dimensional velocities (d = 2, 3).
  Units: m_2 = 1, T_bottom = 1, length H, time H/(T_bottom/m_2)^(1/2).
* gravity: both species accelerate with -g e_z, ``gravity`` = m_2 g H/T_bottom.
* density: ``particles_per_area`` N particles per unit horizontal area in sigma_2^(1-d) units,
  x_1 (of the mixture) the column-mean number fraction, so int (n_1 + n_2) dz = N/sigma_2^(d-1) and
  int n_1 dz = x_1 N/sigma_2^(d-1).  Np simulated particles (N_1 = round(x_1 Np)) each stand for
  N/Np real particles per unit area (``weight`` of :class:`.spatial.SpatialDSMC`).  Collisions use
  the local densities with sigma_ij^(d-1) B_d |g| (Eq. 2.2), as the homogeneous engine does.
* bottom (z = 0): diffuse thermal wall at T_bottom = 1, re-emission from the flux-weighted
  Maxwellian of each species' mass.  Top (z = H): ``top = "fixed"``: diffuse thermal wall at
  ``temperature_ratio``; ``"adiabatic"``: specular.
* bulk heating: ``"stochastic"``: the thermostat of Eq. (3.6) with one acceleration variance for both
  species, set locally so that heating balances cooling cell by cell: in each cell and step the
  energy the cell's collisions dissipated is returned as white-noise kicks, cell momentum unchanged
  (:func:`._spatial_kernel.kick_cell`).  Choice left open by the issue: ``kicks = "expected"``
  (default) sets the kick variance so that the *expected* energy input equals the dissipated energy:
  the white noise of Eq. (3.6) with xi^2 dt fixed by the cell's dissipation in that step.  ``"exact"``
  rescales the drawn kicks so that the input equals it exactly; the factor then depends on
  sum m v.eta, which correlates the kicks with the velocities (more for the heavier species) and
  measurably changes the physics: x1_top10 0.109 +- 0.002 against 0.141 +- 0.002 in the bundled case
  (benchmarks/dsmc_column_convergence.json).  It is kept as a documented counterexample only.  The
  white-noise rule makes the column energy random-walk (damped by conduction to the walls), a
  finite-N noise that makes T_mid the noisiest of the four numbers.  When it is returned (``split``):
  ``"paired"`` (default) in pairs of steps, (stream, collide)(stream, kick, collide, kick), each kick one
  step's dissipation, a time-symmetric composition of flight, collisions and heating whose steady state
  is second order in dt; ``"strang"`` half right after the collisions and half after the next flight
  (symmetric too, two kick passes per step); ``"lie"`` all of it right after the step's collisions, whose
  steady state is off at first order (dz_cm of the bundled case +1.25 % at the former default dt,
  benchmarks/dsmc_column_dt.json).
  ``"free"``: no bulk heating.

Outputs are in the Navier-Stokes column's units: n_i in N/H (int (n_1 + n_2) dz = 1), T in T_bottom.
Measured numbers (:class:`ColumnDSMCResult`, all with standard errors):

* x1_bottom10, x1_top10: int n_1/int (n_1 + n_2) over the bottom and top 10 % of H;
* dz_cm: <z> of species 1 minus <z> of species 2 (exact particle positions), in H;
* T_mid: the mixture T at z = H/2 (pooled over the two cells that meet there);
* temperature_jump at each diffuse wall: T_gas(wall) - T_wall, T_gas(wall) from a linear fit of the
  T profile between 2 and 6 local mean free paths from the wall (the bulk profile extrapolated
  through the Knudsen layer; ``first_cell``: the wall cell's T minus T_wall);
* profiles z, n1, n2, x1, T1, T2, T, p_zz and their standard errors.

Errors: the sampling of every replica is cut into ``blocks`` contiguous blocks; every quantity is
computed per block (ratios of block sums) and its SE is the larger of std/sqrt(B) over all blocks and
the same over pairs of merged neighbouring blocks (one Flyvbjerg-Petersen level: it grows if blocks are
still correlated).  The replica-to-replica SE is reported beside it.  Steadiness: the linear trend of
x1_bottom10 and T_mid over the blocks of each replica (pooled); a trend beyond 4 SE over the sampling
window is reported as "not steady" (e.g. a free column whose bulk collapses into a cold, dense layer).

Numerics (0 = automatic, from the initial profile, see :func:`auto_numerics`): cells (a multiple of 10,
so the 10 % layers and z = H/2 are cell boundaries), dt, particles, transient, sampling.  Their effect
is measured in scripts/dsmc_column_convergence.py (benchmarks/dsmc_column_convergence.json).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..kinetic.mixture import Mixture, ParameterError
from . import _spatial_kernel as SK
from .stats import control_variate_fit
from .spatial import SPLITS, SpatialDSMC, collision_kernel_constant, compile_spatial_kernels

__all__ = ["DEFAULTS", "ColumnDSMCResult", "auto_numerics", "run_column_dsmc", "local_mean_free_path",
           "barometric_profile", "MIN_PARTICLES_PER_CELL"]

PARTICLES_PER_CELL = 240.0  # the automatic count: T_mid and x1_top10 carry a -c/N bias, -0.22 % and -0.28 % at 240
#   in the bundled case against -1.7 % and -2.3 % at the former 30 (a 1/N fit over 15-240 per cell,
#   benchmarks/dsmc_column_particles.json, scripts/dsmc_column_particles.py): below the SE targets from ~200 on
AUTO_MAX_PARTICLES = 60000  # ... but at most this many particles per replica (thick columns: the least run, transient +
#   MIN_BLOCKS, costs ~ particles x steps per t_D, K^3; 240 per cell would make a 2D K = 40 column 81 min and a 3D
#   K = 31 one 4.4 h on 2 cores, benchmarks/dsmc_column_depth.json; the cap keeps the bundled case at 240 and
#   holds thick ones to ~(60-140) per cell, a bias of ~0.4-0.9 % that the summary reports) ...
AUTO_MIN_PARTICLES_PER_CELL = 60.0  # ... and at least this many per cell (bias ~ -0.9 %)
# relative particle-count bias x N (particles per cell) of the bundled case's 1/N fit (c/Q_inf of
# benchmarks/dsmc_column_particles.json): the estimate every run reports for its own particles per cell
BIAS_TIMES_N = {"T_mid": -0.516, "x1_top10": -0.675}
MIN_BLOCKS = 8  # adaptive sampling: at least this many blocks per replica (0.8 t_D) before the SE targets may
#   stop it, so that the blocking ladder has levels L = 1, 2 (with 4 replicas) and a run that meets its targets
#   early does not stop on one lucky SE estimate; at 240 per cell the bundled case stops after 10
# The time step (session 10, benchmarks/dsmc_column_dt.{json,png}, scripts/fig_dsmc_column_dt.py).  The heating
# was returned right after each step's collisions (split "lie": stream, collide, kick), a splitting whose steady
# state is off at first order in dt: the bundled column's dz_cm, x1_bottom10 and x1_top10 moved linearly with dt
# (chi^2 0.07-0.60 on 1 dof), by +1.25 %, -0.42 % and +0.81 % at the former dt_per_collision = 0.15.  The
# time-symmetric compositions ("strang": stream, kick/2, collide, kick/2; "paired": (stream, collide)(stream,
# kick, collide, kick)) agree with the lie runs' dt -> 0 limit within about 1 SE from dt x 2 to dt x 6 of the
# former dt.  "paired" has one kick pass per step (strang two), so it is the default, with dt 3 x the former: its
# second-order remainder in T1/T2 of a homogeneous driven mixture is +0.29 % at nu dt = 0.45 (+0.54 % at 0.6;
# benchmarks/dsmc_split_homogeneous.json), below the 0.3 % SE target of T where nu is largest
DT_PER_COLLISION = 0.45  # dt = DT_PER_COLLISION / max nu: 3 x the former 0.15; the column converged up to 6 x (0.9)
# [dsmc] keys of a column case and their defaults (0 = automatic)
DEFAULTS = {"cells": 0, "cells_per_mfp": 3.0, "dt": 0.0, "dt_per_collision": DT_PER_COLLISION, "particles": 0,
            "particles_per_cell": 0.0, "replicas": 4, "transient": 0.0, "sampling": 0.0, "block": 0.0,
            "max_sampling": 0.0, "target_se_x1": 0.005, "target_se_T": 0.003, "sample_every": 4,
            "blocks": MIN_BLOCKS, "seed": 0, "kicks": "expected", "split": "paired", "threads": 0, "control_variates": True,
            "max_wall": 0.0}
MIN_PARTICLES_PER_CELL = 5.0  # mean simulated particles per cell below which a run is refused
MIN_CELLS = 20
AUTO_TRANSIENT = 0.3  # transient = AUTO_TRANSIENT x the column's diffusion time (from a NS start)
AUTO_BLOCK = 0.1      # adaptive sampling: block length = AUTO_BLOCK x the diffusion time (~ its slowest mode's e-fold)
AUTO_MAX_SAMPLING = 5.0  # adaptive sampling stops at this many diffusion times per replica.  At the former 30
#   particles per cell the bundled case needed 8-15 (benchmarks/dsmc_column_bundled*/), so the cap was 20; at
#   240 per cell (PARTICLES_PER_CELL) the SE at fixed sampled time is ~3x smaller (about 1/sqrt(N)) and it needs 1
#   (benchmarks/dsmc_column_bundled_s10/), so 5 leaves the same room
TREND_SE = 4.0
DT_CROSSING = 2.5  # dt <= DT_CROSSING dz/v_th: a guard for cells much finer than lambda (converged at 2.7 dz per
#   step: dt x 6, and cells x 2 at dt x 3, benchmarks/dsmc_column_dt.json; the former 0.6 dated from the lie split)
CV_SUBINTERVALS = 32  # energy-noise records per block (control variates, :func:`energy_noise_controls`)
# filter time of the control, in diffusion times: the best single choice in a scan of 0.01-0.4 t_D on the
# bundled case (benchmarks/dsmc_column_bundled/statistics.json); longer filters raise the SE through
# the intercept term (their block mean is slow), several filters add nothing
CV_TAUS = (0.05,)
CV_MIN_BLOCKS = 12  # fewer pooled blocks: no control variates
PROVISIONAL_ROUNDS = 4  # provisional results after each of the first block rounds, then ...
PROVISIONAL_EVERY_S = 15.0  # ... at most this often (wall s)


class Interrupted(RuntimeError):
    """The DSMC was asked to stop (the event passed as ``stop`` was set)."""


@dataclass
class ColumnDSMCResult:
    """Outcome of :func:`run_column_dsmc` (``summary`` is JSON-ready; ``profiles`` holds arrays)."""

    summary: dict
    profiles: dict
    blocks: dict = field(repr=False, default_factory=dict)


# ----------------------------------------------------------------------------- set-up helpers

def _species(mix: Mixture):
    m = np.array([float(mix.mass_ratio), 1.0])
    sig = np.array([float(mix.size_ratio), 1.0])
    al = np.array([[float(mix.alpha_11), float(mix.alpha_12)], [float(mix.alpha_12), float(mix.alpha_22)]])
    return m, sig, al


def _mean_rel_speed(T, mi, mj, d):
    """<|g|> of two Maxwellians at T (masses mi, mj): sqrt(8T/(pi mu)) (3D), sqrt(pi T/(2 mu)) (2D)."""
    mu = mi * mj / (mi + mj)
    return np.sqrt(8.0 * T / (math.pi * mu)) if d == 3 else np.sqrt(math.pi * T / (2.0 * mu))


def local_mean_free_path(mix: Mixture, particles_per_area: float, n1, n2, T1, T2=None):
    """(lambda_k(z) [H], collision frequency nu_k(z) [1/time]) per species, Maxwellian estimates:
    nu_i = sum_j N n_j sigma_ij^(d-1) B_d <|g_ij|>, lambda_i = <|v_i|>/nu_i (n_j in N/H units)."""
    d = mix.dim
    m, sig, _ = _species(mix)
    T2 = T1 if T2 is None else T2
    n = (np.asarray(n1, float), np.asarray(n2, float))
    T = (np.maximum(np.asarray(T1, float), 1e-12), np.maximum(np.asarray(T2, float), 1e-12))
    bd = collision_kernel_constant(d)
    lam, nu = [], []
    for i in range(2):
        f = 0.0
        for j in range(2):
            sij = 0.5 * (sig[i] + sig[j])
            Tij = (m[j] * T[i] + m[i] * T[j]) / (m[i] + m[j])  # common-T estimate
            f = f + particles_per_area * n[j] * sij ** (d - 1) * bd * _mean_rel_speed(Tij, m[i], m[j], d)
        vbar = np.sqrt(8.0 * T[i] / (math.pi * m[i])) if d == 3 else np.sqrt(math.pi * T[i] / (2.0 * m[i]))
        nu.append(f)
        lam.append(vbar / np.maximum(f, 1e-300))
    return np.array(lam), np.array(nu)


def barometric_profile(mix: Mixture, gravity: float, top: str, temperature_ratio: float, points: int = 401) -> dict:
    """Starting profile without Navier-Stokes: T linear between the walls (uniform if adiabatic), each
    species isothermal-barometric in that T, n_i normalised to x_i (N/H units)."""
    z = np.linspace(0.0, 1.0, points)
    T = 1.0 + (temperature_ratio - 1.0) * z if top == "fixed" else np.ones_like(z)
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (1 / T[1:] + 1 / T[:-1]) * np.diff(z))])
    x1 = float(mix.x_1)
    out = {"z": z, "T": T}
    for k, (mk, xk) in enumerate(((float(mix.mass_ratio), x1), (1.0, 1.0 - x1))):
        w = np.exp(-mk * gravity * tau) / T
        w *= xk / np.trapezoid(w, z)
        out[f"n{k + 1}"] = w
    return out


def auto_numerics(mix: Mixture, particles_per_area: float, profile: dict, opts: dict) -> dict:
    """Cells, dt, particles, transient and sampling from a starting profile (dict z, n1, n2, T; N/H units).

    cells: the smallest multiple of 10 (>= MIN_CELLS) with dz <= min_z lambda/cells_per_mfp;
    dt: dt_per_collision / max_z nu (the mean collision time at the densest, hottest point), and
    at most dz/(3 v_th) of the lighter species' thermal speed at the hottest point;
    particles: particles_per_cell x cells if given, else PARTICLES_PER_CELL x cells capped at AUTO_MAX_PARTICLES
    but at least AUTO_MIN_PARTICLES_PER_CELL x cells; transient, sampling: AUTO_TRANSIENT and AUTO_SAMPLING times
    the column's diffusion time t_D = H^2/D, D = lambda_bar vbar/d at the mean density and T."""
    z, n1, n2, T = (np.asarray(profile[k], float) for k in ("z", "n1", "n2", "T"))
    lam, nu = local_mean_free_path(mix, particles_per_area, n1, n2, T)
    out = dict(opts)
    x = n1 / (n1 + n2)
    lam_mix = (x * lam[0] * nu[0] + (1 - x) * lam[1] * nu[1]) / (x * nu[0] + (1 - x) * nu[1])  # <|v|>/<nu>
    lam_min = float(np.min(lam_mix))
    if not out.get("cells"):
        c = int(math.ceil(float(out["cells_per_mfp"]) / lam_min / 10.0)) * 10
        out["cells"] = max(MIN_CELLS, c)
    dz = 1.0 / out["cells"]
    m_light = min(float(mix.mass_ratio), 1.0)
    vth = math.sqrt(max(float(np.max(T)), 1.0) / m_light)
    if not out.get("dt"):
        out["dt"] = min(float(out["dt_per_collision"]) / float(np.max(nu)), DT_CROSSING * dz / vth)
    if not out.get("particles"):
        if out.get("particles_per_cell"):  # asked for: exactly that many per cell
            out["particles"] = int(math.ceil(float(out["particles_per_cell"]) * out["cells"]))
        else:  # automatic: PARTICLES_PER_CELL, at most AUTO_MAX_PARTICLES, at least AUTO_MIN_PARTICLES_PER_CELL per cell
            want = min(PARTICLES_PER_CELL * out["cells"], AUTO_MAX_PARTICLES)
            out["particles"] = int(math.ceil(max(want, AUTO_MIN_PARTICLES_PER_CELL * out["cells"])))
    # diffusion time across the column at the mean state
    lam_bar, _ = local_mean_free_path(mix, particles_per_area, np.array([float(mix.x_1)]),
                                      np.array([1.0 - float(mix.x_1)]), np.array([float(np.mean(T))]))
    vbar = math.sqrt(8.0 * float(np.mean(T)) / (math.pi * max(float(mix.mass_ratio), 1.0)))
    t_diff = mix.dim / (float(np.max(lam_bar)) * vbar)
    out["diffusion_time"] = t_diff
    if not out.get("transient"):
        out["transient"] = AUTO_TRANSIENT * t_diff
    if not out.get("block"):
        out["block"] = AUTO_BLOCK * t_diff
    if not out.get("max_sampling"):
        out["max_sampling"] = AUTO_MAX_SAMPLING * t_diff
    out["lambda_min_start"] = lam_min
    return out


# ----------------------------------------------------------------------------- statistics

def _block_quantities(acc: np.ndarray, samples: int, m: np.ndarray, d: int, np_total: int) -> dict:
    """Derived profiles and scalars from one block's sample sums acc[cell, species, field]."""
    C = acc.shape[0]
    dz = 1.0 / C
    N = acc[:, :, SK.F_N]  # (C, 2)
    Ns = np.maximum(N, 1e-300)
    ntot = N.sum(axis=1)
    u = np.stack([acc[:, :, SK.F_U0], acc[:, :, SK.F_U1], acc[:, :, SK.F_U2]], axis=-1)  # sums
    uu = np.stack([acc[:, :, SK.F_UU0], acc[:, :, SK.F_UU1], acc[:, :, SK.F_UU2]], axis=-1)
    # species temperatures about their own mean velocity
    var_k = uu / Ns[..., None] - (u / Ns[..., None]) ** 2
    Tk = m[None, :] * var_k.sum(axis=-1) / d  # (C, 2)
    # mixture temperature about the mass-weighted mean velocity
    M = (m[None, :] * N).sum(axis=1)
    P = (m[None, :, None] * u).sum(axis=1)  # (C, 3)
    E2 = (m[None, :, None] * uu).sum(axis=1)  # (C, 3)
    with np.errstate(invalid="ignore", divide="ignore"):
        var_mix = E2 - P ** 2 / M[:, None]  # sum m (u - U)^2 per component
        T = var_mix.sum(axis=1) / (d * ntot)
        pzz = var_mix[:, 0] / samples / (np_total * dz)  # p_zz in N T_b/H units
        n = N / samples / (np_total * dz)
        x1 = N[:, 0] / ntot
    nb = C // 10
    x1b = N[:nb, 0].sum() / ntot[:nb].sum()
    x1t = N[-nb:, 0].sum() / ntot[-nb:].sum()
    zc = acc[:, :, SK.F_POS].sum(axis=0) / N.sum(axis=0)
    h = C // 2
    Tmid = var_mix[h - 1:h + 1].sum() / (d * ntot[h - 1:h + 1].sum())
    return {"n1": n[:, 0], "n2": n[:, 1], "x1": x1, "T1": Tk[:, 0], "T2": Tk[:, 1], "T": T, "p": pzz,
            "x1_bottom10": x1b, "x1_top10": x1t, "dz_cm": zc[0] - zc[1], "T_mid": Tmid}


SE_MIN_BLOCKS = 12  # blocking analysis: coarsest level kept has at least this many pooled blocks
SE_REPLICA_LEVEL = 3  # from this many replicas the replica level (one group per replica) joins the ladder


def _se(vals: np.ndarray, rep_index=None) -> np.ndarray:
    """Standard error of the mean of block values (axis 0) by a blocking analysis (Flyvbjerg & Petersen,
    J. Chem. Phys. 91, 461 (1989)): neighbouring blocks of each replica are merged in groups of
    L = 1, 2, 4, ... (never across replicas, ``rep_index`` = the replica of each block), the SE
    std/sqrt(B_L) is taken at every level with at least SE_MIN_BLOCKS pooled groups (at least 2), and
    the largest is returned.  It grows with L while the groups are still correlated; measured on the
    bundled case (55 blocks x 4 replicas) it rises 1.4-1.6x from L = 1 to L = 16 for x1 and T_mid, the
    size of the replica-to-replica scatter, which the single-level SE missed.  With at least
    SE_REPLICA_LEVEL replicas the last level, one group per replica (the replica means, R - 1 degrees of
    freedom), joins the ladder: it is the only level that sees correlations longer than the coarsest
    block, and independent seeds showed them (the scatter of x1_bottom10 and dz_cm over 6 seeds 1.7 and
    2.0 times the blocking SE; benchmarks/dsmc_column_seeds.json, scripts/dsmc_column_seeds.py)."""
    vals = np.asarray(vals, dtype=float)
    B = vals.shape[0]
    if B < 2:
        return np.full(vals.shape[1:], np.nan)
    rep = np.zeros(B, dtype=int) if rep_index is None else np.asarray(rep_index)
    groups = [vals[rep == r] for r in np.unique(rep)]
    best = None
    L = 1
    while True:
        merged = [g[: (g.shape[0] // L) * L].reshape(-1, L, *g.shape[1:]).mean(axis=1) for g in groups
                  if g.shape[0] >= L]
        m = np.concatenate(merged, axis=0) if merged else np.zeros((0, *vals.shape[1:]))
        if m.shape[0] < max(2, SE_MIN_BLOCKS if L > 1 else 2):
            break
        se = np.std(m, axis=0, ddof=1) / math.sqrt(m.shape[0])
        best = se if best is None else np.fmax(best, se)
        L *= 2
    if len(groups) >= SE_REPLICA_LEVEL and all(g.shape[0] > 0 for g in groups):
        means = np.stack([g.mean(axis=0) for g in groups])
        se = np.std(means, axis=0, ddof=1) / math.sqrt(means.shape[0])
        best = se if best is None else np.fmax(best, se)
    return best


def _temperature_jump(z, T, lam, wall_z: float, wall_T: float) -> dict:
    """T_gas(wall) - T_wall: linear fit of T over 2-6 local mean free paths from the wall, extrapolated."""
    dist = np.abs(z - wall_z)
    l0 = float(lam[0] if wall_z == 0.0 else lam[-1])
    sel = (dist >= 2.0 * l0) & (dist <= max(6.0 * l0, dist.min() + 4 * (z[1] - z[0])))
    sel &= dist <= 0.3
    first = float((T[0] if wall_z == 0.0 else T[-1]) - wall_T)
    if sel.sum() < 3:
        return {"extrapolated": None, "first_cell": first, "fit_range_mfp": [2.0, 6.0]}
    c = np.polyfit(z[sel], T[sel], 1)
    return {"extrapolated": float(np.polyval(c, wall_z) - wall_T), "first_cell": first, "fit_range_mfp": [2.0, 6.0],
            "wall_mean_free_path": l0}


# ----------------------------------------------------------------------------- the run

class _Replica:
    """One replica: its SpatialDSMC, the transient, and blocks of samples (run in a worker thread)."""

    def __init__(self, mix, driving, ppa, gravity, top, t_ratio, num, prof, seq):
        m, sig, al = _species(mix)
        npt = int(num["particles"])
        n1 = min(max(int(round(float(mix.x_1) * npt)), 1), npt - 1)
        self.counts = (n1, npt - n1)
        self.sim = SpatialDSMC(m, sig, al, mix.dim, [n1, npt - n1], 1.0, int(num["cells"]), ppa / npt,
                               boundaries=("diffuse", "diffuse" if top == "fixed" else "specular"),
                               wall_temperatures=(1.0, t_ratio if top == "fixed" else 1.0), acceleration=-gravity,
                               driving=driving, kicks=num["kicks"], split=num["split"], seed=seq)
        self.sim.init_profile(prof["z"], [prof["n1"], prof["n2"]], prof["T"])
        self.num = num
        self.blocks = []
        self.quantities = []  # per block: _block_quantities of its sums (computed once)
        self.cv_cache = {}  # energy_noise_controls state of this replica
        self.masses, self.dim = m, mix.dim
        self.noise = []  # per block: (steps, D increment) of each sub-interval
        self.wall_time = 0.0
        self.transient_time = 0.0
        self.sampling_time = 0.0

    def _energy_imbalance(self) -> float:
        """Thermostat input minus the dissipation it was asked to return so far (the martingale D)."""
        sim = self.sim
        return sim.energy_injected + sim.energy_pending - sim.energy_lost + sim.energy_unreturned

    def _steps(self, n, sample_every, tick, stop, chunk=None, record=None):
        chunk = max(sample_every, int(self.num["chunk_steps"])) if chunk is None else chunk
        done = 0
        while done < n:
            k = min(chunk, n - done)
            d0 = self._energy_imbalance() if record is not None else 0.0
            self.sim.run(k, float(self.num["dt"]), sample_every)
            if record is not None:
                record.append((k, self._energy_imbalance() - d0))
            done += k
            tick(k)
            if stop is not None and stop.is_set():
                raise Interrupted("DSMC interrupted")

    def transient(self, n_steps, tick, stop):
        t0 = time.perf_counter()
        self._steps(n_steps, 0, tick, stop)
        self.transient_time = n_steps * float(self.num["dt"])
        self.collisions_transient = self.sim.collisions
        self.wall0 = self.sim.wall.copy()
        self.el0, self.ei0 = self.sim.energy_lost, self.sim.energy_injected
        self.wall_time += time.perf_counter() - t0

    def block(self, n_steps, tick, stop):
        t0 = time.perf_counter()
        se = int(self.num["sample_every"])
        self.sim.reset_samples()
        rec = []
        sub = max(se, (n_steps // CV_SUBINTERVALS) // se * se)
        self._steps(n_steps, se, tick, stop, chunk=sub, record=rec)
        self.blocks.append((self.sim.acc.copy(), self.sim.samples))
        self.quantities.append(_block_quantities(self.blocks[-1][0], self.blocks[-1][1], self.masses, self.dim,
                                                 int(self.num["particles"])))
        self.noise.append(np.array(rec, dtype=float))
        self.sampling_time += n_steps * float(self.num["dt"])
        self.wall_time += time.perf_counter() - t0

    def record(self) -> dict:
        sim, ts = self.sim, max(self.sampling_time, 1e-300)
        return {"blocks": self.blocks, "quantities": self.quantities, "cv_cache": self.cv_cache, "noise": self.noise, "collisions": sim.collisions, "collisions_transient": self.collisions_transient,
                "candidates": sim.candidates, "wall_time": self.wall_time, "counts": self.counts,
                "steps": int(sim.cnt[SK.STEPS]), "wall_flux": ((sim.wall - self.wall0) / ts).tolist(),
                "energy_lost_rate": (sim.energy_lost - self.el0) / ts,
                "energy_injected_rate": (sim.energy_injected - self.ei0) / ts,
                "energy_unreturned": sim.energy_unreturned, "lone_cells": int(sim.cnt[SK.LONE_CELLS]),
                "sampling_time": self.sampling_time, "transient_time": self.transient_time}


def _targets_met(reps, mix, npt, opts, driving) -> bool:
    m, _, _ = _species(mix)
    keys = ("x1_bottom10", "x1_top10", "T_mid")
    vals = {k: [] for k in keys}
    for r in reps:
        for q in r.quantities:
            for k in vals:
                vals[k].append(q[k])
    ctrl = _controls([r.noise for r in reps], float(opts["dt"]), float(opts["diffusion_time"]), driving, opts,
                     [r.cv_cache for r in reps])
    rep_index = np.concatenate([np.full(len(r.blocks), i) for i, r in enumerate(reps)])
    for k, tgt in (("x1_bottom10", opts["target_se_x1"]), ("x1_top10", opts["target_se_x1"]),
                   ("T_mid", opts["target_se_T"])):
        v = np.array(vals[k])
        _, err, _ = _estimate(v, float(np.mean(v)), ctrl, rep_index)
        if not float(err) <= tgt * abs(float(np.mean(v))):
            return False
    return True


def energy_noise_controls(noise: list, dt: float, taus, cache: dict | None = None) -> np.ndarray:
    """Control variates of one replica's blocks from its thermostat energy noise (zero mean, exactly).

    With ``kicks = "expected"`` the energy a cell's kicks inject, a^2 A + a B (:func:`._spatial_kernel.kick_cell`),
    has the conditional mean E = the energy the cell's collisions dissipated in that step, so the running
    imbalance D(t) = injected - dissipated + unreturned (lone cells) is a martingale: its increments dD
    have mean zero given the past.  This noise is what makes the column energy random-walk (the
    finite-N fluctuation that dominates the SE of T_mid).  Filtered by deterministic kernels,
    F_tau(t) = int_0^t exp(-(t - s)/tau) dD(s) (one per tau of ``taus``), and time-averaged over each
    block, it gives block values c_b with E[c_b] = 0 exactly, correlated with the block's T and x1
    (the column's response to the energy it was given).  ``noise``: per block, rows (steps, dD) of
    its sub-intervals.  Returns (blocks, len(taus)), in energy per simulated particle set.
    ``cache``: a dict kept by the caller for one replica whose ``noise`` only grows (the run-to-target
    loop): the filter state and the rows of the blocks already done are reused, the same numbers."""
    taus = np.asarray(taus, dtype=float)
    F = np.zeros(taus.size)
    out = np.zeros((len(noise), taus.size))
    start = 0
    if cache is not None and cache.get("key") == (float(dt), tuple(taus)) and cache.get("n", 0) <= len(noise):
        start = cache["n"]
        out[:start] = cache["out"][:start]
        F = cache["F"].copy()
    for b in range(start, len(noise)):
        rec = noise[b]
        acc = np.zeros(taus.size)
        total = 0.0
        for steps, dD in np.asarray(rec, dtype=float).reshape(-1, 2):
            h = steps * dt
            Fn = F * np.exp(-h / taus) + dD  # dD lumped at the end of its sub-interval
            acc += 0.5 * h * (F + Fn)       # trapezoid time average over the sub-interval
            total += h
            F = Fn
        out[b] = acc / max(total, 1e-300)
    if cache is not None:
        cache.update(key=(float(dt), tuple(taus)), n=len(noise), out=out.copy(), F=F.copy())
    return out


def _controls(noise_per_replica: list, dt: float, diffusion_time: float, driving: str, opts: dict, caches=None):
    """Pooled (blocks, p) controls in the block order of the replicas, or None when not used (``caches``: one
    dict per replica for :func:`energy_noise_controls`)."""
    if driving != "stochastic" or not opts.get("control_variates", True):
        return None
    taus = [t * diffusion_time for t in CV_TAUS]
    caches = caches if caches is not None else [None] * len(noise_per_replica)
    parts = [energy_noise_controls(n, dt, taus, cache=c) for n, c in zip(noise_per_replica, caches) if len(n)]
    if not parts:
        return None
    c = np.concatenate(parts, axis=0)
    return c if c.shape[0] >= CV_MIN_BLOCKS else None


def _estimate(vals: np.ndarray, total_value, ctrl, rep_index=None):
    """(value, SE, fit or None): the ratio-of-totals estimate, corrected by the control variates if given.

    SE: :func:`_se` of the block values (plain) or of the residual blocks times the dof factor (controls)."""
    if ctrl is None or ctrl.shape[0] != vals.shape[0]:
        return total_value, _se(vals, rep_index), None
    fit = control_variate_fit(vals, ctrl)
    return total_value - fit.shift, _se(fit.residuals, rep_index) * fit.dof_factor, fit


def run_column_dsmc(mixture: Mixture, *, driving: str = "stochastic", particles_per_area: float = 10.0,
                    gravity: float = 1.0, top: str = "fixed", temperature_ratio: float = 0.5,
                    initial: dict | None = None, options: dict | None = None, progress: bool = False,
                    stop: threading.Event | None = None, on_block=None) -> ColumnDSMCResult:
    """DSMC of the column (module docstring).  ``options``: the [dsmc] keys (``DEFAULTS``; 0 = auto).

    ``initial``: a starting profile (dict z, n1, n2, T in N/H and T_bottom units, e.g. the
    Navier-Stokes BVP solution); default :func:`barometric_profile`.  Replicas (seeds spawned from
    ``seed``) run in ``threads`` threads (0: one per core, at most the replicas).
    Sampling: ``sampling`` > 0 fixes the sampled time per replica (cut into ``blocks`` blocks);
    ``sampling`` = 0 samples block after block (each ``block`` long, every replica in parallel) until
    the SEs of x1_bottom10 and x1_top10 are <= ``target_se_x1`` and that of T_mid <= ``target_se_T``
    (relative), with at least ``blocks`` blocks per replica and at most ``max_sampling`` per replica.
    ``on_block``: called after every block round with the provisional :class:`ColumnDSMCResult` of
    the blocks so far (the same analysis, on fewer blocks), while the run goes on; an error in the
    provisional analysis is logged and does not stop the run.
    """
    if driving not in ("stochastic", "free"):
        raise ParameterError(f"driving must be 'stochastic' or 'free', got {driving!r}")
    if top not in ("fixed", "adiabatic"):
        raise ParameterError(f"top must be 'fixed' or 'adiabatic', got {top!r}")
    if not particles_per_area > 0:
        raise ParameterError(f"particles_per_area must be > 0, got {particles_per_area!r}")
    x1 = float(mixture.x_1)
    if not 0.0 < x1 < 1.0:
        raise ParameterError(f"x_1 (column mean) must lie in (0, 1), got {x1:g}")
    opts = {**DEFAULTS, **(options or {})}
    if opts["kicks"] not in ("expected", "exact"):
        raise ParameterError(f"dsmc.kicks must be 'expected' or 'exact', got {opts['kicks']!r}")
    if opts["split"] not in SPLITS:
        raise ParameterError(f"dsmc.split must be {' or '.join(repr(k) for k in SPLITS)}, got {opts['split']!r}")
    if opts["split"] == "paired" and driving == "stochastic" and int(opts["sample_every"]) % 2:
        raise ParameterError(f"dsmc.sample_every must be even with dsmc.split = 'paired' (one sample per pair of "
                             f"steps), got {opts['sample_every']}")
    prof0 = initial if initial is not None else barometric_profile(mixture, gravity, top, temperature_ratio)
    num = auto_numerics(mixture, particles_per_area, prof0, opts)
    if num["cells"] % 10:
        raise ParameterError(f"dsmc.cells must be a multiple of 10 (the 10 % layers are whole cells), got {num['cells']}")
    per_cell = num["particles"] / num["cells"]
    if per_cell < MIN_PARTICLES_PER_CELL:
        raise ParameterError(f"dsmc.particles = {num['particles']} gives {per_cell:.3g} particles per cell over "
                             f"{num['cells']} cells; at least {MIN_PARTICLES_PER_CELL:g} are needed")
    if min(round(x1 * num["particles"]), num["particles"] - round(x1 * num["particles"])) < 10:
        raise ParameterError(f"dsmc.particles = {num['particles']} leaves fewer than 10 particles of one species "
                             f"at x1 = {x1:g}")
    compile_time = compile_spatial_kernels()
    R = int(num["replicas"])
    import os
    nthreads = min(R, int(num["threads"]) or (os.cpu_count() or 1))
    dt = float(num["dt"])
    se = int(num["sample_every"])
    n_tr = int(math.ceil(num["transient"] / dt))
    adaptive = not num["sampling"] > 0
    n_blk_min = int(num["blocks"])
    if adaptive:
        steps_blk = max(se, int(math.ceil(num["block"] / dt / se)) * se)
        n_blk_max = max(n_blk_min, int(math.ceil(num["max_sampling"] / (steps_blk * dt))))
    else:
        steps_blk = max(se, int(math.ceil(num["sampling"] / dt / n_blk_min / se)) * se)
        n_blk_max = n_blk_min
    num["block_time"] = steps_blk * dt
    num["chunk_steps"] = max(se, (max(1, (n_tr + n_blk_min * steps_blk) // 100) // se) * se)
    lock = threading.Lock()
    bar = None
    if progress:
        import sys

        from tqdm import tqdm
        bar = tqdm(total=R * (n_tr + n_blk_min * steps_blk), unit="step", unit_scale=True, file=sys.stderr,
                   desc="dsmc column", leave=False)

    def tick(k):
        if bar is not None:
            with lock:
                bar.update(k)

    seeds = np.random.SeedSequence(int(num["seed"])).spawn(R)
    t0 = time.perf_counter()
    reps = [_Replica(mixture, driving, float(particles_per_area), float(gravity), top, float(temperature_ratio), num,
                     prof0, s) for s in seeds]
    reached = None
    last_prov = [t0]
    try:
        with ThreadPoolExecutor(max_workers=nthreads) as ex:
            list(ex.map(lambda r: r.transient(n_tr, tick, stop), reps))
            nb = 0
            while nb < n_blk_max:
                list(ex.map(lambda r: r.block(steps_blk, tick, stop), reps))
                nb += 1
                if adaptive and nb >= n_blk_min:
                    reached = _targets_met(reps, mixture, int(num["particles"]), num, driving)
                    if reached:
                        break
                    if float(num["max_wall"]) > 0 and time.perf_counter() - t0 >= float(num["max_wall"]):
                        num["stopped_by_wall_clock"] = True
                        break
                    if bar is not None:
                        with lock:
                            bar.total += R * steps_blk
                            bar.refresh()
                # the run goes on: the blocks so far, provisionally (every round for the first PROVISIONAL_ROUNDS, then
                # at most every PROVISIONAL_EVERY_S: a full analysis of all blocks per round grew to ~20 % of the run)
                if on_block is not None and nb < n_blk_max and (
                        nb <= PROVISIONAL_ROUNDS or time.perf_counter() - last_prov[0] >= PROVISIONAL_EVERY_S):
                    last_prov[0] = time.perf_counter()
                    _provisional(on_block, mixture, driving, particles_per_area, gravity, top, temperature_ratio,
                                 {**num, "blocks_done": nb, "adaptive": adaptive, "targets_reached": None,
                                  "block_time": steps_blk * dt, "blocks_max": n_blk_max}, reps,
                                 time.perf_counter() - t0, compile_time,
                                 nthreads)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    num["blocks_done"] = nb
    num["adaptive"] = adaptive
    num["targets_reached"] = reached
    outs = [r.record() for r in reps]
    return _analyse(mixture, driving, float(particles_per_area), float(gravity), top, float(temperature_ratio), num,
                    outs, wall, compile_time, nthreads)


def _provisional(on_block, mix, driving, ppa, gravity, top, t_ratio, num, reps, wall, compile_time, nthreads) -> None:
    """``on_block(result of the blocks so far)``; a failing provisional analysis is logged, not raised."""
    try:
        res = _analyse(mix, driving, float(ppa), float(gravity), top, float(t_ratio), num, [r.record() for r in reps],
                       wall, compile_time, nthreads)
    except (ValueError, ArithmeticError, IndexError, np.linalg.LinAlgError) as exc:
        logging.getLogger(__name__).warning("provisional analysis after %d blocks failed: %s", num["blocks_done"], exc)
        return
    on_block(res)


def _analyse(mix, driving, ppa, gravity, top, t_ratio, num, outs, wall, compile_time, nthreads) -> ColumnDSMCResult:
    m, _, _ = _species(mix)
    d = mix.dim
    npt = int(num["particles"])
    per_block = []
    rep_index = []
    total = None
    tot_samples = 0
    for r, o in enumerate(outs):
        qs = o.get("quantities")
        for b, (acc, ns) in enumerate(o["blocks"]):
            per_block.append(qs[b] if qs is not None and b < len(qs) else _block_quantities(acc, ns, m, d, npt))
            rep_index.append(r)
            total = acc.copy() if total is None else total + acc
            tot_samples += ns
    keys_prof = ("n1", "n2", "x1", "T1", "T2", "T", "p")
    keys_sc = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")
    allq = _block_quantities(total, tot_samples, m, d, npt)
    rep_index = np.array(rep_index)
    C = int(num["cells"])
    z = (np.arange(C) + 0.5) / C
    ctrl = _controls([o["noise"] for o in outs], float(num["dt"]), float(num["diffusion_time"]), driving, num,
                     [o.get("cv_cache") for o in outs])
    prof = {"z": z}
    for k in keys_prof:
        vals = np.array([b[k] for b in per_block])
        prof[k], prof[k + "_se"], _ = _estimate(vals, allq[k], ctrl, rep_index)
    res = {}
    cv_info = {}
    trend = {}
    series = {}
    for k in keys_sc:
        vals = np.array([b[k] for b in per_block])
        series[k] = [vals[rep_index == r].tolist() for r in range(len(outs))]
        value, err, fit = _estimate(vals, float(allq[k]), ctrl, rep_index)
        res[k] = float(value)
        res[k + "_se"] = float(err)
        resid = vals if fit is None else fit.residuals
        if fit is not None:
            res[k + "_plain"] = float(allq[k])
            res[k + "_plain_se"] = float(_se(vals, rep_index))
            cv_info[k] = {"variance_ratio": float(fit.variance_ratio), "shift": float(fit.shift)}
        reps = np.array([resid[rep_index == r].mean() for r in range(len(outs))])
        res[k + "_replica_se"] = float(np.std(reps, ddof=1) / math.sqrt(len(reps))) if len(reps) > 1 else None
        # trend over the blocks of each replica (pooled slope, per block), times the window; on the block values
        # corrected by the control variates where they apply (the thermostat's energy noise makes T_mid wander
        # on the column's diffusion time, a slow drift of either sign that is not a missing steady state: the
        # bundled case's plain T_mid blocks rose by 0.03, 5 "SE", over its 8 blocks at session 10's defaults)
        nb = int(num["blocks_done"])
        if nb >= 3:
            x = np.arange(nb) - 0.5 * (nb - 1)
            slopes = [np.polyfit(x, resid[rep_index == r], 1)[0] for r in range(len(outs))]
            change = float(np.mean(slopes) * nb)
            change_se = float(np.std(slopes, ddof=1) / math.sqrt(len(slopes)) * nb) if len(slopes) > 1 else None
            trend[k] = {"change_over_sampling": change, "change_se": change_se}
    steady = all(t["change_se"] is None or abs(t["change_over_sampling"]) <= TREND_SE * max(t["change_se"],
                 res[k + "_se"]) for k, t in trend.items())
    # mixture mean free path <|v|>/<nu> at the measured n_i and mixture T (as in auto_numerics)
    n1p, n2p = np.maximum(prof["n1"], 1e-12), np.maximum(prof["n2"], 1e-12)
    Tm = np.nan_to_num(prof["T"], nan=1.0)
    lam, nu = local_mean_free_path(mix, ppa, n1p, n2p, Tm)
    xx = n1p / (n1p + n2p)
    lam_mix = (xx * lam[0] * nu[0] + (1 - xx) * lam[1] * nu[1]) / (xx * nu[0] + (1 - xx) * nu[1])
    dz = 1.0 / C
    jumps = {"bottom": _temperature_jump(z, prof["T"], lam_mix, 0.0, 1.0)}
    jumps["top"] = (_temperature_jump(z, prof["T"], lam_mix, 1.0, t_ratio) if top == "fixed"
                    else {"extrapolated": None, "first_cell": None, "note": "specular (adiabatic) top: no wall temperature"})
    coll = int(sum(o["collisions"] for o in outs))
    coll_s = coll / wall if wall > 0 else None
    n1, n2 = outs[0]["counts"]
    wf = np.mean([o["wall_flux"] for o in outs], axis=0)
    summary = {
        **res,
        "temperature_jump": jumps,
        "control_variates": {"used": ctrl is not None, "per_key": cv_info,
                             "filter_times": [t * float(num["diffusion_time"]) for t in CV_TAUS],
                             "note": "block means corrected by the thermostat energy noise (zero mean): "
                                     "granhydro.dsmc.column.energy_noise_controls; _plain keys: without; "
                                     "variance_ratio = 1 - R^2 of the block regression"},
        "block_series": {"values": series, "block_time": float(num["block_time"]),
                         "note": "per replica, the block values in time order (after the transient)"},
        "steady": {"steady": bool(steady), "trend": trend, "criterion": f"|trend over the sampling window| <= "
                   f"{TREND_SE:g} SE for x1_bottom10, x1_top10, dz_cm, T_mid"},
        "collisions": coll,
        "collisions_per_second": coll_s,
        "collisions_per_second_per_thread": None if coll_s is None else coll_s / nthreads,
        "wall_time_s": wall,
        "compile_time_s": compile_time,
        "threads": nthreads,
        "candidates": int(sum(o["candidates"] for o in outs)),
        "numerics": {"cells": C, "dz": dz, "dt": float(num["dt"]), "particles": npt, "particles_species": [n1, n2],
                     "x1_simulated": n1 / npt, "particles_per_cell": npt / C, "replicas": len(outs),
                     "particle_count_bias_estimate": {**{k: b / (npt / C) for k, b in BIAS_TIMES_N.items()},
                                                      "source": "the 1/N fit of the bundled case (benchmarks/"
                                                                "dsmc_column_particles.json) at this run's particles "
                                                                "per cell; scripts/dsmc_column_particles.py measures it "
                                                                "for any case"},
                     "blocks_per_replica": int(num["blocks_done"]), "block_time": float(num["block_time"]),
                     "blocks_max_per_replica": int(num.get("blocks_max", num["blocks_done"])),
                     "adaptive_sampling": bool(num["adaptive"]), "target_se_reached": num["targets_reached"],
                     "stopped_by_wall_clock": bool(num.get("stopped_by_wall_clock", False)),
                     "max_wall": float(num["max_wall"]),
                     "target_se": {"x1_bottom10/x1_top10": float(num["target_se_x1"]), "T_mid": float(num["target_se_T"])}, "transient": outs[0]["transient_time"],
                     "sampling_per_replica": outs[0]["sampling_time"], "sample_every": int(num["sample_every"]),
                     "kicks": num["kicks"], "split": num["split"], "diffusion_time_estimate": float(num["diffusion_time"]),
                     "steps_per_replica": outs[0]["steps"],
                     "min_mean_free_path_over_dz": float(np.min(lam_mix) / dz),
                     "max_dt_times_collision_frequency": float(np.max(nu) * num["dt"]),
                     "collisions_per_particle": coll / (npt * len(outs)),
                     "auto_rules": "cells: dz <= min lambda/cells_per_mfp (multiple of 10); dt = dt_per_collision/max nu "
                                   f"(<= {DT_CROSSING:g} dz/v_th); split {num['split']}; particles = {PARTICLES_PER_CELL:g} x cells, at most {AUTO_MAX_PARTICLES:g}, at least "
                                   f"{AUTO_MIN_PARTICLES_PER_CELL:g} x cells (or particles_per_cell x cells if given); transient/sampling = "
                                   f"{AUTO_TRANSIENT:g} x the diffusion time d/(lambda vbar); sampling adaptive in blocks of "
                                   f"{AUTO_BLOCK:g} diffusion times until the target SEs (at most {AUTO_MAX_SAMPLING:g})"},
        "energy": {"collisional_loss_rate": float(np.mean([o["energy_lost_rate"] for o in outs])),
                   "thermostat_input_rate": float(np.mean([o["energy_injected_rate"] for o in outs])),
                   "wall_input_rate": {"bottom": float(wf[0][SK.W_ENERGY]), "top": float(wf[1][SK.W_ENERGY])},
                   "unreturned_fraction": float(sum(o["energy_unreturned"] for o in outs)
                                                / max(sum(o["energy_lost_rate"] * o["sampling_time"] for o in outs),
                                                      1e-300)),
                   "units": "rates per unit time per simulated particle set (N/Np real particles per area each)"},
        "pressure": {"bottom_wall": float(wf[0][SK.W_MOMENTUM]) * ppa / npt,
                     "top_wall": float(wf[1][SK.W_MOMENTUM]) * ppa / npt,
                     "weight_per_area": float(gravity * ppa * (float(mix.x_1) * m[0] + (1 - float(mix.x_1)) * m[1])),
                     "note": "momentum per unit time and area given to each wall (the wall pressures) and the column "
                             "weight per area, all in T_b/(H sigma_2^(d-1)); steady state: bottom - top = weight"},
    }
    # coarse profiles (for the segregation verdict: derivatives of ln T and ln p from ~40-80 bins)
    f = max(k for k in range(1, C + 1) if C % k == 0 and C // k >= 40) if C >= 40 else 1
    coarse_b = [_block_quantities(_rebin(acc, f), ns, m, d, npt) for o in outs for acc, ns in o["blocks"]]
    coarse_all = _block_quantities(_rebin(total, f), tot_samples, m, d, npt)
    coarse = {"z": (np.arange(C // f) + 0.5) / (C // f), "factor": f}
    for k in keys_prof:
        coarse[k], coarse[k + "_se"], _ = _estimate(np.array([b[k] for b in coarse_b]), coarse_all[k], ctrl, rep_index)
    return ColumnDSMCResult(summary=summary, profiles=prof, blocks={"rep_index": rep_index, "coarse": coarse,
                                                                    "controls": ctrl, "per_block": per_block,
                                                                    "noise": [o["noise"] for o in outs]})


def _rebin(acc: np.ndarray, f: int) -> np.ndarray:
    """Sum sample sums over groups of f neighbouring cells."""
    C = acc.shape[0]
    return acc.reshape(C // f, f, *acc.shape[1:]).sum(axis=1)
