"""approximation = "modified_sonine" through the command line and the case files."""

import json

import pytest

from granhydro.cli import main


def test_transport_json_modified_sonine(capsys):
    args = ["transport", "--dim", "2", "--mass-ratio", "3", "--size-ratio", "1.5", "--alpha", "0.7", "--x1", "0.4",
            "--json"]
    assert main(args + ["--approximation", "sonine"]) == 0
    son = json.loads(capsys.readouterr().out)
    assert main(args + ["--approximation", "modified_sonine"]) == 0
    msa = json.loads(capsys.readouterr().out)
    assert msa["inputs"]["approximation"] == "modified_sonine"
    assert msa["temperature_ratio"] == son["temperature_ratio"]  # same homogeneous state
    assert msa["cumulants"] == son["cumulants"]
    for k in ("D", "eta", "lambda"):
        assert msa["reduced"][k] != pytest.approx(son["reduced"][k], rel=1e-6), k


def test_dispersion_json_modified_sonine(capsys):
    assert main(["dispersion", "--dim", "3", "--mass-ratio", "4", "--alpha", "0.9", "--x1", "0.2",
                 "--approximation", "modified_sonine", "--k", "0:2:5", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["inputs"]["approximation"] == "modified_sonine"


def test_case_file_accepts_modified_sonine(tmp_path, root, capsys):
    out = tmp_path / "o"
    assert main(["run", str(root / "cases/transport_default.toml"), "--out", str(out),
                 "--set", "scene.approximation=modified_sonine"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["transport"]["inputs"]["approximation"] == "modified_sonine"


def test_unknown_approximation_names_the_choices(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["transport", "--approximation", "modified"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--approximation" in err and "modified_sonine" in err
