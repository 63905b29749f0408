"""Accuracy of the 2D box on an early-collapsing noise realisation (issue 14; seed 13).

Reads finished ``granhydro run`` directories (history.json, run.json, summary.json) of the collapse case
started from one noise state and compares them with a reference history made of pieces, each
``DIR`` joined by ``:`` (a later piece replaces the earlier ones from its first tau on), e.g. the 256^2
finite-volume run up to tau = 40 and, from its tau = 40 frame resampled band-limited through
``initial.mode = "file"``, a 384^2 finite-volume run::

    nice -n 10 python scripts/cluster_early.py --reference /tmp/cs/fv256:/tmp/cs/fv384_40 \\
        --run fv128=/tmp/cs/fv128 --label "fv128=128^2 finite volume, default" --run sp128=/tmp/cs/sp128 ... \\
        --key early_collapse --out benchmarks/cluster_sensitivity.json --figure benchmarks/cluster_early.png

Per run it records: the status, tau reached and the stop message; stepping time and steps; the peak
density n_max at tau = 44, 48, ..., 53; the tau at which the densest cluster's width sigma (history
``cluster_width_cells``) first falls below 1.5, 1, 0.9, 0.75 and 0.5 cells (where a run with
``scene.min_cluster_cells`` = that value would have stopped ``unresolved``); and the max relative
difference from the reference of n_max, rms |w| (``w_rms``), rms vorticity and mean T over tau <= 48,
48-51, 48-52 and 52-53 (on the run's samples inside the reference's range; the reference interpolated
linearly, n_max in log), with the tau range actually covered.  The figure shows the n_max histories.
"""

from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

QUANTITIES = {"n_max": "n_max", "w_rms": "w_rms", "vorticity_rms": "vorticity_rms", "T_mean": "T_mean"}
WINDOWS = {"tau<=48": (0.0, 48.0), "48-51": (48.0, 51.0), "48-52": (48.0, 52.0), "52-53": (52.0, 53.0)}
TAUS = (44.0, 48.0, 49.0, 50.0, 51.0, 52.0, 52.5, 53.0)
WIDTHS = (1.5, 1.0, 0.9, 0.75, 0.5)


def _history(d: str) -> dict:
    h = json.loads((pathlib.Path(d) / "history.json").read_text())
    keys = ("tau", *QUANTITIES, "cluster_width_cells", "density_contrast_max")
    return {k: np.asarray(h[k], dtype=float) for k in keys}


def reference_history(spec: str) -> dict:
    """The composite reference of ``DIR:DIR2:...`` (each later piece from its own first tau on)."""
    ref: dict | None = None
    for d in spec.split(":"):
        h = _history(d)
        if ref is None:
            ref = h
            continue
        t0 = h["tau"][0]
        keep = ref["tau"] < t0 - 1e-9
        ref = {k: np.concatenate([ref[k][keep], h[k]]) for k in ref if k in h}
    return ref


def _interp(ref: dict, key: str, t: np.ndarray) -> np.ndarray:
    if key == "n_max":
        return np.exp(np.interp(t, ref["tau"], np.log(ref[key])))
    return np.interp(t, ref["tau"], ref[key])


def run_row(d: str, ref: dict | None) -> dict:
    """The record of one run ``DIR[:DIR2...]`` (pieces as for the reference; status from the last one)."""
    pieces = [pathlib.Path(x) for x in d.split(":")]
    p = pieces[-1]
    h = reference_history(d)
    run = json.loads((p / "run.json").read_text())
    summs = [json.loads((q / "summary.json").read_text()) for q in pieces if (q / "summary.json").exists()]
    summ = summs[-1] if summs else {}
    tau = h["tau"]
    row = {"dirs": [str(q) for q in pieces], "scene": {k: run["case"]["scene"].get(k) for k in
                                                      ("n_cells", "discretization", "variables", "flux",
                                                       "min_cluster_cells")},
           "run": {k: run["case"]["run"].get(k) for k in ("t_end", "cfl", "n_samples")},
           "initial": [json.loads((q / "run.json").read_text())["case"].get("initial") for q in pieces],
           "status": run.get("status"), "t_reached": run.get("t_reached"), "message": run.get("message"),
           "steps": sum(x.get("run", {}).get("steps") or 0 for x in summs),
           "stepping_time_s": sum(x.get("stepping_time_s") or 0.0 for x in summs),
           "rejected_steps": summ.get("run", {}).get("rejected_steps")}
    row["n_max_at"] = {f"{t:g}": (float(np.exp(np.interp(t, tau, np.log(h["n_max"])))) if tau[0] <= t <= tau[-1]
                                  else None) for t in TAUS}
    w = h["cluster_width_cells"]
    dense = h["density_contrast_max"] > 2.0
    row["tau_width_below_cells"] = {f"{c:g}": (float(tau[np.argmax(dense & (w < c))]) if np.any(dense & (w < c))
                                               else None) for c in WIDTHS}
    if ref is not None:
        errs = {}
        for name, (a, b) in WINDOWS.items():
            sel = (tau >= a - 1e-9) & (tau <= b + 1e-9) & (tau <= ref["tau"][-1] + 1e-9)
            if not np.any(sel):
                errs[name] = None
                continue
            e = {q: float(np.max(np.abs(h[k][sel] / _interp(ref, k, tau[sel]) - 1.0))) for q, k in QUANTITIES.items()}
            e["tau_covered"] = [float(tau[sel][0]), float(tau[sel][-1])]
            errs[name] = e
        row["errors_vs_reference"] = errs
    return row


def figure(path: str, ref: dict, rows: dict, ref_label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 6.2))
    ax.semilogy(ref["tau"], ref["n_max"], "k-", lw=2.5, alpha=0.4, label=ref_label)
    for key, (d, row) in rows.items():
        label = row["label"]
        h = reference_history(d)
        style = "--" if "spectral" in label else "-"
        ax.semilogy(h["tau"], h["n_max"], style, lw=1.2, label=label)
        sel = h["tau"] >= 44.0
        bx.plot(h["tau"][sel], 100.0 * (h["n_max"][sel] / _interp(ref, "n_max", h["tau"][sel]) - 1.0), style, lw=1.2,
                label=label)
    for a in (ax, bx):
        a.set_xlim(44.0, 54.0)
        a.axvspan(48.0, 52.0, color="0.92", zorder=0)
        a.set_xlabel(r"$\tau$ (HCS collision times)")
    ax.set_ylim(1.5, 60.0)
    ax.set_ylabel(r"peak density $n_{max}/n_H$")
    bx.set_ylabel(r"$n_{max}$ relative to the reference (%)")
    bx.axhline(10.0, color="0.5", lw=0.8, ls=":")
    bx.axhline(-10.0, color="0.5", lw=0.8, ls=":")
    bx.set_ylim(-40.0, 25.0)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7.5, loc="lower center", ncol=3, frameon=False)
    fig.suptitle("Early-collapsing noise realisation (seed 13), Fig. 7 mixture, L = 40: grey band = issue 14's "
                 "10 % window", fontsize=9)
    fig.tight_layout(rect=(0, 0.17, 1, 1))
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", required=True, help="DIR[:DIR2...] (module docstring)")
    ap.add_argument("--reference-label", default="reference")
    ap.add_argument("--run", action="append", default=[], help="KEY=DIR[:DIR2...] (KEY: a short name, no dots)")
    ap.add_argument("--label", action="append", default=[], help="KEY=TEXT: the run's description and legend")
    ap.add_argument("--key", default="early_collapse")
    ap.add_argument("--note", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--figure")
    a = ap.parse_args()
    ref = reference_history(a.reference)
    labels = dict(x.split("=", 1) for x in a.label)
    rows = {key: (d, {"label": labels.get(key, key), **run_row(d, ref)}) for key, d in (r.split("=", 1) for r in a.run)}
    out = pathlib.Path(a.out)
    data = json.loads(out.read_text()) if out.exists() else {}
    data[a.key] = {"note": a.note, "reference": {"label": a.reference_label, "pieces": a.reference.split(":"),
                                                 "tau_end": float(ref["tau"][-1]),
                                                 "n_max_at": {f"{t:g}": (float(_interp(ref, "n_max", np.array([t]))[0])
                                                                         if t <= ref["tau"][-1] else None)
                                                              for t in TAUS}},
                   "runs": {key: row for key, (_, row) in rows.items()}}
    out.write_text(json.dumps(data, indent=1) + "\n")
    if a.figure:
        figure(a.figure, ref, rows, a.reference_label)


if __name__ == "__main__":
    main()
