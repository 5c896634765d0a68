"""TorchScript export of a trained :class:`~regrasp.model.GraspQualityNet`, with its metadata.

The file is a ``torch.jit.script`` module: ``forward(left, right)`` with N×3×h×w float32 tensors →
N qualities in [0, 1]. It also exports ``features(x)`` (pre-pooling feature maps), ``logits`` and
``cam(left, right)``, so class-activation maps can be computed from the TorchScript file alone
(:mod:`regrasp.cam` uses that; no eager state dict is stored beside it).

``metadata.json`` (an extra file inside the archive, read with
``torch.jit.load(path, _extra_files={"metadata.json": ""})``) carries::

    {
      "format": "regrasp-grasp-quality/1",
      "preprocess": {"input_hw": [h, w], "mean": [..3], "std": [..3],
                     "background": "subtract", "mirror_width_px": 15},
                                  # regrasp_tactile::Preprocess, verbatim
      "input_shape": [3, h, w],
      "sensor": {"resolution_px": [96, 128], "active_area_m": [0.024, 0.032]},
      "backbone": "small",
      "output": "sigmoid quality in [0, 1], one per grasp",
      "training": {"data_files": [...], "data_sha256": "...", "seed": 0, "epochs": 10,
                   "metrics": {...}, ...},
      "choice_rule": {"min_gain": 0.05, "smooth_mm": 10, "chosen_on": "..."}   # optional
    }

``choice_rule`` is the tactile policy's rule the model was validated with (``regrasp eval choice
--write-rule-to``); the planner uses it unless ``--min-gain`` / ``--smooth-mm`` are given, and a
model without one gets the paper's plain argmax.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import torch

from regrasp.dataset import SENSOR_SIZE_PX, PreprocessParams
from regrasp.errors import RegraspInputError
from regrasp.model import GraspQualityNet

#: Identifies the metadata layout.
METADATA_FORMAT = "regrasp-grasp-quality/1"

#: Default sensor geometry (``regrasp_tactile::SensorGeometry::default()``).
DEFAULT_SENSOR: dict[str, Any] = {
    "resolution_px": list(SENSOR_SIZE_PX),
    "active_area_m": [0.024, 0.032],
}


def build_metadata(
    model: GraspQualityNet,
    preprocess: PreprocessParams,
    training: dict[str, Any],
    sensor: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``metadata.json`` dict for ``model`` trained with ``preprocess``."""
    return {
        "format": METADATA_FORMAT,
        "preprocess": preprocess.to_json(),
        "input_shape": [len(preprocess.mean), *preprocess.input_hw],
        "sensor": dict(sensor or DEFAULT_SENSOR),
        "backbone": model.backbone_name,
        "feature_channels": model.feature_channels,
        "output": "sigmoid quality in [0, 1], one per grasp",
        "methods": [
            "forward(left, right)",
            "logits(left, right)",
            "embedding(left, right)",
            "features(x)",
            "cam(left, right)",
        ],
        "training": training,
    }


def export_torchscript(model: GraspQualityNet, path: str | Path, metadata: dict[str, Any]) -> Path:
    """Scripts ``model`` (in eval mode, on the CPU) and saves it with ``metadata.json`` to
    ``path``. Returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    model = model.cpu().eval()
    with warnings.catch_warnings():
        # TorchScript is marked deprecated upstream; the planner's loader still reads it.
        warnings.simplefilter("ignore", FutureWarning)
        scripted = torch.jit.script(model)
    text = json.dumps(metadata, indent=2, sort_keys=True)
    scripted.save(str(path), _extra_files={"metadata.json": text})
    return path


def load_torchscript(path: str | Path) -> tuple[torch.jit.ScriptModule, dict[str, Any]]:
    """Loads an exported model (eval mode, CPU) and its metadata. Raises
    :class:`RegraspInputError` naming the file when it is missing, not TorchScript, or lacks
    valid metadata (UTF-8 JSON whose ``preprocess`` section is valid)."""
    path = Path(path)
    if not path.is_file():
        raise RegraspInputError(f"{path}: model file not found")
    extra = {"metadata.json": ""}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            module = torch.jit.load(str(path), map_location="cpu", _extra_files=extra)
    except Exception as err:
        # torch's messages span lines (the offending source, a caret): one line, cut short.
        reason = " ".join(str(err).split())[:300]
        raise RegraspInputError(f"{path}: not a TorchScript model: {reason}") from None
    raw = extra["metadata.json"]
    try:
        if isinstance(raw, bytes):
            raw = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise RegraspInputError(f"{path}: metadata.json is not UTF-8 text: {err}") from None
    if not raw:
        raise RegraspInputError(f"{path}: model has no metadata.json")
    try:
        metadata = json.loads(raw)
    except (json.JSONDecodeError, RecursionError) as err:
        # RecursionError: JSON nested deeper than the interpreter's stack.
        reason = "nested too deeply" if isinstance(err, RecursionError) else str(err)
        raise RegraspInputError(f"{path}: metadata.json is not JSON: {reason}") from None
    if not isinstance(metadata, dict) or "preprocess" not in metadata:
        raise RegraspInputError(f"{path}: metadata.json lacks the 'preprocess' section")
    try:
        preprocess_of(metadata)
    except RegraspInputError as err:  # checked here, so that the message names the file
        raise RegraspInputError(f"{path}: metadata.json: {err}") from None
    module.eval()
    return module, metadata


def preprocess_of(metadata: dict[str, Any]) -> PreprocessParams:
    """The preprocessing parameters stored in a model's metadata."""
    return PreprocessParams.from_json(metadata["preprocess"])


def choice_rule_of(metadata: dict[str, Any]) -> tuple[float, float]:
    """``(min_gain, smooth_mm)`` of a model's ``choice_rule`` metadata, ``(0, 0)`` (the paper's
    plain argmax) when it has none. Raises :class:`RegraspInputError` on malformed values (the
    Rust planner refuses the same ones)."""
    rule = metadata.get("choice_rule")
    if rule is None:
        return 0.0, 0.0
    try:
        min_gain = float(rule["min_gain"])
        smooth_mm = float(rule["smooth_mm"])
    except (TypeError, KeyError, ValueError) as err:
        raise RegraspInputError(f"metadata.json: bad choice_rule {rule!r}: {err!r}") from None
    if not (0.0 <= min_gain < 1.0) or not (smooth_mm >= 0.0 and smooth_mm < float("inf")):
        raise RegraspInputError(
            f"metadata.json: bad choice_rule {rule!r}: min_gain must be in [0, 1) and smooth_mm "
            "finite and >= 0"
        )
    return min_gain, smooth_mm


def write_with_choice_rule(
    source: str | Path, target: str | Path, min_gain: float, smooth_mm: float, chosen_on: str
) -> Path:
    """Copies the exported model ``source`` to ``target`` with ``choice_rule`` set in its
    metadata (weights and code unchanged). ``target`` is written to a temporary name first and
    renamed into place."""
    module, metadata = load_torchscript(source)
    metadata["choice_rule"] = {
        "min_gain": float(min_gain),
        "smooth_mm": float(smooth_mm),
        "chosen_on": chosen_on,
    }
    target = Path(target)
    partial = target.with_name(target.name + ".partial")
    text = json.dumps(metadata, indent=2, sort_keys=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        torch.jit.save(module, str(partial), _extra_files={"metadata.json": text})
    partial.replace(target)
    return target
