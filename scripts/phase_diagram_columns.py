"""BNE/RBNE phase diagram from simulated columns over the theory's theta = 1 line (review Fig. 8 setting).

Setting: spheres (d = 3), equal total volumes of the two species, x2/x1 = (sigma1/sigma2)^3, common
alpha = 0.78, stochastic driving (theta = m2 T1/(m1 T2), Eq. 9.10; D' = 0 so the theory says BNE
iff theta > 1).  Each grid point (size ratio, mass ratio) is a time-dependent column run
(granhydro.hydro.scenes.column, 24 cells, BVP skipped) in a pool of 2 workers; results are cached as
JSON under --cache (default out/phase_cache), keyed by a hash of the case, so reruns are cheap.
The same-material line m1/m2 = (sigma1/sigma2)^3 is drawn too.

Expected run time: ~30-60 s cold for the default 5 x 6 grid on 2 cores, < 2 s cached.
Usage: python scripts/phase_diagram_columns.py [--out DIR] [--cache DIR] [--alpha 0.78] [--sizes 1.25,1.5,...]
       [--x1 0.3]   (a fixed composition instead of equal volumes: Fig. 9/10-like sweeps)
       --fig8       (the review's Fig. 8 plane: sigma1/sigma2 up to 14, through the crossover, vs alpha)
       --driving free  (bottom-heated free-cooling columns, sized by the cooling number P = 8, gravity 0.5:
                    the theory is then the sign of Lambda_12 with the local g*, Eqs. 9.5-9.6, per point;
                    the driven theta = 1 line is drawn for reference only)
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import multiprocessing as mp
import pathlib

import numpy as np
from scipy.optimize import brentq

BASE = {"scene": {"kind": "column", "driving": "stochastic", "top": "fixed", "particles_per_area": 10.0,
                  "gravity": 1.0, "temperature_ratio": 0.5, "n_cells": 32},
        "run": {"steady_tol": 1e-8, "rtol": 1e-7, "atol": 1e-10}}


FREE_SCENE = {"driving": "free", "particles_per_area": 0.0, "cooling_number": 8.0, "gravity": 0.5}


def point_case(size_ratio: float, mass_ratio: float, alpha: float, x1: float | None = None,
               driving: str = "stochastic") -> dict:
    if x1 is None:
        x1 = 1.0 / (1.0 + size_ratio**3)  # equal total volumes: x2/x1 = (sigma1/sigma2)^3
    case = {"mixture": {"dim": 3, "mass_ratio": mass_ratio, "size_ratio": size_ratio, "alpha": alpha, "x1": x1},
            **copy.deepcopy(BASE)}
    if driving == "free":
        case["scene"].update(FREE_SCENE)
    return case


def case_key(case: dict) -> str:
    return hashlib.sha256(json.dumps(case, sort_keys=True).encode()).hexdigest()[:16]


def run_point(args) -> dict:
    case, cache = args
    path = pathlib.Path(cache) / f"{case_key(case)}.json"
    if path.is_file():
        return json.loads(path.read_text())
    from granhydro.cases import validate
    from granhydro.hydro.scenes.column import run_column
    try:
        r = run_column(validate(copy.deepcopy(case)), None, figures=False, bvp=False).summary
    except (ArithmeticError, ValueError) as exc:  # no steady column / theory breakdown: record, do not abort
        rec = {"case": case, "segregation": {"effect": "failed", "theory_effect": None, "theta": {"mid": None}},
               "steady": False, "criterion": None, "knudsen": None, "message": str(exc)}
        path.write_text(json.dumps(rec, indent=1))
        return rec
    rec = {"case": case, "segregation": r["segregation"], "steady": r["steady_state"]["reached"],
           "criterion": r["steady_state"]["value"], "knudsen": r["knudsen"]["knudsen"]}
    path.write_text(json.dumps(rec, indent=1))
    return rec


def theta_one_mass_ratio(size_ratio: float, alpha: float, x1: float | None = None) -> float | None:
    """m1/m2 on the theory's theta = 1 line at the column-mean composition (driven theory, Eq. 9.10)."""
    from granhydro.kinetic import Mixture, transport_coefficients
    if x1 is None:
        x1 = 1.0 / (1.0 + size_ratio**3)

    def f(log_mu):
        m = Mixture.create(3, mass_ratio=float(np.exp(log_mu)), size_ratio=size_ratio, alpha=alpha, x_1=x1)
        return float(transport_coefficients(m, "stochastic", "maxwellian").state.theta_bne) - 1.0
    try:
        return float(np.exp(brentq(f, np.log(0.05), np.log(200.0), xtol=1e-8)))
    except ValueError:
        return None


def theta_one_alpha(size_ratio: float) -> float | None:
    """alpha on the theory's theta = 1 line for the same-material, equal-volume mixture (Fig. 8)."""
    from granhydro.kinetic import Mixture, transport_coefficients

    def f(alpha):
        m = Mixture.create(3, mass_ratio=size_ratio**3, size_ratio=size_ratio, alpha=alpha,
                           x_1=1.0 / (1.0 + size_ratio**3))
        return float(transport_coefficients(m, "stochastic", "maxwellian", on_invalid="ignore").state.theta_bne) - 1.0
    try:
        return float(brentq(f, 0.05, 0.9999, xtol=1e-8))
    except ValueError:
        return None


def _points(recs: list[dict], y_key: str) -> list[dict]:
    """One record per simulated column: its coordinates, simulated and theory verdicts, diagnostics."""
    return [{"size_ratio": r["case"]["mixture"]["size_ratio"], y_key: r["case"]["mixture"][y_key],
             "effect": r["segregation"]["effect"], "theory_effect": r["segregation"]["theory_effect"],
             "theta_mid": r["segregation"]["theta"]["mid"], "steady": r["steady"], "knudsen": r["knudsen"]}
            for r in recs]


def _agreement(points: list[dict]) -> str:
    ran = [p for p in points if p["effect"] != "failed"]
    failed = len(points) - len(ran)
    agree = sum(p["effect"] == p["theory_effect"] for p in ran)
    return f"{agree}/{len(ran)}" + (f", {failed} without steady state" if failed else "")


def _plot_plane(points: list[dict], y_key: str, line, title: str, path: pathlib.Path, *, ylabel: str,
                xlog: bool = False, ylog: bool = False, extra=None, line_label: str = "theory theta = 1") -> None:
    """Simulated BNE/RBNE/none (and failed) markers over the theory's theta = 1 line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    lw = [(x, y) for x, y in line if y is not None]
    if lw:
        ax.plot(*zip(*lw), "k-", label=line_label)
    if extra is not None:
        extra(ax)
    for eff, mk, col in (("BNE", "^", "tab:blue"), ("RBNE", "v", "tab:red"), ("none", "o", "gray"),
                         ("failed", "x", "k")):
        sel = [p for p in points if p["effect"] == eff]
        if sel:
            ax.scatter([p["size_ratio"] for p in sel], [p[y_key] for p in sel], marker=mk, c=col,
                       label=f"simulated {eff}")
    bad = [p for p in points if p["effect"] != "failed" and p["effect"] != p["theory_effect"]]
    if bad:
        ax.scatter([p["size_ratio"] for p in bad], [p[y_key] for p in bad], s=120, facecolors="none",
                   edgecolors="k", label="disagrees with theory")
    if xlog:
        ax.set_xscale("log")
    if ylog:
        ax.set_yscale("log")
    ax.set_xlabel("sigma1/sigma2")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig8(a, cache: pathlib.Path, out: pathlib.Path) -> None:
    """Review Fig. 8 plane: simulated verdicts on (sigma1/sigma2, alpha), same material, equal volumes."""
    sizes = [float(v) for v in a.fig8_sizes.split(",")]
    alphas = [float(v) for v in a.fig8_alphas.split(",")]
    jobs = [(point_case(w, w**3, al), str(cache)) for w in sizes for al in alphas]
    with mp.get_context("spawn").Pool(a.workers) as pool:
        recs = pool.map(run_point, jobs)
    ws = np.geomspace(min(sizes), max(sizes), 41)
    line = [theta_one_alpha(w) for w in ws]
    points = _points(recs, "alpha")
    agreement = _agreement(points)
    summary = {"setting": "Fig. 8: same material m1/m2 = (s1/s2)^3, equal volumes x2/x1 = (s1/s2)^3",
               "points": points, "agreement": agreement, "theta_one_line": {"size_ratio": ws.tolist(), "alpha": line}}
    (out / "phase_diagram_fig8.json").write_text(json.dumps(summary, indent=1))
    _plot_plane(points, "alpha", zip(ws, line), f"Fig. 8 setting, driven columns: {agreement} agree with theory",
                out / "phase_diagram_fig8.png", ylabel="alpha", xlog=True)
    print(f"Fig. 8 plane: {agreement} simulated verdicts agree with theory; wrote {out / 'phase_diagram_fig8.png'}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/phase_diagram")
    ap.add_argument("--cache", default="out/phase_cache")
    ap.add_argument("--alpha", type=float, default=0.78)
    ap.add_argument("--sizes", default="1.25,1.5,2,2.5,3")
    ap.add_argument("--masses", default="0.5,1,2,4,8,16,32")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--x1", type=float, default=None,
                    help="fixed column-mean x1 (Fig. 9/10-like sweeps, e.g. --alpha 0.7 --x1 0.3); "
                         "default: equal total volumes (Fig. 8)")
    ap.add_argument("--fig8", action="store_true",
                    help="the review's Fig. 8 plane instead: (sigma1/sigma2, alpha) on the same-material line, "
                         "size ratio through the crossover")
    ap.add_argument("--fig8-sizes", default="2,4,6,8,10,12,14")
    ap.add_argument("--fig8-alphas", default="0.6,0.7,0.78,0.9")
    ap.add_argument("--driving", choices=("stochastic", "free"), default="stochastic",
                    help="column driving of the (sigma1/sigma2, m1/m2) sweep (default: stochastic)")
    a = ap.parse_args()
    out, cache = pathlib.Path(a.out), pathlib.Path(a.cache)
    out.mkdir(parents=True, exist_ok=True)
    cache.mkdir(parents=True, exist_ok=True)
    if a.fig8:
        fig8(a, cache, out)
        return
    sizes = [float(v) for v in a.sizes.split(",")]
    masses = [float(v) for v in a.masses.split(",")]
    jobs = [(point_case(w, mu, a.alpha, a.x1, a.driving), str(cache)) for w in sizes for mu in masses]
    with mp.get_context("spawn").Pool(a.workers) as pool:
        recs = pool.map(run_point, jobs)
    ws = np.linspace(min(sizes), max(sizes), 41)
    line = [theta_one_mass_ratio(w, a.alpha, a.x1) for w in ws]
    points = _points(recs, "mass_ratio")
    agreement = _agreement(points)
    summary = {"alpha": a.alpha, "x1": a.x1 if a.x1 is not None else "equal volumes", "driving": a.driving,
               "theory": ("sign(theta - 1), Eq. 9.10" if a.driving == "stochastic" else
                          "sign of Lambda_12 with the local g*, Eqs. 9.5-9.6 (theta = 1 line: reference only)"),
               "points": points,
               "agreement": agreement, "theta_one_line": {"size_ratio": ws.tolist(), "mass_ratio": line}}
    stem = "phase_diagram" if a.driving == "stochastic" else "phase_diagram_free"
    (out / f"{stem}.json").write_text(json.dumps(summary, indent=1))
    comp = "x2/x1 = (s1/s2)^3" if a.x1 is None else f"x1 = {a.x1}"
    kind = "driven" if a.driving == "stochastic" else "free-cooling"
    _plot_plane(points, "mass_ratio", zip(ws, line), f"{kind} columns, alpha = {a.alpha}, {comp}\n{agreement} agree with theory",
                out / f"{stem}.png", ylabel="m1/m2", ylog=True,
                line_label="theory theta = 1" if a.driving == "stochastic" else "driven theta = 1 (reference)",
                extra=lambda ax: ax.plot(ws, ws**3, "k:", label="same material m1/m2 = (s1/s2)^3"))
    print(f"{agreement} simulated verdicts agree with theory; wrote {out / (stem + '.png')}")


if __name__ == "__main__":
    main()
