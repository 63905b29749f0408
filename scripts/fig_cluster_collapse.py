"""The cluster regime of the 2D HCS box against resolution and against a converged reference.

Runs (or reads) ``cases/hcs_2d_collapse.toml`` (review Fig. 7 mixture, L = 40, 1 % band-limited noise from
a state file) at several ``scene.n_cells`` and draws, against tau: the peak density n_max/n_H of every
run and of the reference, the relative error of the peak density and of rms |w|, rms vorticity and mean T
against the reference, the width of the densest cluster with each grid's stop threshold, and the stop
time against N.  The reference (``--reference``) is the finest run (e.g. 512^2 with the default scheme,
continued from a 256^2 frame at tau = 40: "DIR256+DIR512"); ``--check`` adds runs drawn against it
but left out of the resolution study (a spectral run, other fluxes).  Also measures the cost of one
compiled right-hand side per flux (median of warm calls, compile time apart).

    python scripts/fig_cluster_collapse.py --run 128,256 --work out/collapse            # the default scheme
    python scripts/fig_cluster_collapse.py --dirs out/n128,out/n256 --reference out/c256+out/r512 \
        --check muscl=out/m128,spectral=out/s256                                          # redraw from runs
    python scripts/fig_cluster_collapse.py --quick                                       # 64^2 only, ~1 min

Errors: relative to the reference interpolated to each run's sample times (log-linear for n_max);
summarised as the max |error| over tau <= 48, over 48 <= tau <= 51 and over 48 <= tau <= 52 (of the
samples a run reached).  Writes ``benchmarks/cluster_collapse.json`` and ``benchmarks/cluster_collapse.png``
(``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "hcs_2d_collapse.toml"
KEYS = ("n_max", "w_rms", "vorticity_rms", "T_mean", "cluster_width_cells", "cluster_width", "knudsen_max",
        "x1_dense", "x1_n_correlation", "stepping_s")
ERROR_KEYS = ("n_max", "w_rms", "vorticity_rms", "T_mean")
WINDOWS = {"tau<=48": (0.0, 48.0), "48-51": (48.0, 51.0), "48-52": (48.0, 52.0), "52-53": (52.0, 53.0)}


def run_case(n_cells: int, out_dir: pathlib.Path) -> None:
    """One run of the collapse case through the CLI (nice 5; the machine is shared)."""
    cmd = ["nice", "-n", "5", sys.executable, "-m", "granhydro.cli", "run", str(CASE), "--out", str(out_dir),
           "--overwrite", "--set", f"scene.n_cells={n_cells}"]
    subprocess.run(cmd, check=False)


def frame_vorticity(run_dir: pathlib.Path) -> dict:
    """rms vorticity of every stored frame of RUN_DIR/fields.h5 by the spectral derivative of the samples
    (granhydro.hydro.states.vorticity, the history diagnostic since issue 14's checks; runs made
    before it recorded central differences in their history): {"tau": [...], "vorticity_rms": [...]}."""
    import h5py

    from granhydro.cases import mixture_from_section
    from granhydro.hydro.states import vorticity

    summ = json.loads((run_dir / "summary.json").read_text())
    mix = mixture_from_section(dict(json.loads((run_dir / "run.json").read_text())["case"]["mixture"]))
    m1, m2, dx = float(mix.mu_12), float(mix.mu_21), float(summ["grid"]["dx"])
    taus, vals = [], []
    with h5py.File(run_dir / "fields.h5", "r") as f:
        times = np.asarray(f["times"], dtype=float)
        for i in range(min(times.size, f["data"].shape[0])):
            y = np.asarray(f["data"][i], dtype=float)
            if not np.all(np.isfinite(y)):
                break
            rho = m1 * y[0] + m2 * y[1]
            taus.append(float(times[i]))
            vals.append(float(np.sqrt(np.mean(vorticity(y[2] / rho, y[3] / rho, dx) ** 2))))
    return {"tau": taus, "vorticity_rms": vals}


def read_run(spec: str) -> dict:
    """One run, or a run continued from its own exported frames: "DIR" or "DIR1+DIR2+..." (the later
    pieces started from a frame of the earlier one through initial.mode = "file"; histories joined)."""
    pieces = [pathlib.Path(p) for p in str(spec).split("+")]
    runs = [json.loads((d / "summary.json").read_text()) for d in pieces]
    s = runs[-1]
    h = {"tau": []}
    for r in runs:  # the width in mean free paths (pieces may differ in dx); wall time summed over pieces
        r["history"]["cluster_width"] = [w * r["grid"]["dx"] for w in r["history"]["cluster_width_cells"]]
        r["history"].setdefault("stepping_s", [float("nan")] * len(r["history"]["tau"]))
    offset = 0.0
    for r in runs:
        r["history"]["stepping_s"] = [offset + v for v in r["history"]["stepping_s"]]
        offset += r["stepping_time_s"]
    for r in runs:
        t0 = r["history"]["tau"][0]
        keep = [i for i, t in enumerate(h["tau"]) if t < t0 - 1e-9]
        h = {k: [h[k][i] for i in keep] + list(r["history"][k]) for k in ("tau",) + KEYS} if h["tau"] else \
            {k: list(r["history"][k]) for k in ("tau",) + KEYS}
    s = {**s, "peak_density": max(h["n_max"]), "stepping_time_s": sum(r["stepping_time_s"] for r in runs),
         "run": {**s["run"], "steps": sum(r["run"]["steps"] for r in runs)}, "pieces": [str(p) for p in pieces]}
    n = s["grid"]["n_cells"][0]
    spectral_vort = all(r["run"].get("vorticity_derivative") == "spectral" for r in runs)
    fr = {"tau": [], "vorticity_rms": []}
    for d in pieces:  # the stored frames' spectral vorticity (pieces joined as the histories)
        f = frame_vorticity(d)
        keep = [i for i, t in enumerate(fr["tau"]) if not f["tau"] or t < f["tau"][0] - 1e-9]
        fr = {k: [fr[k][i] for i in keep] + f[k] for k in fr}
    return {"n_cells": n, "dx": s["grid"]["dx"], "status": s["status"], "message": s["message"],
            "flux": "auto" if any(r.get("flux") == "auto" for r in runs) else s.get("flux"),
            "flux_switch_tau": next((r["flux_switch_tau"] for r in runs if r.get("flux_switch_tau") is not None), None),
            "discretization": s["run"].get("discretization", "finite_volume"),
            "t_reached": s["t_reached"], "peak_density": s["peak_density"], "steps": s["run"]["steps"],
            "stepping_time_s": s["stepping_time_s"], "compile_time_s": s["compile_time_s"],
            "species_in_clusters": s["species_in_clusters"], "pieces": s.get("pieces"),
            "note": "steps and stepping_time_s sum every piece's whole run" if s.get("pieces", [0, 0])[1:] else "",
            "vorticity_history": "spectral" if spectral_vort else "central differences",
            "frames": fr, "history": {"tau": h["tau"], **{k: h[k] for k in KEYS}}}


def read_stored(spec: str) -> dict:
    """A run stored only as a history in another benchmark file: "FILE:KEY" reads FILE's ``histories[KEY]``
    and ``runs[KEY]`` (e.g. benchmarks/spectral_log.json:log_128, the log-row Fourier box from tau = 0);
    "FILE:reference" reads the reference this script stored (``reference_history``, ``reference``), so a new
    run can be compared with it after the reference's run directories are gone."""
    path, key = spec.rsplit(":", 1)
    rec = json.loads((ROOT / path).read_text())
    if key == "reference":  # this script's own stored reference (cluster_collapse.json: reference_history)
        h, r = rec["reference_history"], rec["reference"]
    else:
        h, r = rec["histories"][key], rec["runs"][key]
    n = int(r["n_cells"])
    hist = {k: list(v) for k, v in h.items()}
    if "cluster_width_cells" in hist:
        hist["cluster_width"] = [w * 40.0 / n for w in hist["cluster_width_cells"]]
    return {"n_cells": n, "dx": 40.0 / n, "status": r["status"], "message": r.get("message", ""), "flux": r.get("flux"),
            "flux_switch_tau": r.get("flux_switch_tau"), "discretization": r.get("discretization", "spectral"),
            "t_reached": r["t_reached"],
            "peak_density": float(max(h["n_max"])), "steps": r["steps"], "stepping_time_s": r["stepping_time_s"],
            "compile_time_s": r.get("compile_time_s"), "pieces": [spec], "note": f"history stored in {path}",
            "vorticity_history": "central differences (a stored history without frames)", "history": hist,
            "stored": True}


def read_any(spec: str) -> dict:
    """``read_stored`` for "FILE.json:KEY", else ``read_run`` (run directories)."""
    return read_stored(spec) if ".json:" in str(spec) else read_run(spec)


def errors(run: dict, ref: dict) -> dict:
    """Relative errors of a run's n_max, w_rms, vorticity_rms, T_mean against the reference history (module
    docstring): per sample ("tau", key -> list) and the max |error| per window of WINDOWS."""
    h, hr = run["history"], ref["history"]
    tr = np.asarray(hr["tau"])
    t = np.asarray(h["tau"])
    keep = (t >= tr[0]) & (t <= tr[-1])
    out = {"tau": t[keep].tolist()}
    for k in ERROR_KEYS:
        v = np.asarray(h[k])[keep]
        vr = np.asarray(hr[k])
        ref_v = np.exp(np.interp(t[keep], tr, np.log(vr))) if k == "n_max" else np.interp(t[keep], tr, vr)
        out[k] = (v / ref_v - 1.0).tolist()
    # the vorticity: both histories if both hold the spectral diagnostic, else the stored frames of both
    frames = not (run.get("vorticity_history") == ref.get("vorticity_history") == "spectral")
    if frames and run.get("frames", {}).get("tau") and ref.get("frames", {}).get("tau"):
        tf, trf = np.asarray(run["frames"]["tau"]), np.asarray(ref["frames"]["tau"])
        kf = (tf >= trf[0]) & (tf <= trf[-1])
        out["vorticity_frames"] = {"tau": tf[kf].tolist(), "error": (np.asarray(run["frames"]["vorticity_rms"])[kf]
                                   / np.interp(tf[kf], trf, ref["frames"]["vorticity_rms"]) - 1.0).tolist()}
    summary = {}
    for name, (a, b) in WINDOWS.items():
        sel = (np.asarray(out["tau"]) >= a - 1e-9) & (np.asarray(out["tau"]) <= b + 1e-9)
        summary[name] = {k: (float(np.max(np.abs(np.asarray(out[k])[sel]))) if sel.any() else None)
                         for k in ERROR_KEYS}
        if "vorticity_frames" in out:  # replaces the central-difference comparison (frames, not samples)
            vf = out["vorticity_frames"]
            sf = (np.asarray(vf["tau"]) >= a - 1e-9) & (np.asarray(vf["tau"]) <= b + 1e-9)
            summary[name]["vorticity_rms_central_differences"] = summary[name]["vorticity_rms"]
            summary[name]["vorticity_rms"] = float(np.max(np.abs(np.asarray(vf["error"])[sf]))) if sf.any() else None
            summary[name]["vorticity_rms_from"] = "stored frames, spectral derivative"
        summary[name]["tau_covered"] = [float(np.asarray(out["tau"])[sel].min()), float(np.asarray(out["tau"])[sel].max())] \
            if sel.any() else None
    return {"per_sample": out, "max_abs": summary}


def time_to(run: dict, tau: float) -> float | None:
    """Wall time of the stepping (all pieces) until the run first reached ``tau`` (None if it did not)."""
    t = np.asarray(run["history"]["tau"])
    if "stepping_s" not in run["history"]:  # a stored history without wall times (read_stored)
        return None
    w = np.asarray(run["history"]["stepping_s"], dtype=float)
    if t[-1] < tau - 1e-9 or not np.all(np.isfinite(w)):
        return None
    return float(np.interp(tau, t, w))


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
        for flux in ("central", "muscl", "weno5z", "weno5z-cu"):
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


def plot(runs: list[dict], png: pathlib.Path, min_cells: float, ref: dict | None = None,
         checks: dict | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    checks = checks or {}
    fig, ax = plt.subplots(2, 3, figsize=(17, 10.5))
    ax = ax.ravel()
    n_lines = len(runs) + len(checks)  # up to 10 in tab10's strong colours, up to 20 in tab20's pairs
    ax[0].set_prop_cycle(color=list((plt.cm.tab10 if n_lines <= 10 else plt.cm.tab20).colors))
    tmin = 44.0
    styles = [(r, f"{r['n_cells']}$^2$ {r.get('flux') or r.get('discretization')}", "-") for r in runs]
    styles += [(r, f"{name} ({r['n_cells']}$^2$)", "--") for name, r in checks.items()]
    if ref is not None:
        h = ref["history"]
        ax[0].semilogy(h["tau"], h["n_max"], "k-", lw=2.2, alpha=0.5, label=f"reference {ref['n_cells']}$^2$")
    for r, lab, ls in styles:
        h = r["history"]
        line, = ax[0].semilogy(h["tau"], h["n_max"], ls, label=lab)
        if "cluster_width" in h:
            ax[3].semilogy(h["tau"], h["cluster_width"], ls, color=line.get_color(), label=lab)
        if r.get("discretization", "finite_volume") == "finite_volume":
            ax[3].axhline(min_cells * r["dx"], ls=":", lw=0.8, color=line.get_color())
        if ref is not None:
            e = errors(r, ref)["per_sample"]
            ax[1].plot(e["tau"], 100 * np.asarray(e["n_max"]), ls, color=line.get_color(), label=lab)
            for k, mk in (("w_rms", "-"), ("T_mean", ":")):
                ax[2].plot(e["tau"], 100 * np.asarray(e[k]), mk, color=line.get_color(), lw=1.0)
            if "vorticity_frames" in e:  # the spectral vorticity of the stored frames (errors())
                vf = e["vorticity_frames"]
                ax[2].plot(vf["tau"], 100 * np.asarray(vf["error"]), "--", marker=".", ms=3, color=line.get_color(), lw=1.0)
            else:
                ax[2].plot(e["tau"], 100 * np.asarray(e["vorticity_rms"]), "--", color=line.get_color(), lw=1.0)
    for a_ in (ax[1], ax[2]):
        for lev in (2, 5, 10):
            a_.axhspan(-lev, lev, color="0.5", alpha=0.06)
        a_.axvline(48.0, color="k", lw=0.6, ls=":")
    ax[0].set(xlabel=r"$\tau$ (HCS collision times)", ylabel=r"peak $n/n_H$", title="peak density", xlim=(tmin, None))
    ax[1].set(xlabel=r"$\tau$", ylabel="peak-n error vs reference (%)", xlim=(tmin, None), ylim=(-40, 15),
              title="peak density error (bands: 2, 5, 10 %)")
    ax[2].set(xlabel=r"$\tau$", ylabel="error vs reference (%)", xlim=(tmin, None), ylim=(-6, 6),
              title="rms |w| (solid), rms vorticity (dashed), mean T (dotted)")
    ax[3].set(xlabel=r"$\tau$", ylabel=r"cluster width $\sigma$ (mean free paths)", xlim=(tmin, None),
              ylim=(1e-2, 10), title=f"width of the densest cluster (dotted: {min_cells:g} dx stop)")
    ns = [r["n_cells"] for r in runs]
    ax[4].plot(ns, [r["t_reached"] for r in runs], "o-", label="stop time")
    for r in runs:
        ax[4].annotate(f"{r['status']}, peak {r['peak_density']:.3g}", (r["n_cells"], r["t_reached"]), fontsize=8,
                       textcoords="offset points", xytext=(4, -10))
    ax[4].axhline(53.0, color="k", ls=":", lw=0.8, label=r"target $\tau \geq 53$ at 256$^2$")
    ax[4].set(xscale="log", xlabel="N (cells per side)", ylabel=r"stop time $\tau$", title="where each run stops")
    ax[4].set_xticks(ns, [str(n) for n in ns])
    ax[4].minorticks_off()
    cost = [c for c in getattr(plot, "rhs_cost", []) if c["n_cells"] == 128]
    if cost:
        ax[5].bar([c["flux"] for c in cost], [c["rhs_per_cell_us"] for c in cost], color="0.6")
        ax[5].set(ylabel=r"one RHS, $\mu$s per cell (128$^2$, warm)", title="cost of the compiled RHS per flux")
    ax[4].legend(fontsize=7)
    from matplotlib.lines import Line2D

    ax[2].legend([Line2D([], [], color="k", ls=m) for m in ("-", "--", ":")],
                 ["rms |w|", "rms vorticity (frames: spectral derivative)", "mean T"], fontsize=7, loc="lower left")
    handles, labels = ax[0].get_legend_handles_labels()  # one legend for every panel, below them
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", default=None, help="comma-separated n_cells to run (e.g. 128,256)")
    p.add_argument("--dirs", default=None, help="comma-separated existing run directories to read instead "
                   "(DIR1+DIR2: a run continued from an exported frame of DIR1)")
    p.add_argument("--reference", default=None, help="the converged reference run (DIR or DIR1+DIR2)")
    p.add_argument("--check", default=None, help="comma-separated NAME=DIR runs compared with the reference "
                   "(other fluxes, a spectral run)")
    p.add_argument("--work", default="out/collapse", help="where --run writes its runs")
    p.add_argument("--out", default=str(ROOT / "benchmarks"), help="directory of the JSON and PNG")
    p.add_argument("--quick", action="store_true", help="one 64^2 run (smoke test)")
    p.add_argument("--no-cost", action="store_true", help="skip the RHS cost measurement")
    p.add_argument("--reuse-cost", action="store_true", help="keep the RHS costs of the existing JSON (measured "
                   "earlier, e.g. on a quieter machine) instead of measuring them again")
    p.add_argument("--keep-checks", default=None, help="comma-separated names of checks of the existing JSON to keep "
                   "as they are (their run directories gone; same reference), 'all' for every one; kept in the JSON, "
                   "not drawn")
    p.add_argument("--stored", default=None, help="comma-separated NAME=FILE:KEY checks read from another "
                   "benchmark file's histories (see read_stored)")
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
    ref = read_any(a.reference) if a.reference else None
    checks = {kv.split("=", 1)[0]: read_run(kv.split("=", 1)[1]) for kv in a.check.split(",")} if a.check else {}
    if a.stored:
        checks.update({kv.split("=", 1)[0]: read_stored(kv.split("=", 1)[1]) for kv in a.stored.split(",")})
    old_json = pathlib.Path(a.out) / "cluster_collapse.json"
    old_rec = json.loads(old_json.read_text()) if old_json.exists() else {}
    old_cost = old_rec.get("rhs_cost", []) if a.reuse_cost else None
    import tomllib

    min_cells = float(tomllib.loads(CASE.read_text())["scene"].get("min_cluster_cells", 1.0))
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    def row(r):
        d = {k: v for k, v in r.items() if k not in ("history", "frames")}
        d["stepping_s_to"] = {str(t): time_to(r, t) for t in (48.0, 51.0, 52.0, 53.0)}
        if ref is not None:
            d["errors_vs_reference"] = errors(r, ref)["max_abs"]
        return d

    rec = {"case": str(CASE.relative_to(ROOT)), "min_cluster_cells": min_cells,
           "runs": [row(r) for r in runs],
           "reference": None if ref is None else (old_rec.get("reference") if ref.get("stored") else
                                                  {k: v for k, v in ref.items() if k not in ("history", "frames")}),
           "checks": {name: row(r) for name, r in checks.items()},
           "histories": {str(r["n_cells"]): _thin(r["history"]) for r in runs},
           "reference_history": None if ref is None else (ref["history"] if ref.get("stored") else _thin(ref["history"])),
           "check_histories": {name: _thin(r["history"]) for name, r in checks.items()},
           "kept_checks": [],
           "vorticity_note": None if ref is None or not ref.get("stored") else (
               "reference read from its stored history (run directories gone): the rms vorticity of a run (spectral "
               "derivative) is compared with the reference's central differences, ~1 % low on its 256^2 piece "
               "(tau <= 40) and ~0.3 % at 512^2; kept checks were compared on stored frames when they were made"),
           "rhs_cost": old_cost if old_cost is not None else ([] if a.no_cost else rhs_cost()),
           "load_average": list(os.getloadavg()),
           "note": "timings on a shared 2-core machine (loaded: up to ~8 concurrent jobs); medians of warm calls; "
                   "errors relative to the reference (module docstring of scripts/fig_cluster_collapse.py)"}
    if a.keep_checks:  # earlier checks against the same reference, their directories gone: copied as stored
        names = list(old_rec.get("checks", {})) if a.keep_checks == "all" else a.keep_checks.split(",")
        for name in names:
            if name not in rec["checks"]:
                rec["checks"][name] = old_rec["checks"][name]
                rec["check_histories"][name] = old_rec["check_histories"][name]
                rec["kept_checks"].append(name)
    (out / "cluster_collapse.json").write_text(json.dumps(rec, indent=1))
    plot.rhs_cost = rec["rhs_cost"]
    if runs:
        plot(runs, out / "cluster_collapse.png", min_cells, ref, checks)
    for r in rec["runs"] + list(rec["checks"].values()):
        print(f"N = {r['n_cells']:4d} {r.get('flux')}: {r['status']} at tau = {r['t_reached']:.4g}, "
              f"peak n = {r['peak_density']:.3g}, {r['steps']} steps, {r['stepping_time_s']:.1f} s")
        for w, e in (r.get("errors_vs_reference") or {}).items():
            if e.get("n_max") is not None:
                print(f"    {w:8s}: " + ", ".join(f"{k} {100 * e[k]:.2f} %" for k in ERROR_KEYS)
                      + f" (tau {e['tau_covered'][0]:.3g}-{e['tau_covered'][1]:.3g})")
    for c in rec["rhs_cost"]:
        print(f"rhs {c['flux']:10s} N = {c['n_cells']}: {c['rhs_per_cell_us']:.3f} us/cell")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
