"""Synthetic grasps for tests and smoke runs: a stand-in for :func:`regrasp.read_grasps`
output with a known rule between imprint and label. Re-exported by :mod:`regrasp.dataset`."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from regrasp.preprocessing import SENSOR_SIZE_PX


def synthetic_grasps(
    objects: Sequence[str] = ("bar_a", "bar_b"),
    grasps_per_object: int = 30,
    seed: int = 0,
    size_px: tuple[int, int] = SENSOR_SIZE_PX,
) -> dict[str, Any]:
    """A synthetic stand-in for :func:`regrasp.read_grasps` output, for tests and smoke runs.

    Each imprint is a bright horizontal bar (a long object pressed into the gel) on a noisy gel
    background. The grasp's lateral offset from the object's centre decides the label and how
    much of the bar the pad sees: a centred grasp (|offset| < 0.2) holds (label 1) and its bar
    spans the whole pad; an off-centre grasp fails (label < 0.5, Eq. 1's failure branch) and the
    object's end shows inside the image, on opposite sides for the two pads. Grasp
    ``(object, i)`` depends on ``(seed, object, i)`` alone.
    """
    h, w = size_px
    n = len(objects) * grasps_per_object
    left = np.empty((n, h, w, 3), np.uint8)
    right = np.empty((n, h, w, 3), np.uint8)
    bg_left = np.empty_like(left)
    bg_right = np.empty_like(left)
    label = np.empty(n, np.float32)
    names = []
    ids = np.empty(n, np.int64)
    offsets_m = np.empty(n, np.float64)
    vv, uu = np.mgrid[0:h, 0:w].astype(np.float32)
    colour = np.array([1.0, 0.7, 0.4], np.float32)
    k = 0
    for obj_index, obj in enumerate(objects):
        half_height = (0.12 + 0.05 * obj_index) * h
        for i in range(grasps_per_object):
            digest = hashlib.sha256(f"{seed}:{obj}:{i}".encode()).digest()
            rng = np.random.default_rng(int.from_bytes(digest[:8], "little"))
            gel = np.clip(120 + 6 * rng.standard_normal((h, w, 3)), 0, 255).astype(np.float32)
            offset = float(rng.uniform(-0.45, 0.45))
            centre_v = h / 2 + rng.uniform(-0.1, 0.1) * h
            held = abs(offset) < 0.2
            # Column (in pixels) where the object ends; beyond the image when the grasp is centred.
            end_u = w * (0.9 - 0.7 * (abs(offset) - 0.2) / 0.25) if not held else 2.0 * w
            for img, bg, sign in ((left, bg_left, 1.0), (right, bg_right, -1.0)):
                u = uu if sign * offset < 0 else (w - 1) - uu
                bar = np.exp(-(((vv - centre_v) / half_height) ** 4)) / (
                    1 + np.exp((u - end_u) / 2.0)
                )
                bg[k] = gel.astype(np.uint8)
                img[k] = np.clip(gel + 80 * bar[..., None] * colour, 0, 255).astype(np.uint8)
            label[k] = 1.0 if held else 0.5 * float(rng.uniform(0.0, 0.8))
            names.append(obj)
            ids[k] = i
            offsets_m[k] = 0.1 * offset  # a 20 cm object: offsets as fractions of 10 cm
            k += 1
    return {
        "left": left,
        "right": right,
        "left_background": bg_left,
        "right_background": bg_right,
        "label": label,
        "object": np.array(names),
        "grasp_id": ids,
        "noise_offset_m": offsets_m,
    }
