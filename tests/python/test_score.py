"""`regrasp eval model`: trained models scored on collected grasps, checked against the model's
own predictions and the file's labels."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import regrasp
from regrasp._cli import RegraspInputError
from regrasp.choice import load_model
from regrasp.export import preprocess_of
from regrasp.score import evaluate, wilson_interval
from regrasp.train import predict

REPO = Path(__file__).resolve().parents[2]
MODEL = REPO / "assets" / "models" / "default.pt"


def test_wilson_interval():
    lo, hi = wilson_interval(509, 600)
    assert (round(lo, 3), round(hi, 3)) == (0.817, 0.875)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    lo, hi = wilson_interval(0, 10)
    assert lo == pytest.approx(0.0, abs=1e-12) and 0.2 < hi < 0.35
    # Symmetric in hits and misses.
    a, b = wilson_interval(3, 10), wilson_interval(7, 10)
    assert a[0] == pytest.approx(1 - b[1]) and a[1] == pytest.approx(1 - b[0])


@pytest.fixture(scope="module")
def collected(tmp_path_factory, regrasp_binary):
    path = tmp_path_factory.mktemp("score") / "grasps.mcap"
    subprocess.run(
        [regrasp_binary, "collect", "--objects", "metal_bar,blue_tube,soy_milk",
         "--grasps-per-object", "4", "--seed", "5", "--threads", "2", "--out", str(path)],
        check=True, capture_output=True,
    )  # fmt: skip
    return path


def test_score_matches_the_models_own_predictions(collected, tmp_path):
    report = evaluate([MODEL, MODEL], [collected], tmp_path / "out")
    module, metadata = load_model(MODEL)
    dataset = regrasp.GraspDataset([collected]).with_preprocess(preprocess_of(metadata))
    predicted, label = predict(module, dataset)
    correct = (predicted > 0.5) == (label > 0.5)
    first, second = report["models"]
    overall = first["rows"][-1]
    assert overall["object"] == "all" and overall["grasps"] == 12
    assert overall["accuracy"] == pytest.approx(np.mean(correct))
    assert overall["success_rate"] == pytest.approx(np.mean(label > 0.5))
    assert overall["mean_predicted"] == pytest.approx(np.mean(predicted), abs=1e-6)
    lo, hi = overall["accuracy_wilson95"]
    assert lo <= overall["accuracy"] <= hi
    for row in first["rows"][:-1]:
        mask = dataset.records.objects == row["object"]
        assert row["grasps"] == 4
        assert row["accuracy"] == pytest.approx(np.mean(correct[mask]))
        rate = np.mean(label[mask] > 0.5)
        assert row["majority_baseline"] == pytest.approx(max(rate, 1 - rate))
    assert sum(r["grasps"] for r in first["by_end_visibility"]) == 12
    # The same model twice: the same rows, nothing discordant.
    assert second["rows"] == first["rows"]
    assert second["vs_first_model"] == {"only_first": 0, "only_second": 0, "p_value": 1.0}
    out = tmp_path / "out"
    assert {p.name for p in out.iterdir()} == {
        "score.md", "score.csv", "score.json", "score.png", "grasps.csv",
    }  # fmt: skip
    assert json.loads((out / "score.json").read_text()) == report
    assert len((out / "grasps.csv").read_text().strip().splitlines()) == 1 + 2 * 12
    assert len((out / "score.csv").read_text().strip().splitlines()) == 1 + 2 * 4
    # Only some objects; an unknown one is an error and writes nothing.
    some = evaluate([MODEL], [collected], tmp_path / "some", objects=["soy_milk"])
    assert [r["object"] for r in some["models"][0]["rows"]] == ["soy_milk", "all"]
    with pytest.raises(RegraspInputError, match="teapot"):
        evaluate([MODEL], [collected], tmp_path / "none", objects=["teapot"])
    assert not (tmp_path / "none").exists()


def test_score_through_the_cli(collected, tmp_path, regrasp_binary):
    proc = subprocess.run(
        [regrasp_binary, "eval", "model", "--data", str(collected), "--out", str(tmp_path / "cli")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    report = json.loads((tmp_path / "cli" / "score.json").read_text())
    assert report["models"][0]["path"].endswith("default.pt")  # the shipped default
    assert "| **all** | 12 |" in proc.stdout
