"""State files (granhydro.hydro.states): layout, export/import round trip in 1D and 2D, band-limited
resampling, and every bad-file message (exit 2, one line, via the CLI)."""

import json
import math

import numpy as np
import pytest

pytest.importorskip("pde")
h5py = pytest.importorskip("h5py")

from granhydro.cli import main  # noqa: E402
from granhydro.hydro import states  # noqa: E402
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402
from granhydro.hydro.scenes.box1d import run_box_1d  # noqa: E402
from granhydro.kinetic import Mixture  # noqa: E402

MIX = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}  # review Fig. 7
M1, M2 = 0.8, 0.2  # masses in units of m1 + m2 for m1/m2 = 4


def _case_text(kind: str, n_cells: int, path: str, extra: str = "", t_end: float = 0.4) -> str:
    mix = "\n".join(f"{k} = {v}" for k, v in MIX.items())
    return (f"[mixture]\n{mix}\n[scene]\nkind = \"{kind}\"\nn_cells = {n_cells}\n{extra}\n"
            f"[initial]\nmode = \"file\"\npath = \"{path}\"\n[run]\nt_end = {t_end}\nn_samples = 10\n"
            f"[output]\nsnapshots = 2\nfigures = false\n")


def _smooth_fields(N: int, dim: int, L: float, rng) -> dict:
    """A band-limited state (modes |m| <= 3) on the cell-centred grid."""
    s = (np.arange(N) + 0.5) * L / N
    grids = np.meshgrid(*([s] * dim), indexing="ij")

    def field(amp):
        out = np.zeros(grids[0].shape)
        for m in range(1, 4):
            for g in grids:
                a, b = amp * rng.standard_normal(2) / m
                out += a * np.cos(2 * math.pi * m * g / L) + b * np.sin(2 * math.pi * m * g / L)
        return out

    f = {"x1": 0.2 + field(0.01), "n": 1.0 + field(0.05), "T": 1.0 + field(0.05), "wx": field(0.05)}
    if dim == 2:
        f["wy"] = field(0.05)
    return f


def _write(path, fields, length=30.0, **attrs):
    with h5py.File(path, "w") as f:
        for k, v in fields.items():
            f.create_dataset(k, data=v)
        if length is not None:
            f.attrs["length"] = length
        for k, v in attrs.items():
            f.attrs[k] = v


# --- resampling --------------------------------------------------------------------------------

@pytest.mark.parametrize("n_from, n_to", [(16, 32), (16, 24), (15, 32), (32, 17), (17, 16), (32, 16)])
def test_band_limited_field_is_reproduced_on_the_new_grid(n_from, n_to, rng):
    m_top = (min(n_from, n_to) - 1) // 2  # strictly inside both grids' bands
    c = rng.standard_normal(m_top + 1) + 1j * rng.standard_normal(m_top + 1)

    def sample(n):
        x = (np.arange(n) + 0.5) / n
        return np.real(sum(c[m] * np.exp(2j * math.pi * m * x) for m in range(m_top + 1)))

    assert np.max(np.abs(states.resample(sample(n_from), n_to) - sample(n_to))) < 1e-13


@pytest.mark.parametrize("n, n_up", [(16, 32), (16, 25), (15, 40)])
def test_up_then_down_sampling_is_the_identity(n, n_up, rng):
    """Any samples, including the even grid's Nyquist mode (split evenly between +-N/2)."""
    f = rng.standard_normal((n, n))
    back = states.resample(states.resample(f, n_up), n)
    assert np.max(np.abs(back - f)) < 1e-13
    nyq = np.cos(np.pi * np.arange(n))[:, None] * np.ones((1, n))  # (-1)^j: pure Nyquist along x
    if n % 2 == 0:
        assert np.max(np.abs(states.resample(states.resample(nyq, n_up), n) - nyq)) < 1e-13


def test_resampling_keeps_totals_and_the_file_state(tmp_path, rng):
    """A 24^2 file started on 40^2 cells: species numbers and momentum are the file's (k = 0 mode)."""
    fields = _smooth_fields(24, 2, 30.0, rng)
    states.write_state(tmp_path / "s.h5", fields, 30.0)
    y24 = states.rows_from_state(fields, M1, M2)
    y40 = states.initial_rows(tmp_path / "s.h5", 2, 40, M1, M2, 0.2)
    for r in range(4):
        assert abs(y40[r].mean() - y24[r].mean()) < 1e-14
    assert np.max(np.abs(states.resample(y40, 24, axes=(1, 2)) - y24)) < 1e-13


# --- export / import round trip ------------------------------------------------------------------

def _noise_run_2d(tmp_path):
    case = {"mixture": dict(MIX), "scene": {"kind": "hcs_2d", "n_cells": 32, "length": 30.0, "driving": "free",
                                            "approximation": "maxwellian"},
            "initial": {"mode": "noise", "amplitude": 0.05, "seed": 3},
            "run": {"t_end": 3.0, "n_samples": 10}, "output": {"snapshots": 4, "figures": False}}
    # (t_end = 3: with t_end = 1 the 4 frames would be 0.25 apart, below the CFL step ~0.7, and the
    # run would thin them to one per step -- issue 14's sampling rule)
    out = tmp_path / "run2d"
    run_box_2d(case, out)
    return out


def test_2d_export_then_import_is_the_identity(tmp_path, capsys):
    out = _noise_run_2d(tmp_path)
    with h5py.File(out / "fields.h5", "r") as f:
        frames = np.array(f["data"])
        times = np.array(f["times"])
    assert main(["export", str(out), "--out", str(tmp_path / "f2.h5"), "--frame", "2"]) == 0
    assert "frame 2" in capsys.readouterr().out
    with h5py.File(tmp_path / "f2.h5", "r") as f:
        assert set(f) == {"x1", "n", "T", "wx", "wy", "vorticity"} and f["n"].shape == (32, 32)
        assert f.attrs["length"] == 30.0 and f.attrs["tau"] == pytest.approx(times[2], abs=1e-12)
        vort = np.array(f["vorticity"])
    # the exported vorticity is the history's diagnostic (spectral derivative of the samples)
    y2 = frames[2]
    rho = M1 * y2[0] + M2 * y2[1]
    assert np.allclose(vort, states.vorticity(y2[2] / rho, y2[3] / rho, 30.0 / 32), rtol=0, atol=1e-14)
    y = states.initial_rows(tmp_path / "f2.h5", 2, 32, M1, M2, 0.2)
    assert np.max(np.abs(y - frames[2])) < 1e-15 * np.max(np.abs(frames[2])) * 10
    # a run started from it (scene.length = 0: the file's) stores exactly that state at tau = 0
    # and the run continues the file's clock (tau), so t_end must lie after it
    (tmp_path / "c.toml").write_text(_case_text("hcs_2d", 32, "f2.h5", "length = 0.0", t_end=times[2] + 0.3))
    assert main(["run", str(tmp_path / "c.toml"), "--out", str(tmp_path / "again")]) == 0
    with h5py.File(tmp_path / "again" / "fields.h5", "r") as f:
        assert np.max(np.abs(np.array(f["data"][0]) - frames[2])) < 1e-14
        assert f["times"][0] == pytest.approx(times[2], abs=1e-12)
        assert json.loads(json.loads(f.attrs["parameters"]))["length"] == 30.0  # py-pde encodes info twice
    # --all: a leading frame axis and tau
    assert main(["export", str(out), "--out", str(tmp_path / "all.h5"), "--all"]) == 0
    with h5py.File(tmp_path / "all.h5", "r") as f:
        assert f["x1"].shape == (frames.shape[0], 32, 32) and np.allclose(f["tau"], times)
        assert np.max(np.abs(np.array(f["n"]) - frames[:, 0] - frames[:, 1])) < 1e-15


def test_1d_export_then_import_is_the_identity(tmp_path):
    case = {"mixture": dict(MIX), "scene": {"kind": "hcs_1d", "n_cells": 64, "length": 30.0, "driving": "free",
                                            "approximation": "maxwellian"},
            "initial": {"mode": "noise", "amplitude": 1e-3, "seed": 1},
            "run": {"t_end": 0.5, "n_samples": 10}, "output": {"snapshots": 2}}
    out = tmp_path / "run1d"
    run_box_1d(case, out)
    with h5py.File(out / "fields.h5", "r") as f:
        last = np.array(f["data"][-1])
    assert main(["export", str(out), "--out", str(tmp_path / "s1.h5")]) == 0
    assert states.file_has_wy(tmp_path / "s1.h5")  # the noise box carries the shear velocity
    y = states.initial_rows(tmp_path / "s1.h5", 1, 64, M1, M2, 0.2, transverse=True)
    assert np.max(np.abs(y - last)) < 1e-15
    # started on 96 cells: resampled band-limited, and back to 64 it is the file state again
    y96 = states.initial_rows(tmp_path / "s1.h5", 1, 96, M1, M2, 0.2, transverse=True)
    assert np.max(np.abs(states.resample(y96, 64, axes=(1,)) - last)) < 1e-13
    (tmp_path / "c1.toml").write_text(_case_text("hcs_1d", 96, "s1.h5", t_end=0.8))
    assert main(["run", str(tmp_path / "c1.toml"), "--out", str(tmp_path / "r96")]) == 0
    (tmp_path / "c2.toml").write_text(_case_text("hcs_1d", 96, "s1.h5", t_end=0.3))
    with pytest.raises(SystemExit) as exc:
        main(["run", str(tmp_path / "c2.toml"), "--out", str(tmp_path / "r96b")])
    assert exc.value.code == 2


# --- bad files: exit 2, one line naming the problem ------------------------------------------------

BAD = {
    "missing_dataset": (lambda f: {k: v for k, v in f.items() if k != "T"}, {}, "dataset 'T' is missing"),
    "wrong_shape": (lambda f: {**f, "wy": f["wy"][:, :7]}, {}, r"'wy' has shape \(16, 7\)"),
    "not_square": (lambda f: {k: v[:, :12] for k, v in f.items()}, {}, r"needs \(N, N\)"),
    "non_finite": (lambda f: {**f, "wx": np.where(f["wx"] > 0.06, np.nan, f["wx"])}, {}, "non-finite value"),
    "n_not_positive": (lambda f: {**f, "n": f["n"] - 2.0}, {}, "n <= 0"),
    "T_not_positive": (lambda f: {**f, "T": -f["T"]}, {}, "T <= 0"),
    "x1_outside": (lambda f: {**f, "x1": f["x1"] + 0.9}, {}, r"x1 outside \[0, 1\]"),
    "pure_species": (lambda f: {**f, "x1": np.zeros_like(f["x1"])}, {}, "pure species"),
    "no_length": (lambda f: f, {"length": None}, "attribute 'length'"),
    "length_disagrees": (lambda f: f, {"scene_length": 25.0}, "disagrees with scene.length"),
}


@pytest.mark.parametrize("problem", sorted(BAD))
def test_bad_state_file_exits_2_with_one_line(problem, tmp_path, capsys, rng):
    edit, opts, message = BAD[problem]
    fields = edit(_smooth_fields(16, 2, 30.0, rng))
    _write(tmp_path / "bad.h5", fields, length=opts.get("length", 30.0))
    extra = f"length = {opts['scene_length']}" if "scene_length" in opts else ""
    (tmp_path / "c.toml").write_text(_case_text("hcs_2d", 32, "bad.h5", extra))
    with pytest.raises(SystemExit) as exc:
        main(["run", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granhydro: error:")
    assert __import__("re").search(message, err[0]), err[0]


def test_missing_file_and_mode_without_path_are_case_errors(tmp_path, capsys):
    (tmp_path / "c.toml").write_text(_case_text("hcs_1d", 32, "nowhere.h5"))
    with pytest.raises(SystemExit) as exc:
        main(["run", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o")])
    assert exc.value.code == 2 and "initial.path: state file not found" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["run", str(tmp_path / "c.toml"), "--out", str(tmp_path / "o"), "--set", "initial.mode=noise"])
    assert exc.value.code == 2 and "initial.path is read only with initial.mode = 'file'" in capsys.readouterr().err


def test_export_errors_are_one_line(tmp_path, capsys):
    out = _noise_run_2d(tmp_path)
    for argv, word in ((["--frame", "99"], "--frame 99 is out of range"), (["--frame", "1", "--all"], "exclude")):
        with pytest.raises(SystemExit) as exc:
            main(["export", str(out), "--out", str(tmp_path / "x.h5"), *argv])
        assert exc.value.code == 2 and word in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["export", str(tmp_path), "--out", str(tmp_path / "x.h5")])
    assert exc.value.code == 2 and "fields.h5 not found" in capsys.readouterr().err


def test_pure_species_files_round_trip(tmp_path, rng):
    """A pure gas (x1 = 0 exactly) exports x1 = 0 (round-off clipped) and starts a pure case again."""
    f = _smooth_fields(16, 1, 30.0, rng)
    f["x1"] = np.zeros(16)
    states.write_state(tmp_path / "p.h5", f, 30.0)
    y = states.initial_rows(tmp_path / "p.h5", 1, 16, M1, M2, 0.0, transverse=False)
    assert np.all(y[0] == 0.0)
    back = states.state_from_rows(y, M1, M2)
    assert np.all(back["x1"] == 0.0) and np.max(np.abs(back["n"] - f["n"])) < 1e-15
    states.write_state(tmp_path / "m.h5", _smooth_fields(16, 1, 30.0, rng), 30.0)
    with pytest.raises(states.StateFileError, match="holds a mixture"):
        states.initial_rows(tmp_path / "m.h5", 1, 16, M1, M2, 0.0, transverse=False)


def test_mixture_masses_match_the_kinetic_core():
    mix = Mixture.create(**{"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x_1": 0.2})
    assert float(mix.mu_12) == pytest.approx(M1) and float(mix.mu_21) == pytest.approx(M2)


def test_vorticity_is_the_exact_derivative_of_a_band_limited_field():
    """states.vorticity: exact (round-off) for trigonometric fields up to |m| < N/2, independent of N,
    where the second-order central difference is low by sin(k dx)/(k dx) (the 128^2 diagnostic of issue
    14's first checks); the Nyquist mode (odd part zero on the samples) has zero derivative."""
    L = 40.0
    for N in (16, 33, 64):
        s = (np.arange(N) + 0.5) * L / N
        X, Y = np.meshgrid(s, s, indexing="ij")
        k = 2 * np.pi / L
        m = N // 2 - 1
        wx = np.sin(3 * k * Y) + 0.3 * np.cos(m * k * X + 2 * k * Y)
        wy = np.cos(m * k * X) - np.sin(k * (X - Y))
        exact = (-m * k * np.sin(m * k * X) - k * np.cos(k * (X - Y))
                 - 3 * k * np.cos(3 * k * Y) + 0.6 * k * np.sin(m * k * X + 2 * k * Y))
        assert np.max(np.abs(states.vorticity(wx, wy, L / N) - exact)) < 1e-12 * N
        central = (np.roll(wy, -1, 0) - np.roll(wy, 1, 0)) / (2 * L / N)
        assert np.max(np.abs(central + m * k * np.sin(m * k * X) + k * np.cos(k * (X - Y)))) > 0.1 * m * k
    N = 16
    s = (np.arange(N) + 0.5) * L / N
    nyq = np.sin(np.pi * N * s / L)[:, None] * np.ones(N)  # the even-N Nyquist mode: (-1)^j on the samples
    assert np.max(np.abs(states.vorticity(np.zeros((N, N)), nyq, L / N))) < 1e-12

