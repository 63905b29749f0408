"""The printed compile time is the whole truth (issue 15): every numba compilation of a run, wherever
it happens, is in ``compile_time_s``, and none of it in ``stepping_time_s``."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

numba = pytest.importorskip("numba")

from granhydro._compile_clock import RunClock, compiled_seconds  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _fresh_function():
    """A new dispatcher (not cached to disk): its first call compiles."""
    @numba.njit(cache=False)
    def f(x):
        s = 0.0
        for i in range(x.shape[0]):
            s += x[i] * i
        return s

    return f


def test_compilation_outside_the_warm_up_is_compile_time_not_stepping():
    import numpy as np

    clock = RunClock()
    before, inside = _fresh_function(), _fresh_function()
    c0 = compiled_seconds()
    before(np.ones(3))  # setup that compiles (before the timed warm-up)
    c_setup = compiled_seconds() - c0
    clock.warm_up_start()
    time.sleep(0.01)
    clock.warm_up_end()
    clock.stepping_start()
    c1 = compiled_seconds()
    inside(np.ones(3))  # a compilation inside the stepping (a new signature, say)
    c_step = compiled_seconds() - c1
    time.sleep(0.01)
    clock.stepping_end()
    assert c_setup > 0 and c_step > 0
    assert clock.numba_compile_s == pytest.approx(c_setup + c_step, rel=1e-6)
    assert clock.compile_s >= clock.numba_compile_s + 0.01 * 0.9  # warm-up wall + everything compiled
    assert 0.009 <= clock.stepping_s < 0.01 + c_step  # the stepping without its compilation


WRAPPER = r"""
import json, sys
from numba.core import event as ev
rec_cm = ev.install_recorder("numba:compile")
rec = rec_cm.__enter__()
from granhydro.cli import main
code = main(["run", *sys.argv[2:]])
rec_cm.__exit__(None, None, None)
depth, start, total = 0, 0.0, 0.0
for ts, e in rec.buffer:
    if e.is_start:
        if depth == 0:
            start = ts
        depth += 1
    else:
        depth -= 1
        if depth == 0:
            total += ts - start
json.dump({"numba_compile_s": total, "exit_code": code}, open(sys.argv[1], "w"))
"""

RUNS = {
    "hcs_1d": ["cases/hcs_1d_longitudinal.toml", "--set", "scene.n_cells=32", "--set", "run.t_end=1",
               "--set", "run.n_samples=10"],
    "hcs_1d_spectral": ["cases/hcs_1d_longitudinal.toml", "--set", "scene.discretization=spectral",
                        "--set", "scene.n_cells=16", "--set", "run.t_end=1", "--set", "run.n_samples=10"],
    "hcs_2d": ["cases/hcs_2d_clusters.toml", "--set", "scene.n_cells=32", "--set", "scene.boxes=1", "--set", "run.t_end=0.5",
               "--set", "output.figures=false"],
    "column": ["cases/column_driven.toml", "--set", "scene.n_cells=16", "--set", "output.figures=false"],
}


@pytest.mark.slow
@pytest.mark.parametrize("scene", sorted(RUNS))
def test_printed_compile_time_covers_all_numba_compilation_on_an_empty_cache(scene, tmp_path):
    """A run on an empty numba cache (a fresh clone): summary.json compile_time_s >= all numba compilation
    in the process (numba's event API, recorded outside granhydro) and numba_compile_s agrees with it."""
    stats, out = tmp_path / "stats.json", tmp_path / "out"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "MPLBACKEND": "Agg",
           "PYTHONPATH": str(ROOT / "src")}
    env.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run([sys.executable, "-c", WRAPPER, str(stats), *RUNS[scene], "--out", str(out)], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    measured = json.loads(stats.read_text())["numba_compile_s"]
    s = json.loads((out / "summary.json").read_text())
    assert measured > 0.5  # it did compile (empty cache)
    assert s["compile_time_s"] >= measured
    assert s["numba_compile_s"] == pytest.approx(measured, rel=0.02, abs=0.05)
    assert f"compile {s['compile_time_s']:.2f} s" in res.stdout
