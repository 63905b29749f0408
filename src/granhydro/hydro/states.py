r"""State files: HDF5 states of the periodic HCS boxes, read (``initial.mode = "file"``) and written
(``granhydro export``), shared by every discretization of ``hcs_1d`` and ``hcs_2d``.

Layout (one documented format, independent of py-pde's storage).  The box's scaled variables
(Eq. 8.13) on a uniform periodic grid of N samples per side, sample j at s_j = (j + 1/2) L/N:

* datasets ``x1`` (mole fraction of species 1, in [0, 1]), ``n`` (n/n_H > 0), ``T`` (T/T_H(t) > 0),
  ``wx`` and, in 2D, ``wy`` (u/v0H(t)); float arrays of shape (N,) in 1D and (N, N) in 2D, index
  order (x, y).  A 1D file may carry ``wy`` (the shear velocity of a box with
  ``scene.transverse = true``).
* attributes ``length`` (L in HCS mean free paths l = v0H/nu0H) and optionally ``tau`` (the time,
  in HCS collision times).
* A 2D export (``granhydro export``) adds the derived dataset ``vorticity`` (d_x w_y - d_y w_x in
  nu_0H, :func:`vorticity`: the spectral derivative of the samples, the one of the runs' history
  ``vorticity_rms``); a start from the file ignores it.
* ``granhydro export --all`` writes the same datasets with a leading frame axis, (F, N[, N]), and
  a dataset ``tau`` of shape (F,); such a file is an archive, not a start state.
* A 2D export also gets an XDMF sidecar, ``<stem>.xdmf`` and ``<stem>_xdmf.h5`` (mesh and virtual
  datasets into this file, :mod:`granhydro.hydro.xdmf`), so ParaView and VisIt open it directly.

Conversion to the box state rows (n~_1, n~_2, g_x[, g_y], T~), masses in units of m_1 + m_2
(m_1 = mu_12, m_2 = mu_21, :mod:`.finite_volume.equations_1d`): n~_1 = x_1 n~, n~_2 = (1 - x_1) n~,
g = rho~ w with rho~ = m_1 n~_1 + m_2 n~_2, T~ = T.

Resampling.  A file whose N differs from ``scene.n_cells`` is resampled band-limited (trigonometric
interpolation through the samples at s_j, then sampled at the new s_j): the conserved rows
n~_1, n~_2, g and T~ are resampled, so species numbers and momentum are kept exactly (the k = 0
mode).  On an even grid the Nyquist coefficient is split evenly between +N/2 and -N/2 (the
real, minimum-norm interpolant), so resampling up and back down is the identity and a field
with |m| < min(N, N')/2 is reproduced exactly on the new grid.
"""

from __future__ import annotations

import logging
import math
import pathlib

import numpy as np

__all__ = ["StateFileError", "read_state", "write_state", "resample", "resample_matrix", "rows_from_state",
           "state_from_rows", "initial_rows", "file_length", "file_has_wy", "export_run", "vorticity"]

log = logging.getLogger(__name__)

X1_ROUNDOFF = 1e-12  # |x1| or |1 - x1| below this is round-off of an absent species (export clips it)


class StateFileError(ValueError):
    """A state file that cannot start a run (one-line message naming the file and the problem)."""


def _open(path):
    import h5py

    p = pathlib.Path(path)
    if not p.is_file():
        raise StateFileError(f"initial.path: state file not found: {path}")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        raise StateFileError(f"initial.path: {path} is not an HDF5 file ({exc})") from None


def file_length(path) -> float:
    """The ``length`` attribute of a state file (L in mean free paths), validated."""
    with _open(path) as f:
        if "length" not in f.attrs:
            raise StateFileError(f"state file {path}: attribute 'length' (L in HCS mean free paths) is missing")
        L = float(np.asarray(f.attrs["length"]).reshape(-1)[0])
    if not (math.isfinite(L) and L > 0):
        raise StateFileError(f"state file {path}: attribute 'length' must be a positive number, got {L}")
    return L


def start_time(path) -> float:
    """The ``tau`` attribute of a state file (0 if absent): a run started from it continues that clock."""
    with _open(path) as f:
        tau = float(np.asarray(f.attrs["tau"]).reshape(-1)[0]) if "tau" in f.attrs else 0.0
    if not math.isfinite(tau):
        raise StateFileError(f"state file {path}: attribute tau must be finite, got {tau}")
    return tau


def check_start(path, t_end: float) -> float:
    """Start time of a file start (its ``tau``), which must lie before run.t_end."""
    tau = start_time(path)
    if tau >= t_end:
        raise StateFileError(f"run.t_end = {t_end:g} is not after the state file's tau = {tau:g} ({path}): a run "
                             f"from a state file continues its clock; give a later run.t_end")
    return tau


def file_has_wy(path) -> bool:
    with _open(path) as f:
        return "wy" in f


def read_state(path, dim: int) -> dict:
    """Validated fields of a state file: {'x1', 'n', 'T', 'wx'[, 'wy'], 'length', 'tau'}.

    ``dim`` is the box dimension (1 or 2).  Raises :class:`StateFileError` naming the first problem:
    a missing dataset or attribute, a wrong shape, a non-finite value, n <= 0, T <= 0, x1 outside [0, 1].
    """
    names = ["x1", "n", "T", "wx"] + (["wy"] if dim == 2 else [])
    with _open(path) as f:
        for name in names:
            if name not in f:
                raise StateFileError(f"state file {path}: dataset '{name}' is missing (a {dim}D state needs "
                                     f"{', '.join(names)})")
        out = {name: np.array(f[name], dtype=float) for name in names}
        if dim == 1 and "wy" in f:
            out["wy"] = np.array(f["wy"], dtype=float)
        tau = float(np.asarray(f.attrs["tau"]).reshape(-1)[0]) if "tau" in f.attrs else None
    out["length"] = file_length(path)
    out["tau"] = tau
    shape = out["x1"].shape
    if len(shape) != dim or (dim == 2 and shape[0] != shape[1]) or shape[0] < 2:
        want = "(N,)" if dim == 1 else "(N, N)"
        raise StateFileError(f"state file {path}: dataset 'x1' has shape {shape}, a {dim}D box needs {want}")
    for name in out:
        if name in ("length", "tau"):
            continue
        a = out[name]
        if a.shape != shape:
            raise StateFileError(f"state file {path}: dataset '{name}' has shape {a.shape}, expected {shape} like 'x1'")
        if not np.all(np.isfinite(a)):
            idx = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
            raise StateFileError(f"state file {path}: dataset '{name}' has a non-finite value at index {idx}")
    checks = (("n", out["n"] <= 0, "n <= 0"), ("T", out["T"] <= 0, "T <= 0"),
              ("x1", (out["x1"] < 0) | (out["x1"] > 1), "x1 outside [0, 1]"))
    for name, bad, what in checks:
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            raise StateFileError(f"state file {path}: {what} at index {idx} ({name} = {out[name][idx]:.6g})")
    return out


def vorticity(wx: np.ndarray, wy: np.ndarray, dx: float) -> np.ndarray:
    """Vorticity d_x w_y - d_y w_x of the periodic samples (N1, N2) with spacing dx, by the exact
    derivative of their trigonometric interpolant (the band-limited convention of the state files,
    :mod:`granhydro.hydro.states`; the even-N Nyquist mode, split evenly between +N/2 and -N/2, has
    zero derivative).  For a field resolved on the grid this is the vorticity itself, independent of
    N and of the discretization that produced the samples (a spectral solution's own derivative);
    the second-order central difference used until issue 14's checks reduces a mode of k dx = 0.7
    by sin(k dx)/(k dx) = 0.92 and put the 128^2 rms vorticity of the bundled noise state 4.2 %
    below its exact value and 3.1 % below the same difference at 256^2 (docs/guide/cluster-regime.md,
    "The vorticity diagnostic")."""
    N1, N2 = wx.shape
    kx = 2.0 * math.pi * np.fft.fftfreq(N1, d=dx)[:, None]
    ky = 2.0 * math.pi * np.fft.rfftfreq(N2, d=dx)[None, :]
    if N1 % 2 == 0:
        kx[N1 // 2] = 0.0
    if N2 % 2 == 0:
        ky[:, -1] = 0.0
    w_hat = 1j * (kx * np.fft.rfft2(wy) - ky * np.fft.rfft2(wx))
    return np.fft.irfft2(w_hat, s=(N1, N2))


def write_state(path, fields: dict, length: float, tau=None) -> None:
    """Write a state file (module docstring).  ``fields`` holds x1, n, T, wx[, wy] (arrays of equal
    shape; with a leading frame axis when ``tau`` is an array, the ``--all`` archive)."""
    import h5py

    with h5py.File(path, "w") as f:
        for name in ("x1", "n", "T", "wx", "wy", "vorticity"):
            if name in fields:
                f.create_dataset(name, data=np.asarray(fields[name], dtype=float))
        f.attrs["length"] = float(length)
        if tau is not None and np.ndim(tau) == 0:
            f.attrs["tau"] = float(tau)
        elif tau is not None:
            f.create_dataset("tau", data=np.asarray(tau, dtype=float))
        f.attrs["layout"] = ("granhydro box state: x1, n (n/n_H), T (T/T_H), wx[, wy] (u/v0H); "
                             "sample j at s_j = (j + 1/2) L/N; index order (x, y); length in HCS mean free paths")


def resample_matrix(n_from: int, n_to: int) -> np.ndarray:
    """Real (n_to, n_from) matrix of band-limited (trigonometric) resampling between the cell-centred
    periodic grids s_j = (j + 1/2)/n (module docstring: even-N Nyquist split evenly)."""
    m_top = min(n_from, n_to) // 2  # an odd grid has no Nyquist mode: |m| <= (N - 1)/2
    ms = np.arange(-m_top, m_top + 1)
    w = np.ones(ms.size)
    if n_from % 2 == 0 and m_top == n_from // 2:  # the source Nyquist: half to +N/2, half to -N/2
        w[0] = w[-1] = 0.5
    x_from = (np.arange(n_from) + 0.5) / n_from
    x_to = (np.arange(n_to) + 0.5) / n_to
    e_to = np.exp(2j * np.pi * np.outer(x_to, ms))
    e_from = np.exp(-2j * np.pi * np.outer(ms, x_from))
    return np.real((e_to * w) @ e_from) / n_from


def resample(a: np.ndarray, n_to: int, axes=None) -> np.ndarray:
    """Band-limited resampling of ``a`` to ``n_to`` samples along each of ``axes`` (default: all)."""
    a = np.asarray(a, dtype=float)
    for ax in (range(a.ndim) if axes is None else axes):
        if a.shape[ax] != n_to:
            R = resample_matrix(a.shape[ax], n_to)
            a = np.moveaxis(np.tensordot(R, a, axes=([1], [ax])), 0, ax)
    return a


def rows_from_state(fields: dict, m1: float, m2: float, transverse: bool = True) -> np.ndarray:
    """Box state rows (n1, n2, gx[, gy], T) from file fields x1, n, T, wx[, wy] (module docstring)."""
    x1, n = fields["x1"], fields["n"]
    n1, n2 = x1 * n, (1.0 - x1) * n
    rho = m1 * n1 + m2 * n2
    w = [fields["wx"]] + ([fields.get("wy", np.zeros_like(n))] if transverse else [])
    return np.array([n1, n2, *(rho * wc for wc in w), fields["T"]])


def state_from_rows(y: np.ndarray, m1: float, m2: float) -> dict:
    """File fields x1, n, T, wx[, wy] from box state rows (n1, n2, gx[, gy], T); x1 within round-off
    of 0 or 1 (an absent species) is clipped to [0, 1]."""
    y = np.asarray(y, dtype=float)
    n = y[0] + y[1]
    rho = m1 * y[0] + m2 * y[1]
    x1 = y[0] / n
    x1 = np.where((x1 < 0) & (x1 > -X1_ROUNDOFF), 0.0, x1)
    x1 = np.where((x1 > 1) & (x1 < 1 + X1_ROUNDOFF), 1.0, x1)
    out = {"x1": x1, "n": n, "T": y[-1], "wx": y[2] / rho}
    if y.shape[0] == 5:
        out["wy"] = y[3] / rho
    return out


def check_length(path, scene_length: float) -> float:
    """The box length for a file start: the file's ``length``; a nonzero ``scene.length`` must agree."""
    L = file_length(path)
    if scene_length > 0 and abs(scene_length - L) > 1e-9 * L:
        raise StateFileError(f"state file {path}: attribute length = {L:.12g} disagrees with scene.length = "
                             f"{scene_length:.12g} (set scene.length = 0 to take the file's)")
    return L


def initial_rows(path, dim: int, n_cells: int, m1: float, m2: float, x_1H: float, transverse: bool = True) -> np.ndarray:
    """Start state rows of a box with n_cells per side from a state file (resampled if needed)."""
    f = read_state(path, dim)
    pure_file = bool(np.all(f["x1"] == 0.0) or np.all(f["x1"] == 1.0))
    if 0.0 < x_1H < 1.0 and pure_file:
        raise StateFileError(f"state file {path} holds a pure species (x1 = {f['x1'].flat[0]:g} everywhere) but the "
                             f"case is a mixture (mixture.x1 = {x_1H:g})")
    if x_1H in (0.0, 1.0) and not np.all(f["x1"] == x_1H):
        raise StateFileError(f"state file {path} holds a mixture (x1 from {f['x1'].min():.6g} to {f['x1'].max():.6g}) "
                             f"but the case is the pure species mixture.x1 = {x_1H:g}")
    if dim == 1 and "wy" in f and not transverse:
        raise StateFileError(f"state file {path} has a shear velocity 'wy' but scene.transverse = false")
    y = rows_from_state(f, m1, m2, transverse=transverse)
    N_file = f["x1"].shape[0]
    if N_file != n_cells:
        log.info("resampling state file %s from N = %d to %d (band-limited)", path, N_file, n_cells)
        y = resample(y, n_cells, axes=range(1, y.ndim))
        n = y[0] + y[1]
        for name, bad in (("n", n <= 0), ("T", y[-1] <= 0), ("x1", (y[0] < 0) | (y[1] < 0))):
            if bad.any():
                raise StateFileError(f"state file {path}: resampled from N = {N_file} to scene.n_cells = {n_cells}, "
                                     f"{name} leaves its range (the state is not band-limited enough for this grid)")
        if x_1H in (0.0, 1.0):  # keep the absent species exactly absent
            y[0 if x_1H == 0.0 else 1] = 0.0
    mean_x1 = float(y[0].sum() / (y[0] + y[1]).sum())
    if abs(mean_x1 - x_1H) > 1e-3 * max(x_1H * (1 - x_1H), 1e-12):
        log.warning("state file %s: mean composition %.6g differs from the case's x_1H = %.6g (the scaled "
                    "equations use the case's HCS as reference)", path, mean_x1, x_1H)
    return y


def _read_run(run_dir):
    """(frames (F, rows, N[, N]), times (F,), length, m1, m2) of a run directory's fields.h5."""
    import json

    import h5py

    p = pathlib.Path(run_dir) / "fields.h5"
    if not p.is_file():
        raise StateFileError(f"export: {p} not found (RUN_DIR must hold a hcs_1d or hcs_2d run)")
    with h5py.File(p, "r") as f:
        times = np.array(f["times"], dtype=float)
        n_keep = min(times.size, f["data"].shape[0])
        try:
            n_keep = min(n_keep, int(json.loads(f.attrs.get("data_length", json.dumps(n_keep)))))
        except (TypeError, ValueError):
            pass
        data = np.array(f["data"][:n_keep], dtype=float)
        case, params = f.attrs["case"], f.attrs["parameters"]
    while isinstance(case, (str, bytes)):  # py-pde stores the info attributes JSON-encoded (twice)
        case = json.loads(case)
    while isinstance(params, (str, bytes)):
        params = json.loads(params)
    if case.get("scene", {}).get("kind") not in ("hcs_1d", "hcs_2d"):
        raise StateFileError(f"export: {run_dir} is not an hcs_1d or hcs_2d run")
    from ..cases import mixture_from_section

    mix = mixture_from_section(dict(case["mixture"]))
    return data, times[:n_keep], float(params["length"]), float(mix.mu_12), float(mix.mu_21)


def _sidecar(out, data) -> None:
    """The XDMF sidecar of a 2D export (``granhydro.hydro.xdmf``: ``<stem>.xdmf``, ``<stem>_xdmf.h5``)."""
    if data.ndim == 4:
        from . import xdmf

        xdmf.try_write(xdmf.write_state_xdmf, out)


def _with_vorticity(fields: dict, length: float) -> dict:
    """A 2D frame's fields plus the derived ``vorticity`` (:func:`vorticity`; not read by a start)."""
    if "wy" in fields and np.ndim(fields["wx"]) == 2:
        fields["vorticity"] = vorticity(fields["wx"], fields["wy"], length / fields["wx"].shape[0])
    return fields


def export_run(run_dir, out, frame: int | None = None, all_frames: bool = False) -> dict:
    """Write frame ``frame`` (default: the last; negative counts from the end) or, with
    ``all_frames``, every stored frame of RUN_DIR/fields.h5 as a state file (module docstring).
    Returns {'frames': count, 'tau': ..., 'n_cells': N, 'length': L}."""
    data, times, L, m1, m2 = _read_run(run_dir)
    F = data.shape[0]
    if F == 0:
        raise StateFileError(f"export: {run_dir}/fields.h5 holds no frames")
    if all_frames:
        per = [_with_vorticity(state_from_rows(y, m1, m2), L) for y in data]
        fields = {k: np.stack([p[k] for p in per]) for k in per[0]}
        write_state(out, fields, L, tau=times)
        _sidecar(out, data)
        return {"frames": F, "tau": times.tolist(), "n_cells": int(data.shape[-1]), "length": L}
    k = F - 1 if frame is None else int(frame)
    if not -F <= k < F:
        raise StateFileError(f"--frame {frame} is out of range: {run_dir}/fields.h5 holds frames 0..{F - 1}")
    k %= F
    write_state(out, _with_vorticity(state_from_rows(data[k], m1, m2), L), L, tau=float(times[k]))
    _sidecar(out, data)
    return {"frames": 1, "frame": k, "tau": float(times[k]), "n_cells": int(data.shape[-1]), "length": L}
