r"""XDMF sidecars, so that ParaView, VisIt and meshio open a 2D box run or an exported state file.

Two files are written next to the HDF5 file they describe, and the HDF5 file itself is not touched
(its documented layout stays as it is):

* ``<stem>.xdmf``: XDMF 3 XML.  A temporal collection (``GridType="Collection"``,
  ``CollectionType="Temporal"``) with one uniform grid per stored frame: its ``Time`` (tau, in HCS
  collision times), the mesh, and one cell-centred scalar ``Attribute`` per field.
* ``<stem>_xdmf.h5``: the mesh (``/mesh/points`` and ``/mesh/quads``) and, for every frame and
  field, an HDF5 *virtual dataset* ``/frames/<k>/<field>`` of shape (N, N) that maps, without
  copying, to the slice of the original file that holds it: ``fields.h5:/data[k, row]`` for a run
  (py-pde's layout, rows n1, n2, gx, gy, T), or ``x1``, ``n``, ``T``, ``wx``, ``wy`` and the derived ``vorticity`` of an
  export (``[k]`` in an ``--all`` archive) for a state file.  The source is named relative to the sidecar, so a run
  directory can be moved or copied as a whole.  HDF5 >= 1.10 reads virtual datasets (ParaView 5.x,
  VisIt 3.x, h5py, meshio).

Why not a ``2DCoRectMesh`` and ``HyperSlab`` references straight into ``fields.h5``: that is the
most compact XDMF, but readers outside ParaView/VisIt (meshio's ``TimeSeriesReader`` among them)
read only whole datasets on an explicit mesh.  The mesh here is explicit: (N + 1)^2 nodes at
(i dx, j dx), i, j = 0..N, and N^2 quadrilaterals, cell c = i N + j (C order of the (x, y) index),
so a field array f[i, j] is the cell data in cell order and cell (i, j) is centred on the sample
s = ((i + 1/2) dx, (j + 1/2) dx) of the box (``granhydro.hydro.states``).  Lengths are in HCS mean
free paths; the fields are the box's scaled variables (Eq. 8.13 of the review).
"""

from __future__ import annotations

import logging
import pathlib
from xml.sax.saxutils import escape, quoteattr

import numpy as np

__all__ = ["sidecar_paths", "try_write", "write_run_xdmf", "write_state_xdmf", "write_xdmf"]

log = logging.getLogger(__name__)

RUN_FIELDS = ("n1", "n2", "gx", "gy", "T")  # py-pde rows of the 2D box (finite volume and spectral)
STATE_FIELDS = ("x1", "n", "T", "wx", "wy", "vorticity")  # granhydro.hydro.states layout (vorticity: 2D exports)


def sidecar_paths(h5_path) -> tuple[pathlib.Path, pathlib.Path]:
    """(``<stem>.xdmf``, ``<stem>_xdmf.h5``) beside ``h5_path``."""
    p = pathlib.Path(h5_path)
    return p.with_suffix(".xdmf"), p.with_name(p.stem + "_xdmf.h5")


def _mesh(n: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes (N+1)^2 x 2 at (i dx, j dx) and quads N^2 x 4 (counter-clockwise), cell c = i N + j."""
    dx = length / n
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    points = np.column_stack([i.ravel() * dx, j.ravel() * dx])
    ci, cj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (ci * (n + 1) + cj).ravel()
    quads = np.column_stack([a, a + n + 1, a + n + 2, a + 1]).astype(np.int32)
    return points, quads


def write_xdmf(h5_path, sources: list[dict[str, tuple[str, tuple]]], times, n: int, length: float,
               description: str = "") -> pathlib.Path:
    """Write the sidecars of ``h5_path`` and return the ``.xdmf`` path.

    ``sources[k]`` maps each field name of frame k to (dataset name in ``h5_path``, index into it)
    selecting an (N, N) slice; ``times[k]`` is the frame's tau.
    """
    import h5py

    h5_path = pathlib.Path(h5_path)
    xdmf_path, side_path = sidecar_paths(h5_path)
    with h5py.File(h5_path, "r") as f:
        shapes = {name: f[name].shape for frame in sources for name, _ in frame.values()}
    points, quads = _mesh(n, length)
    tmp_side = side_path.with_name(side_path.name + ".tmp")
    with h5py.File(tmp_side, "w") as f:
        f.create_dataset("mesh/points", data=points)
        f.create_dataset("mesh/quads", data=quads)
        f.attrs["source"] = h5_path.name
        f.attrs["description"] = description or f"XDMF sidecar of {h5_path.name} (granhydro.hydro.xdmf)"
        for k, frame in enumerate(sources):
            for field, (name, index) in frame.items():
                layout = h5py.VirtualLayout(shape=(n, n), dtype="f8")
                layout[:] = h5py.VirtualSource(h5_path.name, name, shape=shapes[name])[index]
                f.create_virtual_dataset(f"frames/{k}/{field}", layout, fillvalue=np.nan)
    side = side_path.name
    mesh = (f'      <Topology TopologyType="Quadrilateral" NumberOfElements="{n * n}">\n'
            f'        <DataItem Dimensions="{n * n} 4" NumberType="Int" Precision="4" Format="HDF">'
            f"{escape(side)}:/mesh/quads</DataItem>\n      </Topology>\n"
            f'      <Geometry GeometryType="XY">\n'
            f'        <DataItem Dimensions="{(n + 1) ** 2} 2" NumberType="Float" Precision="8" Format="HDF">'
            f"{escape(side)}:/mesh/points</DataItem>\n      </Geometry>\n")
    grids = []
    for k, frame in enumerate(sources):
        attrs = "".join(
            f'      <Attribute Name={quoteattr(field)} AttributeType="Scalar" Center="Cell">\n'
            f'        <DataItem Dimensions="{n} {n}" NumberType="Float" Precision="8" Format="HDF">'
            f"{escape(side)}:/frames/{k}/{escape(field)}</DataItem>\n      </Attribute>\n" for field in frame)
        grids.append(f'    <Grid Name="frame_{k}" GridType="Uniform">\n'
                     f'      <Time Value="{float(times[k])!r}"/>\n{mesh}{attrs}    </Grid>\n')
    text = ('<?xml version="1.0"?>\n'
            f"<!-- {escape(description or h5_path.name)}; mesh in HCS mean free paths, time tau in HCS collision"
            f" times; written by granhydro.hydro.xdmf -->\n"
            '<Xdmf Version="3.0">\n  <Domain>\n'
            '    <Grid Name="box" GridType="Collection" CollectionType="Temporal">\n'
            + "".join("  " + line + "\n" for g in grids for line in g.rstrip("\n").split("\n"))
            + "    </Grid>\n  </Domain>\n</Xdmf>\n")
    tmp_xdmf = xdmf_path.with_name(xdmf_path.name + ".tmp")
    tmp_xdmf.write_text(text, encoding="utf-8")
    tmp_side.replace(side_path)
    tmp_xdmf.replace(xdmf_path)
    return xdmf_path


def try_write(func, path) -> pathlib.Path | None:
    """``func(path)``, logging (not raising) a failure: a sidecar never fails the run it describes."""
    try:
        return func(path)
    except Exception as exc:  # noqa: BLE001 - an unreadable sidecar must not turn an ok run into an error
        log.warning("could not write the XDMF sidecar of %s: %s", path, exc)
        return None


def write_run_xdmf(run_dir) -> pathlib.Path | None:
    """Sidecars of a 2D box run's ``fields.h5`` (every stored frame); None for a 1D run or no frames."""
    import json

    import h5py

    fields = pathlib.Path(run_dir) / "fields.h5"
    with h5py.File(fields, "r") as f:
        data, times = f["data"], np.array(f["times"], dtype=float)
        n_keep = min(times.size, data.shape[0])
        try:  # py-pde may allocate more frames than it has written
            n_keep = min(n_keep, int(json.loads(f.attrs.get("data_length", json.dumps(n_keep)))))
        except (TypeError, ValueError):
            pass
        shape = data.shape
        params = f.attrs.get("parameters", "{}")
    while isinstance(params, (str, bytes)):  # py-pde stores info attributes JSON-encoded (twice)
        params = json.loads(params)
    if len(shape) != 4 or n_keep == 0 or shape[-1] != shape[-2]:
        return None
    labels = list(params.get("fields") or RUN_FIELDS)
    if len(labels) != shape[1]:
        labels = [f"row{r}" for r in range(shape[1])]
    sources = [{lab: ("data", (k, r)) for r, lab in enumerate(labels)} for k in range(n_keep)]
    return write_xdmf(fields, sources, times[:n_keep], int(shape[-1]), float(params["length"]),
                      description=f"2D box run {pathlib.Path(run_dir).name}: rows {', '.join(labels)} "
                                  "(n_i/n_H, g = rho w/(n_H (m1+m2) v0H), T/T_H)")


def write_state_xdmf(path) -> pathlib.Path | None:
    """Sidecars of a 2D state file or ``--all`` archive (``granhydro.hydro.states``); None in 1D."""
    import h5py

    path = pathlib.Path(path)
    with h5py.File(path, "r") as f:
        names = [k for k in STATE_FIELDS if k in f]
        shape = f["n"].shape
        length = float(np.asarray(f.attrs["length"]).reshape(-1)[0])
        tau = np.array(f["tau"], dtype=float) if "tau" in f else \
            np.array([float(np.asarray(f.attrs.get("tau", 0.0)).reshape(-1)[0])])
    if len(shape) == 2:
        sources, times = [{k: (k, Ellipsis) for k in names}], tau[:1]
    elif len(shape) == 3:
        sources, times = [{k: (k, (i,)) for k in names} for i in range(shape[0])], tau
    else:
        return None
    if shape[-1] != shape[-2]:
        return None
    return write_xdmf(path, sources, times, int(shape[-1]), length,
                      description=f"granhydro state file {path.name}: x1, n/n_H, T/T_H, w = u/v0H")
