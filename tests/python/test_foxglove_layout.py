"""The Foxglove layout in docs/foxglove names only topics and frames a collect log has."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from regrasp import _native

mcap_reader = pytest.importorskip("mcap.reader")

LAYOUT = Path(__file__).resolve().parents[2] / "docs/foxglove/regrasp-layout.json"


def _panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def test_the_layout_shows_the_logs_topics(tmp_path) -> None:
    layout = json.loads(LAYOUT.read_text())
    assert sorted(_panels(layout["layout"])) == sorted(layout["configById"])
    log = tmp_path / "run.mcap"
    _native._write_synthetic_dataset(str(log), 2, objects=["box"], seed=1)
    with log.open("rb") as f:
        summary = mcap_reader.make_reader(f).get_summary()
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    named = set()
    for config in layout["configById"].values():
        mode = config.get("imageMode", {})
        named |= {mode[k] for k in ("imageTopic", "calibrationTopic") if k in mode}
        named |= set(config.get("topics", {}))
        named |= {p["value"].split(".")[0] for p in config.get("paths", [])}
        if "topicPath" in config:
            named.add(config["topicPath"])
    assert named <= set(topics), named - set(topics)
    assert topics["/camera/depth"] == "foxglove.RawImage"
    assert topics["/camera/calibration"] == "foxglove.CameraCalibration"
    assert topics["/frames"] == "foxglove.FrameTransforms"
    assert topics["/object"] == "foxglove.FrameTransform"
