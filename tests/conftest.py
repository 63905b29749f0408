"""Test configuration: seeded randomness, Agg backend, numpy raising on invalid operations."""

import os
import sys
import pathlib

import numpy as np
import pytest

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
