"""The figure scripts run (quick grids) and write non-empty PNGs."""

import importlib.util
import pathlib

import pytest

SCRIPTS = pathlib.Path(__file__).resolve().parents[2] / "scripts"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name,expected", [
    ("fig_kinetic", {"fig01_temperature_ratio.png", "fig02_tracer_diffusion.png", "fig03_viscosity_mass.png",
                     "fig04_viscosity_size.png", "fig05_06_einstein_first_sonine.png", "fig08_bne_same_material.png",
                     "fig09_bne_composition.png", "fig10_bne_inelasticity.png"}),
    ("fig_usf", {"fig11_usf_temperature_ratio.png", "fig12_usf_pressure.png", "fig13_usf_viscosity.png"}),
])
def test_figure_script_quick(tmp_path, name, expected):
    import numpy as np

    with np.errstate(all="ignore"):
        _load(name).main(["--quick", "--out", str(tmp_path)])
    made = {p.name for p in tmp_path.glob("*.png")}
    assert expected <= made
    assert all((tmp_path / n).stat().st_size > 5000 for n in expected)


def test_benchmark_figures_from_committed_results(tmp_path):
    """scripts/plot_benchmarks.py redraws every benchmark figure from the committed JSON."""
    import shutil

    for p in (SCRIPTS.parent / "benchmarks").glob("*.json"):
        shutil.copy(p, tmp_path / p.name)
    written = _load("plot_benchmarks").plot_all(tmp_path)
    assert {p.name for p in written} == {"growth_1d.png", "hcs_2d.png", "column.png", "baseline_pde.png", "kinetic.png",
                                        "dsmc.png"}
    assert all(p.stat().st_size > 10_000 for p in written)
