"""Training the grasp-quality network: ``python -m regrasp.train`` (``regrasp train`` calls it).

Adam on binary cross-entropy against the continuous Eq. 1 labels; seeded (``torch.manual_seed``
and a held-out split by a hash of (seed, object, grasp id)); a checkpoint per epoch in
``<out>.ckpt/epoch_K.pt``; metrics per epoch in ``<out>.ckpt/metrics.json`` (and in the exported
model's metadata); optional early stopping on the validation loss (the best epoch's weights are
exported). Same data + same seed + same ``--threads`` → same metrics and the same weights.

The normalisation statistics (per-channel mean/std of the background-subtracted imprints) are
measured on the training split and stored in the model's ``metadata.json`` ``"preprocess"``.

Example::

    python -m regrasp.train --data data/train.mcap --out model.pt --epochs 10 --seed 0
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from regrasp._cli import (
    ArgumentParser,
    RegraspInputError,
    fraction,
    non_negative_float,
    non_negative_int,
    positive_float,
    positive_int,
    run_main,
)
from regrasp.dataset import (
    GraspDataset,
    GraspRecords,
    PreprocessParams,
    cells_by_file,
    channel_stats,
    files_sha256,
    lateral_end_visible,
    split_mask,
    warn_if_mixed_physics,
    with_simulated_regrasps,
)
from regrasp.export import DEFAULT_SENSOR, build_metadata, export_torchscript
from regrasp.model import BACKBONES, GraspQualityNet

#: Decision boundary between failed and successful grasps (on labels and predictions).
DECISION_BOUNDARY = 0.5


#: What :class:`TrainConfig` does with the executed regrasps of exploration data.
REGRASP_SAMPLES: tuple[str, ...] = ("none", "simulated")

#: Unit of the auxiliary offset target (:attr:`TrainConfig.offset_weight`): 5 cm, about the
#: largest lateral noise offset of the paper's objects, so the target is of order one.
OFFSET_SCALE_M = 0.05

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


@dataclass
class TrainResult:
    """What :func:`fit` returns."""

    model: GraspQualityNet
    preprocess: PreprocessParams
    #: One dict per epoch run (train loss/accuracy, validation loss/accuracy, seconds).
    history: list[dict[str, float]] = field(default_factory=list)
    #: 1-based epoch whose weights the model holds.
    best_epoch: int = 0


def accuracy(pred: np.ndarray, label: np.ndarray) -> float:
    """Share of grasps on the right side of the decision boundary (prediction > 0.5 vs
    label > 0.5). NaN for no grasps."""
    if len(label) == 0:
        return float("nan")
    return float(np.mean((pred > DECISION_BOUNDARY) == (label > DECISION_BOUNDARY)))


def majority_accuracy(train_label: np.ndarray, test_label: np.ndarray) -> float:
    """Accuracy on ``test_label`` of always predicting the majority class of ``train_label``."""
    if len(test_label) == 0:
        return float("nan")
    success = np.mean(train_label > DECISION_BOUNDARY) > 0.5
    return float(np.mean((test_label > DECISION_BOUNDARY) == success))


class Batches:
    """Mini-batches ``(left, right, label, weight, target)`` of a :class:`GraspDataset`, each
    preprocessed in one pass (no per-item collation); ``weight`` holds the batch's per-grasp loss
    weights and ``target`` its auxiliary targets, each None when the loader was given none. With
    ``shuffle`` the order is a fresh permutation per pass, drawn from a generator seeded once with
    ``seed``, so the whole run is reproducible."""

    def __init__(
        self,
        dataset: GraspDataset,
        batch_size: int,
        shuffle: bool,
        seed: int,
        weights: np.ndarray | None = None,
        targets: np.ndarray | None = None,
    ) -> None:
        self.dataset = dataset
        #: Per-grasp loss weights (dataset order), or None.
        self.weights = None if weights is None else torch.from_numpy(weights.astype(np.float32))
        #: Per-grasp auxiliary regression targets (dataset order, NaN: none), or None.
        self.targets = None if targets is None else torch.from_numpy(targets.astype(np.float32))
        self.batch_size = batch_size
        self.shuffle = shuffle
        self.generator = torch.Generator()
        self.generator.manual_seed(seed)

    def __len__(self) -> int:
        return (len(self.dataset) + self.batch_size - 1) // self.batch_size

    def __iter__(
        self,
    ) -> Iterator[
        tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None, torch.Tensor | None]
    ]:
        n = len(self.dataset)
        if self.shuffle:
            order = torch.randperm(n, generator=self.generator).numpy()
        else:
            order = np.arange(n)
        labels = torch.from_numpy(np.ascontiguousarray(self.dataset.labels, dtype=np.float32))
        for start in range(0, n, self.batch_size):
            index = order[start : start + self.batch_size]
            left, right = self.dataset.tensors(index)
            if self.dataset.transform is not None:
                pairs = [self.dataset.transform(a, b) for a, b in zip(left, right, strict=True)]
                left = torch.stack([a for a, _ in pairs])
                right = torch.stack([b for _, b in pairs])
            rows = torch.from_numpy(index)
            weight = None if self.weights is None else self.weights[rows]
            target = None if self.targets is None else self.targets[rows]
            yield left, right, labels[rows], weight, target


class GroupBatches:
    """Mini-batches of candidate groups of a :class:`GraspDataset` for the ranking loss: a real
    grasp with its simulated regrasps (:meth:`regrasp.dataset.GraspRecords.candidate_groups`),
    one group being what the planner scores for one grasp — with a dense exploration (``regrasp
    collect --explore-every-motion``) the whole candidate line, otherwise the one executed
    regrasp. Each batch holds whole groups, as many as fit in ``batch_size`` rows (at least
    one): ``(left, right, group, label)`` with ``group`` the batch-local group number of every
    row. Seeded like :class:`Batches`."""

    def __init__(self, dataset: GraspDataset, batch_size: int, seed: int) -> None:
        self.dataset = dataset
        self.batch_size = batch_size
        #: Row indices of each group, its real grasp first.
        self.groups = [
            np.concatenate([[real], sim]).astype(np.int64)
            for real, sim in dataset.records.candidate_groups()
        ]
        self.labels = torch.from_numpy(np.ascontiguousarray(dataset.labels, dtype=np.float32))
        self.generator = torch.Generator()
        self.generator.manual_seed(seed)

    def __len__(self) -> int:
        return len(self.groups)

    def forever(self) -> Iterator[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]]:
        """Endless batches, a fresh permutation of the groups per pass."""
        while True:
            order = torch.randperm(len(self.groups), generator=self.generator).tolist()
            batch: list[np.ndarray] = []
            rows = 0
            for g in order:
                size = len(self.groups[g])
                if batch and rows + size > self.batch_size:
                    yield self._batch(batch)
                    batch, rows = [], 0
                batch.append(self.groups[g])
                rows += size
            if batch:
                yield self._batch(batch)

    def _batch(
        self, groups: list[np.ndarray]
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        index = np.concatenate(groups)
        left, right = self.dataset.tensors(index)
        group = torch.cat(
            [torch.full((len(g),), k, dtype=torch.int64) for k, g in enumerate(groups)]
        )
        return left, right, group, self.labels[torch.from_numpy(index)]


def ranking_loss(
    model: GraspQualityNet,
    batch: tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor],
    augment: str,
    generator: torch.Generator,
) -> torch.Tensor:
    """The Bradley–Terry ranking loss of :attr:`TrainConfig.pair_weight` on one
    :class:`GroupBatches` batch: the mean over every pair ``(i, j)`` of candidates of the same
    grasp of ``BCE(σ(logit_i − logit_j), ½ + (label_i − label_j) / 2)``. Each group takes one
    draw of the symmetry augmentation, so its candidates differ only by their motion."""
    left, right, group, label = batch
    c, hw = left.shape[1], left.shape[2:]
    left, right = left.clone(), right.clone()
    for k in range(int(group.max()) + 1):
        rows = torch.nonzero(group == k).flatten()
        n = len(rows)
        # Stacked along channels, a group takes one draw of the (channel-agnostic) augmentation.
        a, b = augment_batch(
            left[rows].reshape(1, n * c, *hw),
            right[rows].reshape(1, n * c, *hw),
            augment,
            generator,
        )
        left[rows], right[rows] = a.reshape(n, c, *hw), b.reshape(n, c, *hw)
    logits = model.logits(left, right)
    same = (group[:, None] == group[None, :]).triu(diagonal=1)
    i, j = torch.nonzero(same, as_tuple=True)
    target = (0.5 + 0.5 * (label[i] - label[j])).clamp(0.0, 1.0)
    return F.binary_cross_entropy_with_logits(logits[i] - logits[j], target)


def _keeps_contact(records: GraspRecords, row: int) -> bool:
    """Whether both imprints of ``row`` show contact against their backgrounds (the Rust
    ``ContactMask`` defaults): on a simulated grasp, the planner's contact check."""
    from regrasp import _native

    return all(
        _native.contact_column_span(
            np.ascontiguousarray(getattr(records, pad)[row]),
            np.ascontiguousarray(getattr(records, f"{pad}_background")[row]),
        )
        is not None
        for pad in ("left", "right")
    )


@dataclass(frozen=True)
class CandidateChoices:
    """The tactile planner's choice replayed on densely explored grasps, one entry per grasp
    (see :func:`candidate_choices`): labels of the outcome of each way of choosing."""

    #: Object of each grasp.
    objects: np.ndarray
    #: Grasp id of each grasp.
    grasp_ids: np.ndarray
    #: Label of keeping the grasp (the zero motion).
    keep: np.ndarray
    #: Label of the plain argmax's candidate (the planner's default).
    tactile: np.ndarray
    #: Label of the best candidate that keeps contact on both pads (``--require-contact``).
    tactile_require_contact: np.ndarray
    #: The best label among the candidates (hindsight).
    hindsight: np.ndarray
    #: Whether the plain argmax moves the grasp.
    moved: np.ndarray
    #: Whether the grasp's imprints show a lateral end of the object
    #: (:func:`regrasp.dataset.lateral_end_visible`, as in Table II's direction table).
    end_visible: np.ndarray
    #: The model's predicted quality of the grasp as it is (its own imprints, unshifted).
    keep_predicted: np.ndarray

    def __len__(self) -> int:
        return len(self.keep)

    def select(self, mask: np.ndarray) -> CandidateChoices:
        """The grasps where ``mask`` holds."""
        return CandidateChoices(**{f.name: getattr(self, f.name)[mask] for f in fields(self)})

    def summary(self) -> dict[str, float]:
        """Success rates (label > 0.5) of each way of choosing, the fraction of grasps moved, the
        number of grasps, and the metric's accuracy on the grasps as they are (Table I's measure,
        decision boundary 0.5, on these initial grasps)."""

        def holds(values: np.ndarray) -> np.ndarray:
            return values > DECISION_BOUNDARY

        def rate(values: np.ndarray) -> float:
            return float(np.mean(holds(values)))

        return {
            "planner_grasps": float(len(self)),
            "keep_success": rate(self.keep),
            "planner_success": rate(self.tactile),
            "planner_success_require_contact": rate(self.tactile_require_contact),
            "hindsight_success": rate(self.hindsight),
            "planner_moved": float(np.mean(self.moved)),
            "metric_accuracy": float(np.mean(holds(self.keep_predicted) == holds(self.keep))),
        }


def candidate_choices(
    pred: np.ndarray,
    dataset: GraspDataset,
    min_gain: float = 0.0,
    max_motion_m: float = math.inf,
    smoothing_m: float = 0.0,
) -> CandidateChoices | None:
    """What the tactile planner would have chosen on the densely explored grasps of ``dataset``
    (``regrasp collect --explore-every-motion``), given the qualities ``pred`` predicted for
    every row (dataset order), and the measured outcome of that choice. For every real grasp with
    at least two non-zero simulated motions, the candidates are the grasp itself (the zero
    motion: its imprints unshifted, its outcome its own label) and its non-zero simulated
    motions (each outcome the label that motion got when executed); the argmax is "executed" by
    looking its outcome up, as the plain argmax (the planner's default) and with the contact
    check of ``--require-contact`` (a candidate whose simulated imprints lose contact on a pad
    is never chosen); with ``min_gain`` > 0 the grasp is kept unless the chosen candidate's
    predicted quality beats keeping it by at least that much (the planner's ``--min-gain``), and
    only motions up to ``max_motion_m`` are candidates (``--max-motion-mm``; the hindsight
    bound is then over those too); with ``smoothing_m`` > 0 the candidates are ranked by their
    qualities smoothed over the motions (:func:`smooth_over_motions`, the planner's
    ``--smooth-mm``). None without such grasps."""
    records = dataset.records
    if records.simulated_motion_m is None:
        return None
    labels = dataset.labels

    def choose(pool: np.ndarray, score: np.ndarray) -> int:
        """Row of the planner's choice among ``pool`` (the grasp itself first), whose
        scores are ``score``."""
        k = int(np.argmax(score))
        return int(pool[0] if score[k] - score[0] < min_gain else pool[k])

    rows: list[int] = []
    keep, plain, checked, best, moved, keep_predicted = [], [], [], [], [], []
    for real, sim in records.candidate_groups():
        motion = records.simulated_motion_m[sim]
        zero = np.all(np.abs(motion) < 1e-9, axis=1)
        reachable = np.linalg.norm(motion, axis=1) <= max_motion_m + 1e-9
        candidates = np.concatenate([[real], sim[~zero & reachable]])
        if len(candidates) < 3:
            continue
        in_contact = np.asarray([True] + [_keeps_contact(records, r) for r in candidates[1:]])
        motions = np.concatenate([np.zeros((1, 2)), motion[~zero & reachable]])
        score = smooth_over_motions(motions, pred[candidates], smoothing_m)
        pick = choose(candidates, score)
        rows.append(real)
        keep.append(labels[real])
        plain.append(labels[pick])
        checked.append(labels[choose(candidates[in_contact], score[in_contact])])
        best.append(labels[candidates].max())
        moved.append(pick != real)
        keep_predicted.append(pred[real])
    if not rows:
        return None
    return CandidateChoices(
        objects=records.objects[rows],
        grasp_ids=records.grasp_ids[rows],
        keep=np.asarray(keep, dtype=np.float32),
        tactile=np.asarray(plain, dtype=np.float32),
        tactile_require_contact=np.asarray(checked, dtype=np.float32),
        hindsight=np.asarray(best, dtype=np.float32),
        moved=np.asarray(moved, dtype=bool),
        end_visible=lateral_end_visible(records.select(np.asarray(rows))),
        keep_predicted=np.asarray(keep_predicted, dtype=np.float32),
    )


def smooth_over_motions(motions_m: np.ndarray, quality: np.ndarray, sigma_m: float) -> np.ndarray:
    """Each candidate's quality replaced by the mean of all candidates' qualities weighted by a
    Gaussian (standard deviation ``sigma_m``) of the distance between their motions
    (``motions_m``: K×2, metres): the planner's ``--smooth-mm`` (Rust
    ``regrasp_planner::smooth_over_motions``). ``quality`` itself (as float64) when ``sigma_m``
    is 0.

    >>> import numpy as np
    >>> line = np.array([[-0.006, 0.0], [0.0, 0.0], [0.006, 0.0]])
    >>> smooth_over_motions(line, np.array([0.0, 0.9, 0.0]), 0.005).round(3).tolist()
    [0.284, 0.456, 0.284]
    """
    quality = np.asarray(quality, dtype=np.float64)
    if sigma_m <= 0:
        return quality
    d2 = ((motions_m[:, None, :] - motions_m[None, :, :]) ** 2).sum(axis=-1)
    weight = np.exp(-d2 / (2.0 * sigma_m**2))
    return weight @ quality / weight.sum(axis=1)


def planner_choice(pred: np.ndarray, dataset: GraspDataset) -> dict[str, float] | None:
    """:meth:`CandidateChoices.summary` of :func:`candidate_choices`: an offline proxy of Table
    II measured on the training objects' own grasps, so that a recipe can be chosen without
    looking at the test objects. ``planner_success`` is the plain argmax (the planner's
    default), ``planner_success_require_contact`` the choice with the contact check; also the
    success of keeping every grasp and of the best candidate (hindsight), the fraction of
    grasps moved and the number of grasps. None without densely explored grasps."""
    choices = candidate_choices(pred, dataset)
    return None if choices is None else choices.summary()


@torch.no_grad()
def predict(
    model: torch.nn.Module,
    dataset: GraspDataset,
    batch_size: int = 64,
    progress: str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Qualities predicted by ``model`` (eval mode) for every grasp of ``dataset``, and the
    labels, as float32 arrays in dataset order. ``progress``: a tqdm bar with this label."""
    from tqdm import tqdm

    model.eval()
    preds, labels = [], []
    batches = Batches(dataset, batch_size, shuffle=False, seed=0)
    bar = tqdm(batches, desc=progress, unit="batch", disable=progress is None, leave=False)
    for left, right, label, _, _ in bar:
        preds.append(model(left, right).float().numpy())
        labels.append(label.numpy())
    return np.concatenate(preds), np.concatenate(labels)


@torch.no_grad()
def recalibrate_batchnorm(
    model: torch.nn.Module, dataset: GraspDataset, max_grasps: int = 256, batch_size: int = 64
) -> None:
    """Replaces every BatchNorm layer's running statistics by the exact average over (an evenly
    spaced sample of at most ``max_grasps``) grasps of ``dataset`` under the current weights
    ("precise BN"). The momentum-averaged statistics lag the weights, which on small datasets
    makes eval-mode predictions collapse towards one class."""
    norms = [m for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    if not norms:
        return
    saved = [(m, m.momentum) for m in norms]
    for m in norms:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    was_training = model.training
    model.train()
    n = len(dataset)
    index = np.unique(np.linspace(0, n - 1, num=min(n, max_grasps)).round().astype(np.int64))
    for start in range(0, len(index), batch_size):
        left, right = dataset.tensors(index[start : start + batch_size])
        model(left, right)
    for m, momentum in saved:
        m.momentum = momentum
    model.train(was_training)


def _bce(pred: np.ndarray, label: np.ndarray) -> float:
    p = np.clip(pred.astype(np.float64), 1e-7, 1 - 1e-7)
    return float(-np.mean(label * np.log(p) + (1 - label) * np.log(1 - p)))


def load_initial_weights(model: GraspQualityNet, path: str | Path) -> None:
    """Copies every weight of the exported model at ``path`` (:attr:`TrainConfig.init_from`) into
    ``model``. Raises :class:`RegraspInputError` naming the file when it is not an exported
    model, was trained with another backbone, or its weights do not fit."""
    from regrasp.export import load_torchscript

    module, metadata = load_torchscript(path)
    if metadata.get("backbone") != model.backbone_name:
        raise RegraspInputError(
            f"{path}: initial model has backbone {metadata.get('backbone')!r}, "
            f"this run trains {model.backbone_name!r}"
        )
    try:
        model.load_state_dict(module.state_dict(), strict=True)
    except RuntimeError as err:
        raise RegraspInputError(
            f"{path}: weights do not fit the network: {' '.join(str(err).split())}"
        ) from None


def objects_seen(path: str | Path) -> list[str]:
    """Every object whose grasps shaped the exported model at ``path``: its own training
    objects and, through ``--init-from``, those of the model it started from (recorded as
    ``training.objects_seen``; older models record only ``training.objects``)."""
    from regrasp.export import load_torchscript

    _, metadata = load_torchscript(path)
    training = metadata.get("training", {})
    seen = training.get("objects_seen", training.get("objects", []))
    return sorted({str(name) for name in seen})


def fit(
    train_set: GraspDataset,
    val_set: GraspDataset | None,
    config: TrainConfig,
    checkpoint_dir: Path | None = None,
    on_epoch: Callable[[dict[str, float]], None] | None = None,
) -> TrainResult:
    """Trains a fresh :class:`GraspQualityNet` on ``train_set``.

    Measures the normalisation statistics on ``train_set``, applies them to both sets, then runs
    ``config.epochs`` epochs of Adam on BCE (or fewer with early stopping on ``val_set``'s loss).
    Writes ``epoch_K.pt`` checkpoints into ``checkpoint_dir`` when given.
    """
    config.check()
    if config.threads is not None:
        torch.set_num_threads(config.threads)
    if len(train_set) == 0:
        raise RegraspInputError("the training split is empty")
    sensor_size = tuple(train_set.records.left.shape[1:3])
    size = config.input_size_px or (int(sensor_size[0]), int(sensor_size[1]))
    base = PreprocessParams(
        input_hw=size, background="subtract" if config.subtract_background else "none"
    )
    mean, std = channel_stats(train_set.with_preprocess(base))
    preprocess = base.with_stats(mean, std)
    train_set = train_set.with_preprocess(preprocess)
    if config.cache:
        train_set = train_set.cached()
    if val_set is not None and len(val_set) == 0:
        val_set = None
    if val_set is not None:
        val_set = val_set.with_preprocess(preprocess)
        if config.cache:
            val_set = val_set.cached()

    torch.manual_seed(config.seed)
    model = GraspQualityNet(config.backbone, pretrained=config.pretrained)
    if config.init_from is not None:
        load_initial_weights(model, config.init_from)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    weights = (
        object_balance_weights(train_set.objects, train_set.labels)
        if config.balance == "objects"
        else None
    )
    offset_head: torch.nn.Linear | None = None
    targets = None
    if config.offset_weight > 0:
        targets = offset_targets(train_set.records)
        if not np.isfinite(targets).any():
            raise RegraspInputError(
                "--offset-weight: the training data records no noise offset for its grasps"
            )
        offset_head = torch.nn.Linear(2 * model.feature_channels, 1)
        optimizer = torch.optim.Adam([*model.parameters(), *offset_head.parameters()], lr=config.lr)
    loader = Batches(
        train_set,
        config.batch_size,
        shuffle=True,
        seed=config.seed,
        weights=weights,
        targets=targets,
    )
    augment_generator = torch.Generator()
    augment_generator.manual_seed(config.seed + 1)
    scheduler = (
        torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=config.epochs * len(loader))
        if config.schedule == "cosine"
        else None
    )

    pair_stream = None
    if config.pair_weight > 0:
        groups = GroupBatches(train_set, max(2, config.batch_size // 2), config.seed + 2)
        if len(groups) == 0:
            raise RegraspInputError(
                "--pair-weight: the training split holds no (grasp, simulated regrasp) pair"
            )
        pair_stream = groups.forever()

    result = TrainResult(model=model, preprocess=preprocess)
    best_loss = math.inf
    best_state: dict[str, torch.Tensor] | None = None
    stale = 0
    if checkpoint_dir is not None:
        checkpoint_dir.mkdir(parents=True, exist_ok=True)
    for epoch in range(1, config.epochs + 1):
        start = time.perf_counter()
        model.train()
        loss_sum, correct, seen = 0.0, 0, 0
        batches = loader
        if config.progress:
            from tqdm import tqdm

            batches = tqdm(
                loader, desc=f"epoch {epoch}/{config.epochs}", leave=False, file=sys.stderr
            )
        for left, right, label, weight, target in batches:
            left, right = augment_batch(left, right, config.augment, augment_generator)
            optimizer.zero_grad()
            joined = model.embedding(left, right)
            logits = model.head(joined).squeeze(1)
            loss = F.binary_cross_entropy_with_logits(logits, label, weight=weight)
            if offset_head is not None and target is not None:
                known = torch.isfinite(target)
                if bool(known.any()):
                    guess = offset_head(joined[known]).squeeze(1)
                    loss = loss + config.offset_weight * F.smooth_l1_loss(guess, target[known])
            if pair_stream is not None:
                loss = loss + config.pair_weight * ranking_loss(
                    model, next(pair_stream), config.augment, augment_generator
                )
            loss.backward()
            optimizer.step()
            if scheduler is not None:
                scheduler.step()
            n = len(label)
            loss_sum += float(loss.detach()) * n
            correct += int(((logits > 0) == (label > DECISION_BOUNDARY)).sum())
            seen += n
        recalibrate_batchnorm(model, train_set)
        row: dict[str, float] = {
            "epoch": epoch,
            "train_loss": loss_sum / seen,
            "train_accuracy_running": correct / seen,
        }
        if val_set is not None:
            pred, label_np = predict(model, val_set)
            row["val_loss"] = _bce(pred, label_np)
            row["val_accuracy"] = accuracy(pred, label_np)
            choice = planner_choice(pred, val_set)
            if choice is not None:
                row["val_planner_success"] = choice["planner_success"]
        row["seconds"] = time.perf_counter() - start
        result.history.append(row)
        if checkpoint_dir is not None:
            torch.save(
                {
                    "epoch": epoch,
                    "model": model.state_dict(),
                    "optimizer": optimizer.state_dict(),
                    "scheduler": None if scheduler is None else scheduler.state_dict(),
                    "config": asdict(config),
                    "preprocess": preprocess.to_json(),
                    "metrics": row,
                },
                checkpoint_dir / f"epoch_{epoch}.pt",
            )
        if on_epoch is not None:
            on_epoch(row)
        if val_set is not None and config.patience is not None:
            if row["val_loss"] < best_loss:
                best_loss = row["val_loss"]
                best_state = copy.deepcopy(model.state_dict())
                result.best_epoch = epoch
                stale = 0
            else:
                stale += 1
                if stale >= config.patience:
                    break
        else:
            result.best_epoch = epoch
    if best_state is not None:
        model.load_state_dict(best_state)
    model.eval()
    return result


def offset_targets(records: GraspRecords) -> np.ndarray:
    """The auxiliary target of :attr:`TrainConfig.offset_weight` for every row of ``records``:
    ``|offset_m| / OFFSET_SCALE_M`` for a real grasp whose noise offset is recorded, NaN for a
    simulated regrasp (its hand is elsewhere) or where no offset is recorded. The magnitude,
    not the sign: the pad-swap augmentation turns the hand about its vertical axis, which
    reverses the lateral direction."""
    n = len(records)
    if records.offset_m is None:
        return np.full(n, np.nan, np.float32)
    out = np.abs(np.asarray(records.offset_m, np.float64)) / OFFSET_SCALE_M
    if records.simulated_motion_m is not None:
        out[np.isfinite(np.asarray(records.simulated_motion_m)).any(axis=-1)] = np.nan
    return out.astype(np.float32)


def training_view(dataset: GraspDataset, config: TrainConfig) -> GraspDataset:
    """The grasps ``fit`` trains on for ``config``: ``dataset`` itself, or with
    ``regrasp_samples="simulated"`` ``dataset`` plus the simulated imprints of its executed
    regrasps (:func:`regrasp.dataset.with_simulated_regrasps`, with the shipped sensor geometry
    and mirror width). Raises :class:`RegraspInputError` when that option meets data without
    regrasps."""
    if config.regrasp_samples == "none":
        return dataset
    if not dataset.records.has_regrasp.any():
        where = ", ".join(dataset.records.sources) or "the data"
        raise RegraspInputError(
            f"{where}: --regrasp-samples simulated needs data collected with "
            "`regrasp collect --random-regrasp-mm`; these grasps have no regrasp"
        )
    return GraspDataset(
        records=with_simulated_regrasps(
            dataset.records,
            active_area_m=DEFAULT_SENSOR["active_area_m"],
            mirror_width_px=dataset.preprocess.mirror_width_px,
        ),
        transform=dataset.transform,
        preprocess=dataset.preprocess,
    )


def train_files(
    paths: Sequence[str | Path],
    out: str | Path,
    config: TrainConfig,
    objects: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Reads ``paths``, splits them (seeded, by grasp hash), trains, and exports TorchScript to
    ``out``. Returns the metadata written into the model."""
    config.check()
    out = Path(out)
    dataset = training_view(GraspDataset(paths, objects=objects), config)
    held_out = split_mask(
        dataset.objects, dataset.records.grasp_ids, config.val_fraction, config.seed
    )
    train_set = dataset.subset(~held_out)
    val_set = dataset.subset(held_out) if held_out.any() else None
    # The two splits are copies: let the whole set go before training caches its tensors
    # (with dense exploration data the whole set is several GB).
    resolution_px = [int(v) for v in dataset.records.left.shape[1:3]]
    trained_objects = sorted(set(dataset.objects.tolist()))
    cells = dataset.records.cells
    warn_if_mixed_physics(cells, "train")
    del dataset
    if len(train_set) == 0:
        raise RegraspInputError("every grasp fell into the validation split; lower --val-fraction")
    checkpoint_dir = out.with_name(out.name + ".ckpt")
    metrics_path = checkpoint_dir / "metrics.json"

    history: list[dict[str, float]] = []

    def on_epoch(row: dict[str, float]) -> None:
        history.append(row)
        metrics_path.write_text(json.dumps(history, indent=2))
        if not config.progress:
            return
        parts = [f"{k}={v:.4f}" for k, v in row.items() if k != "epoch"]
        print(f"epoch {int(row['epoch'])}: " + " ".join(parts), file=sys.stderr)

    result = fit(train_set, val_set, config, checkpoint_dir=checkpoint_dir, on_epoch=on_epoch)
    train_pred, train_label = predict(result.model, train_set.with_preprocess(result.preprocess))
    metrics: dict[str, Any] = {
        "train_accuracy": accuracy(train_pred, train_label),
        "train_grasps": len(train_set),
        "val_grasps": 0 if val_set is None else len(val_set),
        "best_epoch": result.best_epoch,
        "epochs_run": len(result.history),
        "history": result.history,
    }
    if val_set is not None:
        val_pred, val_label = predict(result.model, val_set.with_preprocess(result.preprocess))
        metrics["val_accuracy"] = accuracy(val_pred, val_label)
        metrics["val_majority_accuracy"] = majority_accuracy(train_label, val_label)
        choice = planner_choice(val_pred, val_set)
        if choice is not None:
            metrics["val_planner_choice"] = choice
    sensor = dict(DEFAULT_SENSOR)
    sensor["resolution_px"] = resolution_px
    seen = set(trained_objects)
    if config.init_from is not None:
        seen |= set(objects_seen(config.init_from))
    training = {
        "data_files": [str(p) for p in paths],
        "data_sha256": files_sha256(paths),
        "objects": trained_objects,
        "objects_seen": sorted(seen),
        "cells": cells_by_file(cells),
        "init_from": (
            None
            if config.init_from is None
            else {"path": str(config.init_from), "sha256": files_sha256([config.init_from])}
        ),
        "seed": config.seed,
        "epochs": config.epochs,
        "config": asdict(config),
        "torch_version": torch.__version__,
        "metrics": metrics,
    }
    metadata = build_metadata(result.model, result.preprocess, training, sensor=sensor)
    export_torchscript(result.model, out, metadata)
    return metadata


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
        "--pair-weight",
        type=non_negative_float,
        default=TrainConfig.pair_weight,
        help="weight of the within-grasp ranking loss over each grasp's simulated candidates "
        "(needs --regrasp-samples simulated; default %(default)s: off)",
    )


def build_parser(prog: str = "regrasp train") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.train``."""
    p = ArgumentParser(prog=prog, description="Train the tactile grasp-quality network.")
    p.add_argument("--data", nargs="+", required=True, metavar="FILE.mcap", help="collect files")
    p.add_argument("--out", required=True, metavar="MODEL.pt", help="TorchScript file to write")
    p.add_argument("--epochs", type=positive_int, default=TrainConfig.epochs)
    p.add_argument("--backbone", choices=BACKBONES, default=TrainConfig.backbone)
    p.add_argument("--input-size", type=positive_int, nargs=2, metavar=("H", "W"), default=None)
    p.add_argument("--pretrained", metavar="PATH", default=None, help="local torchvision weights")
    p.add_argument(
        "--init-from",
        metavar="MODEL.pt",
        default=None,
        help="start from this exported model's weights (fine-tuning; same backbone)",
    )
    p.add_argument("--seed", type=non_negative_int, default=TrainConfig.seed)
    p.add_argument("--batch-size", type=positive_int, default=TrainConfig.batch_size)
    p.add_argument("--lr", type=positive_float, default=TrainConfig.lr)
    p.add_argument("--val-fraction", type=fraction, default=TrainConfig.val_fraction)
    p.add_argument("--patience", type=positive_int, default=None, help="early stopping")
    p.add_argument("--threads", type=positive_int, default=1, help="torch threads (default 1)")
    add_recipe_arguments(p)
    p.add_argument("--objects", nargs="+", default=None, help="train on these objects only")
    p.add_argument(
        "--no-background", action="store_true", help="do not subtract the background image"
    )
    p.add_argument("--quiet", action="store_true", help="no progress output")
    return p


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m regrasp.train``."""
    args = build_parser().parse_args(argv)
    config = TrainConfig(
        backbone=args.backbone,
        epochs=args.epochs,
        batch_size=args.batch_size,
        lr=args.lr,
        val_fraction=args.val_fraction,
        patience=args.patience,
        seed=args.seed,
        input_size_px=tuple(args.input_size) if args.input_size else None,
        pretrained=args.pretrained,
        init_from=args.init_from,
        subtract_background=not args.no_background,
        threads=args.threads,
        progress=not args.quiet,
        augment=args.augment,
        schedule=args.schedule,
        balance=args.balance,
        regrasp_samples=args.regrasp_samples,
        pair_weight=args.pair_weight,
        offset_weight=args.offset_weight,
    )
    metadata = train_files(args.data, args.out, config, objects=args.objects)
    m = metadata["training"]["metrics"]
    summary = f"wrote {args.out}: train accuracy {m['train_accuracy']:.3f}"
    if "val_accuracy" in m:
        summary += (
            f", validation accuracy {m['val_accuracy']:.3f} "
            f"(majority baseline {m['val_majority_accuracy']:.3f}, {m['val_grasps']} grasps)"
        )
    choice = m.get("val_planner_choice")
    if choice is not None:
        summary += (
            f"; planner on {int(choice['planner_grasps'])} explored validation grasps: "
            f"keep {choice['keep_success']:.1%}, tactile choice {choice['planner_success']:.1%} "
            f"(with --require-contact {choice['planner_success_require_contact']:.1%}), "
            f"hindsight {choice['hindsight_success']:.1%}"
        )
    print(summary)


if __name__ == "__main__":
    sys.exit(run_main("regrasp train", main, None))
