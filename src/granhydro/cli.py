"""Command line: ``granhydro transport``, ``dispersion``, ``einstein``, ``run CASE``, ``growth CASE``,
``convergence CASE``, ``stress``, ``sweep SPEC``, ``export RUN_DIR``, ``dsmc``.

Bad input gives a one-line ``granhydro: error: ...`` on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import sys

import numpy as np

from .cases import Case, CaseError, load_case, validate
from .kinetic import APPROXIMATIONS, DRIVINGS, Mixture, ParameterError, RootError
from .analysis.console import dsmc_table, transport_table
from .kinetic.tracer import einstein_record
from .linear import dispersion_record


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage too by default)
        sys.stderr.write(f"granhydro: error: {message}\n")
        raise SystemExit(2)


def _fail(message: str) -> None:
    sys.stderr.write(f"granhydro: error: {message}\n")
    raise SystemExit(2)


def transport_record(mix: Mixture, driving: str, approximation: str) -> dict:
    """The JSON object of ``granhydro transport --json`` (keys are a stable interface; built by
    :func:`granhydro.analysis.scenes.transport_records`, which sweeps call vectorised)."""
    from .analysis.scenes import transport_records

    rec = transport_records([mix], driving, approximation)[0]
    if isinstance(rec, Exception):
        raise rec
    return rec


_table = transport_table  # the table of granhydro transport (granhydro.analysis.console)


# The review's Fig. 7 mixture (d = 3, m1/m2 = 4, sigma1/sigma2 = 1, alpha = 0.9, x1 = 0.2): the default of
# `transport` and `dispersion`, whose output is trivial for an elastic gas of equal species.
FIG7_MIXTURE = {"dim": 3, "mass_ratio": 4.0, "size_ratio": 1.0, "alpha": 0.9, "x1": 0.2}
ELASTIC_EQUAL = {"dim": 3, "mass_ratio": 1.0, "size_ratio": 1.0, "alpha": 1.0, "x1": 0.5}


def _add_mixture_flags(p: argparse.ArgumentParser, defaults: dict | None = None) -> None:
    """The mixture flags; ``defaults`` (FIG7_MIXTURE) replaces the elastic, equal-species defaults."""
    d = defaults or ELASTIC_EQUAL
    note = " (default: the review's Fig. 7 mixture)" if defaults is FIG7_MIXTURE else ""
    if note:
        p.description = ((p.description + " " if p.description else "")
                         + "Without mixture flags it evaluates the mixture of the review's Fig. 7 (d = 3, m1/m2 = 4, "
                         "sigma1/sigma2 = 1, alpha = 0.9, x1 = 0.2): an elastic gas of equal species would be trivial.")
    p.add_argument("--dim", type=int, default=d["dim"], help=f"spatial dimension d (2 or 3; default {d['dim']})")
    p.add_argument("--mass-ratio", type=float, default=d["mass_ratio"], help=f"m1/m2 (default {d['mass_ratio']:g})")
    p.add_argument("--size-ratio", type=float, default=d["size_ratio"],
                   help=f"sigma1/sigma2 (default {d['size_ratio']:g})")
    p.add_argument("--alpha", type=float, default=None,
                   help=f"common restitution coefficient (default {d['alpha']:g} unless --alpha11/22/12 are given)")
    p.add_argument("--alpha11", type=float, default=None, help="restitution of 1-1 collisions (with --alpha22, --alpha12)")
    p.add_argument("--alpha22", type=float, default=None, help="restitution of 2-2 collisions")
    p.add_argument("--alpha12", type=float, default=None, help="restitution of 1-2 collisions")
    p.add_argument("--x1", type=float, default=d["x1"], help=f"mole fraction of species 1 (default {d['x1']:g})")
    p.set_defaults(default_alpha=d["alpha"])
    p.add_argument("--driving", choices=DRIVINGS, default="free",
                   help="free (HCS), gaussian (Eq. 3.5) or stochastic (Eq. 3.6) thermostat (default free)")
    p.add_argument("--approximation", choices=APPROXIMATIONS, default="maxwellian",
                   help="maxwellian: c_i = 0; sonine: Sonine cumulants c_i in the homogeneous state and the "
                        "sources; modified_sonine: also f_i^(0)-weighted collision frequencies (Garzo, Vega Reyes "
                        "& Montanero 2009)")


def _mixture_from_args(a) -> Mixture:
    parts = (a.alpha11, a.alpha22, a.alpha12)
    if a.alpha is not None and any(v is not None for v in parts):
        _fail("give --alpha or --alpha11/--alpha22/--alpha12, not both")
    if a.alpha is None and any(v is not None for v in parts):
        if any(v is None for v in parts):
            _fail("--alpha11, --alpha22 and --alpha12 must be given together")
        kw = dict(alpha_11=a.alpha11, alpha_22=a.alpha22, alpha_12=a.alpha12)
    else:
        kw = dict(alpha=getattr(a, "default_alpha", 1.0) if a.alpha is None else a.alpha)
    try:
        return Mixture.create(dim=a.dim, mass_ratio=a.mass_ratio, size_ratio=a.size_ratio, x_1=a.x1, **kw)
    except ParameterError as exc:
        flag = {"x_1": "--x1", "mass_ratio": "--mass-ratio", "size_ratio": "--size-ratio", "dim": "--dim",
                "alpha_11": "--alpha11", "alpha_22": "--alpha22", "alpha_12": "--alpha12"}
        msg = str(exc)
        for k, v in flag.items():
            if msg.startswith(k):
                msg = v + msg[len(k):]
                break
        if kw.get("alpha") is not None and msg.startswith("--alpha11"):
            msg = "--alpha" + msg[len("--alpha11"):]
        _fail(msg)


def cmd_transport(a) -> int:
    mix = _mixture_from_args(a)
    try:
        rec = transport_record(mix, a.driving, a.approximation)
    except RootError as exc:
        _fail(str(exc))
    print(json.dumps(rec, indent=None if a.compact else 2) if a.json else _table(rec))
    return 0


# ---- granhydro dispersion: HCS linear stability, review Sec. 8 (Eqs. 8.20, 8.21, 8.28) ----

def _k_grid(spec: str) -> tuple[float, float, int]:
    parts = spec.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        _fail(f"--k must be START:STOP:NUM (floats, integer NUM), got {spec!r}")
    if not (np.isfinite(start) and np.isfinite(stop)) or start < 0 or stop < start:
        _fail(f"--k needs 0 <= START <= STOP (finite), got {spec!r}")
    if not 1 <= num <= 100000:
        _fail(f"--k NUM must lie in [1, 100000], got {num}")
    return start, stop, num


def _dispersion_table(rec: dict) -> str:
    inp, kc = rec["inputs"], rec["k_critical"]
    lines = [
        f"granhydro dispersion  d={inp['dim']}  m1/m2={inp['mass_ratio']:g}  sigma1/sigma2={inp['size_ratio']:g}  "
        f"alpha=({inp['alpha_11']:g}, {inp['alpha_22']:g}, {inp['alpha_12']:g})  x1={inp['x_1']:g}  "
        f"approximation={inp['approximation']}",
        f"zeta* = {rec['cooling_rate']:.10g}   k_perp_c = {kc['transverse']}  (Eq. 8.21)   "
        f"k_par_c = {kc['longitudinal']}  (max Re s_n = 0)",
        "",
        f"{'k':>10}{'s_perp':>14}" + "".join(f"{'s_' + str(n) + ' (re, im)':>30}" for n in range(1, 5)),
    ]
    for k, sp, row in zip(rec["k"], rec["transverse"], rec["longitudinal"]):
        lines.append(f"{k:>10.5g}{sp:>14.6g}" + "".join(f"{re:>16.6g}{im:>14.6g}" for re, im in row))
    lines += [f"WARNING: {w}" for w in rec["warnings"]]
    return "\n".join(lines)


def _plot_dispersion(rec: dict, path: str) -> None:
    import matplotlib.pyplot as plt

    from .analysis.dispersion_figure import dispersion_figure

    fig = dispersion_figure(rec)
    try:
        fig.savefig(path, dpi=120)
    except (OSError, ValueError) as exc:
        _fail(f"--plot: cannot write {path}: {exc}")
    finally:
        plt.close(fig)


def cmd_dispersion(a) -> int:
    if a.driving != "free":
        _fail(f"--driving must be 'free' for the HCS dispersion relation (Eqs. 8.22-8.25), got {a.driving!r}")
    k_spec = _k_grid(a.k)
    mix = _mixture_from_args(a)
    try:
        rec = dispersion_record(mix, a.approximation, k_spec)
    except RootError as exc:
        _fail(str(exc))
    if a.plot:
        _plot_dispersion(rec, a.plot)
    print(json.dumps(rec, indent=None if a.compact else 2) if a.json else _dispersion_table(rec))
    return 0


# ---- granhydro einstein: tracer diffusion, mobility and Einstein ratios, review Sec. 6 (Eqs. 6.1-6.3) ----

def _einstein_table(rec: dict) -> str:
    inp, r1 = rec["inputs"], rec["first_order"]
    lines = [
        f"granhydro einstein  d={inp['dim']}  m1/m2={inp['mass_ratio']:g}  sigma1/sigma2={inp['size_ratio']:g}  "
        f"alpha=({inp['alpha_11']:g}, {inp['alpha_22']:g}, {inp['alpha_12']:g})  tracer limit x1 -> 0",
        f"driving={inp['driving']}  order={inp['order']}  reference={inp['reference']}  "
        f"gas_cumulant={inp['gas_cumulant']}  trial_weight={inp['trial_weight']}",
        "",
        f"  {'':<22}{'order ' + str(rec['order']):>16}{'order 1':>16}",
        f"  {'eps (Eq. 6.3)':<22}{rec['eps']:>16.10g}{r1['eps']:>16.10g}",
        f"  {'eps_prime (Eq. 6.2)':<22}{rec['eps_prime']:>16.10g}{r1['eps_prime']:>16.10g}",
        f"  {'D*':<22}{rec['D']:>16.10g}{r1['D']:>16.10g}",
        f"  {'chi*':<22}{rec['chi']:>16.10g}{r1['chi']:>16.10g}",
        "",
        f"  {'T1/T2':<22}{rec['temperature_ratio']:>16.10g}",
        f"  {'c1, c2':<22}{rec['cumulants'][0]:>16.6g}{rec['cumulants'][1]:>16.6g}   Eq. (3.4)",
        f"  {'zeta*, nu_D*':<22}{rec['cooling_rate']:>16.10g}{rec['nu_D']:>16.10g}",
    ]
    if not rec["valid"]:
        lines.append("WARNING: invalid: non-positive or non-finite D* or chi* at this order, or |c_i| > 0.5")
    return "\n".join(lines)


def cmd_einstein(a) -> int:
    a.x1 = 0.0  # tracer limit: --x1 is accepted and ignored
    mix = _mixture_from_args(a)
    try:
        rec = einstein_record(mix, a.driving, a.order, a.approximation, a.gas_cumulant, a.trial_weight)
    except RootError as exc:
        _fail(str(exc))
    print(json.dumps(rec, indent=None if a.compact else 2) if a.json else _einstein_table(rec))
    return 0


# Output folders this command created or wrote into: a refusal (exit 2) removes what it added there
# (main() calls _clean_refused_outputs), so a refused run leaves nothing behind.
_OUTPUTS: list[tuple[pathlib.Path, set | None, pathlib.Path | None]] = []


def _watch_output(d: pathlib.Path) -> None:
    """Remember ``d``'s entries (None: it does not exist yet) and the first ancestor created with it."""
    d = d.absolute()
    top = None
    for parent in (d, *d.parents):
        if parent.exists():
            break
        top = parent
    _OUTPUTS.append((d, set(os.listdir(d)) if d.is_dir() else None, top))


def _clean_refused_outputs() -> None:
    """After a refusal: delete the entries the refused command added to its output folders, and the
    folders it created; never an entry that existed before.  A folder where the run recorded an
    outcome (a new summary.json: it started and failed on the way) is kept with its frames."""
    while _OUTPUTS:
        d, before, top = _OUTPUTS.pop()
        added = set(os.listdir(d)) - (before or set()) if d.is_dir() else set()
        if "summary.json" in added:
            continue
        for name in added:
            path = d / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
        if before is None and top is not None:
            for folder in (d, *d.parents):
                try:
                    if folder.exists():  # a runner may have removed its own empty folder already
                        folder.rmdir()  # only if empty
                except OSError:
                    break
                if folder == top:
                    break


def _prepare_out(out: str, overwrite: bool) -> pathlib.Path:
    d = pathlib.Path(out)
    if d.exists() and not d.is_dir():
        _fail(f"--out {out} exists and is not a directory")
    if d.exists() and any(d.iterdir()) and not overwrite:
        _fail(f"output directory {out} exists and is not empty (use --overwrite)")
    _watch_output(d)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _fail(f"--out: cannot create output directory {out}: {exc.strerror or exc}")
    return d


def _resume_point(a):
    """(case, ResumePoint) for ``granhydro run --resume DIR``; one-line errors, DIR untouched."""
    try:
        from .hydro import runs
        case_data, point = runs.load_resume(a.resume)
    except ImportError as exc:
        _fail(f"--resume needs py-pde ({exc})")
    except (FileNotFoundError, ValueError, KeyError, OSError) as exc:
        _fail(f"cannot resume {a.resume}: {' '.join(str(exc).split()) or type(exc).__name__}")
    try:
        case = Case(str(pathlib.Path(a.resume) / "run.json"), validate(case_data))
    except CaseError as exc:
        _fail(f"cannot resume {a.resume}: {exc}")
    return case, point


def _scene_entry(kind: str):
    """The scene registry's entry of ``kind`` (granhydro.analysis.registry), or a one-line error."""
    from .analysis.registry import get_scene

    try:
        return get_scene(kind)
    except CaseError as exc:
        _fail(str(exc))


def _run_scene(entry, case: Case, out: pathlib.Path, resume=None) -> dict:
    """Run ``case`` through its registry entry into ``out`` and print the entry's console summary
    (``out`` was checked by _prepare_out, or is the folder being resumed)."""
    from .analysis.scenes import RunOptions

    opts = RunOptions(progress=sys.stderr.isatty(), resume=resume, case_path=case.path, overwrite=True,
                      report=lambda line: print(line, flush=True))
    try:
        summary = _scene_call(out, entry.run, case.data, out, opts)
    except ImportError as exc:
        _fail(f"scene {entry.kind} needs the optional dependencies {entry.needs or 'of granhydro'} ({exc})")
    print(entry.console(summary, case.path, out))
    return summary


def _resume(a) -> int:
    """granhydro run --resume DIR: continue an interrupted run with the case stored in DIR/run.json.

    A finished run (any status but running/interrupted) is left untouched: "nothing to resume",
    exit 0, so that `granhydro run --resume DIR` can be repeated safely until the run is done."""
    from ._records import RESUMABLE_STATUSES, read_record

    out = pathlib.Path(a.resume)
    try:
        rec = read_record(out)
    except (FileNotFoundError, ValueError) as exc:
        _fail(f"cannot resume {a.resume}: {exc}")
    if rec["status"] not in RESUMABLE_STATUSES:
        t = rec.get("t_reached")
        at = f" at tau = {t:.6g}" if isinstance(t, (int, float)) else ""
        print(f"nothing to resume: the run in {out} finished (status {rec['status']}{at}); its files are left "
              "as they are")
        return 0
    entry = _scene_entry(rec["case"].get("scene", {}).get("kind"))
    if not entry.resumable:
        _fail(f"--resume is not supported for scene kind {entry.kind!r} (runs are short; run the case again)")
    case, resume = _resume_point(a)
    _watch_output(out)
    print(f"resuming {out} from tau = {resume.t:.6g}")
    _run_scene(entry, case, out, resume)
    return 0


def cmd_run(a) -> int:
    if a.resume:
        if a.case or a.set or a.overwrite:
            _fail("--resume DIR takes no case file, no --set and no --overwrite: the case is read from DIR/run.json")
        return _resume(a)
    if not a.case:
        _fail("give a case file (or --resume DIR)")
    try:
        case = load_case(a.case, a.set)
    except CaseError as exc:
        _fail(str(exc))
    entry = _scene_entry(case.scene["kind"])
    out = _prepare_out(a.out, a.overwrite)
    _run_scene(entry, case, out)
    return 0


def _scene_call(out: pathlib.Path, func, *args, **kwargs):
    """Run a scene with one-line outcomes: interrupted -> exit 130, blow-up or solver failure ->
    exit 1 (frames so far kept), bad input -> exit 2."""
    try:
        return func(*args, **kwargs)
    except ImportError:
        raise
    except Exception as exc:  # noqa: BLE001 - sorted below; anything else propagates
        runs = sys.modules.get(f"{__package__}.hydro.runs")  # loaded only if a hydro scene ran
        if runs is not None and isinstance(exc, runs.Interrupted):
            sys.stderr.write(f"granhydro: {exc}\n")
            raise SystemExit(130)
        if runs is not None and isinstance(exc, runs.BlowUp):
            sys.stderr.write(f"granhydro: {exc} (frames so far kept in {out / 'fields.h5'})\n")
            raise SystemExit(1)
        if isinstance(exc, (ValueError, RootError, ArithmeticError, CaseError, ParameterError)):
            if out.is_dir() and not any(out.iterdir()):  # a refused run leaves nothing behind
                out.rmdir()
            _fail(str(exc))
        raise


def _int_list(flag: str, text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        _fail(f"{flag} must be a comma-separated list of integers, e.g. 1,2,3; got {text!r}")


def _float_list(flag: str, text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        _fail(f"{flag} must be a comma-separated list of numbers, e.g. 0.5,0.25; got {text!r}")


def cmd_growth(a) -> int:
    """granhydro growth: one branch over several wavenumbers (granhydro.analysis.growth)."""
    try:
        case = load_case(a.case, a.set)
        from .analysis import growth
        growth.check_sweep(case, _int_list("--k-indices", a.k_indices), a.branch)
    except CaseError as exc:
        _fail(str(exc))
    out = _prepare_out(a.out, a.overwrite)

    def show(g):
        rel, rel_g = ("-" if g[key] is None else f"{g[key]:.3e}" for key in ("relative_error", "relative_error_grid"))
        print(f"  n={g['n']:<3d} k={g['k']:<10.6g} simulated={g['simulated']:<+16.10g} theory={g['theory']:<+16.10g} "
              f"relative_error={rel}  (grid theory {rel_g})", flush=True)

    print(f"granhydro growth {case.path}: branch {a.branch or 'from the case'}")
    try:
        res = growth.sweep(case, _int_list("--k-indices", a.k_indices), a.branch, progress=show)
    except (CaseError, ValueError, RootError, ArithmeticError) as exc:
        _fail(str(exc))
    paths = growth.write_sweep(res, out)
    print(f"  L={res.length:.6g}, N={res.n_cells}, k_c={res.k_critical}")
    print(f"wrote {paths['json']}, {paths['csv']} and {paths['png']}")
    return 0


def cmd_convergence(a) -> int:
    """granhydro convergence: grid x tolerance ladder (granhydro.analysis.convergence)."""
    try:
        case = load_case(a.case, a.set)
        from .analysis import convergence as conv
        grids, tols = _int_list("--grids", a.grids), _float_list("--tolerances", a.tolerances)
        conv.check_ladder(case, grids, tols)
    except CaseError as exc:
        _fail(str(exc))
    out = _prepare_out(a.out, a.overwrite)
    try:
        study = conv.convergence(case, grids, tols)
    except (CaseError, ValueError, RootError, ArithmeticError) as exc:
        _fail(str(exc))
    paths = conv.write_study(study, out)
    print(f"granhydro convergence {case.path}: scene {study.scene}")
    print(conv.table_text(study))
    print(f"wrote {paths['json']}, {paths['csv']} and {paths['png']}")
    return 0


def cmd_stress(a) -> int:
    """granhydro stress: every stress case with each applicable solver (granhydro.analysis.stress)."""
    from .analysis import stress

    if not pathlib.Path(a.cases).is_dir():
        _fail(f"--cases: {a.cases} is not a directory of stress case files")
    paths = stress.discover(a.cases, a.only)
    if not paths:
        _fail(f"--only {a.only!r} matches no case in {a.cases}" if a.only else f"--cases: no *.toml in {a.cases}")
    out = _prepare_out(a.out, a.overwrite)

    def show(r):
        err = "-" if r.error is None else f"{r.error:.2e}"
        print(f"  {r.case:<28} {r.variant:<28} {r.solver:<28} {r.outcome:<7} steps={r.steps} "
              f"wall={r.wall_time_s or 0:.3g}s error={err}  {r.message[:120]}", flush=True)

    print(f"granhydro stress: {len(paths)} case file(s) from {a.cases}{' (quick)' if a.quick else ''}")
    rows = stress.run_suite(paths, quick=a.quick, progress=show)
    paths_out = stress.write_report(rows, out, meta={"cases": a.cases, "only": a.only, "quick": a.quick})
    n_crash = sum(r.outcome == "crash" for r in rows)
    print(f"wrote {paths_out['md']} and {paths_out['json']}: {len(rows)} rows, {n_crash} crash(es)")
    return 1 if n_crash else 0


def cmd_sweep(a) -> int:
    """granhydro sweep: a parameter sweep of any scene on dask.distributed (granhydro.sweeps)."""
    from .sweeps import engine as sweep
    from .sweeps import spec as sweep_spec

    if a.workers is not None and a.workers < 1:
        _fail(f"--workers must be >= 1, got {a.workers}")
    if a.timeout is not None and not a.timeout > 0:
        _fail(f"--timeout must be > 0 seconds, got {a.timeout:g}")
    if not a.connect_timeout > 0:
        _fail(f"--connect-timeout must be > 0 seconds, got {a.connect_timeout:g}")
    if a.scheduler is not None and (a.workers is not None or a.serial):
        _fail("--scheduler runs on an existing cluster: it takes no --workers and no --serial")
    if a.scheduler is not None and "://" not in a.scheduler and ":" not in a.scheduler:
        _fail(f"--scheduler must be an address such as tcp://HOST:PORT, got {a.scheduler!r}")
    try:
        spec = sweep_spec.load_spec(a.spec)
    except sweep_spec.SpecError as exc:
        _fail(f"{a.spec}: {exc}")
    out = pathlib.Path(a.out)
    if out.exists() and not out.is_dir():
        _fail(f"--out {a.out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not (out / "points").is_dir():
        _fail(f"--out {a.out} is not empty and holds no sweep (no points/ folder); give a new or sweep directory")
    _watch_output(out)  # an engine that cannot start (exit 2) leaves no new sweep folder behind

    def engine(info):
        where = {"local": f"local cluster, {info['workers']} worker(s) at {info['address']}",
                 "scheduler": f"cluster at {info['address']}, {info['workers']} worker(s)",
                 "serial": "serial, in this process"}[info["kind"]]
        print(f"engine: {where}" + (f"; dashboard {info['dashboard']}" if info.get("dashboard") else ""), flush=True)

    n = len(sweep_spec.resolve_points(spec))
    print(f"granhydro sweep {a.spec}: {n} point(s), scene {spec.kind}, combine {spec.combine} -> {out}", flush=True)
    if a.dry_run:
        rows = sweep.plan(spec, out, a.timeout, a.retry_failed)
        for r in rows:
            vals = "  ".join(f"{k}={r[k]!r}" for k in spec.columns)
            what = "compute" if r["compute"] else f"cached ({r['stored']})"
            print(f"  {r['point']}  {what:<16} {vals}" + (f"  [refused: {r['refused']}]" if r["refused"] else ""))
        print(f"  dry run: {sum(r['compute'] for r in rows)} to compute, {sum(not r['compute'] for r in rows)} cached")
        return 0
    try:
        rep = sweep.run_sweep(spec, out, scheduler=a.scheduler, workers=a.workers, serial=a.serial,
                              timeout=a.timeout, retry_failed=a.retry_failed,
                              progress=a.progress or (sys.stderr.isatty() and not a.no_progress),
                              warm=not a.no_warm, connect_timeout=a.connect_timeout, on_engine=engine)
    except sweep.EngineError as exc:
        _fail(str(exc))
    s = rep.summary
    print(f"  {rep.points} point(s): {rep.computed} computed, {rep.cached} cached, {rep.failed} not ok "
          f"({', '.join(f'{k} {v}' for k, v in s['status_counts'].items())}); {rep.wall_time_s:.1f} s")
    for o in s["outputs_absent"]:
        print(f"  WARNING: collect.outputs {o!r} is in no finished point's summary.json (a typo?)")
    print(f"wrote {rep.paths['csv']}, {rep.paths['h5']}, {rep.paths['json']}"
          + (f" and {rep.paths['png']}" if "png" in rep.paths else ""))
    return 0


def cmd_export(a) -> int:
    """granhydro export: frames of a box run's fields.h5 as a state file (granhydro.hydro.states)."""
    if a.all and a.frame is not None:
        _fail("--frame and --all exclude each other")
    out = pathlib.Path(a.out)
    if out.exists() and not a.overwrite:
        _fail(f"--out {a.out} exists (use --overwrite)")
    try:
        from .hydro import states
        info = states.export_run(a.run_dir, out, frame=a.frame, all_frames=a.all)
    except ImportError as exc:
        _fail(f"export needs the optional dependencies py-pde and h5py ({exc})")
    except (ValueError, KeyError, OSError) as exc:
        _fail(str(exc) if isinstance(exc, ValueError) else f"export: cannot read {a.run_dir}: {exc}")
    what = (f"{info['frames']} frames, tau {info['tau'][0]:.6g}..{info['tau'][-1]:.6g}" if a.all
            else f"frame {info['frame']} (tau = {info['tau']:.6g})")
    print(f"wrote {out}: {what}, N = {info['n_cells']}, L = {info['length']:.6g}")
    sidecar = out.with_suffix(".xdmf")
    if sidecar.is_file():  # 2D: ParaView/VisIt open it (granhydro.hydro.xdmf)
        print(f"wrote {sidecar} (XDMF for ParaView/VisIt; data in {out.stem}_xdmf.h5 and {out.name})")
    return 0


# ---- granhydro dsmc (issue 9): DSMC of the homogeneous state against the kinetic core ----
_dsmc_table = dsmc_table  # granhydro.analysis.console


def _dsmc_execute(mix: Mixture, driving: str, opts: dict, out: pathlib.Path | None, as_json: bool,
                  compact: bool = False, progress: bool = False, figures: bool = True) -> dict:
    try:
        from .dsmc import run_homogeneous
    except ImportError as exc:
        _fail(f"dsmc needs numba ({exc})")
    try:
        res = run_homogeneous(mix, driving, progress=progress, **opts)
    except (ParameterError, RootError) as exc:
        _fail(str(exc))
    rec = res.as_dict()
    if out is not None:
        (out / "dsmc.json").write_text(json.dumps(res.as_dict(distributions=True), indent=2))
        if figures:
            from .dsmc.figures import plot_distributions

            plot_distributions(res, out / "distributions.png")
    if as_json:
        print(json.dumps(rec, indent=None if compact else 2))
    else:
        print(_dsmc_table(rec))
        if out is not None:
            print(f"wrote {out / 'dsmc.json'}" + (f" and {out / 'distributions.png'}" if figures else ""))
    return rec


def cmd_dsmc(a) -> int:
    mix = _mixture_from_args(a)
    opts = {"particles": a.particles, "collisions": a.collisions, "replicas": a.replicas, "seed": a.seed,
            "warmup": a.warmup}
    if a.threads is not None:
        opts["threads"] = a.threads
    for flag, v, ok, allowed in (("--particles", a.particles, a.particles >= 16, "must be >= 16"),
                                 ("--replicas", a.replicas, a.replicas >= 1, "must be >= 1"),
                                 ("--collisions", a.collisions, 0 < a.collisions < 1e13, "must lie in (0, 1e13)"),
                                 ("--seed", a.seed, a.seed >= 0, "must be >= 0"),
                                 ("--warmup", a.warmup, 0 <= a.warmup < 1e6, "must lie in [0, 1e6) collisions per particle"),
                                 ("--threads", a.threads, a.threads is None or a.threads >= 1, "must be >= 1")):
        if not ok:
            _fail(f"{flag} {allowed}, got {v:g}")
    out = _prepare_out(a.out, a.overwrite) if a.out else None
    _dsmc_execute(mix, a.driving, opts, out, a.json, a.compact, progress=a.progress or sys.stderr.isatty())
    return 0


def _add_case_output_flags(p: argparse.ArgumentParser) -> None:
    """--out, --set and --overwrite, shared by the subcommands that run a case file."""
    p.add_argument("--out", default="out", help="output directory")
    p.add_argument("--set", action="extend", nargs="+", default=[], metavar="SECTION.KEY=VALUE",
                   help="override case keys (values parsed as TOML); repeat the flag or list several after one")
    p.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty output directory")


# ---- granhydro dsmc-transport (issue 9 part 2): transport coefficients measured by DSMC ----
def cmd_dsmc_transport(a) -> int:
    """Tracer D, chi, Einstein ratios (--measure tracer), steady USF (usf) or eta* (eta) by DSMC."""
    mix = _mixture_from_args(a)
    for flag, v, ok, allowed in (("--blocks", a.blocks, a.blocks >= 2, ">= 2"),
                                 ("--particles", a.particles, a.particles >= 16, ">= 16"),
                                 ("--tracers", a.tracers, a.tracers >= 1, ">= 1"),
                                 ("--seed", a.seed, a.seed >= 0, ">= 0"),
                                 ("--replicas", a.replicas, a.replicas >= 1, ">= 1")):
        if not ok:
            _fail(f"{flag} must be {allowed}, got {v:g}")
    if a.measure == "eta" and a.driving not in ("free", "gaussian"):
        _fail(f"--driving must be free or gaussian with --measure eta, got {a.driving}")
    try:
        from .dsmc import transport as dt
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        _fail(f"dsmc-transport needs numba ({exc})")
    progress = (a.progress or sys.stderr.isatty()) and not a.quiet
    try:
        if a.measure == "tracer":
            res = dt.tracer_transport(mix, a.driving, n_tracers=a.tracers, n_gas=a.particles, blocks=a.blocks,
                                      measure_mobility=not a.no_mobility, replicas=a.replicas, seed=a.seed,
                                      progress=progress)
            keys = ("temperature_ratio", "D_star", "D_star_green_kubo", "chi_star", "eps_prime", "eps")
        elif a.measure == "usf":
            res = dt.shear_flow(mix, n_particles=a.particles, blocks=a.blocks, replicas=a.replicas, seed=a.seed,
                                progress=progress)
            keys = ("temperature_ratio", "shear_rate_star", "pressure_star", "viscosity_star", "normal_stress_1",
                    "normal_stress_2")
        else:
            res = dt.shear_viscosity(mix, a.driving, n_particles=a.particles, blocks=a.blocks, replicas=a.replicas,
                                     seed=a.seed, progress=progress)
            keys = ("eta_star",)
    except ParameterError as exc:
        _fail(str(exc))
    rec = res.as_dict()
    if a.json:
        print(json.dumps(rec, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)))
        return 0
    print(f"granhydro dsmc-transport --measure {a.measure}  {mix.as_dict()}")
    ref = rec.get("grad") or {}
    for k in keys:
        extra = f"   (Grad {ref[k]:.6g})" if k in ref else ""
        print(f"  {k:20s} {rec[k]:.6g} +- {rec[k + '_error']:.2g}{extra}")
    if "theory" in rec:
        print(f"  theory: {json.dumps(rec['theory'])}")
    return 0



def _settle_case_and_overrides(args: argparse.Namespace) -> None:
    """`--set` takes several values, so a case file written after it lands among them; take it back.

    Anything in `--set` without '=' is the case path when none was given, else a one-line error.
    """
    if not hasattr(args, "set"):
        return
    keep = []
    for item in args.set:
        if "=" in item:
            keep.append(item)
        elif args.case is None:  # every subcommand with --set has a case positional
            args.case = item
        else:
            _fail(f"--set expects section.key=value, got {item!r} (e.g. --set mixture.alpha=0.8 scene.n_cells=128)")
    args.set = keep
    if args.command in ("growth", "convergence") and not args.case:
        _fail(f"granhydro {args.command}: give a case file (granhydro {args.command} CASE.toml ...)")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="granhydro", description="Navier-Stokes hydrodynamics of dilute binary granular mixtures")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    t = sub.add_parser("transport", help="homogeneous state and reduced Navier-Stokes transport coefficients",
                       description="Homogeneous state and reduced Navier-Stokes transport coefficients (review "
                       "Secs. 3 and 8).")
    _add_mixture_flags(t, FIG7_MIXTURE)
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.add_argument("--compact", action="store_true", help="with --json: one line")
    t.set_defaults(func=cmd_transport)
    ds = sub.add_parser("dispersion", help="HCS linear stability: transverse and longitudinal modes s(k) (Sec. 8)",
                        description="Linear stability of the homogeneous cooling state: s(k) of the transverse and "
                        "the four longitudinal modes (review Eqs. 8.20-8.28).")
    _add_mixture_flags(ds, FIG7_MIXTURE)
    ds.add_argument("--k", default="0:2:201", metavar="START:STOP:NUM", help="wavenumber grid (np.linspace)")
    ds.add_argument("--plot", metavar="FILE.png", help="also write Re s(k) as a figure")
    ds.add_argument("--json", action="store_true", help="print one JSON object")
    ds.add_argument("--compact", action="store_true", help="with --json: one line")
    ds.set_defaults(func=cmd_dispersion)
    ei = sub.add_parser("einstein", help="tracer diffusion D*, mobility chi* and Einstein ratios eps, eps' "
                        "(Sec. 6, Figs. 5-6) at Sonine order 1-3",
                        description="Tracer (impurity) diffusion and mobility, j1 = -m1 D grad x1 + chi11 F1 (Eq. 6.1), "
                        "and the Einstein ratios eps' (Eq. 6.2) and eps (Eq. 6.3) in the tracer limit: species 1 is "
                        "the tracer, so --x1 is ignored (x1 -> 0 is taken exactly) and alpha11 plays no role.")
    _add_mixture_flags(ei)
    for act in ei._actions:  # same flags as transport, with tracer-limit meanings and defaults
        if act.dest == "x1":
            act.help = "ignored: species 1 is a tracer (x1 -> 0 is taken exactly)"
        elif act.dest == "driving":
            act.default, act.help = "gaussian", "homogeneous state of the gas (default gaussian, the review's Fig. 5)"
        elif act.dest == "approximation":
            act.default = "sonine"
            act.help = ("reference state: sonine (T1/T2, zeta and the cumulants c1, c2 of Eq. 3.4; default) or "
                        "maxwellian (c_i = 0, hence eps = 1 for the thermostats)")
    ei.add_argument("--order", type=int, choices=(1, 2, 3), default=2,
                    help="Sonine order: number of trial terms f1M V P_k(x) (default 2)")
    ei.add_argument("--gas-cumulant", action="store_true", help="put the gas cumulant c2 into the collision integrals")
    ei.add_argument("--trial-weight", choices=("maxwellian", "reference"), default="maxwellian",
                    help="trial functions f1M V P_k (default) or f1^(0) V P_k (with c1)")
    ei.add_argument("--json", action="store_true", help="print one JSON object")
    ei.add_argument("--compact", action="store_true", help="with --json: one line")
    ei.set_defaults(func=cmd_einstein)
    r = sub.add_parser("run", help="run a case file")
    r.add_argument("case", nargs="?", help="path to a TOML case file")
    r.add_argument("--resume", metavar="DIR", help="continue an interrupted run from the last frame in DIR, with the "
                   "case stored in DIR/run.json; a finished run is left untouched ('nothing to resume', exit 0)")
    _add_case_output_flags(r)
    r.set_defaults(func=cmd_run)
    g = sub.add_parser("growth", help="simulated growth rates of one HCS branch vs the dispersion relation")
    g.add_argument("case", nargs="?", help="path to a TOML case file (scene hcs_1d, mode initial condition)")
    g.add_argument("--k-indices", default="1,2,3,4", metavar="N1,N2,...",
                   help="wavenumber indices n, k = 2 pi n/L (n <= n_cells/8)")
    g.add_argument("--branch", default=None, help="'transverse' or a longitudinal branch 0-3 (default: the case's)")
    _add_case_output_flags(g)
    g.set_defaults(func=cmd_growth)
    c = sub.add_parser("convergence", help="error vs run time and grid spacing over a grid x tolerance ladder")
    c.add_argument("case", nargs="?", help="path to a TOML case file")
    c.add_argument("--grids", default="32,64,128,256", metavar="N1,N2,...", help="cells per side")
    c.add_argument("--tolerances", default=None, metavar="T1,T2,...",
                   help="CFL fractions (fixed-step RK4 solvers) or rtol (scipy); default: case cfl and cfl/4")
    _add_case_output_flags(c)
    c.set_defaults(func=cmd_convergence)
    st = sub.add_parser("stress", help="run the stress cases with each solver; write stress.md and stress.json")
    st.add_argument("--cases", default="cases/stress", metavar="DIR", help="directory of stress case files")
    st.add_argument("--only", default=None, metavar="PATTERN", help="run only cases whose name matches (fnmatch or "
                    "substring; comma-separated)")
    st.add_argument("--quick", action="store_true", help="apply each case's [stress].quick overrides (smaller runs)")
    st.add_argument("--out", default="out/stress", help="output directory")
    st.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty output directory")
    st.set_defaults(func=cmd_stress)
    sw = sub.add_parser("sweep", help="a parameter sweep of any scene on dask.distributed (resumable)")
    sw.add_argument("spec", help="sweep spec (TOML: [sweep] case, combine; [parameters]; [collect] outputs)")
    sw.add_argument("--out", default="out/sweep", help="sweep directory (rerun into it to resume)")
    sw.add_argument("--workers", type=int, default=None, metavar="N", help="local cluster size (default: every core)")
    sw.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="run on an existing dask cluster")
    sw.add_argument("--serial", action="store_true", help="no dask: every point in this process")
    sw.add_argument("--timeout", type=float, default=None, metavar="S", help="per-point timeout (overrides the spec)")
    sw.add_argument("--retry-failed", action="store_true", help="also recompute points whose status is failed")
    sw.add_argument("--connect-timeout", type=float, default=5.0, metavar="S", help="seconds to reach --scheduler")
    sw.add_argument("--no-warm", action="store_true", help="skip the per-worker warm-up (numba kernels)")
    sw.add_argument("--progress", action="store_true", help="progress bar even when stderr is not a terminal")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    sw.add_argument("--dry-run", action="store_true", help="list the points (hash, cached or to compute); run nothing")
    sw.set_defaults(func=cmd_sweep)
    ex = sub.add_parser("export", help="write frames of a box run (RUN_DIR/fields.h5) as an HDF5 state file")
    ex.add_argument("run_dir", metavar="RUN_DIR", help="output directory of an hcs_1d or hcs_2d run")
    ex.add_argument("--out", required=True, metavar="FILE.h5", help="state file to write")
    ex.add_argument("--frame", type=int, default=None, metavar="K", help="stored frame index (default: the last; "
                    "negative counts from the end)")
    ex.add_argument("--all", action="store_true", help="every frame, with a leading frame axis and a tau dataset")
    ex.add_argument("--overwrite", action="store_true", help="replace an existing FILE.h5")
    ex.set_defaults(func=cmd_export)
    dm = sub.add_parser("dsmc", help="DSMC of the homogeneous state (T1/T2, zeta*, c_i) against the kinetic core")
    _add_mixture_flags(dm)
    dm.add_argument("--particles", type=int, default=10_000, help="particles N per replica")
    dm.add_argument("--collisions", type=float, default=1e7, help="measured collisions, summed over replicas")
    dm.add_argument("--replicas", type=int, default=8, help="independent replicas (run in parallel threads)")
    dm.add_argument("--seed", type=int, default=0, help="root seed (replica seeds are spawned from it)")
    dm.add_argument("--warmup", type=float, default=30.0, help="collisions per particle discarded first")
    dm.add_argument("--threads", type=int, default=None, help="worker threads (default: one per core)")
    dm.add_argument("--json", action="store_true", help="print one JSON object")
    dm.add_argument("--compact", action="store_true", help="with --json: one line")
    dm.add_argument("--out", default=None, metavar="DIR", help="write dsmc.json and distributions.png into DIR")
    dm.add_argument("--overwrite", action="store_true", help="allow writing into a non-empty --out directory")
    dm.add_argument("--progress", action="store_true", help="progress bar on stderr even when not a tty")
    dm.set_defaults(func=cmd_dsmc)
    dt_ = sub.add_parser("dsmc-transport", help="DSMC transport: tracer D/chi/Einstein ratios, steady USF, eta*",
                         description="Transport coefficients measured by DSMC on the one engine (granhydro.dsmc): "
                                     "tracer D*, chi*, eps', eps (x1 -> 0 exactly); steady uniform shear flow vs Grad; "
                                     "eta* from weak shear (a* -> 0). Example (2 cores, loaded machine: see "
                                     "docs/guide/dsmc-transport.md): granhydro dsmc-transport --measure usf --dim 2 "
                                     "--alpha 0.9")
    _add_mixture_flags(dt_)
    dt_.add_argument("--measure", choices=("tracer", "usf", "eta"), default="tracer",
                     help="tracer: D, chi, eps (x1 ignored: exact tracer limit); usf: steady USF vs Grad; eta: a*->0 "
                          "(default: %(default)s)")
    dt_.add_argument("--tracers", type=int, default=2000, help="tracer particles (--measure tracer) (default: %(default)s)")
    dt_.add_argument("--particles", type=int, default=2000,
                     help="gas particles (tracer) or mixture particles (default: %(default)s)")
    dt_.add_argument("--blocks", type=int, default=8,
                     help="blocks per replica (errors from their scatter) (default: %(default)s)")
    dt_.add_argument("--replicas", type=int, default=1, help="independent replicas (default: %(default)s)")
    dt_.add_argument("--seed", type=int, default=0, help="root seed (default: %(default)s)")
    dt_.add_argument("--no-mobility", action="store_true", help="tracer: D only (no forced runs)")
    dt_.add_argument("--json", action="store_true", help="print one JSON object")
    dt_.add_argument("--progress", action="store_true", help="progress bar on stderr even when not a tty")
    dt_.add_argument("--quiet", action="store_true", help="no progress bar")
    dt_.set_defaults(func=cmd_dsmc_transport)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        _fail(f"give a command: {', '.join(parser._subparsers._group_actions[0].choices)} (granhydro -h for help)")
    _settle_case_and_overrides(args)
    try:
        return args.func(args)
    except SystemExit as exc:
        if exc.code == 2:  # a refusal leaves nothing behind
            _clean_refused_outputs()
        raise
    except KeyboardInterrupt:
        sys.stderr.write("granhydro: interrupted\n")
        return 130
    except BrokenPipeError:  # e.g. `granhydro transport --json | head`
        sys.stderr.close()
        return 0
    finally:
        _OUTPUTS.clear()


if __name__ == "__main__":
    raise SystemExit(main())
