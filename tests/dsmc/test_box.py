"""The periodic box by DSMC (scene.model = 'dsmc' on hcs_1d): fit, sign conventions, physics, bad input.

Default-run cost: a few seconds (compile cached); the 3 % elastic check is in test_box_slow.py."""

import json
import math
import numpy as np
import pytest

from granhydro.analysis.dsmc_box import auto_amplitude, box_spec, run_dsmc_box
from granhydro.dsmc.box import BoxSpec, _Replica, mode_sums
from granhydro.dsmc.box_growth import common_grid, fit_log_slope, jackknife_replicas, replica_growth
from granhydro.kinetic import Mixture


def _case(**over):
    case = {"mixture": {"dim": 3, "mass_ratio": 1.0, "size_ratio": 1.0, "alpha": 1.0, "x1": 0.5},
            "scene": {"kind": "hcs_1d", "driving": "free", "approximation": "maxwellian", "model": "dsmc",
                      "length": 5.0},
            "initial": {"mode": "transverse", "n": 1},
            "run": {"t_end": 8.0, "fit_window": [0.25, 1.0], "n_samples": 40},
            "dsmc": {"replicas": 8, "particles": 2500, "seed": 1, "threads": 2}}
    for key, value in over.items():
        sec, name = key.split("__")
        case.setdefault(sec, {})[name] = value
    return case


# ---- the fit and its error (synthetic data) ----
def test_fit_sign_convention_growth_is_positive():
    t = np.linspace(0.0, 10.0, 51)
    assert fit_log_slope(t, 0.05 * np.exp(0.3 * t), (2.0, 10.0))[0] == pytest.approx(0.3, rel=1e-12)
    assert fit_log_slope(t, 0.05 * np.exp(-0.2 * t), (2.0, 10.0))[0] == pytest.approx(-0.2, rel=1e-12)


def test_fit_refuses_noise_dominated_window():
    t = np.linspace(0.0, 10.0, 11)
    with pytest.raises(ValueError, match="noise"):
        fit_log_slope(t, np.where(t > 6, -1e-3, 1.0), (2.0, 10.0))
    with pytest.raises(ValueError, match="samples"):
        fit_log_slope(t, np.ones_like(t), (2.0, 2.5))


def test_jackknife_se_covers_the_truth(rng):
    # 64 replicas of exp(s t) + an OU-like correlated noise; the jackknife SE must describe the scatter of
    # independent batches (z-scores of 40 batches: mean ~0, std ~1)
    t = np.linspace(0.0, 10.0, 41)
    s_true = -0.15
    z = []
    for _ in range(40):
        noise = np.cumsum(rng.normal(0.0, 0.004, (64, t.size)), axis=1)
        amps = 0.05 * np.exp(s_true * t)[None, :] + noise
        est = replica_growth(t, amps.astype(complex), (2.0, 10.0))
        z.append((est.rate - s_true) / est.rate_se)
    z = np.array(z)
    assert abs(z.mean()) < 0.6 and 0.6 < z.std() < 1.5


def test_jackknife_of_the_mean_is_the_standard_error(rng):
    x = rng.normal(size=(50, 1))
    est, se = jackknife_replicas(x, lambda m: m[0])
    assert est == pytest.approx(x.mean())
    assert se == pytest.approx(x.std(ddof=1) / math.sqrt(50), rel=1e-10)


def test_common_grid_interpolates_each_clock():
    t1, t2 = np.array([0.0, 1.0, 2.1]), np.array([0.0, 0.9, 2.0])
    grid, a = common_grid([t1, t2], [t1 * (1 + 1j), 2 * t2], 0.5, 2.0)
    assert np.allclose(grid, [0.0, 0.5, 1.0, 1.5, 2.0])
    assert np.allclose(a[0], grid * (1 + 1j)) and np.allclose(a[1], 2 * grid)


def test_auto_amplitude_keeps_the_mode_linear():
    assert auto_amplitude(-0.3, 20.0) == pytest.approx(0.1)
    assert auto_amplitude(0.1, 20.0) * math.exp(0.1 * 20.0) == pytest.approx(0.2)


# ---- sign conventions of the measured Fourier amplitude: f(x) = Re[2 a exp(i k x)] ----
def test_fourier_sums_against_numpy(rng):
    pos = rng.uniform(0.0, 7.0, 200)
    vel = rng.normal(size=(200, 3))
    spec = (rng.random(200) < 0.3).astype(np.int64)
    mass = np.array([0.7, 0.3])
    oc, orr = np.zeros((2, 4), complex), np.zeros((2, 6))
    k = 2 * math.pi / 7.0
    mode_sums(pos, vel, spec, mass, k, oc, orr)
    for s in range(2):
        sel = spec == s
        e = np.exp(-1j * k * pos[sel])
        m = mass[s]
        assert np.allclose(oc[s], [e.sum(), (m * vel[sel, 0] * e).sum(), (m * vel[sel, 1] * e).sum(),
                                   (m * (vel[sel] ** 2).sum(1) * e).sum()])
        assert orr[s, 0] == sel.sum()


@pytest.mark.parametrize("phase", [0.0, 0.7])
def test_seeded_shear_mode_has_amplitude_half_A_and_its_phase(phase):
    mix = Mixture.create(dim=2, mass_ratio=2.0, size_ratio=1.0, alpha=0.9, x_1=0.4)
    spec = BoxSpec(mixture=mix, length=8.0, n_mode=1, n_cells=40, particles=4000, dt=0.05, warmup=0.0, t_end=1.0,
                   sample_every=1, amplitude=0.08, quiet=True)
    rep = _Replica(spec, np.random.SeedSequence(3))
    rep.seed(spec)
    _, z, _, _ = rep.measure(spec.k)
    assert z[4] == pytest.approx(0.04, rel=1e-3)  # quiet start: w_y,k(0) = A/2 exactly, real (cos k x)
    # a velocity field A cos(k x - phase) has the Fourier amplitude (A/2) exp(-i phase): exp(+i k x) convention
    vel = np.zeros_like(rep.vel)
    vel[:, 1] = 0.08 * np.cos(spec.k * rep.pos - phase)
    oc, orr = np.zeros((2, 4), complex), np.zeros((2, 6))
    mode_sums(rep.pos, vel, rep.spec, rep.mass, spec.k, oc, orr)
    assert abs(oc[:, 2].sum() / orr[:, 1].sum() - 0.04 * np.exp(-1j * phase)) < 0.002


# ---- physics on the engine (small runs) ----
def test_same_box_and_k_as_the_navier_stokes_case(root):
    from granhydro.cases import load_case
    from granhydro.hydro.scenes.box1d import box_length

    case = load_case(root / "cases" / "hcs_1d_transverse.toml", ["scene.model=dsmc"]).data
    spec, ctx = box_spec(case)
    assert spec.length == pytest.approx(box_length(case)) and ctx["k"] == pytest.approx(2 * math.pi / spec.length)
    assert ctx["window"] == (5.0, 20.0)  # run.fit_window [0.25, 1] of t_end = 20, as the NS box


def test_elastic_shear_mode_decays_at_the_viscous_rate_loose(tmp_path):
    lines = []
    s, est, series = run_dsmc_box(_case(), out_dir=tmp_path, report=lines.append)
    g = s["growth"][0]
    # the first result arrives early (issue 15): the rate and SE of the first replicas, printed once
    prov = json.loads((tmp_path / "provisional.json").read_text())
    assert prov["provisional"] is True and 4 <= prov["replicas_done"] < 8 == prov["replicas"]
    assert prov["simulated_se"] > 0 and abs(prov["simulated"] - g["simulated"]) < 4 * prov["simulated_se"]
    assert len(lines) == 1 and lines[0].startswith("provisional (4 of 8 replicas")
    assert g["simulated"] < 0  # decays
    assert g["simulated_se"] > 0 and np.isfinite(g["simulated_se"])
    # -eta k^2/rho with the exact viscosity, within 5 SE (the slow test checks 3 %)
    assert abs(g["simulated"] - g["theory_exact"]) < 5 * g["simulated_se"] + 0.08 * abs(g["theory_exact"])
    assert s["dsmc"]["collisions"] > 0 and s["dsmc"]["mode_energy_fraction_max"] < 0.02


def test_relabelling_and_independent_seeds_agree():
    base = {"mixture__dim": 2, "mixture__mass_ratio": 2.0, "mixture__size_ratio": 1.3, "mixture__alpha": 0.8,
            "mixture__x1": 0.3, "scene__length": 6.0}
    swap = {**base, "mixture__mass_ratio": 0.5, "mixture__size_ratio": 1 / 1.3, "mixture__x1": 0.7,
            "dsmc__seed": 7}
    g1 = run_dsmc_box(_case(**base))[0]["growth"][0]
    g2 = run_dsmc_box(_case(**swap))[0]["growth"][0]
    assert g1["theory"] == pytest.approx(g2["theory"], rel=1e-8)
    assert abs(g1["simulated"] - g2["simulated"]) < 4 * math.hypot(g1["simulated_se"], g2["simulated_se"])


# ---- bad input: one line, exit 2, nothing written ----
@pytest.mark.parametrize("extra, match", [
    (["dsmc.replicas=4"], "scene.model"),  # a DSMC option on a Navier-Stokes scene
    (["scene.model=dsmc", "dsmc.replicas=1"], "dsmc.replicas"),
    (["scene.model=dsmc", "dsmc.particles_per_cell=0"], "dsmc.particles_per_cell"),
    (["scene.model=dsmc", "initial.mode=noise"], "initial.mode"),
    (["scene.model=boltzmann"], "scene.model"),
    (["scene.model=dsmc", "dsmc.dt=-1"], "dsmc.dt"),
    (["scene.model=dsmc", "dsmc.particles=-100"], "dsmc.particles"),
])
def test_bad_input_one_line_exit_2_nothing_written(root, tmp_path, capsys, extra, match):
    from granhydro.cli import main

    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["run", str(root / "cases" / "hcs_1d_transverse.toml"), "--out", str(out), "--set", *extra])
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and match in lines[0] and "Traceback" not in lines[0]
    assert not out.exists()


def test_cli_writes_the_growth_record(tmp_path, capsys):
    from granhydro.cli import main

    case = tmp_path / "box.toml"
    case.write_text('[mixture]\ndim = 2\nalpha = 0.9\nx1 = 0.5\n[scene]\nkind = "hcs_1d"\nmodel = "dsmc"\n'
                    'length = 4.0\n[initial]\nmode = "transverse"\n[run]\nt_end = 4.0\nn_samples = 20\n'
                    '[dsmc]\nreplicas = 4\nparticles = 800\n')
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 0
    assert "hcs_1d by DSMC" in capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    g = s["growth"][0]
    for key in ("branch", "k", "n", "simulated", "simulated_se", "theory", "relative_error"):
        assert key in g
    assert s["model"] == "dsmc" and (out / "amplitude.csv").is_file() and (out / "amplitude.png").is_file()
    assert (out / "amplitude.h5").is_file()
