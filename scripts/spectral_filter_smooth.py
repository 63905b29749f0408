"""The spectral filter on the bundled (seed-11, late-collapsing) state: does it keep the stored accuracy?

Reads finished ``granhydro run`` directories of ``cases/hcs_2d_collapse.toml`` in the Fourier box (log rows,
``scene.min_cluster_cells = 0``) and compares their peak density n_max with the log-row 256^2 history stored
in ``benchmarks/spectral_log.json`` (``histories.log_256``, no filter) over tau <= 48, 48-52 and 52-53 (max
|relative difference| on the run's samples, the stored history interpolated linearly), next to the same
numbers of the stored unfiltered 128^2 run (``runs.log_128.max_rel_diff_vs_log_256``).  Writes key
``spectral_filter_smooth`` of ``benchmarks/cluster_sensitivity.json``::

    python scripts/spectral_filter_smooth.py --run exp16_128=DIR --label "exp16_128=128^2, exp16" ...
"""

from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
WINDOWS = {"tau<=48": (0.0, 48.0), "48-52": (48.0, 52.0), "52-53": (52.0, 53.0)}
TAUS = (48.0, 50.0, 52.0, 53.0)


def compare(d: str, ref: dict) -> dict:
    h = json.loads((pathlib.Path(d) / "history.json").read_text())
    s = json.loads((pathlib.Path(d) / "summary.json").read_text())
    t, n = np.asarray(h["tau"], float), np.asarray(h["n_max"], float)
    rt, rn = np.asarray(ref["tau"], float), np.asarray(ref["n_max"], float)
    err = {}
    for w, (a, b) in WINDOWS.items():
        m = (t >= a) & (t <= b) & (t <= rt[-1])
        err[w] = float(np.max(np.abs(n[m] / np.interp(t[m], rt, rn) - 1.0))) if m.any() else None
    return {"status": s["status"], "t_reached": s["t_reached"], "steps": s["run"]["steps"],
            "stepping_time_s": s.get("stepping_time_s"), "spectral_filter": s["run"].get("spectral_filter"),
            "dealias": s["run"].get("dealias"), "n_cells": s["grid"]["n_cells"][0],
            "n_max_at": {f"{x:g}": (float(np.interp(x, t, n)) if x <= t[-1] else None) for x in TAUS},
            "n_max_max_rel_diff_vs_stored_log_256": err}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", default=[], help="KEY=DIR")
    ap.add_argument("--label", action="append", default=[], help="KEY=TEXT")
    ap.add_argument("--note", default="")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "cluster_sensitivity.json"))
    a = ap.parse_args()
    stored = json.loads((ROOT / "benchmarks" / "spectral_log.json").read_text())
    ref = stored["histories"]["log_256"]
    labels = dict(x.split("=", 1) for x in a.label)
    runs = {k: {"label": labels.get(k, k), "dir": d, **compare(d, ref)} for k, d in (r.split("=", 1) for r in a.run)}
    s128 = stored["runs"]["log_128"]["max_rel_diff_vs_log_256"]
    out = pathlib.Path(a.out)
    data = json.loads(out.read_text()) if out.exists() else {}
    data["spectral_filter_smooth"] = {
        "note": a.note, "reference": "benchmarks/spectral_log.json histories.log_256 (log rows, 2/3 rule, no filter)",
        "stored_log_128_no_filter": {k: v for k, v in s128.items() if k.startswith("n_max")}, "runs": runs}
    out.write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
