"""`regrasp export ros2`: the bag read by ROS 2 clients nobody here wrote (``rosbags`` and
``mcap-ros2-support``), message by message against the source file read by
``regrasp.read_grasps`` and the official ``mcap`` reader."""

from __future__ import annotations

import json
import os
import subprocess
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest

import regrasp
from regrasp import _native

REPO = Path(__file__).resolve().parents[2]
N_GRASPS = 5  # synthetic: odd indices carry a regrasp

rosbags_highlevel = pytest.importorskip("rosbags.highlevel")
rosbags_typesys = pytest.importorskip("rosbags.typesys")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")
mcap_reader = pytest.importorskip("mcap.reader")


@pytest.fixture(scope="module")
def export_binary(regrasp_binary: str) -> str:
    """A ``regrasp`` that has ``export ros2`` (the cargo build before an older wheel)."""
    for c in [os.environ.get("REGRASP_BIN"), REPO / "target/release/regrasp", regrasp_binary]:
        if c and Path(c).is_file():
            probe = subprocess.run([str(c), "export", "ros2", "--help"], capture_output=True)
            if probe.returncode == 0:
                return str(c)
    pytest.skip("no regrasp binary with `export ros2` is built")


@pytest.fixture(scope="module")
def exported(tmp_path_factory, export_binary) -> tuple[Path, Path]:
    """(native file, bag directory)."""
    folder = tmp_path_factory.mktemp("ros2")
    native = folder / "run.mcap"
    _native._write_synthetic_dataset(str(native), N_GRASPS, objects=["box", "mug"], seed=3)
    bag = folder / "bag"
    done = subprocess.run(
        [export_binary, "export", "ros2", str(native), "--out", str(bag)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert f"exported {N_GRASPS} grasps" in done.stdout
    return native, bag


def native_counts(native: Path) -> Counter:
    with native.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        return Counter(ch.topic for _, ch, _ in reader.iter_messages())


def native_forces(native: Path) -> dict[str, list[float]]:
    forces = defaultdict(list)
    with native.open("rb") as f:
        for _, ch, msg in mcap_reader.make_reader(f).iter_messages():
            if ch.topic.startswith("/loadcell/"):
                forces[ch.topic].append(json.loads(msg.data)["force_n"])
    return forces


def image_array(msg) -> np.ndarray:
    assert msg.encoding == "rgb8"
    rows = np.frombuffer(bytes(msg.data), np.uint8).reshape(msg.height, msg.step)
    return rows[:, : 3 * msg.width].reshape(msg.height, msg.width, 3)


IMAGE_KEYS = {
    "/tactile/left": "left",
    "/tactile/right": "right",
    "/tactile/left/background": "left_background",
    "/tactile/right/background": "right_background",
    "/tactile/left/regrasp": "regrasp_left",
    "/tactile/right/regrasp": "regrasp_right",
}


def check_against_source(native: Path, messages: dict[str, list]) -> None:
    """`messages[topic]` in file order, decoded by a foreign client."""
    src = regrasp.read_grasps(str(native))
    n = len(src["label"])
    assert n == N_GRASPS
    grasps = messages["/grasp"]
    assert len(grasps) == n
    # read_grasps gives float32 labels; the bag carries the native JSON's float64 exactly.
    np.testing.assert_array_equal(np.float32([g.label for g in grasps]), src["label"])
    assert [g.object for g in grasps] == list(src["object"])
    assert [g.grasp_id for g in grasps] == list(src["grasp_name"])
    np.testing.assert_array_equal([g.seed for g in grasps], src["seed"])
    has = np.asarray(src["has_regrasp"], bool)
    assert [g.has_regrasp for g in grasps] == list(has)
    motion = np.array([g.regrasp.motion_in_hand_m for g in grasps])
    np.testing.assert_array_equal(motion[has], np.asarray(src["regrasp_motion_m"])[has])
    assert np.isnan(motion[~has]).all()
    for g in grasps:
        info = json.loads(g.info_json)
        assert (info["grasp_id"], info["label"], info["t0_s"]) == (g.grasp_id, g.label, g.t0_s)
    regrasped = np.flatnonzero(has)
    for topic, key in IMAGE_KEYS.items():
        images = messages[topic]
        rows = regrasped if "regrasp" in topic else range(n)
        assert len(images) == len(rows), topic
        for msg, i in zip(images, rows, strict=True):
            assert msg.header.frame_id == ("pad_left" if "left" in topic else "pad_right")
            np.testing.assert_array_equal(image_array(msg), src[key][i], err_msg=topic)
    counts = native_counts(native)
    assert len(messages["/tf"]) == counts["/hand"] + counts["/object"]
    assert counts["/object"] == counts["/hand"]  # the object is sampled with the hand
    for topic, forces in native_forces(native).items():
        assert len(messages[topic]) == counts[topic]
        got = [m.wrench.force.z for m in messages[topic]]
        np.testing.assert_array_equal(got, forces)
    statics = messages["/tf_static"]
    assert len(statics) == n
    frames = {(t.header.frame_id, t.child_frame_id) for m in statics for t in m.transforms}
    assert frames == {("hand", "pad_left"), ("hand", "pad_right"), ("world", "camera")}
    moving = {(t.header.frame_id, t.child_frame_id) for m in messages["/tf"] for t in m.transforms}
    assert moving == {("world", "hand"), ("world", "object")}
    # The depth camera: one 32FC1 image and its CameraInfo per grasp, as the native file has.
    depth, info = messages["/camera/depth"], messages["/camera/camera_info"]
    assert len(depth) == len(info) == n == counts["/camera/depth"]
    with native.open("rb") as f:
        native_depth = [
            m.data for _, ch, m in mcap_reader.make_reader(f).iter_messages()
            if ch.topic == "/camera/depth"
        ]  # fmt: skip
    for d, c, raw in zip(depth, info, native_depth, strict=True):
        # The float bytes unchanged (the native message is a foxglove.RawImage protobuf).
        assert bytes(d.data) in raw and len(d.data) == 4 * d.width * d.height
        assert d.encoding == "32FC1" and d.header.frame_id == c.header.frame_id == "camera"
        assert (d.width, d.height) == (c.width, c.height)
        assert c.k[0] > 0 and c.k[2] == d.width / 2 - 0.5 and c.distortion_model == "plumb_bob"


def test_rosbags_reads_the_bag_message_by_message(exported) -> None:
    native, bag = exported
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_HUMBLE)
    messages = defaultdict(list)
    with rosbags_highlevel.AnyReader([bag], default_typestore=store) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types["/grasp"] == "regrasp_msgs/msg/Grasp"
        assert types["/tactile/left"] == "sensor_msgs/msg/Image"
        assert types["/loadcell/0"] == "geometry_msgs/msg/WrenchStamped"
        assert types["/tf"] == types["/tf_static"] == "tf2_msgs/msg/TFMessage"
        for conn, t_ns, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            stamp = getattr(msg, "header", None) or msg.transforms[0].header
            assert stamp.stamp.sec * 10**9 + stamp.stamp.nanosec == t_ns
            messages[conn.topic].append(msg)
    check_against_source(native, messages)


def test_mcap_ros2_support_decodes_every_message(exported) -> None:
    native, bag = exported
    (mcap_file,) = bag.glob("*.mcap")
    messages = defaultdict(list)
    with mcap_file.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, _, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            messages[channel.topic].append(decoded)
    check_against_source(native, messages)


def test_metadata_counts_match_the_mcap(exported) -> None:
    from rosbags.rosbag2 import Reader

    _, bag = exported
    (mcap_file,) = bag.glob("*.mcap")
    with mcap_file.open("rb") as f:
        counts = Counter(ch.topic for _, ch, _ in mcap_reader.make_reader(f).iter_messages())
    with Reader(bag) as reader:
        assert reader.message_count == sum(counts.values())
        assert {c.topic: c.msgcount for c in reader.connections} == dict(counts)
        assert reader.duration > 0


def test_standard_schemas_are_the_definitions_rosbags_generates(exported) -> None:
    _, bag = exported
    (mcap_file,) = bag.glob("*.mcap")
    with mcap_file.open("rb") as f:
        schemas = {s.name: s for s in mcap_reader.make_reader(f).get_summary().schemas.values()}
    store = rosbags_typesys.get_typestore(rosbags_typesys.Stores.ROS2_HUMBLE)
    standard = [
        "sensor_msgs/msg/Image",
        "geometry_msgs/msg/WrenchStamped",
        "tf2_msgs/msg/TFMessage",
        "sensor_msgs/msg/CameraInfo",
    ]
    for name in standard:
        text, _ = store.generate_msgdef(name, ros_version=2)
        assert schemas[name].encoding == "ros2msg"
        assert schemas[name].data.decode() == text, name
    assert "MSG: regrasp_msgs/RegraspOutcome" in schemas["regrasp_msgs/msg/Grasp"].data.decode()


def _run(binary: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([binary, *args], capture_output=True, text=True)


def _one_error_line(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("regrasp: error:"), done.stderr
    return lines[0]


def test_bad_inputs_give_one_error_line(export_binary, tmp_path) -> None:
    text = tmp_path / "notes.mcap"
    text.write_text("not an mcap file at all\n")
    out = tmp_path / "b1"
    line = _one_error_line(_run(export_binary, "export", "ros2", str(text), "--out", str(out)))
    assert "not an MCAP" in line
    assert not (tmp_path / "b1").exists()

    native = tmp_path / "run.mcap"
    _native._write_synthetic_dataset(str(native), 2)
    taken = tmp_path / "taken"
    taken.write_text("")
    line = _one_error_line(_run(export_binary, "export", "ros2", str(native), "--out", str(taken)))
    assert "taken" in line and "file" in line

    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("")
    line = _one_error_line(_run(export_binary, "export", "ros2", str(native), "--out", str(full)))
    assert "not empty" in line


def test_truncated_input_exports_its_complete_grasps_and_fails(export_binary, tmp_path) -> None:
    native = tmp_path / "cut.mcap"
    _native._write_synthetic_dataset(str(native), 3, truncate_tail=True)
    bag = tmp_path / "bag"
    line = _one_error_line(_run(export_binary, "export", "ros2", str(native), "--out", str(bag)))
    with pytest.warns(UserWarning, match="truncated"):
        complete = len(regrasp.read_grasps(str(native))["label"])
    assert f"holds the {complete} complete grasps" in line
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        grasp = [c for c in reader.connections if c.topic == "/grasp"]
        assert grasp[0].msgcount == complete
