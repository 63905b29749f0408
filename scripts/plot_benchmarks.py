"""Figures of the benchmark results in benchmarks/*.json (written next to them as PNG).

Each bench_*.py script calls the matching function after writing its JSON; this script redraws
every figure from the committed JSON without rerunning anything (a few seconds):

* growth_1d.png   -- relative error of the simulated growth rate vs wall time (1D box, both branches)
* hcs_2d.png      -- cost per cell and step vs N per solver (with the fitted exponent), and error vs
                     wall time at equal accuracy (IMEX dt ladder against RK4 and scipy)
* column.png      -- error of x1 vs wall time: time-dependent route per grid (both Jacobians) and BVP
* baseline_pde.png -- compile and stepping time of granhydro vs the plain pde.PDE baseline
* kinetic.png     -- points per second of the kinetic core per backend/approximation
* dsmc.png        -- DSMC collisions per second per core and SE(T1/T2) vs wall time

Usage: python scripts/plot_benchmarks.py [--dir benchmarks]
"""

from __future__ import annotations

import argparse
import json
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _finish(fig, path: pathlib.Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)


def _error_vs_time(ax, rows: list[dict], error_key: str, fmt: str, label: str, note=None) -> None:
    """log-log error against wall time of ``rows``; ``note(row)`` labels each point."""
    ax.loglog([r["wall_time_s"] for r in rows], [r[error_key] for r in rows], fmt, label=label)
    for r in rows if note is not None else ():
        ax.annotate(note(r), (r["wall_time_s"], r[error_key]), fontsize=7, xytext=(4, 3), textcoords="offset points")


def _load(path: pathlib.Path):
    return json.loads(path.read_text()) if path.is_file() else None


def plot_growth_1d(d: dict, path: pathlib.Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for (name, rows), mk in zip(d["cases"].items(), "os^"):
        _error_vs_time(ax, [r for r in rows if r.get("reached")], "relative_error", mk + "-",
                       name.replace("hcs_1d_", ""), note=lambda r: f"N={r['n_cells']}")
    for t in d["targets"]:
        ax.axhline(t, color="0.8", lw=0.8, zorder=0)
    ax.set(xlabel="wall time of the whole run [s]", ylabel="relative error of Re s",
           title="1D HCS box: error of the growth rate vs run time")
    ax.legend(fontsize=8)
    _finish(fig, path)


def plot_hcs_2d(d: dict, path: pathlib.Path) -> None:
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    sc = d["scaling"]
    N = [r["N"] for r in sc]
    for key, expo_key, label in (("rk4_ns_per_cell_step", "rk4_step_s", "granhydro-rk4 (per step)"),
                                 ("imex_ns_per_cell_step", "imex_step_s", "granhydro-imex (per step)"),
                                 ("scipy_rhs_ns_per_cell_eval", "scipy_rhs_eval_s", "scipy (per RHS evaluation)")):
        if key in sc[0]:
            expo = d.get("scaling_exponent", {}).get(expo_key)
            a1.loglog(N, [r[key] for r in sc], "o-", label=label + (f", t ~ cells^{expo:.2f}" if expo else ""))
    a1.set(xlabel="N (N x N cells)", ylabel="ns per cell and step", title="2D HCS box: cost per cell")
    a1.legend(fontsize=7)
    ea = d["equal_accuracy"]
    by = {}
    for r in ea["rows"]:
        by.setdefault(r["solver"], []).append(r)
    for solver, rows in by.items():
        _error_vs_time(a2, [{**r, "error": max(r["error"], 1e-16)} for r in rows], "error", "o-", solver)
    a2.set(xlabel="wall time [s]", ylabel="error vs reference", title=f"equal accuracy at {ea['N']}^2")
    a2.legend(fontsize=7)
    _finish(fig, path)


def plot_column(d: dict, path: pathlib.Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for jac, mk in (("coloured", "o-"), ("sparsity", "s--")):
        rows = [r for r in d["time_dependent"] if r["jacobian"] == jac]
        if rows:
            _error_vs_time(ax, rows, "error_x1", mk, f"time-dependent, BDF, {jac} Jacobian",
                           note=lambda r: f"{r['n_cells']}")
    _error_vs_time(ax, d["bvp"], "error_x1", "^-", "solve_bvp (tol ladder)")
    ax.set(xlabel="wall time [s]", ylabel="max |x1 - x1_ref|", title="column: error vs run time (labels: cells)")
    ax.legend(fontsize=7)
    _finish(fig, path)


def plot_baseline(d: dict, path: pathlib.Path) -> None:
    plt = _plt()
    names = list(d["results"])
    comp = [d["results"][n]["compile_s"] for n in names]
    step = [d["results"][n]["stepping_s"] for n in names]
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    y = list(range(len(names)))
    ax.barh([v + 0.2 for v in y], [max(c, 1e-5) for c in comp], height=0.38, color="tab:orange", label="compile")
    ax.barh([v - 0.2 for v in y], step, height=0.38, color="tab:blue", label="stepping")
    ax.set_yticks(y, [n.replace("granhydro via ", "") for n in names], fontsize=7)
    ax.set_xscale("log")
    r = d.get("speed_ratio", {})
    ax.set(xlabel="seconds (median of repeats)",
           title=f"same 1D HCS problem; baseline/granhydro: {r.get('total', 0):.0f}x total, "
                 f"{r.get('stepping', 0):.1f}x stepping")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7)
    _finish(fig, path)


def plot_kinetic(records: list[tuple[str, dict]], path: pathlib.Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    labels = [f"{d.get('backend')}, {d.get('approximation')}" for _, d in records]
    ax.barh(range(len(records)), [d["points_per_second"] for _, d in records], color="tab:green")
    ax.set_yticks(range(len(records)), labels, fontsize=8)
    ax.axvline(1e6, color="k", ls=":", lw=1, label="target 1e6")
    ax.set(xlabel="parameter points per second (all coefficients, root solve included)",
           title="kinetic core, 10^6 random points")
    ax.legend(fontsize=7)
    _finish(fig, path)


def plot_kinetic_folder(folder: pathlib.Path) -> pathlib.Path | None:
    """kinetic.png from every kinetic*.json in ``folder`` (one bar per backend/approximation)."""
    kin = [(p.stem, _load(p)) for p in sorted(pathlib.Path(folder).glob("kinetic*.json"))]
    kin = [(s, d) for s, d in kin if d and "points_per_second" in d]
    if not kin:
        return None
    plot_kinetic(kin, pathlib.Path(folder) / "kinetic.png")
    return pathlib.Path(folder) / "kinetic.png"


def plot_dsmc(d: dict, path: pathlib.Path) -> None:
    """dsmc.png: throughput per core and SE(T1/T2) vs wall time (drawn by scripts/bench_dsmc.py)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_dsmc", pathlib.Path(__file__).with_name("bench_dsmc.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.plot(d, path)


def plot_all(folder: pathlib.Path) -> list[pathlib.Path]:
    written = []
    for stem, func in (("growth_1d", plot_growth_1d), ("hcs_2d", plot_hcs_2d), ("column", plot_column),
                       ("baseline_pde", plot_baseline), ("dsmc", plot_dsmc)):
        d = _load(folder / f"{stem}.json")
        if d is not None:
            func(d, folder / f"{stem}.png")
            written.append(folder / f"{stem}.png")
    kin = plot_kinetic_folder(folder)
    return written + ([kin] if kin else [])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", default=str(ROOT / "benchmarks"), help="folder of the benchmark JSON files")
    a = ap.parse_args(argv)
    for p in plot_all(pathlib.Path(a.dir)):
        print(f"wrote {p}")


if __name__ == "__main__":
    main()
