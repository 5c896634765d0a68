"""Table I as a person reads it: the paper's values and the Markdown and CSV renderings of an
``eval quality`` report (:func:`regrasp.quality.evaluate` builds the report, pure data)."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from regrasp.cells import describe_physics

#: The paper's Table I objects, in the table's order, with their unknown-object accuracy.
PAPER_UNKNOWN_ACCURACY: dict[str, float] = {
    "air_freshener": 0.77,
    "blue_tube": 0.96,
    "conair_brush": 0.49,
    "dawn_soap": 0.63,
    "dog_bone": 0.66,
    "elmers_glue": 0.84,
    "glucose_bottle": 0.61,
    "dorcy_flashlight": 0.82,
    "extension_cord": 0.79,
    "staples_box": 0.91,
    "speed_stick": 0.73,
    "tennis_container": 0.79,
}


#: The paper's known-object accuracies.
PAPER_KNOWN_TRAIN_ACCURACY = 0.90


PAPER_KNOWN_TEST_ACCURACY = 0.85


#: The paper's mean accuracy over unknown objects.
PAPER_UNKNOWN_MEAN_ACCURACY = 0.75


def _pct(value: float | None) -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "–"
    return f"{100 * value:.0f} %"


def _with_ci(value: float, ci: Sequence[float] | None) -> str:
    """``85 % [79, 89]``, or the bare percentage where no interval was recorded."""
    if not ci:
        return _pct(value)
    return f"{_pct(value)} [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


def render_markdown(report: dict[str, Any]) -> str:
    """Table I as Markdown."""
    lines = ["# Table I: grasp-quality accuracy", ""]
    cfg = report["config"]
    lines.append(
        f"Backbone `{cfg['backbone']}`, {cfg['epochs']} epochs, seed {cfg['seed']}, "
        f"{report['grasps']} grasps from {', '.join(report['data_files'])} "
        f"(sha256 {report['data_sha256'][:12]}…). Decision boundary 0.5. Majority = always "
        "predicting the training set's majority class."
    )
    lines.append("")
    physics = report.get("physics") or []
    if physics:
        lines += [f"Cell physics of the data: {describe_physics(physics)}.", ""]
    extra = report.get("extra_train")
    if extra:
        only = report.get("unknown", {}).get("protocol") == "extra_only"
        lines += [
            (
                "The unknown-object model was trained only on "
                if only
                else "Every model also trained on "
            )
            + f"{extra['grasps']} grasps of {extra['objects']} other objects that are never "
            f"scored ({', '.join(extra['files'])}, sha256 {extra['sha256'][:12]}…): an "
            "addition to the paper's protocol.",
            "",
        ]
    known = report.get("known")
    if known:
        lines += [
            "## Known objects",
            "",
            "| split | grasps | accuracy [95 %] | majority baseline | paper |",
            "|---|---:|---:|---:|---:|",
            f"| train | {known['train_grasps']} | {_pct(known['train_accuracy'])} | "
            f"{_pct(known['train_majority_accuracy'])} | {_pct(known['paper_train_accuracy'])} |",
            f"| test | {known['test_grasps']} | "
            f"{_with_ci(known['test_accuracy'], known.get('test_accuracy_ci95'))} | "
            f"{_pct(known['test_majority_accuracy'])} | {_pct(known['paper_test_accuracy'])} |",
            "",
        ]
        oracle = known.get("test_offset_oracle_accuracy")
        if oracle is not None:
            lines += [
                f"Reference (privileged, simulation only): predicting each test grasp from the "
                f"{known.get('offset_oracle_neighbours', 31)} training grasps of its object with "
                "the nearest ground-truth "
                f"lateral noise offset scores **{_pct(oracle)}** on the test split: a ceiling for "
                "any predictor that knows only where along the object the hand closed.",
                "",
            ]
        visible = known.get("test_visible_oracle_accuracy")
        if visible is not None:
            lines += [
                f"The same reference limited to what the imprints show (the offset used only "
                f"where an imprint shows a lateral end of the object, "
                f"{_pct(known['test_end_visible_fraction'])} of the test grasps; elsewhere the "
                f"object's majority among its grasps that show none) scores "
                f"**{_pct(visible)}**: the accuracy reachable from the object's identity and "
                "the imprints' lateral information.",
                "",
            ]
    unknown = report.get("unknown")
    if unknown:
        extra_only = unknown.get("protocol") == "extra_only"
        heading = (
            "## Unknown objects (one model trained on the extra data only)"
            if extra_only
            else "## Unknown objects (leave one object out)"
        )
        lines += [
            heading,
            "",
            "| object | grasps | success rate | accuracy [95 %] | majority baseline "
            "| end-visible rule "
            "| paper |",
            "|---|---:|---:|---:|---:|---:|---:|",
        ]
        for row in unknown["rows"]:
            lines.append(
                f"| {row['object']} | {row['grasps']} | {_pct(row['success_rate'])} | "
                f"{_with_ci(row['accuracy'], row.get('accuracy_ci95'))} | "
                f"{_pct(row['majority_accuracy'])} | "
                f"{_pct(row.get('end_rule_accuracy'))} | {_pct(row['paper_accuracy'])} |"
            )
        lines.append(
            f"| **mean** | | | **{_pct(unknown['mean_accuracy'])}** | "
            f"{_pct(unknown['mean_majority_accuracy'])} | "
            f"{_pct(unknown.get('mean_end_rule_accuracy'))} | "
            f"{_pct(PAPER_UNKNOWN_MEAN_ACCURACY)} |"
        )
        lines += [
            "",
            "End-visible rule (reference, no privileged input): the training objects' majority "
            "outcome of the grasps whose imprints show a lateral end of the object, and of those "
            "that show none, applied to the "
            + ("scored object." if extra_only else "left-out object."),
            "",
        ]
    jobs = report.get("jobs", 1)
    workers = (
        f"folds as tasks on the Ray cluster {report['ray']}"
        if report.get("ray")
        else f"{jobs} leave-one-out worker process(es)"
    )
    lines.append(
        f"Wall time: {report['seconds']:.0f} s (CPU time {report['cpu_seconds']:.0f} s, "
        f"{report['config']['threads']} torch thread(s) per process, {workers})."
    )
    return "\n".join(lines) + "\n"


def write_csv(report: dict[str, Any], path: Path) -> None:
    """One row per Table I row: kind, name, grasps, accuracy, majority, paper, the
    end-visible rule's accuracy (leave-one-out rows only) and the accuracy's 95 % Wilson
    interval (the known test split and the leave-one-out rows)."""

    def ci(value: Sequence[float] | None) -> list[str]:
        return [f"{v:.4f}" for v in value] if value else ["", ""]

    with open(path, "w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(
            [
                "kind",
                "name",
                "grasps",
                "accuracy",
                "majority_accuracy",
                "paper_accuracy",
                "end_rule_accuracy",
                "accuracy_ci_low",
                "accuracy_ci_high",
            ]
        )
        known = report.get("known")
        if known:
            for split in ("train", "test"):
                out.writerow(
                    [
                        "known",
                        split,
                        known[f"{split}_grasps"],
                        f"{known[f'{split}_accuracy']:.4f}",
                        f"{known[f'{split}_majority_accuracy']:.4f}",
                        known[f"paper_{split}_accuracy"],
                        "",
                        *ci(known.get("test_accuracy_ci95") if split == "test" else None),
                    ]
                )
            for key, name in (
                ("test_offset_oracle_accuracy", "test_offset_oracle"),
                ("test_visible_oracle_accuracy", "test_visible_oracle"),
            ):
                if known.get(key) is not None:
                    out.writerow(
                        ["known", name, known["test_grasps"], f"{known[key]:.4f}", *[""] * 5]
                    )
        unknown = report.get("unknown")
        if unknown:
            for row in unknown["rows"]:
                out.writerow(
                    [
                        "unknown",
                        row["object"],
                        row["grasps"],
                        f"{row['accuracy']:.4f}",
                        f"{row['majority_accuracy']:.4f}",
                        "" if row["paper_accuracy"] is None else row["paper_accuracy"],
                        f"{row['end_rule_accuracy']:.4f}",
                        *ci(row.get("accuracy_ci95")),
                    ]
                )
            out.writerow(
                [
                    "unknown",
                    "mean",
                    sum(r["grasps"] for r in unknown["rows"]),
                    f"{unknown['mean_accuracy']:.4f}",
                    f"{unknown['mean_majority_accuracy']:.4f}",
                    PAPER_UNKNOWN_MEAN_ACCURACY,
                    f"{unknown['mean_end_rule_accuracy']:.4f}",
                    "",
                    "",
                ]
            )
