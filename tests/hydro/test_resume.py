"""Failure safety: interrupts leave a readable file and resume to the same result; blow-ups stop cleanly."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

pde = pytest.importorskip("pde")

from granhydro.cases import load_case  # noqa: E402
from granhydro.hydro import runs  # noqa: E402
from granhydro.hydro.scenes.box1d import run_box_1d  # noqa: E402

SETS = ["scene.n_cells=64", "run.t_end=12.0", "run.n_samples=120", "output.snapshots=12"]


def _case(root, extra=()):
    return load_case(root / "cases/hcs_1d_longitudinal.toml", [*SETS, *extra]).data


class _StopAt:
    """A py-pde tracker that raises KeyboardInterrupt (as Ctrl-C would) once tau >= t_stop."""

    def __init__(self, t_stop):
        self.t_stop = t_stop

    def tracker(self):
        def cb(state, t):
            if t >= self.t_stop:
                raise KeyboardInterrupt

        return pde.CallbackTracker(cb, interrupts=0.5)


def test_interrupt_then_resume_matches_uninterrupted(tmp_path, root):
    case = _case(root)
    ref = run_box_1d(case, tmp_path / "ref")
    out = tmp_path / "cut"
    with pytest.raises(runs.Interrupted, match="resume"):
        run_box_1d(case, out, extra_trackers=[_StopAt(6.2).tracker()])
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    with h5py.File(out / "fields.h5", "r") as f:  # readable, holds every frame up to the interrupt
        assert list(f["times"][:]) == pytest.approx([0, 1, 2, 3, 4, 5, 6])
    stored_case, point = runs.load_resume(out)
    assert point.t == pytest.approx(6.0)
    res = run_box_1d(stored_case, out, resume=point)
    np.testing.assert_allclose(res.final_state, ref.final_state, rtol=1e-12, atol=1e-14)
    g, g_ref = res.summary["growth"][0], ref.summary["growth"][0]
    assert g["simulated"] == pytest.approx(g_ref["simulated"], rel=1e-12)
    with h5py.File(out / "fields.h5", "r") as f:
        assert f["times"].shape[0] == 13
    assert json.loads((out / "run.json").read_text())["status"] == "ok"
    with pytest.raises(ValueError, match="already finished"):
        runs.load_resume(out)


def test_blow_up_stops_with_time_field_and_location(tmp_path, root):
    case = _case(root, ["run.dt=0.5", "run.n_samples=24", "scene.n_cells=128"])  # dt far past the RK4 limit
    with pytest.raises(runs.BlowUp, match=r"blow-up at tau = .*: (n1|n2|gx|T) .* at cell"):
        run_box_1d(case, tmp_path / "b")
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert summary["status"] == "blow_up"
    with h5py.File(tmp_path / "b" / "fields.h5", "r") as f:
        assert f["times"].shape[0] >= 1


def _wait_for_frames(path, n_frames: int, timeout: float = 120.0) -> None:
    """Poll a running process's HDF5 output until it holds ``n_frames`` frames (or the timeout)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        time.sleep(0.3)
        try:
            with h5py.File(path, "r") as f:
                if f["times"].shape[0] >= n_frames:
                    return
        except (OSError, KeyError):
            pass


@pytest.mark.slow
def test_sigterm_in_a_real_process_then_cli_resume(tmp_path, root):
    out = tmp_path / "sig"
    cmd = [sys.executable, "-m", "granhydro.cli", "run", str(root / "cases/hcs_1d_longitudinal.toml"), "--out",
           str(out), "--set", "scene.n_cells=512", "--set", "run.t_end=40.0", "--set", "output.snapshots=40"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_frames(out / "fields.h5", 3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "resume" in err
    res = subprocess.run([sys.executable, "-m", "granhydro.cli", "run", "--resume", str(out)], capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"


@pytest.mark.parametrize("solver,tol", [("granhydro-rk4", 1e-10), ("granhydro-imex", 5e-3)])
def test_2d_interrupt_then_resume(tmp_path, root, solver, tol):
    """Fixed-step RK4 resumes exactly; adaptive SBDF2 restarts its multistep history, so it agrees
    to its time-discretisation error (measured 2.8e-4 relative at this resolution when the 0.25 sampling
    interval set the step; 2.2e-3 since the run takes its CFL step ~0.6 and samples every 1.0, issue 14)."""
    from granhydro.hydro.scenes.box2d import run_box_2d

    sets = ["scene.n_cells=32", "run.t_end=6.0", "run.n_samples=24", "output.snapshots=6", "output.figures=false",
            f"run.solver='{solver}'"]
    case = load_case(root / "cases/hcs_2d_clusters.toml", sets).data
    ref = run_box_2d(case, tmp_path / "ref")
    out = tmp_path / "cut"
    with pytest.raises(runs.Interrupted):
        run_box_2d(case, out, extra_trackers=[_StopAt(3.2).tracker()])
    stored_case, point = runs.load_resume(out)
    assert point.t == pytest.approx(3.0)
    res = run_box_2d(stored_case, out, resume=point)
    scale = np.abs(ref.final_state).max()
    assert np.abs(res.final_state - ref.final_state).max() < tol * scale
    assert res.summary["history"]["tau"] == pytest.approx(ref.summary["history"]["tau"])
    with h5py.File(out / "fields.h5", "r") as f:
        assert list(f["times"][:]) == pytest.approx([0, 1, 2, 3, 4, 5, 6])


def test_column_interrupt_then_resume(tmp_path, root):
    from granhydro.hydro.scenes.column import run_column

    case = load_case(root / "cases/column_driven.toml", ["scene.n_cells=24", "output.figures=false"]).data
    ref = run_column(case, tmp_path / "ref", figures=False, bvp=False)
    out = tmp_path / "cut"
    from granhydro.hydro.scenes import column as col

    orig = col.integrate_to_steady
    with pytest.raises(runs.Interrupted, match="resume"):

        def stopping(*args, **kw):  # stop after the first few checks, as Ctrl-C would
            kw["t_max"] = 3 * kw["check_interval"] + 1e-9
            sr = orig(*args, **kw)
            raise runs.Interrupted(f"interrupted at t = {sr.t:.6g}")

        col.integrate_to_steady = stopping
        try:
            run_column(case, out, figures=False, bvp=False)
        finally:
            col.integrate_to_steady = orig
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    stored_case, point = runs.load_resume(out)
    assert point.t > 0
    res = run_column(stored_case, out, figures=False, bvp=False, resume=point)
    assert res.summary["status"] == "ok" and res.summary["steady_state"]["reached"]
    for k in ("n1", "n2", "T"):
        np.testing.assert_allclose(res.profiles[k], ref.profiles[k], rtol=1e-6, atol=1e-9)


@pytest.mark.slow
def test_sigterm_during_a_long_scipy_interval_stops_at_once(tmp_path, root):
    """The column's BDF runs inside one solve_ivp call between tracker times; SIGTERM must still end the
    run within a second or two (the stop flag is polled in the RHS), and resuming reproduces the
    uninterrupted fields to round-off."""
    sets = ["--set", "scene.n_cells=1024", "output.figures=false", "run.steady_tol=1e-200", "run.t_max=3000"]
    base = [sys.executable, "-m", "granhydro.cli", "run", str(root / "cases/column_driven.toml")]
    out, ref = tmp_path / "int", tmp_path / "ref"
    proc = subprocess.Popen([*base, "--out", str(out), *sets], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_frames(out / "fields.h5", 3)
    t_sig = time.time()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "resume" in err and time.time() - t_sig < 5.0
    assert subprocess.run([sys.executable, "-m", "granhydro.cli", "run", "--resume", str(out)],
                          capture_output=True, timeout=600).returncode == 0
    assert subprocess.run([*base, "--out", str(ref), *sets], capture_output=True, timeout=600).returncode == 0
    with h5py.File(out / "fields.h5", "r") as fa, h5py.File(ref / "fields.h5", "r") as fb:
        a, b = fa["data"][-1], fb["data"][-1]
        assert fa["times"][-1] == fb["times"][-1]
    for row in (0, 1, 3):  # n1, n2, T (G ~ 1e-18 at steady state)
        assert np.max(np.abs(a[row] - b[row])) < 1e-10 * np.max(np.abs(b[row]))


def test_history_is_written_at_the_first_sample_after_the_start_and_restored_before_a_frame(tmp_path):
    # the first result of a time-dependent run: history.json holds the first sample after the start
    # at once (not only at the next frame); a resume from the frame at t = 0 keeps only the samples
    # before it, so the extra writes never leak into a resumed record
    from types import SimpleNamespace

    from granhydro.hydro.trackers import GrowthTracker

    path = tmp_path / "history.json"
    g = GrowthTracker(lambda y: complex(y.sum(), 0.0), 0.1, history_path=path, frame_dt=10.0,
                      measures={"m": lambda y, t: float(t)})
    g.handle(SimpleNamespace(data=np.ones(3)), 0.0)  # on a frame
    assert json.loads(path.read_text())["times"] == [0.0]
    g.handle(SimpleNamespace(data=2 * np.ones(3)), 0.1)  # the first sample after the start
    assert json.loads(path.read_text())["times"] == [0.0, 0.1]
    g.handle(SimpleNamespace(data=3 * np.ones(3)), 0.2)  # between frames, within WRITE_EVERY_S: not rewritten
    assert json.loads(path.read_text())["times"] == [0.0, 0.1]
    r = GrowthTracker(lambda y: 0j, 0.1, history_path=tmp_path / "h2.json", frame_dt=10.0, measures={"m": None})
    r.restore(json.loads(path.read_text()), 0.1)  # resumed from a frame at 0.1: the sample at 0.1 is dropped
    assert r.times == [0.0] and r.samples["m"] == [0.0]
