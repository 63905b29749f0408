"""``granhydro dispersion``: stable JSON keys, the Fig. 7 numbers, plotting, one-line errors."""

import json

import numpy as np
import pytest

from granhydro.cli import main

FIG7 = ["--dim", "3", "--mass-ratio", "4", "--size-ratio", "1", "--alpha", "0.9", "--x1", "0.2"]


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    return exc.value.code, capsys.readouterr()


def test_json_keys_and_values(capsys):
    assert main(["dispersion", *FIG7, "--k", "0:1.5:31", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert {"k", "transverse", "longitudinal", "k_critical", "inputs"} <= set(rec)
    assert rec["k_critical"]["transverse"] == pytest.approx(1.1465813567, abs=1e-8)
    assert rec["k_critical"]["longitudinal"] == pytest.approx(0.7381491933, abs=1e-8)
    assert rec["inputs"]["x_1"] == 0.2 and rec["inputs"]["mass_ratio"] == 4.0
    assert rec["inputs"]["k"] == {"start": 0.0, "stop": 1.5, "num": 31}
    k, s = np.array(rec["k"]), np.array(rec["longitudinal"])
    assert k.shape == (31,) and s.shape == (31, 4, 2) and len(rec["transverse"]) == 31
    assert np.all(np.diff(s[..., 0], axis=1) <= 1e-12)  # largest real part first
    z = rec["cooling_rate"]
    np.testing.assert_allclose(s[0, :, 0], [z / 2, 0, 0, -z / 2], atol=1e-13)
    np.testing.assert_allclose(rec["transverse"], z / 2 - (z / 2) * (k / rec["k_critical"]["transverse"]) ** 2,
                               atol=1e-13)


def test_default_grid_and_table(capsys):
    assert main(["dispersion", *FIG7]) == 0
    out = capsys.readouterr().out
    assert "k_par_c = 0.73814919" in out and "k_perp_c = 1.14658135" in out
    assert len(out.strip().splitlines()) == 4 + 201


def test_plot(tmp_path, capsys):
    path = tmp_path / "disp.png"
    assert main(["dispersion", *FIG7, "--k", "0:2:41", "--plot", str(path), "--json", "--compact"]) == 0
    assert path.stat().st_size > 5000
    assert len(capsys.readouterr().out.strip().splitlines()) == 1


@pytest.mark.parametrize("args,needle", [
    (["--k", "0:2"], "--k"),
    (["--k", "2:1:5"], "--k"),
    (["--k", "-1:1:5"], "--k"),
    (["--k", "0:1:0"], "--k NUM"),
    (["--k", "0:1:2.5"], "--k"),
    (["--x1", "-0.1"], "--x1"),
    (["--x1", "1.1"], "--x1"),
    (["--driving", "gaussian"], "--driving"),
    (["--alpha", "1.5"], "--alpha"),
    (["--plot", "/nonexistent-dir/x.png"], "--plot"),
])
def test_bad_input_one_line_exit_2(args, needle, capsys):
    code, cap = run(["dispersion", *args], capsys)
    assert code == 2
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granhydro: error: ") and needle in lines[0]
    assert cap.out == ""


def test_fig_dispersion_script_quick(tmp_path, root):
    """scripts/fig_dispersion.py (review Fig. 7) runs on its quick grid and writes a PNG."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("fig_dispersion", root / "scripts" / "fig_dispersion.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    (path,) = mod.main(["--quick", "--out", str(tmp_path)])
    assert path.name == "fig07_dispersion.png" and path.stat().st_size > 5000
