"""The cluster regime of the 2D HCS box against resolution: where each run stops, and at what peak density.

Runs (or reads) ``cases/hcs_2d_collapse.toml`` (review Fig. 7 mixture, L = 40, 1 % band-limited noise from
a state file) at several ``scene.n_cells`` and draws, against tau: the peak density n_max/n_H, the width of
the densest cluster (mean free paths) with the stop threshold ``min_cluster_cells`` x dx of each grid, and
rms |w|, rms vorticity, mean T; plus the stop time against N.  The stop time should approach the model's
collapse time (tau ~ 55) as N grows.  Also measures the cost of one compiled right-hand side with the
central and the MUSCL-Rusanov flux (median of warm calls, compile time apart).

    python scripts/fig_cluster_collapse.py --run 128,256 --work out/collapse   # ~15-60 min (shared machine)
    python scripts/fig_cluster_collapse.py --dirs out/collapse/n128,out/collapse/n256   # redraw from runs
    python scripts/fig_cluster_collapse.py --quick                              # 64^2 only, ~1 min

Writes ``benchmarks/cluster_collapse.json`` and ``benchmarks/cluster_collapse.png`` (``--out``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "hcs_2d_collapse.toml"
KEYS = ("n_max", "w_rms", "vorticity_rms", "T_mean", "cluster_width_cells", "cluster_width", "knudsen_max",
        "x1_dense", "x1_n_correlation")


def run_case(n_cells: int, out_dir: pathlib.Path) -> None:
    """One run of the collapse case through the CLI (nice 5; the machine is shared)."""
    cmd = ["nice", "-n", "5", sys.executable, "-m", "granhydro.cli", "run", str(CASE), "--out", str(out_dir),
           "--overwrite", "--set", f"scene.n_cells={n_cells}"]
    subprocess.run(cmd, check=False)


def read_run(spec: str) -> dict:
    """One run, or a run continued from its own exported frames: "DIR" or "DIR1+DIR2+..." (the later
    pieces started from a frame of the earlier one through initial.mode = "file"; histories joined)."""
    pieces = [pathlib.Path(p) for p in str(spec).split("+")]
    runs = [json.loads((d / "summary.json").read_text()) for d in pieces]
    s = runs[-1]
    h = {"tau": []}
    for r in runs:  # the width in mean free paths (pieces may differ in dx)
        r["history"]["cluster_width"] = [w * r["grid"]["dx"] for w in r["history"]["cluster_width_cells"]]
    for r in runs:
        t0 = r["history"]["tau"][0]
        keep = [i for i, t in enumerate(h["tau"]) if t < t0 - 1e-9]
        h = {k: [h[k][i] for i in keep] + list(r["history"][k]) for k in ("tau",) + KEYS} if h["tau"] else \
            {k: list(r["history"][k]) for k in ("tau",) + KEYS}
    s = {**s, "peak_density": max(h["n_max"]), "stepping_time_s": sum(r["stepping_time_s"] for r in runs),
         "run": {**s["run"], "steps": sum(r["run"]["steps"] for r in runs)}, "pieces": [str(p) for p in pieces]}
    n = s["grid"]["n_cells"][0]
    return {"n_cells": n, "dx": s["grid"]["dx"], "status": s["status"], "message": s["message"],
            "t_reached": s["t_reached"], "peak_density": s["peak_density"], "steps": s["run"]["steps"],
            "stepping_time_s": s["stepping_time_s"], "compile_time_s": s["compile_time_s"],
            "species_in_clusters": s["species_in_clusters"], "pieces": s.get("pieces"),
            "note": "steps and stepping_time_s sum every piece's whole run" if s.get("pieces", [0, 0])[1:] else "",
            "history": {"tau": h["tau"], **{k: h[k] for k in KEYS}}}


def _thin(h: dict, every: int = 5, tail: float = 3.0) -> dict:
    """Every ``every``-th sample, and all of the last ``tail`` collision times (the collapse)."""
    t = np.asarray(h["tau"])
    keep = [i for i in range(t.size) if i % every == 0 or t[i] >= t[-1] - tail]
    return {k: [v[i] for i in keep] for k, v in h.items()}


def rhs_cost(sizes=(128, 256), repeats: int = 7) -> list[dict]:
    """Median wall time of one compiled RHS call, central vs muscl (warm; first call timed apart)."""
    from granhydro.hydro.finite_volume._kernels_2d import rhs_hcs_2d
    from granhydro.hydro.finite_volume.equations_2d import box_parameters_2d
    from granhydro.kinetic import Mixture

    mix = Mixture.create(dim=3, mass_ratio=4.0, size_ratio=1.0, alpha=0.9, x_1=0.2)
    rng = np.random.default_rng(0)
    rows = []
    for N in sizes:
        y = np.empty((5, N, N))
        y[0] = 0.2 * (1 + 0.01 * rng.standard_normal((N, N)))
        y[1] = 0.8 * (1 + 0.01 * rng.standard_normal((N, N)))
        y[2:4] = 0.01 * rng.standard_normal((2, N, N))
        y[4] = 1 + 0.01 * rng.standard_normal((N, N))
        for flux in ("central", "muscl"):
            bp = box_parameters_2d(mix, 40.0 / N, 40.0 / N, flux=flux)
            t0 = time.perf_counter()
            rhs_hcs_2d(y, bp.params, bp.table.coefficients)
            first = time.perf_counter() - t0
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                rhs_hcs_2d(y, bp.params, bp.table.coefficients)
                ts.append(time.perf_counter() - t0)
            med = statistics.median(ts)
            rows.append({"n_cells": N, "flux": flux, "rhs_median_s": med, "rhs_per_cell_us": 1e6 * med / N**2,
                         "first_call_s": first})
    return rows


def plot(runs: list[dict], png: pathlib.Path, min_cells: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 4, figsize=(18, 4))
    for r in runs:
        h, lab = r["history"], f"{r['n_cells']}$^2$"
        t = np.asarray(h["tau"])
        ax[0].semilogy(t, h["n_max"], label=lab)
        ax[1].semilogy(t, h["cluster_width"], label=lab)
        ax[1].axhline(min_cells * r["dx"], ls=":", lw=0.8, color=ax[1].lines[-1].get_color())
        ax[2].semilogy(t, h["w_rms"], label=f"rms |w|, {lab}")
        ax[2].semilogy(t, h["vorticity_rms"], "--", color=ax[2].lines[-1].get_color(), label=f"rms vorticity, {lab}")
        ax[2].plot(t, h["T_mean"], ":", color=ax[2].lines[-1].get_color(), label=f"mean T, {lab}")
    ax[0].set(xlabel=r"$\tau$", ylabel=r"peak $n/n_H$", title="peak density", xlim=(35, None))
    ax[1].set(xlabel=r"$\tau$", ylabel=r"cluster width $\sigma$ (mean free paths)", xlim=(35, None),
              ylim=(1e-2, 10), title=f"width of the densest cluster (dotted: {min_cells:g} dx stop)")
    ax[2].set(xlabel=r"$\tau$", title="rms |w|, rms vorticity, mean T")
    ns = [r["n_cells"] for r in runs]
    ax[3].plot(ns, [r["t_reached"] for r in runs], "o-")
    for r in runs:
        ax[3].annotate(f"peak {r['peak_density']:.3g}", (r["n_cells"], r["t_reached"]), fontsize=8,
                       textcoords="offset points", xytext=(4, -10))
    ax[3].axhline(55.0, color="k", ls=":", lw=0.8, label=r"model collapse $\tau \approx 55$ (issue 11)")
    ax[3].set(xscale="log", xlabel="N (cells per side)", ylabel=r"stop time $\tau$", title="stop time vs N")
    ax[3].set_xticks(ns, [str(n) for n in ns])
    ax[3].minorticks_off()
    for a in ax[:3]:
        a.legend(fontsize=7)
    ax[3].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", default=None, help="comma-separated n_cells to run (e.g. 128,256)")
    p.add_argument("--dirs", default=None, help="comma-separated existing run directories to read instead "
                   "(DIR1+DIR2: a run continued from an exported frame of DIR1)")
    p.add_argument("--work", default="out/collapse", help="where --run writes its runs")
    p.add_argument("--out", default=str(ROOT / "benchmarks"), help="directory of the JSON and PNG")
    p.add_argument("--quick", action="store_true", help="one 64^2 run (smoke test)")
    a = p.parse_args(argv)
    dirs = []
    if a.quick or a.run:
        for n in ([64] if a.quick else [int(v) for v in a.run.split(",")]):
            d = pathlib.Path(a.work) / f"n{n}"
            run_case(n, d)
            dirs.append(d)
    if a.dirs:
        dirs += a.dirs.split(",")
    runs = sorted((read_run(d) for d in dirs), key=lambda r: r["n_cells"])
    import tomllib

    min_cells = float(tomllib.loads(CASE.read_text())["scene"].get("min_cluster_cells", 1.5))
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rec = {"case": str(CASE.relative_to(ROOT)), "min_cluster_cells": min_cells,
           "runs": [{k: v for k, v in r.items() if k != "history"} for r in runs],
           "histories": {str(r["n_cells"]): _thin(r["history"]) for r in runs},
           "rhs_cost": rhs_cost(), "note": "timings on a shared 2-core machine; medians of warm calls"}
    (out / "cluster_collapse.json").write_text(json.dumps(rec, indent=1))
    if runs:
        plot(runs, out / "cluster_collapse.png", min_cells)
    for r in runs:
        print(f"N = {r['n_cells']:4d}: {r['status']} at tau = {r['t_reached']:.4g}, peak n = {r['peak_density']:.3g}, "
              f"{r['steps']} steps, {r['stepping_time_s']:.1f} s")
    for c in rec["rhs_cost"]:
        print(f"rhs {c['flux']:8s} N = {c['n_cells']}: {c['rhs_per_cell_us']:.3f} us/cell")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
