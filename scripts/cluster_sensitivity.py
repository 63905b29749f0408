"""How much each term of the 2D box equations moves the density collapse (issue 14, the equation audit).

Runs ``cases/hcs_2d_collapse.toml`` from a stored tau = 40 state (``--state``, e.g. a frame of the 256^2
central run exported with ``granhydro export``) at ``--n-cells`` with the coefficient table of the box
modified in one way per variant, and records the peak density n_max(tau) and the smooth diagnostics
(rms |w|, rms vorticity, mean T) against the unmodified run.  Every modification is a change of the
reduced coefficients as functions of x_1 (the rows of :mod:`granhydro.hydro.tables`), so the one
compiled kernel serves all variants:

* ``L0``, ``L2``: L* (the pressure-gradient heat-flux coefficient, Eq. 4.5) times 0 or 2;
* ``Ddp0``, ``Ddp_flip``: D''* (Dufour, Eq. 4.5) times 0 or -1;
* ``lam1.1``: lambda* times 1.1; ``eta1.1``: eta* times 1.1;
* ``enthalpy``: the heat flux with an extra enthalpy flux (d+2)/2 T sum_i j_i/m_i, i.e. a heat flux
  J_q + (d+2)/2 T (J_1 + J_2) in place of the review's q (Eq. 2.13; Sec. 7 writes J_q = q - that term):
  in scaled rows D''* += c D*, L* += c D_p*, lambda* += c D'*, c = (d+2)/2 (m_2 - m_1)/X;
* ``frozen``: every coefficient (zeta* too) at the HCS composition x_1H, no local-composition dependence.

    nice -n 10 python scripts/cluster_sensitivity.py --state /tmp/cs/s256_t40.h5 --work /tmp/sens \\
        --variants base,L0,L2,Ddp0,enthalpy,frozen --out benchmarks/cluster_sensitivity.json

``--summarise SECTION/NAME=DIR,...`` records finished runs (no run is made), e.g. the noise realisations
(``noise_realisations``) and the scheme experiments (``discretization_experiments``) of the guide, with
their peak-n errors against the 512^2 reference history of benchmarks/cluster_collapse.json.

Writes the JSON (per variant: n_max at tau = 48 ... 53, the tau where n_max first reaches 8 and 12, the
max relative change of the smooth diagnostics up to tau = 51, stop status).  The CLI runs in-process
after the table hook is set; nothing in the package is changed.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
CASE = ROOT / "cases" / "hcs_2d_collapse.toml"
TAUS = (44.0, 48.0, 49.0, 50.0, 51.0, 51.5, 52.0, 52.5, 53.0)
ROWS = {"zeta": 0, "D": 1, "D_p": 2, "D_prime": 3, "eta": 4, "D_dprime": 5, "L": 6, "lambda": 7}


def _modified(table, mix, variant: str):
    """The CoefficientTable with the variant's change (module docstring)."""
    from dataclasses import replace

    from granhydro.hydro.tables import CoefficientTable  # noqa: F401
    from scipy.interpolate import CubicSpline

    x = table.x_1_grid
    vals = table.values.copy()
    m1, m2, d = float(mix.mu_12), float(mix.mu_21), float(mix.dim)
    if variant == "base":
        return table
    if variant in ("L0", "L2"):
        vals[ROWS["L"]] *= 0.0 if variant == "L0" else 2.0
    elif variant in ("Ddp0", "Ddp_flip"):
        vals[ROWS["D_dprime"]] *= 0.0 if variant == "Ddp0" else -1.0
    elif variant == "lam1.1":
        vals[ROWS["lambda"]] *= 1.1
    elif variant == "eta1.1":
        vals[ROWS["eta"]] *= 1.1
    elif variant == "enthalpy":
        X = m1 * x + m2 * (1.0 - x)
        c = 0.5 * (d + 2.0) * (m2 - m1) / X
        vals[ROWS["D_dprime"]] += c * vals[ROWS["D"]]
        vals[ROWS["L"]] += c * vals[ROWS["D_p"]]
        vals[ROWS["lambda"]] += c * vals[ROWS["D_prime"]]
    elif variant == "frozen":
        x1H = float(mix.x_1)
        at = np.array([np.interp(x1H, x, v) for v in vals])
        vals = np.repeat(at[:, None], x.size, axis=1)
    else:
        raise SystemExit(f"unknown variant {variant!r}")
    coefs = np.ascontiguousarray(CubicSpline(x, vals, axis=1, bc_type="not-a-knot").c.transpose(2, 0, 1))
    return replace(table, coefficients=coefs, values=vals)


def run_variant(variant: str, state: str, n_cells: int, out_dir: pathlib.Path, flux: str, extra: list) -> dict:
    from granhydro import cli
    from granhydro.hydro import boxes

    original = boxes._box_table

    def hooked(mix, approximation):
        return _modified(original(mix, approximation), mix, variant)

    boxes._box_table = hooked
    try:
        t0 = time.perf_counter()
        argv = ["run", str(CASE), "--out", str(out_dir), "--overwrite",
                "--set", f"scene.n_cells={n_cells}", "--set", f'initial.path="{state}"',
                "--set", f'scene.flux="{flux}"', "--set", "output.figures=false", *sum((["--set", e] for e in extra), [])]
        code = cli.main(argv)
        wall = time.perf_counter() - t0
    finally:
        boxes._box_table = original
    s = json.loads((out_dir / "summary.json").read_text())
    return {"exit": code, "wall_s": wall, "summary": s}


def summarise(s: dict, base: dict | None) -> dict:
    h = s["history"]
    t, n = np.array(h["tau"]), np.array(h["n_max"])

    def at(tt):
        return float(np.interp(tt, t, n)) if t[0] <= tt <= t[-1] else None

    def first(level):
        i = np.flatnonzero(n >= level)
        return None if i.size == 0 else float(np.interp(level, n[i[0] - 1:i[0] + 1], t[i[0] - 1:i[0] + 1]))

    out = {"status": s["status"], "t_reached": s["t_reached"], "steps": s["run"]["steps"],
           "stepping_time_s": s["stepping_time_s"], "n_max_at": {str(tt): at(tt) for tt in TAUS},
           "tau_n_max_8": first(8.0), "tau_n_max_12": first(12.0)}
    if base is not None:
        hb = base["history"]
        tb = np.array(hb["tau"])
        keep = (t <= 51.0) & (t >= tb[0]) & (t <= tb[-1])
        out["smooth_change_to_51"] = {k: float(np.max(np.abs(np.array(h[k])[keep] / np.interp(t[keep], tb, np.array(hb[k])) - 1.0)))
                                      for k in ("w_rms", "vorticity_rms", "T_mean")}
    return out


def reference_errors(s: dict) -> dict:
    """Max |relative error| of n_max against the 512^2 reference history of benchmarks/cluster_collapse.json
    (log-linear interpolation) over tau <= 48, 48-51, 48-52."""
    ref = json.loads((ROOT / "benchmarks" / "cluster_collapse.json").read_text())["reference_history"]
    tr, lr = np.array(ref["tau"]), np.log(np.array(ref["n_max"]))
    t, v = np.array(s["history"]["tau"]), np.array(s["history"]["n_max"])
    out = {}
    for name, (a, b) in {"tau<=48": (0.0, 48.0), "48-51": (48.0, 51.0), "48-52": (48.0, 52.0)}.items():
        m = (t >= a) & (t <= b) & (t <= tr[-1])
        out[name] = float(np.max(np.abs(v[m] / np.exp(np.interp(t[m], tr, lr)) - 1.0))) if m.any() else None
    return out


def _load_run(d: str) -> tuple[dict, dict]:
    """(summary.json, the run's initial section from run.json) of a finished run directory."""
    d = pathlib.Path(d)
    return json.loads((d / "summary.json").read_text()), json.loads((d / "run.json").read_text())["case"].get("initial")


def _run_row(d: str) -> dict:
    s, initial = _load_run(d)
    row = summarise(s, None)
    row.update(initial=initial, rejected_steps=s["run"].get("rejected_steps"), n_max_error_vs_reference=reference_errors(s))
    return row


def _pair_row(coarse_dir: str, fine_dir: str) -> dict:
    """Peak n of a coarse run relative to a finer run of the same state at tau = 46 ... 52."""
    (coarse, initial), (fine, _) = _load_run(coarse_dir), _load_run(fine_dir)
    tf, lf = np.array(fine["history"]["tau"]), np.log(np.array(fine["history"]["n_max"]))
    tc, vc = np.array(coarse["history"]["tau"]), np.array(coarse["history"]["n_max"])
    rel = {str(tt): float(np.interp(tt, tc, vc) / np.exp(np.interp(tt, tf, lf)) - 1.0)
           for tt in (46.0, 48.0, 49.0, 50.0, 51.0, 52.0) if tc[0] <= tt <= tc[-1] and tf[0] <= tt <= tf[-1]}
    return {"coarse_n_cells": coarse["grid"]["n_cells"][0], "fine_n_cells": fine["grid"]["n_cells"][0],
            "coarse_stop": [coarse["status"], coarse["t_reached"]], "fine_stop": [fine["status"], fine["t_reached"]],
            "initial": initial, "n_max_coarse_over_fine_minus_1": rel}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--state", required=True)
    ap.add_argument("--work", default="/tmp/sens")
    ap.add_argument("--n-cells", type=int, default=128)
    ap.add_argument("--flux", default="weno5z")
    ap.add_argument("--variants", default="base,L0,L2,Ddp0,Ddp_flip,enthalpy,frozen,lam1.1,eta1.1")
    ap.add_argument("--set", action="append", default=[], help="extra case overrides")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "cluster_sensitivity.json"))
    ap.add_argument("--summarise", default=None, help="comma-separated SECTION/NAME=DIR: record finished runs "
                    "(no run is made) under result[SECTION][NAME], e.g. noise realisations or other schemes")
    ap.add_argument("--pair", default=None, help="comma-separated SECTION/NAME=COARSE_DIR:FINE_DIR: peak n of a "
                    "coarse run relative to a finer run of the same state at tau = 46 ... 52 (no run is made)")
    a = ap.parse_args()
    if a.pair or a.summarise:  # record finished runs, no run is made
        out = pathlib.Path(a.out)
        result = json.loads(out.read_text()) if out.exists() else {}
        for item, kind in [(i, "pair") for i in (a.pair or "").split(",") if i] + \
                [(i, "run") for i in (a.summarise or "").split(",") if i]:
            key, dirs = item.split("=", 1)
            section, name = key.split("/", 1)
            result.setdefault(section, {})[name] = _pair_row(*dirs.split(":")) if kind == "pair" else _run_row(dirs)
        out.write_text(json.dumps(result, indent=1))
        return
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    out = pathlib.Path(a.out)
    result = json.loads(out.read_text()) if out.exists() else {}
    result.update({"case": "cases/hcs_2d_collapse.toml", "state": a.state, "n_cells": a.n_cells, "flux": a.flux,
                   "note": "each variant changes one term of the equations (scripts/cluster_sensitivity.py); "
                           "n_max in units of n_H; smooth_change_to_51 = max |relative change| of rms |w|, rms "
                           "vorticity and mean T against 'base' up to tau = 51",
                   "load_average": os.getloadavg()})
    result.setdefault("variants", {})
    base = None
    for v in a.variants.split(","):
        d = work / f"{v}_{a.n_cells}"
        r = run_variant(v, a.state, a.n_cells, d, a.flux, a.set)
        if v == "base":
            base = r["summary"]
        elif base is None and (work / f"base_{a.n_cells}" / "summary.json").exists():
            base = json.loads((work / f"base_{a.n_cells}" / "summary.json").read_text())
        result["variants"][v] = summarise(r["summary"], None if v == "base" else base)
        out.write_text(json.dumps(result, indent=1))
        print(v, json.dumps(result["variants"][v]["n_max_at"]), flush=True)


if __name__ == "__main__":
    main()
