"""The compile time a run prints is the whole truth: every numba compilation in the run, by numba's event API.

A scene times its warm-up (the compiled entry points called once before the timed stepping), but
compilation can also happen outside that window: in the setup before it (a table, a
linearisation that calls a compiled rate) or, by a mistake, inside the stepping (a new signature).
:class:`RunClock` adds those to the printed compile time and takes them out of the stepping time, so
``compile_time_s + stepping_time_s`` is still the wall time of warm-up plus stepping and
``compile_time_s`` >= all numba compilation in the run (``numba_compile_s``, also recorded).

:func:`compiled_seconds` is the process-wide total of top-level ``numba:compile`` events (a callee
compiled while its caller compiles is counted once; loading from the disk cache is not compilation).
numba is imported on the first call only, so importing this module costs nothing (granhydro.cli
must not import numba: tests/test_layering.py).
"""

from __future__ import annotations

import time

__all__ = ["compiled_seconds", "RunClock"]

_STATE = {"listener": None}


def _listener():
    if _STATE["listener"] is None:
        from numba.core import event as ev

        class _Total(ev.Listener):
            def __init__(self):
                self.total, self.events, self._depth, self._start = 0.0, 0, 0, 0.0

            def on_start(self, event) -> None:
                if self._depth == 0:
                    self._start = time.perf_counter()
                self._depth += 1

            def on_end(self, event) -> None:
                self._depth -= 1
                if self._depth == 0:
                    self.total += time.perf_counter() - self._start
                    self.events += 1

        lis = _Total()
        ev.register("numba:compile", lis)
        _STATE["listener"] = lis
    return _STATE["listener"]


def compiled_seconds() -> float:
    """Seconds of numba compilation in this process since the first call of this function (or of
    :class:`RunClock`); a compilation in progress counts up to now."""
    lis = _listener()
    running = time.perf_counter() - lis._start if lis._depth > 0 else 0.0
    return lis.total + running


class RunClock:
    """Compile and stepping seconds of one run (module docstring).

    Create it when the run starts (before any setup that may compile); call :meth:`warm_up_start`,
    :meth:`warm_up_end` around the warm-up and :meth:`stepping_start`, :meth:`stepping_end` around
    the stepping.  Then ``compile_s`` = warm-up wall + numba compilation in the run outside the
    warm-up; ``stepping_s`` = stepping wall - numba compilation inside it; ``numba_compile_s`` = all
    numba compilation in the run."""

    def __init__(self):
        self._c0 = compiled_seconds()
        self._warm_wall = self._warm_comp = 0.0
        self._step_wall = self._step_comp = 0.0
        self._marks: dict = {}

    def warm_up_start(self) -> None:
        self._marks["w"] = (time.perf_counter(), compiled_seconds())

    def warm_up_end(self) -> None:
        t, c = self._marks.pop("w")
        self._warm_wall += time.perf_counter() - t
        self._warm_comp += compiled_seconds() - c

    def stepping_start(self) -> None:
        self._marks["s"] = (time.perf_counter(), compiled_seconds())

    def stepping_end(self) -> None:
        t, c = self._marks.pop("s")
        self._step_wall += time.perf_counter() - t
        self._step_comp += compiled_seconds() - c

    @property
    def numba_compile_s(self) -> float:
        return compiled_seconds() - self._c0

    @property
    def compile_s(self) -> float:
        return self._warm_wall + max(0.0, self.numba_compile_s - self._warm_comp)

    @property
    def stepping_s(self) -> float:
        return max(0.0, self._step_wall - self._step_comp)
