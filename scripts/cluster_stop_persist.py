"""Where the 2D box's cluster-width stop fires, against its persistence (scene.cluster_stop_persist).

The stop ("unresolved") fires once the densest cluster is narrower than scene.min_cluster_cells = 1 cell.
On the plateau where a collapsing cluster's width is pinned at the grid (sigma 0.95-1.1 cells), the first
narrow sample is set by small differences: one narrow sample, then wide ones again, decided the stop time of
early-collapsing states.  This script reads runs made past the stop (scene.min_cluster_cells = 0, or runs
made with the default) and applies the stop rule of granhydro.hydro.scenes.box2d.cluster_stop_time for
several persistence times, recording for each: the stop time, the peak density there, and, where a
converged reference history is given, the peak-density error at the stop.

    PYTHONPATH=src python scripts/cluster_stop_persist.py \\
        --run s11-128=/tmp/c14/fv128_s11 --run s13-256=/tmp/c14/fv256_s13 ... \\
        --default s11-128=/tmp/c14/def128_s11 --default s11-256=/tmp/c14/def256_s11 \\
        --reference s11=benchmarks/cluster_collapse.json:reference_history

``--default LABEL=DIR``: a run made with the default stop; its status, stop time, peak density, steps and
stepping time are recorded as they are (the bundled case's figures).  Writes
benchmarks/cluster_stop_persist.json and .png (``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
PERSIST = (0.0, 0.1, 0.2, 0.3, 0.5)


def _history(d: pathlib.Path) -> dict:
    return json.loads((d / "history.json").read_text())


def _reference(spec: str) -> dict:
    f, key = spec.rsplit(":", 1)
    return json.loads((ROOT / f if not os.path.isabs(f) else pathlib.Path(f)).read_text())[key]


def evaluate(h: dict, ref: dict | None) -> dict:
    from granhydro.hydro.scenes.box2d import cluster_stop_time
    t = np.asarray(h["tau"], float)
    n = np.asarray(h["n_max"], float)
    out = {"t_end": float(t[-1]), "sample_interval": float(np.median(np.diff(t[-50:])))}
    for p in PERSIST:
        ts = cluster_stop_time(h["tau"], h["cluster_width_cells"], h["density_contrast_max"], 1.0, p)
        row = {"stop": ts, "peak_n": float(np.interp(ts, t, n)) if ts is not None else None}
        if ts is not None and ref is not None:
            tr, nr = np.asarray(ref["tau"], float), np.asarray(ref["n_max"], float)
            if ts <= tr[-1]:
                row["peak_n_error_vs_reference"] = float(np.interp(ts, t, n) / np.exp(np.interp(ts, tr, np.log(nr))) - 1)
        out["persist_" + f"{p:g}".replace(".", "_")] = row
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--run", action="append", default=[], help="LABEL=DIR, LABEL = STATE-N (a run past the stop)")
    ap.add_argument("--default", action="append", default=[], help="LABEL=DIR, a run made with the default stop")
    ap.add_argument("--reference", action="append", default=[], help="STATE=FILE.json:KEY (a reference history)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "cluster_stop_persist.json"))
    a = ap.parse_args(argv)
    from granhydro.hydro.scenes.box2d import CLUSTER_STOP_PERSIST, MIN_CLUSTER_CELLS
    refs = {k: _reference(v) for k, v in (s.split("=", 1) for s in a.reference)}
    doc = {"what": __doc__.split("\n")[0], "persist": list(PERSIST), "default_persist": CLUSTER_STOP_PERSIST,
           "min_cluster_cells": MIN_CLUSTER_CELLS, "load_average": list(os.getloadavg()), "runs": {}, "defaults": {},
           "note": "states: s11 = cases/states/hcs_2d_collapse_noise.h5 (bundled); s13, s15 = scripts/make_noise_state.py "
                   "--seed 13/15 --n-cells 128 (early-collapsing); runs: cases/hcs_2d_collapse.toml (finite volume, "
                   "flux auto) at N^2 with scene.min_cluster_cells = 0; the s11 reference is the stored 512^2 history "
                   "of benchmarks/cluster_collapse.json"}
    hists = {}
    for spec in a.run:
        label, d = spec.split("=", 1)
        h = _history(pathlib.Path(d))
        hists[label] = h
        doc["runs"][label] = evaluate(h, refs.get(label.split("-")[0]))
    for spec in a.default:
        label, d = spec.split("=", 1)
        s = json.loads((pathlib.Path(d) / "summary.json").read_text())
        doc["defaults"][label] = {k: s.get(k) for k in ("status", "message", "t_reached", "peak_density", "steps",
                                                          "stepping_time_s", "compile_time_s")}
        hists.setdefault(label + " (default)", _history(pathlib.Path(d)))
    out = pathlib.Path(a.out)
    out.write_text(json.dumps(doc, indent=1))
    for label, r in doc["runs"].items():
        print(label, r)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = list(doc["runs"])
    fig, axes = plt.subplots(1, len(labels), figsize=(3.6 * len(labels), 3.4), constrained_layout=True, squeeze=False)
    for ax, label in zip(axes[0], labels):
        h = hists[label]
        t = np.asarray(h["tau"])
        m = t > 50.0
        ax.plot(t[m], np.asarray(h["cluster_width_cells"])[m], "k.-", ms=3, lw=0.8, label="cluster width σ")
        ax.axhline(1.0, color="0.5", ls="--", lw=1, label="min_cluster_cells = 1")
        for p, c in zip(PERSIST, plt.cm.viridis(np.linspace(0, 0.9, len(PERSIST)))):
            ts = doc["runs"][label]["persist_" + f"{p:g}".replace(".", "_")]["stop"]
            if ts is not None:
                ax.axvline(ts, color=c, lw=1.2, label=f"stop, persist {p:g}")
        ax.set_xlabel("τ (HCS collision times)")
        ax.set_ylabel("σ (cells)")
        ax.set_ylim(0.6, 1.6)
        ax.set_title(label, fontsize=9)
    axes[0][0].legend(fontsize=7)
    fig.savefig(out.with_suffix(".png"), dpi=130)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
