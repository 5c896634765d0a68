"""The Gymnasium environment regrasp/TactileRegrasp-v0 (regrasp.env): registration on
`import regrasp`, check_env, seeded resets, sequential regrasps, bad actions, a vector env."""

import subprocess
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import regrasp  # noqa: E402, F401  (registers the environment)
from regrasp.env import ENV_ID, TactileRegraspEnv  # noqa: E402
from regrasp.sim import EpisodeStateError, SimInputError  # noqa: E402


def test_registered_on_import_without_importing_gymnasium():
    code = (
        "import sys, regrasp\n"
        "assert 'gymnasium' not in sys.modules, 'import regrasp imported gymnasium'\n"
        "import gymnasium\n"
        f"assert {ENV_ID!r} in gymnasium.registry\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    # Without gymnasium, `import regrasp` still works (and `import gymnasium` fails as usual).
    blocked = "import sys\nsys.modules['gymnasium'] = None\nimport regrasp, regrasp.sim\n"
    subprocess.run([sys.executable, "-W", "error", "-c", blocked], check=True)
    assert ENV_ID in gymnasium.registry


def test_check_env_passes_for_the_discrete_and_the_box_variant():
    from gymnasium.utils.env_checker import check_env

    check_env(TactileRegraspEnv(objects=["speed_stick"]), skip_render_check=True)
    box = TactileRegraspEnv(
        objects=["metal_bar"], candidates="grid5", continuous=True, max_regrasps=2
    )
    assert box.action_space.shape == (2,)
    check_env(box, skip_render_check=True)


def test_seeded_resets_reproduce_episodes():
    env = gymnasium.make(ENV_ID, objects="test", reward="success")
    first, info = env.reset(seed=11)
    _, reward, terminated, truncated, end = env.step(7)
    again, info_again = env.reset(seed=11)
    assert info == info_again
    for key in ("left", "right"):
        assert np.array_equal(first[key], again[key])
    _, reward_again, *_ = env.step(7)
    assert terminated and not truncated and reward == reward_again
    assert reward in (0.0, 1.0) and reward == float(end["label"] > 0.5)
    assert end["motion_m"] == pytest.approx((0.012, 0.0))
    assert end["initial_offset_from_com_m"] == info["offset_from_com_m"]
    options = {"object": info["object"], "seed": info["seed"], "index": info["index"]}
    picked, _ = env.reset(options=options)
    assert np.array_equal(picked["left"], first["left"])
    env.close()


def test_sequential_regrasps_until_a_lift_or_the_last_one():
    env = TactileRegraspEnv(objects=["dog_bone"], max_regrasps=2, backgrounds=True)
    obs, _ = env.reset(seed=3)
    assert obs["regrasps_left"] == 2 and obs["background_left"].shape == obs["left"].shape
    obs, reward, terminated, _, info = env.step(8)  # +18 mm
    assert (reward, terminated, obs["regrasps_left"]) == (0.0, False, 1)
    assert info["regrasps"] == [pytest.approx((0.018, 0.0))]
    _, reward, terminated, _, info = env.step(5)  # the zero motion lifts
    assert terminated and len(info["regrasps"]) == 1 and reward == info["label"]
    with pytest.raises(EpisodeStateError):
        env.step(5)
    env.reset(seed=3)
    env.step(2)
    _, _, terminated, _, info = env.step(2)  # the second regrasp is the last one
    assert terminated and len(info["regrasps"]) == 2


def test_bad_actions_and_arguments_raise_one_line_errors():
    env = TactileRegraspEnv(objects=["metal_bar"])
    env.reset(seed=0)
    for action in (11, -1, 2.5, "3", True):
        with pytest.raises(SimInputError) as err:
            env.step(action)
        assert "\n" not in str(err.value)
    box = TactileRegraspEnv(objects=["metal_bar"], continuous=True)
    box.reset(seed=0)
    for action in ([1.5], [np.nan], [0.1, 0.2]):
        with pytest.raises(SimInputError):
            box.step(action)
    for kwargs in ({"objects": ["nope"]}, {"max_regrasps": 0}, {"reward": "x"}):
        with pytest.raises(SimInputError):
            TactileRegraspEnv(**kwargs)
    with pytest.raises(SimInputError):
        env.reset(options={"objekt": "metal_bar"})


def test_preprocessed_observation_and_render():
    params = {
        "input_hw": [48, 64],
        "mean": [0.0, 0.0, 0.0],
        "std": [1.0, 1.0, 1.0],
        "background": "subtract",
        "mirror_width_px": 15,
    }
    env = TactileRegraspEnv(objects=["tomato_can"], preprocess=params, render_mode="rgb_array")
    obs, _ = env.reset(seed=1)
    assert obs["model_input"].shape == (2, 3, 48, 64) and obs["model_input"].dtype == np.float32
    assert obs in env.observation_space
    assert env.render().shape == (96, 256, 3)


def test_vector_env_steps_every_sub_env():
    envs = gymnasium.make_vec(
        ENV_ID, num_envs=2, vectorization_mode="async", objects=["speed_stick"]
    )
    obs, infos = envs.reset(seed=[0, 1])
    assert obs["left"].shape == (2, 96, 128, 3)
    _, rewards, terminated, _, infos = envs.step(np.array([5, 7]))
    assert rewards.shape == (2,) and terminated.all()
    assert list(infos["object"]) == ["speed_stick"] * 2
    assert np.all((rewards >= 0) & (rewards <= 1))
    envs.close()
