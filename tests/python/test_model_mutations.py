"""Issue 25's mutation suite for TorchScript models on the Python side (a few dozen cases:
torch loads are slow).

A valid exported model (a zip archive with ``metadata.json``) is damaged: bit flips,
truncations, 8-byte fields set to huge or negative numbers, splices with a second model,
metadata with huge, overflowing, negative or infinite input sizes, the wrong channel count,
NaN statistics, wrong JSON types, bytes that are not UTF-8 or JSON nested past the stack, and
models whose output has the wrong shape. :func:`regrasp.choice.load_model` (what ``eval choice``
and ``eval model`` call) returns each model or raises one clean :class:`RegraspInputError`
naming the file; anything else (another exception, a crash of the interpreter) fails. The
cases run in a child interpreter so that a crash in torch shows as the child's exit status.

The Rust bridge's suite is ``crates/planner/tests/bridge.rs``
(``damaged_models_are_clean_errors``); ``regrasp plan`` on a few of these files is at the end.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

_CHILD = r"""
import json, sys, warnings
from pathlib import Path

import numpy as np
import torch

import regrasp
from regrasp.choice import load_model

warnings.filterwarnings("ignore")
out = Path(sys.argv[1])
meta = {
    "format": "regrasp-grasp-quality/1",
    "preprocess": {"input_hw": [12, 16], "mean": [0.5, 0.5, 0.5], "std": [0.25, 0.25, 0.25],
                   "background": "none", "mirror_width_px": 3},
    "input_shape": [3, 12, 16],
    "sensor": {"resolution_px": [96, 128], "active_area_m": [0.024, 0.032]},
}


class Net(torch.nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.conv = torch.nn.Conv2d(3, 2, 3)

    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.conv(left).mean(dim=(1, 2, 3)) - right.mean(dim=(1, 2, 3)))


class ThreeScores(torch.nn.Module):
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.zeros(left.shape[0], 3) + right.mean()


class Scalar(torch.nn.Module):
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(left.mean())


def save(module, name, metadata):
    path = out / f"{name}.pt"
    text = metadata if isinstance(metadata, bytes) else json.dumps(metadata)
    torch.jit.save(torch.jit.script(module), str(path), _extra_files={"metadata.json": text})
    return path


def with_preprocess(**changes):
    rest = {k: v for k, v in meta.items() if k != "input_shape"}
    return {**rest, "preprocess": {**meta["preprocess"], **changes}}


good = save(Net(), "good", meta)
other = save(ThreeScores(), "other", meta)
cases = {
    "three_scores": other,
    "scalar_output": save(Scalar(), "scalar_output", meta),
    "huge_input": save(Net(), "huge_input", with_preprocess(input_hw=[40000, 40000])),
    "overflowing_input": save(Net(), "overflowing_input", with_preprocess(input_hw=[2**62, 8])),
    "negative_input": save(Net(), "negative_input", with_preprocess(input_hw=[-8, 12])),
    "infinite_input": save(Net(), "infinite_input", with_preprocess(input_hw=[1e400, 8])),
    "many_channels": save(Net(), "many_channels", with_preprocess(mean=[0.5] * 500)),
    "nan_mean": save(Net(), "nan_mean", with_preprocess(mean=[float("nan")] * 3)),
    "string_preprocess": save(Net(), "string_preprocess", {**meta, "preprocess": "none"}),
    "list_preprocess": save(Net(), "list_preprocess", {**meta, "preprocess": [1, 2]}),
    "list_metadata": save(Net(), "list_metadata", [meta]),
    "not_utf8": save(Net(), "not_utf8", b"\xff\xfe\x00 not utf-8"),
    "deep_json": save(Net(), "deep_json", b"[" * 100_000 + b"]" * 100_000),
}
data = good.read_bytes()
second = other.read_bytes()
rng = np.random.default_rng(25)
for k in range(8):  # bit flips
    b = bytearray(data)
    i = int(rng.integers(0, len(b)))
    b[i] ^= 1 << int(rng.integers(0, 8))
    cases[f"bit_flip_{k}"] = bytes(b)
for k in range(6):  # truncations
    cases[f"truncated_{k}"] = data[: int(rng.integers(0, len(data)))]
for k in range(4):  # an 8-byte field set to a huge or a negative number
    b = bytearray(data)
    i = int(rng.integers(0, len(b) - 8))
    b[i : i + 8] = (2**63 - 1 if k % 2 else -1).to_bytes(8, "little", signed=True)
    cases[f"field_{k}"] = bytes(b)
for k in range(2):  # two models spliced
    cut, tail = int(rng.integers(0, len(data))), int(rng.integers(0, len(second)))
    cases[f"splice_{k}"] = data[:cut] + second[tail:]
import resource

loaded, refused = [], []
rss_before_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
for name, case in cases.items():
    path = case if isinstance(case, Path) else out / f"{name}.pt"
    if not isinstance(case, Path):
        path.write_bytes(case)
    try:
        load_model(path)
        loaded.append(name)
    except regrasp.RegraspInputError as err:
        message = str(err)
        assert str(path) in message and "\n" not in message.strip(), (name, message)
        refused.append(name)
print(" ".join(loaded))
print(" ".join(refused))
print(rss_before_kb, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""

#: Damaged files that must be refused (the byte mutations may load: a flipped weight is a
#: different, valid model).
MUST_REFUSE = {
    "three_scores",
    "scalar_output",
    "huge_input",
    "overflowing_input",
    "negative_input",
    "infinite_input",
    "many_channels",
    "nan_mean",
    "string_preprocess",
    "list_preprocess",
    "list_metadata",
    "not_utf8",
    "deep_json",
}


@pytest.fixture(scope="module")
def damaged(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, set[str], set[str]]:
    """Writes and loads every case in a child interpreter: (folder, loaded, refused). The child's
    peak resident memory may grow by at most 1 GiB over the cases (the issue's bound)."""
    folder = tmp_path_factory.mktemp("model_mutations")
    # A script file rather than ``-c``: torch.jit.script reads the classes' source.
    script = folder / "write_and_load.py"
    script.write_text(_CHILD)
    proc = subprocess.run(
        [sys.executable, str(script), str(folder)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-3000:])
    lines = proc.stdout.split("\n")
    loaded, refused = (set(line.split()) for line in lines[:2])
    before_kb, peak_kb = (int(v) for v in lines[2].split())
    assert peak_kb - before_kb < 1024 * 1024, (before_kb, peak_kb)
    return folder, loaded, refused


def test_every_damaged_model_loads_or_is_one_clean_error(
    damaged: tuple[Path, set[str], set[str]],
) -> None:
    _, loaded, refused = damaged
    assert len(loaded) + len(refused) == 33
    assert MUST_REFUSE <= refused, MUST_REFUSE - refused


@pytest.mark.parametrize(
    "name", ["huge_input", "scalar_output", "not_utf8", "truncated_0", "bit_flip_0"]
)
def test_plan_with_a_damaged_model_is_one_error_line(
    damaged: tuple[Path, set[str], set[str]], regrasp_binary: str, name: str
) -> None:
    """``regrasp plan`` on a damaged model: exit 2 and one error line naming the file (or, for a
    byte mutation the archive survives, a plan)."""
    folder, loaded, _ = damaged
    from PIL import Image

    png = folder / "blank.png"
    if not png.exists():
        Image.new("RGB", (128, 96)).save(png)
    model = folder / f"{name}.pt"
    env = dict(os.environ)
    env.setdefault("REGRASP_VENV", str(REPO / ".venv"))
    proc = subprocess.run(
        [regrasp_binary, "plan", "--model", str(model), "--left", str(png), "--right", str(png)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
        check=False,
    )
    if name in loaded:
        assert proc.returncode in (0, 2), proc.stderr
        return
    lines = [line for line in proc.stderr.split("\n") if line.strip()]
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert len(lines) == 1 and f"{name}.pt" in lines[0], proc.stderr
    assert "panicked" not in proc.stderr and "Traceback" not in proc.stderr
