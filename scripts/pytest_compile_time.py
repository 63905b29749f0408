"""pytest plugin: where the test suite's time goes, compilation against checking.

Records, for every test, its wall time (setup + call + teardown) and the numba compilation inside it
(top-level ``numba:compile`` events of numba's event API: compiling, not loading from the disk
cache). At the end it writes a JSON table (``--compile-time-json PATH``) and prints the tests with
the most compilation. Use it with an empty numba cache to see what a fresh clone pays:

    NUMBA_CACHE_DIR=$(mktemp -d) PYTHONPATH=src python -m pytest -q -p scripts.pytest_compile_time \\
        --compile-time-json benchmarks/test_suite_compile.json tests/hydro tests/column
"""

from __future__ import annotations

import json
import pathlib
import time

import pytest

_ROWS: list = []


def pytest_addoption(parser):
    parser.addoption("--compile-time-json", default=None, help="write per-test wall and numba compile seconds here")


def _recorder():
    """A numba event listener summing top-level compile seconds (nested compiles counted once)."""
    from numba.core import event as ev

    class Recorder(ev.Listener):
        def __init__(self):
            self.total, self._depth, self._start, self._name = 0.0, 0, 0.0, ""
            self.by_function: dict = {}  # top-level compilations: function -> [seconds, signatures]

        def on_start(self, event) -> None:
            if self._depth == 0:
                self._start = time.perf_counter()
                disp = (event.data or {}).get("dispatcher")
                f = getattr(disp, "py_func", None)
                self._name = f"{getattr(f, '__module__', '?')}.{getattr(f, '__qualname__', '?')}"
            self._depth += 1

        def on_end(self, event) -> None:
            self._depth -= 1
            if self._depth == 0:
                dt = time.perf_counter() - self._start
                self.total += dt
                row = self.by_function.setdefault(self._name, [0.0, 0])
                row[0] += dt
                row[1] += 1

    rec = Recorder()
    ev.register("numba:compile", rec)
    return rec


_REC: list = []
_PHASE: dict = {}


def pytest_sessionstart(session):
    _PHASE["session_start"] = time.perf_counter()
    try:
        _REC.append(_recorder())
    except ImportError:  # pragma: no cover - numba absent
        _REC.append(None)


def pytest_collection_finish(session):
    _PHASE["collected"] = time.perf_counter()
    _PHASE["compile_in_collect_s"] = _REC[0].total if _REC and _REC[0] else 0.0


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if not _REC:
        try:
            _REC.append(_recorder())
        except ImportError:  # pragma: no cover - numba absent
            _REC.append(None)
    rec = _REC[0]
    c0, t0 = (rec.total if rec else 0.0), time.perf_counter()
    yield
    _ROWS.append({"test": item.nodeid, "wall_s": time.perf_counter() - t0,
                  "numba_compile_s": (rec.total if rec else 0.0) - c0})


def pytest_sessionfinish(session, exitstatus):
    path = session.config.getoption("--compile-time-json")
    if not _ROWS:
        return
    wall = sum(r["wall_s"] for r in _ROWS)
    comp = sum(r["numba_compile_s"] for r in _ROWS)
    by_file: dict = {}
    for r in _ROWS:
        f = by_file.setdefault(r["test"].split("::")[0], {"wall_s": 0.0, "numba_compile_s": 0.0, "tests": 0})
        f["wall_s"] += r["wall_s"]
        f["numba_compile_s"] += r["numba_compile_s"]
        f["tests"] += 1
    end = time.perf_counter()
    phases = {}
    if "session_start" in _PHASE and "collected" in _PHASE:
        phases = {"collect_s": _PHASE["collected"] - _PHASE["session_start"],
                  "session_s": end - _PHASE["session_start"], "tests_s": wall, "compile_in_tests_s": comp,
                  "checking_s": wall - comp, "compile_in_collect_s": _PHASE.get("compile_in_collect_s", 0.0)}
    out = {"tests": len(_ROWS), "wall_s": wall, "numba_compile_s": comp, "phases": phases, "by_file": by_file,
           "slowest": sorted(_ROWS, key=lambda r: -r["wall_s"])[:30]}
    if _REC and _REC[0] is not None:  # what compiled: function -> seconds and number of signatures
        out["by_function"] = {k: {"seconds": v[0], "signatures": v[1]} for k, v in
                              sorted(_REC[0].by_function.items(), key=lambda kv: -kv[1][0])}
    if path:
        p = pathlib.Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(out, indent=1))
    tr = session.config.pluginmanager.get_plugin("terminalreporter")
    if tr is not None:
        tr.write_line(f"compile-time: {len(_ROWS)} tests, wall {wall:.1f} s, of it numba compilation {comp:.1f} s")
        for r in sorted(_ROWS, key=lambda r: -r["numba_compile_s"])[:10]:
            tr.write_line(f"  {r['numba_compile_s']:7.2f} s compile / {r['wall_s']:7.2f} s  {r['test']}")
