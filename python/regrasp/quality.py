"""The paper's Table I: grasp-quality accuracy on known and unknown objects.

``python -m regrasp.quality`` (``regrasp eval quality`` calls it):

(a) **known objects**: every object's grasps are split (seeded hash of (seed, object, grasp id))
    into train and test (``--test-fraction``, default 0.1; the paper had about 2,800 / 200); one
    model is trained for a fixed number of epochs on the train split; accuracy with the decision
    boundary at 0.5 (prediction > 0.5 vs label > 0.5) on train and test.
(b) **unknown objects**: leave-one-object-out over the training objects (the paper's 12 when the
    data has them, else every object in the data); each fold's model is trained for the same fixed
    number of epochs on the other objects and scored on the held-out one.

``--extra-train-data FILE...`` adds grasps that every model trains on (the known-object model and
each fold's) and that are never scored: e.g. procedurally generated objects (``regrasp collect
--procedural N``), so that "unknown objects" means objects none of whose grasps were seen, with a
wider training distribution than the paper's 11. The extra files must not hold any scored object.
With ``--extra-only``, (b) is instead one model trained on the extra grasps alone and scored on
every object of ``--data``: objects of which the training set holds *none*.

Every row also gets the **majority-class baseline**: the accuracy of always predicting the
training set's majority class, which tells whether the network learned anything.

Writes ``table1.md``, ``table1.csv``, ``table1.json`` and ``table1.png`` (bars beside the paper's
numbers) into ``--out``.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from regrasp._cli import (
    ArgumentParser,
    RegraspInputError,
    fraction,
    non_negative_int,
    positive_int,
    run_main,
)
from regrasp.dataset import (
    GraspDataset,
    GraspRecords,
    cells_by_file,
    files_sha256,
    lateral_end_visible,
    physics_calibrations,
    split_mask,
    warn_if_mixed_physics,
)
from regrasp.model import BACKBONES
from regrasp.recipe import config_from_args
from regrasp.score import wilson_interval
from regrasp.table1 import (
    PAPER_KNOWN_TEST_ACCURACY,
    PAPER_KNOWN_TRAIN_ACCURACY,
    PAPER_UNKNOWN_ACCURACY,
    render_markdown,
    write_csv,
)
from regrasp.train import (
    DECISION_BOUNDARY,
    TrainConfig,
    TrainResult,
    accuracy,
    add_recipe_arguments,
    fit,
    majority_accuracy,
    objects_seen,
    predict,
    training_view,
)


def accuracy_ci95(value: float, grasps: int) -> list[float]:
    """The 95 % Wilson interval of an accuracy ``value`` measured on ``grasps`` grasps: one
    190-grasp split is good to about ± 5 points, which the table should say.

    >>> [round(v, 3) for v in accuracy_ci95(0.85, 200)]
    [0.794, 0.893]
    """
    return list(wilson_interval(round(value * grasps), grasps))


def _success_rate(label: np.ndarray) -> float:
    return float(np.mean(label > 0.5)) if len(label) else float("nan")


#: Neighbours of the offset oracle (see :func:`offset_oracle_accuracy`).
ORACLE_NEIGHBOURS = 31


def _nearest_offset_majority(
    pool_offset: np.ndarray, pool_success: np.ndarray, offset: float, neighbours: int
) -> bool:
    """Majority outcome of the ``neighbours`` pool grasps whose offsets are nearest ``offset``."""
    nearest = np.argsort(np.abs(pool_offset - offset), kind="stable")[:neighbours]
    return bool(pool_success[nearest].mean() > 0.5)


def offset_oracle_accuracy(
    train: GraspRecords, test: GraspRecords, neighbours: int = ORACLE_NEIGHBOURS
) -> float | None:
    """A privileged reference for the known-object split: each test grasp is predicted by the
    majority outcome of the ``neighbours`` training grasps of the same object whose simulated
    lateral noise offset is nearest to its own. It reads the ground truth no sensor sees, so it
    estimates how well the grasp outcome can be predicted at all from *where along the object* the
    hand closed. None when the log has no offsets."""
    if train.offset_m is None or test.offset_m is None or len(test) == 0:
        return None
    correct = 0
    for obj in np.unique(test.objects):
        pool = train.objects == obj
        pool_offset, pool_success = train.offset_m[pool], train.label[pool] > DECISION_BOUNDARY
        if len(pool_offset) == 0:
            continue
        mine = test.objects == obj
        for offset, label in zip(test.offset_m[mine], test.label[mine], strict=True):
            predicted = _nearest_offset_majority(pool_offset, pool_success, offset, neighbours)
            correct += int(predicted == (label > DECISION_BOUNDARY))
    return correct / len(test)


def visible_oracle_accuracy(
    train: GraspRecords, test: GraspRecords, neighbours: int = ORACLE_NEIGHBOURS
) -> float | None:
    """The :func:`offset_oracle_accuracy` reference limited to what the imprints show of the
    lateral position: a test grasp whose imprints show a lateral end of the object
    (:func:`regrasp.dataset.lateral_end_visible`) is predicted from the nearest-offset training
    grasps of its object that show an end too (with the object known, the end's place in the
    image gives the offset); one that shows none (the pads see the middle of the object, the
    offset is hidden) gets the majority outcome of its object's training grasps that show none.
    It estimates the known-object accuracy reachable from object identity plus the imprints'
    lateral information. None when the log has no offsets."""
    if train.offset_m is None or test.offset_m is None or len(test) == 0:
        return None
    train_end, test_end = lateral_end_visible(train), lateral_end_visible(test)
    correct = 0
    for obj in np.unique(test.objects):
        for end in (True, False):
            pool = (train.objects == obj) & (train_end == end)
            if not pool.any():
                pool = train.objects == obj
            pool_offset, pool_success = train.offset_m[pool], train.label[pool] > DECISION_BOUNDARY
            if len(pool_offset) == 0:
                continue
            mine = (test.objects == obj) & (test_end == end)
            for offset, label in zip(test.offset_m[mine], test.label[mine], strict=True):
                if end:
                    predicted = _nearest_offset_majority(
                        pool_offset, pool_success, offset, neighbours
                    )
                else:
                    predicted = bool(pool_success.mean() > 0.5)
                correct += int(predicted == (label > DECISION_BOUNDARY))
    return correct / len(test)


def end_rule_accuracy(train: GraspRecords, test: GraspRecords) -> float:
    """A one-bit, non-privileged reference for unknown objects: from ``train`` it learns the
    majority outcome of the grasps whose imprints show a lateral end of the object
    (:func:`regrasp.dataset.lateral_end_visible`) and of those that show none, and predicts
    every ``test`` grasp by that group's outcome. What a predictor that looked only at "is an end
    of the object in view" would score. NaN for no test grasps."""
    if len(test) == 0:
        return float("nan")
    train_end, test_end = lateral_end_visible(train), lateral_end_visible(test)
    success = train.label > DECISION_BOUNDARY
    predicted = np.empty(len(test), dtype=bool)
    for end in (True, False):
        group = success[train_end == end]
        outcome = bool(group.mean() > 0.5) if len(group) else bool(success.mean() > 0.5)
        predicted[test_end == end] = outcome
    return float(np.mean(predicted == (test.label > DECISION_BOUNDARY)))


def with_extra(train_set: GraspDataset, extra: GraspDataset | None) -> GraspDataset:
    """``train_set`` plus the always-trained ``extra`` grasps (``--extra-train-data``), under
    ``train_set``'s preprocessing; ``train_set`` itself when there are none."""
    if extra is None:
        return train_set
    return GraspDataset(
        records=GraspRecords.concatenate([train_set.records, extra.records]),
        transform=train_set.transform,
        preprocess=train_set.preprocess,
    )


def known_objects(
    dataset: GraspDataset,
    config: TrainConfig,
    test_fraction: float,
    extra: GraspDataset | None = None,
) -> dict[str, Any]:
    """Table I (a): one model on a seeded per-object train/test split (plus ``extra``, always
    in training)."""
    held_out = split_mask(dataset.objects, dataset.records.grasp_ids, test_fraction, config.seed)
    if not held_out.any():
        raise RegraspInputError(
            f"the test split is empty ({len(dataset)} grasps at --test-fraction {test_fraction})"
        )
    if held_out.all():
        raise RegraspInputError("the train split is empty; lower --test-fraction")
    train_set, test_set = dataset.subset(~held_out), dataset.subset(held_out)
    # Simulated regrasp samples (if asked for) join the training side only: the test grasps
    # stay the paper's, initial imprints with their own labels.
    fit_set = training_view(with_extra(train_set, extra), config)
    start, cpu_start = time.perf_counter(), time.process_time()
    result = fit(fit_set, None, config)
    train_pred, train_label = predict(result.model, train_set.with_preprocess(result.preprocess))
    test_pred, test_label = predict(result.model, test_set.with_preprocess(result.preprocess))
    test_accuracy = accuracy(test_pred, test_label)
    return {
        "train_grasps": len(train_set),
        # What the model was fitted on (more than train_grasps with --regrasp-samples).
        "fit_grasps": len(fit_set),
        "test_grasps": len(test_set),
        "train_accuracy": accuracy(train_pred, train_label),
        "test_accuracy": test_accuracy,
        "test_accuracy_ci95": accuracy_ci95(test_accuracy, len(test_set)),
        "train_majority_accuracy": majority_accuracy(train_label, train_label),
        "test_majority_accuracy": majority_accuracy(train_label, test_label),
        "test_success_rate": _success_rate(test_label),
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.process_time() - cpu_start,
        "paper_train_accuracy": PAPER_KNOWN_TRAIN_ACCURACY,
        "paper_test_accuracy": PAPER_KNOWN_TEST_ACCURACY,
        "test_offset_oracle_accuracy": offset_oracle_accuracy(train_set.records, test_set.records),
        "offset_oracle_neighbours": ORACLE_NEIGHBOURS,
        "test_visible_oracle_accuracy": visible_oracle_accuracy(
            train_set.records, test_set.records
        ),
        "test_end_visible_fraction": float(np.mean(lateral_end_visible(test_set.records))),
    }


def loo_objects(dataset: GraspDataset, requested: Sequence[str] | None) -> list[str]:
    """The objects leave-one-out runs over: ``requested``, else the paper's 12 present in the
    data (in the table's order), else every object in the data (sorted)."""
    present = sorted(set(dataset.objects.tolist()))
    if requested:
        unknown = [o for o in requested if o not in present]
        if unknown:
            raise RegraspInputError(
                f"unknown object(s) {', '.join(unknown)}; the data has {', '.join(present)}"
            )
        chosen = list(requested)
    else:
        chosen = [o for o in PAPER_UNKNOWN_ACCURACY if o in present] or present
    if len(chosen) < 2:
        raise RegraspInputError(
            f"leave-one-object-out needs at least 2 objects, the data has {', '.join(present)}"
        )
    return chosen


def _unknown_row(
    result: TrainResult, train_set: GraspDataset, test_set: GraspDataset, obj: str
) -> dict[str, Any]:
    """One Table I (b) row: ``result`` (trained on ``train_set``) scored on ``test_set``, the
    grasps of ``obj``; the caller adds ``seconds`` and ``cpu_seconds``."""
    pred, label = predict(result.model, test_set.with_preprocess(result.preprocess))
    scored = accuracy(pred, label)
    return {
        "object": obj,
        "grasps": len(test_set),
        "success_rate": _success_rate(label),
        "accuracy": scored,
        "accuracy_ci95": accuracy_ci95(scored, len(test_set)),
        "majority_accuracy": majority_accuracy(train_set.labels, label),
        "end_rule_accuracy": end_rule_accuracy(train_set.records, test_set.records),
        "paper_accuracy": PAPER_UNKNOWN_ACCURACY.get(obj),
    }


def _fold(
    pool: GraspDataset, obj: str, config: TrainConfig, extra: GraspDataset | None = None
) -> dict[str, Any]:
    """One leave-one-object-out fold: train on ``pool`` without ``obj`` (plus ``extra``),
    score on ``obj``."""
    start, cpu_start = time.perf_counter(), time.process_time()
    is_obj = pool.objects == obj
    train_set, test_set = pool.subset(~is_obj), pool.subset(is_obj)
    result = fit(training_view(with_extra(train_set, extra), config), None, config)
    row = _unknown_row(result, train_set, test_set, obj)
    row["seconds"] = time.perf_counter() - start
    row["cpu_seconds"] = time.process_time() - cpu_start
    return row


def extra_only_objects(
    dataset: GraspDataset, extra: GraspDataset, config: TrainConfig, objects: Sequence[str]
) -> list[dict[str, Any]]:
    """Table I (b) without folds: one model trained on ``extra`` alone, scored on each of
    ``objects`` (all of them unseen). Rows as :func:`unknown_objects`'; every row's
    ``seconds`` / ``cpu_seconds`` are the one fit's."""
    start, cpu_start = time.perf_counter(), time.process_time()
    result = fit(training_view(extra, config), None, config)
    timing = {
        "seconds": time.perf_counter() - start,
        "cpu_seconds": time.process_time() - cpu_start,
    }
    rows = []
    for obj in objects:
        test_set = dataset.subset(dataset.objects == obj)
        rows.append({**_unknown_row(result, extra, test_set, obj), **timing})
        _report_fold(rows[-1], len(rows), len(objects))
    return rows


def _read_limited(paths: Sequence[str | Path], grasps_per_object: int | None) -> GraspDataset:
    """The grasps of ``paths`` with an index below ``grasps_per_object`` (all if None)."""
    dataset = GraspDataset(paths)
    if grasps_per_object is not None:
        dataset = dataset.subset(dataset.records.grasp_ids < grasps_per_object)
    return dataset


def _read_extra(extra_paths: Sequence[str | Path]) -> GraspDataset | None:
    return GraspDataset(list(extra_paths)) if extra_paths else None


def _read_in_worker(paths: Sequence[str | Path], grasps_per_object: int | None) -> GraspDataset:
    """:func:`_read_limited` once per worker process and set of files: a worker that runs
    several folds (a process pool's or a Ray worker's) reads the files for the first only. The
    files' sizes and modification times are part of the key, so a long-lived worker re-reads a
    file that changed; nothing mutates a dataset (subsets and views are new objects)."""
    stats = tuple((str(p), os.stat(p).st_size, os.stat(p).st_mtime_ns) for p in paths)
    return _read_once(stats, grasps_per_object)


@functools.lru_cache(maxsize=2)
def _read_once(
    stats: tuple[tuple[str, int, int], ...], grasps_per_object: int | None
) -> GraspDataset:
    return _read_limited([path for path, _, _ in stats], grasps_per_object)


def _fold_in_worker(
    paths: Sequence[str | Path],
    grasps_per_object: int | None,
    objects: Sequence[str],
    obj: str,
    config: TrainConfig,
    extra_paths: Sequence[str | Path] = (),
) -> dict[str, Any]:
    """:func:`_fold` in a worker process: reads the data itself (nothing large is pickled)."""
    dataset = _read_in_worker(paths, grasps_per_object)
    pool = dataset.subset(np.isin(dataset.objects, list(objects)))
    return _fold(pool, obj, config, _read_extra(extra_paths))


def _known_in_worker(
    paths: Sequence[str | Path],
    grasps_per_object: int | None,
    config: TrainConfig,
    test_fraction: float,
    extra_paths: Sequence[str | Path] = (),
) -> dict[str, Any]:
    """:func:`known_objects` in a worker process, on the data :func:`evaluate` reads."""
    dataset = _read_in_worker(paths, grasps_per_object)
    return known_objects(dataset, config, test_fraction, _read_extra(extra_paths))


def _report_known(known: dict[str, Any]) -> None:
    print(
        f"known objects: train {known['train_accuracy']:.3f}, test "
        f"{known['test_accuracy']:.3f} (majority {known['test_majority_accuracy']:.3f})",
        file=sys.stderr,
    )


def _report_fold(row: dict[str, Any], done: int, total: int) -> None:
    print(
        f"[{done}/{total}] {row['object']}: accuracy {row['accuracy']:.3f} "
        f"(majority {row['majority_accuracy']:.3f}, {row['grasps']} grasps, "
        f"{row['seconds']:.0f} s)",
        file=sys.stderr,
    )


def unknown_objects(
    dataset: GraspDataset,
    config: TrainConfig,
    objects: Sequence[str],
    jobs: int = 1,
    paths: Sequence[str | Path] | None = None,
    grasps_per_object: int | None = None,
    extra: GraspDataset | None = None,
    extra_paths: Sequence[str | Path] = (),
    known_test_fraction: float | None = None,
    ray_address: str | None = None,
) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """Table I (b): for each object, a model trained on the others (``objects`` only, plus the
    grasps of ``extra_paths``), scored on it. With ``jobs`` > 1 the folds run in that many worker
    processes (each re-reads ``paths``, the files ``dataset`` came from, limited to
    ``grasps_per_object``, and ``extra_paths``, the files ``extra`` came from); every fold is
    seeded by ``config`` alone, so the rows are the same whatever ``jobs``.

    With ``known_test_fraction`` set, Table I (a) (:func:`known_objects`) runs too, as the first
    task of the same pool (so no core idles while it trains), and is returned beside the rows;
    otherwise the second value is None.

    With ``ray_address`` the folds (and the known split) are tasks on that Ray cluster instead
    (:class:`regrasp.cluster.RayPool`: the files go through the object store, each task reserves
    ``config.threads`` CPUs), ``jobs`` unused."""
    if ray_address is None and (jobs <= 1 or paths is None):
        known = None
        if known_test_fraction is not None:
            known = known_objects(dataset, config, known_test_fraction, extra)
            _report_known(known)
        pool = dataset.subset(np.isin(dataset.objects, list(objects)))
        rows = []
        for index, obj in enumerate(objects):
            rows.append(_fold(pool, obj, config, extra))
            _report_fold(rows[-1], index + 1, len(objects))
        return rows, known
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    by_object: dict[str, dict[str, Any]] = {}
    known_result: dict[str, Any] | None = None
    if ray_address is not None:
        from regrasp.cluster import RayPool

        files = [*(paths or []), *extra_paths]
        executor: Any = RayPool(ray_address, files, cpus_per_task=config.threads)
    else:
        context = multiprocessing.get_context("spawn")
        executor = ProcessPoolExecutor(max_workers=jobs, mp_context=context)
    with executor:
        known_future = None
        if known_test_fraction is not None:
            known_future = executor.submit(
                _known_in_worker,
                list(paths),
                grasps_per_object,
                config,
                known_test_fraction,
                list(extra_paths),
            )
        futures = [
            executor.submit(
                _fold_in_worker,
                list(paths),
                grasps_per_object,
                list(objects),
                obj,
                config,
                list(extra_paths),
            )
            for obj in objects
        ]
        pending = futures + ([known_future] if known_future is not None else [])
        for future in as_completed(pending):
            if future is known_future:
                known_result = future.result()
                _report_known(known_result)
                continue
            row = future.result()
            by_object[row["object"]] = row
            _report_fold(row, len(by_object), len(objects))
    return [by_object[obj] for obj in objects], known_result


def evaluate(
    paths: Sequence[str | Path],
    out_dir: str | Path,
    config: TrainConfig,
    test_fraction: float = 0.1,
    objects: Sequence[str] | None = None,
    known: bool = True,
    unknown: bool = True,
    grasps_per_object: int | None = None,
    jobs: int = 1,
    extra_train: Sequence[str | Path] = (),
    extra_only: bool = False,
    ray_address: str | None = None,
) -> dict[str, Any]:
    """Runs Table I on ``paths``, writes the report files into ``out_dir``, returns the report.
    ``jobs``: worker processes for the leave-one-object-out folds. ``extra_train``: files whose
    grasps every model also trains on and none is scored on (no scored object may be in them;
    ``grasps_per_object`` does not limit them). ``extra_only``: (b) is one model trained on
    ``extra_train`` alone instead of leave-one-out folds. ``ray_address``: the folds and the
    known split run as tasks on that Ray cluster (``local``, ``auto`` or ``HOST:PORT``)."""
    from regrasp.plots import plot_table1

    config = replace(config, val_fraction=0.0, patience=None)
    config.check()
    if not known and not unknown:
        raise RegraspInputError("nothing to do: both --skip-known and --skip-unknown given")
    if extra_only and not extra_train:
        raise RegraspInputError("--extra-only needs --extra-train-data")
    out_dir = Path(out_dir)
    start, cpu_start = time.perf_counter(), time.process_time()
    dataset = _read_limited(paths, grasps_per_object)
    loo = loo_objects(dataset, objects) if unknown else []
    extra = _read_extra(extra_train)
    scored = set(loo) | (set(dataset.objects.tolist()) if known else set())
    if extra is not None:
        overlap = sorted(scored & set(extra.objects.tolist()))
        if overlap:
            raise RegraspInputError(
                f"--extra-train-data {', '.join(map(str, extra_train))}: holds scored object(s) "
                f"{', '.join(overlap)}; extra training data must not contain them"
            )
    if config.init_from is not None:
        overlap = sorted(scored & set(objects_seen(config.init_from)))
        if overlap:
            raise RegraspInputError(
                f"--init-from {config.init_from}: the model was trained on scored object(s) "
                f"{', '.join(overlap)}; start from a model that has not seen them"
            )
    warn_if_mixed_physics(dataset.records.cells, "eval quality")
    report: dict[str, Any] = {
        "data_files": [str(p) for p in paths],
        "data_sha256": files_sha256(paths),
        "cells": cells_by_file(dataset.records.cells),
        "physics": physics_calibrations(dataset.records.cells),
        "grasps": len(dataset),
        "config": asdict(config),
        "test_fraction": test_fraction,
        "grasps_per_object_limit": grasps_per_object,
        "jobs": jobs,
        "ray": ray_address,
    }
    if extra is not None:
        report["extra_train"] = {
            "files": [str(p) for p in extra_train],
            "sha256": files_sha256(extra_train),
            "grasps": len(extra),
            "objects": len(set(extra.objects.tolist())),
        }
    # With workers, the known split trains in the folds' pool (one more task), not before it.
    pooled = jobs > 1 or ray_address is not None
    known_in_pool = known and unknown and not extra_only and pooled
    if known and not known_in_pool:
        report["known"] = known_objects(dataset, config, test_fraction, extra)
        _report_known(report["known"])
    if unknown and extra is not None and extra_only:
        rows = extra_only_objects(dataset, extra, config, loo)
    elif unknown:
        rows, known_result = unknown_objects(
            dataset,
            config,
            loo,
            jobs=jobs,
            paths=paths,
            grasps_per_object=grasps_per_object,
            extra=extra,
            extra_paths=list(extra_train),
            known_test_fraction=test_fraction if known_in_pool else None,
            ray_address=ray_address,
        )
        if known_result is not None:
            report["known"] = known_result
    if unknown:
        report["unknown"] = {
            "protocol": "extra_only" if extra_only else "leave_one_out",
            "rows": rows,
            "mean_accuracy": float(np.mean([r["accuracy"] for r in rows])),
            "mean_majority_accuracy": float(np.mean([r["majority_accuracy"] for r in rows])),
            "mean_end_rule_accuracy": float(np.mean([r["end_rule_accuracy"] for r in rows])),
        }
    report["seconds"] = time.perf_counter() - start
    report["cpu_seconds"] = time.process_time() - cpu_start
    if pooled and "unknown" in report:  # the folds' CPU time was spent in the workers
        report["cpu_seconds"] += sum(r["cpu_seconds"] for r in report["unknown"]["rows"])
        if known_in_pool:
            report["cpu_seconds"] += report["known"]["cpu_seconds"]
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "table1.json").write_text(json.dumps(report, indent=2))
    (out_dir / "table1.md").write_text(render_markdown(report))
    write_csv(report, out_dir / "table1.csv")
    plot_table1(report, out_dir / "table1.png")
    return report


def build_parser(prog: str = "regrasp eval quality") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.quality``."""
    p = ArgumentParser(prog=prog, description="Table I: grasp-quality accuracy.")
    p.add_argument("--data", nargs="+", required=True, metavar="FILE.mcap")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--epochs", type=positive_int, default=20, help="fixed epochs per model")
    p.add_argument("--backbone", choices=BACKBONES, default="small")
    p.add_argument("--input-size", type=positive_int, nargs=2, metavar=("H", "W"), default=None)
    p.add_argument("--pretrained", metavar="PATH", default=None)
    p.add_argument(
        "--init-from",
        metavar="MODEL.pt",
        default=None,
        help="every model starts from this exported model's weights (e.g. one trained on "
        "generated objects); it must not have seen a scored object",
    )
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--batch-size", type=positive_int, default=32)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--test-fraction", type=fraction, default=0.1)
    p.add_argument("--objects", nargs="+", default=None, help="leave-one-out over these objects")
    p.add_argument("--threads", type=positive_int, default=1, help="torch threads (default 1)")
    add_recipe_arguments(p)
    p.add_argument(
        "--grasps-per-object",
        type=positive_int,
        default=None,
        help="use only grasps with id < N of each object (a smaller, seed-identical subset)",
    )
    p.add_argument(
        "--jobs",
        type=positive_int,
        default=1,
        help="worker processes for the leave-one-object-out folds (same results whatever N)",
    )
    p.add_argument(
        "--extra-train-data",
        nargs="+",
        default=[],
        metavar="FILE.mcap",
        help="grasps every model also trains on, never scored (e.g. `regrasp collect "
        "--procedural N` objects); must not hold a scored object",
    )
    p.add_argument(
        "--extra-only",
        action="store_true",
        help="unknown objects: one model trained on --extra-train-data alone, scored on every "
        "object (instead of leave-one-out folds)",
    )
    p.add_argument(
        "--ray",
        metavar="ADDRESS",
        default=None,
        help="run the folds and the known split as tasks on a Ray cluster (local, auto or "
        "HOST:PORT; pip install 'regrasp[ray]'), each reserving --threads CPUs; --jobs unused",
    )
    p.add_argument("--skip-known", action="store_true")
    p.add_argument("--skip-unknown", action="store_true")
    return p


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m regrasp.quality``."""
    args = build_parser().parse_args(argv)
    config = config_from_args(args, progress=False)
    report = evaluate(
        args.data,
        args.out,
        config,
        test_fraction=args.test_fraction,
        objects=args.objects,
        known=not args.skip_known,
        unknown=not args.skip_unknown,
        grasps_per_object=args.grasps_per_object,
        jobs=args.jobs,
        extra_train=args.extra_train_data,
        extra_only=args.extra_only,
        ray_address=args.ray,
    )
    print(render_markdown(report))


if __name__ == "__main__":
    sys.exit(run_main("regrasp eval quality", main, None))
