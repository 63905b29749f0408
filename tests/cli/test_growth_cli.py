"""granhydro growth / convergence on the command line: files written, one-line errors, exit 2."""

import json

import pytest

pytest.importorskip("pde")
pytest.importorskip("numba")

from granhydro.cli import main  # noqa: E402

SHORT = ["--set", "scene.n_cells=32", "--set", "run.t_end=4.0", "--set", "run.n_samples=20"]


def test_growth_command(root, tmp_path, capsys):
    out = tmp_path / "g"
    rc = main(["growth", str(root / "cases" / "hcs_1d_transverse.toml"), "--k-indices", "1,2,3", "--out", str(out),
               *SHORT])
    assert rc == 0
    rec = json.loads((out / "growth.json").read_text())
    assert [g["n"] for g in rec["growth"]] == [1, 2, 3]
    assert rec["growth"][1]["relative_error"] is None  # n = 2 sits exactly at k_c
    assert (out / "growth.csv").exists() and (out / "growth.png").exists()
    assert "relative_error" in capsys.readouterr().out


def test_convergence_command(root, tmp_path, capsys):
    out = tmp_path / "c"
    rc = main(["convergence", str(root / "cases" / "hcs_1d_longitudinal.toml"), "--grids", "16,32", "--tolerances",
               "0.9", "--out", str(out), *SHORT])
    assert rc == 0
    rec = json.loads((out / "convergence.json").read_text())
    assert len(rec["rows"]) == 2 and "observed_order" in rec
    assert (out / "convergence.csv").exists() and (out / "convergence.png").exists()
    assert "observed order" in capsys.readouterr().out


@pytest.mark.parametrize("args, word", [
    (["growth", "{c}", "--k-indices", "1,5"], "n <= 4"),
    (["growth", "{c}", "--k-indices", "1,a"], "--k-indices"),
    (["growth", "{c}", "--branch", "9"], "--branch"),
    (["growth", "{c}", "--set", 'initial.mode="noise"'], "mode initial condition"),
    (["convergence", "{c}", "--grids", "4"], "--grids"),
    (["convergence", "{c}", "--tolerances", "0,x"], "--tolerances"),
    (["growth", "missing.toml"], "not found"),
])
def test_bad_input_one_line_exit_2(root, tmp_path, capsys, args, word):
    case = str(root / "cases" / "hcs_1d_transverse.toml")
    argv = [a.replace("{c}", case) for a in args] + ["--out", str(tmp_path / "x"), *SHORT]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and word in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()
