"""granhydro einstein: tracer diffusion, mobility and Einstein ratios (review Sec. 6)."""

import json

import numpy as np
import pytest

from granhydro.cli import main
from granhydro.kinetic import Mixture, tracer_diffusion


def _json(args, capsys):
    assert main(["einstein", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_keys_and_values(capsys):
    rec = _json(["--mass-ratio", "5", "--alpha", "0.6", "--driving", "gaussian", "--order", "2"], capsys)
    for key in ("eps", "eps_prime", "D", "chi", "order", "inputs", "temperature_ratio", "cumulants",
                "first_order", "sonine_diffusion", "sonine_mobility", "valid"):
        assert key in rec
    r = tracer_diffusion(Mixture(3, 5.0, 1.0, 0.6, 0.6, 0.6, 0.0), "gaussian", 2)
    assert rec["eps"] == pytest.approx(float(r.eps), rel=1e-14)
    assert rec["D"] == pytest.approx(float(r.D), rel=1e-14)
    assert rec["eps_prime"] == pytest.approx(rec["D"] / rec["chi"], rel=1e-12)
    assert rec["eps"] == pytest.approx(rec["eps_prime"] / rec["temperature_ratio"], rel=1e-12)
    assert rec["order"] == 2 and rec["inputs"]["driving"] == "gaussian" and rec["inputs"]["x_1"] == 0.0
    assert rec["first_order"]["eps"] == pytest.approx(1.0, rel=1e-12)
    assert len(rec["sonine_diffusion"]) == 2


def test_x1_is_ignored_and_defaults(capsys):
    a = _json(["--mass-ratio", "0.5", "--alpha", "0.7", "--x1", "0.9"], capsys)
    b = _json(["--mass-ratio", "0.5", "--alpha", "0.7"], capsys)
    assert a["eps"] == b["eps"] and a["D"] == b["D"]
    assert a["inputs"]["driving"] == "gaussian" and a["order"] == 2 and a["inputs"]["reference"] == "sonine"


@pytest.mark.parametrize("driving", ["gaussian", "stochastic", "free"])
def test_order_one_and_options(driving, capsys):
    rec = _json(["--dim", "2", "--mass-ratio", "10", "--alpha11", "0.9", "--alpha22", "0.5", "--alpha12", "0.7",
                 "--driving", driving, "--order", "1"], capsys)
    if driving != "free":
        assert rec["eps"] == pytest.approx(1.0, rel=1e-12)
    else:
        assert rec["eps"] > 1.0
    v = _json(["--mass-ratio", "2", "--alpha", "0.8", "--driving", driving, "--gas-cumulant", "--trial-weight",
               "reference", "--order", "3"], capsys)
    assert v["inputs"]["gas_cumulant"] is True and v["inputs"]["trial_weight"] == "reference" and v["order"] == 3
    assert np.isfinite(v["eps"])


def test_maxwellian_reference_gives_eps_one(capsys):
    rec = _json(["--mass-ratio", "5", "--alpha", "0.5", "--approximation", "maxwellian", "--order", "3"], capsys)
    assert rec["eps"] == pytest.approx(1.0, rel=1e-10) and rec["cumulants"] == [0.0, 0.0]


def test_table_output(capsys):
    assert main(["einstein", "--mass-ratio", "5", "--alpha", "0.6"]) == 0
    out = capsys.readouterr().out
    assert "eps (Eq. 6.3)" in out and "tracer limit" in out


@pytest.mark.parametrize("args,flag", [
    (["--order", "4"], "--order"),
    (["--order", "two"], "--order"),
    (["--driving", "shaken"], "--driving"),
    (["--alpha", "1.5"], "--alpha"),
    (["--mass-ratio", "0"], "--mass-ratio"),
    (["--dim", "1"], "--dim"),
    (["--trial-weight", "f0"], "--trial-weight"),
    (["--approximation", "exact"], "--approximation"),
    (["--alpha11", "0.9"], "--alpha11"),
])
def test_bad_input_one_line_exit_2(args, flag, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["einstein", *args])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert err.count("\n") == 1 and err.startswith("granhydro: error: ") and flag in err and "Traceback" not in err
