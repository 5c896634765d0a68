"""The model's preprocessing parameters (:class:`PreprocessParams`, the JSON the Rust
``Preprocess`` reads from a model's ``metadata.json``) and a batch through the Rust kernel
(:func:`preprocess_batch`); the sensor's image size. Re-exported by :mod:`regrasp.dataset`."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from regrasp.errors import RegraspInputError

#: The sensor's image size (rows, columns), the default model input size.
SENSOR_SIZE_PX: tuple[int, int] = (96, 128)


#: The largest model input height or width (``regrasp_planner::MAX_INPUT_SIDE_PX``): a model's
#: metadata is refused beyond it rather than allocating its probe batch.
MAX_INPUT_SIDE_PX = 2048


@dataclass(frozen=True)
class PreprocessParams:
    """Parameters of the documented preprocessing, with the field names and JSON layout the Rust
    ``Preprocess`` struct (``crates/tactile/src/preprocess.rs``) deserialises from
    ``metadata.json``: ``{"input_hw": [h, w], "mean": [..], "std": [..],
    "background": "subtract" | "none", "mirror_width_px": 15}``.

    Model input for channel ``c`` at model pixel ``(i, j)``:
    ``((img[src] − bg[src]) / 255 − mean[c]) / std[c]``, ``src`` the sensor pixel the nearest
    resize sends ``(i, j)`` to; ``bg = 0`` when ``background`` is ``"none"``.
    """

    #: Model input size (rows, columns) in pixels.
    input_hw: tuple[int, int] = SENSOR_SIZE_PX
    #: Per-channel mean subtracted after scaling by 1/255 (R, G, B).
    mean: tuple[float, ...] = (0.0, 0.0, 0.0)
    #: Per-channel standard deviation divided by (R, G, B).
    std: tuple[float, ...] = (1.0, 1.0, 1.0)
    #: ``"subtract"`` (the per-pad background image is subtracted) or ``"none"``.
    background: str = "subtract"
    #: Mirror band width of the planner's shift + mirror fill (the paper's 15 px).
    mirror_width_px: int = 15

    def __post_init__(self) -> None:
        h, w = self.input_hw
        if h < 1 or w < 1:
            raise RegraspInputError(f"input size must be at least 1x1 pixels, got {h}x{w}")
        if h > MAX_INPUT_SIDE_PX or w > MAX_INPUT_SIDE_PX:
            raise RegraspInputError(
                f"input size must be at most {MAX_INPUT_SIDE_PX} pixels per side, got {h}x{w}"
            )
        if len(self.mean) != 3 or len(self.std) != 3:
            raise RegraspInputError("mean and std need three values (R, G, B)")
        for s in self.std:
            if not math.isfinite(s) or s <= 0:
                raise RegraspInputError(f"std values must be finite and > 0, got {self.std}")
        for m in self.mean:
            if not math.isfinite(m):
                raise RegraspInputError(f"mean values must be finite, got {self.mean}")
        if self.background not in ("subtract", "none"):
            raise RegraspInputError(
                f"background must be 'subtract' or 'none', not {self.background!r}"
            )
        if self.mirror_width_px < 1:
            raise RegraspInputError("mirror_width_px must be at least 1")

    @property
    def subtract_background(self) -> bool:
        """Whether the background image is subtracted."""
        return self.background == "subtract"

    def to_json(self) -> dict[str, Any]:
        """The dict written under ``"preprocess"`` in ``metadata.json``."""
        return {
            "input_hw": [int(v) for v in self.input_hw],
            "mean": [float(v) for v in self.mean],
            "std": [float(v) for v in self.std],
            "background": self.background,
            "mirror_width_px": int(self.mirror_width_px),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> PreprocessParams:
        """Inverse of :meth:`to_json`."""
        try:
            return cls(
                input_hw=(int(data["input_hw"][0]), int(data["input_hw"][1])),
                mean=tuple(float(v) for v in data["mean"]),
                std=tuple(float(v) for v in data["std"]),
                background=str(data["background"]),
                mirror_width_px=int(data.get("mirror_width_px", 15)),
            )
        except (KeyError, IndexError, TypeError, ValueError, AttributeError, OverflowError) as err:
            # OverflowError: int(Infinity), which json reads from "input_hw": [Infinity, 8].
            raise RegraspInputError(f"malformed preprocess parameters: {err!r}") from None

    def with_stats(self, mean: Sequence[float], std: Sequence[float]) -> PreprocessParams:
        """A copy with new normalisation statistics."""
        return dataclasses.replace(
            self, mean=tuple(float(v) for v in mean), std=tuple(float(v) for v in std)
        )


def preprocess_batch(
    images: np.ndarray, backgrounds: np.ndarray | None, params: PreprocessParams
) -> np.ndarray:
    """Preprocesses N sensor images (N×H×W×3 uint8) with their backgrounds (N×H×W×3 uint8, or
    ``None``) into an N×3×h×w float32 array, one Rust kernel call per image."""
    from regrasp import _native

    out = np.empty((len(images), 3, *params.input_hw), dtype=np.float32)
    h, w = params.input_hw
    for index in range(len(images)):
        bg = None
        if backgrounds is not None and params.subtract_background:
            bg = np.ascontiguousarray(backgrounds[index])
        out[index] = _native.preprocess(
            np.ascontiguousarray(images[index]),
            bg,
            height_px=h,
            width_px=w,
            mean=list(params.mean),
            std=list(params.std),
            mirror_width_px=params.mirror_width_px,
        )
    return out
