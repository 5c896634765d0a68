"""An offline proxy of Table II: ``python -m regrasp.choice`` (``regrasp eval choice`` calls it).

On a densely explored collect file (``regrasp collect --random-regrasp-mm 30
--explore-every-motion``) every non-zero lateral candidate of every grasp was executed in the
simulator and labelled, so the tactile planner's choice can be replayed without simulating
anything: each grasp's candidates are its own imprints (the zero motion) and their shift +
mirror images for every explored motion, scored by the model in one pass; the outcome of the
argmax is the label that motion got when it was executed (:func:`regrasp.train.candidate_choices`).

Reported per object and over all grasps, for every ``--model``: the success (label > 0.5) of
keeping the grasp, of the tactile choice (the plain argmax, the planner's default), of the
tactile choice with the contact check (``--require-contact``) and of the best candidate
(hindsight, the bound for any choice among these candidates), and how often the planner moves.
Models after the first are compared with it on the same grasps (exact McNemar test on the
grasps where exactly one of the two choices succeeds), and each model's contact check with its
plain argmax.

This measures a recipe or a planner option on the *training* objects' held-out grasps (collect
them with a seed no training file used), so that it can be chosen without looking at the test
objects' Table II. Writes ``choice.md``, ``choice.csv``, ``choice.json``, ``choice.png`` and the
per-grasp ``grasps.csv`` into ``--out``.

Example::

    python -m regrasp.choice --model assets/models/default.pt --data data/dense_val_s6.mcap \\
        --out results/choice
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from regrasp._cli import (
    ArgumentParser,
    fraction,
    non_negative_float,
    positive_float,
    positive_int,
    print_report,
    run_main,
)
from regrasp.dataset import (
    GraspDataset,
    GraspRecords,
    add_topic_argument,
    files_sha256,
    read_records,
    with_simulated_regrasps,
)
from regrasp.errors import RegraspInputError
from regrasp.export import (
    DEFAULT_SENSOR,
    choice_rule_of,
    load_torchscript,
    preprocess_of,
    write_with_choice_rule,
)
from regrasp.plots import grouped_bars, model_colour
from regrasp.replay import CandidateChoices, candidate_choices
from regrasp.statistics import mcnemar as mcnemar
from regrasp.train import predict

#: Columns of the per-object table: key in :meth:`CandidateChoices.summary`, header.
COLUMNS: tuple[tuple[str, str], ...] = (
    ("keep_success", "keep"),
    ("planner_success", "tactile"),
    ("planner_success_require_contact", "tactile, --require-contact"),
    ("hindsight_success", "hindsight"),
    ("planner_moved", "moved"),
    ("metric_accuracy", "metric accuracy"),
)


def default_model() -> Path:
    """``$REGRASP_MODEL`` if set, else the shipped model: inside the installed package
    (``regrasp/models/default.pt``, a wheel), else ``assets/models/default.pt`` of the repository
    this package lives in (the planner's default)."""
    env = os.environ.get("REGRASP_MODEL")
    if env:
        return Path(env)
    from regrasp.command import packaged_model

    packaged = packaged_model()
    if packaged is not None:
        return packaged
    return Path(__file__).resolve().parents[2] / "assets" / "models" / "default.pt"


def _rows(choices: CandidateChoices) -> list[dict[str, Any]]:
    """One summary per object (sorted by name), then the ``all`` row."""
    rows = []
    for name in sorted(set(choices.objects.tolist())):
        rows.append({"object": name, **choices.select(choices.objects == name).summary()})
    rows.append({"object": "all", **choices.summary()})
    return rows


def _end_rows(choices: CandidateChoices) -> list[dict[str, Any]]:
    """Summaries over all objects of the grasps whose imprints show a lateral end of the object
    and of those that show none (rows without grasps are left out)."""
    rows = []
    for visible in (True, False):
        mask = choices.end_visible == visible
        if mask.any():
            rows.append({"end_visible": visible, **choices.select(mask).summary()})
    return rows


def _not_dense(paths: Sequence[str | Path]) -> RegraspInputError:
    """The error for data without densely explored grasps, naming the files."""
    return RegraspInputError(
        f"{', '.join(map(str, paths))}: no densely explored grasps (collect them with "
        "`regrasp collect --random-regrasp-mm 30 --explore-every-motion`)"
    )


def only_objects(
    records: GraspRecords, paths: Sequence[str | Path], objects: Sequence[str] | None
) -> GraspRecords:
    """The grasps of ``records`` (read from ``paths``) of ``objects``, or all when it is empty;
    an object without grasps there is a :class:`RegraspInputError` naming the files."""
    if not objects:
        return records
    unknown = sorted(set(objects) - set(records.objects.tolist()))
    if unknown:
        raise RegraspInputError(
            f"{', '.join(map(str, paths))}: no grasps of object(s) {', '.join(unknown)}"
        )
    return records.select(np.isin(records.objects, list(objects)))


def load_model(path: Path) -> tuple[torch.jit.ScriptModule, dict[str, Any]]:
    """Loads the TorchScript model at ``path`` and checks on two blank imprint pairs that it
    returns one finite quality per pair; any problem is a :class:`RegraspInputError` naming
    the file."""
    if not path.is_file():
        raise RegraspInputError(f"{path}: model file not found")
    module, metadata = load_torchscript(path)
    height, width = preprocess_of(metadata).input_hw
    blank = torch.zeros(2, 3, height, width)
    try:
        with torch.inference_mode():
            out = module(blank, blank)
    except RuntimeError as err:  # a forward that does not take (left, right) N×3×H×W tensors
        message = " ".join(str(err).split())[:300]
        raise RegraspInputError(f"{path}: the model cannot score imprints: {message}") from None
    if not isinstance(out, torch.Tensor) or tuple(out.shape) != (2,):
        shape = tuple(out.shape) if isinstance(out, torch.Tensor) else type(out).__name__
        raise RegraspInputError(
            f"{path}: the model's output must be one quality per grasp (shape (N,)), got {shape} "
            "for N = 2"
        )
    return module, metadata


def score_model(
    path: Path,
    module: torch.jit.ScriptModule,
    metadata: dict[str, Any],
    records: GraspRecords,
    min_gain: float = 0.0,
    max_motion_m: float = math.inf,
    simulated_cache: dict[tuple[Any, ...], GraspRecords] | None = None,
    smoothing_m: float = 0.0,
) -> tuple[CandidateChoices, dict[str, Any]]:
    """Builds the planner's candidate images of ``records`` with the model's own preprocessing
    and sensor geometry, scores them with ``module`` (loaded from ``path``) and replays the
    choice (with the planner's ``--min-gain``, ``--max-motion-mm`` and, as ``smoothing_m``,
    ``--smooth-mm``). Returns the choices and
    the model's description (path, sha256). ``simulated_cache`` keeps the candidate images per
    (sensor area, mirror width) across calls, so that models sharing them build them once."""
    preprocess = preprocess_of(metadata)
    sensor = metadata.get("sensor", DEFAULT_SENSOR)
    area_m = tuple(sensor.get("active_area_m", DEFAULT_SENSOR["active_area_m"]))
    key = (area_m, preprocess.mirror_width_px)
    cache = {} if simulated_cache is None else simulated_cache
    if key not in cache:
        cache[key] = with_simulated_regrasps(
            records, active_area_m=area_m, mirror_width_px=preprocess.mirror_width_px
        )
    simulated = cache[key]
    dataset = GraspDataset(records=simulated).with_preprocess(preprocess)
    pred, _ = predict(module, dataset, progress=f"scoring {path.name}")
    if not np.all(np.isfinite(pred)):
        raise RegraspInputError(f"{path}: the model returned non-finite qualities")
    choices = candidate_choices(
        pred, dataset, min_gain=min_gain, max_motion_m=max_motion_m, smoothing_m=smoothing_m
    )
    if choices is None:
        raise _not_dense(records.sources)
    return choices, {"path": str(path), "sha256": files_sha256([path])}


def evaluate(
    models: Sequence[str | Path],
    paths: Sequence[str | Path],
    out_dir: str | Path,
    objects: Sequence[str] | None = None,
    min_gain: float | None = None,
    max_motion_mm: float | None = None,
    smooth_mm: float | None = None,
    write_rule_to: str | Path | None = None,
    topics: Sequence[str] = (),
) -> dict[str, Any]:
    """Replays the planner's choice for every model on the densely explored grasps of ``paths``
    (only ``objects`` if given; ``min_gain``, ``max_motion_mm`` and ``smooth_mm`` as the
    planner's ``--min-gain``, ``--max-motion-mm`` and ``--smooth-mm``; ``min_gain`` and
    ``smooth_mm`` default to the first model's ``choice_rule``, else the plain argmax), writes
    the report files into ``out_dir`` and returns the report. ``write_rule_to`` also writes a
    copy of the first model with the evaluated rule in its metadata. ``topics`` maps a ROS 2
    recording's topics (:func:`regrasp.dataset.read_records`)."""
    if not models:
        raise RegraspInputError("no model given")
    loaded = [(Path(model), *load_model(Path(model))) for model in models]
    rule_min_gain, rule_smooth_mm = choice_rule_of(loaded[0][2])
    rule_source = "options" if min_gain is not None or smooth_mm is not None else "model"
    min_gain = rule_min_gain if min_gain is None else min_gain
    smooth_mm = rule_smooth_mm if smooth_mm is None else smooth_mm
    if not (np.isfinite(min_gain) and 0.0 <= min_gain < 1.0):
        raise RegraspInputError(f"--min-gain must be in [0, 1), got {min_gain}")
    if max_motion_mm is not None and not (np.isfinite(max_motion_mm) and max_motion_mm > 0):
        raise RegraspInputError(f"--max-motion-mm must be a finite number > 0, got {max_motion_mm}")
    if not (np.isfinite(smooth_mm) and smooth_mm >= 0):
        raise RegraspInputError(f"--smooth-mm must be a finite number >= 0, got {smooth_mm}")
    max_motion_m = math.inf if max_motion_mm is None else max_motion_mm / 1000.0
    start = time.perf_counter()
    records = read_records(paths, topics)
    if records.explored_label is None:
        raise _not_dense(paths)
    records = only_objects(records, paths, objects)
    results: list[tuple[CandidateChoices, dict[str, Any]]] = []
    simulated: dict[tuple[Any, ...], GraspRecords] = {}
    for path, module, metadata in tqdm(
        loaded, desc="models", unit="model", disable=len(loaded) < 2
    ):
        results.append(
            score_model(
                path,
                module,
                metadata,
                records,
                min_gain=min_gain,
                max_motion_m=max_motion_m,
                simulated_cache=simulated,
                smoothing_m=smooth_mm / 1e3,
            )
        )
    first = results[0][0]
    report: dict[str, Any] = {
        "data_files": [str(p) for p in paths],
        "data_sha256": files_sha256(paths),
        "objects": objects and list(objects),
        "min_gain": min_gain,
        "max_motion_mm": max_motion_mm,
        "smooth_mm": smooth_mm,
        "rule_source": rule_source,
        "models": [],
    }
    for k, (choices, info) in enumerate(results):
        if k > 0 and not (
            np.array_equal(choices.objects, first.objects)
            and np.array_equal(choices.grasp_ids, first.grasp_ids)
        ):
            raise RegraspInputError(
                f"{info['path']}: its candidate set differs from the first model's (another "
                "sensor geometry or mirror width), so the two cannot be compared grasp by grasp"
            )
        entry: dict[str, Any] = {
            **info,
            "rows": _rows(choices),
            "by_end_visibility": _end_rows(choices),
            "require_contact_vs_plain": mcnemar(choices.tactile_require_contact, choices.tactile),
        }
        if k > 0:
            entry["vs_first_model"] = mcnemar(choices.tactile, first.tactile)
        report["models"].append(entry)
    if write_rule_to is not None:
        chosen_on = (
            f"regrasp eval choice --min-gain {min_gain:g} --smooth-mm {smooth_mm:g} on "
            f"{', '.join(Path(p).name for p in paths)} (sha256 {report['data_sha256'][:12]}): "
            f"{_overall_summary(report['models'][0])}"
        )
        write_with_choice_rule(loaded[0][0], write_rule_to, min_gain, smooth_mm, chosen_on)
        report["rule_written_to"] = str(write_rule_to)
    report["seconds"] = time.perf_counter() - start
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "choice.json").write_text(json.dumps(report, indent=2))
    (out_dir / "choice.md").write_text(render_markdown(report))
    write_csv(report, out_dir / "choice.csv")
    write_grasps_csv(results, out_dir / "grasps.csv")
    plot_choice(report, out_dir / "choice.png")
    return report


def _overall_summary(entry: dict[str, Any]) -> str:
    """Keep / choice / hindsight success over every grasp of a model's report entry (its ``all``
    row), as one phrase."""
    row = next(r for r in entry["rows"] if r["object"] == "all")
    return (
        f"keep {_pct(row['keep_success'])}, this rule {_pct(row['planner_success'])}, "
        f"hindsight {_pct(row['hindsight_success'])} over {int(row['planner_grasps'])} grasps"
    )


def _pct(value: float) -> str:
    return f"{100 * value:.1f} %"


def render_markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: one table per model, then the comparisons."""
    out = [
        "# Offline Table II proxy: the planner's choice on densely explored grasps\n",
        f"Data: {', '.join(report['data_files'])} (sha256 {report['data_sha256'][:12]}…). "
        "Each grasp's candidates are its own imprints and the shift + mirror images of its "
        "explored motions; the chosen candidate's outcome is the label its motion got when "
        "executed. Success = label > 0.5. Metric accuracy: the model's predicted quality of "
        "each grasp as it is against its label, boundary 0.5 (Table I's measure, on these "
        "grasps)."
        + (
            f" Planner option --min-gain {report['min_gain']:g}: a grasp is kept unless the "
            "best candidate's predicted quality beats keeping it by at least that much."
            if report["min_gain"] > 0
            else " The plain argmax (the paper's rule)."
        )
        + (
            f" Candidates ranked by their predicted qualities smoothed over the motions with a "
            f"Gaussian of σ = {report['smooth_mm']:g} mm (--smooth-mm)."
            if report.get("smooth_mm", 0) > 0
            else ""
        )
        + (
            f" Candidates: motions up to {report['max_motion_mm']:g} mm (--max-motion-mm)."
            if report.get("max_motion_mm") is not None
            else ""
        )
        + (
            " Choice rule: the first model's (its metadata's `choice_rule`)."
            if report.get("rule_source") == "model"
            and (report["min_gain"] > 0 or report.get("smooth_mm", 0) > 0)
            else ""
        )
        + (
            f" Written with this rule to `{report['rule_written_to']}` (--write-rule-to)."
            if report.get("rule_written_to")
            else ""
        )
        + "\n",
    ]
    for k, model in enumerate(report["models"]):
        out.append(f"\n## Model {k + 1}: `{model['path']}` (sha256 {model['sha256'][:12]}…)\n")
        out.append("| object | grasps | " + " | ".join(h for _, h in COLUMNS) + " |")
        out.append("|---|---|" + "---|" * len(COLUMNS))
        for row in model["rows"]:
            name = f"**{row['object']}**" if row["object"] == "all" else row["object"]
            cells = " | ".join(_pct(row[key]) for key, _ in COLUMNS)
            out.append(f"| {name} | {int(row['planner_grasps'])} | {cells} |")
        out.append(
            "\nBy what the imprints show (all objects; an end in view = a pad's contact stops "
            "short of a lateral border):\n"
        )
        out.append("| end in view | grasps | " + " | ".join(h for _, h in COLUMNS) + " |")
        out.append("|---|---|" + "---|" * len(COLUMNS))
        for row in model["by_end_visibility"]:
            cells = " | ".join(_pct(row[key]) for key, _ in COLUMNS)
            seen = "yes" if row["end_visible"] else "no"
            out.append(f"| {seen} | {int(row['planner_grasps'])} | {cells} |")
        test = model["require_contact_vs_plain"]
        out.append(
            f"\n`--require-contact` vs the plain argmax: {test['only_first']} grasps only the "
            f"contact check holds, {test['only_second']} only the plain argmax "
            f"(exact McNemar p = {test['p_value']:.3g})."
        )
        if "vs_first_model" in model:
            test = model["vs_first_model"]
            out.append(
                f"Against model 1 (tactile, plain argmax): {test['only_first']} grasps only this "
                f"model holds, {test['only_second']} only model 1 (p = {test['p_value']:.3g})."
            )
    return "\n".join(out) + "\n"


def write_csv(report: dict[str, Any], path: Path) -> None:
    """One row per (model, object)."""
    with path.open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["model", "object", "grasps", *(key for key, _ in COLUMNS)])
        for model in report["models"]:
            for row in model["rows"]:
                out.writerow(
                    [model["path"], row["object"], int(row["planner_grasps"])]
                    + [f"{row[key]:.4f}" for key, _ in COLUMNS]
                )


def write_grasps_csv(
    results: Sequence[tuple[CandidateChoices, dict[str, Any]]], path: Path
) -> None:
    """One row per (model, grasp): the label of each way of choosing, whether the planner moved,
    whether an end of the object is in view and the model's predicted quality of the grasp as it
    is, so that two runs (other options, other models) can be paired grasp by grasp."""
    with path.open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(
            ["model", "object", "grasp_id", "end_visible", "keep", "tactile",
             "tactile_require_contact", "hindsight", "moved", "keep_predicted"]
        )  # fmt: skip
        for choices, info in results:
            for k in range(len(choices)):
                out.writerow(
                    [info["path"], choices.objects[k], int(choices.grasp_ids[k]),
                     int(choices.end_visible[k]), f"{choices.keep[k]:.4f}",
                     f"{choices.tactile[k]:.4f}", f"{choices.tactile_require_contact[k]:.4f}",
                     f"{choices.hindsight[k]:.4f}", int(choices.moved[k]),
                     f"{choices.keep_predicted[k]:.4f}"]
                )  # fmt: skip


def plot_choice(report: dict[str, Any], path: Path) -> Path:
    """Bars per object: keep, each model's tactile choice, hindsight."""
    models = report["models"]
    series = [("keep", [r["keep_success"] for r in models[0]["rows"]], "#c8c8c8")]
    for k, model in enumerate(models):
        label = f"tactile, model {k + 1}" if len(models) > 1 else "tactile"
        series.append((label, [r["planner_success"] for r in model["rows"]], model_colour(k)))
    series.append(("hindsight", [r["hindsight_success"] for r in models[0]["rows"]], "#555555"))
    return grouped_bars(
        path,
        [row["object"] for row in models[0]["rows"]],
        series,
        ylabel="grasp success [%]",
        title="Planner's choice on densely explored grasps (offline)",
        legend_columns=len(series),
    )


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """The options every command that scores existing models on collect files shares:
    ``--model`` (one or more; default the shipped model), ``--data``, ``--out``, ``--objects``."""
    p.add_argument(
        "--model",
        nargs="+",
        default=None,
        metavar="MODEL.pt",
        help="TorchScript model(s); the later ones are compared with the first "
        "(default: the shipped assets/models/default.pt)",
    )
    p.add_argument(
        "--data", nargs="+", required=True, metavar="FILE.mcap", help="grasp logs or ROS 2 bags"
    )
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--objects", nargs="+", default=None, help="only these objects' grasps")
    add_topic_argument(p)


def build_parser(prog: str = "regrasp eval choice") -> argparse.ArgumentParser:
    """The command-line interface of ``python -m regrasp.choice``."""
    p = ArgumentParser(
        prog=prog,
        description="Offline Table II proxy: the planner's choice replayed on densely explored "
        "grasps (collect --explore-every-motion).",
    )
    add_model_arguments(p)
    p.add_argument(
        "--min-gain",
        type=fraction,
        default=None,
        help="as the planner's --min-gain: keep the grasp unless the best candidate's predicted "
        "quality beats keeping it by at least this much (default: the first model's choice "
        "rule, else 0, the plain argmax)",
    )
    p.add_argument(
        "--max-motion-mm",
        type=positive_float,
        default=None,
        help="as the planner's --max-motion-mm: only motions up to this length are candidates",
    )
    p.add_argument(
        "--smooth-mm",
        type=non_negative_float,
        default=None,
        help="as the planner's --smooth-mm: rank the candidates by their predicted qualities "
        "smoothed over the motions with a Gaussian of this standard deviation (default: the "
        "first model's choice rule, else 0: none)",
    )
    p.add_argument(
        "--write-rule-to",
        default=None,
        metavar="OUT.pt",
        help="also write a copy of the first model with the evaluated --min-gain / --smooth-mm "
        "as its choice rule (metadata.json 'choice_rule', used by plan and eval regrasp)",
    )
    p.add_argument("--threads", type=positive_int, default=1, help="torch threads (default 1)")
    return p


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m regrasp.choice``."""
    args = build_parser().parse_args(argv)
    torch.set_num_threads(args.threads)
    models = args.model or [default_model()]
    report = evaluate(
        models,
        args.data,
        args.out,
        objects=args.objects,
        min_gain=args.min_gain,
        max_motion_mm=args.max_motion_mm,
        smooth_mm=args.smooth_mm,
        write_rule_to=args.write_rule_to,
        topics=args.topic,
    )
    files = ["choice.md", "choice.csv", "choice.json", "choice.png", "grasps.csv"]
    if args.write_rule_to:
        files.append(str(args.write_rule_to))
    print_report(render_markdown(report), args.out, files, report["seconds"])


if __name__ == "__main__":
    sys.exit(run_main("regrasp eval choice", main, None))
