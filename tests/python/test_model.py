"""GraspQualityNet: shapes, dtypes, the exact CAM identity, pretrained weights, export."""

import json

import numpy as np
import pytest
import torch
import torchvision

from regrasp._cli import RegraspInputError
from regrasp.dataset import PreprocessParams
from regrasp.export import build_metadata, export_torchscript, load_torchscript, preprocess_of
from regrasp.model import GraspQualityNet, count_parameters


def _batch(n, h=96, w=128, seed=0):
    g = torch.Generator().manual_seed(seed)
    return torch.randn(n, 3, h, w, generator=g), torch.randn(n, 3, h, w, generator=g)


@pytest.mark.parametrize(
    ("backbone", "size", "channels"),
    [
        ("small", (96, 128), 64),
        ("small_coord", (96, 128), 64),
        ("resnet18", (64, 64), 512),
        ("resnet50", (64, 64), 2048),
    ],
)
def test_shapes_and_range(backbone, size, channels):
    torch.manual_seed(0)
    net = GraspQualityNet(backbone).eval()
    left, right = _batch(3, *size)
    with torch.no_grad():
        q = net(left, right)
        f = net.features(left)
    assert q.shape == (3,) and q.dtype == torch.float32
    assert torch.all((q >= 0) & (q <= 1))
    assert f.shape[:2] == (3, channels)
    assert net.head.in_features == 2 * channels


def test_input_size_is_configurable():
    net = GraspQualityNet("small").eval()
    for h, w in [(96, 128), (48, 64), (224, 224)]:
        with torch.no_grad():
            assert net(*_batch(2, h, w)).shape == (2,)


def test_cam_mean_plus_bias_is_the_logit():
    # With GAP + one dense layer the CAMs are exact: their spatial means sum (plus bias) to the
    # logit of the grasp.
    torch.manual_seed(1)
    net = GraspQualityNet("small").eval()
    left, right = _batch(4, seed=3)
    with torch.no_grad():
        cam_l, cam_r = net.cam(left, right)
        logits = net.logits(left, right)
    assert cam_l.shape == (4, 6, 8) and cam_r.shape == (4, 6, 8)
    rebuilt = cam_l.mean(dim=(1, 2)) + cam_r.mean(dim=(1, 2)) + net.head.bias
    torch.testing.assert_close(rebuilt, logits, rtol=1e-4, atol=1e-5)


def test_backbone_is_shared_between_pads():
    net = GraspQualityNet("small")
    # One backbone: the parameter count is that of one trunk plus the 2K+1 head.
    trunk = count_parameters(net.backbone)
    assert count_parameters(net) == trunk + 2 * net.feature_channels + 1


def test_seed_gives_same_initialisation():
    torch.manual_seed(7)
    a = GraspQualityNet("small")
    torch.manual_seed(7)
    b = GraspQualityNet("small")
    for (ka, va), (kb, vb) in zip(a.state_dict().items(), b.state_dict().items(), strict=True):
        assert ka == kb and torch.equal(va, vb)


def test_pretrained_loads_a_local_torchvision_state_dict(tmp_path):
    torch.manual_seed(3)
    reference = torchvision.models.resnet18(weights=None)
    path = tmp_path / "resnet18_imagenet.pth"
    torch.save(reference.state_dict(), path)
    net = GraspQualityNet("resnet18", pretrained=path)
    ref = reference.state_dict()
    for key, value in net.backbone.state_dict().items():
        assert torch.equal(value, ref[key]), key
    assert not any(k.startswith("fc.") for k in net.backbone.state_dict())


def test_pretrained_errors(tmp_path):
    with pytest.raises(RegraspInputError, match="not found"):
        GraspQualityNet("resnet18", pretrained=tmp_path / "missing.pth")
    broken = tmp_path / "partial.pth"
    state = torchvision.models.resnet18(weights=None).state_dict()
    del state["layer4.1.bn2.weight"]
    torch.save(state, broken)
    with pytest.raises(RegraspInputError, match="does not fit"):
        GraspQualityNet("resnet18", pretrained=broken)
    wrong = tmp_path / "resnet50.pth"
    torch.save(torchvision.models.resnet50(weights=None).state_dict(), wrong)
    with pytest.raises(RegraspInputError, match="does not fit"):
        GraspQualityNet("resnet18", pretrained=wrong)
    garbage = tmp_path / "garbage.pth"
    garbage.write_bytes(b"not a torch file")
    with pytest.raises(RegraspInputError, match="cannot read"):
        GraspQualityNet("resnet18", pretrained=garbage)
    with pytest.raises(RegraspInputError, match="resnet"):
        GraspQualityNet("small", pretrained=wrong)
    with pytest.raises(RegraspInputError, match="unknown backbone"):
        GraspQualityNet("vgg16")


def test_export_round_trip(tmp_path):
    torch.manual_seed(2)
    net = GraspQualityNet("small").eval()
    prep = PreprocessParams(input_hw=(96, 128), mean=(0.1, 0.2, 0.3), std=(0.5, 0.6, 0.7))
    meta = build_metadata(net, prep, {"seed": 2, "epochs": 0})
    path = export_torchscript(net, tmp_path / "m.pt", meta)

    # Plain torch.jit.load, as the planner does.
    extra = {"metadata.json": ""}
    scripted = torch.jit.load(str(path), _extra_files=extra)
    loaded_meta = json.loads(extra["metadata.json"])
    assert loaded_meta["preprocess"] == {
        "input_hw": [96, 128],
        "mean": [0.1, 0.2, 0.3],
        "std": [0.5, 0.6, 0.7],
        "background": "subtract",
        "mirror_width_px": 15,
    }
    assert loaded_meta["input_shape"] == [3, 96, 128]
    assert loaded_meta["backbone"] == "small"
    assert preprocess_of(loaded_meta) == prep

    left, right = _batch(5, seed=9)
    with torch.no_grad():
        torch.testing.assert_close(scripted(left, right), net(left, right))
        joined = scripted.embedding(left, right)
        assert joined.shape == (5, 2 * net.feature_channels)
        torch.testing.assert_close(joined, net.embedding(left, right))
        torch.testing.assert_close(net.head(joined).squeeze(1), scripted.logits(left, right))
        sl, sr = scripted.cam(left, right)
        el, er = net.cam(left, right)
        torch.testing.assert_close(sl, el)
        torch.testing.assert_close(sr, er)
        torch.testing.assert_close(scripted.features(left), net.features(left))
    module, meta2 = load_torchscript(path)
    assert meta2 == loaded_meta


def test_load_torchscript_errors(tmp_path):
    with pytest.raises(RegraspInputError, match="not found"):
        load_torchscript(tmp_path / "nope.pt")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"\x00" * 64)
    with pytest.raises(RegraspInputError, match="not a TorchScript model"):
        load_torchscript(bad)
    # TorchScript without metadata.
    plain = tmp_path / "plain.pt"
    torch.jit.script(GraspQualityNet("small").eval()).save(str(plain))
    with pytest.raises(RegraspInputError, match="no metadata"):
        load_torchscript(plain)


def test_preprocess_params_validate():
    with pytest.raises(RegraspInputError):
        PreprocessParams(std=(1.0, 0.0, 1.0))
    with pytest.raises(RegraspInputError):
        PreprocessParams(mean=(float("nan"), 0.0, 0.0))
    with pytest.raises(RegraspInputError):
        PreprocessParams(background="maybe")
    with pytest.raises(RegraspInputError):
        PreprocessParams.from_json({"input_hw": [96]})
    assert np.isclose(PreprocessParams().with_stats([1, 2, 3], [4, 5, 6]).std[2], 6.0)


def test_coordinate_channels_reach_the_first_convolution(tmp_path):
    # small_coord appends the pixel's column and row (in [-1, 1]) to the image, so features can
    # tell where on the pad a contact is. Its TorchScript export reproduces it.
    torch.manual_seed(4)
    net = GraspQualityNet("small_coord").eval()
    first = net.backbone.body[0]
    assert first.in_channels == 5
    seen = {}
    hook = first.register_forward_hook(lambda _m, args, _out: seen.update(x=args[0]))
    a, b = _batch(2, 48, 64, seed=5)
    with torch.no_grad():
        net.features(a)
    hook.remove()
    x = seen["x"]
    assert x.shape == (2, 5, 48, 64)
    torch.testing.assert_close(x[:, :3], a)
    torch.testing.assert_close(x[0, 3, 0], torch.linspace(-1, 1, 64))
    torch.testing.assert_close(x[0, 4, :, 0], torch.linspace(-1, 1, 48))
    prep = PreprocessParams(input_hw=(48, 64))
    path = export_torchscript(net, tmp_path / "c.pt", build_metadata(net, prep, {"seed": 4}))
    scripted = torch.jit.load(str(path))
    with torch.no_grad():
        torch.testing.assert_close(scripted(a, b), net(a, b))
