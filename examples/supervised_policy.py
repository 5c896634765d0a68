"""The paper's supervised policy as a policy of the Gymnasium environment: the shipped
grasp-quality model scores the simulated imprints of every candidate motion (shift + mirror of
the observed imprints, the planner's own kernel) and the argmax is executed.

With the model's choice rule (``choice_rule`` in its metadata: a minimum predicted gain and a
smoothing over the motions, as ``regrasp plan`` uses it) unless ``rule=False`` (the paper's
plain argmax). Used by ``compare_policies.py``; alone it plays a few grasps::

    .venv/bin/python examples/supervised_policy.py --episodes 4
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
import torch

import regrasp
from regrasp.choice import default_model, load_model
from regrasp.export import DEFAULT_SENSOR, choice_rule_of, preprocess_of
from regrasp.train import smooth_over_motions


class SupervisedPolicy:
    """The tactile planner's choice over the environment's candidate motions (needs the
    observation's backgrounds: ``backgrounds=True``)."""

    def __init__(self, model_path: str | Path | None = None, rule: bool = True) -> None:
        """Loads the TorchScript model (default: the shipped ``assets/models/default.pt``)."""
        self.path = Path(model_path) if model_path else default_model()
        self.module, self.metadata = load_model(self.path)
        self.params = preprocess_of(self.metadata)
        sensor = self.metadata.get("sensor", DEFAULT_SENSOR)
        self.active_area_m = tuple(sensor.get("active_area_m", DEFAULT_SENSOR["active_area_m"]))
        self.min_gain, smooth_mm = choice_rule_of(self.metadata) if rule else (0.0, 0.0)
        self.smoothing_m = smooth_mm / 1000.0

    def qualities(self, obs: dict[str, Any], motions_m: np.ndarray) -> np.ndarray:
        """The predicted quality of every motion's simulated imprints, ``(N,)``."""
        h, w = self.params.input_hw
        subtract = self.params.subtract_background
        batch = regrasp.candidate_batch(
            np.ascontiguousarray(obs["left"]),
            np.ascontiguousarray(obs["right"]),
            np.ascontiguousarray(motions_m, dtype=np.float64),
            background_left=np.ascontiguousarray(obs["background_left"]) if subtract else None,
            background_right=np.ascontiguousarray(obs["background_right"]) if subtract else None,
            active_area_m=self.active_area_m,
            height_px=h,
            width_px=w,
            mean=list(self.params.mean),
            std=list(self.params.std),
            mirror_width_px=self.params.mirror_width_px,
        )
        with torch.inference_mode():
            tensor = torch.from_numpy(batch)
            return self.module(tensor[:, 0], tensor[:, 1]).float().numpy()

    def __call__(self, obs: dict[str, Any], motions_m: np.ndarray) -> int:
        """The index of the chosen motion."""
        ranked = smooth_over_motions(motions_m, self.qualities(obs, motions_m), self.smoothing_m)
        best = int(np.argmax(ranked))
        keep = int(np.argmin(np.hypot(motions_m[:, 0], motions_m[:, 1])))
        if self.min_gain > 0 and ranked[best] - ranked[keep] < self.min_gain:
            return keep
        return best


def main() -> None:
    """Plays ``--episodes`` grasps of the test objects and prints each choice and reward."""
    import gymnasium

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--model", type=Path, default=None)
    args = parser.parse_args()
    policy = SupervisedPolicy(args.model)
    env = gymnasium.make("regrasp/TactileRegrasp-v0", objects="test", backgrounds=True)
    motions_m = env.unwrapped.motions_m
    for k in range(args.episodes):
        obs, info = env.reset(seed=k)
        action = policy(obs, motions_m)
        _, reward, _, _, end = env.step(action)
        print(
            f"{info['object']}/{info['index']}: move {motions_m[action, 0] * 1e3:+.0f} mm, "
            f"reward {reward:.2f} (offset from the centre of mass "
            f"{end['initial_offset_from_com_m'] * 1e3:+.0f} mm)"
        )


if __name__ == "__main__":
    main()
