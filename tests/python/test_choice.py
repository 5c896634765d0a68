"""`regrasp eval choice`: the planner's choice replayed on a densely explored collect file, checked
against the file's own labels, and the McNemar test against a direct binomial sum."""

import csv
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import regrasp
from regrasp.choice import evaluate, load_model, mcnemar
from regrasp.export import preprocess_of
from regrasp.train import predict, smooth_over_motions

REPO = Path(__file__).resolve().parents[2]
MODEL = REPO / "assets" / "models" / "default.pt"


def test_mcnemar_is_the_exact_binomial_test_of_the_discordant_grasps():
    first = np.array([1.0] * 10 + [0.0] * 24 + [1.0] * 5 + [0.0] * 7)
    second = np.array([0.0] * 10 + [1.0] * 24 + [1.0] * 5 + [0.0] * 7)
    test = mcnemar(first, second)
    assert (test["only_first"], test["only_second"]) == (10, 24)
    n = 34
    tail = sum(math.comb(n, k) for k in range(11)) / 2**n
    assert test["p_value"] == pytest.approx(2 * tail)
    assert mcnemar(first, first) == {"only_first": 0, "only_second": 0, "p_value": 1.0}


@pytest.fixture(scope="module")
def dense_file(tmp_path_factory, regrasp_binary):
    path = tmp_path_factory.mktemp("choice") / "dense.mcap"
    subprocess.run(
        [regrasp_binary, "collect", "--objects", "metal_bar,blue_tube", "--grasps-per-object", "3",
         "--seed", "3", "--random-regrasp-mm", "12", "--explore-every-motion", "--threads", "2",
         "--out", str(path)],
        check=True, capture_output=True,
    )  # fmt: skip
    return path


def test_choice_replays_the_files_own_labels(dense_file, tmp_path):
    report = evaluate([MODEL, MODEL], [dense_file], tmp_path / "out")
    g = regrasp.read_grasps(dense_file)
    labels = np.column_stack([g["label"], g["explored_label"]])
    first, second = report["models"]
    overall = first["rows"][-1]
    assert overall["object"] == "all" and overall["planner_grasps"] == 6
    # Keeping and hindsight are the file's labels; the choice is one of each grasp's outcomes.
    assert overall["keep_success"] == pytest.approx(np.mean(g["label"] > 0.5))
    assert overall["hindsight_success"] == pytest.approx(np.mean(labels.max(axis=1) > 0.5))
    assert overall["keep_success"] <= overall["hindsight_success"]
    assert overall["planner_success"] <= overall["hindsight_success"]
    for row in first["rows"][:-1]:
        mask = np.asarray(g["object"]) == row["object"]
        assert row["planner_grasps"] == 3
        assert row["keep_success"] == pytest.approx(np.mean(g["label"][mask] > 0.5))
    # The same model twice: the same choices, nothing discordant.
    assert second["rows"] == first["rows"]
    assert sum(r["planner_grasps"] for r in first["by_end_visibility"]) == 6
    assert second["vs_first_model"] == {"only_first": 0, "only_second": 0, "p_value": 1.0}
    assert {p.name for p in (tmp_path / "out").iterdir()} == {
        "choice.md", "choice.csv", "choice.json", "choice.png", "grasps.csv",
    }  # fmt: skip
    per_grasp = (tmp_path / "out" / "grasps.csv").read_text().strip().splitlines()
    assert len(per_grasp) == 1 + 2 * 6  # header, 6 grasps per model
    # The metric's accuracy on the grasps as they are: its predictions of them against labels.
    with (tmp_path / "out" / "grasps.csv").open() as handle:
        first_rows = [r for r in csv.DictReader(handle)][:6]
    hits = [(float(r["keep_predicted"]) > 0.5) == (float(r["keep"]) > 0.5) for r in first_rows]
    assert overall["metric_accuracy"] == pytest.approx(np.mean(hits))
    # keep_predicted is the model's own score of the recorded imprints.
    module, metadata = load_model(MODEL)
    plain = regrasp.GraspDataset([dense_file]).with_preprocess(preprocess_of(metadata))
    scored, _ = predict(module, plain)
    ids = zip(plain.records.objects.tolist(), plain.records.grasp_ids.tolist(), strict=True)
    by_id = dict(zip(ids, scored.tolist(), strict=True))
    for r in first_rows:
        expected = by_id[(r["object"], int(r["grasp_id"]))]
        assert float(r["keep_predicted"]) == pytest.approx(expected, abs=1e-4)
    assert json.loads((tmp_path / "out" / "choice.json").read_text()) == report
    csv_rows = (tmp_path / "out" / "choice.csv").read_text().strip().splitlines()
    assert len(csv_rows) == 1 + 2 * 3  # header, (2 objects + all) per model
    # Same file, same model: the same report.
    again = evaluate([MODEL], [dense_file], tmp_path / "again")
    assert again["models"][0]["rows"] == first["rows"]
    # A gain no candidate can reach keeps every grasp: the choice is keeping it.
    kept = evaluate([MODEL], [dense_file], tmp_path / "kept", min_gain=0.99)["models"][0]
    assert kept["rows"][-1]["planner_moved"] == 0.0
    assert kept["rows"][-1]["planner_success"] == overall["keep_success"]
    assert kept["rows"][-1]["planner_success_require_contact"] == overall["keep_success"]
    # Candidates up to 6 mm: the hindsight bound is over the grasp and its two 6-mm motions.
    near = evaluate([MODEL], [dense_file], tmp_path / "near", max_motion_mm=6.0)
    explored = np.abs(g["explored_motion_m"][:, :, 0]) <= 0.006 + 1e-9
    bound = np.max(np.where(explored, g["explored_label"], -1.0), axis=1)
    expected = np.mean(np.maximum(g["label"], bound) > 0.5)
    assert near["models"][0]["rows"][-1]["hindsight_success"] == pytest.approx(expected)
    assert near["max_motion_mm"] == 6.0
    # Smoothing over the motions: recorded; keeping and hindsight do not depend on it.
    smooth = evaluate([MODEL], [dense_file], tmp_path / "smooth", smooth_mm=5.0)
    assert smooth["smooth_mm"] == 5.0
    row = smooth["models"][0]["rows"][-1]
    assert row["keep_success"] == overall["keep_success"]
    assert row["hindsight_success"] == overall["hindsight_success"]
    assert "--smooth-mm" in (tmp_path / "smooth" / "choice.md").read_text()


def test_smoothing_is_a_normalised_gaussian_kernel_mean():
    rng = np.random.default_rng(0)
    grid = np.array([[dy, dz] for dz in (-0.006, 0.0, 0.006) for dy in (-0.006, 0.0, 0.006)])
    # float32, as the model's qualities are (the smoothing is the planner's, in Rust).
    quality = rng.uniform(size=len(grid)).astype(np.float32)
    out = smooth_over_motions(grid, quality, 0.004)
    for k, m in enumerate(grid):
        w = np.exp(-np.sum((grid - m) ** 2, axis=1) / (2 * 0.004**2))
        assert out[k] == pytest.approx(np.sum(w * quality) / np.sum(w))
    assert np.allclose(smooth_over_motions(grid, np.full(9, 0.3), 0.004), 0.3)
    assert np.array_equal(smooth_over_motions(grid, quality, 0.0), quality)
    # Smoothing can only pull the extremes in.
    assert out.max() <= quality.max() and out.min() >= quality.min()


def test_python_and_rust_smoothing_agree(dense_file, regrasp_binary):
    """`regrasp plan --smooth-mm` (Rust) ranks by the same smoothed score that `eval choice`
    (Python) replays."""
    proc = subprocess.run(
        [regrasp_binary, "plan", "--data", str(dense_file), "--grasp", "0", "--smooth-mm", "5",
         "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    plan = json.loads(proc.stdout)
    assert plan["smoothing_m"] == pytest.approx(0.005)
    ranked = plan["ranked"]
    motions = np.array([r["motion_in_hand_m"] for r in ranked])
    quality = np.array([r["quality"] for r in ranked])
    expected = smooth_over_motions(motions, quality, 0.005)
    assert np.allclose([r["score"] for r in ranked], expected, atol=1e-6)
    assert plan["chosen_motion_in_hand_m"] == ranked[0]["motion_in_hand_m"]
    # The offline replay chooses by the planner's own rule: the same candidate.
    from regrasp import _native

    assert _native.choose_candidate(motions, quality.astype(np.float32), smooth_mm=5.0) == 0


def test_choice_through_the_cli_on_one_object(dense_file, tmp_path, regrasp_binary):
    proc = subprocess.run(
        [regrasp_binary, "eval", "choice", "--data", str(dense_file), "--objects", "metal_bar",
         "--out", str(tmp_path / "cli")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    report = json.loads((tmp_path / "cli" / "choice.json").read_text())
    assert [r["object"] for r in report["models"][0]["rows"]] == ["metal_bar", "all"]
    assert report["models"][0]["path"].endswith("default.pt")  # the shipped default
    assert "| **all** | 3 |" in proc.stdout
    unknown = subprocess.run(
        [regrasp_binary, "eval", "choice", "--data", str(dense_file), "--objects", "teapot",
         "--out", str(tmp_path / "none")],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert unknown.returncode == 2 and "teapot" in unknown.stderr
    assert "Traceback" not in unknown.stderr and not (tmp_path / "none").exists()


def test_a_rule_written_into_a_model_is_its_default(dense_file, tmp_path):
    ruled = tmp_path / "ruled.pt"
    report = evaluate(
        [MODEL], [dense_file], tmp_path / "a", min_gain=0.05, smooth_mm=10, write_rule_to=ruled
    )
    assert report["rule_source"] == "options" and report["rule_written_to"] == str(ruled)
    _, metadata = load_model(ruled)
    rule = metadata["choice_rule"]
    assert (rule["min_gain"], rule["smooth_mm"]) == (0.05, 10.0)
    assert "dense.mcap" in rule["chosen_on"] and "keep" in rule["chosen_on"]
    # Without options the model's rule is used, and it chooses as the options did.
    again = evaluate([ruled], [dense_file], tmp_path / "b")
    assert (again["min_gain"], again["smooth_mm"], again["rule_source"]) == (0.05, 10.0, "model")
    assert again["models"][0]["rows"] == report["models"][0]["rows"]
    assert "the first model's" in (tmp_path / "b" / "choice.md").read_text()
    # Options override it; 0 / 0 is the paper's plain argmax.
    plain = evaluate([ruled], [dense_file], tmp_path / "c", min_gain=0.0, smooth_mm=0.0)
    assert (plain["min_gain"], plain["smooth_mm"]) == (0.0, 0.0)


def test_a_malformed_rule_is_one_clean_error(tmp_path):
    from regrasp._cli import RegraspInputError
    from regrasp.export import choice_rule_of

    assert choice_rule_of({}) == (0.0, 0.0)
    for bad in (
        {"min_gain": 1.5, "smooth_mm": 0},
        {"min_gain": 0.1},
        "x",
        {"min_gain": 0.1, "smooth_mm": -1},
    ):
        with pytest.raises(RegraspInputError, match="choice_rule"):
            choice_rule_of({"choice_rule": bad})
