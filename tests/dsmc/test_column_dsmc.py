"""DSMC column (granhydro.dsmc.column): elastic exactness, relabelling, seeds; CLI refusals."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from granhydro.dsmc.column import run_column_dsmc
from granhydro.kinetic import Mixture

FAST = {"cells": 20, "particles": 3000, "replicas": 2, "blocks": 6, "threads": 2}


def _barometric_cell_means(m, g, x, z_edges):
    """Cell averages of n_i = x_i m_i g exp(-m_i g z)/(1 - exp(-m_i g)) (N/H units, int n_i dz = x_i)."""
    e = np.exp(-m * g * z_edges)
    return x * (e[:-1] - e[1:]) / (1.0 - np.exp(-m * g)) / np.diff(z_edges)


@pytest.mark.parametrize("dim,driving", [(2, "stochastic"), pytest.param(3, "free", marks=pytest.mark.slow)])
def test_elastic_column_is_barometric_per_species_and_isothermal(dim, driving):
    """alpha = 1, T_top = T_bottom: each species follows its own barometric law n_i ~ exp(-m_i g z/T), T = 1.
    Started from a uniform column (not the answer), so the dynamics must build the profiles."""
    mix = Mixture.create(dim=dim, mass_ratio=2.5, size_ratio=1.3, alpha=1.0, x_1=0.4)
    g = 1.2
    start = {"z": np.array([0.0, 1.0]), "n1": np.array([0.4, 0.4]), "n2": np.array([0.6, 0.6]),
             "T": np.array([1.0, 1.0])}
    r = run_column_dsmc(mix, driving=driving, particles_per_area=4.0, gravity=g, top="fixed", temperature_ratio=1.0,
                        initial=start, options={**FAST, "transient": 6.0, "sampling": 12.0, "dt": 0.004, "seed": 5})
    p, s = r.profiles, r.summary
    edges = np.linspace(0.0, 1.0, 21)
    for k, (m, x) in enumerate(((2.5, 0.4), (1.0, 0.6))):
        pred = _barometric_cell_means(m, g, x, edges)
        dev = (p[f"n{k + 1}"] - pred) / p[f"n{k + 1}_se"]
        assert np.max(np.abs(dev)) < 4.5, (k, dev)
        # the fitted decay rate is m_i g (T = 1)
        slope = np.polyfit(p["z"], np.log(p[f"n{k + 1}"]), 1, w=p[f"n{k + 1}"] / p[f"n{k + 1}_se"])[0]
        assert abs(-slope / (m * g) - 1.0) < 0.05
    assert np.max(np.abs(p["T"] - 1.0) / p["T_se"]) < 4.5
    assert abs(s["T_mid"] - 1.0) < 4.0 * s["T_mid_se"]
    n1b = _barometric_cell_means(2.5, g, 0.4, np.array([0.0, 0.1]))[0]
    n2b = _barometric_cell_means(1.0, g, 0.6, np.array([0.0, 0.1]))[0]
    assert abs(s["x1_bottom10"] - n1b / (n1b + n2b)) < 4.0 * s["x1_bottom10_se"]
    # hydrostatics: the wall pressures differ by the column weight
    pr = s["pressure"]
    assert abs((pr["bottom_wall"] - pr["top_wall"]) / pr["weight_per_area"] - 1.0) < 0.03


def _mix_case(swap: bool):
    mix = Mixture.create(dim=2, mass_ratio=2.0, size_ratio=1.4, alpha=0.8, x_1=0.35)
    N, g = 4.0, 1.0
    if not swap:
        return mix, N, g
    # the same physical column with the labels exchanged: units m_2' = m_1, sigma_2' = sigma_1
    return mix.swapped(), N * 1.4 ** (mix.dim - 1), g * 2.0


def _run(mix, N, g, seed, **kw):
    return run_column_dsmc(mix, driving="stochastic", particles_per_area=N, gravity=g, top="fixed",
                           temperature_ratio=0.6, options={**FAST, "transient": 3.0, "sampling": 10.0, "dt": 0.004,
                                                           "seed": seed, **kw}).summary


def _agree(a, b, key, sign=1.0, shift=0.0, n_se=4.0):
    va, vb = a[key], shift + sign * b[key]
    return abs(va - vb) <= n_se * math.hypot(a[key + "_se"], b[key + "_se"])


@pytest.mark.slow
def test_relabelling_gives_the_mirrored_column():
    a = _run(*_mix_case(False), seed=1)
    b = _run(*_mix_case(True), seed=2)
    assert _agree(a, b, "x1_bottom10", -1.0, 1.0)
    assert _agree(a, b, "x1_top10", -1.0, 1.0)
    assert _agree(a, b, "dz_cm", -1.0)
    assert _agree(a, b, "T_mid")


@pytest.mark.slow
def test_independent_seeds_agree_within_errors():
    mix, N, g = _mix_case(False)
    a, b = _run(mix, N, g, seed=11), _run(mix, N, g, seed=12)
    for key in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"):
        assert _agree(a, b, key), key
        assert a[key] != b[key]


def _cli(tmp_path, *args):
    import os
    env = {**os.environ, "PYTHONPATH": str(__import__("pathlib").Path(__file__).resolve().parents[2] / "src")}
    return subprocess.run([sys.executable, "-m", "granhydro.cli", "run", *args], capture_output=True, text=True,
                          env=env, cwd=tmp_path)


CASES = __import__("pathlib").Path(__file__).resolve().parents[2] / "cases"


@pytest.mark.parametrize("sets,needle", [
    (["scene.model=dsmc", "dsmc.particles=0"], "dsmc.particles must be > 0"),   # non-positive particle count
    (["scene.model=dsmc", "dsmc.particles=-5"], "dsmc.particles must be > 0"),
    (["scene.model=dsmc", "dsmc.particles=100", "dsmc.cells=40"], "too thin to hold a cell"),
    (["scene.model=dsmc", "dsmc.cells=25"], "multiple of 10"),
    (["scene.model=monte_carlo"], "scene.model must be one of"),
    (["scene.model=dsmc", "dsmc.kicks=sometimes"], "dsmc.kicks"),
    (["scene.model=dsmc", "dsmc.split=symmetric"], "dsmc.split must be"),
    (["scene.model=dsmc", "dsmc.sample_every=3"], "dsmc.sample_every must be even"),  # paired (the default)
    (["scene.model=dsmc", "dsmc.partcles=10"], "did you mean 'particles'"),
    (["scene.model=dsmc", "dsmc.max_wall=-1"], "dsmc.max_wall must be >= 0"),
    (["scene.model=dsmc", "dsmc.control_variates=3"], "dsmc.control_variates"),
])
def test_bad_dsmc_keys_are_one_line_case_errors(sets, needle):
    from granhydro.cases import CaseError, load_case
    with pytest.raises(CaseError) as exc:
        load_case(CASES / "column_driven.toml", sets)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("sets,needle", [
    (["dsmc.particles=1000"], "DSMC option"),                                   # DSMC key on a Navier-Stokes column
    (["scene.model=dsmc", "dsmc.particles=100"], "too thin to hold a cell"),     # automatic cells, too few particles
])
def test_bad_dsmc_input_is_one_line_exit_2_nothing_written(tmp_path, sets, needle):
    out = tmp_path / "out"
    res = _cli(tmp_path, str(CASES / "column_driven.toml"), "--out", str(out), "--set", *sets)
    assert res.returncode == 2, res.stderr
    assert needle in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_dsmc_section_on_a_transport_scene_is_refused(tmp_path):
    from granhydro.cases import CaseError, load_case
    case = tmp_path / "c.toml"
    case.write_text('[mixture]\nx1 = 0.5\n[scene]\nkind = "transport"\n[dsmc]\nseed = 1\n')
    with pytest.raises(CaseError, match="DSMC option"):
        load_case(case)


@pytest.mark.slow
def test_cli_runs_a_tiny_dsmc_column_and_writes_its_files(tmp_path):
    out = tmp_path / "o"
    res = _cli(tmp_path, str(CASES / "column_driven.toml"), "--out", str(out), "--set", "scene.model=dsmc",
               "mixture.dim=2", "scene.particles_per_area=3", "dsmc.cells=20", "dsmc.particles=1000",
               "dsmc.replicas=2", "dsmc.transient=0.5", "dsmc.sampling=1.0", "dsmc.dt=0.005", "output.figures=false")
    assert res.returncode == 0, res.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["model"] == "dsmc" and s["status"].startswith("ok")
    for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"):
        assert s["dsmc"][k + "_se"] > 0
    assert set(s["segregation"]) >= {"x1_bottom", "x1_top", "effect", "theory_effect"}
    assert "verdicts_agree" in s["navier_stokes"] and "max_abs_dx1" in s["navier_stokes"]["distance"]
    assert (out / "profiles.h5").exists() and (out / "profiles.csv").read_text().startswith("z,n1,n1_se")
    # the first result arrives early: provisional estimates with SEs after the first block round, printed once
    prov = json.loads((out / "provisional.json").read_text())
    assert prov["provisional"] is True and prov["blocks_per_replica"] >= 1 and prov["replicas"] == 2
    assert all(prov[k + "_se"] > 0 for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"))
    assert set(prov["navier_stokes"]) == {"x1_bottom10", "x1_top10", "dz_cm", "T_mid"}
    assert res.stdout.count("provisional (") == 1
    # two block rounds later, one line of the run's pace and the most it can still take
    assert res.stdout.count("pace: ") == 1 and "to the end of the sampling" in res.stdout
    assert res.stdout.index("provisional (") < res.stdout.index("pace: ")
    # ... and before it, at once, the Navier-Stokes prediction the DSMC tests (navier_stokes.json)
    pre = json.loads((out / "navier_stokes.json").read_text())
    assert pre["preview"] is True and pre["dsmc_numerics"]["cells"] == 20
    for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"):
        assert pre[k] == pytest.approx(s["navier_stokes"][k], rel=1e-12)
    assert res.stdout.index("Navier-Stokes (BVP) of this case") < res.stdout.index("provisional (")
    res2 = _cli(tmp_path, str(CASES / "column_driven.toml"), "--out", str(out), "--set", "scene.model=dsmc")
    assert res2.returncode == 2 and "not empty" in res2.stderr  # a finished run is never touched again


def test_navier_stokes_preview_is_the_bvp_of_the_case_before_any_dsmc():
    # the record written to navier_stokes.json before the DSMC kernels compile: the BVP's layer
    # fractions (layer_fractions of its profiles), its verdict and the DSMC numerics that will run
    from granhydro.cases import load_case
    from granhydro.hydro.scenes.column_dsmc import (layer_fractions, navier_stokes_preview,
                                                    navier_stokes_preview_line, prepare)

    case = load_case(CASES / "column_dsmc.toml").data
    prep = prepare(case)
    rec = navier_stokes_preview(prep)
    sol = prep["bvp"]
    lf = layer_fractions(sol.z, sol.n1, sol.n2)
    assert rec["x1_bottom10"] == lf["x1_bottom10"] and rec["x1_top10"] == lf["x1_top10"]
    assert rec["x1_bottom10"] > 0.3 > rec["x1_top10"]  # the heavy, large species 1 sinks (RBNE)
    assert rec["segregation"]["effect"] == "RBNE"
    assert rec["dsmc_numerics"]["replicas"] == 4 and rec["dsmc_numerics"]["cells"] == prep["numerics"]["cells"]
    assert len(rec["profiles"]["z"]) == len(sol.z)
    assert "x1_bottom10 = 0.4" in navier_stokes_preview_line(rec)


@pytest.mark.slow
def test_one_replica_provisional_waits_for_a_standard_error(tmp_path):
    # with one replica the first block round has no SE: the provisional line and file come with the
    # second block, never as "+- nan"
    out = tmp_path / "o"
    res = _cli(tmp_path, str(CASES / "column_driven.toml"), "--out", str(out), "--set", "scene.model=dsmc",
               "mixture.dim=2", "scene.particles_per_area=3", "dsmc.cells=20", "dsmc.particles=1000",
               "dsmc.replicas=1", "dsmc.blocks=4", "dsmc.transient=0.5", "dsmc.sampling=1.0", "dsmc.dt=0.005",
               "output.figures=false")
    assert res.returncode == 0, res.stderr
    assert "nan" not in res.stdout and res.stdout.count("provisional (") == 1
    prov = json.loads((out / "provisional.json").read_text())
    assert prov["blocks_per_replica"] >= 2 and all(prov[k + "_se"] > 0 for k in ("x1_bottom10", "x1_top10", "dz_cm", "T_mid"))


def test_pace_line_projects_the_remaining_rounds_to_the_cap():
    from granhydro.hydro.scenes.column_dsmc import pace_line
    first = {"blocks_per_replica": 2, "wall_time_s": 30.0, "blocks_max_per_replica": 200, "replicas": 4,
             "block_time_diffusion_times": 0.1, "adaptive_sampling": True}
    now = dict(first, blocks_per_replica=4, wall_time_s=36.0)  # 3 s per round, 196 rounds left
    line = pace_line(first, now)
    assert "3 s per block round" in line and "at most 9.8 min more" in line and "cap of 20 diffusion times" in line
    assert "at most 1.6 min more" in pace_line(first, now, max_wall=132.0)  # the wall-clock cap comes first
    assert pace_line(first, first) is None
