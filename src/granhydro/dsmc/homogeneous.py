"""Homogeneous states by DSMC: T_1/T_2, zeta*, cumulants c_i and velocity distributions.

Measured quantities (each with a jackknife standard error over blocks of all replicas):
  * temperature_ratio gamma = T_1/T_2, T_i = m_i <v^2>_i/d (Eq. 2.7);
  * cooling_rate zeta* = zeta/nu0 = (energy lost per unit time)/((d/2) n T nu0(T)), the same
    reduced rate as ``granhydro transport`` (Eq. 2.7.2, nu0 = n sigma_12^(d-1) v0); for the
    stochastic thermostat it equals the heating rate that keeps the state steady;
  * cumulants c_i = 2 a_2,i in the review's convention (Eq. 3.4): <V^4>_i = (1 + c_i/2) d(d+2)
    (T_i/m_i)^2, i.e. c_i = 2[<V^4>_i/(d(d+2)(T_i/m_i)^2) - 1];
  * the speed distributions Phi_i(c) and the marginal component distributions of c = v/v0(T)
    (histograms), against the Maxwellian and first-Sonine forms (Eq. 3.4).

Free cooling ("free") is measured in the scaled velocity c = v/v0(t): the gas energy is held
fixed by a global velocity factor, i.e. continuous rescaling, which is exactly the Gaussian
thermostat (3.5) (review below Eq. 3.5); "free" and "gaussian" therefore give the same numbers.

Errors: every replica's run is cut into blocks of at least ``MIN_BLOCK`` chunks (a chunk is N
collisions, 2 per particle, much longer than the correlation time of T_1/T_2); ratios are
formed from block sums and the error is the delete-one-block jackknife over all blocks of all
replicas.  ``tests/dsmc/test_homogeneous.py`` checks that this error covers the scatter of
independent seeds.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np

from ..kinetic import homogeneous_state
from ..kinetic.mixture import DRIVINGS, Mixture, ParameterError
from . import _kernel as K
from .engine import Simulation, compile_kernels, thermostat_for
from .stats import batch_blocks, jackknife, pool_replicas

__all__ = ["DSMCResult", "run_homogeneous", "provisional_record", "DEFAULTS", "jackknife"]

log = logging.getLogger(__name__)

DEFAULTS = {"particles": 10_000, "collisions": 10_000_000, "replicas": 8, "warmup": 30.0, "blocks": 16,
            "seed": 0, "bins": 100}
MIN_BLOCK = 8  # chunks (of N collisions each) per block at least
POLL_S = 0.25  # seconds between looks at the replicas' progress (provisional estimates)
MIN_PROVISIONAL_BLOCKS = 4  # a jackknife SE from fewer blocks is itself too uncertain to show


@dataclass(frozen=True)
class DSMCResult:
    """A DSMC homogeneous state with statistical errors (rates in units of nu0)."""

    inputs: dict
    temperature_ratio: float
    temperature_ratio_error: float
    cooling_rate: float
    cooling_rate_error: float
    cumulants: tuple[float, float]
    cumulants_error: tuple[float, float]
    gamma_i: tuple[float, float]
    theory: dict
    collisions: int
    collisions_per_second: float
    wall_time_s: float
    compile_time_s: float
    blocks: int
    acceptance: float
    majorant_exceeded: int
    distributions: dict = field(repr=False)
    replica_temperature_ratios: tuple = field(repr=False, default=())

    def as_dict(self, distributions: bool = False) -> dict:
        """The stable JSON record (``distributions`` adds the histograms)."""
        rec = {
            "inputs": self.inputs,
            "temperature_ratio": self.temperature_ratio,
            "temperature_ratio_error": self.temperature_ratio_error,
            "cooling_rate": self.cooling_rate,
            "cooling_rate_error": self.cooling_rate_error,
            "cumulants": list(self.cumulants),
            "cumulants_error": list(self.cumulants_error),
            "gamma_i": list(self.gamma_i),
            "theory": self.theory,
            "deviation_from_theory": {
                "temperature_ratio_relative": self.temperature_ratio / self.theory["temperature_ratio"] - 1.0,
                "temperature_ratio_in_se": _in_se(self.temperature_ratio, self.theory["temperature_ratio"],
                                                  self.temperature_ratio_error),
                "cooling_rate_in_se": _in_se(self.cooling_rate, self.theory["cooling_rate"], self.cooling_rate_error),
            },
            "collisions": self.collisions,
            "collisions_per_second": self.collisions_per_second,
            "wall_time_s": self.wall_time_s,
            "compile_time_s": self.compile_time_s,
            "blocks": self.blocks,
            "acceptance": self.acceptance,
            "majorant_exceeded": self.majorant_exceeded,
            "replica_temperature_ratios": list(self.replica_temperature_ratios),
            "units": "reduced: n = sigma_12 = 1, m1 + m2 = 1; rates in nu0 = n sigma_12^(d-1) v0; c_i = 2 a2_i (Eq. 3.4)",
        }
        if distributions:
            rec["distributions"] = {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
                                    for k, v in self.distributions.items()}
        return rec


def _in_se(x, ref, se):
    return float((x - ref) / se) if se and se > 0 else (0.0 if x == ref else float("inf"))


# ---- one replica ----------------------------------------------------------------------------
# per-chunk record: [sum_1 m v^2, sum_2 m v^2, sum_1 m^2 v^4, sum_2 m^2 v^4, E dt nu0, dE]
# (each normalised by the sample's d N T, (d N T)^2 ... see _chunk_record)
_NREC = 6


def _replica(mix: Mixture, driving: str, particles: int, n_chunks: int, warm_chunks: int, seed, temps, cmax: float,
             bins: int, tick, sqrt_theta, live: dict | None = None) -> dict:
    thermostat = thermostat_for(driving)  # the one driving -> engine-mode map
    sim = Simulation(mix, particles, thermostat=thermostat, seed=seed, temperatures=temps)
    d = mix.dim
    n1, n2 = sim.counts
    m = sim.masses
    chunk = particles  # collisions per chunk (2 per particle)
    sim.run_chunks(warm_chunks, collisions=chunk, callback=lambda s: tick(chunk))
    rec = np.zeros((n_chunks, _NREC))
    hs = np.zeros((2, bins))
    hc = np.zeros((2, bins))
    state = {"i": 0, "t": sim.time, "de": sim.energy_lost, "T": None}
    if live is not None:  # rows rec[:state["i"]] are complete: the provisional estimate reads them
        live.update(rec=rec, state=state, collisions=lambda: sim.collisions)

    def sample(s: Simulation) -> None:
        i = state["i"]
        mom = s.moments()  # (sum v^2, sum v^4) per species, true units
        e_k = 0.5 * m * mom[:, 0]
        T = 2.0 * e_k.sum() / (d * (n1 + n2))  # mixture temperature (gas = both species)
        t_prev = state["T"] if state["T"] is not None else T
        T_mid = 0.5 * (T + t_prev)
        dt = s.time - state["t"]
        de = s.energy_lost - state["de"]
        # scale-free per-sample record (ratios of block sums then have O(1/(N samples)) bias only)
        rec[i, 0] = m[0] * mom[0, 0] / (d * T) / max(n1, 1)
        rec[i, 1] = m[1] * mom[1, 0] / (d * T) / max(n2, 1)
        rec[i, 2] = m[0] ** 2 * mom[0, 1] / T ** 2 / max(n1, 1)
        rec[i, 3] = m[1] ** 2 * mom[1, 1] / T ** 2 / max(n2, 1)
        nu0 = math.sqrt(T_mid / s.t_ref)
        rec[i, 4] = dt * nu0  # reduced time elapsed
        rec[i, 5] = de / (0.5 * d * (n1 + n2) * T_mid)  # - Delta ln T from collisions
        scale = s.sc[K.SCALE] / math.sqrt(T / s.t_ref)  # u -> c = v/v0(T); histogram w = theta_k^(1/2) c
        K.accumulate_histograms(s.vel, s.off, scale * sqrt_theta, cmax, hs, hc)
        state.update(i=i + 1, t=s.time, de=s.energy_lost, T=T)
        tick(chunk)

    mom0 = sim.moments()
    state["T"] = float((0.5 * m * mom0[:, 0]).sum() * 2.0 / (d * (n1 + n2)))
    sim.run_chunks(n_chunks, collisions=chunk, callback=sample)
    return {"rec": rec, "hist_speed": hs, "hist_comp": hc, "collisions": sim.collisions, "candidates": sim.candidates,
            "exceeded": int(sim.cnt[K.EXCEED]), "counts": (n1, n2)}


# ---- the measurement --------------------------------------------------------------------------
def run_homogeneous(mixture: Mixture, driving: str = "free", *, particles: int = DEFAULTS["particles"],
                    collisions: float = DEFAULTS["collisions"], replicas: int = DEFAULTS["replicas"],
                    warmup: float = DEFAULTS["warmup"], blocks: int = DEFAULTS["blocks"], seed=DEFAULTS["seed"],
                    bins: int = DEFAULTS["bins"], threads: int | None = None, progress: bool = False,
                    on_provisional=None) -> DSMCResult:
    """DSMC of the homogeneous state of ``mixture`` under ``driving`` (free, gaussian, stochastic).

    particles: N per replica (default 10^4: one replica's velocities stay in a core's L2 cache;
        the finite-N bias of T_1/T_2 is O(1/N)).
    collisions: measured collisions summed over replicas (after warm-up).
    replicas: independent replicas (seeds spawned from ``seed``), run in ``threads`` threads
        (default: one per core); blocks: blocks per replica for the jackknife.
    warmup: collisions per particle discarded first (the start is Maxwellian at the kinetic
        core's temperature ratio).
    on_provisional: called (in the calling thread) with :func:`provisional_record` each time more
        blocks are complete (from ``MIN_PROVISIONAL_BLOCKS`` blocks in all on): the estimates and jackknife SEs of the blocks
        so far, while the run goes on.
    """
    if driving not in DRIVINGS:
        raise ParameterError(f"driving must be one of {', '.join(DRIVINGS)}, got {driving!r}")
    for name, v, lo in (("particles", particles, 16), ("replicas", replicas, 1), ("blocks", blocks, 1),
                        ("bins", bins, 4)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < lo:
            raise ParameterError(f"{name} must be an integer >= {lo}, got {v!r}")
    if not (collisions > 0 and math.isfinite(collisions)):
        raise ParameterError(f"collisions must be > 0, got {collisions!r}")
    if not (warmup >= 0 and math.isfinite(warmup)):
        raise ParameterError(f"warmup must be >= 0 collisions per particle, got {warmup!r}")
    x1 = float(np.asarray(mixture.x_1))
    if not 0.0 < x1 < 1.0:
        raise ParameterError(f"x_1 must lie in (0, 1) for a binary DSMC, got {x1:g} (tracers: Simulation(tracer_particles=...))")
    if min(round(x1 * particles), particles - round(x1 * particles)) < 8:
        raise ParameterError(f"particles = {particles} gives fewer than 8 particles of one species at x_1 = {x1:g}")
    compile_time = compile_kernels(thermostat_for(driving))  # only the loop this run uses
    theory = homogeneous_state(mixture, driving, "sonine")
    maxw = homogeneous_state(mixture, driving, "maxwellian")
    t_ref = float(mixture.mu_12 * mixture.mu_21) / 2.0
    temps = (t_ref * float(theory.gamma_1), t_ref * float(theory.gamma_2))
    chunk = particles
    per_rep = max(1, int(math.ceil(collisions / replicas / chunk)))
    per_rep = max(per_rep, MIN_BLOCK)
    nblk = max(1, min(blocks, per_rep // MIN_BLOCK))
    warm = int(math.ceil(warmup * particles / 2 / chunk))
    d = mixture.dim
    m = np.array([float(mixture.mu_12), float(mixture.mu_21)])
    theta = m / (np.array([float(theory.gamma_1), float(theory.gamma_2)]) * m[0] * m[1])  # Eq. (3.4.1)
    cmax = 5.0  # histograms in w = theta_i^(1/2) c, the speed in thermal units of each species
    seeds = np.random.SeedSequence(seed).spawn(replicas)
    total = replicas * (per_rep + warm) * chunk
    lock = threading.Lock()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="coll", unit_scale=True, file=sys.stderr, desc="dsmc", leave=False)

    def tick(n):
        if bar is not None:
            with lock:
                bar.update(n)

    nthreads = threads or min(replicas, os.cpu_count() or 1)
    th = {"temperature_ratio": float(theory.temperature_ratio), "cooling_rate": float(theory.zeta_star),
          "cumulants": [float(theory.c_1), float(theory.c_2)], "approximation": "sonine",
          "maxwellian": {"temperature_ratio": float(maxw.temperature_ratio), "cooling_rate": float(maxw.zeta_star)}}
    lives = [{} for _ in seeds]
    # the final record's block boundaries (np.array_split of per_rep chunks into nblk blocks)
    bounds = np.cumsum(np.full(nblk, per_rep // nblk) + (np.arange(nblk) < per_rep % nblk))
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=nthreads) as ex:
        futs = [ex.submit(_replica, mixture, driving, particles, per_rep, warm, s, temps, cmax, bins, tick,
                          np.sqrt(theta), lv) for s, lv in zip(seeds, lives)]
        shown = 0
        while True:
            done, pending = wait(futs, timeout=POLL_S)
            if on_provisional is not None and pending:
                rec = provisional_record(lives, bounds, d, th, time.perf_counter() - t0)
                if rec is not None and rec["blocks"] > shown:
                    shown = rec["blocks"]
                    rec["compile_time_s"] = compile_time  # the kernels' compile (or disk-cache load) before it
                    on_provisional(rec)
            if not pending:
                break
        outs = [f.result() for f in futs]
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    # blocks: contiguous chunk ranges of every replica, pooled over replicas (granhydro.dsmc.stats);
    # the last column of each block is its number of samples
    sums = pool_replicas([batch_blocks(o["rec"], nblk) for o in outs])
    rep_ratio = []
    for o in outs:
        r = o["rec"].sum(axis=0)
        rep_ratio.append(float(r[0] / r[1]))

    val, err = jackknife(sums, lambda tot: _estimates(tot, d))
    n1, n2 = outs[0]["counts"]
    x1_actual = n1 / (n1 + n2)
    coll = int(sum(o["collisions"] for o in outs))
    cand = int(sum(o["candidates"] for o in outs))
    dist = _distributions(outs, d, cmax, bins, m, val, theory, theta)
    inputs = {**mixture.as_dict(), "driving": driving, "particles": particles, "x_1_actual": x1_actual,
              "collisions_requested": float(collisions), "replicas": replicas, "warmup": warmup, "blocks": int(nblk),
              "seed": seed if isinstance(seed, int) else str(seed), "threads": nthreads,
              "chunks_per_replica": per_rep, "collisions_per_chunk": chunk}
    return DSMCResult(inputs=inputs, temperature_ratio=float(val[0]), temperature_ratio_error=float(err[0]),
                      cooling_rate=float(val[1]), cooling_rate_error=float(err[1]),
                      cumulants=(float(val[2]), float(val[3])), cumulants_error=(float(err[2]), float(err[3])),
                      gamma_i=(float(val[4]), float(val[5])), theory=th, collisions=coll,
                      collisions_per_second=coll / wall, wall_time_s=wall, compile_time_s=compile_time,
                      blocks=int(sums.shape[0]), acceptance=coll / max(cand, 1),
                      majorant_exceeded=int(sum(o["exceeded"] for o in outs)), distributions=dist,
                      replica_temperature_ratios=tuple(rep_ratio))


def _estimates(tot, d):
    """[T1/T2, zeta*, c1, c2, gamma_1, gamma_2] from block totals (sums over samples: a_k = sum T_k/T,
    b_k = sum m^2 <v^4>_k/T^2, the reduced time tau, - Delta ln T, and the number of samples S)."""
    a1, a2, b1, b2, tau, dlnT, S = tot
    A1, A2, B1, B2 = a1 / S, a2 / S, b1 / S, b2 / S
    c1 = 2.0 * (B1 / (d * (d + 2) * A1 ** 2) - 1.0)  # Eq. (3.4): <V^4> = (1 + c/2) d(d+2)(T/m)^2
    c2 = 2.0 * (B2 / (d * (d + 2) * A2 ** 2) - 1.0)
    zeta = dlnT / tau if tau > 0 else 0.0
    return np.array([A1 / A2, zeta, c1, c2, A1, A2])


def provisional_record(lives: list, bounds: np.ndarray, d: int, theory: dict, wall: float) -> dict | None:
    """The estimates and jackknife SEs of the blocks completed so far, while the run goes on (None
    before ``MIN_PROVISIONAL_BLOCKS`` blocks are complete).  A replica that has completed k blocks contributes its first k
    (a replica not yet started, when there are more replicas than threads, contributes none): the
    same estimators and block length as the final record, on fewer blocks, so the SEs are larger
    and the final dsmc.json supersedes it.  ``bounds``: the chunk index at which each of the final
    record's blocks ends, so that the blocks used here are exactly the final record's first ones."""
    parts, per = [], []
    blocks_total = len(bounds)
    for lv in lives:
        if "state" not in lv:
            per.append(0)
            continue
        k = int(np.searchsorted(bounds, lv["state"]["i"], side="right"))
        per.append(k)
        if k > 0:
            parts.append(batch_blocks(lv["rec"][:int(bounds[k - 1])].copy(), k))
    if sum(per) < MIN_PROVISIONAL_BLOCKS:
        return None
    val, err = jackknife(pool_replicas(parts), lambda tot: _estimates(tot, d))
    return {"provisional": True, "blocks": int(sum(per)), "blocks_final": blocks_total * len(lives),
            "blocks_per_replica": per, "collisions_so_far": int(sum(lv["collisions"]() for lv in lives if lv)),
            "wall_time_s": wall,
            "temperature_ratio": float(val[0]), "temperature_ratio_error": float(err[0]),
            "cooling_rate": float(val[1]), "cooling_rate_error": float(err[1]),
            "cumulants": [float(val[2]), float(val[3])], "cumulants_error": [float(err[2]), float(err[3])],
            "theory": theory,
            "temperature_ratio_in_se": _in_se(float(val[0]), theory["temperature_ratio"], float(err[0])),
            "note": "provisional: the blocks completed so far (jackknife SE over those blocks, collisions "
                    "counted after warm-up and during it); dsmc.json, written at the end, is the result"}


def _distributions(outs, d, wmax, bins, m, val, theory, theta_hist) -> dict:
    """Histograms of w = theta_i^(1/2) c -> Phi_i(c) (normalised so int Phi d^d c = 1) and the
    marginal f_i(c_x), with Poisson errors; per species the c grid is w/theta_i^(1/2)."""
    w_edges = np.linspace(0.0, wmax, bins + 1)
    wc_edges = np.linspace(-wmax, wmax, bins + 1)
    hs = sum(o["hist_speed"] for o in outs)
    hc = sum(o["hist_comp"] for o in outs)
    samples = np.array([sum(o["rec"].shape[0] for o in outs) * n for n in outs[0]["counts"]], dtype=float)
    speed_edges = w_edges[None, :] / np.sqrt(theta_hist)[:, None]
    comp_edges = wc_edges[None, :] / np.sqrt(theta_hist)[:, None]
    if d == 2:
        shell = math.pi * np.diff(speed_edges ** 2, axis=1)
    else:
        shell = 4.0 * math.pi / 3.0 * np.diff(speed_edges ** 3, axis=1)
    phi = hs / (samples[:, None] * shell)
    phi_err = np.sqrt(hs) / (samples[:, None] * shell)
    width = np.diff(comp_edges, axis=1)
    fx = hc / (2.0 * samples[:, None] * width)  # two axes (x, y) histogrammed
    fx_err = np.sqrt(hc) / (2.0 * samples[:, None] * width)
    g = np.array([val[4], val[5]])
    theta = m / (g * m[0] * m[1])  # Eq. (3.4.1) with the measured gamma_i
    return {"speed_edges": speed_edges, "component_edges": comp_edges, "phi": phi, "phi_error": phi_err,
            "marginal": fx, "marginal_error": fx_err, "theta": theta, "dim": d,
            "cumulants_measured": [val[2], val[3]], "cumulants_theory": [float(theory.c_1), float(theory.c_2)]}


def sonine_speed_distribution(c, theta, cumulant, dim):
    """Phi(c) of Eq. (3.4) (erratum theta^2 c^4): Maxwellian times 1 + (c_i/4)(x^2 - (d+2)x + d(d+2)/4), x = theta c^2."""
    x = theta * np.asarray(c) ** 2
    maxw = (theta / math.pi) ** (dim / 2) * np.exp(-x)
    return maxw * (1.0 + 0.25 * cumulant * (x * x - (dim + 2) * x + dim * (dim + 2) / 4.0))


def sonine_marginal(cx, theta, cumulant):
    """One-component marginal of Eq. (3.4): sqrt(theta/pi) e^(-x)[1 + (c_i/2)(x^2/2 - 3x/2 + 3/8)], x = theta c_x^2."""
    x = theta * np.asarray(cx) ** 2
    return math.sqrt(theta / math.pi) * np.exp(-x) * (1.0 + 0.5 * cumulant * (0.5 * x * x - 1.5 * x + 0.375))
