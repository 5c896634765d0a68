"""Training: preprocessing wiring, seeded splits, determinism, a tiny end-to-end run that must beat
the majority-class baseline, the `python -m regrasp.train` entry point and its errors.

(Over 700 lines on purpose: the recipe's options each have their own short test over the same
synthetic fixtures.)"""

import dataclasses
import hashlib
import json

import numpy as np
import pytest
import torch

import regrasp
from regrasp import _native
from regrasp._cli import RegraspInputError, run_main
from regrasp.dataset import (
    GraspDataset,
    PreprocessParams,
    records_from_dict,
    split_mask,
    synthetic_grasps,
)
from regrasp.export import load_torchscript
from regrasp.train import TrainConfig, accuracy, fit, main, majority_accuracy, predict


@pytest.fixture
def fake_files(tmp_path, monkeypatch):
    """Writes synthetic grasp sets to files and routes the binding's reader to them (the real
    reader is exercised by the collect-based test below and the binding's own tests)."""
    real_reader = _native.read_grasps
    store = {}

    def reader(path, topics=()):
        if path in store:
            return store[path]
        return real_reader(path, list(topics))

    monkeypatch.setattr(_native, "read_grasps", reader)

    def make(name, **kwargs):
        path = tmp_path / name
        data = synthetic_grasps(**kwargs)
        np.savez(path, **data)
        path = path.with_suffix(".npz")
        store[str(path)] = data
        return path

    return make


def test_dataset_applies_the_documented_preprocessing():
    data = synthetic_grasps(grasps_per_object=2, seed=5)
    prep = PreprocessParams(input_hw=(48, 32), mean=(0.01, 0.02, 0.03), std=(0.5, 0.25, 2.0))
    ds = GraspDataset(records=records_from_dict(data, "synthetic"), preprocess=prep)
    left, right, label, obj, gid = ds[3]
    assert left.shape == (3, 48, 32) and left.dtype == torch.float32
    assert label.dtype == torch.float32 and float(label) == pytest.approx(data["label"][3])
    assert obj == data["object"][3] and gid == data["grasp_id"][3]
    # ARCHITECTURE.md: ((img[src] - bg[src]) / 255 - mean) / std, nearest resize at pixel centres.
    rows = ((2 * np.arange(48) + 1) * 96) // (2 * 48)
    cols = ((2 * np.arange(32) + 1) * 128) // (2 * 32)
    for pad, got in (("left", left), ("right", right)):
        img = data[pad][3][rows][:, cols].astype(np.float32)
        bg = data[f"{pad}_background"][3][rows][:, cols].astype(np.float32)
        want = ((img - bg) / 255.0 - np.array(prep.mean)) / np.array(prep.std)
        np.testing.assert_allclose(got.numpy(), want.transpose(2, 0, 1), rtol=1e-5, atol=1e-6)
    # Without background subtraction the raw image is used.
    none = ds.with_preprocess(PreprocessParams(input_hw=(96, 128), background="none"))
    np.testing.assert_allclose(
        none[0][0].numpy(), data["left"][0].transpose(2, 0, 1) / 255.0, rtol=1e-6
    )
    # The batched path (DataLoader's __getitems__) gives the same tensors.
    items = ds.__getitems__([1, 3])
    assert torch.equal(items[1][0], left) and torch.equal(items[1][1], right)
    # The float16 training cache holds the kernel's output rounded to float16.
    cached_left, cached_right = ds.cached(chunk=3).tensors([3])
    torch.testing.assert_close(cached_left[0], left, rtol=1e-3, atol=1e-3)
    torch.testing.assert_close(cached_right[0], right, rtol=1e-3, atol=1e-3)
    assert torch.equal(cached_left[0], left.half().float())


def test_split_is_seeded_per_grasp_and_order_free():
    objects = np.array(["a"] * 500 + ["b"] * 500)
    ids = np.concatenate([np.arange(500), np.arange(500)])
    m = split_mask(objects, ids, 0.2, seed=1)
    assert 0.14 < m[:500].mean() < 0.26 and 0.14 < m[500:].mean() < 0.26
    assert np.array_equal(m, split_mask(objects, ids, 0.2, seed=1))
    assert not np.array_equal(m, split_mask(objects, ids, 0.2, seed=2))
    perm = np.random.default_rng(0).permutation(1000)
    assert np.array_equal(split_mask(objects[perm], ids[perm], 0.2, seed=1), m[perm])


def test_accuracy_and_majority():
    label = np.array([1.0, 0.2, 0.9, 0.5])
    assert accuracy(np.array([0.9, 0.1, 0.4, 0.6]), label) == 0.5
    assert majority_accuracy(np.array([1.0, 1.0, 0.0]), label) == 0.5
    assert majority_accuracy(np.array([0.0, 0.0, 1.0]), label) == 0.5


def _sets(n_train, n_test, seed=0):
    train = records_from_dict(synthetic_grasps(grasps_per_object=n_train, seed=seed), "train")
    test = records_from_dict(synthetic_grasps(grasps_per_object=n_test, seed=seed + 100), "test")
    return GraspDataset(records=train), GraspDataset(records=test)


def test_tiny_training_beats_majority_baseline():
    train, test = _sets(40, 30)
    config = TrainConfig(
        epochs=3, batch_size=16, lr=3e-3, seed=0, progress=False, input_size_px=(48, 64)
    )
    result = fit(train, None, config)
    pred, label = predict(result.model, test.with_preprocess(result.preprocess))
    acc = accuracy(pred, label)
    baseline = majority_accuracy(train.labels, label)
    assert acc > baseline + 0.1, (acc, baseline)
    assert len(result.history) == 3


def test_same_seed_same_metrics_different_seed_different():
    train, val = _sets(12, 6)
    config = TrainConfig(epochs=2, batch_size=8, seed=3, progress=False, input_size_px=(48, 64))
    a = fit(train, val, config).history
    b = fit(train, val, config).history
    strip = [{k: v for k, v in row.items() if k != "seconds"} for row in a]
    assert strip == [{k: v for k, v in row.items() if k != "seconds"} for row in b]
    c = fit(train, val, TrainConfig(**{**config.__dict__, "seed": 4})).history
    assert c[-1]["train_loss"] != a[-1]["train_loss"]


def test_device_auto_is_the_cpu_here_and_gives_the_cpu_weights():
    """``--device auto`` on a machine without CUDA trains on the CPU: the same weights as
    ``--device cpu``; the exported model is on the CPU whatever the device."""
    train, val = _sets(8, 4)
    base = dict(epochs=1, batch_size=8, seed=3, progress=False, input_size_px=(48, 64))
    if torch.cuda.is_available():
        pytest.skip("auto is CUDA on this machine")
    cpu = fit(train, val, TrainConfig(**base, device="cpu"))
    auto = fit(train, val, TrainConfig(**base, device="auto"))
    expected, got = cpu.model.state_dict(), auto.model.state_dict()
    assert expected.keys() == got.keys()
    for name, a in expected.items():
        assert torch.equal(a, got[name]), name
    assert {p.device.type for p in auto.model.parameters()} == {"cpu"}


def test_bad_devices_are_refused():
    with pytest.raises(RegraspInputError, match="unknown device"):
        TrainConfig(device="tpu").check()
    with pytest.raises(RegraspInputError, match="unknown device"):
        TrainConfig(device="cuda:x").check()
    if not torch.cuda.is_available():
        with pytest.raises(RegraspInputError, match="sees no CUDA device"):
            TrainConfig(device="cuda").check()


def test_early_stopping_keeps_the_best_epoch():
    train, val = _sets(10, 6)
    config = TrainConfig(
        epochs=6, batch_size=8, lr=0.05, seed=0, patience=1, progress=False, input_size_px=(48, 64)
    )
    result = fit(train, val, config)
    losses = [row["val_loss"] for row in result.history]
    assert result.best_epoch == int(np.argmin(losses)) + 1
    # It stopped one epoch after the last improvement (or ran out of epochs).
    assert len(losses) == min(6, result.best_epoch + 1)


def test_train_entry_point_writes_model_checkpoints_and_metrics(fake_files, tmp_path, capsys):
    data = fake_files("grasps", grasps_per_object=12, seed=1)
    out = tmp_path / "model.pt"
    argv = ["--data", str(data), "--out", str(out), "--epochs", "2", "--seed", "5",
            "--input-size", "48", "64", "--val-fraction", "0.25", "--quiet"]  # fmt: skip
    assert run_main("regrasp train", main, argv) == 0
    assert "wrote" in capsys.readouterr().out
    module, meta = load_torchscript(out)
    assert meta["preprocess"]["input_hw"] == [48, 64]
    assert meta["preprocess"]["background"] == "subtract"
    assert meta["preprocess"]["mirror_width_px"] == 15
    assert meta["sensor"]["resolution_px"] == [96, 128]
    assert meta["training"]["data_sha256"] == hashlib.sha256(data.read_bytes()).hexdigest()
    assert meta["training"]["seed"] == 5 and meta["training"]["epochs"] == 2
    assert set(meta["training"]["objects"]) == {"bar_a", "bar_b"}
    metrics = json.loads((tmp_path / "model.pt.ckpt" / "metrics.json").read_text())
    assert [row["epoch"] for row in metrics] == [1, 2]
    ckpt = torch.load(tmp_path / "model.pt.ckpt" / "epoch_2.pt", weights_only=False)
    assert ckpt["epoch"] == 2 and "model" in ckpt
    # The exported model reproduces the eager weights of the last epoch.
    from regrasp.model import GraspQualityNet

    eager = GraspQualityNet("small")
    eager.load_state_dict(ckpt["model"])
    eager.eval()
    x = torch.randn(2, 3, 48, 64)
    with torch.no_grad():
        torch.testing.assert_close(module(x, x), eager(x, x))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--objects", "no_such_object"], "unknown object"),
        (["--input-size", "4", "4"], "too small"),
        (["--pretrained", "/nonexistent/w.pth", "--backbone", "resnet18"], "not found"),
        (["--patience", "2", "--val-fraction", "0"], "needs a validation split"),
    ],
)
def test_train_bad_input_is_one_line_and_exit_2(fake_files, tmp_path, capsys, extra, message):
    data = fake_files("grasps", grasps_per_object=3)
    argv = ["--data", str(data), "--out", str(tmp_path / "m.pt"), "--epochs", "1", "--quiet"]
    assert run_main("regrasp train", main, argv + extra) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and err.startswith("regrasp train: error:")
    assert "Traceback" not in err


def test_missing_and_malformed_files_are_one_line(tmp_path, capsys):
    missing = tmp_path / "missing.mcap"
    assert run_main("regrasp train", main, ["--data", str(missing), "--out", "m.pt"]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and "not found" in err and err.count("\n") == 1
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not an mcap file")
    assert run_main("regrasp train", main, ["--data", str(junk), "--out", "m.pt"]) == 2
    err = capsys.readouterr().err
    assert str(junk) in err and err.count("\n") == 1


def test_wrong_schema_and_empty_dataset():
    data = synthetic_grasps(grasps_per_object=2)
    bad = dict(data, left=data["left"][:, :, :, :1])
    with pytest.raises(RegraspInputError, match="left images"):
        records_from_dict(bad, "bad.mcap")
    with pytest.raises(RegraspInputError, match="lacks field"):
        records_from_dict({k: v for k, v in data.items() if k != "label"}, "bad.mcap")
    with pytest.raises(RegraspInputError, match="labels"):
        records_from_dict(dict(data, label=data["label"] * np.nan), "bad.mcap")
    empty = records_from_dict(data, "e.mcap").select(np.zeros(4, dtype=bool))
    with pytest.raises(RegraspInputError, match="empty dataset"):
        GraspDataset(records=empty)


def test_package_reexports():
    assert regrasp.GraspDataset is GraspDataset
    assert callable(regrasp.read_grasps)


def test_real_mcap_reader_path(tmp_path, capsys):
    # An MCAP grasp log written by the Rust log writer (synthetic records, no physics), read back
    # through the binding: the whole train entry point on the real file format.
    path = tmp_path / "grasps.mcap"
    _native._write_synthetic_dataset(str(path), 12, objects=["mug", "bar"], seed=3)
    ds = GraspDataset([path])
    assert len(ds) == 12 and set(ds.objects) == {"mug", "bar"}
    assert sorted(ds.records.grasp_ids[ds.objects == "mug"].tolist()) == list(range(6))
    left, right, label, obj, gid = ds[0]
    assert left.shape == (3, 96, 128) and 0.0 <= float(label) <= 1.0
    out = tmp_path / "m.pt"
    argv = ["--data", str(path), "--out", str(out), "--epochs", "1", "--quiet",
            "--val-fraction", "0", "--input-size", "48", "64"]  # fmt: skip
    assert run_main("regrasp train", main, argv) == 0
    _, meta = load_torchscript(out)
    assert meta["training"]["data_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert meta["training"]["objects"] == ["bar", "mug"]
    # Objects filter: an unknown name lists the known ones.
    with pytest.raises(RegraspInputError, match="the data has bar, mug"):
        GraspDataset([path], objects=["cup"])


def test_collected_set_end_to_end_beats_majority(tmp_path, regrasp_binary):
    # 2 objects x 40 grasps from the simulated cell, `regrasp train` on them (which runs this
    # package), and the exported model's validation accuracy against the majority baseline.
    import subprocess
    import sys

    binary = regrasp_binary
    data = tmp_path / "collected.mcap"
    subprocess.run(
        [binary, "collect", "--objects", "dog_bone,elmers_glue", "--grasps-per-object", "40",
         "--seed", "7", "--out", str(data)],
        check=True, capture_output=True,
    )  # fmt: skip
    model = tmp_path / "model.pt"
    env = {**__import__("os").environ, "REGRASP_PYTHON": sys.executable}
    subprocess.run(
        [binary, "train", "--data", str(data), "--out", str(model), "--epochs", "3",
         "--input-size", "48", "64", "--batch-size", "16", "--lr", "0.003",
         "--val-fraction", "0.3", "--seed", "0", "--quiet"],
        check=True, capture_output=True, env=env,
    )  # fmt: skip
    _, meta = load_torchscript(model)
    m = meta["training"]["metrics"]
    assert m["val_grasps"] >= 15
    assert m["val_accuracy"] > m["val_majority_accuracy"] + 0.1, m
    # A bad file through the CLI: one line, exit 2.
    bad = subprocess.run(
        [binary, "train", "--data", str(tmp_path / "nope.mcap"), "--out", str(model)],
        capture_output=True, text=True, env=env,
    )  # fmt: skip
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "not found" in bad.stderr


@pytest.mark.parametrize("mode", ["none", "swap", "swap+flip"])
def test_augmentation_moves_whole_pairs_and_is_seeded(mode):
    from collections import Counter

    from regrasp.train import augment_batch

    left = torch.arange(64 * 3 * 4 * 5, dtype=torch.float32).reshape(64, 3, 4, 5)
    right = -left - 1.0

    def run(seed):
        g = torch.Generator()
        g.manual_seed(seed)
        return augment_batch(left, right, mode, g)

    out_left, out_right = run(3)
    seen = Counter()
    for i in range(64):
        variants = {
            "kept": (left[i], right[i]),
            "swapped": (right[i], left[i]),
            "flipped": (left[i].flip(2), right[i].flip(2)),
            "swapped+flipped": (right[i].flip(2), left[i].flip(2)),
        }
        found = [
            name
            for name, (want_left, want_right) in variants.items()
            if torch.equal(out_left[i], want_left) and torch.equal(out_right[i], want_right)
        ]
        assert len(found) == 1, f"grasp {i} is not one whole-pair variant"
        seen[found[0]] += 1
    if mode == "none":
        assert seen["kept"] == 64
    elif mode == "swap":
        assert set(seen) == {"kept", "swapped"} and min(seen.values()) > 10
    else:
        assert len(seen) == 4 and min(seen.values()) > 4
    again_left, again_right = run(3)
    assert torch.equal(out_left, again_left) and torch.equal(out_right, again_right)


def test_vertical_jitter_keeps_columns_and_moves_both_pads_alike():
    from regrasp.train import augment_batch

    g = torch.Generator()
    g.manual_seed(0)
    # A pattern along the columns only (an object's end at some u): kept exactly.
    columns = torch.arange(128.0).view(1, 1, 1, 128).expand(16, 3, 96, 128).contiguous()
    a, b = augment_batch(columns, columns.clone(), "swap+jitter", g)
    assert torch.allclose(a, columns, atol=1e-4) and torch.allclose(b, columns, atol=1e-4)
    # A horizontal stripe (a contact at some height): moved and stretched, the same way on both
    # pads of a grasp, differently across grasps, reproducibly under a seed.
    stripe = torch.zeros(16, 3, 96, 128)
    stripe[:, :, 40:56] = 1.0
    g.manual_seed(1)
    a, b = augment_batch(stripe, stripe.clone(), "swap+jitter", g)
    assert torch.allclose(a, b)
    rows = a[:, 0, :, 64]
    centre = (rows * torch.arange(96.0)).sum(1) / rows.sum(1)
    width = rows.sum(1)
    assert centre.std() > 2.0 and width.std() > 1.0
    assert torch.all((width > 16 / 1.25 - 0.5) & (width < 16 / 0.75 + 0.5))
    g.manual_seed(1)
    again, _ = augment_batch(stripe, stripe.clone(), "swap+jitter", g)
    assert torch.equal(a, again)


def test_unknown_augmentation_is_an_input_error():
    with pytest.raises(RegraspInputError, match="unknown augmentation"):
        TrainConfig(augment="rotate").check()


def test_object_balance_weights_equalise_each_objects_outcomes():
    from regrasp.train import object_balance_weights

    objects = np.array(["a"] * 10 + ["b"] * 4 + ["c"] * 3)
    labels = np.array([1.0] * 8 + [0.0] * 2 + [1.0, 0.0, 0.0, 0.0] + [1.0] * 3, np.float32)
    w = object_balance_weights(objects, labels)
    for obj, n in (("a", 10), ("b", 4)):
        mine = objects == obj
        assert w[mine & (labels > 0.5)].sum() == pytest.approx(n / 2)
        assert w[mine & (labels <= 0.5)].sum() == pytest.approx(n / 2)
    # One outcome only: nothing to balance.
    assert np.all(w[objects == "c"] == 1.0)
    # Each object keeps its total weight.
    assert w.sum() == pytest.approx(len(labels))


def test_balanced_training_runs_and_unknown_balance_is_an_error():
    records = records_from_dict(
        synthetic_grasps(objects=("bar_a", "bar_b"), grasps_per_object=16, seed=3), "synthetic"
    )
    config = TrainConfig(
        epochs=1, batch_size=8, val_fraction=0.0, progress=False, input_size_px=(48, 64),
        balance="objects",
    )  # fmt: skip
    result = fit(GraspDataset(records=records), None, config)
    assert len(result.history) == 1 and np.isfinite(result.history[0]["train_loss"])
    with pytest.raises(RegraspInputError, match="unknown balance"):
        TrainConfig(balance="classes").check()


def _with_regrasps(data, seed=0):
    """Synthetic grasps given executed regrasps: every other grasp moved by a lattice motion."""
    rng = np.random.default_rng(seed)
    n = len(data["label"])
    has = np.arange(n) % 2 == 0
    motion = np.zeros((n, 2))
    motion[:, 0] = rng.integers(-5, 6, n) * 0.006
    motion[has, 1] = 0.0
    data = dict(data)
    data["has_regrasp"] = has
    data["regrasp_motion_m"] = motion
    data["regrasp_label"] = np.where(has, rng.uniform(0, 1, n), 0.0)
    return data


def test_simulated_regrasps_are_exactly_the_planner_candidates():
    from regrasp.dataset import with_simulated_regrasps

    data = _with_regrasps(synthetic_grasps(grasps_per_object=6, seed=3))
    records = records_from_dict(data, "synthetic")
    out = with_simulated_regrasps(records)
    rows = np.flatnonzero(data["has_regrasp"])
    assert len(out) == len(records) + len(rows)
    assert np.array_equal(out.label[: len(records)], records.label)
    virtual = out.select(np.arange(len(records), len(out)))
    np.testing.assert_allclose(virtual.label, data["regrasp_label"][rows].astype(np.float32))
    assert np.array_equal(virtual.grasp_ids, records.grasp_ids[rows])
    assert np.array_equal(virtual.objects, records.objects[rows])
    assert not virtual.has_regrasp.any()
    # The simulated grasp, preprocessed as training does, is the planner's candidate input.
    ds = GraspDataset(records=virtual)
    left, right = ds.tensors(np.arange(len(rows)))
    for k, row in enumerate(rows):
        batch = _native.candidate_batch(
            data["left"][row], data["right"][row], data["regrasp_motion_m"][row : row + 1],
            background_left=data["left_background"][row],
            background_right=data["right_background"][row],
        )  # fmt: skip
        assert np.array_equal(batch[0, 0], left[k].numpy()), k
        assert np.array_equal(batch[0, 1], right[k].numpy()), k
    # A moved grasp looks different from its source (the shift is not a no-op).
    moved = np.flatnonzero(data["regrasp_motion_m"][rows, 0] != 0)
    assert len(moved) > 0
    assert not np.array_equal(virtual.left[moved[0]], records.left[rows[moved[0]]])


def test_regrasp_samples_need_data_with_regrasps(fake_files, tmp_path):
    from regrasp.train import training_view

    config = TrainConfig(regrasp_samples="simulated")
    plain = GraspDataset(records=records_from_dict(synthetic_grasps(grasps_per_object=4), "x.npz"))
    with pytest.raises(RegraspInputError, match="random-regrasp-mm"):
        training_view(plain, config)
    assert training_view(plain, TrainConfig()) is plain
    with pytest.raises(RegraspInputError, match="regrasp samples"):
        TrainConfig(regrasp_samples="executed").check()
    # Through the entry point: one line, exit 2.
    path = fake_files("plain", grasps_per_object=4)
    argv = ["--data", str(path), "--out", str(tmp_path / "m.pt"), "--regrasp-samples",
            "simulated", "--quiet"]  # fmt: skip
    assert run_main("regrasp train", main, argv) == 2


def test_exploration_collect_trains_on_its_simulated_regrasps(tmp_path, regrasp_binary):
    # `regrasp collect --random-regrasp-mm` on the real cell, then `regrasp train
    # --regrasp-samples simulated`: each grasp gives its own sample and its regrasp's.
    import subprocess
    import sys

    binary = regrasp_binary
    data = tmp_path / "explore.mcap"
    subprocess.run(
        [binary, "collect", "--objects", "dog_bone", "--grasps-per-object", "12",
         "--seed", "4", "--random-regrasp-mm", "12", "--out", str(data)],
        check=True, capture_output=True,
    )  # fmt: skip
    g = regrasp.read_grasps(data)
    assert g["has_regrasp"].all()
    steps = g["regrasp_motion_m"][:, 0] / 0.006
    assert np.allclose(steps, steps.round()) and np.abs(steps).max() <= 2 + 1e-9
    assert np.all(g["regrasp_motion_m"][:, 1] == 0.0)
    assert len(set(steps.round().tolist())) >= 3
    assert np.all((g["regrasp_label"] >= 0) & (g["regrasp_label"] <= 1))
    model = tmp_path / "model.pt"
    env = {**__import__("os").environ, "REGRASP_PYTHON": sys.executable}
    subprocess.run(
        [binary, "train", "--data", str(data), "--out", str(model), "--epochs", "1",
         "--input-size", "48", "64", "--val-fraction", "0", "--regrasp-samples", "simulated",
         "--quiet"],
        check=True, capture_output=True, env=env,
    )  # fmt: skip
    _, meta = load_torchscript(model)
    assert meta["training"]["metrics"]["train_grasps"] == 24
    assert meta["training"]["config"]["regrasp_samples"] == "simulated"


def test_training_records_the_cells_and_warns_on_mixed_physics(tmp_path, regrasp_binary):
    # Each grasp names its cell calibration; `train` lists each file's in the model's metadata
    # and warns (one line) when the files mix contact physics.
    import os
    import subprocess
    import sys

    from regrasp.dataset import CELL_NOT_RECORDED, physics_calibrations, read_records

    common = ["collect", "--objects", "metal_bar", "--grasps-per-object", "2", "--seed", "3"]
    files = {"default": [], "slippery": ["--gel-friction", "1.0"], "border": ["--border-noise-mm",
                                                                                "30"]}  # fmt: skip
    for name, extra in files.items():
        subprocess.run([regrasp_binary, *common, *extra, "--out", str(tmp_path / f"{name}.mcap")],
                       check=True, capture_output=True)  # fmt: skip
    cells = [json.loads(c) for c in regrasp.read_grasps(tmp_path / "slippery.mcap")["cell"]]
    assert [c["gel_friction"] for c in cells] == [1.0, 1.0]
    assert cells[0]["solver_iterations"] == 16 and cells[0]["coulomb_friction"] is False
    records = read_records([tmp_path / "default.mcap", tmp_path / "border.mcap"])
    assert len(physics_calibrations(records.cells)) == 1  # other noise, the same physics
    assert [json.loads(c).get("noise_border_spread_m") for counts in records.cells.values()
            for c in counts] == [0.02, 0.03]  # fmt: skip
    assert records.select(np.arange(1)).cells == records.cells
    env = {**os.environ, "REGRASP_PYTHON": sys.executable}

    def train(names: list[str]) -> tuple[dict, str]:
        model = tmp_path / f"{'_'.join(names)}.pt"
        out = subprocess.run(
            [regrasp_binary, "train", "--data", *[str(tmp_path / f"{n}.mcap") for n in names],
             "--out", str(model), "--epochs", "1", "--input-size", "48", "64",
             "--val-fraction", "0", "--quiet"],
            check=True, capture_output=True, text=True, env=env,
        )  # fmt: skip
        return load_torchscript(model)[1]["training"], out.stderr

    training, stderr = train(["default", "border"])
    assert "warning" not in stderr, stderr
    listed = training["cells"][str(tmp_path / "border.mcap")]
    assert listed == [{"cell": listed[0]["cell"], "grasps": 2}]
    assert listed[0]["cell"]["noise_border_spread_m"] == 0.03
    training, stderr = train(["default", "slippery"])
    warning = [line for line in stderr.splitlines() if "warning" in line]
    assert len(warning) == 1 and "mixes 2 contact calibrations" in warning[0], stderr
    assert "gel_friction 1.0" in warning[0] and "gel_friction 2.0" in warning[0]
    # A file that does not record its cell (written before 2026-12-17, or not by the simulator).
    old = tmp_path / "old.mcap"
    _native._write_synthetic_dataset(str(old), 3, seed=1)
    assert regrasp.read_grasps(old)["cell"] == [None, None, None]
    assert read_records([old]).cells == {str(old): {CELL_NOT_RECORDED: 3}}
    assert physics_calibrations(read_records([old]).cells) == []


def test_dense_exploration_collect_labels_every_candidate(tmp_path, regrasp_binary):
    # `regrasp collect --explore-every-motion` on the real cell: each grasp carries the outcome
    # of every non-zero motion of its grid, and training gets one simulated grasp per motion.
    import subprocess

    from regrasp.dataset import GraspRecords, read_records, with_simulated_regrasps

    binary = regrasp_binary
    dense, plain = tmp_path / "dense.mcap", tmp_path / "plain.mcap"
    common = ["--objects", "metal_bar", "--grasps-per-object", "3", "--seed", "3",
              "--random-regrasp-mm", "12", "--threads", "2"]  # fmt: skip
    subprocess.run([binary, "collect", *common, "--explore-every-motion", "--out", str(dense)],
                   check=True, capture_output=True)  # fmt: skip
    subprocess.run([binary, "collect", *common, "--out", str(plain)], check=True,
                   capture_output=True)  # fmt: skip
    g = regrasp.read_grasps(dense)
    assert g["explored_motion_m"].shape == (3, 4, 2)
    np.testing.assert_allclose(g["explored_motion_m"][0, :, 0], [-0.012, -0.006, 0.006, 0.012])
    assert np.all(g["explored_motion_m"][:, :, 1] == 0.0)
    assert np.all((g["explored_label"] >= 0) & (g["explored_label"] <= 1))
    # The executed regrasp is one of the explored motions, with the same outcome.
    for row in range(3):
        dy = g["regrasp_motion_m"][row, 0]
        if dy != 0.0:
            k = int(np.flatnonzero(np.isclose(g["explored_motion_m"][row, :, 0], dy))[0])
            assert g["explored_label"][row, k] == g["regrasp_label"][row]
    # Same grasps as the plain exploration run; that file has no explored fields.
    p = regrasp.read_grasps(plain)
    assert "explored_label" not in p
    assert np.array_equal(p["left"], g["left"]) and np.array_equal(p["label"], g["label"])
    records = read_records([dense])
    out = with_simulated_regrasps(records)
    zero = int(np.sum(g["regrasp_motion_m"][:, 0] == 0.0))
    assert len(out) == 3 + 3 * 4 + zero
    virtual = out.select(np.arange(3, len(out)))
    assert sorted(virtual.label.tolist()) == sorted(
        [float(np.float32(v)) for v in g["explored_label"].ravel()]
        + [float(np.float32(v)) for v in g["regrasp_label"][g["regrasp_motion_m"][:, 0] == 0]]
    )
    assert np.array_equal(np.bincount(out.pair_id[3:]), [4 + (dy == 0) for dy in
                                                         g["regrasp_motion_m"][:, 0]])  # fmt: skip
    # Joined with a file without exploration: padded with NaN, which adds no sample.
    both = GraspRecords.concatenate([read_records([plain]), records])
    assert both.explored_label is not None and np.isnan(both.explored_label[:3]).all()
    assert len(with_simulated_regrasps(both)) == len(out) + 3 + 3


def test_malformed_explored_fields_name_the_file():
    data = _with_regrasps(synthetic_grasps(grasps_per_object=4, seed=1))
    n = len(data["label"])
    data["explored_motion_m"] = np.zeros((n, 3, 2))
    data["explored_label"] = np.full((n, 3), 0.5)
    records_from_dict(data, "ok.mcap")
    data["explored_label"] = np.full((n, 3), 2.0)
    with pytest.raises(RegraspInputError, match="bad.mcap: explored labels"):
        records_from_dict(data, "bad.mcap")
    data["explored_label"] = np.full((n, 2), 0.5)
    with pytest.raises(RegraspInputError, match="bad.mcap: explored_label must be"):
        records_from_dict(data, "bad.mcap")


def test_malformed_regrasp_fields_name_the_file():
    data = _with_regrasps(synthetic_grasps(grasps_per_object=4, seed=1))
    data["regrasp_label"] = np.where(data["has_regrasp"], 1.5, 0.0)
    with pytest.raises(RegraspInputError, match="bad.mcap: regrasp labels"):
        records_from_dict(data, "bad.mcap")
    data = _with_regrasps(synthetic_grasps(grasps_per_object=4, seed=1))
    data["regrasp_motion_m"] = data["regrasp_motion_m"][:3]
    with pytest.raises(RegraspInputError, match="bad.mcap: regrasp fields"):
        records_from_dict(data, "bad.mcap")


def test_simulated_regrasps_are_paired_with_their_source_through_splits():
    from regrasp.dataset import GraspRecords, with_simulated_regrasps

    data = _with_regrasps(synthetic_grasps(grasps_per_object=6, seed=3))
    records = records_from_dict(data, "synthetic")
    assert records.pair_id is None and records.candidate_groups() == []
    out = with_simulated_regrasps(records)
    groups = out.candidate_groups()
    real = np.asarray([r for r, _ in groups])
    sim = np.concatenate([s for _, s in groups])
    assert all(len(s) == 1 for _, s in groups)
    assert np.array_equal(real, np.flatnonzero(data["has_regrasp"]))
    assert np.array_equal(sim, len(records) + np.arange(len(real)))
    np.testing.assert_allclose(out.label[sim], data["regrasp_label"][real].astype(np.float32))
    # A subset keeps the pairs whose two grasps it holds, and only those.
    keep = np.ones(len(out), dtype=bool)
    keep[sim[0]] = False
    sub = out.select(keep)
    g2 = sub.candidate_groups()
    assert len(g2) == len(real) - 1
    assert all(np.all(sub.grasp_ids[s] == sub.grasp_ids[r]) for r, s in g2)
    # Joined record sets keep their pairs apart.
    both = GraspRecords.concatenate([out, out])
    g3 = both.candidate_groups()
    assert len(g3) == 2 * len(real)
    assert len({int(both.pair_id[r]) for r, _ in g3}) == 2 * len(real)


def _with_dense_exploration(data, seed=0):
    """Synthetic grasps, every one explored along four non-zero lattice motions (as
    `collect --explore-every-motion` records them), its executed regrasp one of them."""
    data = _with_regrasps(data, seed)
    rng = np.random.default_rng(seed + 1)
    n = len(data["label"])
    grid = np.array([-0.012, -0.006, 0.006, 0.012])
    data["has_regrasp"] = np.ones(n, dtype=bool)
    data["explored_motion_m"] = np.zeros((n, 4, 2))
    data["explored_motion_m"][:, :, 0] = grid
    data["explored_label"] = rng.uniform(0, 1, (n, 4))
    pick = rng.integers(0, 4, n)
    data["regrasp_motion_m"] = data["explored_motion_m"][np.arange(n), pick]
    data["regrasp_label"] = data["explored_label"][np.arange(n), pick]
    return data


def test_candidate_groups_gather_each_grasp_with_its_explored_motions():
    from regrasp.dataset import GraspRecords, with_simulated_regrasps

    data = _with_dense_exploration(synthetic_grasps(grasps_per_object=5, seed=2))
    records = records_from_dict(data, "synthetic")
    assert records.candidate_groups() == []
    out = with_simulated_regrasps(records)
    groups = out.candidate_groups()
    assert [real for real, _ in groups] == list(range(len(records)))
    for real, sim in groups:
        assert len(sim) == 4 and np.all(out.grasp_ids[sim] == out.grasp_ids[real])
        assert np.isnan(out.simulated_motion_m[real]).all()
        # The executed regrasp comes first, then the other explored motions, each once.
        dy = out.simulated_motion_m[sim, 0]
        assert dy[0] == data["regrasp_motion_m"][real, 0] and np.all(
            out.simulated_motion_m[sim, 1] == 0
        )
        k = np.searchsorted(data["explored_motion_m"][real, :, 0], dy)
        np.testing.assert_allclose(data["explored_motion_m"][real, k, 0], dy)
        assert sorted(k.tolist()) == [0, 1, 2, 3]
        np.testing.assert_allclose(
            out.label[sim], data["explored_label"][real, k].astype(np.float32)
        )
    # Subsets and joined sets keep whole groups and the motions.
    sub = out.select(out.objects == "bar_b")
    assert len(sub.candidate_groups()) == 5
    both = GraspRecords.concatenate([out, sub])
    assert len(both.candidate_groups()) == len(records) + 5
    assert both.simulated_motion_m.shape == (len(both), 2)


def test_planner_choice_executes_the_argmax_candidate():
    from regrasp.dataset import with_simulated_regrasps
    from regrasp.train import planner_choice

    data = _with_dense_exploration(synthetic_grasps(grasps_per_object=6, seed=4))
    ds = GraspDataset(records=with_simulated_regrasps(records_from_dict(data, "synthetic")))
    labels = ds.labels
    groups = ds.records.candidate_groups()
    keep = np.mean([labels[real] > 0.5 for real, _ in groups])
    best = np.mean([max(labels[real], labels[sim].max()) > 0.5 for real, sim in groups])
    # Predicting the labels themselves picks the best candidate; a constant keeps every grasp.
    oracle = planner_choice(labels.astype(np.float32), ds)
    assert oracle is not None and oracle["planner_grasps"] == len(groups)
    assert oracle["planner_success"] == pytest.approx(best)
    assert oracle["hindsight_success"] == pytest.approx(best)
    assert oracle["keep_success"] == pytest.approx(keep)
    flat = planner_choice(np.zeros(len(ds), np.float32), ds)
    assert flat["planner_success"] == pytest.approx(keep) and flat["planner_moved"] == 0.0
    assert flat["planner_success_require_contact"] == pytest.approx(keep)
    # Preferring the most negative motion executes it: its explored label decides.
    prefer = -np.nan_to_num(ds.records.simulated_motion_m[:, 0], nan=0.0)
    first = planner_choice(prefer.astype(np.float32), ds)
    assert first["planner_moved"] == 1.0
    assert first["planner_success"] == pytest.approx(np.mean(data["explored_label"][:, 0] > 0.5))
    # The contact check (--require-contact): a candidate whose simulated imprint shows no
    # contact on a pad (here its image replaced by its background) is never chosen, however
    # well it scores; the plain argmax, the default, takes it. Every other candidate gets its
    # grasp's own imprints, which touch.
    records = ds.records
    for real, sim in groups:
        for row in sim:
            for name in ("left", "right", "left_background", "right_background"):
                getattr(records, name)[row] = getattr(records, name)[real]
        target = sim[np.argmin(records.simulated_motion_m[sim, 0])]
        assert records.simulated_motion_m[target, 0] == pytest.approx(-0.012)
        records.left[target] = records.left_background[target]
        labels[target] = 1.0 if labels[real] <= 0.5 else 0.0
    checked = planner_choice(prefer.astype(np.float32), ds)
    assert checked["planner_success"] == pytest.approx(
        np.mean([labels[real] <= 0.5 for real, _ in groups])
    )
    second = [sim[np.argsort(records.simulated_motion_m[sim, 0])[1]] for _, sim in groups]
    assert checked["planner_success_require_contact"] == pytest.approx(
        np.mean(labels[second] > 0.5)
    )
    assert checked["planner_moved"] == 1.0
    # Sparse exploration (one regrasp per grasp) is no candidate line: nothing to report.
    sparse = _with_regrasps(synthetic_grasps(grasps_per_object=6, seed=4))
    sparse_ds = GraspDataset(records=with_simulated_regrasps(records_from_dict(sparse, "s")))
    assert planner_choice(np.zeros(len(sparse_ds), np.float32), sparse_ds) is None


def test_ranking_loss_trains_and_needs_pairs():
    from regrasp.dataset import with_simulated_regrasps
    from regrasp.train import GroupBatches, ranking_loss

    data = _with_dense_exploration(synthetic_grasps(grasps_per_object=8, seed=5))
    ds = GraspDataset(records=with_simulated_regrasps(records_from_dict(data, "synthetic")))
    groups = GroupBatches(ds, 12, seed=0)
    assert len(groups) == len(data["label"])
    batch = next(groups.forever())
    left, right, group, label = batch
    # Whole groups of five rows (the grasp and its four motions), as many as fit in 12 rows.
    assert left.shape[0] == right.shape[0] == 10 and group.tolist() == [0] * 5 + [1] * 5
    # The loss is the Bradley-Terry BCE of the logit differences: a model whose score ignores
    # its input gives log 2 whatever the targets.
    from regrasp.model import GraspQualityNet

    torch.manual_seed(0)
    model = GraspQualityNet("small").eval()
    with torch.no_grad():
        for p in model.parameters():
            p.zero_()
    loss = ranking_loss(model, batch, "swap", torch.Generator().manual_seed(0))
    assert abs(float(loss.detach()) - np.log(2.0)) < 1e-6
    # One draw of the augmentation per group: candidates with the same images keep the same
    # logit (their pads swap together), so the loss is that of equal logits exactly.
    same_input = (
        left[:1].expand_as(left).clone(),
        right[:1].expand_as(right).clone(),
        group,
        label,
    )
    i, j = torch.triu_indices(5, 5, 1)
    target = torch.cat(
        [0.5 + 0.5 * (label[g][i] - label[g][j]) for g in (slice(0, 5), slice(5, 10))]
    )
    equal = torch.nn.functional.binary_cross_entropy_with_logits(
        torch.zeros(len(target)), target.clamp(0, 1)
    )
    torch.manual_seed(0)
    live = GraspQualityNet("small").eval()
    with torch.no_grad():  # a head that tells the pads apart: a swap flips the logit's sign
        k = live.feature_channels
        live.head.weight[0, :k], live.head.weight[0, k:] = 10.0, -10.0
    for seed in range(4):
        with torch.no_grad():
            value = ranking_loss(live, same_input, "swap", torch.Generator().manual_seed(seed))
        assert float(value) == pytest.approx(float(equal), abs=1e-6)
    config = TrainConfig(
        epochs=1, batch_size=8, seed=0, progress=False, input_size_px=(48, 64),
        regrasp_samples="simulated", pair_weight=1.0,
    )  # fmt: skip
    result = fit(ds, None, config)
    assert np.isfinite(result.history[0]["train_loss"])
    # With a densely explored validation set each epoch reports the planner proxy.
    validated = fit(ds, ds, config)
    assert 0.0 <= validated.history[0]["val_planner_success"] <= 1.0
    # Same seed, same run; the ranking term changes the run.
    again = fit(ds, None, config)
    assert result.history[0]["train_loss"] == again.history[0]["train_loss"]
    plain = fit(ds, None, TrainConfig(**{**config.__dict__, "pair_weight": 0.0}))
    assert plain.history[0]["train_loss"] != result.history[0]["train_loss"]
    # Impossible settings are input errors.
    with pytest.raises(RegraspInputError, match="needs --regrasp-samples simulated"):
        TrainConfig(pair_weight=1.0).check()
    with pytest.raises(RegraspInputError, match="pair weight"):
        TrainConfig(pair_weight=float("nan"), regrasp_samples="simulated").check()
    no_pairs = GraspDataset(records=records_from_dict(synthetic_grasps(grasps_per_object=4), "x"))
    with pytest.raises(RegraspInputError, match="no \\(grasp, simulated regrasp\\) pair"):
        fit(no_pairs, None, config)


def test_offset_targets_are_real_grasps_magnitudes_and_nan_elsewhere():
    from regrasp.dataset import with_simulated_regrasps
    from regrasp.train import OFFSET_SCALE_M, offset_targets

    data = _with_regrasps(synthetic_grasps(grasps_per_object=6, seed=2))
    records = records_from_dict(data, "synthetic")
    target = offset_targets(records)
    np.testing.assert_allclose(target, np.abs(data["noise_offset_m"]) / OFFSET_SCALE_M, rtol=1e-6)
    both = with_simulated_regrasps(records)
    target = offset_targets(both)
    real = np.isnan(both.simulated_motion_m).all(axis=1)
    assert (~real).any() and np.isnan(target[~real]).all()
    expected = np.abs(both.offset_m[real]) / OFFSET_SCALE_M
    np.testing.assert_allclose(target[real], expected, rtol=1e-6)
    no_offset = dataclasses.replace(records, offset_m=None)
    assert np.isnan(offset_targets(no_offset)).all()


def test_offset_loss_trains_changes_the_weights_and_keeps_the_exported_shape():
    train, _ = _sets(12, 2)
    config = TrainConfig(
        epochs=2, batch_size=8, seed=0, progress=False, input_size_px=(48, 64), val_fraction=0.0
    )
    plain = fit(train, None, config)
    aux = fit(train, None, TrainConfig(**{**config.__dict__, "offset_weight": 1.0}))
    # Same seed, same batches: only the auxiliary term differs, and it reaches the backbone.
    assert aux.history[-1]["train_loss"] != plain.history[-1]["train_loss"]
    a, b = (r.model.state_dict()["head.weight"] for r in (plain, aux))
    assert not torch.equal(a, b)
    # The exported model is the plain architecture: no offset layer in its parameters.
    assert set(aux.model.state_dict()) == set(plain.model.state_dict())
    with pytest.raises(RegraspInputError, match="offset weight"):
        TrainConfig(offset_weight=float("nan")).check()
    no_offset = GraspDataset(records=dataclasses.replace(train.records, offset_m=None))
    with pytest.raises(RegraspInputError, match="no noise offset"):
        fit(no_offset, None, TrainConfig(**{**config.__dict__, "offset_weight": 1.0}))


def test_init_from_starts_from_an_exported_model_and_names_a_bad_one(tmp_path):
    from regrasp.export import build_metadata, export_torchscript
    from regrasp.model import GraspQualityNet

    train, _ = _sets(8, 2)
    config = TrainConfig(
        epochs=1, batch_size=8, seed=0, progress=False, input_size_px=(48, 64), val_fraction=0.0
    )
    first = fit(train, None, config)
    path = export_torchscript(
        first.model, tmp_path / "first.pt", build_metadata(first.model, first.preprocess, {})
    )
    # A vanishing learning rate: the fine-tuned weights are the exported ones.
    tuned = fit(
        train, None, TrainConfig(**{**config.__dict__, "lr": 1e-12, "init_from": str(path)})
    )
    for name, value in first.model.state_dict().items():
        if "running" not in name and "num_batches" not in name:
            torch.testing.assert_close(tuned.model.state_dict()[name], value, rtol=0, atol=1e-8)
    fresh = fit(train, None, TrainConfig(**{**config.__dict__, "lr": 1e-12}))
    assert not torch.equal(
        fresh.model.state_dict()["head.weight"], first.model.state_dict()["head.weight"]
    )
    other = GraspQualityNet("small_coord")
    other_path = export_torchscript(
        other, tmp_path / "coord.pt", build_metadata(other, first.preprocess, {})
    )
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a model")
    for bad, message in (
        (other_path, "backbone 'small_coord'"),
        (junk, "not a TorchScript model"),
        (tmp_path / "absent.pt", "not found"),
    ):
        with pytest.raises(RegraspInputError, match=message) as err:
            fit(train, None, TrainConfig(**{**config.__dict__, "init_from": str(bad)}))
        assert str(bad) in str(err.value)
    with pytest.raises(RegraspInputError, match="give one"):
        TrainConfig(init_from=str(path), pretrained="w.pth").check()
