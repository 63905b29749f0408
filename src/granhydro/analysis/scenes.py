"""The scene runners and the point runner of sweeps: a validated case -> its summary, its folder written.

Each scene kind's runner (``run_transport``, ``run_hcs_1d``, ``run_hcs_2d``, ``run_column``,
``run_dsmc``; signature ``run(case, out, opts: RunOptions) -> summary``) is named by its entry in the
scene registry (:mod:`.registry`); ``run_scene(case, out_dir)`` looks the kind up there and returns
the summary (the same dict the runner writes to ``out_dir/summary.json``):

* ``transport``: the homogeneous state and first-Sonine coefficients (kinetic core; the record of
  ``granhydro transport --json``, built by :func:`transport_records`);
* ``hcs_1d`` / ``hcs_2d``: the periodic boxes (``granhydro.hydro.run_box_1d`` / ``run_box_2d``);
* ``column``: the vertical column (``granhydro.hydro.run_column``);
* ``dsmc``: the homogeneous DSMC (``granhydro.dsmc.run_homogeneous``).

``run_point`` wraps it for sweeps: it never raises for a run that fails; it returns a
:class:`PointOutcome` whose ``status`` says what happened:

* ``ok``;
* ``failed``: the case was refused or its run broke down (CaseError, ParameterError, RootError, a
  blow-up, a solver failure, a flagged first-Sonine breakdown): a property of the case, so a sweep
  keeps it as a result and does not recompute it on a rerun;
* ``error``: anything else (a bug, or a numpy error raised outside granhydro): recomputed on a rerun;
  the traceback is written to ``traceback.txt``.

:func:`transport_records` evaluates many transport points in one vectorised call of the kinetic
core (bitwise the same numbers as one call per point: the kinetic functions are elementwise), so a
transport sweep runs in chunks, one task per chunk.

The hydrodynamic runners are imported lazily: importing this module loads numpy and the kinetic core
only.
"""

from __future__ import annotations

import json
import logging
import pathlib
import time
import traceback
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._json import write_json_atomic
from .._records import check_output_dir, finish_record
from ..cases import CaseError, mixture_from_section
from ..kinetic import Mixture, ParameterError, RootError, TransportWarning, transport_coefficients

__all__ = ["PointOutcome", "RunOptions", "run_scene", "run_point", "run_transport_points", "transport_records",
           "transport_summary", "write_json_atomic", "run_transport", "run_hcs_1d", "run_hcs_2d", "run_column",
           "run_dsmc"]

log = logging.getLogger(__name__)

UNITS = "reduced: Eqs. (8.18), (8.26), (8.27); rates in units of nu0 = n sigma_12^(d-1) v0"


@dataclass(frozen=True)
class PointOutcome:
    """What one point of a sweep returned: status ok | failed | error, a one-line message, the summary."""

    status: str
    message: str
    summary: dict = field(repr=False)
    wall_time_s: float


# ---- transport: vectorised over points -----------------------------------------------------------

def transport_records(mixtures: list[Mixture], driving: str, approximation: str) -> list[dict | Exception]:
    """The ``granhydro transport --json`` record of each scalar mixture, from one vectorised call.

    All mixtures must share ``dim``.  Keys are a stable interface (see ``granhydro transport``).
    Per-point ``warnings`` are exact: a point the vectorised call flags (invalid, or near its heat-flux
    singularity) is evaluated again alone so that its warning names only itself.  A point without a
    temperature ratio is returned as its :class:`RootError` (the others are still evaluated).
    """
    if not mixtures:
        return []
    dims = {m.dim for m in mixtures}
    if len(dims) != 1:
        raise ValueError(f"transport_records needs one dim per call, got {sorted(dims)}")
    if len(mixtures) > 1:
        stack = Mixture.create(dim=mixtures[0].dim, **{k: np.array([float(getattr(m, k)) for m in mixtures])
                                                       for k in ("mass_ratio", "size_ratio", "alpha_11", "alpha_22",
                                                                 "alpha_12", "x_1")})
    else:
        stack = mixtures[0]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TransportWarning)
        try:
            tc = transport_coefficients(stack, driving, approximation)
        except RootError as exc:
            if len(mixtures) == 1:
                return [exc]
            return [r for m in mixtures for r in transport_records([m], driving, approximation)]
    messages = [str(w.message) for w in caught]
    flagged = np.atleast_1d(~tc.valid | (tc.heat_flux_margin < _heat_margin_warn()))
    if len(mixtures) > 1 and messages:
        redo = set(np.flatnonzero(flagged).tolist()) if flagged.any() else set(range(len(mixtures)))
    else:
        redo = set()
    out: list[dict | Exception] = []
    for i, m in enumerate(mixtures):
        if i in redo:
            out.extend(transport_records([m], driving, approximation))
        else:
            out.append(_record(m, tc, None if len(mixtures) == 1 else i, driving, approximation,
                               messages if len(mixtures) == 1 else []))
    return out


def _heat_margin_warn() -> float:
    from ..kinetic.transport import HEAT_MARGIN_WARN

    return HEAT_MARGIN_WARN


def _record(mix: Mixture, tc, i: int | None, driving: str, approximation: str, messages: list[str]) -> dict:
    def f(x):
        return float(np.asarray(x)) if i is None else float(np.asarray(x)[i])

    st = tc.state
    inputs = {**mix.as_dict(), "driving": driving, "approximation": approximation}
    return {
        "inputs": inputs,
        **inputs,
        "temperature_ratio": f(st.temperature_ratio),
        "gamma_i": [f(st.gamma_1), f(st.gamma_2)],
        "cooling_rate": f(st.zeta_star),
        "partial_cooling_rates": [f(st.zeta_1_star), f(st.zeta_2_star)],
        "dzeta_dx1": f(st.dzeta_star_dx1),
        "cumulants": [f(st.c_1), f(st.c_2)],
        "reduced": {k: f(v) for k, v in tc.as_dict().items()},
        "nu_D": f(tc.nu_D_star),
        "theta": f(st.theta_bne),
        "heat_flux_margin": f(tc.heat_flux_margin),
        "valid": bool(np.asarray(tc.valid) if i is None else np.asarray(tc.valid)[i]),
        "warnings": messages,
        "units": UNITS,
    }


def transport_summary(case: dict, record: dict, case_path: str | None = None) -> dict:
    """summary.json of a transport point (as ``granhydro run`` writes it), with ``status``."""
    valid = record["valid"]
    return {"scene": "transport", "status": "ok" if valid else "failed",
            "message": "" if valid else (record["warnings"][0] if record["warnings"] else "flagged invalid"),
            "case": case_path, "case_data": case, "transport": record}


def dispersion_blocks(mixtures: list[Mixture], approximation: str) -> list[dict | None]:
    """HCS critical wavenumbers of free-cooling mixtures (granhydro.linear, Eqs. 8.20-8.21 and the
    longitudinal threshold of Eq. 8.28), one vectorised transport call; None where the mixture's
    coefficients are not valid.  The critical size L_c = 2 pi/min(k_perp_c, k_par_c) (mean free
    paths): a periodic box longer than L_c holds an unstable mode."""
    from ..linear import critical_wavenumbers

    stack = Mixture.create(dim=mixtures[0].dim, **{k: np.array([float(getattr(m, k)) for m in mixtures])
                                                   for k in ("mass_ratio", "size_ratio", "alpha_11", "alpha_22",
                                                             "alpha_12", "x_1")})
    with np.errstate(all="ignore"):
        try:
            tc = transport_coefficients(stack, "free", approximation, on_invalid="ignore")
        except RootError:
            return [None] * len(mixtures)
        ok = np.asarray(tc.valid)
        kc = critical_wavenumbers(tc)
    out = []
    for i in range(len(mixtures)):
        if not ok[i]:
            out.append(None)
            continue
        kp, kl = float(kc.transverse[i]), float(kc.longitudinal[i])
        kmin = min(v for v in (kp, kl) if np.isfinite(v)) if np.isfinite(kp) or np.isfinite(kl) else float("nan")
        out.append({"k_critical": {"transverse": kp if np.isfinite(kp) else None,
                                   "longitudinal": kl if np.isfinite(kl) else None},
                    "critical_length": float(2 * np.pi / kmin) if np.isfinite(kmin) and kmin > 0 else None,
                    "units": "k in nu0/v0 (HCS mean free paths^-1); critical_length = 2 pi/min(k_c) (Eq. 8.21)"})
    return out


def run_transport_points(cases: list[dict], dispersion: bool = False) -> list[dict | Exception]:
    """Transport summaries of many validated cases: grouped by (dim, driving, approximation), one
    vectorised kinetic call per group.  A refused mixture or a missing root is returned as its
    exception, in its place.  ``dispersion``: free-cooling points also get a ``dispersion`` block
    (:func:`dispersion_blocks`: critical wavenumbers and the critical size of the HCS)."""
    out: list[dict | Exception | None] = [None] * len(cases)
    groups: dict[tuple, list[tuple[int, Mixture]]] = {}
    for i, case in enumerate(cases):
        try:
            mix = mixture_from_section(case["mixture"])
        except CaseError as exc:
            out[i] = exc
            continue
        sc = case["scene"]
        groups.setdefault((mix.dim, sc["driving"], sc["approximation"]), []).append((i, mix))
    for (_, driving, approximation), members in groups.items():
        recs = transport_records([m for _, m in members], driving, approximation)
        disp = (dispersion_blocks([m for _, m in members], approximation) if dispersion and driving == "free"
                else [None] * len(members))
        for (i, _), rec, d in zip(members, recs, disp):
            out[i] = rec if isinstance(rec, Exception) else transport_summary(cases[i], rec)
            if d is not None and not isinstance(rec, Exception):
                out[i]["dispersion"] = d
    return out


# ---- every scene: the runners the registry (.registry) names ---------------------------------------

@dataclass(frozen=True)
class RunOptions:
    """How a scene is run (the same case runs the same physics whatever these say).

    progress: a progress bar on stderr (scenes that have one); resume: a
    :class:`granhydro.hydro.runs.ResumePoint` (resumable scenes only); threads: worker threads
    (dsmc; None = one per core, sweeps use 1); case_path: the case file, recorded in summary.json
    where the scene keeps it (transport); overwrite: write into a non-empty ``out`` (else the runner
    refuses it with FileExistsError, as ``granhydro run`` does without ``--overwrite``); report: a
    callable taking one line of text, for results that arrive before the run ends (the DSMC scenes'
    provisional estimates; ``granhydro run`` passes ``print``, sweeps None).
    """

    progress: bool = False
    resume: object = None
    threads: int | None = None
    case_path: str | None = None
    overwrite: bool = False
    report: object = None


def run_transport(case: dict, out: pathlib.Path | None, opts: RunOptions = RunOptions()) -> dict:
    """Scene transport: the record of ``granhydro transport --json`` in summary.json, its table in
    transport.txt.  A mixture without a temperature ratio raises its RootError."""
    from .console import transport_table

    check_output_dir(out, opts.overwrite)
    rec = run_transport_points([case])[0]
    if isinstance(rec, Exception):
        raise rec
    rec["case"] = opts.case_path
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / "summary.json", rec)
        (out / "transport.txt").write_text(transport_table(rec["transport"]) + "\n")
        finish_record(out, case, rec["status"], rec["message"])
    return rec


def run_hcs_1d(case: dict, out, opts: RunOptions = RunOptions()) -> dict:
    if case["scene"].get("model", "navier_stokes") == "dsmc":  # the box by DSMC (granhydro.analysis.dsmc_box)
        from .dsmc_box import run_dsmc_box

        if opts.resume is not None:
            raise CaseError("--resume is not supported for scene.model = 'dsmc' (replicas are seeded: rerun with "
                            "the same dsmc.seed)")
        return run_dsmc_box(case, out, progress=opts.progress, report=opts.report)[0]
    from ..hydro.scenes.box1d import run_box_1d

    return run_box_1d(case, out, resume=opts.resume, overwrite=opts.overwrite).summary


def run_hcs_2d(case: dict, out, opts: RunOptions = RunOptions()) -> dict:
    from ..hydro.scenes.box2d import run_box_2d

    return run_box_2d(case, out, progress=opts.progress, resume=opts.resume, overwrite=opts.overwrite).summary


def run_column(case: dict, out, opts: RunOptions = RunOptions()) -> dict:
    if case["scene"].get("model", "navier_stokes") == "dsmc":
        return run_column_dsmc(case, out, opts)
    from ..hydro.scenes.column import run_column as run

    return run(case, out, figures=case.get("output", {}).get("figures", True), resume=opts.resume,
               overwrite=opts.overwrite).summary


def run_column_dsmc(case: dict, out, opts: RunOptions = RunOptions()) -> dict:
    """Scene column with scene.model = "dsmc" (granhydro.hydro.scenes.column_dsmc): the Boltzmann equation by
    DSMC beside the Navier-Stokes BVP of the same case.  Inputs the DSMC cannot run are refused before anything
    is written (an empty output folder made for the run is removed)."""
    import pathlib

    from ..hydro.scenes.column_dsmc import prepare, run_column_dsmc_scene

    if opts.resume is not None:
        raise CaseError("--resume is not supported for scene.model = 'dsmc' (rerun; the same dsmc.seed gives "
                        "the same run)")
    from .._records import check_output_dir
    check_output_dir(out, opts.overwrite)
    try:
        prep = prepare(case)
    except (ValueError, ArithmeticError) as exc:
        if out is not None and pathlib.Path(out).is_dir() and not any(pathlib.Path(out).iterdir()):
            pathlib.Path(out).rmdir()
        raise CaseError(str(exc)) from None
    summary, _, _ = run_column_dsmc_scene(case, out, figures=case.get("output", {}).get("figures", True),
                                          progress=opts.progress, prepared=prep, report=opts.report)
    return summary


def run_dsmc(case: dict, out, opts: RunOptions = RunOptions()) -> dict:
    """Scene dsmc (granhydro.dsmc.run_homogeneous, as ``granhydro dsmc`` runs it): dsmc.json and the
    distributions figure; the summary is the DSMC record itself (the keys of dsmc.json), with status."""
    try:
        from ..dsmc import DEFAULTS, run_homogeneous
    except ImportError as exc:
        raise CaseError(f"scene.kind 'dsmc' needs granhydro.dsmc and numba ({exc})") from None
    check_output_dir(out, opts.overwrite)
    sc = case["scene"]
    kw = {k: sc.get(k, DEFAULTS[k]) for k in ("particles", "collisions", "replicas", "seed", "warmup")
          if k in sc or k in DEFAULTS}
    res = run_homogeneous(mixture_from_section(case["mixture"]), sc["driving"], threads=opts.threads,
                          progress=opts.progress, on_provisional=provisional_writer(out, opts.report, dsmc_provisional_line),
                          **kw)
    rec = res.as_dict()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / "dsmc.json", res.as_dict(distributions=True))
        if case.get("output", {}).get("figures", True):
            from ..dsmc.figures import plot_distributions

            plot_distributions(res, out / "distributions.png")
        finish_record(out, case, "ok")
    return {**rec, "scene": "dsmc", "status": "ok"}


PROVISIONAL = "provisional.json"  # early estimates of a DSMC run, superseded by its final record


def provisional_writer(out, report, line):
    """The ``on_provisional`` callback of a DSMC run: writes each provisional record to
    ``out/provisional.json`` (atomically; the final record replaces nothing else) and reports the first
    one as ``line(record)`` through ``report`` (``granhydro run``: printed), so that a first result
    with its SEs arrives after the first sampling blocks, long before the run ends."""
    state = {"reported": False}

    def write(rec: dict) -> None:
        if out is not None:
            pathlib.Path(out).mkdir(parents=True, exist_ok=True)
            write_json_atomic(pathlib.Path(out) / PROVISIONAL, rec)
        if report is not None and not state["reported"]:
            state["reported"] = True
            report(line(rec) + (f" -> {pathlib.Path(out) / PROVISIONAL}" if out is not None else ""))

    return write


def dsmc_provisional_line(rec: dict) -> str:
    """One line of the provisional estimates of scene dsmc (T1/T2, zeta* with their SEs so far)."""
    th = rec["theory"]
    comp = f", kernels compiled in {rec['compile_time_s']:.1f} s before" if "compile_time_s" in rec else ""
    return (f"provisional ({rec['blocks']} of {rec['blocks_final']} blocks, after {rec['wall_time_s']:.1f} s of DSMC{comp}): "
            f"T1/T2 = {rec['temperature_ratio']:.5f} +- {rec['temperature_ratio_error']:.1e} "
            f"(Sonine {th['temperature_ratio']:.5f}, {rec['temperature_ratio_in_se']:+.1f} SE), "
            f"zeta* = {rec['cooling_rate']:.5f} +- {rec['cooling_rate_error']:.1e}; the run goes on")


def run_scene(case: dict, out_dir=None, opts: RunOptions | None = None) -> dict:
    """Run a validated case with its scene's registered runner; return the summary dict.

    ``out_dir`` (created by the runner once the case is accepted) receives what ``granhydro run`` writes there (summary.json,
    fields.h5, figures as the case's ``output.figures`` says).  Failures raise as the runner does.
    Default options are a sweep's: no progress bar, one thread.
    """
    from .registry import get_scene

    entry = get_scene(case["scene"]["kind"])
    out = None if out_dir is None else pathlib.Path(out_dir)
    with warnings.catch_warnings():  # kinetic warnings are recorded in the summaries themselves
        warnings.simplefilter("ignore")
        return entry.run(case, out, opts or RunOptions(threads=1))


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _raised_by_granhydro(exc: BaseException) -> bool:
    """True if the innermost traceback frame lies in granhydro (a deliberate, worded refusal)."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return tb is None or "granhydro" in tb.tb_frame.f_code.co_filename


def classify(exc: BaseException) -> str:
    """'failed' for a refusal or breakdown of the case, 'error' for anything else (a bug)."""
    try:
        from ..hydro import runs
        hydro_failures: tuple = (runs.BlowUp,)
    except ImportError:  # pragma: no cover - transport-only installs
        hydro_failures = ()
    if isinstance(exc, (CaseError, ParameterError, RootError, *hydro_failures)):
        return "failed"
    if isinstance(exc, (ValueError, ArithmeticError)) and _raised_by_granhydro(exc):
        return "failed"
    return "error"


def failure_summary(kind: str, status: str, message: str, previous: dict | None = None) -> dict:
    """summary.json of a point that did not finish: the runner's own failure summary if it wrote one."""
    base = dict(previous or {})
    base.update({"scene": kind, "status": status, "message": message})
    return base


def run_point(case: dict, out_dir) -> PointOutcome:
    """Run one point in ``out_dir``; never raises for a failing run (see the module docstring).

    The summary's ``status`` is set (``ok`` / ``failed`` / ``error``, or the runner's own, e.g. hcs_2d
    ``stopped``) and summary.json is (re)written atomically with it.
    """
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    kind = case["scene"]["kind"]
    t0 = time.perf_counter()
    try:
        summary = run_scene(case, out)
        status = str(summary.get("status", "ok"))
        message = str(summary.get("message", "") or "")
        if status not in ("ok", "failed", "error", "stopped"):
            status = "failed"
    except Exception as exc:  # noqa: BLE001 - a sweep records every outcome as a row
        status = classify(exc)
        message = _one_line(exc) if status == "failed" else f"{type(exc).__name__}: {_one_line(exc)}"
        if status == "error":
            (out / "traceback.txt").write_text(traceback.format_exc())
            log.error("point in %s raised:\n%s", out, traceback.format_exc())
        previous = None
        try:
            previous = json.loads((out / "summary.json").read_text())
        except (OSError, ValueError):
            pass
        summary = failure_summary(kind, status, message, previous)
    wall = time.perf_counter() - t0
    summary = {**summary, "status": status, "message": message}
    write_json_atomic(out / "summary.json", summary)
    return PointOutcome(status=status, message=message, summary=summary, wall_time_s=wall)
