"""What every test run needs, whichever files it is given."""

import os

# Every notebook run under test asserts its claims strictly (helpers.claims): nbval's kernels inherit
# this, so a notebook whose settings block differs from what it ships with stops at once. Only
# tests/test_notebook_changes.py, which changes settings on purpose, starts kernels without it.
os.environ["HELPERS_STRICT_CLAIMS"] = "1"
