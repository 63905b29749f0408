"""First result on a fresh clone: each bundled case with an empty numba cache, timed from process start.

For every ``cases/*.toml`` this runs ``granhydro run CASE --out TMP`` in a subprocess whose numba cache
(``NUMBA_CACHE_DIR``) is an empty temporary folder, as on a fresh clone (every ``cache=True`` function
compiles, py-pde's and rocket-fft's included), and measures:

* ``first_result_s``: process start to the first result on disk. That is the run's summary.json (dsmc.json),
  for a time-dependent run the first stored sample after its start time (history.json, written
  atomically at every stored frame), for a DSMC run its provisional estimates with SEs after the
  first sampling blocks (provisional.json), or for a DSMC column the Navier-Stokes prediction of the
  same case (navier_stokes.json, written before the DSMC starts), whichever comes first;
* ``first_estimate_s`` (``_cpu_s``, ``first_estimate_file``): the same without the Navier-Stokes preview,
  i.e. the first estimate of the run's own model (``appeared``: when each file first appeared);
* ``wall_s``: process start to exit;
* ``compile_time_s``, ``stepping_time_s``: what the run printed (summary.json);
* ``first_result_cpu_s``, ``process_cpu_s``: CPU seconds (user + system) of the run's process at its first
  result and at its end (psutil). Compilation is single-threaded CPU work, so on a loaded machine
  these say more about an idle machine's wall time than the wall times do;
* ``numba_compile_s``: all numba compilation in the process (top-level ``numba:compile`` events of
  numba's event API, recorded by the wrapper that calls the CLI; for a run ended after its first result,
  the compilation up to then, ``partial``). ``compile_hidden_s`` =
  numba_compile_s - compile_time_s (clipped at 0) is the compilation the printed number leaves out.

Before each case a fixed numpy workload is timed in the same process (``numpy_reference_s``: 10 x (LU
solve 300x300 + fft2 256^2), as in bench_growth_1d.py). The machine is shared with other jobs, so
compare ``*_ratio`` = seconds / numpy_reference_s across runs and machines.

``--src DIR`` times another checkout (e.g. the parent commit: ``git worktree``-free, any ``src``
folder), ``--label`` names the run; results of several labels accumulate in the JSON.
Writes benchmarks/first_result.json and benchmarks/first_result.png. Not a timed test: ~1 min per
case on an idle 2-core machine, several minutes per case on a loaded one.

    python scripts/bench_first_result.py --label after
    python scripts/bench_first_result.py --label before --src /path/to/old/checkout/src
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))  # scripts/_bench.py, also when a test imports this file
from _bench import reference_solve_fft as numpy_reference  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
PLOTTED = ("before", "after")  # labels drawn in the figure (others stay in the JSON)

WRAPPER = r"""
import json, sys, time
from numba.core import event as ev
rec_cm = ev.install_recorder("numba:compile")
rec = rec_cm.__enter__()

class _Partial(ev.Listener):  # the total so far, rewritten after each top-level compile (a run ended early keeps it)
    depth, start, total = 0, 0.0, 0.0
    def on_start(self, e):
        if self.depth == 0:
            self.start = time.perf_counter()
        self.depth += 1
    def on_end(self, e):
        self.depth -= 1
        if self.depth == 0:
            self.total += time.perf_counter() - self.start
            json.dump({"numba_compile_s": self.total, "partial": True, "process_cpu_s_at_last_compile": time.process_time()},
                      open(sys.argv[3], "w"))
ev.register("numba:compile", _Partial())
from granhydro.cli import main
code = 0
try:
    code = main(["run", sys.argv[1], "--out", sys.argv[2], *sys.argv[4:]])
except SystemExit as exc:
    code = exc.code
rec_cm.__exit__(None, None, None)
depth, start, total = 0, 0.0, 0.0
for ts, e in rec.buffer:
    if e.is_start:
        if depth == 0:
            start = ts
        depth += 1
    else:
        depth -= 1
        if depth == 0:
            total += ts - start
json.dump({"numba_compile_s": total, "exit_code": code, "process_cpu_s": time.process_time()},
          open(sys.argv[3], "w"))
"""


PREVIEW = "navier_stokes.json"  # a DSMC column's Navier-Stokes prediction, written before its DSMC starts


def _result_file(out: pathlib.Path, provisional: bool = False):
    """The run's result record: summary.json (hydro scenes, transport) or dsmc.json (DSMC), if written
    (``provisional``: also a DSMC run's provisional.json)."""
    for name in ("summary.json", "dsmc.json", *(("provisional.json",) if provisional else ())):
        if (out / name).is_file():
            return out / name
    return None


def _first_sample_after_start(hist_file: pathlib.Path) -> bool:
    try:
        h = json.loads(hist_file.read_text())
    except (OSError, ValueError):
        return False
    t = h.get("tau", h.get("times", []))
    return len(t) >= 2 and t[-1] > t[0]


def _cpu(ps) -> float | None:
    try:
        t = ps.cpu_times()
        return t.user + t.system
    except Exception:  # noqa: BLE001 - the process ended between poll and read
        return None


def run_case(case: pathlib.Path, src: pathlib.Path, timeout: float, overrides=(), stop_after_first: float = -1.0) -> dict:
    with tempfile.TemporaryDirectory(prefix="first_result_") as tmp:
        tmp = pathlib.Path(tmp)
        out, stats = tmp / "out", tmp / "stats.json"
        env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": str(tmp / "numba_cache"), "MPLBACKEND": "Agg"}
        env.pop("NUMBA_DISABLE_JIT", None)
        t0 = time.perf_counter()
        sets = [arg for o in overrides for arg in ("--set", o)]
        proc = subprocess.Popen([sys.executable, "-c", WRAPPER, str(case), str(out), str(stats), *sets], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, cwd=str(src.parent))
        import psutil

        ps = psutil.Process(proc.pid)
        first = first_cpu = first_file = None
        appeared = {}  # each result file: (wall s, CPU s) when it first appeared
        killed = False
        while proc.poll() is None:
            for name in ("summary.json", "dsmc.json", "provisional.json", PREVIEW):
                if name not in appeared and (out / name).is_file():
                    appeared[name] = (time.perf_counter() - t0, _cpu(ps))
            if "history.json" not in appeared and _first_sample_after_start(out / "history.json"):
                appeared["history.json"] = (time.perf_counter() - t0, _cpu(ps))
            if first is None and appeared:
                first_file, (first, first_cpu) = min(appeared.items(), key=lambda kv: kv[1][0])
            now = time.perf_counter() - t0
            # a run ended early is ended after its first *estimate* (a DSMC's provisional SEs), not its preview
            estimates = [v[0] for k, v in appeared.items() if k != PREVIEW]
            if now > timeout or (estimates and 0 <= stop_after_first < now - min(estimates)):
                proc.kill()
                killed = True
                break
            time.sleep(0.05)
        wall = time.perf_counter() - t0
        log = proc.stdout.read().decode(errors="replace") if proc.stdout else ""
        if first is None and _result_file(out) is not None:
            first = wall
        est = {k: v for k, v in appeared.items() if k != PREVIEW}
        first_est = min(est.items(), key=lambda kv: kv[1][0]) if est else None
        row = {"case": case.name + "".join(f" {o}" for o in overrides), "wall_s": wall,
               "first_result_file": first_file, "loadavg_end": list(os.getloadavg()),
               "first_result_s": first, "first_result_cpu_s": first_cpu, "exit_code": proc.returncode,
               "stopped_after_first_result": killed and first is not None,
               "appeared": {k: {"wall_s": v[0], "cpu_s": v[1]} for k, v in appeared.items()},
               # the first estimate of the run's own model (for a DSMC column: its provisional SEs, after
               # the Navier-Stokes preview)
               "first_estimate_file": first_est[0] if first_est else None,
               "first_estimate_s": first_est[1][0] if first_est else None,
               "first_estimate_cpu_s": first_est[1][1] if first_est else None}
        res = _result_file(out)
        summary = json.loads(res.read_text()) if res is not None else {}
        if res is None and (out / "provisional.json").is_file():  # ended after its first result: what it printed then
            summary = {"compile_time_s": json.loads((out / "provisional.json").read_text()).get("compile_time_s")}
        row["status"] = summary.get("status")
        row["compile_time_s"] = summary.get("compile_time_s")
        row["stepping_time_s"] = summary.get("stepping_time_s")
        if stats.is_file():
            row.update(json.loads(stats.read_text()))
            printed = row["compile_time_s"] or 0.0
            row["compile_hidden_s"] = max(0.0, row["numba_compile_s"] - printed)
        row["log_tail"] = log.strip().splitlines()[-3:]
        return row


def _commit(src: pathlib.Path) -> str | None:
    """The git commit of the checkout that holds ``src`` (None outside git), and whether it had changes."""
    try:
        head = subprocess.run(["git", "-C", str(src), "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--", "."], capture_output=True,
                               text=True, check=True).stdout.strip()
        return head + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return None


def plot(data: dict, path: pathlib.Path) -> None:
    data = {**data, "runs": {k: v for k, v in data["runs"].items() if k in PLOTTED}}
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(data["runs"])
    cases = sorted({r["case"] for lab in labels for r in data["runs"][lab]["cases"]})
    fig, axs = plt.subplots(1, 2, figsize=(13, 0.45 * len(cases) + 4.2), sharey=True)
    h = 0.8 / max(len(labels), 1)
    for i, lab in enumerate(labels):
        rows = {r["case"]: r for r in data["runs"][lab]["cases"]}
        ref = data["runs"][lab]["numpy_reference_s"]
        y = np.arange(len(cases)) + (i - (len(labels) - 1) / 2) * h
        first = [rows[c].get("first_result_cpu_s") or np.nan if c in rows else np.nan for c in cases]
        first_wall = [rows[c]["first_result_s"] or np.nan if c in rows else np.nan for c in cases]
        comp = [rows[c].get("numba_compile_s", np.nan) if c in rows else np.nan for c in cases]
        printed = [rows[c].get("compile_time_s") or 0.0 if c in rows else np.nan for c in cases]
        col = f"C{i}"  # one colour per label in both panels
        axs[0].barh(y, first, height=h, color=col, label=f"{lab}: CPU s of the run to its first result")
        axs[0].plot(first_wall, y, "o", mfc="none", color=col,
                    label=f"{lab}: wall s (numpy reference {ref:.2f} s: loaded machine)")
        est = [rows[c].get("first_estimate_cpu_s") if c in rows and rows[c].get("first_estimate_file") not in
               (None, rows[c].get("first_result_file")) else None for c in cases]
        if any(e is not None for e in est):  # a DSMC column: its Navier-Stokes preview first, then its own estimates
            axs[0].plot([np.nan if e is None else e for e in est], y, "x", ms=8, color=col,
                        label=f"{lab}: CPU s to its own first estimate "
                              "(DSMC column: provisional SEs)")
        axs[1].barh(y, comp, height=h, color=col, alpha=0.35, label=f"{lab}: all numba compilation (wall)")
        axs[1].barh(y, printed, height=h * 0.45, color=col, edgecolor="k", lw=0.5,
                    label=f"{lab}: printed compile_time_s (none: run ended after its first result)")
    axs[0].axvline(10.0, color="k", ls="--", lw=1, label="target 10 s")
    axs[0].set_yticks(np.arange(len(cases)), cases)
    axs[0].set_xlabel("first result after process start [s] (fresh clone: empty numba cache)")
    axs[0].set_xscale("log")
    axs[1].set_xlabel("compile time [s]")
    for ax in axs:  # legends below the axes: they hide no bar
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, frameon=False)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(f"first result per bundled case, {data['machine']} (loaded machine: see numpy reference)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--src", type=pathlib.Path, default=ROOT / "src", help="the src folder of the checkout to time")
    p.add_argument("--label", default="after", help="name of this run in the JSON (e.g. before, after)")
    p.add_argument("--cases", nargs="*", help="case file names under cases/ (default: all *.toml); NAME.toml:KEY=VALUE "
                   "adds a --set override (e.g. hcs_1d_longitudinal.toml:scene.discretization=spectral)")
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per case before it is killed")
    p.add_argument("--stop-after-first", type=float, default=-1.0,
                   help="end a run this many seconds after its first result (long runs; < 0: let it finish)")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "benchmarks" / "first_result.json")
    a = p.parse_args(argv)
    specs = a.cases or sorted(p.name for p in (ROOT / "cases").glob("*.toml"))
    cases = [(ROOT / "cases" / c.split(":")[0], [o for o in c.split(":")[1:] if o]) for c in specs]
    data = json.loads(a.out.read_text()) if a.out.is_file() else {}
    data.setdefault("runs", {})
    data["machine"] = f"{platform.machine()}, {os.cpu_count()} cores"
    data["method"] = ("subprocess `granhydro run CASE` with an empty NUMBA_CACHE_DIR; "
                      "first_result_s = to summary.json or the first stored sample after the start; "
                      "numba_compile_s = all numba compilation in the process (numba event API)")
    refs, rows = [], []
    for case, overrides in cases:
        refs.append(numpy_reference())
        load = list(os.getloadavg())
        row = run_case(case, a.src.resolve(), a.timeout, overrides, a.stop_after_first)
        row["numpy_reference_s"] = refs[-1]
        row["loadavg_start"] = load
        for key in ("first_result_s", "wall_s", "compile_time_s", "numba_compile_s", "first_result_cpu_s", "process_cpu_s"):
            if row.get(key) is not None:
                row[key.replace("_s", "_ratio")] = row[key] / refs[-1]
        rows.append(row)
        print(f"{row['case']:26s} first result {row['first_result_s'] or float('nan'):7.2f} s (cpu "
              f"{row['first_result_cpu_s'] or float('nan'):6.2f} s)  wall {row['wall_s']:7.2f} s"
              f"  printed compile {row['compile_time_s'] or 0:6.2f} s  all numba compile "
              f"{row.get('numba_compile_s', float('nan')):6.2f} s  (numpy ref {refs[-1]:.3f} s)", flush=True)
    prev = data["runs"].get(a.label, {}).get("cases", [])
    merged = {r["case"]: r for r in prev}
    merged.update({r["case"]: r for r in rows})
    data["runs"][a.label] = {"src": str(a.src), "numpy_reference_s": statistics.median(
        [r["numpy_reference_s"] for r in merged.values()]), "cases": sorted(merged.values(), key=lambda r: r["case"]),
        "stop_after_first_s": a.stop_after_first, "commit": _commit(a.src)}
    # the same rows by case name, for markers such as first_result.json:runs.after.by_case[NAME].first_result_cpu_s
    data["runs"][a.label]["by_case"] = {r["case"]: r for r in data["runs"][a.label]["cases"]}
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(data, indent=1))
    plot(data, a.out.with_suffix(".png"))
    print(f"wrote {a.out} and {a.out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
