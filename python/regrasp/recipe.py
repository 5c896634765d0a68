"""The training recipe: :class:`TrainConfig` (every hyper-parameter, stored in the model's
metadata), its augmentations and loss weightings, the command-line options that set it
(:func:`add_recipe_arguments`, shared by ``regrasp train`` and ``regrasp eval quality``) and the
one place a config is built from parsed options (:func:`config_from_args`)."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from regrasp._cli import non_negative_float
from regrasp.errors import RegraspInputError
from regrasp.model import BACKBONES
from regrasp.statistics import DECISION_BOUNDARY

#: What :class:`TrainConfig` does with the executed regrasps of exploration data.
REGRASP_SAMPLES: tuple[str, ...] = ("none", "simulated")


#: Unit of the auxiliary offset target (:attr:`TrainConfig.offset_weight`): 5 cm, about the
#: largest lateral noise offset of the paper's objects, so the target is of order one.
OFFSET_SCALE_M = 0.05


#: Where :class:`TrainConfig` trains: ``auto`` (CUDA when torch sees a device, else the CPU),
#: ``cpu``, ``cuda`` (or ``cuda:N``).
DEVICES: tuple[str, ...] = ("auto", "cpu", "cuda")


def resolve_device(name: str) -> torch.device:
    """The torch device of :attr:`TrainConfig.device` ``name``. Raises
    :class:`RegraspInputError` for an unknown name, or for CUDA when torch sees no CUDA device
    (a CPU-only torch build, no driver, no GPU)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cpu":
        return torch.device("cpu")
    if name == "cuda" or (name.startswith("cuda:") and name[5:].isdigit()):
        if not torch.cuda.is_available():
            built = torch.version.cuda or "no CUDA"
            raise RegraspInputError(
                f"--device {name}: torch sees no CUDA device (torch {torch.__version__}, built "
                f"with {built}); use --device cpu or auto"
            )
        if name != "cuda" and int(name[5:]) >= torch.cuda.device_count():
            raise RegraspInputError(
                f"--device {name}: torch sees {torch.cuda.device_count()} CUDA device(s)"
            )
        return torch.device(name)
    raise RegraspInputError(f"--device {name}: unknown device; expected auto, cpu, cuda or cuda:N")


#: The loss weightings :class:`TrainConfig` accepts.
BALANCES: tuple[str, ...] = ("none", "objects")


def object_balance_weights(objects: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Per-grasp loss weights under which each object's successes and failures weigh the same
    (½ each of the object's grasp count; an object with one outcome only keeps weight 1)."""
    weights = np.ones(len(labels), dtype=np.float32)
    success = labels > DECISION_BOUNDARY
    for obj in np.unique(objects):
        mine = objects == obj
        n, k = int(mine.sum()), int((success & mine).sum())
        if 0 < k < n:
            weights[mine & success] = 0.5 * n / k
            weights[mine & ~success] = 0.5 * n / (n - k)
    return weights


#: The learning-rate schedules :class:`TrainConfig` accepts.
SCHEDULES: tuple[str, ...] = ("cosine", "constant")


#: The training-time augmentations :class:`TrainConfig` accepts.
AUGMENTATIONS: tuple[str, ...] = ("none", "swap", "swap+flip", "swap+jitter")


#: ``"swap+jitter"``: largest vertical stretch (fraction) and shift (fraction of the image
#: height) of :func:`vertical_jitter`.
JITTER_SCALE, JITTER_SHIFT = 0.25, 0.125


def vertical_jitter(
    left: torch.Tensor, right: torch.Tensor, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor]:
    """Stretches each grasp's two imprints vertically (rows, the hand's z axis) by one random
    factor ``1 / (1 ± JITTER_SCALE)`` (0.8–1.33) and shifts them by one random fraction
    ``± JITTER_SHIFT`` of the height (bilinear, border values repeated). Columns — the
    lateral axis, along which the planner moves and an object's ends show — are left exactly
    as they are. Where along the pad's height a contact sits and how wide its stripe is
    depend mostly on the object (its size, how it lies in the bin), so jittering them keeps the
    network from naming the object by them and so from learning the objects' success rates
    instead of the grasp's."""
    n = left.shape[0]
    theta = torch.zeros(n, 2, 3)
    theta[:, 0, 0] = 1.0
    theta[:, 1, 1] = 1.0 + JITTER_SCALE * (2.0 * torch.rand(n, generator=generator) - 1.0)
    # affine_grid's coordinates span [-1, 1] over the height: a shift of 2·f moves by f heights.
    theta[:, 1, 2] = 2.0 * JITTER_SHIFT * (2.0 * torch.rand(n, generator=generator) - 1.0)
    grid = F.affine_grid(theta, list(left.shape), align_corners=False)
    out = [
        F.grid_sample(x, grid, mode="bilinear", padding_mode="border", align_corners=False)
        for x in (left, right)
    ]
    return out[0], out[1]


def augment_batch(
    left: torch.Tensor, right: torch.Tensor, mode: str, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor]:
    """Applies the symmetry augmentation ``mode`` (see :attr:`TrainConfig.augment`) to a batch of
    N×C×H×W imprint pairs, each grasp drawn independently from ``generator``."""
    if mode == "none":
        return left, right
    n = left.shape[0]
    swap = (torch.rand(n, generator=generator) < 0.5).view(n, 1, 1, 1)
    left, right = torch.where(swap, right, left), torch.where(swap, left, right)
    if mode == "swap+flip":
        flip = (torch.rand(n, generator=generator) < 0.5).view(n, 1, 1, 1)
        left = torch.where(flip, left.flip(3), left)
        right = torch.where(flip, right.flip(3), right)
    if mode == "swap+jitter":
        left, right = vertical_jitter(left, right, generator)
    return left, right


@dataclass
class TrainConfig:
    """Hyper-parameters of one training run (all stored in the model's metadata)."""

    backbone: str = "small"
    epochs: int = 20
    batch_size: int = 32
    lr: float = 1e-3
    #: Fraction of each object's grasps held out for validation (0: none).
    val_fraction: float = 0.1
    #: Stop after this many epochs without a lower validation loss (None: never).
    patience: int | None = None
    seed: int = 0
    #: Model input size (rows, columns); None: the sensor's image size.
    input_size_px: tuple[int, int] | None = None
    pretrained: str | None = None
    #: An exported grasp-quality model (``regrasp train --out``) whose weights, all of them,
    #: start this run instead of a random initialisation: fine-tuning, e.g. of a model trained on
    #: generated objects (``collect --procedural``) on the paper's objects. Same backbone needed.
    init_from: str | None = None
    subtract_background: bool = True
    #: torch intra-op threads (None: leave torch's default). One by default: the small CNN's
    #: convolutions gain little from a second thread and lose badly when the cores are shared.
    threads: int | None = 1
    progress: bool = True
    #: Preprocess each split once and keep it as float16 (see ``GraspDataset.cached``).
    cache: bool = True
    #: Training-time symmetry augmentation: ``"swap"`` exchanges the two pads of a random half of
    #: each batch (the hand turned 180° about its vertical axis gives the same grasp with the pads
    #: exchanged, and each pad's image axes are defined in its own frame); ``"swap+flip"`` also
    #: mirrors the lateral image axis of both pads (the mirror-image world; exact for the contact
    #: geometry, not for the sensor's light directions); ``"swap+jitter"`` adds
    #: :func:`vertical_jitter` (stretch and shift along the pad's height only); ``"none"``.
    augment: str = "swap"
    #: ``"objects"`` weights each training grasp so that every object's successes and failures
    #: carry equal total weight in the loss (an object's success rate then says nothing, so the
    #: network cannot learn "big contact = heavy object = failure" across objects); ``"none"``.
    balance: str = "none"
    #: Learning-rate schedule: ``"cosine"`` anneals Adam's rate from ``lr`` to 0 over the run
    #: (per batch), ``"constant"`` keeps it.
    schedule: str = "cosine"
    #: ``"simulated"`` adds, for every executed regrasp in the data (``regrasp collect
    #: --random-regrasp-mm``), the shift + mirror of its initial imprints labelled with the
    #: regrasp's outcome (:func:`regrasp.dataset.with_simulated_regrasps`): the planner's own
    #: input, measured. ``"none"``: the paper's recipe, initial imprints only.
    regrasp_samples: str = "none"
    #: Weight of the within-grasp ranking loss (0: off). For every candidate group in the
    #: training split (a real grasp with its simulated regrasps,
    #: :meth:`regrasp.dataset.GraspRecords.candidate_groups`, so it needs
    #: ``regrasp_samples="simulated"``), a Bradley–Terry term on every pair of its candidates,
    #: ``BCE(σ(logit_i − logit_j), ½ + (label_i − label_j)/2)`` (:func:`ranking_loss`), on about
    #: ``batch_size / 2`` rows of whole groups per step: it trains exactly what the planner uses,
    #: the *order* of the candidates of one grasp, which the per-grasp BCE only gets through the
    #: objects' success rates. With a dense exploration a group is the whole candidate line. An
    #: addition to the paper's recipe.
    pair_weight: float = 0.0
    #: Weight of the auxiliary lateral-offset loss (0: off). A second dense layer on the same
    #: joined features regresses each real grasp's ``|noise offset|`` (the lateral distance from
    #: the proposal the collector drew, :attr:`regrasp.dataset.GraspRecords.offset_m`, in units of
    #: :data:`OFFSET_SCALE_M`) with a smooth-L1 loss, so that the backbone learns where along the
    #: object the pads closed from the sim's privileged knowledge of it. Training-only: the extra
    #: layer is dropped, the exported model is the usual one. An addition to the paper's recipe;
    #: measured in docs/notebook/ (it does not raise the accuracy).
    offset_weight: float = 0.0
    #: Where training runs (:data:`DEVICES`, :func:`resolve_device`). ``"cpu"`` by default: the
    #: same data, seed and ``threads`` then give the same weights on every machine, which CUDA's
    #: kernels do not promise. ``"auto"`` takes a GPU when torch sees one (a cluster's GPU node,
    #: the paper's ResNet50 recipe). The exported model is on the CPU either way.
    device: str = "cpu"

    def check(self) -> None:
        """Raises :class:`RegraspInputError` on an impossible parameter."""
        if self.backbone not in BACKBONES:
            raise RegraspInputError(
                f"unknown backbone {self.backbone!r}; expected one of {', '.join(BACKBONES)}"
            )
        if self.epochs < 1 or self.batch_size < 1:
            raise RegraspInputError("epochs and batch size must be at least 1")
        if not math.isfinite(self.lr) or self.lr <= 0:
            raise RegraspInputError(f"learning rate must be > 0, got {self.lr}")
        if not 0.0 <= self.val_fraction < 1.0:
            raise RegraspInputError(
                f"validation fraction must be in [0, 1), got {self.val_fraction}"
            )
        for what, value, allowed in (
            ("balance", self.balance, BALANCES),
            ("schedule", self.schedule, SCHEDULES),
            ("augmentation", self.augment, AUGMENTATIONS),
            ("regrasp samples", self.regrasp_samples, REGRASP_SAMPLES),
        ):
            if value not in allowed:
                raise RegraspInputError(
                    f"unknown {what} {value!r}; expected one of {', '.join(allowed)}"
                )
        if not math.isfinite(self.pair_weight) or self.pair_weight < 0:
            raise RegraspInputError(f"pair weight must be finite and >= 0, got {self.pair_weight}")
        if self.pair_weight > 0 and self.regrasp_samples != "simulated":
            raise RegraspInputError(
                "--pair-weight needs --regrasp-samples simulated (its pairs are the simulated "
                "regrasps of exploration data)"
            )
        if not math.isfinite(self.offset_weight) or self.offset_weight < 0:
            raise RegraspInputError(
                f"offset weight must be finite and >= 0, got {self.offset_weight}"
            )
        resolve_device(self.device)
        if self.init_from is not None and self.pretrained is not None:
            raise RegraspInputError(
                "--init-from and --pretrained both set the initial weights: give one"
            )
        if self.patience is not None and self.val_fraction == 0.0:
            raise RegraspInputError("early stopping (--patience) needs a validation split")
        if self.input_size_px is not None:
            h, w = self.input_size_px
            smallest = 16 if self.backbone.startswith("small") else 32
            if h < smallest or w < smallest:
                raise RegraspInputError(
                    f"input size {h}x{w} is too small for backbone {self.backbone} "
                    f"(at least {smallest}x{smallest})"
                )
            if h > 1024 or w > 1024:
                raise RegraspInputError(f"input size {h}x{w} is larger than 1024x1024")


def add_recipe_arguments(p: argparse.ArgumentParser) -> None:
    """Adds the training-recipe options shared by ``regrasp train`` and ``regrasp eval quality``:
    ``--schedule`` and ``--augment`` (defaults from :class:`TrainConfig`)."""
    p.add_argument(
        "--schedule",
        choices=SCHEDULES,
        default=TrainConfig.schedule,
        help="learning-rate schedule (default %(default)s)",
    )
    p.add_argument(
        "--augment",
        choices=AUGMENTATIONS,
        default=TrainConfig.augment,
        help="training-time symmetry augmentation (default %(default)s)",
    )
    p.add_argument(
        "--balance",
        choices=BALANCES,
        default=TrainConfig.balance,
        help="loss weighting: 'objects' gives each object's successes and failures equal weight",
    )
    p.add_argument(
        "--regrasp-samples",
        choices=REGRASP_SAMPLES,
        default=TrainConfig.regrasp_samples,
        help="'simulated': also train on shift+mirror imprints labelled by executed regrasps "
        "(data from `regrasp collect --random-regrasp-mm`)",
    )
    p.add_argument(
        "--offset-weight",
        type=non_negative_float,
        default=TrainConfig.offset_weight,
        help="weight of a training-only auxiliary loss regressing each grasp's |noise offset| "
        "from the joined features (default %(default)s: off)",
    )
    p.add_argument(
        "--device",
        default=TrainConfig.device,
        metavar="{auto,cpu,cuda,cuda:N}",
        help="where training runs: 'auto' takes a CUDA device when torch sees one "
        "(default %(default)s: the same weights on every machine)",
    )
    p.add_argument(
        "--pair-weight",
        type=non_negative_float,
        default=TrainConfig.pair_weight,
        help="weight of the within-grasp ranking loss over each grasp's simulated candidates "
        "(needs --regrasp-samples simulated; default %(default)s: off)",
    )


def config_from_args(args: argparse.Namespace, **overrides: Any) -> TrainConfig:
    """The :class:`TrainConfig` a command's parsed options describe: every config field the
    namespace has under the same name, plus ``--input-size H W`` (``input_size_px``),
    ``--no-background`` (``subtract_background``) and ``--quiet`` (``progress``); ``overrides``
    last. The one place ``regrasp train`` and ``regrasp eval quality`` build their config."""
    values: dict[str, Any] = {}
    for f in fields(TrainConfig):
        if hasattr(args, f.name):
            values[f.name] = getattr(args, f.name)
    size = getattr(args, "input_size", None)
    values["input_size_px"] = tuple(size) if size else None
    if hasattr(args, "no_background"):
        values["subtract_background"] = not args.no_background
    if hasattr(args, "quiet"):
        values["progress"] = not args.quiet
    values.update(overrides)
    return TrainConfig(**values)
