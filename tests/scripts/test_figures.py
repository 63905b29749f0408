"""The figure scripts run (quick grids) and write non-empty PNGs."""

import pathlib

import pytest

SCRIPTS = pathlib.Path(__file__).resolve().parents[2] / "scripts"


@pytest.mark.parametrize("name,expected", [
    ("fig_kinetic", {"fig01_temperature_ratio.png", "fig02_tracer_diffusion.png", "fig03_viscosity_mass.png",
                     "fig04_viscosity_size.png", "fig05_einstein_gaussian.png", "fig06_einstein_stochastic.png",
                     "fig08_bne_same_material.png",
                     "fig09_bne_composition.png", "fig10_bne_inelasticity.png"}),
    ("fig_usf", {"fig11_usf_temperature_ratio.png", "fig12_usf_pressure.png", "fig13_usf_viscosity.png"}),
    ("fig_approximations", {"fig_approx_kc.png", "fig_approx_bne.png"}),
])
def test_figure_script_quick(tmp_path, name, expected, load_script):
    import numpy as np

    with np.errstate(all="ignore"):
        load_script(name).main(["--quick", "--out", str(tmp_path)])
    made = {p.name for p in tmp_path.glob("*.png")}
    assert expected <= made
    assert all((tmp_path / n).stat().st_size > 5000 for n in expected)


def test_benchmark_figures_from_committed_results(tmp_path, load_script):
    """scripts/plot_benchmarks.py redraws every benchmark figure from the committed JSON."""
    import shutil

    for p in (SCRIPTS.parent / "benchmarks").glob("*.json"):
        shutil.copy(p, tmp_path / p.name)
    written = load_script("plot_benchmarks").plot_all(tmp_path)
    assert {p.name for p in written} == {"growth_1d.png", "hcs_2d.png", "column.png", "baseline_pde.png", "kinetic.png",
                                       "sweep.png", "dsmc.png"}
    assert all(p.stat().st_size > 10_000 for p in written)
