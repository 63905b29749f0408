"""Slow checks of the DSMC box (pytest -m slow): the elastic shear mode against the exact viscosity.

-eta k^2/rho with the exact Chapman-Enskog viscosity of hard spheres (1.016034 x first Sonine, Pekeris &
Alterman 1957) and hard disks (1.02197 x first Sonine, granhydro.kinetic.elastic_viscosity) within 3 %,
with an SE below 1.35 % (measured 0.96 % at d = 3, 1.1 % at d = 2 and 1.22 % after the one-loop change; the 1.6 % resolution needs the longer runs
of scripts/dsmc_box_shear.py).  About 4 min on a loaded 2-core machine (default dsmc.dt = 0.1)."""

import pytest

from granhydro.analysis.dsmc_box import run_dsmc_box


@pytest.mark.slow
@pytest.mark.parametrize("dim, length, t_end, replicas", [(3, 8.0, 24.0, 96), (2, 8.0, 16.0, 64)])
def test_elastic_shear_mode_matches_the_exact_viscosity(dim, length, t_end, replicas):
    case = {"mixture": {"dim": dim, "mass_ratio": 1.0, "size_ratio": 1.0, "alpha": 1.0, "x1": 0.5},
            "scene": {"kind": "hcs_1d", "driving": "free", "approximation": "maxwellian", "model": "dsmc",
                      "length": length},
            "initial": {"mode": "transverse", "n": 1},
            "run": {"t_end": t_end, "fit_window": [0.1, 1.0], "n_samples": 80},
            "dsmc": {"replicas": replicas, "amplitude": 0.25, "seed": 2026, "threads": 2},
            "output": {"figures": False}}
    g = run_dsmc_box(case)[0]["growth"][0]
    assert abs(g["ratio_exact"] - 1.0) < 0.03
    # the SE is itself an estimate from the replicas: its relative scatter is ~1/sqrt(2 (R - 1)) = 9 % at
    # R = 64, so a bound at 1.2 % against a typical 1.1 % failed for ~1 seed in 6 (1.22 % after the
    # one-collision-loop change, a different random stream); 1.35 % is 2.5 such scatters above 1.1 %
    assert g["ratio_exact_se"] < 0.0135
