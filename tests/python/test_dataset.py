"""The MCAP dataset reader binding (``regrasp._native.read_grasps``) and the file's readability
by the official ``mcap`` Python reader."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

_native = pytest.importorskip("regrasp._native")
if not hasattr(_native, "read_grasps"):
    pytest.skip("regrasp._native built without the dataset reader", allow_module_level=True)


@pytest.fixture()
def small_log(tmp_path: Path) -> Path:
    path = tmp_path / "small.mcap"
    _native._write_synthetic_dataset(str(path), 6, objects=["bar", "mug"], seed=3)
    return path


def test_read_grasps_returns_arrays_of_one_length(small_log: Path) -> None:
    data = _native.read_grasps(str(small_log))
    n = len(data["label"])
    assert n == 6
    for key in ("left", "right", "background_left", "background_right"):
        img = data[key]
        assert img.dtype == np.uint8 and img.ndim == 4 and img.shape[0] == n and img.shape[3] == 3
    assert data["left"].shape == data["right"].shape == data["background_left"].shape
    assert data["left_background"] is data["background_left"]
    assert data["label"].dtype == np.float32
    assert np.all((data["label"] >= 0) & (data["label"] <= 1))
    # Grasps alternate objects in the synthetic file: bar/0, mug/0, bar/1, ...
    assert list(data["object"]) == ["bar", "mug", "bar", "mug", "bar", "mug"]
    assert list(data["grasp_name"][:3]) == ["bar/0", "mug/0", "bar/1"]
    assert list(data["grasp_id"]) == [0, 0, 1, 1, 2, 2]
    assert data["proposal_position_m"].shape == (n, 3)
    assert data["regrasp_motion_m"].shape == (n, 2)
    # Failed grasps carry an impact time; held ones NaN (Eq. 1: label 1 iff no failure).
    held = data["label"] >= 1.0
    assert np.all(np.isnan(data["ti_s"][held]))
    assert np.all(np.isfinite(data["ti_s"][~held]))
    # The imprint differs from the background (something is in contact).
    assert np.any(data["left"] != data["background_left"])
    # Odd indices carry a regrasp in the synthetic data.
    assert list(data["has_regrasp"]) == [False, False, True, True, False, False]
    assert data["regrasp_left"].shape == data["left"].shape
    assert data["recovered"] is None


def test_same_seed_gives_the_same_file_and_arrays(tmp_path: Path) -> None:
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    _native._write_synthetic_dataset(str(a), 4, seed=9)
    _native._write_synthetic_dataset(str(b), 4, seed=9)
    assert a.read_bytes() == b.read_bytes()
    c = tmp_path / "c.mcap"
    _native._write_synthetic_dataset(str(c), 4, seed=10)
    da, dc = _native.read_grasps(str(a)), _native.read_grasps(str(c))
    assert not np.array_equal(da["noise_offset_m"], dc["noise_offset_m"])


def test_truncated_file_recovers_the_complete_grasps_with_a_warning(tmp_path: Path) -> None:
    full, cut = tmp_path / "full.mcap", tmp_path / "cut.mcap"
    _native._write_synthetic_dataset(str(full), 5, seed=1)
    _native._write_synthetic_dataset(str(cut), 5, seed=1, truncate_tail=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = _native.read_grasps(str(cut))
    assert any("cut.mcap" in str(w.message) for w in caught)
    ref = _native.read_grasps(str(full))
    n = len(data["label"])
    assert 1 <= n < 5
    assert "recovered" in data["recovered"]
    np.testing.assert_array_equal(data["label"], ref["label"][:n])
    np.testing.assert_array_equal(data["left"], ref["left"][:n])


@pytest.mark.parametrize(
    ("content", "expected"),
    [(b"", "empty"), (b"hello, this is not an mcap file", "not an MCAP")],
)
def test_bad_files_raise_value_error_naming_the_file(
    tmp_path: Path, content: bytes, expected: str
) -> None:
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=expected) as info:
        _native.read_grasps(str(path))
    assert "bad.mcap" in str(info.value)


def test_missing_file_raises_os_error_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "nope.mcap"
    with pytest.raises(OSError, match="nope.mcap"):
        _native.read_grasps(str(path))


def test_official_mcap_reader_opens_the_file(small_log: Path) -> None:
    mcap_reader = pytest.importorskip("mcap.reader")
    with open(small_log, "rb") as handle:
        reader = mcap_reader.make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        topics = {c.topic: c for c in summary.channels.values()}
        schemas = {s.id: s for s in summary.schemas.values()}
        assert schemas[topics["/tactile/left"].schema_id].name == "foxglove.RawImage"
        assert schemas[topics["/hand"].schema_id].name == "foxglove.FrameTransform"
        assert schemas[topics["/grasp"].schema_id].encoding == "jsonschema"
        grasps = []
        last_time = -1
        for _schema, channel, message in reader.iter_messages(log_time_order=True):
            assert message.log_time >= last_time
            last_time = message.log_time
            if channel.topic == "/grasp":
                grasps.append(json.loads(message.data))
            if channel.topic == "/loadcell/0":
                sample = json.loads(message.data)
                assert set(sample) == {"t_s", "force_n"}
    assert [g["grasp_id"] for g in grasps] == ["bar/0", "mug/0", "bar/1", "mug/1", "bar/2", "mug/2"]
    data = _native.read_grasps(str(small_log))
    np.testing.assert_allclose([g["label"] for g in grasps], data["label"], rtol=1e-6)
    counts = summary.statistics.channel_message_counts
    assert counts[topics["/tactile/left"].id] == 6
    assert counts[topics["/grasp"].id] == 6
