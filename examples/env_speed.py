"""Speed of the Gymnasium environment: episodes (reset + one regrasp step) per second in one
process, in an async vector env and in threads over one cell, and the Python layer's cost over
the Rust episode.

The Rust episode is timed through the bare extension (``regrasp._native.Cell``: reset and
initial grasp, one regrasp, lift and shake, the GIL released, the results converted to numpy),
and the environment (``TactileRegraspEnv``: ``reset`` + ``step``) on the same grasps, the two
interleaved grasp by grasp so that the machine's load hits both alike::

    .venv/bin/python examples/env_speed.py --episodes 12 --envs 2
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ThreadPoolExecutor

import gymnasium
import numpy as np

from regrasp import _native
from regrasp.env import ENV_ID, TactileRegraspEnv


def main() -> None:
    """Measures and prints the three figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=12)
    parser.add_argument("--envs", type=int, default=2)
    parser.add_argument("--object", default="speed_stick")
    args = parser.parse_args()
    cell = _native.Cell()
    env = TactileRegraspEnv(objects=[args.object])
    action = 7  # +12 mm
    motion = tuple(env.motions_m[action])
    rust_s, env_s = [], []
    for index in range(args.episodes):
        t = time.perf_counter()
        episode = cell.episode(args.object, 1, index)
        episode.imprints()
        episode.regrasp(motion)
        episode.lift_and_shake()
        rust_s.append(time.perf_counter() - t)
        t = time.perf_counter()
        env.reset(options={"object": args.object, "seed": 1, "index": index})
        env.step(action)
        env_s.append(time.perf_counter() - t)
    rust, python = float(np.sum(rust_s)), float(np.sum(env_s))
    print(f"Rust episode (bare extension): {rust / args.episodes * 1e3:.0f} ms")
    print(
        f"environment reset + step:      {python / args.episodes * 1e3:.0f} ms "
        f"({args.episodes / python:.2f} episodes/s in one process; "
        f"Python layer {100 * (python - rust) / rust:+.1f} %)"
    )

    def one(index: int) -> None:
        episode = cell.episode(args.object, 2, index)
        episode.regrasp(motion)
        episode.lift_and_shake()

    t = time.perf_counter()
    with ThreadPoolExecutor(args.envs) as pool:
        list(pool.map(one, range(args.episodes)))
    elapsed = time.perf_counter() - t
    print(f"{args.envs} threads over one cell: {args.episodes / elapsed:.2f} episodes/s")
    vec = gymnasium.make_vec(
        ENV_ID, num_envs=args.envs, vectorization_mode="async", objects=[args.object]
    )
    vec.reset(seed=list(range(args.envs)))
    vec.step(np.full(args.envs, action))  # warm up the workers
    rounds = max(1, args.episodes // args.envs)
    t = time.perf_counter()
    for r in range(rounds):
        vec.reset(seed=[1000 + r * args.envs + k for k in range(args.envs)])
        vec.step(np.full(args.envs, action))
    elapsed = time.perf_counter() - t
    vec.close()
    print(
        f"async vector env, {args.envs} processes on {os.cpu_count()} cores: "
        f"{rounds * args.envs / elapsed:.2f} episodes/s"
    )


if __name__ == "__main__":
    main()
