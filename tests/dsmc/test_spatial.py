"""Spatial DSMC core (granhydro.dsmc.spatial): exact bookkeeping of streaming, walls, collisions, drivings."""

import numpy as np
import pytest

from granhydro.dsmc.spatial import SpatialDSMC


def _sim(**kw):
    base = dict(masses=[2.0, 1.0], diameters=[1.5, 1.0], alpha=np.ones((2, 2)), dim=3, counts=[600, 1400],
                length=1.0, n_cells=20, weight=10.0 / 2000)
    base.update(kw)
    sim = SpatialDSMC(**base)
    sim.init_profile([0.0, 1.0], [[1.0, 1.0], [1.0, 1.0]], [1.0, 1.0])
    return sim


def test_elastic_specular_column_conserves_energy_and_transverse_momentum():
    sim = _sim(boundaries=("specular", "specular"), acceleration=-1.5)
    e0 = sim.kinetic_energy() + sim.potential_energy()
    p0 = sim.momentum()
    sim.run(400, 0.003)
    assert sim.collisions > 10_000
    assert abs(sim.kinetic_energy() + sim.potential_energy() - e0) < 1e-11 * e0
    assert np.allclose(sim.momentum()[1:], p0[1:], rtol=0, atol=1e-9)
    assert np.all((sim.pos >= 0) & (sim.pos < 1.0))


def test_periodic_inelastic_momentum_and_energy_bookkeeping():
    sim = _sim(boundaries=("periodic", "periodic"), alpha=np.full((2, 2), 0.8), dim=2)
    sim.remove_drift()
    e0 = sim.kinetic_energy()
    sim.run(300, 0.003)
    assert np.allclose(sim.momentum(), 0.0, atol=1e-10)
    assert sim.energy_lost > 0.05 * e0
    assert abs(sim.kinetic_energy() + sim.energy_lost - e0) < 1e-10 * e0
    assert np.all(sim.vel[:, 2] == 0.0)


@pytest.mark.parametrize("split", ["lie", "strang", "paired"])
@pytest.mark.parametrize("kicks", ["exact", "expected"])
def test_stochastic_driving_keeps_cell_momentum_and_returns_the_dissipated_energy(kicks, split):
    sim = _sim(boundaries=("periodic", "periodic"), alpha=np.full((2, 2), 0.7), driving="stochastic", kicks=kicks,
               split=split)
    sim.remove_drift()
    e0 = sim.kinetic_energy()
    sim.run(151, 0.003)
    sim.run(150, 0.003)  # two calls: the pending kick of "strang" and "paired" is carried from one to the next
    assert np.allclose(sim.momentum(), 0.0, atol=1e-9)  # kicks conserve each cell's momentum
    assert sim.energy_lost > 0.1 * e0
    bal = sim.kinetic_energy() - e0 - (sim.energy_injected - sim.energy_lost)
    assert abs(bal) < 1e-9 * e0  # the bookkeeping of injected energy is exact
    if split != "lie":  # the last step's (half) loss is still to come (301 steps: paired ends on a first step)
        assert 0.0 < sim.energy_pending < 0.05 * sim.energy_lost
    else:
        assert sim.energy_pending == 0.0
    if kicks == "exact":  # every dissipated unit is returned, or pending, or lost in a lone cell
        assert abs(sim.energy_injected + sim.energy_pending + sim.energy_unreturned - sim.energy_lost) < 1e-9 * e0
    else:  # expected value: the injected energy matches the loss within its noise
        assert abs(sim.energy_injected / sim.energy_lost - 1.0) < 0.05


def test_scaled_frame_follows_haff_law():
    """HCS of a one-component gas (3D, alpha = 0.7, n = sigma = m = T0 = 1): d T^(-1/2)/dt = zeta0/2 with the
    Maxwellian zeta0 = (4 sqrt(pi)/3)(1 - alpha^2) n sigma^2 (T/m)^(1/2) (Haff)."""
    sim = SpatialDSMC([1.0], [1.0], [[0.7]], 3, [6000], 10.0, 10, 10.0 / 6000, boundaries=("periodic", "periodic"),
                      scaled=True, seed=3)
    sim.init_profile([0.0, 10.0], [[1.0, 1.0]], [1.0])
    sim.remove_drift()
    T0 = sim.kinetic_energy() / (1.5 * 6000)
    ts, ys = [], []
    for _ in range(10):
        sim.run(10, 0.02)
        ts.append(sim.time)
        ys.append((sim.kinetic_energy() / (1.5 * 6000) / T0) ** -0.5)
    assert np.isclose(sim.kinetic_energy() / sim.scale ** 2, 1.5 * 6000 * T0, rtol=1e-9)  # u energy held fixed
    slope = np.polyfit(ts, ys, 1)[0]
    zeta0 = 4 * np.sqrt(np.pi) / 3 * (1 - 0.49) * np.sqrt(T0)
    assert abs(slope / (0.5 * zeta0) - 1.0) < 0.03  # the Sonine correction a2 shifts zeta by < 1 % here


@pytest.mark.parametrize("dim", [2, 3])
def test_cell_collision_rate_is_bird_poisson_form(dim):
    """An elastic Maxwellian gas (m = 1, T = 1, n = 1, sigma = 1) in a periodic box of 10 particles per cell:
    collisions per step = sum over cells of <N(N-1)>/2 pref <|g|> dt, with <N(N-1)> = mu^2 (1 - 1/N_total)
    for the multinomial cell populations and <|g|> = sqrt(2) <|v|> (review Eq. 2.2 with the Maxwellian).
    The N^2/2 weight of the homogeneous gas would give 10 % more; the exact majorant thinning is checked too."""
    import math

    n, cells, L = 5000, 500, 10.0
    sim = SpatialDSMC([1.0], [1.0], [[1.0]], dim, [n], L, cells, L / n, boundaries=("periodic", "periodic"), seed=4)
    sim.init_profile([0.0, L], [[1.0, 1.0]], [1.0])
    dt, steps = 0.02, 100
    sim.run(steps, dt)
    mu = n / cells
    bd = math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)
    mean_v = math.sqrt(math.pi / 2) if dim == 2 else math.sqrt(8 / math.pi)  # <|v|> of a unit Maxwellian
    want = cells * 0.5 * mu * mu * (1 - 1 / n) * (L / n) * bd / (L / cells) * math.sqrt(2) * mean_v * dt * steps
    assert abs(sim.collisions - want) < 4 * math.sqrt(want) + 0.01 * want
    assert 0.15 < sim.collisions / sim.candidates < 0.6


def test_scaled_periodic_box_keeps_zero_momentum():
    """The scaled frame rescales lab-frame u each step; without removing the centre-of-mass velocity its
    round-off (1e-13) grows as 1/s(t) and holds the whole energy by tau ~ 100 (alpha = 0.8)."""
    L = 4.0
    sim = SpatialDSMC([1.0], [1.0], [[0.8]], 3, [2000], L, 20, L / 2000, boundaries=("periodic", "periodic"),
                      scaled=True, seed=2)
    sim.init_profile([0.0, L], [[1.0, 1.0]], [1.0])
    sim.remove_drift()
    sim.run(2000, 0.05)
    assert sim.scale < 1e-4  # cooled by many decades: the amplification would have been ~1e13
    p = np.linalg.norm((sim.vel * sim.masses[sim.spec][:, None]).sum(axis=0))
    e = 0.5 * np.sum(sim.masses[sim.spec] * np.sum(sim.vel ** 2, axis=1))
    assert p < 1e-9 * np.sqrt(2.0 * 2000 * e)


@pytest.mark.parametrize("n_heavy,n_light,equal", [(2, 10, True), (3, 30, True), (1, 2, False)])
def test_kicks_give_every_particle_the_common_variance_in_a_sparse_cell(n_heavy, n_light, equal):
    """Eq. (3.6): one acceleration variance for both species.  In a cell of few particles, removing the
    mass-weighted mean kick (to keep the cell momentum) would leave the heavy species a^2 (1 - 2 m/M + ...)
    (0.66 of the light species' share for 2 heavy m = 4 and 10 light); the per-species scales of kick_cell
    restore the common variance exactly.  Checked over many draws at u = 0: the per-component variance of
    the velocity change is the same for both species and the mean injected energy is E; the momentum is
    unchanged in every draw.  A cell where one particle holds half the mass (1 heavy, 2 light) keeps the
    plain removal (no common variance is possible), still with momentum kept and mean energy E."""
    from granhydro.dsmc import _spatial_kernel as SK
    n = n_heavy + n_light
    mass = np.array([4.0, 1.0])
    cs = np.array([0, n_heavy, n], dtype=np.int64)
    state = np.array([0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB, 0x2545F4914F6CDD1D], dtype=np.uint64)
    buf = np.zeros(3 * (n + 1))  # the kick buffer of SK.step_buffers (flat: d normals a particle)
    vel = np.zeros((n, 3))
    E = 0.7
    dv, energies = [], []
    for _ in range(20000):
        vel[:] = 0.0
        energies.append(SK.kick_cell(vel, cs, 0, 2, mass, 3, E, SK.KICKS_EXPECTED, state, buf))
        p = 4.0 * vel[:n_heavy].sum(axis=0) + vel[n_heavy:].sum(axis=0)
        assert np.allclose(p, 0.0, atol=1e-12)
        dv.append(vel.copy())
    dv = np.array(dv)
    var_h = dv[:, :n_heavy].var()
    var_l = dv[:, n_heavy:].var()
    assert abs(np.mean(energies) / E - 1.0) < 0.01  # the expected input is E
    if equal:
        assert abs(var_h / var_l - 1.0) < 0.03, var_h / var_l  # one common variance
        M = 4.0 * n_heavy + n_light
        assert abs(var_l / (2 * E / (3 * M)) - 1.0) < 0.03  # a^2 = 2 E/(d M)
    else:
        assert var_h / var_l < 0.8  # the plain removal: the heavy particle gets less


def _driven_ratio(split: str, nu_dt: float, span: float = 1500.0, seed: int = 5) -> float:
    """T1/T2 of a homogeneous driven mixture (one periodic cell, m1/m2 = 4, sigma1/sigma2 = 1.5, alpha = 0.7,
    d = 2; collision frequency nu = 3.12 per particle) stepped at nu dt, sampled over ``span`` collision times."""
    n = 2000
    sim = SpatialDSMC([4.0, 1.0], [1.5, 1.0], np.full((2, 2), 0.7), 2, [n // 2, n // 2], 1.0, 1, 1.0 / n,
                      boundaries=("periodic", "periodic"), driving="stochastic", split=split, seed=seed)
    sim.init_profile([0.0, 1.0], [[1.0, 1.0], [1.0, 1.0]], [1.0, 1.0])
    sim.remove_drift()
    dt = nu_dt / 3.12
    sim.run(int(10.0 / nu_dt) // 2 * 2, dt, 0)
    sim.reset_samples()
    sim.run(int(span / nu_dt) // 2 * 2, dt, 2)
    T = sim.cell_profiles()["T"][:, 0]
    return float(T[0] / T[1])


def test_symmetric_kick_splits_remove_the_first_order_dt_error():
    """The heating K returned right after the collisions C of each step (split "lie": S C K) makes the steady
    state first order in dt: in a homogeneous driven mixture T1/T2 moves by +1.6 % (seed 5; +2.4 % seed 9) from
    nu dt = 0.1 to 0.45 (the column's dz_cm moved linearly, benchmarks/dsmc_column_dt.json).  The time-symmetric
    composition "paired" leaves a second-order remainder: +0.03 % (seed 5; +0.18 % seed 9); each run's SE is
    ~0.2 %."""
    ref = {s: _driven_ratio(s, 0.1) for s in ("lie", "paired")}
    lie = _driven_ratio("lie", 0.45) / ref["lie"] - 1.0
    paired = _driven_ratio("paired", 0.45) / ref["paired"] - 1.0
    assert lie > 0.01  # first order: the lie split's error grows ~linearly in dt
    assert abs(paired) < 0.008 and abs(paired) < 0.4 * lie
    assert abs(ref["paired"] / ref["lie"] - 1.0) < 0.02  # both agree at the small step (lie still 1 % high)
