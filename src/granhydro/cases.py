"""Case files: TOML -> validated plain data.  No physics here.

A case has sections ``[mixture]`` (dim, mass_ratio, size_ratio, alpha, x1) and ``[scene]``
(kind and its options).  Every key is checked (type, range, unknown keys with a did-you-mean
suggestion); errors are :class:`CaseError` with a one-line message naming the key.
"""

from __future__ import annotations

import difflib
import logging
import math
import pathlib
import tomllib
from dataclasses import dataclass

from .kinetic.mixture import APPROXIMATIONS, DRIVINGS, Mixture, ParameterError

log = logging.getLogger(__name__)

__all__ = ["CaseError", "Case", "load_case", "parse_override", "apply_overrides", "mixture_from_section"]


class CaseError(ValueError):
    """Invalid case file, key or override (message is one line and names the key)."""


MIXTURE_KEYS = {"dim": int, "mass_ratio": float, "size_ratio": float, "alpha": (float, list), "x1": float}
SCENES = {
    "transport": {"kind": str, "driving": str, "approximation": str},
    # periodic 1D box around the HCS (granhydro.hydro.scenes.box1d); length in mean free paths, 0 = auto
    "hcs_1d": {"kind": str, "driving": str, "approximation": str, "n_cells": int, "length": float,
               "k_over_kc": float, "transverse": bool, "discretization": str, "dealias": str, "model": str,
               "variables": str},
    # fully periodic square 2D box around the HCS (granhydro.hydro.scenes.box2d); length 0 = boxes * 2 pi/min(k_c)
    "hcs_2d": {"kind": str, "driving": str, "approximation": str, "n_cells": int, "length": float,
               "boxes": float, "efolds": float, "max_mach": float, "discretization": str, "dealias": str,
               "variables": str, "spectral_filter": str, "flux": str, "min_cluster_cells": float, "cluster_stop_persist": float, "max_knudsen": float,
               "max_spectral_tail": float},
    # homogeneous DSMC (granhydro.dsmc.run_homogeneous); defaults in granhydro.dsmc.DEFAULTS
    "dsmc": {"kind": str, "driving": str, "approximation": str, "particles": int, "collisions": float,
             "replicas": int, "seed": int, "warmup": float},
    # vertical column under gravity (granhydro.hydro.scenes.column); inputs as in granhydro.column.steady
    "column": {"kind": str, "driving": str, "approximation": str, "n_cells": int, "particles_per_area": float,
               "cooling_number": float, "gravity": float, "top": str, "temperature_ratio": float, "height": float,
               "model": str},
}
# scene.model of the scenes that have a Boltzmann (DSMC) description beside Navier-Stokes
MODELS = ("navier_stokes", "dsmc")
MODEL_SCENES = ("column", "hcs_1d")
# [dsmc]: numerics of scene.model = "dsmc" (column: granhydro.dsmc.column.DEFAULTS; absent = automatic)
DSMC_KEYS = {
    "column": {"cells": int, "cells_per_mfp": float, "dt": float, "dt_per_collision": float, "particles": int,
               "particles_per_cell": float, "replicas": int, "transient": float, "sampling": float, "block": float,
               "max_sampling": float, "target_se_x1": float, "target_se_T": float, "sample_every": int,
               "blocks": int, "seed": int, "kicks": str, "split": str, "threads": int,
               "control_variates": bool, "max_wall": float},
    # the periodic box (issue 16 part 3; granhydro.analysis.dsmc_box.DEFAULTS; ranges in _validate_dsmc_box)
    "hcs_1d": {"cell_size": float, "particles_per_cell": float, "particles": int, "dt": float, "replicas": int,
               "seed": int, "amplitude": float, "warmup": float, "threads": int},
}
COLUMN_RUN_KEYS = {"t_max": float, "check_interval": float, "steady_tol": float, "steady_window": int,
                   "rtol": float, "atol": float, "method": str}
TOP_SECTIONS = {"mixture", "scene", "output", "initial", "run", "stress", "dsmc"}
# [stress]: read by granhydro.analysis.stress only (solvers to compare, one swept key); ignored by `run`
STRESS_KEYS = {"solvers": list, "sweep_key": str, "sweep_values": list, "quick": list}
OUTPUT_KEYS = {"figures": bool, "snapshots": int,
               "shared_colour_scale": bool}  # hcs_2d snapshots.png: one colour scale per row (default false: per panel)
# [initial] and [run] of the hydrodynamic scenes (hcs_1d)
INITIAL_KEYS = {"mode": str, "branch": int, "n": int, "amplitude": float, "seed": int,
                "path": str}  # path: the state file of mode "file" (granhydro.hydro.states), relative to the case
RUN_KEYS = {"t_end": float, "dt": float, "solver": str, "method": str, "rtol": float, "atol": float,
            "fit_window": list, "n_samples": int, "cfl": float, "scheme": str}
INITIAL_MODES = ("transverse", "longitudinal", "noise", "file")
RUN_SOLVERS = ("granhydro-rk4", "runge-kutta", "scipy", "granhydro-imex", "py-pde-explicit-adaptive",
               "py-pde-implicit", "granhydro-spectral")
# scene.discretization of the HCS boxes (granhydro.hydro.boxes.DISCRETIZATIONS; default per scene in DEFAULT_DISCRETIZATION)
DISCRETIZATIONS = ("finite_volume", "spectral")
DEFAULT_DISCRETIZATION = {"hcs_1d": "spectral", "hcs_2d": "finite_volume"}
SPECTRAL_SCHEMES, SPECTRAL_DEALIAS = ("etdrk4", "sbdf2"), ("2/3", "3/2", "none")
# scene.variables of the spectral boxes (granhydro.hydro.spectral.equations_log.VARIABLES): the rows the
# Fourier box steps.  "conservative" (n1, n2, g, T: species numbers and momentum to round-off) or "log"
# (ln n, x1, w, ln T: n and T positive by construction; carries the 2D cluster collapse, see
# docs/guide/spectral-box.md and benchmarks/spectral_log.json)
SPECTRAL_VARIABLES = ("conservative", "log")
SPECTRAL_FILTERS = ("none", "hou-li", "exp16", "exp36", "hyper16", "hyper36", "hyper16-mfp")  # granhydro.hydro.spectral.equations.FILTERS
DEFAULT_VARIABLES = {"hcs_1d": "conservative", "hcs_2d": "log"}


def variables_of(data: dict) -> str:
    """scene.variables of a spectral HCS-box case (absent: the scene's DEFAULT_VARIABLES)."""
    sc = data["scene"]
    return sc.get("variables", DEFAULT_VARIABLES[sc["kind"]])


def discretization_of(data: dict) -> str:
    """scene.discretization of an HCS-box case; absent: finite_volume if run.solver names one of its
    solvers, else the scene's default (DEFAULT_DISCRETIZATION)."""
    sc, solver = data["scene"], data.get("run", {}).get("solver")
    if "discretization" in sc:
        return sc["discretization"]
    if solver == "granhydro-spectral":
        return "spectral"
    if solver is not None:
        return "finite_volume"
    return DEFAULT_DISCRETIZATION[sc["kind"]]
SCIPY_METHODS = ("RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA")
MAX_CELLS = {"hcs_1d": 1 << 16, "hcs_2d": 2048}  # per side; beyond this a run cannot finish here
MAX_T_END, MAX_SAMPLES, MAX_STEPS = 1e6, 10**6, 10**9


@dataclass(frozen=True)
class Case:
    path: str
    data: dict

    @property
    def mixture(self) -> Mixture:
        return mixture_from_section(self.data["mixture"])

    @property
    def scene(self) -> dict:
        return self.data["scene"]


def _suggest(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1) or \
        sorted(a for a in allowed if key and (a.startswith(key) or key.startswith(a)))[:1]
    return f" (did you mean '{close[0]}'?)" if close else f" (allowed: {', '.join(sorted(allowed))})"


def _check_type(where: str, value, typ):
    types = typ if isinstance(typ, tuple) else (typ,)
    if float in types and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, float) and float in types and not math.isfinite(value):
        raise CaseError(f"{where} must be finite, got {value!r}")
    if any(isinstance(value, t) and not (t is int and isinstance(value, bool)) for t in types):
        return value
    names = " or ".join({float: "a number", int: "an integer", str: "a string", bool: "a boolean (true/false)",
                         list: "a list", dict: "a table"}.get(t, t.__name__) for t in types)
    raise CaseError(f"{where} must be {names}, got {value!r}")


def mixture_from_section(sec: dict) -> Mixture:
    """Validated :class:`Mixture` from a ``[mixture]`` table."""
    alpha = sec.get("alpha", 1.0)
    try:
        if isinstance(alpha, list):
            if len(alpha) != 3:
                raise CaseError(f"mixture.alpha as a list must be [alpha11, alpha22, alpha12], got {alpha!r}")
            a = [_check_type("mixture.alpha[]", v, float) for v in alpha]
            return Mixture.create(dim=sec.get("dim", 3), mass_ratio=sec.get("mass_ratio", 1.0),
                                  size_ratio=sec.get("size_ratio", 1.0), x_1=sec.get("x1", 0.5),
                                  alpha_11=a[0], alpha_22=a[1], alpha_12=a[2])
        return Mixture.create(dim=sec.get("dim", 3), mass_ratio=sec.get("mass_ratio", 1.0),
                              size_ratio=sec.get("size_ratio", 1.0), alpha=alpha, x_1=sec.get("x1", 0.5))
    except ParameterError as exc:  # name the key as the case file spells it
        msg = str(exc).replace("x_1", "x1")
        names = ({"alpha_11": "alpha[0]", "alpha_22": "alpha[1]", "alpha_12": "alpha[2]"} if isinstance(alpha, list)
                 else {"alpha_11": "alpha", "alpha_22": "alpha", "alpha_12": "alpha"})
        for old, new in names.items():
            if msg.startswith(old):
                msg = new + msg[len(old):]
                break
        raise CaseError(f"mixture.{msg}") from None


def validate(data: dict) -> dict:
    for sec in data:
        if sec not in TOP_SECTIONS:
            raise CaseError(f"unknown section [{sec}]{_suggest(sec, TOP_SECTIONS)}")
        if not isinstance(data[sec], dict):
            raise CaseError(f"[{sec}] must be a table (section), got {sec} = {data[sec]!r}")
    if "mixture" not in data:
        raise CaseError("missing section [mixture]")
    mixture_from_section(_section(data, "mixture", MIXTURE_KEYS))
    scene = data.setdefault("scene", {"kind": "transport"})
    kind = scene.get("kind", "transport")
    if not isinstance(kind, str):
        raise CaseError(f"scene.kind must be a string, got {kind!r}")
    if kind not in SCENES:
        raise CaseError(f"scene.kind {kind!r} is not known{_suggest(str(kind), SCENES)}")
    _section(data, "scene", SCENES[kind])
    scene.setdefault("kind", kind)
    scene.setdefault("driving", "free")
    scene.setdefault("approximation", "maxwellian")
    if scene["driving"] not in DRIVINGS:
        raise CaseError(f"scene.driving must be one of {', '.join(DRIVINGS)}, got {scene['driving']!r}")
    if scene["approximation"] not in APPROXIMATIONS:
        raise CaseError(f"scene.approximation must be one of {', '.join(APPROXIMATIONS)}, "
                        f"got {scene['approximation']!r}")
    _validate_model(data)
    model = scene.get("model", "navier_stokes")
    if kind in ("hcs_1d", "hcs_2d"):
        _validate_hydro(data)
        if model == "dsmc":
            _validate_dsmc_box(data)
    elif kind == "column":
        _validate_column(data)
    elif kind == "dsmc":
        _validate_dsmc(data)
    elif "initial" in data or "run" in data:
        raise CaseError(f"sections [initial] and [run] need a hydrodynamic scene (scene.kind = 'hcs_1d'), "
                        f"not {kind!r}")
    out = _section(data, "output", OUTPUT_KEYS)
    _require(1 <= out.get("snapshots", 1) <= 10**5, f"output.snapshots must lie in [1, 100000], got {out.get('snapshots')}")
    _require("shared_colour_scale" not in out or kind == "hcs_2d",
             f"output.shared_colour_scale applies to hcs_2d snapshots only, not scene.kind = {kind!r}")
    if "stress" in data:
        _section(data, "stress", STRESS_KEYS)
    return data


def _section(data: dict, name: str, keys: dict) -> dict:
    sec = data.setdefault(name, {})
    for key, value in sec.items():
        if key not in keys:
            raise CaseError(f"unknown key {name}.{key}{_suggest(key, keys)}")
        sec[key] = _check_type(f"{name}.{key}", value, keys[key])
    return sec


def _require(cond: bool, message: str) -> None:
    if not cond:
        raise CaseError(message)


def _validate_hydro(data: dict) -> None:
    """Ranges of the hcs_1d keys (defaults are filled in by granhydro.hydro.scenes.box1d)."""
    sc = data["scene"]
    _require(sc["driving"] == "free", f"scene.driving must be 'free' for the HCS (Sec. 8), got {sc['driving']!r}")
    n_max = MAX_CELLS[sc["kind"]]
    _require(8 <= sc.get("n_cells", 128) <= n_max, f"scene.n_cells must lie in [8, {n_max}], got {sc.get('n_cells')}")
    _require(sc.get("length", 0.0) == 0 or 1e-3 <= sc["length"] <= 1e9,
             f"scene.length must be 0 (auto) or lie in [1e-3, 1e9] mean free paths, got {sc.get('length')}")
    _require(sc.get("k_over_kc", 0.5) > 0, f"scene.k_over_kc must be > 0, got {sc.get('k_over_kc')}")
    _require(sc.get("boxes", 4.0) > 0, f"scene.boxes must be > 0, got {sc.get('boxes')}")
    _require(sc.get("efolds", 12.0) > 0, f"scene.efolds must be > 0, got {sc.get('efolds')}")
    _require(sc.get("max_mach", 0.0) >= 0, f"scene.max_mach must be >= 0 (0 = off), got {sc.get('max_mach')}")
    _require(sc.get("flux", "auto") in ("auto", "weno5z", "weno5z-cu", "muscl", "central"),
             f"scene.flux must be 'auto', 'weno5z', 'weno5z-cu', 'muscl' or 'central', got {sc.get('flux')!r}")
    _require(sc.get("cluster_stop_persist", 0.0) >= 0, f"scene.cluster_stop_persist must be >= 0 (0: stop at the "
             f"first narrow sample), got {sc.get('cluster_stop_persist')}")
    _require(sc.get("min_cluster_cells", 1.0) >= 0, f"scene.min_cluster_cells must be >= 0 (0 = off), "
             f"got {sc.get('min_cluster_cells')}")
    _require(0 <= sc.get("max_spectral_tail", 0.0) < 1, f"scene.max_spectral_tail must lie in [0, 1) (0 = off), "
             f"got {sc.get('max_spectral_tail')}")
    _require(sc.get("max_knudsen", 0.0) >= 0, f"scene.max_knudsen must be >= 0 (0 = off), got {sc.get('max_knudsen')}")
    ini = _section(data, "initial", INITIAL_KEYS)
    mode = ini.get("mode", "transverse")
    _require(mode in INITIAL_MODES, f"initial.mode must be one of {', '.join(INITIAL_MODES)}, got {mode!r}")
    _require(ini.get("branch", 0) in range(4), f"initial.branch must be 0, 1, 2 or 3, got {ini.get('branch')}")
    _require(ini.get("n", 1) >= 1, f"initial.n must be >= 1, got {ini.get('n')}")
    _require(ini.get("amplitude", 1e-4) > 0, f"initial.amplitude must be > 0, got {ini.get('amplitude')}")
    _require(ini.get("seed", 0) >= 0, f"initial.seed must be >= 0, got {ini.get('seed')}")
    _require(not (mode == "transverse" and sc.get("transverse") is False),
             "initial.mode = 'transverse' needs scene.transverse = true")
    n_cells = sc.get("n_cells", 128)
    _require(2 * ini.get("n", 1) < n_cells, f"initial.n = {ini.get('n')} is too large for scene.n_cells = {n_cells}: the "
             f"grid resolves k dx = 2 pi n/n_cells < pi only, so n must be < n_cells/2 = {n_cells / 2:g}")
    _require(mode != "file" or bool(ini.get("path")), "initial.mode = 'file' needs initial.path (an HDF5 state "
             "file, relative to the case file; layout in granhydro.hydro.states)")
    _require(mode == "file" or "path" not in ini, f"initial.path is read only with initial.mode = 'file', "
             f"not {mode!r}")
    run = _section(data, "run", RUN_KEYS)
    disc = discretization_of(data)
    _require(disc in DISCRETIZATIONS, f"scene.discretization must be one of {', '.join(DISCRETIZATIONS)}, got {disc!r}")
    if disc == "spectral":
        if run.get("solver", "granhydro-spectral") != "granhydro-spectral":
            # an explicit scene.discretization = "spectral" wins over a case's finite-volume solver (the
            # bundled cases name granhydro-rk4): the spectral box has exactly one solver
            log.info("scene.discretization = 'spectral': run.solver %r replaced by granhydro-spectral", run["solver"])
            run["solver"] = "granhydro-spectral"
            for key in ("method", "rtol", "atol"):  # scipy-only keys of the finite-volume route
                run.pop(key, None)
        _require(run.get("scheme", "etdrk4") in SPECTRAL_SCHEMES,
                 f"run.scheme must be one of {', '.join(SPECTRAL_SCHEMES)}, got {run.get('scheme')!r}")
        _require(sc.get("dealias", "2/3") in SPECTRAL_DEALIAS,
                 f"scene.dealias must be one of {', '.join(SPECTRAL_DEALIAS)}, got {sc.get('dealias')!r}")
        _require(sc.get("variables", "log") in SPECTRAL_VARIABLES,
                 f"scene.variables must be one of {', '.join(SPECTRAL_VARIABLES)}, got {sc.get('variables')!r}")
        if "spectral_filter" in sc:
            _require(sc["spectral_filter"] in SPECTRAL_FILTERS, f"scene.spectral_filter must be one of "
                     f"{', '.join(SPECTRAL_FILTERS)}, got {sc['spectral_filter']!r}")
            _require(sc["spectral_filter"] == "none" or variables_of(data) == "log",
                     "scene.spectral_filter is for scene.variables = 'log' only")
    else:
        _require("spectral_filter" not in sc, "scene.spectral_filter is for scene.discretization = 'spectral' only")
        _require("dealias" not in sc, "scene.dealias is for scene.discretization = 'spectral' only")
        _require("variables" not in sc, "scene.variables is for scene.discretization = 'spectral' only")
        _require("scheme" not in run, "run.scheme is for scene.discretization = 'spectral' only")
        _require(run.get("solver") != "granhydro-spectral",
                 "run.solver 'granhydro-spectral' needs scene.discretization = 'spectral'")
    if sc["kind"] == "hcs_2d":
        _require(mode in ("noise", "transverse", "file"), f"initial.mode must be 'noise', 'transverse' or 'file' "
                 f"for scene hcs_2d, got {mode!r}")
        _require(run.get("solver", "granhydro-imex") != "runge-kutta",
                 "run.solver must be granhydro-imex, granhydro-rk4 or scipy for scene hcs_2d, got 'runge-kutta'")
        _require(run.get("t_end", 0.0) >= 0, f"run.t_end must be >= 0 (0 = scene.efolds * 2/zeta*), "
                 f"got {run.get('t_end')}")
    else:
        _require(run.get("solver", "granhydro-rk4") != "granhydro-imex",
                 "run.solver 'granhydro-imex' is for scene hcs_2d; hcs_1d takes granhydro-rk4, runge-kutta or scipy")
        _require(run.get("t_end", 20.0) > 0, f"run.t_end must be > 0, got {run.get('t_end')}")
    _require(run.get("t_end", 0.0) <= MAX_T_END, f"run.t_end must be <= {MAX_T_END:g}, got {run.get('t_end')}")
    _require(run.get("dt", 0.0) == 0 or run.get("t_end", 20.0) / run["dt"] <= MAX_STEPS,
             f"run.dt = {run.get('dt')} is too small: t_end/dt must stay <= {MAX_STEPS:.0e} steps (0 = automatic)")
    _require(run.get("method", "BDF") in SCIPY_METHODS,
             f"run.method must be one of {', '.join(SCIPY_METHODS)} (solver scipy), got {run.get('method')!r}")
    _require(0 < run.get("rtol", 1e-6) < 1, f"run.rtol must lie in (0, 1), got {run.get('rtol')}")
    _require(0 < run.get("atol", 1e-9) < 1, f"run.atol must lie in (0, 1), got {run.get('atol')}")
    _require(run.get("dt", 0.0) >= 0, f"run.dt must be >= 0 (0 = from the RK4 stability limit), got {run.get('dt')}")
    _require(run.get("solver", "granhydro-rk4") in RUN_SOLVERS,
             f"run.solver must be one of {', '.join(RUN_SOLVERS)}, got {run.get('solver')!r}")
    _require(10 <= run.get("n_samples", 200) <= MAX_SAMPLES,
             f"run.n_samples must lie in [10, {MAX_SAMPLES}], got {run.get('n_samples')}")
    _require(0 < run.get("cfl", 0.5) <= 1, f"run.cfl must lie in (0, 1], got {run.get('cfl')}")
    w = run.get("fit_window", [0.25, 1.0])
    _require(len(w) == 2 and all(isinstance(v, (int, float)) for v in w) and 0 <= w[0] < w[1] <= 1,
             f"run.fit_window must be [start, stop] fractions of t_end with 0 <= start < stop <= 1, got {w!r}")


def _validate_dsmc_box(data: dict) -> None:
    """Ranges of the [dsmc] keys of hcs_1d with scene.model = 'dsmc' (the box's other keys are the NS box's)."""
    ds = _section(data, "dsmc", DSMC_KEYS["hcs_1d"])
    mode = data.get("initial", {}).get("mode", "transverse")
    _require(mode in ("transverse", "longitudinal"), f"initial.mode must be 'transverse' or 'longitudinal' for "
             f"scene.model = 'dsmc', got {mode!r}")
    _require(0.01 <= ds.get("cell_size", 0.2) <= 2.0, f"dsmc.cell_size must lie in [0.01, 2] mean free paths, "
             f"got {ds.get('cell_size')}")
    _require(ds.get("particles_per_cell", 40.0) >= 2, f"dsmc.particles_per_cell must be >= 2 (a cell needs a pair "
             f"to collide), got {ds.get('particles_per_cell')}")
    _require(ds.get("particles", 16) >= 16 and ds.get("particles", 16) <= 10**8, f"dsmc.particles must lie in [16, 1e8] "
             f"per replica (omit it for max(particles_per_cell x cells, 10000)), got {ds.get('particles')}")
    _require(0 < ds.get("dt", 0.1) <= 2.0, f"dsmc.dt must lie in (0, 2] mean free times, got {ds.get('dt')}")
    _require(2 <= ds.get("replicas", 32) <= 4096, f"dsmc.replicas must lie in [2, 4096] (the SE is over "
             f"replicas), got {ds.get('replicas')}")
    _require(ds.get("seed", 0) >= 0, f"dsmc.seed must be >= 0, got {ds.get('seed')}")
    _require(0 <= ds.get("amplitude", 0.0) <= 0.5, f"dsmc.amplitude must lie in [0, 0.5] (w in units of v0H; "
             f"0 = auto), got {ds.get('amplitude')}")
    _require(0 <= ds.get("warmup", 5.0) <= 1e4, f"dsmc.warmup must lie in [0, 1e4] HCS collision times, "
             f"got {ds.get('warmup')}")
    _require(ds.get("threads", 0) >= 0, f"dsmc.threads must be >= 0 (0 = every core), got {ds.get('threads')}")
    sc = data["scene"]
    if sc["kind"] != "hcs_1d":
        raise CaseError(f"scene.model = 'dsmc' is available for scene.kind 'hcs_1d' here, not {sc['kind']!r}")


def _validate_model(data: dict) -> None:
    """scene.model and the [dsmc] table: DSMC options only on a scene whose model is "dsmc"."""
    sc = data["scene"]
    kind = sc["kind"]
    model = sc.get("model", "navier_stokes")
    if "model" in sc:
        _require(kind in MODEL_SCENES, f"scene.model is for scenes {', '.join(MODEL_SCENES)}, not {kind!r}")
        _require(model in MODELS, f"scene.model must be one of {', '.join(MODELS)}, got {model!r}")
    if "dsmc" not in data:
        return
    if model != "dsmc" or kind not in DSMC_KEYS:
        key = next(iter(data["dsmc"]), None)
        what = f"dsmc.{key}" if key else "section [dsmc]"
        raise CaseError(f"{what} is a DSMC option, but scene {kind!r} runs model {model!r} "
                        f"(set scene.model = 'dsmc'{' on a column' if kind not in DSMC_KEYS else ''})")
    ds = _section(data, "dsmc", DSMC_KEYS[kind])
    for key in ("particles", "cells", "replicas", "blocks", "sample_every"):
        if key in ds:
            _require(ds[key] > 0, f"dsmc.{key} must be > 0 (omit it for the automatic choice), got {ds[key]}")
    for key in ("dt", "cells_per_mfp", "dt_per_collision", "particles_per_cell", "target_se_x1", "target_se_T"):
        if key in ds:
            _require(ds[key] > 0, f"dsmc.{key} must be > 0 (omit it for the automatic choice), got {ds[key]}")
    for key in ("transient", "sampling", "block", "max_sampling", "max_wall"):
        if key in ds:
            _require(ds[key] >= 0, f"dsmc.{key} must be >= 0 (0 = automatic), got {ds[key]}")
    _require(ds.get("seed", 0) >= 0, f"dsmc.seed must be >= 0, got {ds.get('seed')}")
    _require(ds.get("threads", 0) >= 0, f"dsmc.threads must be >= 0 (0 = one per core), got {ds.get('threads')}")
    _require(ds.get("kicks", "expected") in ("expected", "exact"),
             f"dsmc.kicks must be 'expected' or 'exact', got {ds.get('kicks')!r}")
    _require(ds.get("split", "paired") in ("lie", "strang", "paired"),
             f"dsmc.split must be 'lie', 'strang' or 'paired', got {ds.get('split')!r}")
    _require(not (ds.get("split", "paired") == "paired" and ds.get("sample_every", 4) % 2),
             f"dsmc.sample_every must be even with dsmc.split = 'paired' (one sample per pair of steps), got "
             f"{ds.get('sample_every')}")
    if "cells" in ds:
        _require(ds["cells"] % 10 == 0 and ds["cells"] >= 10, f"dsmc.cells must be a multiple of 10 (the bottom and "
                 f"top 10 % of H are whole cells), got {ds['cells']}")
    if "cells" in ds and "particles" in ds:
        _require(ds["particles"] >= 5 * ds["cells"], f"dsmc.particles = {ds['particles']} over dsmc.cells = "
                 f"{ds['cells']}: the column is too thin to hold a cell of particles (at least 5 per cell)")
    _require(ds.get("replicas", 4) <= 4096, f"dsmc.replicas must be <= 4096, got {ds.get('replicas')}")


def _validate_dsmc(data: dict) -> None:
    """Ranges of the dsmc keys (defaults: granhydro.dsmc.DEFAULTS)."""
    sc = data["scene"]
    _require(16 <= sc.get("particles", 10_000) <= 10**8, f"scene.particles must lie in [16, 1e8], got {sc.get('particles')}")
    _require(0 < sc.get("collisions", 1e7) <= 1e13, f"scene.collisions must lie in (0, 1e13], got {sc.get('collisions')}")
    _require(1 <= sc.get("replicas", 8) <= 4096, f"scene.replicas must lie in [1, 4096], got {sc.get('replicas')}")
    _require(sc.get("seed", 0) >= 0, f"scene.seed must be >= 0, got {sc.get('seed')}")
    _require(0 <= sc.get("warmup", 30.0) <= 1e6, f"scene.warmup must lie in [0, 1e6] collisions per particle, "
             f"got {sc.get('warmup')}")
    x1 = data["mixture"].get("x1", 0.5)
    _require(0.0 < x1 < 1.0, f"mixture.x1 must lie in (0, 1) for scene dsmc (a binary gas), got {x1}")
    if "initial" in data or "run" in data:
        raise CaseError("sections [initial] and [run] are not used by scene dsmc (its keys are in [scene])")


def _validate_column(data: dict) -> None:
    """Ranges of the column keys (defaults are filled in by granhydro.hydro.scenes.column)."""
    sc = data["scene"]
    _require(sc.get("n_cells", 64) >= 8, f"scene.n_cells must be >= 8, got {sc.get('n_cells')}")
    x1 = data["mixture"].get("x1", 0.5)
    _require(0.0 < x1 < 1.0, f"mixture.x1 (the column mean) must lie in (0, 1) for scene column: a pure gas "
             f"cannot segregate (for an intruder, the tracer limit, give a small x1 such as 1e-4), got {x1}")
    driving = sc.get("driving", "stochastic")
    ppa = sc.get("particles_per_area", 0.0 if driving == "free" else 10.0)
    _require(ppa >= 0, f"scene.particles_per_area must be > 0 (or 0: sized from scene.cooling_number, "
             f"free driving), got {ppa}")
    _require(ppa > 0 or driving == "free", "scene.particles_per_area = 0 (sized from scene.cooling_number) "
             "needs scene.driving = 'free'; give particles_per_area > 0 for the stochastic thermostat")
    _require(sc.get("cooling_number", 8.0) > 0, f"scene.cooling_number must be > 0, got {sc.get('cooling_number')}")
    _require(sc.get("gravity", 1.0) >= 0, f"scene.gravity must be >= 0, got {sc.get('gravity')}")
    _require(sc.get("top", "fixed") in ("fixed", "adiabatic"), f"scene.top must be 'fixed' or 'adiabatic', "
             f"got {sc.get('top')!r}")
    _require(sc.get("temperature_ratio", 0.5) > 0, f"scene.temperature_ratio must be > 0, "
             f"got {sc.get('temperature_ratio')}")
    _require(sc.get("height", 1.0) > 0, f"scene.height (H/sigma_2) must be > 0, got {sc.get('height')}")
    if "initial" in data:
        raise CaseError("section [initial] is not used by scene column (it starts from the mixed column at rest)")
    run = _section(data, "run", COLUMN_RUN_KEYS)
    for key in ("t_max", "check_interval"):
        _require(run.get(key, 0.0) >= 0, f"run.{key} must be >= 0 (0 = auto), got {run.get(key)}")
    for key in ("steady_tol", "rtol", "atol"):
        _require(run.get(key, 1e-8) > 0, f"run.{key} must be > 0, got {run.get(key)}")
    _require(run.get("steady_window", 3) >= 1, f"run.steady_window must be >= 1, got {run.get('steady_window')}")
    _require(run.get("method", "BDF") in ("BDF", "Radau"),  # the column passes a banded Jacobian: implicit
             f"run.method must be BDF or Radau (implicit, banded Jacobian) for scene column, "
             f"got {run.get('method')!r}")


def parse_override(text: str) -> tuple[str, str, object]:
    """'section.key=value' with value parsed as a TOML value (bare words become strings)."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise CaseError(f"--set expects section.key=value, got {text!r}")
    lhs, rhs = text.split("=", 1)
    section, key = lhs.strip().split(".", 1)
    try:
        value = tomllib.loads(f"v = {rhs.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs.strip()
    return section, key, value


def apply_overrides(data: dict, overrides) -> dict:
    for text in overrides or ():
        section, key, value = parse_override(text)
        data.setdefault(section, {})[key] = value
    return data


def load_case(path, overrides=()) -> Case:
    p = pathlib.Path(path)
    if not p.is_file():
        raise CaseError(f"case file not found: {path}")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: TOML syntax error: {exc}") from None
    except UnicodeDecodeError as exc:
        raise CaseError(f"{path}: not a UTF-8 text file (byte {exc.start}): a case file is TOML") from None
    except OSError as exc:
        raise CaseError(f"cannot read case file {path}: {exc.strerror or exc}") from None
    apply_overrides(data, overrides)
    data = validate(data)
    ini = data.get("initial", {})
    if ini.get("mode") == "file":  # a state file is named relative to the case file
        state = pathlib.Path(ini["path"]).expanduser()
        state = state if state.is_absolute() else p.parent / state
        if not state.is_file():
            raise CaseError(f"initial.path: state file not found: {state}")
        ini["path"] = str(state.resolve())
    return Case(str(p), data)
