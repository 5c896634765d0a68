"""The project's readers on ROS 2 bags written by ``rosbags`` (a writer nobody here wrote): a
lab's recording read through ``--topic`` by ``show``, ``plan --data``, ``train``, ``eval model``
and ``read_grasps``; a bag of ``regrasp export ros2`` read back as its native log; one error
line, exit 2, for each bad bag."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from regrasp import _native

rosbag2 = pytest.importorskip("rosbags.rosbag2")
typesys = pytest.importorskip("rosbags.typesys")

LEFT, RIGHT, LABEL = "/gelslim_left/image_raw", "/gelslim_right/image_raw", "/grasp/success"
TOPICS = [f"left={LEFT}", f"right={RIGHT}", f"label={LABEL}"]
H_PX, W_PX = 120, 160  # a 3:4 sensor frame, not the simulator's resolution
LABELS = [True, False, True, True, False, True]


def _frame(rng: np.random.Generator, press: tuple[int, int] | None) -> np.ndarray:
    """A bgr8 frame: a smooth lit background with noise, and a bright disc where pressed."""
    v, u = np.mgrid[0:H_PX, 0:W_PX]
    base = np.stack([90 + 0.2 * u, 110 + 0.1 * v, 130 - 0.1 * u], axis=-1)
    if press is not None:
        cu, cv = press
        disc = ((u - cu) ** 2 + (v - cv) ** 2) < 18**2
        base[disc] += np.array([60.0, 40.0, 20.0])
    base += rng.normal(0.0, 2.0, base.shape)
    return np.clip(base, 0, 255).astype(np.uint8)


def write_recording(path: Path, labels: list[bool] | None = LABELS, encoding: str = "bgr8") -> None:
    """A lab-style recording: one background frame per sensor, then per grasp one frame of
    each sensor and (optionally) a std_msgs/Bool outcome, written by rosbags (MCAP storage)."""
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    image_t = store.types["sensor_msgs/msg/Image"]
    header_t = store.types["std_msgs/msg/Header"]
    time_t = store.types["builtin_interfaces/msg/Time"]
    bool_t = store.types["std_msgs/msg/Bool"]
    rng = np.random.default_rng(0)
    with rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as writer:
        conns = {
            t: writer.add_connection(t, image_t.__msgtype__, typestore=store) for t in (LEFT, RIGHT)
        }
        label_conn = writer.add_connection(LABEL, bool_t.__msgtype__, typestore=store)

        def image(topic: str, t_ns: int, press: tuple[int, int] | None) -> None:
            frame = _frame(rng, press)
            if encoding == "mono16":
                data, step = frame[..., 0].astype("<u2").tobytes(), 2 * W_PX
            else:
                data, step = frame.tobytes(), 3 * W_PX
            msg = image_t(
                header=header_t(
                    stamp=time_t(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=topic
                ),
                height=H_PX,
                width=W_PX,
                encoding=encoding,
                is_bigendian=0,
                step=step,
                data=np.frombuffer(data, dtype=np.uint8),
            )
            writer.write(conns[topic], t_ns, store.serialize_cdr(msg, image_t.__msgtype__))

        image(LEFT, 0, None)
        image(RIGHT, 1000, None)
        for k in range(len(LABELS)):
            t = (k + 1) * 10**9
            image(LEFT, t, (40 + 15 * k, 60))
            image(RIGHT, t + 1000, (120 - 15 * k, 60))
            if labels is not None:
                msg = bool_t(data=labels[k])
                raw = store.serialize_cdr(msg, bool_t.__msgtype__)
                writer.write(label_conn, t + 5 * 10**8, raw)


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("lab") / "lab_run"
    write_recording(path)
    return path


def run(binary: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([binary, *args], capture_output=True, text=True)


def test_read_grasps_takes_a_recording_through_the_topic_map(recording: Path) -> None:
    assert _native.is_ros2_bag_path(str(recording))
    data = _native.read_grasps(str(recording), TOPICS)
    assert data["left"].shape == (len(LABELS), H_PX, W_PX, 3)
    np.testing.assert_array_equal(data["label"], np.array(LABELS, dtype=float))
    assert list(data["grasp_name"]) == [f"lab_run/{k}" for k in range(len(LABELS))]
    # bgr8 became rgb: the press adds most to the first byte of bgr, i.e. to blue.
    diff = data["left"][0].astype(int) - data["background_left"][0].astype(int)
    assert diff[..., 2].max() > 50 and diff[..., 0].max() < 35


def test_show_and_plan_read_a_recording(regrasp_binary: str, recording: Path, tmp_path) -> None:
    topic_args = [a for t in TOPICS for a in ("--topic", t)]
    out = tmp_path / "g.png"
    done = run(
        regrasp_binary, "show", str(recording), "--grasp", "2", "--out", str(out), *topic_args
    )
    assert done.returncode == 0, done.stderr
    assert "lab_run/2 (ROS 2 recording): label 1.000" in done.stdout, done.stdout
    assert out.stat().st_size > 1000
    done = run(
        regrasp_binary, "plan", "--data", str(recording), "--grasp", "lab_run/3", *topic_args
    )
    assert done.returncode == 0, done.stderr
    assert "grasp lab_run/3" in done.stdout and "chosen: dy =" in done.stdout, done.stdout


def test_train_and_eval_model_read_a_recording(
    regrasp_binary: str, recording: Path, tmp_path
) -> None:
    topic_args = [a for t in TOPICS for a in ("--topic", t)]
    model = tmp_path / "lab.pt"
    done = run(
        regrasp_binary, "train", "--data", str(recording), "--out", str(model), "--epochs", "1",
        "--val-fraction", "0", "--quiet", *topic_args,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    out = tmp_path / "score"
    done = run(
        regrasp_binary, "eval", "model", "--model", str(model), "--data", str(recording),
        "--out", str(out), *topic_args,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    report = json.loads((out / "score.json").read_text())
    assert "lab_run" in json.dumps(report)


def test_an_exported_bag_reads_as_its_native_log(regrasp_binary: str, tmp_path) -> None:
    native = tmp_path / "run.mcap"
    _native._write_synthetic_dataset(str(native), 4, objects=["box", "mug"], seed=3)
    bag = tmp_path / "bag"
    done = run(regrasp_binary, "export", "ros2", str(native), "--out", str(bag))
    assert done.returncode == 0, done.stderr
    a, b = _native.read_grasps(str(native)), _native.read_grasps(str(bag))
    for key in ("left", "right", "background_left", "regrasp_left", "label", "regrasp_label"):
        np.testing.assert_array_equal(np.asarray(a[key]), np.asarray(b[key]), err_msg=key)
    assert list(a["grasp_name"]) == list(b["grasp_name"])
    assert list(a["cell"]) == list(b["cell"])


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("unmapped", "not a `regrasp export ros2` bag"),
        ("missing_topic", "no messages on the mapped topic(s) left=/nope"),
        ("encoding", 'image encoding "mono16" is not one of rgb8, bgr8, mono8'),
        ("no_labels", "has no label: map the recording's label topic"),
        ("native", "--topic maps a ROS 2 bag's topics"),
    ],
)
def test_bad_bags_give_one_error_line(
    regrasp_binary: str, recording: Path, tmp_path, case: str, expected: str
) -> None:
    bag, topics = recording, TOPICS
    if case == "unmapped":
        topics = []
    elif case == "missing_topic":
        topics = ["left=/nope", f"right={RIGHT}"]
    elif case == "encoding":
        bag = tmp_path / "mono16"
        write_recording(bag, encoding="mono16")
    elif case == "no_labels":
        bag = tmp_path / "unlabelled"
        write_recording(bag, labels=None)
    elif case == "native":
        bag = tmp_path / "run.mcap"
        _native._write_synthetic_dataset(str(bag), 2, objects=["box"], seed=1)
    args = [a for t in topics for a in ("--topic", t)]
    done = run(
        regrasp_binary, "eval", "model", "--data", str(bag), "--out", str(tmp_path / "o"), *args
    )
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert expected in lines[0] and str(bag.name) in lines[0], lines[0]
    assert not (tmp_path / "o").exists()
