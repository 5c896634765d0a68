"""Scores trained models on collected grasps: ``python -m regrasp.score`` (``regrasp eval model``
calls it).

Table I (``regrasp eval quality``) trains its own models; this scores models that already exist
(the shipped default, anything ``regrasp train`` wrote) on the initial grasps of any collect
files: new grasps of the training objects (a held-out known-object test), grasps of objects no
model saw (the test objects, a user's URDF), or real sensor recordings written in the same
format. Per ``--model``, per object and over all grasps: the grasps' success rate (label > 0.5),
the accuracy of the model's predicted quality at the decision boundary 0.5 with its 95 % Wilson
interval, the majority baseline of those grasps (the better constant guess, which knows their
success rate) and the mean predicted quality; then the same split by whether the imprints show a
lateral end of the object. Models after the first are compared with it grasp by grasp (exact
McNemar test on the grasps exactly one of the two classifies correctly).

Writes ``score.md``, ``score.csv``, ``score.json``, ``score.png`` and the per-grasp
``grasps.csv`` into ``--out``.

Example::

    python -m regrasp.score --model assets/models/default.pt --data data/test_objects.mcap \\
        --out results/score
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from regrasp._cli import ArgumentParser, positive_int, print_report, run_main
from regrasp.choice import (
    add_model_arguments,
    default_model,
    load_model,
    only_objects,
)
from regrasp.dataset import GraspDataset, files_sha256, lateral_end_visible, read_records
from regrasp.errors import RegraspInputError
from regrasp.export import preprocess_of
from regrasp.plots import grouped_bars, model_colour
from regrasp.statistics import DECISION_BOUNDARY, mcnemar
from regrasp.statistics import wilson_interval as wilson_interval
from regrasp.train import predict


def summarise(label: np.ndarray, predicted: np.ndarray) -> dict[str, Any]:
    """Accuracy (boundary 0.5) of ``predicted`` against ``label`` with its Wilson interval, the
    success rate, the majority baseline and the mean predicted quality of these grasps."""
    success = label > DECISION_BOUNDARY
    correct = (predicted > DECISION_BOUNDARY) == success
    n = len(label)
    rate = float(np.mean(success)) if n else 0.0
    return {
        "grasps": n,
        "success_rate": rate,
        "accuracy": float(np.mean(correct)) if n else 0.0,
        "accuracy_wilson95": list(wilson_interval(int(np.sum(correct)), n)),
        "majority_baseline": max(rate, 1.0 - rate),
        "mean_predicted": float(np.mean(predicted)) if n else 0.0,
    }


def _rows(
    objects: np.ndarray, label: np.ndarray, predicted: np.ndarray, end_visible: np.ndarray
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Per-object rows (sorted by name, then ``all``) and the rows by end visibility."""
    rows = [
        {"object": name, **summarise(label[objects == name], predicted[objects == name])}
        for name in sorted(set(objects.tolist()))
    ]
    rows.append({"object": "all", **summarise(label, predicted)})
    by_end = [
        {"end_visible": v, **summarise(label[end_visible == v], predicted[end_visible == v])}
        for v in (True, False)
        if np.any(end_visible == v)
    ]
    return rows, by_end


def evaluate(
    models: Sequence[str | Path],
    paths: Sequence[str | Path],
    out_dir: str | Path,
    objects: Sequence[str] | None = None,
    topics: Sequence[str] = (),
) -> dict[str, Any]:
    """Scores every model on the initial grasps of ``paths`` (grasp logs or ROS 2 bags, a lab's
    recording read through ``topics``; only ``objects`` if given), writes the report files
    into ``out_dir`` and returns the report. Every model is checked before any
    data is read; bad input is a :class:`RegraspInputError` and nothing is written."""
    if not models:
        raise RegraspInputError("no model given")
    start = time.perf_counter()
    loaded = [(Path(model), *load_model(Path(model))) for model in models]
    records = only_objects(read_records(paths, topics), paths, objects)
    if len(records) == 0:
        raise RegraspInputError(f"{', '.join(map(str, paths))}: no grasps")
    end_visible = lateral_end_visible(records)
    label = records.label.astype(np.float64)
    holds = label > DECISION_BOUNDARY
    report: dict[str, Any] = {
        "data_files": [str(p) for p in paths],
        "data_sha256": files_sha256(paths),
        "objects": objects and list(objects),
        "models": [],
    }
    predictions: list[np.ndarray] = []
    correct: list[np.ndarray] = []  # per model, 1 where it classifies the grasp right
    bar = tqdm(loaded, desc="models", unit="model", disable=len(loaded) < 2)
    for path, module, metadata in bar:
        dataset = GraspDataset(records=records).with_preprocess(preprocess_of(metadata))
        predicted, _ = predict(module, dataset, progress=f"scoring {path.name}")
        if not np.all(np.isfinite(predicted)):
            raise RegraspInputError(f"{path}: the model returned non-finite qualities")
        predicted = predicted.astype(np.float64)
        rows, by_end = _rows(records.objects, label, predicted, end_visible)
        entry: dict[str, Any] = {
            "path": str(path),
            "sha256": files_sha256([path]),
            "rows": rows,
            "by_end_visibility": by_end,
        }
        correct.append(((predicted > DECISION_BOUNDARY) == holds).astype(float))
        if predictions:
            entry["vs_first_model"] = mcnemar(correct[-1], correct[0])
        predictions.append(predicted)
        report["models"].append(entry)
    report["seconds"] = time.perf_counter() - start
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "score.json").write_text(json.dumps(report, indent=2))
    (out_dir / "score.md").write_text(render_markdown(report))
    write_csv(report, out_dir / "score.csv")
    with (out_dir / "grasps.csv").open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["model", "object", "grasp_id", "end_visible", "label", "predicted"])
        for entry, predicted in zip(report["models"], predictions, strict=True):
            for k in range(len(records)):
                out.writerow(
                    [entry["path"], records.objects[k], int(records.grasp_ids[k]),
                     int(end_visible[k]), f"{label[k]:.4f}", f"{predicted[k]:.4f}"]
                )  # fmt: skip
    plot_score(report, out_dir / "score.png")
    return report


def _pct(value: float) -> str:
    return f"{100 * value:.1f} %"


def _cells(row: dict[str, Any]) -> str:
    lo, hi = row["accuracy_wilson95"]
    return (
        f"{row['grasps']} | {_pct(row['success_rate'])} | **{_pct(row['accuracy'])}** "
        f"[{100 * lo:.1f}, {100 * hi:.1f}] | {_pct(row['majority_baseline'])} | "
        f"{row['mean_predicted']:.2f} |"
    )


#: Header cells of the per-object and end-visibility tables after the first column.
HEADER = "grasps | success | accuracy [95 %] | majority baseline | mean predicted |"


def render_markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: one table per model, the split by end visibility, then the
    comparisons with the first model."""
    out = [
        "# Grasp-quality models scored on collected grasps\n",
        f"Data: {', '.join(report['data_files'])} (sha256 {report['data_sha256'][:12]}…). "
        "Accuracy: the predicted quality of each initial grasp against its label at the decision "
        "boundary 0.5 (Table I's measure), with 95 % Wilson intervals; the majority baseline is "
        "the better constant guess for these grasps.\n",
    ]
    for k, model in enumerate(report["models"]):
        out.append(f"\n## Model {k + 1}: `{model['path']}` (sha256 {model['sha256'][:12]}…)\n")
        out.append(f"| object | {HEADER}")
        out.append("|---|---|---|---|---|---|")
        for row in model["rows"]:
            name = f"**{row['object']}**" if row["object"] == "all" else row["object"]
            out.append(f"| {name} | {_cells(row)}")
        out.append("\nBy what the imprints show (an end in view = a pad's contact stops short of a "
                   "lateral border):\n")  # fmt: skip
        out.append(f"| end in view | {HEADER}")
        out.append("|---|---|---|---|---|---|")
        for row in model["by_end_visibility"]:
            out.append(f"| {'yes' if row['end_visible'] else 'no'} | {_cells(row)}")
    if len(report["models"]) > 1:
        out.append("\n## Against model 1 (exact McNemar on the correctly classified grasps)\n")
        out.append("| model | only this one right | only model 1 right | p |")
        out.append("|---|---|---|---|")
        for k, model in enumerate(report["models"][1:], start=2):
            t = model["vs_first_model"]
            out.append(f"| {k} | {t['only_first']} | {t['only_second']} | {t['p_value']:.3g} |")
    return "\n".join(out) + "\n"


def write_csv(report: dict[str, Any], path: Path) -> None:
    """One row per (model, object), ``all`` last for each model."""
    with path.open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(
            ["model", "object", "grasps", "success_rate", "accuracy", "accuracy_lo95",
             "accuracy_hi95", "majority_baseline", "mean_predicted"]
        )  # fmt: skip
        for model in report["models"]:
            for row in model["rows"]:
                lo, hi = row["accuracy_wilson95"]
                out.writerow(
                    [model["path"], row["object"], row["grasps"], f"{row['success_rate']:.4f}",
                     f"{row['accuracy']:.4f}", f"{lo:.4f}", f"{hi:.4f}",
                     f"{row['majority_baseline']:.4f}", f"{row['mean_predicted']:.4f}"]
                )  # fmt: skip


def plot_score(report: dict[str, Any], path: Path) -> Path:
    """Bars per object: each model's accuracy, with the majority baseline as a grey bar."""
    models = report["models"]
    series = [("majority baseline", [r["majority_baseline"] for r in models[0]["rows"]], "#c8c8c8")]
    for k, model in enumerate(models):
        label = f"model {k + 1}: {Path(model['path']).name}"
        series.append((label, [r["accuracy"] for r in model["rows"]], model_colour(k)))
    return grouped_bars(
        path,
        [row["object"] for row in models[0]["rows"]],
        series,
        ylabel="accuracy of the success prediction [%]",
        title="Grasp-quality accuracy on collected grasps (boundary 0.5)",
        legend_columns=min(len(series), 3),
    )


def build_parser(prog: str = "regrasp eval model") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.score``."""
    p = ArgumentParser(
        prog=prog,
        description="Score trained grasp-quality models on the initial grasps of collect files.",
    )
    add_model_arguments(p)
    p.add_argument("--threads", type=positive_int, default=1, help="torch threads (default 1)")
    return p


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m regrasp.score``."""
    args = build_parser().parse_args(argv)
    torch.set_num_threads(args.threads)
    report = evaluate(
        args.model or [default_model()],
        args.data,
        args.out,
        objects=args.objects,
        topics=args.topic,
    )
    files = ["score.md", "score.csv", "score.json", "score.png", "grasps.csv"]
    print_report(render_markdown(report), args.out, files, report["seconds"])


if __name__ == "__main__":
    sys.exit(run_main("regrasp eval model", main, None))
