"""The DSMC engine: conservation per collision, reproducibility, tracers, streaming terms."""

import numpy as np
import pytest

from granhydro.dsmc import Simulation, collision_kernel_constant
from granhydro.kinetic import Mixture


def _momentum(sim):
    v = sim.velocities()
    return (sim.masses[sim.species][:, None] * v).sum(axis=0)


@pytest.mark.parametrize("dim", [2, 3])
def test_momentum_and_energy_per_collision(dim):
    mix = Mixture.create(dim=dim, mass_ratio=3.0, size_ratio=0.6, alpha_11=0.7, alpha_22=0.9, alpha_12=0.8, x_1=0.3)
    sim = Simulation(mix, 400, thermostat="none", seed=7)
    p0, e0 = _momentum(sim), sim.kinetic_energy()
    for _ in range(50):  # one collision at a time
        lost0 = sim.energy_lost
        ek = sim.kinetic_energy()
        assert sim.advance(max_collisions=1) == 1
        # energy lost in the collision equals (1 - alpha^2) m_r (sigma.g)^2/2 to round-off
        assert sim.kinetic_energy() == pytest.approx(ek - (sim.energy_lost - lost0), rel=0, abs=1e-13 * e0)
        np.testing.assert_allclose(_momentum(sim), p0, rtol=0, atol=1e-14 * np.sqrt(e0))
    assert sim.energy_lost > 0


def test_elastic_gas_conserves_energy():
    sim = Simulation(Mixture.create(dim=3, mass_ratio=2.0, alpha=1.0), 500, thermostat="none", seed=1)
    e0 = sim.kinetic_energy()
    sim.advance(max_collisions=5000)
    assert sim.kinetic_energy() == pytest.approx(e0, rel=1e-12)
    assert sim.energy_lost == pytest.approx(0.0, abs=1e-12)


def test_reproducible_and_seed_dependent():
    mix = Mixture.create(dim=2, mass_ratio=0.5, alpha=0.85)
    runs = []
    for seed in (3, 3, 4):
        sim = Simulation(mix, 300, thermostat="gaussian", seed=seed)
        sim.run_chunks(3, collisions=500)
        runs.append(sim.velocities())
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.allclose(runs[0], runs[2])


def test_tracer_leaves_gas_unchanged():
    # elastic gas (alpha_22 = 1) with inelastic tracer-gas collisions: the gas energy is conserved
    mix = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=2.0, alpha_11=0.5, alpha_22=1.0, alpha_12=0.6, x_1=0.0)
    sim = Simulation(mix, 400, thermostat="none", tracer_particles=50, seed=2)
    e0 = sim.kinetic_energy()
    sim.advance(max_collisions=4000)
    assert sim.counts == (50, 400)
    assert sim.cnt[3:].sum() == 4000 and sim.pa.tolist() == [0, 1]  # tracer-gas and gas-gas pairs only
    assert sim.kinetic_energy() == pytest.approx(e0, rel=1e-12)


def test_collision_kernel_constant():
    assert collision_kernel_constant(2) == pytest.approx(2.0)
    assert collision_kernel_constant(3) == pytest.approx(np.pi)


def test_force_accelerates_tracers():
    mix = Mixture.create(dim=2, alpha=0.9, x_1=0.0)
    sim = Simulation(mix, 200, thermostat="none", tracer_particles=20, force=[0.5, 0.0], seed=5)
    sim.advance(duration=1e-3)  # (almost) no collisions: v_x += F/m t
    v0 = sim.velocities()
    sim2 = Simulation(mix, 200, thermostat="none", tracer_particles=20, force=[0.5, 0.0], seed=5)
    t = sim2.time
    sim2.pref[:] = 0.0  # switch collisions off: pure streaming
    sim2.advance(duration=2.0)
    dv = sim2.velocities() - Simulation(mix, 200, thermostat="none", tracer_particles=20, seed=5).velocities()
    np.testing.assert_allclose(dv[:20, 0], 0.5 * (sim2.time - t), rtol=1e-12)
    np.testing.assert_allclose(dv[20:], 0.0, atol=1e-15)
    assert v0.shape == (220, 2)


def test_ziggurat_tables_close_exactly():
    """Every ziggurat layer has the same area V (exactness of the normal generator), and the base
    layer's tail part equals the Gaussian tail beyond R."""
    import math

    from granhydro.dsmc import _rng as R

    x, f, v = R.ZIG_X, R.ZIG_F, R.ZIG_V
    areas = x[1:256] * (f[2:257] - f[1:256])  # layers 1..255, the top one ends at f(0) = 1
    assert f[256] == 1.0
    np.testing.assert_allclose(areas, v, rtol=1e-12, atol=0)
    tail = math.sqrt(math.pi / 2) * math.erfc(x[1] / math.sqrt(2))
    assert (x[0] - x[1]) * f[1] == pytest.approx(tail, rel=1e-12)


def test_ziggurat_normals_are_standard_normal():
    """Moments, tail mass and a chi-square over 200 bins of 10^6 ziggurat normals (can fail: a
    layer drawn with the wrong weight or a broken tail shifts these by many standard errors)."""
    from scipy import stats

    from granhydro.dsmc import _rng as R

    n = 1_000_000
    z = R.normals(R.seed_state(np.random.SeedSequence(12)), n)
    assert abs(z.mean()) < 5 / np.sqrt(n)
    assert abs(z.var() - 1.0) < 5 * np.sqrt(2 / n)
    assert abs(stats.kurtosis(z)) < 5 * np.sqrt(24 / n)
    p_tail = 2 * stats.norm.sf(R.ZIG_R)
    assert abs(np.mean(np.abs(z) > R.ZIG_R) - p_tail) < 5 * np.sqrt(p_tail / n)
    edges = np.linspace(-4.5, 4.5, 201)
    h, _ = np.histogram(z, edges)
    e = np.diff(stats.norm.cdf(edges)) * n
    chi2 = np.sum((h - e) ** 2 / e)
    assert stats.chi2.sf(chi2, 200) > 1e-4


# ---- the loop versions (one compiled driver each) keep the chain of the single entry point ---------------
# Fingerprints of a short run per loop version, computed with git 59571e1 (``_kernel.advance`` one compiled
# function holding every version): sum of v, sum of v^2, collisions, candidates, time, T_1, T_2.  The
# drivers of ``_kernel.advance`` are those branches verbatim, so the numbers agree to the last bit (the
# tolerance only forgives another libm); a changed Markov chain moves them at O(1).
_CHAIN = {
    "free3": (3, "none", False, {}, (6.947066376198119, 145.21626549161113, 1500, 5324, 2.712743679981621,
                                     0.041866849506138386, 0.04221611338112836)),
    "gauss2": (2, "gaussian", False, {}, (-1.1925160334831006, 242.13718991781582, 1500, 5760, 4.108838459833057,
                                          0.12079879000515578, 0.10283101861024674)),
    "tracked3": (3, "gaussian", True, {}, (11.064966777835398, 368.3940402467798, 1500, 5324, 2.1270202247901095,
                                           0.10621053908634777, 0.10709657433580297)),
    "stoch3": (3, "stochastic", False, {}, (4.554598688867978, 340.172656554607, 1500, 5644, 2.211690460202026,
                                            0.12361473515996464, 0.09451388776666154)),
    "shear2": (2, "gaussian", False, {"shear_rate": 0.3}, (6.27131277463454, 237.1564359797193, 1500, 7873,
                                                           4.180771509106268, 0.13068123829502987,
                                                           0.09859568362887207)),
}


@pytest.mark.parametrize("name", list(_CHAIN))
def test_each_loop_version_runs_the_reference_chain(name):
    dim, th, track, extra, ref = _CHAIN[name]
    mix = Mixture.create(dim=dim, alpha=0.8, mass_ratio=2.5, size_ratio=1.3, x_1=0.3)
    sim = Simulation(mix, 400, thermostat=th, seed=7, track_positions=track, **extra)
    sim.run_chunks(3, collisions=500)
    v = sim.velocities()
    got = (float(v.sum()), float((v * v).sum()), sim.collisions, sim.candidates, float(sim.time),
           *map(float, sim.temperatures()))
    assert got[2:4] == ref[2:4]  # the same candidates and collisions, exactly
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)


_ONLY_ITS_LOOP = r"""
import json
from granhydro.dsmc import _kernel as K
from granhydro.dsmc.engine import compile_kernels
compile_kernels("gaussian")
print(json.dumps({name: len(getattr(K, name).signatures) for name in
                  ("_advance_free", "_advance_gauss", "_advance_tracked", "_advance_lazy", "_advance_streaming",
                   "collide_cell", "sync_all")}))
"""


@pytest.mark.slow
def test_a_run_compiles_only_its_loop_version(tmp_path):
    """The warm-up of a Gaussian-factor run (driving = "free", cases/dsmc_hcs.toml) on an empty numba cache
    compiles one collide_cell specialisation and no other loop version (the first result on a fresh clone)."""
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("NUMBA_DISABLE_JIT", None)
    out = subprocess.run([sys.executable, "-c", _ONLY_ITS_LOOP], env=env, capture_output=True, text=True, check=True)
    sigs = json.loads(out.stdout.strip().splitlines()[-1])
    assert sigs == {"_advance_free": 0, "_advance_gauss": 1, "_advance_tracked": 0, "_advance_lazy": 0,
                    "_advance_streaming": 0, "collide_cell": 1, "sync_all": 0}
