"""Package metadata: the version the wheel carries and the licences it names."""

from __future__ import annotations

import tomllib
from importlib.metadata import metadata
from pathlib import Path

import regrasp

REPO = Path(__file__).resolve().parents[2]


def test_version_is_the_workspace_version() -> None:
    workspace = tomllib.loads((REPO / "Cargo.toml").read_text())
    assert regrasp.__version__ == workspace["workspace"]["package"]["version"]


def test_licence_files_exist_and_the_metadata_names_them() -> None:
    workspace = tomllib.loads((REPO / "Cargo.toml").read_text())
    assert workspace["workspace"]["package"]["license"] == "MIT OR Apache-2.0"
    for name in ("LICENSE-MIT", "LICENSE-APACHE"):
        assert (REPO / name).read_text().strip(), name
    meta = metadata("regrasp")
    assert "MIT" in (meta.get("License-Expression") or meta.get("License") or ""), dict(meta)
