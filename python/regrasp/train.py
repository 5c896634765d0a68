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
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from regrasp._cli import (
    ArgumentParser,
    fraction,
    non_negative_int,
    positive_float,
    positive_int,
    run_main,
)
from regrasp.dataset import (
    GraspDataset,
    GraspRecords,
    PreprocessParams,
    add_topic_argument,
    cells_by_file,
    channel_stats,
    files_sha256,
    split_mask,
    warn_if_mixed_physics,
    with_simulated_regrasps,
)
from regrasp.errors import RegraspInputError
from regrasp.export import DEFAULT_SENSOR, build_metadata, export_torchscript
from regrasp.model import BACKBONES, GraspQualityNet
from regrasp.recipe import (
    AUGMENTATIONS as AUGMENTATIONS,
)
from regrasp.recipe import (
    OFFSET_SCALE_M,
    TrainConfig,
    add_recipe_arguments,
    augment_batch,
    config_from_args,
    object_balance_weights,
    resolve_device,
)
from regrasp.replay import (
    CandidateChoices as CandidateChoices,
)
from regrasp.replay import (
    candidate_choices as candidate_choices,
)
from regrasp.replay import (
    planner_choice,
)
from regrasp.replay import (
    smooth_over_motions as smooth_over_motions,
)
from regrasp.statistics import DECISION_BOUNDARY as DECISION_BOUNDARY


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


def model_device(model: torch.nn.Module) -> torch.device:
    """The device ``model``'s weights are on (:attr:`TrainConfig.device` while it trains)."""
    return next(model.parameters()).device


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
    device = model_device(model)
    left, right, group, label = (t.to(device) for t in (left, right, group, label))
    logits = model.logits(left, right)
    same = (group[:, None] == group[None, :]).triu(diagonal=1)
    i, j = torch.nonzero(same, as_tuple=True)
    target = (0.5 + 0.5 * (label[i] - label[j])).clamp(0.0, 1.0)
    return F.binary_cross_entropy_with_logits(logits[i] - logits[j], target)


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
    device = model_device(model)
    for left, right, label, _, _ in bar:
        preds.append(model(left.to(device), right.to(device)).float().cpu().numpy())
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
    device = model_device(model)
    for start in range(0, len(index), batch_size):
        left, right = dataset.tensors(index[start : start + batch_size])
        model(left.to(device), right.to(device))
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
    device = resolve_device(config.device)
    model = GraspQualityNet(config.backbone, pretrained=config.pretrained)
    if config.init_from is not None:
        load_initial_weights(model, config.init_from)
    model.to(device)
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
        offset_head = torch.nn.Linear(2 * model.feature_channels, 1).to(device)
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
            # Augmented on the CPU (its generator, so the draws do not depend on the device).
            left, right = augment_batch(left, right, config.augment, augment_generator)
            left, right, label = left.to(device), right.to(device), label.to(device)
            weight = None if weight is None else weight.to(device)
            target = None if target is None else target.to(device)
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
    # Back on the CPU: what follows (the final predictions, the TorchScript export) runs there.
    model.to("cpu")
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
    topics: Sequence[str] = (),
) -> dict[str, Any]:
    """Reads ``paths`` (grasp logs or ROS 2 bags, a lab's recording read through ``topics``),
    splits them (seeded, by grasp hash), trains, and exports TorchScript to
    ``out``. Returns the metadata written into the model."""
    config.check()
    out = Path(out)
    dataset = training_view(GraspDataset(paths, objects=objects, topics=topics), config)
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


def build_parser(prog: str = "regrasp train") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.train``."""
    p = ArgumentParser(prog=prog, description="Train the tactile grasp-quality network.")
    p.add_argument(
        "--data", nargs="+", required=True, metavar="FILE.mcap", help="grasp logs or ROS 2 bags"
    )
    add_topic_argument(p)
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
    config = config_from_args(args)
    metadata = train_files(args.data, args.out, config, objects=args.objects, topics=args.topic)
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
