"""Scene ``column`` with ``scene.model = "dsmc"``: the Boltzmann equation of the same column, beside Navier-Stokes.

Physics and numerics: :mod:`granhydro.dsmc.column` (the model is the one of
:mod:`granhydro.column.steady`: same keys, same units m_2 = 1, T_bottom = 1, length H).  This module
is the glue: case keys -> inputs, the Navier-Stokes BVP of the same case (milliseconds; also the
DSMC's starting profile), the comparison, the segregation verdict from the DSMC profiles, files
and figure.

Case keys: every ``[scene]`` key of the Navier-Stokes column means the same (``particles_per_area``
= 0 sizes a free column from ``cooling_number``, as there); the ``[dsmc]`` table holds the DSMC
numerics (:data:`granhydro.dsmc.column.DEFAULTS`; absent = automatic).  Navier-Stokes-only keys
(``scene.n_cells``, ``[run]``) are ignored, so ``--set scene.model=dsmc`` switches any column case.

Outputs in the run folder: ``profiles.h5`` / ``profiles.csv`` (z, n1, n2, x1, T1, T2, T, p_zz, each
with ``_se``; the BVP profiles in the h5 group ``navier_stokes``), ``summary.json`` (``dsmc``,
``segregation``, ``navier_stokes``, ``warnings``), ``profiles.png`` (DSMC points with error bars over
the Navier-Stokes curves: x1, T, n1 and n2, T1/T2).  Not resumable (a DSMC run is restarted with
the same seed instead); an interrupted run writes summary.json with status "interrupted".
"""

from __future__ import annotations

import csv
import logging
import math
import pathlib
import signal
import sys
import threading

import numpy as np

from ...column.steady import ColumnError, combination_table, cooling_number, solve_column
from ...column.verdict import segregation_verdict
from ...dsmc.column import DEFAULTS as DSMC_DEFAULTS
from ...dsmc.column import Interrupted as DSMCInterrupted
from ...dsmc.column import auto_numerics, run_column_dsmc
from ...kinetic.mixture import ParameterError
from .. import runs

__all__ = ["prepare", "run_column_dsmc_scene", "layer_fractions", "KNUDSEN_WARN", "ROUTE_WARN"]

log = logging.getLogger(__name__)

PROFILE_KEYS = ("z", "n1", "n2", "x1", "T1", "T2", "T", "p")


def layer_fractions(z, n1, n2) -> dict:
    """x1_bottom10, x1_top10 and dz_cm of continuous profiles (trapezoid on a fine grid)."""
    z, n1, n2 = (np.asarray(a, float) for a in (z, n1, n2))
    zz = np.linspace(0.0, 1.0, 2001)
    a, b = np.interp(zz, z, n1), np.interp(zz, z, n2)

    def part(lo, hi):
        s = (zz >= lo - 1e-12) & (zz <= hi + 1e-12)
        return np.trapezoid(a[s], zz[s]) / np.trapezoid(a[s] + b[s], zz[s])

    zc1 = np.trapezoid(zz * a, zz) / np.trapezoid(a, zz)
    zc2 = np.trapezoid(zz * b, zz) / np.trapezoid(b, zz)
    return {"x1_bottom10": float(part(0.0, 0.1)), "x1_top10": float(part(0.9, 1.0)), "dz_cm": float(zc1 - zc2)}


def prepare(case: dict) -> dict:
    """Inputs, Navier-Stokes BVP (or its failure) and the DSMC numerics, before anything is written.

    Raises ParameterError (one line) for inputs the DSMC cannot run (too few particles per cell ...)."""
    from ...cases import mixture_from_section
    sc = case["scene"]
    mix = mixture_from_section(case["mixture"])
    driving = sc.get("driving", "stochastic")
    approximation = sc.get("approximation", "maxwellian")
    ppa = sc.get("particles_per_area", 0.0 if driving == "free" else 10.0)
    ppa_from = "given"
    if float(ppa) == 0.0:
        from ...column.steady import particles_for_cooling_number
        ppa = particles_for_cooling_number(mix, float(sc.get("cooling_number", 8.0)), approximation)
        ppa_from = "cooling_number"
    inputs = {"mixture": mix.as_dict(), "driving": driving, "top": sc.get("top", "fixed"),
              "particles_per_area": float(ppa), "particles_per_area_from": ppa_from,
              "gravity": float(sc.get("gravity", 1.0)), "temperature_ratio": float(sc.get("temperature_ratio", 0.5)),
              "approximation": approximation}
    sig12 = 0.5 * (1.0 + float(mix.size_ratio))
    inputs["depth_K"] = float(ppa) * sig12 ** (mix.dim - 1)
    inputs["cooling_number"] = (cooling_number(mix, float(ppa), approximation) if driving == "free" else None)
    table = sol = None
    ns_error = None
    try:
        table = combination_table(mix, driving, approximation)
        sol = solve_column(mix, driving=driving, particles_per_area=float(ppa), gravity=inputs["gravity"],
                           top=inputs["top"], temperature_ratio=inputs["temperature_ratio"],
                           approximation=approximation, table=table)
    except (ColumnError, ParameterError, RuntimeError) as exc:
        ns_error = str(exc).splitlines()[0]
        log.warning("Navier-Stokes BVP failed: %s", ns_error)
    init = None if sol is None else {k: getattr(sol, k) for k in ("z", "n1", "n2", "T")}
    opts = {**DSMC_DEFAULTS, **case.get("dsmc", {})}
    from ...dsmc.column import barometric_profile
    prof0 = init if init is not None else barometric_profile(mix, inputs["gravity"], inputs["top"],
                                                             inputs["temperature_ratio"])
    num = auto_numerics(mix, float(ppa), prof0, opts)
    if num["cells"] % 10:
        raise ParameterError(f"dsmc.cells must be a multiple of 10, got {num['cells']}")
    per_cell = num["particles"] / num["cells"]
    from ...dsmc.column import MIN_PARTICLES_PER_CELL
    if per_cell < MIN_PARTICLES_PER_CELL:
        raise ParameterError(f"dsmc.particles = {num['particles']} over {num['cells']} cells is {per_cell:.3g} "
                             f"particles per cell: the column is too thin to hold a cell of particles (at least "
                             f"{MIN_PARTICLES_PER_CELL:g} per cell; raise dsmc.particles or lower dsmc.cells)")
    return {"mixture": mix, "inputs": inputs, "bvp": sol, "bvp_error": ns_error, "table": table, "initial": init,
            "options": opts, "numerics": num}


# thresholds of the Navier-Stokes trust warnings (justified in docs/guide/dsmc-column.md from
# benchmarks/dsmc_column_compare.json)
KNUDSEN_WARN = 0.1   # max l/H of the BVP profile (l = 1/(n sigma_12^(d-1)), the scheme's mean free path)
ROUTE_WARN = 0.02    # max relative difference between the time-dependent and the BVP routes


def _navier_stokes_record(prep: dict, prof: dict, seg_dsmc: dict, res_sum: dict) -> dict:
    sol = prep["bvp"]
    if sol is None:
        return {"error": prep["bvp_error"], "verdicts_agree": None}
    mix, inp = prep["mixture"], prep["inputs"]
    v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, mix, driving=inp["driving"],
                            approximation=inp["approximation"], gravity=inp["gravity"], table=prep["table"])
    ref = sol.interpolate(prof["z"])
    dx1 = np.abs(prof["x1"] - ref["x1"])
    dT = np.abs(prof["T"] - ref["T"]) / ref["T"]
    lf = layer_fractions(sol.z, sol.n1, sol.n2)
    T_mid = float(sol.interpolate(np.array([0.5]))["T"][0])
    out = {"segregation": v.summary(), **lf, "T_mid": T_mid,
           "diagnostics": {k: sol.diagnostics.as_dict()[k] for k in ("knudsen", "knudsen_T", "knudsen_n",
                                                                      "height_in_bottom_mfp", "bvp_residual")},
           "distance": {"max_abs_dx1": float(np.max(dx1)), "max_rel_dT": float(np.max(dT)),
                        "max_abs_dx1_over_se": float(np.max(dx1 / np.maximum(prof["x1_se"], 1e-300))),
                        "x1_bottom10": res_sum["x1_bottom10"] - lf["x1_bottom10"],
                        "x1_top10": res_sum["x1_top10"] - lf["x1_top10"], "dz_cm": res_sum["dz_cm"] - lf["dz_cm"],
                        "T_mid_relative": res_sum["T_mid"] / T_mid - 1.0,
                        "note": "DSMC minus Navier-Stokes (BVP) at the DSMC cell centres; max over the column"},
           "verdicts_agree": bool(v.effect == seg_dsmc["effect"]),
           "effect": v.effect, "wall_time_s": sol.diagnostics.wall_time}
    return out


def _navier_stokes_scalars(prep: dict) -> dict | None:
    """x1_bottom10, x1_top10, dz_cm, T_mid of the Navier-Stokes BVP of the case (None without one)."""
    sol = prep["bvp"]
    if sol is None:
        return None
    lf = layer_fractions(sol.z, sol.n1, sol.n2)
    return {**{k: float(lf[k]) for k in ("x1_bottom10", "x1_top10", "dz_cm")},
            "T_mid": float(sol.interpolate(np.array([0.5]))["T"][0])}


PROVISIONAL = "provisional.json"
PROVISIONAL_KEYS = ("x1_bottom10", "x1_top10", "dz_cm", "T_mid")
NAVIER_STOKES_PREVIEW = "navier_stokes.json"  # the prediction the DSMC tests, written before the DSMC starts


def navier_stokes_preview(prep: dict) -> dict:
    """The Navier-Stokes column of the case (its BVP, solved by :func:`prepare` in milliseconds), written
    to ``navier_stokes.json`` before the DSMC kernels compile: the prediction the DSMC run then tests,
    with its profiles, its segregation verdict (Sec. 9 of the review) and the DSMC numerics that will run.
    ``summary.json["navier_stokes"]`` repeats it beside the DSMC result at the end."""
    num = prep["numerics"]
    plan = {k: (float(num[k]) if isinstance(num[k], (float, np.floating)) else num[k])
            for k in ("cells", "dt", "particles", "replicas", "transient") if k in num}
    rec = {"model": "navier_stokes", "preview": True, "dsmc_numerics": plan,
           "note": "Navier-Stokes (steady BVP) of this case, written before the DSMC starts; summary.json, "
                   "written at the end, holds the DSMC result and its distance to these values"}
    sol = prep["bvp"]
    if sol is None:
        return {**rec, "error": prep["bvp_error"]}
    nav = _navier_stokes_scalars(prep)
    rec.update(nav)
    mix, inp = prep["mixture"], prep["inputs"]
    if prep["table"] is not None:
        v = segregation_verdict(sol.z, sol.n1, sol.n2, sol.T, sol.p, mix, driving=inp["driving"],
                                approximation=inp["approximation"], gravity=inp["gravity"], table=prep["table"])
        rec["segregation"] = _jsonable(v.summary())
    rec["knudsen"] = float(sol.diagnostics.as_dict()["knudsen"])
    rec["profiles"] = {k: np.asarray(getattr(sol, k), float).tolist() for k in ("z", "n1", "n2", "x1", "T")}
    return rec


def navier_stokes_preview_line(rec: dict) -> str:
    """One console line of :func:`navier_stokes_preview`."""
    if rec.get("error"):
        return f"Navier-Stokes: no steady column for this case ({rec['error']}); the DSMC follows"
    vals = ", ".join(f"{k} = {rec[k]:.4g}" for k in PROVISIONAL_KEYS)
    eff = rec.get("segregation", {}).get("effect")
    num = rec["dsmc_numerics"]
    return (f"Navier-Stokes (BVP) of this case: {vals}" + (f", verdict {eff}" if eff else "")
            + f", Kn = {rec['knudsen']:.3g}; the DSMC of the same column follows ({num.get('cells')} cells, "
            f"{num.get('particles')} particles x {num.get('replicas')} replicas; provisional estimates after its first blocks)")


def provisional_record(res, nav: dict | None = None) -> dict:
    """The scalar estimates and SEs of a provisional DSMC column result (the blocks done so far), with
    the Navier-Stokes values of the same case beside them when its BVP was solved (``nav``)."""
    s = res.summary
    rec = {"provisional": True, "blocks_per_replica": int(s["numerics"]["blocks_per_replica"]),
           "blocks_max_per_replica": int(s["numerics"].get("blocks_max_per_replica", 0)),
           "block_time_diffusion_times": float(s["numerics"]["block_time"] / s["numerics"]["diffusion_time_estimate"]),
           "adaptive_sampling": bool(s["numerics"]["adaptive_sampling"]),
           "replicas": int(s["numerics"]["replicas"]), "collisions_so_far": int(s["collisions"]),
           "wall_time_s": float(s["wall_time_s"])}
    for k in PROVISIONAL_KEYS:
        rec[k], rec[f"{k}_se"] = float(s[k]), float(s[f"{k}_se"])
    if nav:
        rec["navier_stokes"] = {k: nav[k] for k in PROVISIONAL_KEYS if k in nav}
    rec["note"] = ("provisional: the sampling blocks done so far (SE over those blocks); summary.json, written "
                   "at the end, is the result")
    return rec


def provisional_line(rec: dict) -> str:
    """One console line of :func:`provisional_record`."""
    vals = ", ".join(f"{k} = {rec[k]:.4g} +- {rec[k + '_se']:.1g}" for k in PROVISIONAL_KEYS)
    return (f"provisional ({rec['blocks_per_replica']} block(s) x {rec['replicas']} replicas, "
            f"{rec['wall_time_s']:.0f} s): {vals}; the run goes on")


def pace_line(first: dict, now: dict, max_wall: float = 0.0) -> str | None:
    """One console line of the run's pace between two provisional records: wall seconds per block round
    and the most the run can still take (to the sampling cap, or ``dsmc.max_wall``); None if the records
    do not allow it (the same round, or no cap known)."""
    rounds = now["blocks_per_replica"] - first["blocks_per_replica"]
    if rounds <= 0 or now["blocks_max_per_replica"] <= 0:
        return None
    per_round = (now["wall_time_s"] - first["wall_time_s"]) / rounds
    left = max(0, now["blocks_max_per_replica"] - now["blocks_per_replica"])
    most = per_round * left
    if max_wall > 0:
        most = min(most, max(0.0, max_wall - now["wall_time_s"]))
    cap = now["blocks_max_per_replica"] * now["block_time_diffusion_times"]
    head = (f"pace: {per_round:.3g} s per block round ({now['block_time_diffusion_times']:.3g} diffusion times x "
            f"{now['replicas']} replicas); ")
    if not now.get("adaptive_sampling", True):
        return head + f"about {most / 60:.2g} min more, to the end of the sampling ({cap:.3g} diffusion times)"
    return (head + f"at most {most / 60:.2g} min more, to the cap of {cap:.3g} diffusion times"
            + (" or dsmc.max_wall" if max_wall > 0 else "") + "; the run stops sooner once its SE targets are met")


def run_column_dsmc_scene(case: dict, out=None, *, figures: bool = True, progress: bool | None = None,
                          prepared: dict | None = None, report=None):
    """Run the DSMC column of ``case`` (validated dict) and write its files into ``out`` (if given).

    After every block round the estimates so far (:func:`provisional_record`) go to
    ``out/provisional.json``; the first is also passed to ``report`` (one line; ``granhydro run``
    prints it), so a first result with SEs arrives long before the run ends.
    Returns (summary, profiles, bvp solution or None)."""
    prep = prepared or prepare(case)
    out = None if out is None else pathlib.Path(out)
    if progress is None:
        progress = sys.stderr.isatty()
    mix, inp = prep["mixture"], prep["inputs"]
    stop = threading.Event()
    old = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, lambda *_: stop.set())
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        runs.start_record(out, case)
    nav = _navier_stokes_scalars(prep)
    early = navier_stokes_preview(prep)
    if out is not None:
        runs.write_json_atomic(out / NAVIER_STOKES_PREVIEW, early)
    if report is not None:
        report(navier_stokes_preview_line(early) + (f" -> {out / NAVIER_STOKES_PREVIEW}" if out is not None else ""))
    shown = []

    def on_block(res_so_far) -> None:
        rec = provisional_record(res_so_far, nav)
        if not all(math.isfinite(rec[k + "_se"]) for k in PROVISIONAL_KEYS):
            return  # one block of one replica has no SE yet: the first estimate waits for the second block
        if out is not None:
            runs.write_json_atomic(out / PROVISIONAL, rec)
        if report is not None and not shown:
            shown.append(rec)
            report(provisional_line(rec) + (f" -> {out / PROVISIONAL}" if out is not None else ""))
        elif report is not None and len(shown) == 1 and rec["blocks_per_replica"] >= shown[0]["blocks_per_replica"] + 2:
            line = pace_line(shown[0], rec, float(prep["options"].get("max_wall") or 0.0))
            if line is not None:
                shown.append(rec)
                report(line)

    try:
        res = run_column_dsmc(mix, driving=inp["driving"], particles_per_area=inp["particles_per_area"],
                              gravity=inp["gravity"], top=inp["top"], temperature_ratio=inp["temperature_ratio"],
                              initial=prep["initial"], options=prep["options"], progress=progress, stop=stop,
                              on_block=on_block)
    except DSMCInterrupted as exc:
        message = f"{exc}; DSMC runs are not resumable: rerun (the same dsmc.seed gives the same run)"
        if out is not None:
            runs.write_json_atomic(out / "summary.json", {"scene": "column", "model": "dsmc", "status": "interrupted",
                                                          "message": message})
            runs.finish_record(out, case, "interrupted", message)
        raise runs.Interrupted(message) from None
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
    s = res.summary
    prof = res.profiles
    coarse = res.blocks["coarse"]
    # segregation verdict from the DSMC profiles (coarse bins; "none" below 3 SE of x1_top - x1_bottom)
    se_dx = math.sqrt(coarse["x1_se"][0] ** 2 + coarse["x1_se"][-1] ** 2)
    xbar = float(mix.x_1)
    thr = max(3.0 * se_dx / (xbar * (1 - xbar)), 1e-6)
    seg = segregation_verdict(coarse["z"], coarse["n1"], coarse["n2"], coarse["T"], coarse["p"], mix,
                              driving=inp["driving"], approximation=inp["approximation"], gravity=inp["gravity"],
                              threshold=thr, table=prep["table"]) if prep["table"] is not None else None
    seg_sum = seg.summary() if seg is not None else None
    ns = _navier_stokes_record(prep, prof, seg_sum or {"effect": None}, s)
    warnings = []
    if not s["steady"]["steady"]:
        warnings.append("DSMC profiles drift over the sampling window (no steady state reached or none exists): "
                        + ", ".join(f"{k} changes {t['change_over_sampling']:.3g} +- {t['change_se']:.2g}"
                                    for k, t in s["steady"]["trend"].items() if t["change_se"] is not None))
    num = s["numerics"]
    if num["min_mean_free_path_over_dz"] < 1.0:
        warnings.append(f"cells do not resolve the mean free path where the gas is densest (lambda/dz = "
                        f"{num['min_mean_free_path_over_dz']:.3g} < 1): raise dsmc.cells")
    bias = num["particle_count_bias_estimate"]
    target = {"T_mid": num["target_se"]["T_mid"], "x1_top10": num["target_se"]["x1_bottom10/x1_top10"]}
    worst = max(target, key=lambda k: abs(bias[k]) / target[k])
    if abs(bias[worst]) > target[worst]:
        warnings.append(f"at {num['particles_per_cell']:.3g} particles per cell the particle-count bias may reach "
                        f"{100 * bias[worst]:+.2g} % on {worst} (the bundled case's 1/N fit), more than its "
                        f"{100 * target[worst]:.2g} % SE target: raise dsmc.particles_per_cell to converge it")
    if num["adaptive_sampling"] and not num["target_se_reached"]:
        warnings.append("target standard errors not reached within dsmc.max_sampling")
    if ns.get("error"):
        warnings.append(f"no Navier-Stokes steady column for this case: {ns['error']}")
    elif ns["diagnostics"]["knudsen"] > KNUDSEN_WARN:
        warnings.append(f"Navier-Stokes Knudsen number max l/H = {ns['diagnostics']['knudsen']:.3g} > {KNUDSEN_WARN:g}")
    summary = {
        "scene": "column", "model": "dsmc", "status": "ok", "message": "; ".join(warnings),
        "inputs": inp,
        "units": "m_2 = 1, T_bottom = 1, length H, time H/(T_bottom/m_2)^(1/2); n_i in N/H (int (n1 + n2) dz = 1)",
        "dsmc": s,
        "segregation": seg_sum,
        "segregation_details": None if seg is None else {
            "Lambda_12_mid": seg.Lambda_12_mid, "g_star_mid": seg.g_star_mid, "regime": seg.regime,
            "threshold": seg.threshold, "profile_bins": int(coarse["z"].size),
            "note": "verdict on the DSMC profiles rebinned to the coarse bins; 'none' below 3 SE of x1_top - x1_bottom"},
        "navier_stokes": ns,
        "warnings": warnings,
    }
    summary = _jsonable(summary)
    if out is not None:
        _write(out, prof, summary, prep["bvp"])
        if figures:
            _figure(out, prof, prep["bvp"], summary)
        runs.finish_record(out, case, summary["status"], "; ".join(warnings))
    return summary, prof, prep["bvp"]


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _write(out: pathlib.Path, prof: dict, summary: dict, sol) -> None:
    import h5py
    with h5py.File(out / "profiles.h5", "w") as f:
        for k in PROFILE_KEYS:
            f[k] = prof[k]
            if k != "z":
                f[k + "_se"] = prof[k + "_se"]
        f.attrs["units"] = summary["units"]
        f.attrs["note"] = "DSMC cell averages at the cell centres z; p is p_zz; _se standard errors (blocks)"
        if sol is not None:
            g = f.create_group("navier_stokes")
            for k in ("z", "n1", "n2", "x1", "T", "p"):
                g[k] = getattr(sol, k)
    cols = ["z"] + [c for k in PROFILE_KEYS[1:] for c in (k, k + "_se")]
    with open(out / "profiles.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row in zip(*(prof[c] for c in cols)):
            w.writerow([f"{v:.10g}" for v in row])
    runs.write_json_atomic(out / "summary.json", summary)


def _figure(out: pathlib.Path, prof: dict, sol, summary: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    z = prof["z"]
    every = max(1, z.size // 60)
    sl = slice(None, None, every)
    fig, axs = plt.subplots(1, 4, figsize=(15, 4.4), sharey=True)
    panels = ((("x1",), "x1 = n1/(n1 + n2)"), (("T",), "T / T_bottom"), (("n1", "n2"), "n_i / (N/H)"),
              (("T1/T2",), "T1/T2"))
    for ax, (keys, label) in zip(axs, panels):
        for k in keys:
            if k == "T1/T2":
                with np.errstate(invalid="ignore", divide="ignore"):  # empty top cells of a heavy species
                    val = prof["T1"] / prof["T2"]
                    err = val * np.hypot(prof["T1_se"] / prof["T1"], prof["T2_se"] / prof["T2"])
            else:
                val, err = prof[k], prof[k + "_se"]
            ax.errorbar(val[sl], z[sl], xerr=err[sl], fmt="o", ms=2.5, lw=0.8, label=f"{k} DSMC (+-1 SE)")
            if sol is not None:
                if k == "T1/T2":
                    continue  # the column's Navier-Stokes route has one temperature
                ax.plot(getattr(sol, k), sol.z, "-", lw=1.2, label=f"{k} Navier-Stokes (BVP)")
        ax.set_xlabel(label)
        ax.legend(fontsize=7, loc="best")
    axs[0].set_ylabel("z / H")
    d = summary["dsmc"]
    inp = summary["inputs"]
    fig.suptitle(f"column, {inp['driving']} driving, {inp['top']} top, K = {inp['depth_K']:.3g}: DSMC "
                 f"x1_bottom10 = {d['x1_bottom10']:.4f} +- {d['x1_bottom10_se']:.1g}, T_mid = {d['T_mid']:.4f} "
                 f"+- {d['T_mid_se']:.1g}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "profiles.png", dpi=110)
    plt.close(fig)
