"""Class-activation maps: "What is the network looking at?" (the paper's qualitative analysis).

With global average pooling followed by one dense layer, the score of a grasp is
``b + Σ_k w_k^L·mean(F_k^L) + Σ_k w_k^R·mean(F_k^R)``, so the map ``CAM^L = Σ_k w_k^L·F_k^L`` (and
likewise for the right pad) shows where on each imprint the evidence for success (positive) or
failure (negative) lies; its spatial mean plus the bias is the logit.

**Choice**: the CAM is computed from the TorchScript file alone; the exported module carries a
``cam(left, right)`` method (and ``features(x)``), so no eager state dict is stored beside it.

``python -m regrasp.cam --model m.pt --data FILE.mcap --grasp K --out cam.png`` (``regrasp cam``
calls it) draws the two imprints with their maps overlaid; ``K`` is the grasp id in the file
(``--object`` picks among objects sharing that id).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from regrasp._cli import ArgumentParser, non_negative_int, run_main
from regrasp.dataset import GraspDataset
from regrasp.errors import RegraspInputError
from regrasp.export import load_torchscript, preprocess_of


@torch.no_grad()
def compute_cam(
    model: torch.jit.ScriptModule | torch.nn.Module, left: torch.Tensor, right: torch.Tensor
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CAMs (N×h×w for left and right) and qualities (N) of preprocessed imprint batches."""
    cam_left, cam_right = model.cam(left, right)
    quality = model(left, right)
    return cam_left.numpy(), cam_right.numpy(), quality.numpy()


def find_grasp(dataset: GraspDataset, grasp_id: int, obj: str | None) -> int:
    """Index in ``dataset`` of grasp ``grasp_id`` (of object ``obj`` when given)."""
    match = dataset.records.grasp_ids == grasp_id
    if obj is not None:
        match &= dataset.objects == obj
    hits = np.flatnonzero(match)
    if len(hits) == 0:
        what = f"grasp {grasp_id}" + (f" of object {obj}" if obj else "")
        raise RegraspInputError(f"{', '.join(dataset.records.sources)}: no {what}")
    if len(hits) > 1:
        names = ", ".join(sorted(set(dataset.objects[hits].tolist())))
        raise RegraspInputError(f"grasp id {grasp_id} exists for {names}: pick one with --object")
    return int(hits[0])


def cam_for_grasp(
    model_path: str | Path, data_path: str | Path, grasp_id: int, out: str | Path, obj: str | None
) -> dict[str, Any]:
    """Draws the CAM figure of one grasp to ``out``; returns its quality, label and object."""
    from regrasp.plots import plot_cam

    model, metadata = load_torchscript(model_path)
    if not hasattr(model, "cam"):
        raise RegraspInputError(f"{model_path}: the model exports no cam() method")
    dataset = GraspDataset([data_path], preprocess=preprocess_of(metadata))
    index = find_grasp(dataset, grasp_id, obj)
    left, right = dataset.tensors([index])
    cam_left, cam_right, quality = compute_cam(model, left, right)
    r = dataset.records
    info = {
        "object": str(r.objects[index]),
        "grasp_id": int(r.grasp_ids[index]),
        "label": float(r.label[index]),
        "quality": float(quality[0]),
    }
    title = (
        f"{info['object']} grasp {info['grasp_id']}: label {info['label']:.2f}, "
        f"predicted {info['quality']:.2f}"
    )
    plot_cam(r.left[index], r.right[index], cam_left[0], cam_right[0], out, title=title)
    return info


def build_parser(prog: str = "regrasp cam") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.cam``."""
    p = ArgumentParser(prog=prog, description="Class-activation maps of one grasp.")
    p.add_argument("--model", required=True, metavar="MODEL.pt")
    p.add_argument("--data", required=True, metavar="FILE.mcap")
    p.add_argument("--grasp", required=True, type=non_negative_int, metavar="K", help="grasp id")
    p.add_argument("--object", default=None, help="object name, when several share the id")
    p.add_argument("--out", required=True, metavar="CAM.png")
    return p


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m regrasp.cam``."""
    args = build_parser().parse_args(argv)
    info = cam_for_grasp(args.model, args.data, args.grasp, args.out, args.object)
    print(
        f"wrote {args.out}: {info['object']} grasp {info['grasp_id']}, label {info['label']:.3f}, "
        f"predicted quality {info['quality']:.3f}"
    )


if __name__ == "__main__":
    sys.exit(run_main("regrasp cam", main, None))
