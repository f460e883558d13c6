"""Shared fixtures for the helpers' tests."""

import os

import numpy as np
import pytest

# Rendering tests must never open a window or print SDL noise, whatever machine runs them.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")

# Every notebook run under test asserts its claims strictly (helpers.claims): nbval's kernels
# inherit this, so a notebook whose settings block differs from what it ships with stops at once.
# Only tests/test_notebook_changes.py, which changes settings on purpose, starts kernels without it.
os.environ["HELPERS_STRICT_CLAIMS"] = "1"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
