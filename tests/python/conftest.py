"""Shared fixtures of the Python tests."""

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def regrasp_binary() -> str:
    """The built ``regrasp`` binary (``$REGRASP_BIN``, ``regrasp`` on ``PATH``, the venv's, or the
    cargo build's); the test is skipped when none is built."""
    candidates = [os.environ.get("REGRASP_BIN"), shutil.which("regrasp")]
    candidates += [REPO / ".venv/bin/regrasp", REPO / "target/release/regrasp"]
    candidates += [REPO / "target/debug/regrasp"]
    for c in candidates:
        if c and Path(c).is_file():
            return str(c)
    pytest.skip("the regrasp binary is not built (make setup builds it)")
