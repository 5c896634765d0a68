"""Regrasp policies compared in the Gymnasium environment on the test objects, with paired
seeds: every policy decides on the same grasps (reset seeds ``--seed``, ``--seed + 1``, ...),
so their successes differ only by their choices.

Policies: ``keep`` (no regrasp, the zero motion), ``supervised`` (the shipped model's choice
with its choice rule, the paper's policy as ``regrasp eval regrasp`` runs it: see
``supervised_policy.py``), ``supervised_argmax`` (the plain argmax), ``bandit`` (LinUCB trained
from reward in the environment on the training objects, greedy at test time:
``contextual_bandit.py``) and ``random`` (a uniform motion). A grasp is a pure function of its
triple, so a motion two policies share is executed once (the rest are twin episodes of the
same grasp). Prints a markdown table and writes it, with every grasp's record, to ``--out``::

    .venv/bin/python examples/compare_policies.py --grasps 48 --train-episodes 192 --envs 2
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium
import numpy as np
from contextual_bandit import contact_features, train
from supervised_policy import SupervisedPolicy

from regrasp.choice import mcnemar

POLICIES = ("keep", "supervised", "supervised_argmax", "bandit", "random")


def run_jobs(vec: gymnasium.vector.VectorEnv, jobs: list[tuple[int, int]]) -> list[float]:
    """The reward of each ``(reset seed, action)``, in batches of the vector env's size (the
    last batch padded with repeats)."""
    n = vec.num_envs
    out: list[float] = []
    for first in range(0, len(jobs), n):
        batch = jobs[first : first + n]
        padded = batch + [batch[-1]] * (n - len(batch))
        vec.reset(seed=[seed for seed, _ in padded])
        _, reward, *_ = vec.step(np.array([a for _, a in padded]))
        out.extend(float(r) for r in reward[: len(batch)])
    return out


def main() -> None:
    """Trains the bandit, plays every policy on the same test grasps, reports."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=48, help="test grasps (paired)")
    parser.add_argument("--train-episodes", type=int, default=192)
    parser.add_argument("--envs", type=int, default=2, help="async vector env processes")
    parser.add_argument("--seed", type=int, default=100_000, help="first test reset seed")
    parser.add_argument("--out", type=Path, default=Path("out/compare_policies"))
    args = parser.parse_args()
    start = time.perf_counter()
    bandit, record = train(args.train_episodes, args.envs, objects="train", seed=0)
    print(
        f"bandit: {record['episodes']:.0f} training grasps, mean reward "
        f"{record['mean_reward']:.3f}, {record['seconds']:.0f} s"
    )
    supervised = SupervisedPolicy()
    argmax = SupervisedPolicy(rule=False)
    vec = gymnasium.make_vec(
        "regrasp/TactileRegrasp-v0",
        num_envs=args.envs,
        vectorization_mode="async",
        objects="test",
        backgrounds=True,
    )
    motions_m = gymnasium.make("regrasp/TactileRegrasp-v0").unwrapped.motions_m
    keep = int(np.argmin(np.hypot(motions_m[:, 0], motions_m[:, 1])))
    rng = np.random.default_rng(args.seed)
    seeds = [args.seed + k for k in range(args.grasps)]
    grasps: list[dict] = []
    for first in range(0, len(seeds), args.envs):
        batch = seeds[first : first + args.envs]
        padded = batch + [batch[-1]] * (args.envs - len(batch))
        obs, infos = vec.reset(seed=padded)
        for j, seed in enumerate(batch):
            o = {k: v[j] for k, v in obs.items()}
            grasps.append(
                {
                    "reset_seed": seed,
                    "object": str(infos["object"][j]),
                    "index": int(infos["index"][j]),
                    "offset_from_com_m": float(infos["offset_from_com_m"][j]),
                    "actions": {
                        "keep": keep,
                        "supervised": supervised(o, motions_m),
                        "supervised_argmax": argmax(o, motions_m),
                        "bandit": bandit.choose(contact_features(o), explore=False),
                        "random": int(rng.integers(len(motions_m))),
                    },
                }
            )
    jobs = sorted({(g["reset_seed"], a) for g in grasps for a in g["actions"].values()})
    rewards = dict(zip(jobs, run_jobs(vec, jobs), strict=True))
    vec.close()
    for g in grasps:
        g["reward"] = {p: rewards[(g["reset_seed"], a)] for p, a in g["actions"].items()}
    table = report(grasps, motions_m)
    elapsed = time.perf_counter() - start
    print(table)
    print(f"{len(grasps)} paired test grasps, {len(jobs)} episodes executed, {elapsed:.0f} s")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "compare.md").write_text(table + "\n")
    summary = {"args": {k: str(v) for k, v in vars(args).items()}, "bandit_training": record}
    (args.out / "compare.json").write_text(
        json.dumps({**summary, "seconds": elapsed, "grasps": grasps}, indent=1)
    )


def report(grasps: list[dict], motions_m: np.ndarray) -> str:
    """The markdown table: per policy, success (label > 0.5), mean label, how often it moved,
    and the exact McNemar test against ``keep`` on the same grasps."""
    keep = np.array([g["reward"]["keep"] for g in grasps])
    lines = [
        "| policy | success | mean label | moved | vs keep: wins / losses, p |",
        "|---|---|---|---|---|",
    ]
    for policy in POLICIES:
        reward = np.array([g["reward"][policy] for g in grasps])
        moved = np.mean([np.hypot(*motions_m[g["actions"][policy]]) > 1e-9 for g in grasps])
        test = mcnemar(reward, keep)
        lines.append(
            f"| {policy} | {np.mean(reward > 0.5):.1%} | {reward.mean():.3f} | {moved:.0%} | "
            f"{test['only_first']} / {test['only_second']}, {test['p_value']:.2g} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
