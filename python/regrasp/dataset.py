"""Grasp datasets for training the quality network.

:class:`GraspDataset` reads one or more ``regrasp collect`` MCAP files through the Rust binding
(:func:`regrasp.read_grasps`, never by re-parsing MCAP in Python) and yields, per grasp,
``(left, right, label, object, grasp_id)``: the two imprints as 3×h×w float32 tensors, the Eq. 1
label in [0, 1] as a float32 scalar tensor, the object name and the grasp id.

**Preprocessing** (background subtraction, nearest resize to the model's input size,
normalisation; see ``ARCHITECTURE.md``) is done by the Rust kernel :func:`regrasp.preprocess`, the
same code the planner runs, with the parameters of :class:`PreprocessParams`, which travel in the
TorchScript file's ``metadata.json`` under ``"preprocess"``. Train and plan therefore cannot
disagree.

**Memory decision**: the dataset keeps the raw uint8 imprints and backgrounds (3,000 grasps × 2 ×
96×128×3 B ≈ 220 MB each) and preprocesses on demand, a batch at a time (``tensors``, or
``__getitems__`` when a ``DataLoader`` asks); a float32 cache would be 880 MB. Training, which
reads every grasp once per epoch, calls :meth:`GraspDataset.cached` on its split once the
normalisation is known: the kernel's float32 output is kept as float16 (440 MB at 3,000 grasps),
saving the kernel's ≈ 1 ms per imprint on every later epoch.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch.utils.data import Dataset

from regrasp.cells import CELL_NOT_RECORDED as CELL_NOT_RECORDED
from regrasp.cells import PHYSICS_DEFAULTS as PHYSICS_DEFAULTS
from regrasp.cells import PHYSICS_FIELDS as PHYSICS_FIELDS
from regrasp.cells import cells_by_file as cells_by_file
from regrasp.cells import describe_physics as describe_physics
from regrasp.cells import merge_cells
from regrasp.cells import physics_calibrations as physics_calibrations
from regrasp.cells import warn_if_mixed_physics as warn_if_mixed_physics
from regrasp.errors import RegraspInputError
from regrasp.preprocessing import MAX_INPUT_SIDE_PX as MAX_INPUT_SIDE_PX
from regrasp.preprocessing import SENSOR_SIZE_PX as SENSOR_SIZE_PX
from regrasp.preprocessing import PreprocessParams as PreprocessParams
from regrasp.preprocessing import preprocess_batch as preprocess_batch
from regrasp.synthetic import synthetic_grasps as synthetic_grasps


@dataclass
class GraspRecords:
    """Raw grasps in memory: what :func:`regrasp.read_grasps` returns, normalised.

    ``left``/``right`` and their backgrounds are N×H×W×3 uint8; ``label`` is N float32 in [0, 1];
    ``objects`` and ``grasp_ids`` name each grasp; ``sources`` the files read. ``offset_m`` is
    the simulator's lateral noise (metres, N float64) where the log has it: privileged ground
    truth for analysis only, never a model input. ``regrasp_motion_m`` (N×2, ``(dy, dz)`` in the
    hand frame, metres) and ``regrasp_label`` (N) describe the executed regrasp of a paired trial
    (``regrasp collect --random-regrasp-mm``), NaN for grasps without one; see
    :func:`with_simulated_regrasps`. ``pair_id`` (N int64, or None) links each simulated grasp
    to the real grasp it was made from: both carry the same id ≥ 0, every other grasp −1.
    ``explored_motion_m`` (N×K×2) and ``explored_label`` (N×K) hold a dense exploration's
    outcomes (``regrasp collect --explore-every-motion``: every motion of the candidate line
    executed and shaken), NaN-padded; None when no grasp has one. ``simulated_motion_m`` (N×2,
    metres, or None) is the hand motion a simulated grasp's imprints were shifted by, NaN on
    real grasps; :meth:`candidate_groups` gathers each real grasp with its simulated ones.
    ``cells`` counts, per file read, its grasps of each cell calibration (the ``/grasp``
    record's ``cell`` as JSON, :data:`CELL_NOT_RECORDED` for files written before it was
    recorded); like ``sources`` it describes the files read, not the selected rows.
    """

    left: np.ndarray
    right: np.ndarray
    left_background: np.ndarray
    right_background: np.ndarray
    label: np.ndarray
    objects: np.ndarray
    grasp_ids: np.ndarray
    sources: list[str] = field(default_factory=list)
    offset_m: np.ndarray | None = None
    regrasp_motion_m: np.ndarray | None = None
    regrasp_label: np.ndarray | None = None
    pair_id: np.ndarray | None = None
    explored_motion_m: np.ndarray | None = None
    explored_label: np.ndarray | None = None
    simulated_motion_m: np.ndarray | None = None
    cells: dict[str, dict[str, int]] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.label)

    def select(self, mask_or_index: np.ndarray) -> GraspRecords:
        """The records at a boolean mask or an index array."""
        return GraspRecords(
            left=self.left[mask_or_index],
            right=self.right[mask_or_index],
            left_background=self.left_background[mask_or_index],
            right_background=self.right_background[mask_or_index],
            label=self.label[mask_or_index],
            objects=self.objects[mask_or_index],
            grasp_ids=self.grasp_ids[mask_or_index],
            sources=list(self.sources),
            offset_m=None if self.offset_m is None else self.offset_m[mask_or_index],
            regrasp_motion_m=(
                None if self.regrasp_motion_m is None else self.regrasp_motion_m[mask_or_index]
            ),
            regrasp_label=None if self.regrasp_label is None else self.regrasp_label[mask_or_index],
            pair_id=None if self.pair_id is None else self.pair_id[mask_or_index],
            explored_motion_m=(
                None if self.explored_motion_m is None else self.explored_motion_m[mask_or_index]
            ),
            explored_label=(
                None if self.explored_label is None else self.explored_label[mask_or_index]
            ),
            simulated_motion_m=(
                None if self.simulated_motion_m is None else self.simulated_motion_m[mask_or_index]
            ),
            cells=dict(self.cells),
        )

    @property
    def has_regrasp(self) -> np.ndarray:
        """Which grasps carry an executed regrasp (motion and label)."""
        if self.regrasp_label is None:
            return np.zeros(len(self), dtype=bool)
        return np.isfinite(self.regrasp_label)

    @staticmethod
    def concatenate(parts: Sequence[GraspRecords]) -> GraspRecords:
        """Joins several record sets (e.g. one per file)."""
        return GraspRecords(
            left=np.concatenate([p.left for p in parts]),
            right=np.concatenate([p.right for p in parts]),
            left_background=np.concatenate([p.left_background for p in parts]),
            right_background=np.concatenate([p.right_background for p in parts]),
            label=np.concatenate([p.label for p in parts]),
            objects=np.concatenate([p.objects for p in parts]),
            grasp_ids=np.concatenate([p.grasp_ids for p in parts]),
            sources=[s for p in parts for s in p.sources],
            offset_m=(
                np.concatenate([p.offset_m for p in parts])
                if all(p.offset_m is not None for p in parts)
                else None
            ),
            regrasp_motion_m=(
                np.concatenate([_or_nan(p.regrasp_motion_m, (len(p), 2)) for p in parts])
                if any(p.regrasp_motion_m is not None for p in parts)
                else None
            ),
            regrasp_label=(
                np.concatenate([_or_nan(p.regrasp_label, (len(p),)) for p in parts])
                if any(p.regrasp_label is not None for p in parts)
                else None
            ),
            pair_id=_concatenate_pair_ids(parts),
            **_concatenate_explored(parts),
            simulated_motion_m=(
                np.concatenate([_or_nan(p.simulated_motion_m, (len(p), 2)) for p in parts])
                if any(p.simulated_motion_m is not None for p in parts)
                else None
            ),
            cells=merge_cells([p.cells for p in parts]),
        )

    def candidate_groups(self) -> list[tuple[int, np.ndarray]]:
        """Every real grasp that has simulated grasps here (same :attr:`pair_id`), as
        ``(real row, simulated rows)`` in row order: the candidates the planner would score for
        that grasp, with the labels their motions got when executed. Empty without pairs."""
        if self.pair_id is None:
            return []
        ids = self.pair_id
        real_rows = np.flatnonzero((ids >= 0) & self.has_regrasp)
        sim_rows = np.flatnonzero((ids >= 0) & ~self.has_regrasp)
        order = np.argsort(ids[sim_rows], kind="stable")
        sorted_rows = sim_rows[order]
        sorted_ids = ids[sorted_rows]
        out = []
        for real in real_rows:
            lo, hi = np.searchsorted(sorted_ids, [ids[real], ids[real] + 1])
            if hi > lo:
                out.append((int(real), sorted_rows[lo:hi]))
        return out


def _concatenate_pair_ids(parts: Sequence[GraspRecords]) -> np.ndarray | None:
    """The parts' pair ids joined, each part's ids offset past the previous parts' so that
    pairs from different parts never share an id."""
    if all(p.pair_id is None for p in parts):
        return None
    out, next_id = [], 0
    for p in parts:
        ids = np.full(len(p), -1, dtype=np.int64) if p.pair_id is None else p.pair_id
        out.append(np.where(ids >= 0, ids + next_id, -1))
        if len(ids) and ids.max() >= 0:
            next_id += int(ids.max()) + 1
    return np.concatenate(out)


def _concatenate_explored(parts: Sequence[GraspRecords]) -> dict[str, np.ndarray | None]:
    """The parts' dense explorations joined, padded with NaN to the longest list."""
    if all(p.explored_label is None for p in parts):
        return {"explored_motion_m": None, "explored_label": None}
    k = max(p.explored_label.shape[1] for p in parts if p.explored_label is not None)
    motion = np.full((sum(len(p) for p in parts), k, 2), np.nan)
    label = np.full((len(motion), k), np.nan)
    start = 0
    for p in parts:
        if p.explored_label is not None and p.explored_motion_m is not None:
            width = p.explored_label.shape[1]
            motion[start : start + len(p), :width] = p.explored_motion_m
            label[start : start + len(p), :width] = p.explored_label
        start += len(p)
    return {"explored_motion_m": motion, "explored_label": label}


def _or_nan(values: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    return np.full(shape, np.nan) if values is None else values


def lateral_end_visible(records: GraspRecords, margin_px: int = 2) -> np.ndarray:
    """Per grasp, whether either imprint shows a lateral end of the object: its contact
    (against the background, the Rust ``ContactMask`` defaults) stops more than ``margin_px``
    short of the left or right image border. The same test as the planner's
    ``lateral_end_visible`` and ``eval regrasp``'s "end visible" column."""
    from regrasp import _native

    width = records.left.shape[2]
    out = np.zeros(len(records), dtype=bool)
    for row in range(len(records)):
        for image, background in (
            (records.left[row], records.left_background[row]),
            (records.right[row], records.right_background[row]),
        ):
            span = _native.contact_column_span(
                np.ascontiguousarray(image), np.ascontiguousarray(background)
            )
            if span is not None and (span[0] > margin_px or span[1] + margin_px + 1 < width):
                out[row] = True
                break
    return out


def with_simulated_regrasps(
    records: GraspRecords,
    active_area_m: Sequence[float] = (0.024, 0.032),
    mirror_width_px: int = 15,
) -> GraspRecords:
    """``records`` followed by one *simulated* grasp per executed regrasp: the initial imprints
    (and their backgrounds) shifted by the regrasp's pixel motion and mirror-filled by the Rust
    kernel, exactly the images the planner scores for that motion (``regrasp.candidate_batch``
    shifts the background difference; shifting image and background by the same gather is the
    same thing), labelled with the executed regrasp's Eq. 1 label. A grasp with a dense
    exploration (:attr:`GraspRecords.explored_label`) gives one simulated grasp per explored
    motion (its executed regrasp is one of them, counted once). A simulated grasp keeps its
    source's object and grasp id, so a split by grasp id keeps them together; its own regrasp
    fields are NaN, it shares its source's :attr:`GraspRecords.pair_id`
    (:meth:`GraspRecords.candidate_groups` gathers them) and its motion is in
    :attr:`GraspRecords.simulated_motion_m`.
    ``active_area_m`` is the sensor's (rows, columns) extent, metres.

    This trains the metric on the planner's own input distribution with labels the sim measured
    (self-supervised, like Eq. 1); it is an addition to the paper's recipe, not part of it.
    """
    from regrasp import _native

    samples = _regrasp_samples(records)
    if not samples:
        return records
    resolution = tuple(int(v) for v in records.left.shape[1:3])
    area = (float(active_area_m[0]), float(active_area_m[1]))
    n = len(samples)
    shifted = {
        name: np.empty((n, *records.left.shape[1:]), np.uint8)
        for name in ("left", "right", "left_background", "right_background")
    }
    for k, (row, motion, _) in enumerate(samples):
        for pad in ("left", "right"):
            du, dv = _native.pixel_shift_for_hand_motion(
                pad, motion, resolution_px=resolution, active_area_m=area
            )
            for name in (pad, f"{pad}_background"):
                image = np.ascontiguousarray(getattr(records, name)[row])
                shifted[name][k] = _native.shift_mirror(image, du, dv, mirror_width_px)
    rows = np.asarray([row for row, _, _ in samples], dtype=np.int64)
    virtual = GraspRecords(
        left=shifted["left"],
        right=shifted["right"],
        left_background=shifted["left_background"],
        right_background=shifted["right_background"],
        label=np.asarray([label for _, _, label in samples], dtype=np.float32),
        objects=records.objects[rows],
        grasp_ids=records.grasp_ids[rows],
        sources=[],
        offset_m=None if records.offset_m is None else records.offset_m[rows],
        regrasp_motion_m=np.full((n, 2), np.nan),
        regrasp_label=np.full(n, np.nan),
        simulated_motion_m=np.asarray([motion for _, motion, _ in samples], dtype=np.float64),
    )
    base = dataclasses.replace(records, pair_id=None, explored_motion_m=None, explored_label=None)
    out = GraspRecords.concatenate([base, virtual])
    out.sources = list(records.sources)
    sources = np.unique(rows)
    pair_of = np.full(len(records), -1, dtype=np.int64)
    pair_of[sources] = np.arange(len(sources))
    out.pair_id = np.full(len(out), -1, dtype=np.int64)
    out.pair_id[sources] = pair_of[sources]
    out.pair_id[len(records) + np.arange(n)] = pair_of[rows]
    return out


def _regrasp_samples(records: GraspRecords) -> list[tuple[int, tuple[float, float], float]]:
    """``(row, (dy, dz) metres, label)`` of every executed motion: each grasp's regrasp and its
    dense exploration, a motion given twice counted once, in row order."""
    out: list[tuple[int, tuple[float, float], float]] = []
    has = records.has_regrasp
    for row in range(len(records)):
        seen: set[tuple[float, float]] = set()
        entries: list[tuple[tuple[float, float], float]] = []
        if has[row]:
            assert records.regrasp_motion_m is not None and records.regrasp_label is not None
            m = records.regrasp_motion_m[row]
            entries.append(((float(m[0]), float(m[1])), float(records.regrasp_label[row])))
        if records.explored_label is not None and records.explored_motion_m is not None:
            for m, label in zip(
                records.explored_motion_m[row], records.explored_label[row], strict=True
            ):
                if np.isfinite(label):
                    entries.append(((float(m[0]), float(m[1])), float(label)))
        for motion, label in entries:
            key = (round(motion[0], 9), round(motion[1], 9))
            if key not in seen:
                seen.add(key)
                out.append((row, motion, label))
    return out


def _pick(data: dict[str, Any], names: Sequence[str], source: str) -> Any:
    for name in names:
        if name in data:
            return data[name]
    raise RegraspInputError(f"{source}: grasp data lacks field {names[0]!r}")


def records_from_dict(data: dict[str, Any], source: str) -> GraspRecords:
    """Checks and normalises one :func:`regrasp.read_grasps`-style dict into :class:`GraspRecords`.
    Raises :class:`RegraspInputError` naming ``source`` on a missing field or a wrong shape."""
    left = np.asarray(_pick(data, ("left", "left_images"), source))
    right = np.asarray(_pick(data, ("right", "right_images"), source))
    label = np.asarray(_pick(data, ("label", "labels", "quality"), source), dtype=np.float32)
    objects = np.asarray(_pick(data, ("object", "objects"), source)).astype(str)
    grasp_ids = np.asarray(_pick(data, ("grasp_id", "grasp_ids", "index"), source)).astype(np.int64)
    n = len(label)
    for name, img in (("left", left), ("right", right)):
        if img.dtype != np.uint8 or img.ndim != 4 or img.shape[0] != n or img.shape[3] != 3:
            raise RegraspInputError(
                f"{source}: {name} images must be {n}xHxWx3 uint8, got {img.shape} {img.dtype}"
            )
    if left.shape != right.shape:
        raise RegraspInputError(f"{source}: left {left.shape} and right {right.shape} differ")
    if len(objects) != n or len(grasp_ids) != n:
        raise RegraspInputError(f"{source}: per-grasp fields have different lengths")
    if not np.all(np.isfinite(label)) or np.any(label < 0) or np.any(label > 1):
        raise RegraspInputError(f"{source}: labels must be finite and in [0, 1]")

    def background(names: Sequence[str], like: np.ndarray) -> np.ndarray:
        for name in names:
            if name in data and data[name] is not None:
                bg = np.asarray(data[name])
                if bg.shape == like.shape[1:]:
                    bg = np.broadcast_to(bg, like.shape)
                if bg.shape != like.shape or bg.dtype != np.uint8:
                    raise RegraspInputError(
                        f"{source}: {name} must be uint8 of shape {like.shape} or "
                        f"{like.shape[1:]}, got {bg.shape} {bg.dtype}"
                    )
                return bg
        return np.zeros_like(like)

    offset_m = None
    if data.get("noise_offset_m") is not None:
        offset_m = np.asarray(data["noise_offset_m"], dtype=np.float64)
        if offset_m.shape != (n,):
            raise RegraspInputError(f"{source}: noise_offset_m must have {n} values")

    regrasp_motion_m = regrasp_label = None
    if data.get("has_regrasp") is not None and data.get("regrasp_label") is not None:
        has = np.asarray(data["has_regrasp"], dtype=bool)
        motion = np.asarray(data["regrasp_motion_m"], dtype=np.float64)
        rlabel = np.asarray(data["regrasp_label"], dtype=np.float64)
        if has.shape != (n,) or motion.shape != (n, 2) or rlabel.shape != (n,):
            raise RegraspInputError(f"{source}: regrasp fields must have {n} rows")
        regrasp_motion_m = np.where(has[:, None], motion, np.nan)
        regrasp_label = np.where(has, rlabel, np.nan)
        finite = regrasp_label[has]
        if not np.all(np.isfinite(finite)) or np.any(finite < 0) or np.any(finite > 1):
            raise RegraspInputError(f"{source}: regrasp labels must be finite and in [0, 1]")
        if not np.all(np.isfinite(regrasp_motion_m[has])):
            raise RegraspInputError(f"{source}: regrasp motions must be finite")

    explored_motion_m = explored_label = None
    if data.get("explored_label") is not None and data.get("explored_motion_m") is not None:
        explored_label = np.asarray(data["explored_label"], dtype=np.float64)
        explored_motion_m = np.asarray(data["explored_motion_m"], dtype=np.float64)
        if (
            explored_label.ndim != 2
            or explored_label.shape[0] != n
            or explored_motion_m.shape != (*explored_label.shape, 2)
        ):
            raise RegraspInputError(
                f"{source}: explored_label must be {n}xK and explored_motion_m {n}xKx2, got "
                f"{explored_label.shape} and {explored_motion_m.shape}"
            )
        present = np.isfinite(explored_label)
        if np.any(explored_label[present] < 0) or np.any(explored_label[present] > 1):
            raise RegraspInputError(f"{source}: explored labels must be in [0, 1]")
        if not np.all(np.isfinite(explored_motion_m[present])):
            raise RegraspInputError(f"{source}: explored motions must be finite")

    cells: dict[str, int] = {}
    recorded = data.get("cell")
    if recorded is not None:
        if len(recorded) != n:
            raise RegraspInputError(f"{source}: cell must have {n} entries")
        for cell in recorded:
            key = CELL_NOT_RECORDED if cell is None else str(cell)
            if cell is not None:
                try:
                    valid = isinstance(json.loads(key), dict)
                except json.JSONDecodeError:
                    valid = False
                if not valid:
                    raise RegraspInputError(
                        f"{source}: a cell record is not a JSON object: {key!r}"
                    )
            cells[key] = cells.get(key, 0) + 1

    return GraspRecords(
        left=left,
        right=right,
        left_background=background(("left_background", "left_bg", "background_left"), left),
        right_background=background(("right_background", "right_bg", "background_right"), right),
        label=label,
        objects=objects,
        grasp_ids=grasp_ids,
        sources=[source],
        offset_m=offset_m,
        regrasp_motion_m=regrasp_motion_m,
        regrasp_label=regrasp_label,
        explored_motion_m=explored_motion_m,
        explored_label=explored_label,
        cells={source: cells} if cells else {},
    )


def read_records(paths: Sequence[str | Path], topics: Sequence[str] = ()) -> GraspRecords:
    """Reads collect MCAP files or ROS 2 bags through the Rust binding into one
    :class:`GraspRecords`. ``topics`` (``KEY=TOPIC``, see ``regrasp show --help``) maps the
    topics of a lab's own recording; it applies to the bags among ``paths`` and needs at least
    one. Every problem becomes a :class:`RegraspInputError` naming the file."""
    from regrasp import _native

    if not paths:
        raise RegraspInputError("no data files given")
    if topics and not any(Path(p).exists() and _native.is_ros2_bag_path(str(p)) for p in paths):
        raise RegraspInputError(
            f"--topic maps a ROS 2 bag's topics, and none of {', '.join(map(str, paths))} is one"
        )
    parts = []
    for path in paths:
        path = Path(path)
        if not path.exists():
            raise RegraspInputError(f"{path}: file not found")
        try:
            data = _native.read_grasps(str(path), list(topics))
        except Exception as err:  # the binding raises ValueError/OSError with its own message
            message = " ".join(str(err).split())
            # The binding's message usually names the file already; name it once.
            prefix = f"{path}: "
            message = message.removeprefix(prefix)
            raise RegraspInputError(f"{prefix}{message}") from None
        parts.append(records_from_dict(dict(data), str(path)))
    return GraspRecords.concatenate(parts)


TOPIC_HELP = (
    "read a lab's ROS 2 recording: which topic holds what, KEY=TOPIC, repeated; keys left, "
    "right (sensor_msgs/Image, required), left_background, right_background, event, label "
    "(std_msgs Bool/Float/Int); a bag written by `regrasp export ros2` needs none"
)


def add_topic_argument(p: Any) -> None:
    """``--topic KEY=TOPIC`` (repeated): the topic map for ROS 2 recordings among ``--data``."""
    p.add_argument("--topic", action="append", default=[], metavar="KEY=TOPIC", help=TOPIC_HELP)


def files_sha256(paths: Sequence[str | Path]) -> str:
    """sha256 over the input files' bytes, in the given order (the training data hash); a
    directory (a rosbag2 bag) counts as its files in name order."""
    digest = hashlib.sha256()
    for path in paths:
        path = Path(path)
        files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
        for file in files:
            with open(file, "rb") as handle:
                for block in iter(lambda: handle.read(1 << 20), b""):
                    digest.update(block)
    return digest.hexdigest()


def split_mask(
    objects: np.ndarray, grasp_ids: np.ndarray, fraction: float, seed: int
) -> np.ndarray:
    """Seeded held-out split by a hash of (seed, object, grasp id): ``True`` marks the held-out
    (test/validation) grasps, about ``fraction`` of each object's grasps. Independent of file
    order and of the other grasps, so adding data never moves a grasp between splits."""
    mask = np.zeros(len(objects), dtype=bool)
    for i, (obj, gid) in enumerate(zip(objects, grasp_ids, strict=True)):
        h = hashlib.sha256(f"{seed}:{obj}:{int(gid)}".encode()).digest()
        mask[i] = int.from_bytes(h[:8], "little") / 2.0**64 < fraction
    return mask


class GraspDataset(Dataset):
    """A ``torch`` dataset over collected grasps.

    Args:
        paths: one or more ``regrasp collect`` MCAP files or ROS 2 bags (read through the Rust
            binding).
        objects: keep only these object names (``None``: all). An unknown name is an error.
        preprocess: the preprocessing parameters (input size, normalisation, background).
        transform: optional callable applied to each ``(left, right)`` tensor pair after
            preprocessing (e.g. augmentation), returning the new pair.
        records: build from in-memory :class:`GraspRecords` instead of ``paths``.
        topics: ``KEY=TOPIC`` entries mapping the topics of ROS 2 recordings among ``paths``
            (:func:`read_records`).

    Items are ``(left, right, label, object, grasp_id)``; see the module docs.

    Example::

        ds = GraspDataset(["data/train.mcap"], objects=["dog_bone"])
        left, right, label, obj, gid = ds[0]   # 3×96×128 float32 tensors, scalar label
    """

    def __init__(
        self,
        paths: Sequence[str | Path] | None = None,
        objects: Sequence[str] | None = None,
        transform: Any = None,
        preprocess: PreprocessParams | None = None,
        records: GraspRecords | None = None,
        topics: Sequence[str] = (),
    ) -> None:
        if records is None:
            if paths is None:
                raise RegraspInputError("GraspDataset needs data files or records")
            if isinstance(paths, str | Path):
                paths = [paths]
            records = read_records(paths, topics)
        if objects is not None:
            known = sorted(set(records.objects.tolist()))
            unknown = [o for o in objects if o not in known]
            if unknown:
                raise RegraspInputError(
                    f"unknown object(s) {', '.join(unknown)}; the data has {', '.join(known)}"
                )
            records = records.select(np.isin(records.objects, list(objects)))
        if len(records) == 0:
            where = ", ".join(records.sources) or "the given records"
            raise RegraspInputError(f"{where}: no grasps to use (empty dataset)")
        self.records = records
        self.preprocess = preprocess or PreprocessParams()
        self.transform = transform
        #: Optional float16 cache of the preprocessed imprints, N×2×C×h×w (see :meth:`cached`).
        self._cache: torch.Tensor | None = None

    def __len__(self) -> int:
        return len(self.records)

    @property
    def objects(self) -> np.ndarray:
        """Object name of every grasp."""
        return self.records.objects

    @property
    def labels(self) -> np.ndarray:
        """Eq. 1 label of every grasp."""
        return self.records.label

    def subset(self, mask_or_index: np.ndarray) -> GraspDataset:
        """A dataset over some of these grasps, sharing the preprocessing and transform."""
        return GraspDataset(
            records=self.records.select(mask_or_index),
            transform=self.transform,
            preprocess=self.preprocess,
        )

    def with_preprocess(self, preprocess: PreprocessParams) -> GraspDataset:
        """The same grasps under other preprocessing parameters."""
        return GraspDataset(records=self.records, transform=self.transform, preprocess=preprocess)

    def cached(self, chunk: int = 256) -> GraspDataset:
        """The same grasps and preprocessing, with every imprint preprocessed once now (by the
        Rust kernel, in float32) and kept as float16: for training many epochs over one split
        (3,000 grasps at 96×128 take 440 MB). Items are the cached values widened back to
        float32, i.e. the kernel's output rounded to float16 (relative error ≤ 2⁻¹¹)."""
        out = GraspDataset(
            records=self.records, transform=self.transform, preprocess=self.preprocess
        )
        h, w = self.preprocess.input_hw
        cache = torch.empty((len(self), 2, len(self.preprocess.mean), h, w), dtype=torch.float16)
        for start in range(0, len(self), chunk):
            index = np.arange(start, min(start + chunk, len(self)))
            left, right = self.tensors(index)
            cache[start : start + len(index), 0] = left
            cache[start : start + len(index), 1] = right
        out._cache = cache
        return out

    def tensors(self, index: np.ndarray | Sequence[int]) -> tuple[torch.Tensor, torch.Tensor]:
        """Preprocessed imprints of the given grasps: two N×3×h×w float32 tensors."""
        index = np.asarray(index, dtype=np.int64)
        if self._cache is not None:
            pairs = self._cache[torch.from_numpy(index)].float()
            return pairs[:, 0], pairs[:, 1]
        r = self.records
        left = preprocess_batch(r.left[index], r.left_background[index], self.preprocess)
        right = preprocess_batch(r.right[index], r.right_background[index], self.preprocess)
        return torch.from_numpy(left), torch.from_numpy(right)

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, str, int]:
        left, right = self.tensors([index])
        left, right = left[0], right[0]
        if self.transform is not None:
            left, right = self.transform(left, right)
        r = self.records
        return (
            left,
            right,
            torch.tensor(float(r.label[index]), dtype=torch.float32),
            str(r.objects[index]),
            int(r.grasp_ids[index]),
        )

    def __getitems__(self, indices: list[int]) -> list[tuple[Any, ...]]:
        """Batched fetch (used by ``DataLoader``): one preprocessing pass for the whole batch."""
        left, right = self.tensors(indices)
        r = self.records
        items = []
        for k, index in enumerate(indices):
            pair = (left[k], right[k])
            if self.transform is not None:
                pair = self.transform(*pair)
            items.append(
                (
                    pair[0],
                    pair[1],
                    torch.tensor(float(r.label[index]), dtype=torch.float32),
                    str(r.objects[index]),
                    int(r.grasp_ids[index]),
                )
            )
        return items


def channel_stats(dataset: GraspDataset, max_grasps: int = 512) -> tuple[list[float], list[float]]:
    """Per-channel mean and std of the background-subtracted, resized, [−1, 1]-scaled imprints of
    (an evenly spaced sample of at most ``max_grasps``) grasps of ``dataset``, both pads together:
    the normalisation statistics a model trained on it uses."""
    raw = dataset.with_preprocess(dataset.preprocess.with_stats((0, 0, 0), (1, 1, 1)))
    n = len(raw)
    index = np.unique(np.linspace(0, n - 1, num=min(n, max_grasps)).round().astype(np.int64))
    left, right = raw.tensors(index)
    both = torch.cat([left, right]).double()
    mean = both.mean(dim=(0, 2, 3))
    std = both.std(dim=(0, 2, 3)).clamp_min(1e-3)
    return [float(v) for v in mean], [float(v) for v in std]
