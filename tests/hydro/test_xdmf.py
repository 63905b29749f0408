"""XDMF sidecars (granhydro.hydro.xdmf): a 2D run's fields.xdmf and an export's <stem>.xdmf, read back
with meshio's TimeSeriesReader and compared with the HDF5 datasets read by h5py."""

import json
import pathlib
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("pde")
h5py = pytest.importorskip("h5py")
meshio = pytest.importorskip("meshio")

from granhydro.cases import validate  # noqa: E402
from granhydro.hydro import states, xdmf  # noqa: E402
from granhydro.hydro.scenes.box2d import run_box_2d  # noqa: E402

N = 12


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A small 2D noise run (12^2, 4 frames) with its sidecars."""
    out = tmp_path_factory.mktemp("run2d")
    case = {"mixture": {"dim": 2, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.8, "x1": 0.2},
            "scene": {"kind": "hcs_2d", "n_cells": N, "boxes": 1.0},
            "initial": {"mode": "noise", "amplitude": 0.02, "seed": 3},
            "run": {"t_end": 2.0, "n_samples": 20}, "output": {"snapshots": 4, "figures": False}}
    run_box_2d(validate(case), out)
    return out


def _read_all(path):
    with meshio.xdmf.TimeSeriesReader(str(path)) as reader:
        points, cells = reader.read_points_cells()
        frames = [reader.read_data(k) for k in range(reader.num_steps)]
    return points, cells, frames


def _centres(points, cells):
    quads = cells[0].data
    return points[quads].mean(axis=1)


def test_run_sidecar_reads_back_with_meshio_equal_to_fields_h5(run_dir):
    xdmf_path = run_dir / "fields.xdmf"
    assert xdmf_path.is_file() and (run_dir / "fields_xdmf.h5").is_file()
    points, cells, frames = _read_all(xdmf_path)
    with h5py.File(run_dir / "fields.h5", "r") as f:
        times = np.array(f["times"])
        data = np.array(f["data"][: times.size])
        params = f.attrs["parameters"]
    while isinstance(params, (str, bytes)):  # py-pde stores info attributes JSON-encoded (twice)
        params = json.loads(params)
    assert len(frames) == times.size >= 2
    assert cells[0].type == "quad" and len(cells[0].data) == N * N and points.shape == ((N + 1) ** 2, 2)
    L = params["length"]
    np.testing.assert_allclose(points.max(axis=0), [L, L], rtol=1e-14)
    # cell (i, j) is centred on the box sample s = ((i + 1/2) dx, (j + 1/2) dx), cell index i N + j
    dx = L / N
    c = _centres(points, cells)
    i, j = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    np.testing.assert_allclose(c, np.column_stack([(i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx]), rtol=1e-14)
    for k, (t, point_data, cell_data) in enumerate(frames):
        assert t == pytest.approx(times[k], rel=0, abs=0)
        assert not point_data and sorted(cell_data) == sorted(["n1", "n2", "gx", "gy", "T"])
        for r, name in enumerate(["n1", "n2", "gx", "gy", "T"]):
            got = np.asarray(cell_data[name][0]).reshape(N, N)
            np.testing.assert_array_equal(got, data[k, r])
    # frames differ (the noise evolves): the sidecar does not repeat one frame
    assert not np.array_equal(frames[0][2]["T"][0], frames[-1][2]["T"][0])


def test_sidecar_follows_a_moved_run_directory(run_dir, tmp_path):
    """Sources are named relative to the sidecar: a copied run directory opens from anywhere."""
    moved = tmp_path / "elsewhere"
    shutil.copytree(run_dir, moved)
    _, _, frames = _read_all(moved / "fields.xdmf")
    with h5py.File(moved / "fields.h5", "r") as f:
        last = np.array(f["data"][len(frames) - 1, 4])
    np.testing.assert_array_equal(np.asarray(frames[-1][2]["T"][0]).reshape(N, N), last)


def test_xdmf_is_a_temporal_collection_of_cell_attributes(run_dir):
    root = ET.parse(run_dir / "fields.xdmf").getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    coll = root.find("Domain/Grid")
    assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
    grids = coll.findall("Grid")
    assert all(g.find("Time") is not None for g in grids)
    assert {a.get("Center") for g in grids for a in g.findall("Attribute")} == {"Cell"}


@pytest.mark.parametrize("all_frames", [False, True])
def test_export_sidecar_reads_back_equal_to_the_state_file(run_dir, tmp_path, all_frames):
    out = tmp_path / "state.h5"
    info = states.export_run(run_dir, out, all_frames=all_frames)
    _, _, frames = _read_all(tmp_path / "state.xdmf")
    with h5py.File(out, "r") as f:
        names = [k for k in ("x1", "n", "T", "wx", "wy", "vorticity") if k in f]
        fields = {k: np.array(f[k]) for k in names}
        tau = np.array(f["tau"]) if all_frames else np.array([f.attrs["tau"]])
    assert names == ["x1", "n", "T", "wx", "wy", "vorticity"]  # vorticity: derived (states.vorticity)
    assert len(frames) == info["frames"] == tau.size
    for k, (t, _, cell_data) in enumerate(frames):
        assert t == tau[k]
        for name in names:
            want = fields[name][k] if all_frames else fields[name]
            np.testing.assert_array_equal(np.asarray(cell_data[name][0]).reshape(N, N), want)
    # the state file keeps its documented layout: no dataset or group added to it
    with h5py.File(out, "r") as f:
        assert set(f) == set(names) | ({"tau"} if all_frames else set())


def test_a_1d_state_file_gets_no_sidecar(tmp_path):
    path = tmp_path / "s1d.h5"
    states.write_state(path, {"x1": np.full(8, 0.2), "n": np.ones(8), "T": np.ones(8), "wx": np.zeros(8)}, 10.0)
    assert xdmf.write_state_xdmf(path) is None
    assert not (tmp_path / "s1d.xdmf").exists()


def test_a_failing_sidecar_does_not_raise(tmp_path, caplog):
    assert xdmf.try_write(xdmf.write_run_xdmf, tmp_path / "missing") is None
    assert "XDMF sidecar" in caplog.text


def test_cli_export_writes_and_names_the_sidecar(run_dir, tmp_path, capsys):
    from granhydro.cli import main

    out = tmp_path / "frame.h5"
    assert main(["export", str(run_dir), "--out", str(out)]) == 0
    assert (tmp_path / "frame.xdmf").is_file() and (tmp_path / "frame_xdmf.h5").is_file()
    assert "frame.xdmf" in capsys.readouterr().out
