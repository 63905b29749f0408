"""Benchmark: the first result of every bundled case, as a user gets it from the command line.

Each case in ``cases/*.toml`` (and, with ``--sweeps``, the bundled sweep specs named on the command
line) runs as ``python -m granhydro.cli run CASE --out DIR`` in a fresh subprocess, twice: the
first run may compile numba kernels into the on-disk cache (with ``--cold`` into an empty cache,
``NUMBA_CACHE_DIR``, as on a fresh clone), the second loads them.  For each run
the wall time of the whole process (imports, compilation, stepping, figures) is recorded, with the
compile and stepping times the run reports in its ``summary.json`` and that file's headline numbers
(growth-rate errors, DSMC temperature ratio and its standard error, stop time and peak density,
segregation verdict).  ``--cold`` records go under ``<case>_cold``.  A fixed numpy workload timed in the same run (``numpy_reference_s``) gives a
machine-independent ratio.  The docs and the case-file comments quote their run times and expected
results from the JSON this writes (``benchmarks/cases.json``), never from memory.

    PYTHONPATH=src python scripts/bench_cases.py [--cold] [--cases a.toml b.toml] [--sweeps growth_rate_map.toml]

Not a timed test.  The machine may be shared: ``load_average`` is recorded at the start and end.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))  # scripts/_bench.py, also when a test imports this file
from _bench import reference_sort_matmul as numpy_reference  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]




def _cli(args: list[str], cache_dir: str | None = None) -> tuple[float, int, str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    if cache_dir is not None:  # numba's on-disk cache: an empty one is a fresh clone's first run
        env["NUMBA_CACHE_DIR"] = cache_dir
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "granhydro.cli", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True)
    return time.perf_counter() - t0, proc.returncode, proc.stdout + proc.stderr


def _headline(summary, depth: int = 0):
    """summary.json without its long arrays (histories, profiles), so the record stays small."""
    if isinstance(summary, dict):
        return {k: _headline(v, depth + 1) for k, v in summary.items()
                if not (isinstance(v, list) and len(v) > 24) and depth < 4}
    return summary


def bench_case(case: pathlib.Path, tmp: pathlib.Path, repeats: int, cold: bool = False) -> dict:
    rec = {"case": str(case.relative_to(ROOT)), "runs": [], "load_average_at_start": list(os.getloadavg()),
           "numpy_reference_s": numpy_reference()}
    for i in range(repeats):
        out = tmp / f"{case.stem}_{i}"
        wall, rc, text = _cli(["run", str(case), "--out", str(out), "--overwrite"],
                              cache_dir=str(tmp / f"numba_cache_{case.stem}") if cold else None)
        run = {"process_wall_s": wall, "exit_code": rc, "output_tail": text.strip().splitlines()[-12:]}
        for name in ("summary.json", "dsmc.json"):  # the dsmc scene writes dsmc.json
            if (out / name).is_file():
                run["summary"] = _headline(json.loads((out / name).read_text()))
                break
        rec["runs"].append(run)
        print(f"{case.name} run {i}: {wall:.1f} s, exit {rc}", flush=True)
    rec["cold_cache"] = cold
    rec["first_s"], rec["cached_s"] = rec["runs"][0]["process_wall_s"], rec["runs"][-1]["process_wall_s"]
    # machine-independent: the times in units of the numpy reference workload timed with this case
    rec["first_over_reference"] = rec["first_s"] / rec["numpy_reference_s"]
    rec["cached_over_reference"] = rec["cached_s"] / rec["numpy_reference_s"]
    rec["result"] = rec["runs"][-1].get("summary", {})
    rec["load_average_at_end"] = list(os.getloadavg())
    return rec


def bench_sweep(spec: pathlib.Path, tmp: pathlib.Path) -> dict:
    out = tmp / f"sweep_{spec.stem}"
    wall, rc, text = _cli(["sweep", str(spec), "--out", str(out)])
    rec = {"spec": str(spec.relative_to(ROOT)), "process_wall_s": wall, "exit_code": rc,
           "output_tail": text.strip().splitlines()[-8:]}
    results = out / "results.json"
    if results.is_file():
        data = json.loads(results.read_text())
        rec.update({k: data[k] for k in ("computed", "cached", "failed", "wall_time_s", "workers") if k in data})
        rec.update({k: data[k] for k in ("points",) if k in data})
    table = out / "results.csv"
    if table.is_file():  # min/max of every numeric output column over the points
        import csv
        with open(table, newline="") as fh:
            rows = list(csv.DictReader(fh))
        rec["columns"] = {}
        for key in rows[0] if rows else ():
            vals = []
            for row in rows:
                try:
                    vals.append(float(row[key]))
                except (TypeError, ValueError):
                    pass
            if vals and len(vals) == len(rows):
                rec["columns"][key] = {"min": min(vals), "max": max(vals), "max_abs": max(map(abs, vals)),
                                       "count": len(vals)}
    print(f"sweep {spec.name}: {wall:.1f} s, exit {rc}", flush=True)
    return rec


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="*", help="case files (default: cases/*.toml)")
    ap.add_argument("--sweeps", nargs="*", default=[], help="sweep specs under cases/sweeps/ to run once each")
    ap.add_argument("--repeats", type=int, default=2, help="runs per case: the first may compile (default 2)")
    ap.add_argument("--cold", action="store_true", help="first run of each case in an empty numba cache "
                    "(NUMBA_CACHE_DIR), as on a fresh clone; the next runs reuse it")
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "cases.json"))
    a = ap.parse_args(argv)
    cases = [pathlib.Path(c).resolve() for c in a.cases] if a.cases else sorted((ROOT / "cases").glob("*.toml"))
    path = pathlib.Path(a.json)
    rec = json.loads(path.read_text()) if path.is_file() else {}
    rec.setdefault("cases", {})
    rec.setdefault("sweeps", {})
    rec.update({"numpy_reference_s": numpy_reference(),
                "numpy_reference": "median s of 5 x (sort 2^21 doubles + 400x400 matmul), timed in this run",
                "machine": platform.platform(), "python": platform.python_version(), "cores": os.cpu_count(),
                "load_average_at_start": list(os.getloadavg())})
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            key = case.stem + ("_cold" if a.cold else "")  # a cold record sits beside the warm one
            rec["cases"][key] = bench_case(case, pathlib.Path(tmp), a.repeats, a.cold)
        for spec in a.sweeps:
            p = (ROOT / "cases" / "sweeps" / spec).resolve()
            rec["sweeps"][p.stem] = bench_sweep(p, pathlib.Path(tmp))
    rec["load_average_at_end"] = list(os.getloadavg())
    path.write_text(json.dumps(rec, indent=1, default=float) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
