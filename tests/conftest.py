"""Shared fixtures for the helpers' tests (what every run needs is in the conftest.py above)."""

import os

import numpy as np
import pytest

# Rendering tests must never open a window or print SDL noise, whatever machine runs them.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
