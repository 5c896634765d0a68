"""The dependency tree compiles once: the extension's build (``maturin develop``: the
``regrasp-native`` crate alone) and the test build (the whole workspace with its
dev-dependencies) must resolve every crate they share with the same features, or cargo compiles
rapier, parry and everything above the differing crate a second time (the workspace
``Cargo.toml`` and the Makefile say how that is kept so). ``cargo tree`` reads the lockfile and
the local registry only (``--offline``)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _features(*args: str) -> dict[str, str]:
    """``{package id: its feature list}`` of one resolution, as ``cargo tree`` prints it."""
    proc = subprocess.run(
        ["cargo", "tree", "--offline", "--locked", "--prefix", "none", "-f", "{p}|{f}", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if proc.returncode != 0:
        if "lock file" in proc.stderr:
            pytest.fail(f"Cargo.lock does not match the manifests: {proc.stderr.strip()[:300]}")
        pytest.skip(f"cargo tree is not available offline here: {proc.stderr.strip()[:200]}")
    out: dict[str, str] = {}
    for line in proc.stdout.splitlines():
        if "|" not in line:
            continue
        package, features = line.split("|", 1)
        package = package.replace(" (*)", "").replace(" (proc-macro)", "").strip()
        out[package] = features.replace(" (*)", "").strip()
    return out


@pytest.mark.skipif(shutil.which("cargo") is None, reason="no cargo on PATH")
def test_the_extension_and_the_tests_share_every_crate_build() -> None:
    extension = _features("-p", "regrasp-native", "-e", "normal,build")
    tests = _features("--workspace", "-e", "normal,build,dev")
    differing = {
        package: (features, tests[package])
        for package, features in extension.items()
        if package in tests and tests[package] != features and str(REPO) not in package
    }
    assert not differing, (
        "crates the extension and the test build resolve with other features (they would be "
        f"compiled twice; enable the test build's features in regrasp-sim): {differing}"
    )
