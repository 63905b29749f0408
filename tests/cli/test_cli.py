"""Command line: JSON interface, case runs, one-line errors with exit code 2."""

import json
import subprocess
import sys

import pytest

from granhydro.cli import main


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    return exc.value.code, capsys.readouterr()


def test_transport_json_keys(capsys):
    assert main(["transport", "--dim", "3", "--mass-ratio", "4", "--alpha", "0.9", "--x1", "0.2", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in ("temperature_ratio", "cooling_rate", "cumulants", "reduced", "theta", "inputs"):
        assert key in rec
    assert set(rec["reduced"]) >= {"D", "D_p", "D_prime", "eta", "D_dprime", "L", "lambda"}
    assert rec["temperature_ratio"] == pytest.approx(1.1593071634, rel=1e-9)
    assert rec["inputs"]["x_1"] == 0.2 and rec["inputs"]["driving"] == "free"
    assert rec["theta"] == pytest.approx(rec["temperature_ratio"] / 4)


def test_transport_separate_alphas_and_sonine(capsys):
    assert main(["transport", "--alpha11", "0.8", "--alpha22", "0.9", "--alpha12", "0.85", "--driving",
                 "stochastic", "--approximation", "sonine", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["inputs"]["alpha_11"] == 0.8 and rec["cumulants"][0] != 0.0


@pytest.mark.parametrize("args,flag", [
    (["--alpha", "1.5"], "--alpha"),
    (["--alpha", "0"], "--alpha"),
    (["--x1", "1.2"], "--x1"),
    (["--mass-ratio", "-1"], "--mass-ratio"),
    (["--dim", "4"], "--dim"),
    (["--driving", "shaken"], "--driving"),
    (["--alpha11", "0.9"], "--alpha11"),
    (["--alpha", "abc"], "--alpha"),
    (["--nonsense"], "--nonsense"),
])
def test_bad_flags_exit_2_one_line(args, flag, capsys):
    code, cap = run(["transport", *args], capsys)
    assert code == 2
    err = cap.err.strip()
    assert err.count("\n") == 0 and flag in err and "Traceback" not in err


def test_run_case_and_overrides(tmp_path, root, capsys):
    out = tmp_path / "o"
    assert main(["run", str(root / "cases/transport_default.toml"), "--out", str(out),
                 "--set", "mixture.alpha=[0.95,0.6,0.8]", "--set", "scene.driving=stochastic"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["transport"]["inputs"]["alpha_22"] == 0.6
    assert summary["transport"]["inputs"]["driving"] == "stochastic"
    code, cap = run(["run", str(root / "cases/transport_default.toml"), "--out", str(out)], capsys)
    assert code == 2 and "--overwrite" in cap.err


def test_several_overrides_after_one_set_flag(tmp_path, root, capsys):
    """`--set a=1 b=2` (one flag, several values) == `--set a=1 --set b=2`; the case may follow."""
    out = tmp_path / "o"
    assert main(["run", "--set", "mixture.alpha=0.7", "scene.driving=stochastic", "mixture.x1=0.25",
                 str(root / "cases/transport_default.toml"), "--out", str(out)]) == 0
    inputs = json.loads((out / "summary.json").read_text())["transport"]["inputs"]
    assert (inputs["alpha_11"], inputs["driving"], inputs["x_1"]) == (0.7, "stochastic", 0.25)
    code, cap = run(["run", str(root / "cases/transport_default.toml"), "--out", str(out), "--overwrite",
                     "--set", "mixture.alpha=0.7", "oops"], capsys)
    assert code == 2 and "--set expects section.key=value, got 'oops'" in cap.err


@pytest.mark.parametrize("override,needle", [
    ("mixture.alpah=0.5", "did you mean 'alpha'"),
    ("mixture.x1=-0.1", "mixture.x1"),
    ("mixture.alpha=[0.9,0.8]", "mixture.alpha"),
    ("mixture.dim=2.5", "mixture.dim"),
    ("scene.driving=shaken", "scene.driving"),
    ("scene.drving=free", "did you mean 'driving'"),
    ("nonsense", "--set"),
])
def test_bad_case_keys(tmp_path, root, capsys, override, needle):
    code, cap = run(["run", str(root / "cases/transport_default.toml"), "--out", str(tmp_path / "x"),
                     "--set", override], capsys)
    assert code == 2 and needle in cap.err and cap.err.strip().count("\n") == 0


def test_bad_toml_and_missing_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[mixture]\ndim = \n")
    code, cap = run(["run", str(bad), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "TOML syntax error" in cap.err and "line 2" in cap.err
    code, cap = run(["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "not found" in cap.err


def test_console_script_entry_point():
    res = subprocess.run([sys.executable, "-m", "granhydro.cli", "transport", "--alpha", "2"], capture_output=True,
                         text=True)
    assert res.returncode == 2 and res.stderr.startswith("granhydro: error:")
