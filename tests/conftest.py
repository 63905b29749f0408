"""Test configuration: seeded randomness, Agg backend, numpy raising on invalid operations."""

import os
import sys
import pathlib

import numpy as np
import pytest

try:  # property tests: reproducible by default, a random search on request
    from hypothesis import settings as _hyp_settings

    _hyp_settings.register_profile("default-derandomized", derandomize=True, database=None)
    _hyp_settings.register_profile("explore", derandomize=False, max_examples=2000)
    _hyp_settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default-derandomized"))
except ImportError:  # pragma: no cover - hypothesis is in the [test] extra
    pass

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _numpy_errors():
    old = np.seterr(invalid="raise", divide="raise", over="raise")
    yield
    np.seterr(**old)


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture
def root():
    return ROOT
