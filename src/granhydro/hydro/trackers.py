"""The run's observers as py-pde trackers (``TrackerBase`` subclasses), written once for every scene.

* :class:`InterruptTracker`: raises KeyboardInterrupt at the next tracker time once a stop was
  requested (Ctrl-C, SIGTERM: :func:`.runs.interrupt_guard`); py-pde's controller then stops
  cleanly and the scene reports status "interrupted".
* :class:`BlowUpTracker`: raises :class:`.runs.BlowUp` at the first non-finite value, n_i < 0 or
  T <= 0 (:func:`.runs.check_state`, naming time, field and cell).  Put it first in the tracker
  list: nothing else sees a broken state.
* :class:`GrowthTracker`: samples a mode amplitude a(tau) and other per-sample measures, keeps
  them in DIR/history.json at every stored frame (resume), and fits the growth rate (:func:`fit_growth`).
* :class:`SteadyStateTracker`: evaluates a steady-state criterion R(y) and stops the run
  (FinishedSimulation, a success) once R < tol at ``window`` consecutive checks.

All take ``interrupts`` as py-pde's trackers do (a float: every that much simulated time, first at
the start time).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from . import _pde_compat as compat
from . import runs

__all__ = ["InterruptTracker", "BlowUpTracker", "GrowthTracker", "SteadyStateTracker", "fit_growth"]


def fit_growth(times, amplitudes, window) -> float:
    """Least-squares slope of log|a| against tau over times in [window[0], window[1]]."""
    t, a = np.asarray(times), np.abs(np.asarray(amplitudes))
    sel = (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12) & (a > 0)
    if sel.sum() < 3:
        raise ValueError(f"fit window {window} holds fewer than 3 samples")
    return float(np.polyfit(t[sel], np.log(a[sel]), 1)[0])


class InterruptTracker(compat.TrackerBase):
    """Raise KeyboardInterrupt once ``flag`` (a :class:`.runs.StopRequest`) is set."""

    def __init__(self, flag, interrupts: float):
        super().__init__(interrupts=float(interrupts))
        self.flag = flag

    def handle(self, state, t: float) -> None:
        if self.flag:
            raise KeyboardInterrupt(f"signal {self.flag.signum}")


class BlowUpTracker(compat.TrackerBase):
    """Raise :class:`.runs.BlowUp` when the state leaves the physical domain (rows ``names``)."""

    def __init__(self, names, spacing, interrupts: float, *, as_float: bool = False):
        super().__init__(interrupts=float(interrupts))
        self.names, self.spacing, self.as_float = tuple(names), spacing, bool(as_float)

    def handle(self, state, t: float) -> None:
        runs.check_state(np.asarray(state.data), float(t) if self.as_float else t, self.names, self.spacing)


class GrowthTracker(compat.TrackerBase):
    """Sample ``amplitude(y)`` (complex) and ``measures`` {name: f(y, t)} every interval.

    ``history_path``: rewritten (atomically) at every sample that falls on a stored frame
    (t a multiple of ``frame_dt``) as {"times", "amps": [[re, im], ...], **measures}, so that a
    resumed run continues the same records (:meth:`restore`), and also at the first sample after the
    start and, between frames, every :attr:`WRITE_EVERY_S` of wall time (a running run's history is
    never older than that; the samples after the last frame are dropped by a resume)."""

    WRITE_EVERY_S = 2.0

    def __init__(self, amplitude: Callable, interrupts: float, *, measures: dict | None = None,
                 history_path=None, frame_dt: float | None = None):
        super().__init__(interrupts=float(interrupts))
        self.amplitude, self.measures = amplitude, dict(measures or {})
        self.history_path, self.frame_dt = history_path, frame_dt
        self.times: list = []
        self.amplitudes: list = []
        self.samples: dict = {key: [] for key in self.measures}
        self._n_start = 1  # samples up to and including the start's (restore() adds a resumed run's)
        self._last_write = time.monotonic()

    def restore(self, history: dict, t_start: float) -> None:
        """Take the samples of a stored history taken before ``t_start`` (a resumed run)."""
        if not history:
            return
        keep = [i for i, t in enumerate(history["times"]) if t < t_start - 1e-9 * max(1.0, t_start)]
        self.times += [history["times"][i] for i in keep]
        self.amplitudes += [complex(*history["amps"][i]) for i in keep]
        for key in self.samples:
            self.samples[key] += [history[key][i] for i in keep]
        self._n_start = len(self.times) + 1

    def handle(self, state, t: float) -> None:
        y = np.asarray(state.data)
        self.amplitudes.append(self.amplitude(y))
        self.times.append(t)
        for key, f in self.measures.items():
            self.samples[key].append(f(y, t))
        if self.history_path is None:
            return
        on_frame = abs(t / self.frame_dt - round(t / self.frame_dt)) < 1e-6
        now = time.monotonic()
        # also the first sample after the start (a first result within a step or two of the compile) and,
        # between frames, at most every WRITE_EVERY_S of wall time (a resume keeps only the samples before
        # its frame: restore())
        if on_frame or len(self.times) == self._n_start + 1 or now - self._last_write >= self.WRITE_EVERY_S:
            runs.write_json_atomic(self.history_path, {
                "times": self.times, "amps": [[a.real, a.imag] for a in map(complex, self.amplitudes)],
                **self.samples})
            self._last_write = now

    def rate(self, window) -> float:
        """Growth rate Re s: slope of log|a(tau)| over ``window`` (:func:`fit_growth`)."""
        return fit_growth(np.array(self.times), np.array(self.amplitudes), window)


class SteadyStateTracker(compat.TrackerBase):
    """Stop (successfully) once ``criterion(y)`` < ``tol`` at ``window`` consecutive checks.

    ``history`` holds "t", "R" and every ``measures`` {name: f(y)} per check."""

    def __init__(self, criterion: Callable, tol: float, window: int, interrupts: float, *,
                 measures: dict | None = None):
        super().__init__(interrupts=float(interrupts))
        self.criterion, self.tol, self.window = criterion, float(tol), int(window)
        self.measures = dict(measures or {})
        self.history: dict = {"t": [], "R": [], **{key: [] for key in self.measures}}
        self.streak = 0

    @property
    def reached(self) -> bool:
        return self.streak >= self.window

    def handle(self, state, t: float) -> None:
        y = np.asarray(state.data)
        R = self.criterion(y)
        self.history["t"].append(float(t))
        self.history["R"].append(R)
        for key, f in self.measures.items():
            self.history[key].append(f(y))
        self.streak = self.streak + 1 if R < self.tol else 0
        if self.reached:
            raise compat.FinishedSimulation(f"steady: R = {R:.3e} < {self.tol:g} at {self.window} checks")
