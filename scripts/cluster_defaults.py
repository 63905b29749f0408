"""The defaults of the 2D cluster regime measured on several noise states: flux, cluster-width stop, spectral settings.

Issue 14's check runs the collapse case from a hidden noise state at 128^2 and 256^2, both discretizations,
and compares rms |w|, rms vorticity, mean T and peak n within 2 % up to tau = 48 and 10 % over 48-52.  This
script compares runs of several states (the bundled seed 11 and early-collapsing seeds of
scripts/make_noise_state.py) against each state's finer reference, with the same windows, and records each
run's cost (stepping time to tau = 48, 52, 53 from its history, steps, load average when written):

    python scripts/cluster_defaults.py --out benchmarks/cluster_defaults.json \\
        --reference s11=out/c256_40+out/r512 --reference s13=out/a256_s13+out/r384_s13 \\
        --run s11:auto:128=out/a128_s11 --run s11:weno5z-cu:128=out/cu128_s11 ...

``--reference STATE=SPEC``: SPEC as for ``--run``, or FILE.json:reference, the reference history that
scripts/fig_cluster_collapse.py stored (its run directories gone; no frames, so the rms vorticity is then
compared on the histories: the run's spectral derivative against the reference's central differences, which
at 512^2 lie ~0.3 % below the spectral value).
``--stop-only STATE:LABEL:N=SPEC``: a run of a state that has no reference, kept under ``stops`` for where
it ends (status, t_reached, the default stop's time, peak n at tau = 50-53, stepping times).
``--run STATE:LABEL:N=SPEC``: SPEC is a run directory or DIR1+DIR2 (a run continued from an exported frame
of DIR1, histories joined; scripts/fig_cluster_collapse.py ``read_run``).  Errors are max |relative
difference| from the reference over each window of ``fig_cluster_collapse.WINDOWS`` (peak n log-linearly
interpolated); the rms vorticity is compared on the stored frames by the spectral derivative of the samples
(``granhydro.hydro.states.vorticity``) whenever a history holds the central differences of earlier versions.
A run that shares its first piece with the reference (e.g. the 256^2 run whose tau = 40 frame started
the reference) is marked ``shares_reference_until``: agreement before that time says nothing.
Also writes a figure (``--figure``): peak-n error against tau per state, and the cluster width in cells.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import fig_cluster_collapse as fcc  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def crossing(run: dict, cells: float) -> float | None:
    """First sample time at which the densest cluster's sigma is below ``cells`` cells (None if never)."""
    t = np.asarray(run["history"]["tau"])
    w = np.asarray(run["history"]["cluster_width_cells"], dtype=float)
    nmax = np.asarray(run["history"]["n_max"], dtype=float)
    below = np.nonzero((w < cells) & (nmax > 2.0))[0]  # a cluster (<n> = 1), as the stop asks
    return float(t[below[0]]) if below.size else None


SMOOTH = ("w_rms", "vorticity_rms", "T_mean")


def default_stop(run: dict) -> float:
    """Where the run ends with its discretization's default cluster-width stop (box2d.MIN_CLUSTER_CELLS):
    its first sample with a cluster (n_max > 2 <n>) narrower than the default, else its own end.  The same
    as t_reached for a run made with the default; for one made with scene.min_cluster_cells = 0 (to see past
    it) the time the default would have stopped it (the runs agree until then)."""
    from granhydro.hydro.scenes.box2d import CLUSTER_STOP_PERSIST, MIN_CLUSTER_CELLS, cluster_stop_time

    h = run["history"]
    disc = run["discretization"]
    contrast = h.get("density_contrast_max") or h["n_max"]  # <n~> = 1: the contrast is the peak density
    tau = cluster_stop_time(h["tau"], h["cluster_width_cells"], contrast, MIN_CLUSTER_CELLS[disc],
                            CLUSTER_STOP_PERSIST[disc])
    return min(run["t_reached"], tau) if tau is not None else run["t_reached"]


def check(run: dict, err: dict) -> dict:
    """Issue 14's criteria on one run: the four quantities within 2 % up to tau = 48 and within 10 % over
    48-52 (the window must be covered to tau = 52, to within one sample interval), tau >= 53 reached without a blow-up (with the default
    stop, ``default_stop``); with the largest error of rms |w|, rms vorticity and mean T per window
    ("smooth")."""
    out = {}
    for w, lim in (("tau<=48", 0.02), ("48-52", 0.10)):
        e = err.get(w) or {}
        vals = [e.get(k) for k in ("n_max",) + SMOOTH]
        cov = e.get("tau_covered")
        full = bool(cov) and cov[1] >= (48.0 if w == "tau<=48" else 52.0) - 0.1  # to the last sample before (<= 0.1 apart)
        out[w] = {"smooth": max((v for v in vals[1:] if v is not None), default=None),
                  "worst": max((v for v in vals if v is not None), default=None),
                  "passes": bool(full and all(v is not None and v <= lim for v in vals))}
    out["t_reached_with_default_stop"] = default_stop(run)
    out["reaches_53"] = bool(out["t_reached_with_default_stop"] >= 53.0 - 1e-6 and run["status"] != "blow_up")
    out["passes_all"] = out["tau<=48"]["passes"] and out["48-52"]["passes"]
    return out


def row(run: dict, ref: dict, ref_spec: str, spec: str) -> dict:
    e = fcc.errors(run, ref)
    pieces_ref = ref_spec.split("+")
    shared = None
    if spec.split("+")[0] == pieces_ref[0] and len(pieces_ref) > 1 and ".json:" not in ref_spec:
        shared = float(json.loads((pathlib.Path(pieces_ref[1]) / "summary.json").read_text())["history"]["tau"][0])
    h = run["history"]
    return {k: v for k, v in run.items() if k not in ("history", "frames")} | {"check": check(run, e["max_abs"]),
        "stepping_s_to": {str(t): (fcc.time_to(run, t) if fcc.time_to(run, t) is not None else "not reached")
                          for t in (48.0, 52.0, 53.0)},
        "errors_vs_reference": e["max_abs"], "shares_reference_until": shared,
        "sigma_below_1_cell_at": crossing(run, 1.0), "sigma_below_0.9_cell_at": crossing(run, 0.9),
        "n_max_at": {str(t): float(np.exp(np.interp(t, h["tau"], np.log(h["n_max"])))) for t in (48, 50, 51, 52, 53)
                     if h["tau"][-1] >= t - 1e-9},
        "n_max_error_at": {str(t): float(np.exp(np.interp(t, h["tau"], np.log(h["n_max"]))
                                                 - np.interp(t, ref["history"]["tau"], np.log(ref["history"]["n_max"]))) - 1.0)
                           for t in (48, 50, 51, 52, 52.5, 53) if min(h["tau"][-1], ref["history"]["tau"][-1]) >= t - 1e-9},
        "error_history": {"tau": e["per_sample"]["tau"][::2], "n_max": e["per_sample"]["n_max"][::2]}}


def figure(rec: dict, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    states = list(rec["states"])
    fig, ax = plt.subplots(2, len(states), figsize=(6.5 * len(states), 8), squeeze=False)
    for j, s in enumerate(states):
        st = rec["states"][s]
        for label, r in st["runs"].items():
            eh = r["error_history"]
            ls = "--" if r["discretization"] == "spectral" else "-"
            ax[0, j].plot(eh["tau"], 100 * np.asarray(eh["n_max"]), ls, lw=1.2, label=label)
        ax[0, j].set(xlim=(44, 54), ylim=(-40, 20), xlabel=r"$\tau$ (HCS collision times)",
                     ylabel="peak-n error vs reference (%)",
                     title=f"{s}: against the {st['reference']['n_cells']}$^2$ reference (benchmarks/cluster_defaults.json)")
        for lev in (2, 10):
            ax[0, j].axhspan(-lev, lev, color="0.5", alpha=0.08)
        ax[0, j].axvline(48, color="k", lw=0.6, ls=":")
        ax[0, j].axvline(52, color="k", lw=0.6, ls=":")
        ax[0, j].legend(fontsize=6)
        for label, r in list(st["runs"].items()) + [("reference", st["reference"])]:
            th = r.get("width_history")
            if th:
                ax[1, j].plot(th["tau"], th["cluster_width"], "k-" if label == "reference" else "-",
                              lw=2 if label == "reference" else 1, alpha=0.6 if label == "reference" else 1,
                              label=label)
        for n, c in ((128, "C0"), (256, "C1")):
            ax[1, j].axhline(40.0 / n, color=c, ls=":", lw=0.8)
            ax[1, j].axhline(0.75 * 40.0 / n, color=c, ls="-.", lw=0.6)
        ax[1, j].set(xlim=(44, 55), ylim=(0.08, 1.5), yscale="log", xlabel=r"$\tau$",
                     ylabel=r"cluster width $\sigma$ (HCS mean free paths)",
                     title="densest cluster's width (dotted: 1 cell, dash-dot: 0.75 cell; 128², 256²)")
        ax[1, j].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reference", action="append", default=[], help="STATE=SPEC (label after '|': STATE=SPEC|LABEL)")
    p.add_argument("--run", action="append", default=[], help="STATE:LABEL:N=SPEC")
    p.add_argument("--stop-only", action="append", default=[],
                   help="STATE:LABEL:N=SPEC: a run of a state without a reference, for where it stops (key stops)")
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "cluster_defaults.json"))
    p.add_argument("--figure", default=None, help="PNG (default: the JSON's name with .png)")
    p.add_argument("--note", default="")
    a = p.parse_args(argv)
    out = pathlib.Path(a.out)
    old = json.loads(out.read_text()) if out.exists() else {"states": {}}
    rec = {"note": a.note or old.get("note", ""), "load_average": list(os.getloadavg()), "states": old.get("states", {}),
           "stops": old.get("stops", {})}
    for kv in a.stop_only:  # where a run stops, with its peak density then (no reference: no errors)
        key, spec = kv.split("=", 1)
        s, label, n = key.split(":")
        r = fcc.read_run(spec)
        assert r["n_cells"] == int(n), (kv, r["n_cells"])
        h = r["history"]
        rec["stops"].setdefault(s, {})[label] = {
            k: r[k] for k in ("n_cells", "discretization", "flux", "status", "message", "t_reached", "peak_density",
                              "steps", "stepping_time_s")} | {
            "t_reached_with_default_stop": default_stop(r), "sigma_below_1_cell_at": crossing(r, 1.0),
            "stepping_s_to": {str(t): fcc.time_to(r, t) for t in (52.0, 53.0)},
            "n_max_at": {str(t): float(np.exp(np.interp(t, h["tau"], np.log(h["n_max"])))) for t in (50, 51, 52, 53)
                         if h["tau"][-1] >= t - 1e-9}}
    refs = {}
    for kv in a.reference:
        s, spec = kv.split("=", 1)
        spec, _, label = spec.partition("|")
        ref = fcc.read_any(spec)  # a run directory (DIR or DIR1+DIR2) or a stored reference (FILE.json:reference)
        refs[s] = (spec, ref)
        st = rec["states"].setdefault(s, {"runs": {}})
        st["reference"] = {k: v for k, v in ref.items() if k not in ("history", "frames")} | {
            "label": label or f"{ref['n_cells']}$^2$ {spec}",
            "n_max_at": {str(t): float(np.exp(np.interp(t, ref["history"]["tau"], np.log(ref["history"]["n_max"]))))
                         for t in (48, 50, 51, 52, 53) if ref["history"]["tau"][-1] >= t - 1e-9},
            "sigma_below_1_cell_at": crossing(ref, 1.0) if "cluster_width_cells" in ref["history"] else None,
            "width_history": fcc._thin({"tau": ref["history"]["tau"], "cluster_width": ref["history"]["cluster_width"]})}
    read = {}
    for kv in a.run:
        key, spec = kv.split("=", 1)
        s, label, n = key.split(":")
        if s not in refs:
            raise SystemExit(f"--run {kv}: no --reference {s}=... given")
        r = fcc.read_run(spec)
        assert r["n_cells"] == int(n), (kv, r["n_cells"])
        read[(s, label)] = r
        rr = row(r, refs[s][1], refs[s][0], spec)
        rr["width_history"] = fcc._thin({"tau": r["history"]["tau"], "cluster_width": r["history"]["cluster_width"]})
        rec["states"][s]["runs"][label] = rr
    for (s, label), r in read.items():  # "fv-cu-N" against "fv-auto-N" of the same state: the flux alone
        other = (s, label.replace("-cu-", "-auto-"))
        if "-cu-" in label and other in read:
            rec["states"][s]["runs"][label]["errors_vs_fv_auto"] = fcc.errors(r, read[other])["max_abs"]
    out.write_text(json.dumps(rec, indent=1))
    figure(rec, pathlib.Path(a.figure) if a.figure else out.with_suffix(".png"))
    for s, st in rec["states"].items():
        print(f"{s}: reference {st['reference']['label']}")
        for label, r in st["runs"].items():
            e = r["errors_vs_reference"]
            print(f"  {label:24s} {r['status']:10s} tau {r['t_reached']:.4g}  {r['steps']} steps {r['stepping_time_s']:.0f} s "
                  f"(to 52: {r['stepping_s_to']['52.0']}) check {r['check']}")
            for w, v in e.items():
                if v.get("n_max") is not None:
                    print(f"      {w:8s} n {100 * v['n_max']:6.2f} %  w {100 * v['w_rms']:5.2f} %  vort "
                          f"{100 * (v['vorticity_rms'] or float('nan')):5.2f} %  T {100 * v['T_mean']:5.2f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
