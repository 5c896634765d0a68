"""The planner's choice replayed offline on densely explored grasps
(``regrasp collect --explore-every-motion``): what the tactile policy would have chosen, and the
outcome its motion got when executed. The choice itself is the planner's, called through
``regrasp._native.choose_candidate`` (Rust ``regrasp_planner::ChoiceRule::choose``), so the
offline proxy and the robot choose alike."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from regrasp.dataset import GraspDataset, GraspRecords, lateral_end_visible
from regrasp.statistics import DECISION_BOUNDARY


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

    from regrasp import _native

    smooth_mm = smoothing_m * 1e3

    def choose(pool: np.ndarray, motions: np.ndarray, allowed: np.ndarray | None = None) -> int:
        """Row of the planner's choice among ``pool`` (the grasp itself first, its motion the
        zero one), by the planner's own rule."""
        k = _native.choose_candidate(
            motions,
            pred[pool].astype(np.float32),
            min_gain=min_gain,
            smooth_mm=smooth_mm,
            allowed=None if allowed is None else allowed.tolist(),
        )
        return int(pool[k])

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
        pick = choose(candidates, motions)
        rows.append(real)
        keep.append(labels[real])
        plain.append(labels[pick])
        checked.append(labels[choose(candidates, motions, in_contact)])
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
    (``motions_m``: K×2, metres): the planner's ``--smooth-mm``, computed by the planner itself
    (Rust ``regrasp_planner::smooth_over_motions`` through ``regrasp._native``). ``quality``
    itself when ``sigma_m`` is 0.

    >>> import numpy as np
    >>> line = np.array([[-0.006, 0.0], [0.0, 0.0], [0.006, 0.0]])
    >>> smooth_over_motions(line, np.array([0.0, 0.9, 0.0]), 0.005).round(3).tolist()
    [0.284, 0.456, 0.284]
    """
    from regrasp import _native

    return np.asarray(
        _native.smooth_over_motions(
            np.asarray(motions_m, dtype=np.float64), np.asarray(quality, np.float32), sigma_m * 1e3
        ),
        dtype=np.float64,
    )


def planner_choice(pred: np.ndarray, dataset: GraspDataset) -> dict[str, float] | None:
    """:meth:`CandidateChoices.summary` of :func:`candidate_choices`: an offline proxy of Table
    II measured on the training objects' own grasps, so that a recipe can be chosen without
    looking at the test objects. ``planner_success`` is the plain argmax (the planner's
    default), ``planner_success_require_contact`` the choice with the contact check; also the
    success of keeping every grasp and of the best candidate (hindsight), the fraction of
    grasps moved and the number of grasps. None without densely explored grasps."""
    choices = candidate_choices(pred, dataset)
    return None if choices is None else choices.summary()
