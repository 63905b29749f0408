"""What numba compiles in one bundled case on a fresh clone, in which order, and for how long.

Runs ``granhydro run CASE`` in a subprocess with an empty ``NUMBA_CACHE_DIR`` and records every
``numba:compile`` event of numba's event API (a compilation, not a load from the disk cache): the
function (module.qualname), its argument types, when it started (seconds after the CLI began), how
long it took, and whether it was nested in another compilation (a callee compiled while its caller
compiles). The table shows, per function, the number of signatures compiled and the top-level
seconds, so that what the scene does not need, what compiles with several signatures and one-off
setup done in numba stand out.

    python scripts/profile_compile.py hcs_1d_longitudinal.toml --set scene.discretization=spectral
    python scripts/profile_compile.py hcs_2d_clusters.toml --json /tmp/clusters_compile.json

``--stop-after S`` ends the run once S seconds have passed without a numba compilation (after the
first one; long runs such as DSMC: what compiles is then known). ``--warm`` reuses a persistent cache folder instead (second run: what still compiles).
Not a timed test; a run takes as long as the case's compile plus its stepping.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

WRAPPER = r"""
import json, os, sys, time, threading
t_start = time.perf_counter()
from numba.core import event as ev

events = []
class L(ev.Listener):
    def __init__(self):
        self.stack = []
    def on_start(self, e):
        d = e.data or {}
        disp = d.get("dispatcher")
        name = "?"
        if disp is not None:
            f = getattr(disp, "py_func", None)
            name = f"{getattr(f, '__module__', '?')}.{getattr(f, '__qualname__', repr(disp))}" if f else repr(disp)
        args = d.get("args")
        self.stack.append((name, str(tuple(args)) if args is not None else "", time.perf_counter()))
        if out_path:
            json.dump({"events": events, "compiling": True}, open(out_path + ".part", "w"))
    def on_end(self, e):
        name, args, t0 = self.stack.pop()
        events.append({"function": name, "args": args, "start_s": t0 - t_start,
                       "seconds": time.perf_counter() - t0, "depth": len(self.stack)})
        if out_path:
            json.dump({"events": events, "compiling": bool(self.stack)}, open(out_path + ".part", "w"))
out_path = sys.argv[3]
ev.register("numba:compile", L())
from granhydro.cli import main
code = 0
try:
    code = main(["run", sys.argv[1], "--out", sys.argv[2], *sys.argv[4:]])
except SystemExit as exc:
    code = exc.code
json.dump({"events": events, "exit_code": code, "process_cpu_s": time.process_time(),
           "wall_s": time.perf_counter() - t_start}, open(out_path, "w"))
"""


def _run(cmd, env, stats: pathlib.Path, timeout: float, stop_after: float):
    """Run the wrapper; with ``stop_after`` >= 0 kill it once no compilation is running and that many seconds
    passed since the last one began or ended (the wrapper rewrites ``stats``.part at each). Returns its output."""
    proc = subprocess.Popen(cmd, env=env, cwd=str(ROOT), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if stop_after < 0:
        out, _ = proc.communicate(timeout=timeout)
        return out
    part = stats.with_suffix(".json.part")
    t0 = time.perf_counter()
    while proc.poll() is None:
        now = time.perf_counter()
        last = part.stat().st_mtime if part.is_file() else None
        idle = last is not None and time.time() - last > stop_after
        if idle:
            try:
                idle = not json.loads(part.read_text()).get("compiling", False)
            except ValueError:  # being rewritten
                idle = False
        if now - t0 > timeout or idle:
            proc.kill()
            break
        time.sleep(0.1)
    out, _ = proc.communicate()
    return out


def profile(case: str, overrides=(), warm_cache: str | None = None, timeout: float = 1800.0,
            stop_after: float = -1.0) -> dict:
    with tempfile.TemporaryDirectory(prefix="profile_compile_") as tmp:
        tmp = pathlib.Path(tmp)
        cache = warm_cache or str(tmp / "numba_cache")
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "NUMBA_CACHE_DIR": cache, "MPLBACKEND": "Agg"}
        env.pop("NUMBA_DISABLE_JIT", None)
        stats = tmp / "events.json"
        sets = [arg for o in overrides for arg in ("--set", o)]
        cmd = [sys.executable, "-c", WRAPPER, str(ROOT / "cases" / case), str(tmp / "out"), str(stats), *sets]
        t0 = time.perf_counter()
        log = _run(cmd, env, stats, timeout, stop_after)
        wall = time.perf_counter() - t0
        if stats.is_file():
            data = json.loads(stats.read_text())
        else:
            part = stats.with_suffix(".json.part")
            data = json.loads(part.read_text()) if part.is_file() else {"events": []}
        data["subprocess_wall_s"] = wall
        data["log_tail"] = (log or "").strip().splitlines()[-6:]
        summary = tmp / "out" / "summary.json"
        if summary.is_file():
            s = json.loads(summary.read_text())
            data["printed_compile_time_s"] = s.get("compile_time_s")
            data["stepping_time_s"] = s.get("stepping_time_s")
        return data


def summarise(data: dict) -> dict:
    """Per function: top-level and nested seconds, signatures, first start; plus the totals."""
    by: dict = {}
    for e in data["events"]:
        r = by.setdefault(e["function"], {"top_s": 0.0, "nested_s": 0.0, "signatures": set(), "first_s": e["start_s"]})
        r["signatures"].add(e["args"])
        r["top_s" if e["depth"] == 0 else "nested_s"] += e["seconds"]
        r["first_s"] = min(r["first_s"], e["start_s"])
    funcs = {k: {**v, "signatures": len(v["signatures"])} for k, v in sorted(by.items(), key=lambda kv: kv[1]["first_s"])}
    return {"numba_compile_s": sum(e["seconds"] for e in data["events"] if e["depth"] == 0),
            "events": len(data["events"]), "process_cpu_s": data.get("process_cpu_s"), "wall_s": data.get("wall_s"),
            "printed_compile_time_s": data.get("printed_compile_time_s"), "loadavg": data.get("loadavg"),
            "functions": funcs}


def save(path: pathlib.Path, label: str, case: str, data: dict) -> None:
    """Merge the summary of one profiled run into ``path`` under [label][case]."""
    book = json.loads(path.read_text()) if path.is_file() else {
        "what": "numba compilation of one run per case on an empty NUMBA_CACHE_DIR (scripts/profile_compile.py): per "
                "function top-level seconds (compiled as an entry point), nested seconds (compiled inside a caller), "
                "signatures, first start after the CLI began; wall seconds on the shared 2-core machine"}
    book.setdefault(label, {})[case] = summarise(data)
    path.write_text(json.dumps(book, indent=1))


def table(data: dict) -> str:
    ev = data["events"]
    by: dict = {}
    for e in ev:
        r = by.setdefault(e["function"], {"signatures": set(), "top_s": 0.0, "nested_s": 0.0, "first_s": e["start_s"]})
        r["signatures"].add(e["args"])
        r["top_s" if e["depth"] == 0 else "nested_s"] += e["seconds"]
        r["first_s"] = min(r["first_s"], e["start_s"])
    total = sum(e["seconds"] for e in ev if e["depth"] == 0)
    lines = [f"all numba compilation (top level): {total:.2f} s in {len(ev)} events; "
             f"process cpu {data.get('process_cpu_s', float('nan')):.1f} s, wall {data.get('wall_s', float('nan')):.1f} s; "
             f"printed compile {data.get('printed_compile_time_s')}",
             f"{'first at':>8} {'top s':>7} {'nested s':>8} {'sigs':>4}  function"]
    for name, r in sorted(by.items(), key=lambda kv: kv[1]["first_s"]):
        lines.append(f"{r['first_s']:8.2f} {r['top_s']:7.2f} {r['nested_s']:8.2f} {len(r['signatures']):4d}  {name}")
        if len(r["signatures"]) > 1:
            for s in sorted(r["signatures"]):
                lines.append(f"{'':32s}{s[:150]}")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("case", help="case file name under cases/")
    p.add_argument("--set", action="append", default=[], help="KEY=VALUE override passed to granhydro run")
    p.add_argument("--json", type=pathlib.Path, help="write the events here")
    p.add_argument("--warm", help="use (and keep) this numba cache folder instead of an empty one")
    p.add_argument("--timeout", type=float, default=1800.0)
    p.add_argument("--stop-after", type=float, default=-1.0, help="end the run once this many seconds passed "
                   "without a compilation (< 0: let it finish)")
    p.add_argument("--save", type=pathlib.Path, help="merge the per-function summary into this JSON (e.g. "
                   "benchmarks/compile_profile.json) under --label")
    p.add_argument("--label", default="after")
    a = p.parse_args(argv)
    data = profile(a.case, a.set, a.warm, a.timeout, a.stop_after)
    data["case"] = a.case + "".join(f" {o}" for o in a.set)
    data["loadavg"] = os.getloadavg()
    print(table(data))
    print("\n".join(data["log_tail"]))
    if a.json:
        a.json.write_text(json.dumps(data, indent=1))
    if a.save:
        save(a.save, a.label, data["case"], data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
