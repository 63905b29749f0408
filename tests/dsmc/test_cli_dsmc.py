"""granhydro dsmc and scene.kind = "dsmc": stable JSON keys, case validation, one-line errors."""

import json

import pytest

from granhydro.cases import CaseError, load_case
from granhydro.cli import main

TINY = ["--particles", "400", "--collisions", "2e5", "--replicas", "2", "--warmup", "5"]
KEYS = {"temperature_ratio", "temperature_ratio_error", "cooling_rate", "cooling_rate_error", "cumulants",
        "cumulants_error", "theory", "collisions", "collisions_per_second", "wall_time_s", "compile_time_s", "inputs"}


def test_dsmc_json_keys(capsys):
    assert main(["dsmc", "--dim", "2", "--mass-ratio", "2", "--alpha", "0.9", "--x1", "0.3", "--driving",
                 "stochastic", "--json", "--compact", *TINY]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert KEYS <= set(rec)
    assert {"temperature_ratio", "cooling_rate", "cumulants"} <= set(rec["theory"])
    assert rec["inputs"]["driving"] == "stochastic" and rec["inputs"]["dim"] == 2
    assert len(rec["cumulants"]) == 2 and rec["temperature_ratio_error"] > 0


def test_dsmc_out_dir_writes_json_and_figure(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["dsmc", "--alpha", "0.8", "--out", str(out), *TINY]) == 0
    assert "T1/T2" in capsys.readouterr().out
    rec = json.loads((out / "dsmc.json").read_text())
    assert KEYS <= set(rec) and "distributions" in rec
    assert (out / "distributions.png").stat().st_size > 5000


@pytest.mark.parametrize("args,needle", [
    (["--particles", "3"], "--particles"),
    (["--collisions", "-1"], "--collisions"),
    (["--replicas", "0"], "--replicas"),
    (["--x1", "0"], "x_1 must lie in (0, 1)"),
    (["--alpha", "1.5"], "--alpha"),
    (["--driving", "hot"], "--driving"),
])
def test_dsmc_bad_input(args, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["dsmc", *args])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1 and err.startswith("granhydro: error: ") and needle in err, err


def test_case_file_validates_and_runs(root, tmp_path, capsys):
    case = load_case(root / "cases" / "dsmc_hcs.toml")
    assert case.scene["kind"] == "dsmc"
    assert main(["run", str(root / "cases" / "dsmc_hcs.toml"), "--out", str(tmp_path / "r"), "--set",
                 "scene.particles=400", "--set", "scene.collisions=2e5", "--set", "scene.replicas=2",
                 "--set", "scene.warmup=5.0"]) == 0
    rec = json.loads((tmp_path / "r" / "dsmc.json").read_text())
    assert rec["inputs"]["seed"] == 1 and rec["inputs"]["driving"] == "free"


@pytest.mark.parametrize("override,needle", [
    ("scene.particles=2", "scene.particles"),
    ("scene.particles=1.5", "scene.particles must be an integer"),
    ("scene.replicas=0", "scene.replicas"),
    ("scene.collisions=-3", "scene.collisions"),
    ("scene.warmup=-1", "scene.warmup"),
    ("scene.partciles=10", "did you mean 'particles'"),
    ("mixture.x1=1.0", "mixture.x1"),
])
def test_case_bad_keys(root, override, needle):
    with pytest.raises(CaseError, match=None) as exc:
        load_case(root / "cases" / "dsmc_hcs.toml", [override])
    assert needle in str(exc.value)
