"""A regrasp policy learned from reward alone: a linear contextual bandit (LinUCB) over the
environment's 11 lateral motions, on six features of the imprints (where the contact patch
starts and ends along the hand's lateral axis, its centroid, its area, whether there is any).

No labels, no model of the physics: each training episode shows the imprints, the bandit picks
a motion (optimism in the face of uncertainty), the shake's Eq. 1 label is the reward, and the
arm's ridge regression is updated. Used by ``compare_policies.py``; alone it trains and prints
the learnt preference::

    .venv/bin/python examples/contextual_bandit.py --episodes 64 --envs 2
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

import regrasp
from regrasp.sim import candidate_motions

#: Feature names, in order (all roughly in [-1, 1]).
FEATURES = ("bias", "span_start", "span_end", "centroid", "area", "blank")


def contact_features(
    obs: dict[str, Any], active_area_m: tuple[float, float] = (0.024, 0.032)
) -> np.ndarray:
    """The six features of one observation (needs its backgrounds): over both pads, the
    contact span's start and end along ``y_hand`` and the contact centroid's ``y_hand``, each
    over the half width of the gel, the contact area's fraction of the image, and 1 when
    neither pad is in contact."""
    half_m = active_area_m[1] / 2.0
    width_px = obs["left"].shape[1]
    starts, ends, centroids, areas = [], [], [], []
    for pad in ("left", "right"):
        image = np.ascontiguousarray(obs[pad])
        background = np.ascontiguousarray(obs[f"background_{pad}"])
        span = regrasp.contact_column_span(image, background)
        centroid = regrasp.contact_centroid(image, background, pad=pad, active_area_m=active_area_m)
        if span is None or centroid is None:
            continue
        # Column u's centre along y_hand: +y on the left pad, -y on the right one.
        sign = 1.0 if pad == "left" else -1.0
        ys = [sign * ((u + 0.5) / width_px - 0.5) * 2.0 for u in span]
        starts.append(min(ys))
        ends.append(max(ys))
        centroids.append(centroid["in_hand_m"][0] / half_m)
        areas.append(centroid["area_px"] / (image.shape[0] * image.shape[1]))
    if not starts:
        return np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    return np.array([1.0, np.mean(starts), np.mean(ends), np.mean(centroids), np.mean(areas), 0.0])


class LinUCB:
    """Disjoint LinUCB (Li et al. 2010): one ridge regression of the reward on the features per
    arm; an arm's score is its predicted reward plus ``alpha`` times its standard error."""

    def __init__(self, arms: int, dims: int, alpha: float = 0.5, ridge: float = 1.0) -> None:
        """``arms`` arms over ``dims`` features, prior ``ridge * I``."""
        self.alpha = alpha
        self.a = np.stack([ridge * np.eye(dims) for _ in range(arms)])
        self.b = np.zeros((arms, dims))

    def scores(self, x: np.ndarray, explore: bool = True) -> np.ndarray:
        """Every arm's score for the features ``x`` (``explore=False``: the predicted reward)."""
        a_inv = np.linalg.inv(self.a)
        theta = np.einsum("kij,kj->ki", a_inv, self.b)
        mean = theta @ x
        if not explore:
            return mean
        return mean + self.alpha * np.sqrt(np.einsum("i,kij,j->k", x, a_inv, x))

    def choose(self, x: np.ndarray, explore: bool = True) -> int:
        """The arm with the best score."""
        return int(np.argmax(self.scores(x, explore)))

    def update(self, arm: int, x: np.ndarray, reward: float) -> None:
        """Adds one observed reward of ``arm`` in context ``x``."""
        self.a[arm] += np.outer(x, x)
        self.b[arm] += reward * x


def train(
    episodes: int, envs: int = 2, objects: str = "train", seed: int = 0, alpha: float = 0.5
) -> tuple[LinUCB, dict[str, float]]:
    """Trains a bandit for ``episodes`` grasps of ``objects`` in an async vector env of
    ``envs`` processes (reset seeds ``seed``, ``seed + 1``, ...); returns it and the training
    record (mean reward, seconds)."""
    import gymnasium

    vec = gymnasium.make_vec(
        "regrasp/TactileRegrasp-v0",
        num_envs=envs,
        vectorization_mode="async",
        objects=objects,
        backgrounds=True,
    )
    arms = vec.single_action_space.n
    bandit = LinUCB(arms, len(FEATURES), alpha=alpha)
    rewards: list[float] = []
    start = time.perf_counter()
    for first in range(0, episodes, envs):
        obs, _ = vec.reset(seed=[seed + first + k for k in range(envs)])
        xs = [contact_features({k: v[j] for k, v in obs.items()}) for j in range(envs)]
        actions = np.array([bandit.choose(x) for x in xs])
        _, reward, *_ = vec.step(actions)
        for x, arm, r in zip(xs, actions, reward, strict=True):
            bandit.update(int(arm), x, float(r))
            rewards.append(float(r))
    vec.close()
    return bandit, {
        "episodes": float(len(rewards)),
        "mean_reward": float(np.mean(rewards)),
        "seconds": time.perf_counter() - start,
    }


def main() -> None:
    """Trains on the training objects and prints the greedy arm for a few contexts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--envs", type=int, default=2)
    args = parser.parse_args()
    bandit, record = train(args.episodes, args.envs)
    print(
        f"trained on {record['episodes']:.0f} grasps in {record['seconds']:.0f} s, "
        f"mean reward {record['mean_reward']:.3f}"
    )
    motions_mm = candidate_motions()[:, 0] * 1e3
    for name, x in {
        "end of the object at the pads' -y edge": [1, -0.2, 1.0, 0.4, 0.2, 0],
        "end of the object at the pads' +y edge": [1, -1.0, 0.2, -0.4, 0.2, 0],
        "contact across the whole gel": [1, -1.0, 1.0, 0.0, 0.4, 0],
        "no contact": [1, 0, 0, 0, 0, 1],
    }.items():
        arm = bandit.choose(np.array(x, dtype=float), explore=False)
        print(f"{name}: move {motions_mm[arm]:+.0f} mm")


if __name__ == "__main__":
    main()
