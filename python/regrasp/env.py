"""A Gymnasium environment for learned regrasp policies: ``regrasp/TactileRegrasp-v0``.

One episode is one grasp of the simulated cell (:mod:`regrasp.sim`, the cell of ``regrasp
collect``): ``reset`` drops an object, proposes a grasp at one of its ends (the border noise)
and closes the fingers; the observation is the two tactile imprints; an action is a regrasp
motion; the shake at the end gives the reward, the Eq. 1 label (or 1 / 0 for success with
``reward="success"``)::

    import gymnasium
    import regrasp  # registers the environment

    env = gymnasium.make("regrasp/TactileRegrasp-v0", objects="train")
    obs, info = env.reset(seed=0)              # obs["left"], obs["right"]: uint8 (96, 128, 3)
    obs, reward, terminated, truncated, info = env.step(7)   # the paper's motion 7: +12 mm
    print(reward, info["label"], info["offset_from_com_m"])  # info: privileged ground truth

Actions: ``Discrete(N)`` over the planner's candidate motions (``candidates="lateral"``: the
paper's 11, -30 … +30 mm along ``y_hand``, the zero motion "keep the grasp" at index 5;
``"grid5"``, ``"grid11"`` add vertical motions), or with ``continuous=True`` a ``Box`` in
``[-1, 1]`` scaled to the regrasp stroke (one dimension ``dy`` for ``"lateral"``, two ``(dy,
dz)`` for the grids). With ``max_regrasps=K`` an episode may regrasp up to K times: every step
with a motion regrasps and returns the new imprints (reward 0) until a "lift" action (a motion
shorter than ``lift_below_m``, e.g. the zero motion) or the K-th regrasp, after which the grasp
is lifted and shaken and the episode terminates. With K = 1 (the paper's policy) every episode
is one step.

Reproducibility: ``reset(seed=s)`` draws the grasp ``(object, seed, index)`` from the
environment's generator, and the grasp is a pure function of that triple, so seeded resets
reproduce episodes; ``reset(options={"object": ..., "seed": ..., "index": ...})`` picks the
triple (paired comparisons of policies on the same grasps). ``info`` carries the triple and
the privileged ground truth (the grasp's offset from the centre of mass, the physics' own
label and drop time), which a policy must not observe.

Vector envs (``gymnasium.make_vec(ENV_ID, num_envs=N, vectorization_mode="async")``: one
process per sub-env) reset a terminated sub-env on the *next* step by default, which with
one-step episodes spends every other step on resets: pass ``vector_kwargs={"autoreset_mode":
gymnasium.vector.AutoresetMode.SAME_STEP}`` (the finished episode's ``info`` is then under
``info["final_info"]``), or call ``reset(seed=[...])`` before each step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from regrasp.sim import (
    REGRASP_STROKE_M,
    Cell,
    Episode,
    EpisodeStateError,
    Imprints,
    NoGraspError,
    SimInputError,
    candidate_motions,
)

#: The environment's id, registered on ``import regrasp``.
ENV_ID = "regrasp/TactileRegrasp-v0"
#: Largest drawn run seed and grasp index (exclusive).
_DRAW_BOUND = 2**31
#: Grasp indices tried after the drawn one when an object's drops give no grasp proposal.
_NO_GRASP_RETRIES = 4

Observation = dict[str, Any]


class TactileRegraspEnv(gymnasium.Env[Observation, Any]):
    """Regrasping from touch in the simulated cell (see the module docs).

    Args:
        objects: ``"train"``, ``"test"``, ``"all"`` (the library's sets) or object names
            (generated ``proc_<seed>_<index>`` ones included); each reset draws one uniformly.
        candidates: the planner's candidate layout: ``"lateral"`` (11), ``"grid5"``, ``"grid11"``.
        continuous: a ``Box`` action in ``[-1, 1]`` scaled to the stroke instead of
            ``Discrete``.
        max_regrasps: K, the most regrasps per episode (1: regrasp, then the shake).
        reward: ``"label"`` (the Eq. 1 label in [0, 1]) or ``"success"`` (label > 0.5 as 1/0).
        backgrounds: also observe the pads' no-contact images (``background_left``/``_right``).
        preprocess: also observe ``model_input``, float32 ``(2, 3, h, w)``: both imprints
            preprocessed as the planner does (``regrasp.dataset.PreprocessParams``, e.g. a
            model's ``regrasp.export.preprocess_of(metadata)``, or its JSON dict).
        config, gripper_urdf: the cell (:class:`regrasp.sim.Cell`; default: the collect cell).
        lift_below_m: a motion shorter than this is the "lift" action (metres).
        render_mode: ``None`` or ``"rgb_array"`` (the two imprints side by side).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        objects: str | Sequence[str] = "train",
        candidates: str = "lateral",
        continuous: bool = False,
        max_regrasps: int = 1,
        reward: str = "label",
        backgrounds: bool = False,
        preprocess: Any = None,
        config: Mapping[str, Any] | None = None,
        gripper_urdf: str | None = None,
        lift_below_m: float = 0.001,
        render_mode: str | None = None,
    ) -> None:
        """Builds the cell and the spaces; bad arguments raise :class:`SimInputError`."""
        if not isinstance(max_regrasps, int) or max_regrasps < 1:
            raise SimInputError(f"max_regrasps must be an integer >= 1, got {max_regrasps!r}")
        if reward not in ("label", "success"):
            raise SimInputError(f"reward must be 'label' or 'success', got {reward!r}")
        if render_mode not in (None, "rgb_array"):
            raise SimInputError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if not (np.isfinite(lift_below_m) and lift_below_m >= 0):
            raise SimInputError(f"lift_below_m must be a finite number >= 0, got {lift_below_m}")
        self.cell = Cell(config, gripper_urdf)
        self.objects = _resolve_objects(self.cell, objects)
        self.candidates = candidates
        #: The discrete actions' motions, ``(N, 2)`` metres (the planner's candidates).
        self.motions_m = candidate_motions(candidates)
        self.continuous = continuous
        self.max_regrasps = max_regrasps
        self.reward_kind = reward
        self.lift_below_m = float(lift_below_m)
        self.render_mode = render_mode
        self._backgrounds = backgrounds
        self._preprocess = _preprocess_params(preprocess)
        self.action_space = self._action_space()
        self.observation_space = self._observation_space()
        #: The current episode (:class:`regrasp.sim.Episode`): privileged access to the cell.
        self.episode: Episode | None = None
        self._imprints: Imprints | None = None
        self._regrasps_done = 0
        self._ended = True
        self._initial_offset_m: float | None = None

    # -- spaces --------------------------------------------------------------------------------

    def _action_space(self) -> spaces.Space[Any]:
        if not self.continuous:
            return spaces.Discrete(len(self.motions_m))
        dims = 1 if self.candidates == "lateral" else 2
        return spaces.Box(-1.0, 1.0, shape=(dims,), dtype=np.float32)

    def _observation_space(self) -> spaces.Dict:
        rows, cols = self.cell.sensor["resolution_px"]
        image = spaces.Box(0, 255, shape=(rows, cols, 3), dtype=np.uint8)
        entries: dict[str, spaces.Space[Any]] = {"left": image, "right": image}
        if self._backgrounds:
            entries["background_left"] = image
            entries["background_right"] = image
        if self._preprocess is not None:
            entries["model_input"] = _model_input_space(self._preprocess)
        entries["regrasps_left"] = spaces.Discrete(self.max_regrasps + 1)
        return spaces.Dict(entries)

    # -- the episode ---------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Starts a grasp: ``(object, seed, index)`` from ``options`` where given, the rest
        drawn from the environment's generator. If an object's drops give no grasp proposal
        the next indices are tried (``info["index"]`` is the one used)."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"object", "seed", "index"}
        if unknown:
            raise SimInputError(f"unknown reset option(s) {sorted(unknown)}")
        rng = self.np_random
        drawn_object = self.objects[int(rng.integers(len(self.objects)))]
        drawn_seed, drawn_index = (int(v) for v in rng.integers(_DRAW_BOUND, size=2))
        obj = str(options.get("object", drawn_object))
        run_seed = int(options.get("seed", drawn_seed))
        index = int(options.get("index", drawn_index))
        for attempt in range(_NO_GRASP_RETRIES + 1):
            try:
                self.episode = self.cell.episode(obj, run_seed, index + attempt)
                break
            except NoGraspError:
                if attempt == _NO_GRASP_RETRIES:
                    raise
        assert self.episode is not None
        self._imprints = self.episode.imprints()
        self._regrasps_done = 0
        self._ended = False
        self._initial_offset_m = self.episode.offset_from_com_m
        proposal = self.episode.proposal
        info = {
            "object": obj,
            "seed": run_seed,
            "index": self.episode.index,
            "noise_offset_m": proposal.noise_offset_m,
            "offset_from_com_m": self._initial_offset_m,
        }
        return self._observation(), info

    def step(self, action: Any) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        """Regrasps by the action's motion, or lifts and shakes (a "lift" action, or the K-th
        regrasp): the reward is the shake's label, 0 before it."""
        if self._ended or self.episode is None:
            raise EpisodeStateError("step() after the episode ended: call reset() first")
        motion_m = self.motion_of(action)
        lift = bool(np.hypot(*motion_m) < self.lift_below_m)
        if not lift:
            self._imprints = self.episode.regrasp(motion_m)
            self._regrasps_done += 1
        info: dict[str, Any] = {
            "object": self.episode.object,
            "seed": self.episode.seed,
            "index": self.episode.index,
            "motion_m": motion_m,
            "regrasps": self.episode.regrasps,
            "offset_from_com_m": self.episode.offset_from_com_m,
        }
        if not (lift or self._regrasps_done >= self.max_regrasps):
            return self._observation(), 0.0, False, False, info
        outcome = self.episode.lift_and_shake()
        self._ended = True
        reward = outcome.label if self.reward_kind == "label" else float(outcome.success)
        info.update(
            label=outcome.label,
            success=outcome.success,
            ground_truth_label=outcome.ground_truth_label,
            drop_time_s=outcome.drop_time_s,
            held_at_t0=outcome.held_at_t0,
            lifted=outcome.lifted,
            initial_offset_from_com_m=self._initial_offset_m,
        )
        return self._observation(), float(reward), True, False, info

    def motion_of(self, action: Any) -> tuple[float, float]:
        """The hand motion ``(dy, dz)`` metres of an action; an action outside the action
        space raises :class:`SimInputError`."""
        if not self.continuous:
            if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
                if not (isinstance(action, np.ndarray) and action.shape == ()):
                    raise SimInputError(f"action must be an integer, got {action!r}")
            k = int(action)
            if not 0 <= k < len(self.motions_m):
                raise SimInputError(f"action {k} is outside Discrete({len(self.motions_m)})")
            return float(self.motions_m[k, 0]), float(self.motions_m[k, 1])
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != self.action_space.shape:
            raise SimInputError(
                f"action must have shape {self.action_space.shape}, got {np.shape(action)}"
            )
        if not np.all(np.isfinite(a)):
            raise SimInputError(f"action {a.tolist()} is not finite")
        if np.any(np.abs(a) > 1.0 + 1e-6):
            raise SimInputError(f"action {a.tolist()} is outside the Box [-1, 1]")
        a = np.clip(a, -1.0, 1.0)
        dy = float(a[0] * REGRASP_STROKE_M[0])
        dz = float(a[1] * REGRASP_STROKE_M[1]) if len(a) > 1 else 0.0
        return dy, dz

    def _observation(self) -> Observation:
        imprints = self._imprints
        assert imprints is not None
        obs: Observation = {"left": imprints.left, "right": imprints.right}
        if self._backgrounds:
            obs["background_left"] = imprints.background_left
            obs["background_right"] = imprints.background_right
        if self._preprocess is not None:
            obs["model_input"] = model_input(imprints, self._preprocess)
        obs["regrasps_left"] = np.int64(self.max_regrasps - self._regrasps_done)
        return obs

    def render(self) -> npt.NDArray[np.uint8] | None:
        """``"rgb_array"``: the left and right imprints side by side, ``(H, 2W, 3)`` uint8."""
        if self.render_mode != "rgb_array" or self._imprints is None:
            return None
        return np.concatenate([self._imprints.left, self._imprints.right], axis=1)


def model_input(imprints: Imprints, params: Any) -> npt.NDArray[np.float32]:
    """Both imprints preprocessed as the planner does with ``params``
    (``regrasp.dataset.PreprocessParams``): float32 ``(2, 3, h, w)``, left then right."""
    from regrasp.preprocessing import preprocess_batch

    images = np.stack([imprints.left, imprints.right])
    backgrounds = np.stack([imprints.background_left, imprints.background_right])
    return preprocess_batch(images, backgrounds, params)


def _model_input_space(params: Any) -> spaces.Box:
    """The bounds of :func:`model_input`: ``((img - bg) / 255 - mean) / std`` per channel, the
    difference in [-1, 1] with background subtraction, [0, 1] without (plus a margin for the
    float32 rounding)."""
    h, w = params.input_hw
    mean = np.asarray(params.mean, dtype=np.float64).reshape(1, 3, 1, 1)
    std = np.asarray(params.std, dtype=np.float64).reshape(1, 3, 1, 1)
    lowest = -1.0 if params.subtract_background else 0.0
    shape = (2, 3, h, w)
    low = np.broadcast_to((lowest - mean) / std - 1e-3, shape).astype(np.float32)
    high = np.broadcast_to((1.0 - mean) / std + 1e-3, shape).astype(np.float32)
    return spaces.Box(low, high, shape, np.float32)


def _preprocess_params(preprocess: Any) -> Any:
    """``None``, a ``PreprocessParams`` or its JSON dict (as in a model's metadata)."""
    if preprocess is None or hasattr(preprocess, "input_hw"):
        return preprocess
    if isinstance(preprocess, Mapping):
        from regrasp.dataset import PreprocessParams  # imports torch: only when asked for

        return PreprocessParams.from_json(dict(preprocess))
    raise SimInputError(
        f"preprocess must be None, a PreprocessParams or its dict, got {type(preprocess).__name__}"
    )


def _resolve_objects(cell: Cell, objects: str | Sequence[str]) -> list[str]:
    """The object names of a set name or a list of names (checked against the cell)."""
    if isinstance(objects, str):
        if objects in ("train", "test", "all"):
            return cell.objects(objects)
        objects = [name.strip() for name in objects.split(",")]
    names = list(objects)
    if not names:
        raise SimInputError("objects must name at least one object")
    for name in names:
        cell.object_info(name)  # raises SimInputError for an unknown name
    return names


def register() -> None:
    """Registers :data:`ENV_ID` with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register as gym_register
    from gymnasium.envs.registration import registry

    if ENV_ID not in registry:
        gym_register(id=ENV_ID, entry_point="regrasp.env:TactileRegraspEnv")
