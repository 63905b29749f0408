"""Importing granhydro compiles nothing (issue 15): every numba kernel compiles on its first call, so a
command pays only for the kernels its scene uses."""

import os
import subprocess
import sys

import pytest

pytest.importorskip("numba")

CODE = r"""
import importlib, pkgutil, sys
from numba.core import event as ev
rec_cm = ev.install_recorder("numba:compile")
rec = rec_cm.__enter__()
import granhydro
names = [m.name for m in pkgutil.walk_packages(granhydro.__path__, "granhydro.")]
for name in names:
    importlib.import_module(name)
rec_cm.__exit__(None, None, None)
compiled = sorted({getattr(e.data["dispatcher"].py_func, "__qualname__", "?") for _, e in rec.buffer if e.is_start})
print(len(names), compiled)
"""


def test_importing_every_module_compiles_nothing(tmp_path):
    res = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, check=True,
                         env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)})  # empty cache: nothing to load either
    n, compiled = res.stdout.strip().split(" ", 1)
    assert int(n) > 50  # every module was imported
    assert compiled == "[]", f"compiled at import: {compiled}"
