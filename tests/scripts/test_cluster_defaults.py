"""scripts/cluster_defaults.py applies issue 14's check as the issue states it (synthetic runs)."""

import numpy as np


def _run(t_end=53.6, width_at=None, status="ok", disc="finite_volume"):
    """A history sampled every 0.09 (not hitting 48 or 52 exactly) with n_max > 2 from tau = 40 and the
    cluster width falling through 1 cell at ``width_at``."""
    t = np.arange(0.0, t_end + 1e-9, 0.09)
    w = np.where(t < (width_at if width_at is not None else 1e9), 1.5, 0.95)
    return {"t_reached": float(t[-1]), "status": status, "discretization": disc,
            "history": {"tau": t.tolist(), "cluster_width_cells": w.tolist(), "n_max": np.where(t > 40, 5.0, 1.5).tolist()}}


def _err(n48=0.01, n52=0.05, smooth=0.01, cov52=51.99):
    return {"tau<=48": {"n_max": n48, "w_rms": smooth, "vorticity_rms": smooth, "T_mean": 0.0, "tau_covered": [0.0, 47.97]},
            "48-52": {"n_max": n52, "w_rms": smooth, "vorticity_rms": smooth, "T_mean": 0.0, "tau_covered": [48.06, cov52]}}


def test_check_passes_within_the_bounds_and_fails_outside_them(load_script):
    cd = load_script("cluster_defaults")
    ok = cd.check(_run(), _err())
    assert ok["tau<=48"]["passes"] and ok["48-52"]["passes"] and ok["passes_all"] and ok["reaches_53"]
    assert not cd.check(_run(), _err(n48=0.021))["tau<=48"]["passes"]  # 2 % up to tau = 48
    assert not cd.check(_run(), _err(n52=0.101))["48-52"]["passes"]  # 10 % over 48-52
    assert not cd.check(_run(), _err(smooth=0.03))["tau<=48"]["passes"]  # every quantity, not only peak n
    assert not cd.check(_run(), _err(cov52=51.2))["48-52"]["passes"]  # a run that stopped before 52
    assert not cd.check(_run(t_end=52.9), _err())["reaches_53"]
    assert not cd.check(_run(status="blow_up"), _err())["reaches_53"]


def test_default_stop_is_where_the_default_cluster_width_stop_ends_a_run_made_without_it(load_script):
    cd = load_script("cluster_defaults")
    r = _run(width_at=52.6)  # e.g. scene.min_cluster_cells = 0, run on past the default stop
    c = cd.check(r, _err())
    # narrow from the sample at 52.65 on; the finite-volume default waits 0.2 tau (box2d.CLUSTER_STOP_PERSIST)
    assert abs(c["t_reached_with_default_stop"] - 52.92) < 0.01 and not c["reaches_53"]
    assert abs(cd.default_stop(r | {"discretization": "spectral"}) - 52.65) < 0.01  # spectral: no wait
    r2 = _run(width_at=52.6)
    w = r2["history"]["cluster_width_cells"]
    w[int(round(52.83 / 0.09))] = 1.05  # one wide sample breaks the run of narrow ones: the wait starts again
    assert abs(cd.default_stop(r2) - 53.19) < 0.01  # narrow again from 52.92: the first sample 0.2 later
    assert cd.default_stop(_run(width_at=None)) == r["t_reached"]
