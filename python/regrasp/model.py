"""The tactile grasp-quality network (the paper's Fig. 3).

Both imprints (left and right pad) go through **one shared backbone** cut at global average
pooling; the two feature vectors are concatenated and one dense layer with a sigmoid gives the grasp
quality in [0, 1]::

    left  ─► backbone ─► GAP ─┐
                              ├─ concat ─► dense(2K → 1) ─► sigmoid ─► quality
    right ─► backbone ─► GAP ─┘

Because the head is GAP + one dense layer, class-activation maps are exact: the CAM of one imprint
is ``Σ_k w_k · feature_k`` with ``w`` that imprint's half of the dense weights (see
:mod:`regrasp.cam`). :meth:`GraspQualityNet.features` (exported into the TorchScript file too)
returns the pre-pooling feature maps for that.

Backbones: ``"small"`` (a few conv-bn-relu blocks sized for CPU training; the default),
``"small_coord"`` (the same with two pixel-coordinate input channels, see :class:`SmallCnn`),
``"resnet18"`` and ``"resnet50"`` (the paper's), from torchvision with ``weights=None``. ImageNet
weights are loaded only from a local file (``pretrained=PATH``); nothing is ever downloaded.

Example::

    >>> import torch
    >>> from regrasp.model import GraspQualityNet
    >>> net = GraspQualityNet("small").eval()
    >>> left = right = torch.zeros(2, 3, 96, 128)
    >>> net(left, right).shape
    torch.Size([2])
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import Tensor, nn

from regrasp.errors import RegraspInputError

#: Backbone names accepted by :class:`GraspQualityNet`.
BACKBONES: tuple[str, ...] = ("small", "small_coord", "resnet18", "resnet50")

#: Channel widths of the small CNN's blocks (each block halves the resolution).
SMALL_CNN_WIDTHS: tuple[int, ...] = (16, 32, 64, 64)


class SmallCnn(nn.Module):
    """A CPU-sized backbone: conv(5×5, stride 2)-bn-relu, then 3×3 stride-2 conv-bn-relu blocks,
    no pooling at the end (the caller pools). At 96×128 input the feature map is 6×8×64.

    With ``coordinates`` ("small_coord"), two constant channels holding each pixel's column and
    row in [-1, 1] are appended to the image before the first convolution (CoordConv), so that
    features can encode *where* on the pad something is: after global average pooling a plain
    small CNN only knows *what* it saw, while whether an object's end sits at the pad's centre or
    at its border is what tells a good regrasp from a bad one."""

    def __init__(
        self,
        widths: tuple[int, ...] = SMALL_CNN_WIDTHS,
        in_channels: int = 3,
        coordinates: bool = False,
    ) -> None:
        super().__init__()
        self.coordinates = coordinates
        layers: list[nn.Module] = []
        channels = in_channels + (2 if coordinates else 0)
        for index, width in enumerate(widths):
            kernel = 5 if index == 0 else 3
            layers += [
                nn.Conv2d(channels, width, kernel, stride=2, padding=kernel // 2, bias=False),
                nn.BatchNorm2d(width),
                nn.ReLU(inplace=True),
            ]
            channels = width
        self.body = nn.Sequential(*layers)
        self.out_channels = channels

    def forward(self, x: Tensor) -> Tensor:
        """N×C×H×W images → N×K×h×w feature maps."""
        if self.coordinates:
            n, _, h, w = x.shape
            cols = torch.linspace(-1.0, 1.0, w, dtype=x.dtype, device=x.device)
            rows = torch.linspace(-1.0, 1.0, h, dtype=x.dtype, device=x.device)
            x = torch.cat(
                [
                    x,
                    cols.view(1, 1, 1, w).expand(n, 1, h, w),
                    rows.view(1, 1, h, 1).expand(n, 1, h, w),
                ],
                dim=1,
            )
        # channels-last runs the small convolutions (and their backward) faster on the CPU
        return self.body(x.contiguous(memory_format=torch.channels_last))


class ResNetTrunk(nn.Module):
    """A torchvision ResNet without its average pool and fc: N×3×H×W → N×K×h×w. The parameter
    names are torchvision's (``conv1.weight``, ``layer1.0.bn1.weight``, ...), so a torchvision
    state dict minus ``fc.*`` loads into it strictly."""

    def __init__(self, name: str) -> None:
        super().__init__()
        import torchvision

        if name == "resnet18":
            net = torchvision.models.resnet18(weights=None)
        elif name == "resnet50":
            net = torchvision.models.resnet50(weights=None)
        else:
            raise RegraspInputError(f"unknown ResNet {name!r}")
        self.conv1 = net.conv1
        self.bn1 = net.bn1
        self.relu = net.relu
        self.maxpool = net.maxpool
        self.layer1 = net.layer1
        self.layer2 = net.layer2
        self.layer3 = net.layer3
        self.layer4 = net.layer4
        self.out_channels = int(net.fc.in_features)

    def forward(self, x: Tensor) -> Tensor:
        """N×3×H×W images → N×K×h×w feature maps (before global average pooling)."""
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        return self.layer4(self.layer3(self.layer2(self.layer1(x))))


def make_backbone(name: str) -> nn.Module:
    """The backbone called ``name`` (one of :data:`BACKBONES`), randomly initialised. It has an
    ``out_channels`` attribute and maps N×3×H×W to N×K×h×w."""
    if name == "small":
        return SmallCnn()
    if name == "small_coord":
        return SmallCnn(coordinates=True)
    if name in ("resnet18", "resnet50"):
        return ResNetTrunk(name)
    raise RegraspInputError(f"unknown backbone {name!r}; expected one of {', '.join(BACKBONES)}")


def load_pretrained_backbone(backbone: nn.Module, path: str | Path) -> None:
    """Loads a local torchvision ResNet state dict (e.g. ImageNet weights saved with
    ``torch.save(resnet.state_dict(), path)``) into ``backbone``: the ``fc.*`` keys are dropped, all
    other keys must match exactly (strict load). Raises :class:`RegraspInputError` naming the file
    when it is missing, unreadable or does not fit."""
    path = Path(path)
    if not isinstance(backbone, ResNetTrunk):
        raise RegraspInputError(f"{path}: pretrained weights need a resnet backbone")
    if not path.is_file():
        raise RegraspInputError(f"{path}: pretrained weights file not found")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds on a bad file
        raise RegraspInputError(f"{path}: cannot read a state dict: {err}") from None
    if isinstance(state, dict) and "state_dict" in state and isinstance(state["state_dict"], dict):
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise RegraspInputError(f"{path}: expected a state dict, found {type(state).__name__}")
    trunk_state = {k: v for k, v in state.items() if not k.startswith("fc.")}
    try:
        backbone.load_state_dict(trunk_state, strict=True)
    except RuntimeError as err:
        raise RegraspInputError(
            f"{path}: state dict does not fit the backbone: {' '.join(str(err).split())}"
        ) from None


class GraspQualityNet(nn.Module):
    """Shared backbone over both imprints → GAP → concat → dense → sigmoid.

    Args:
        backbone: one of :data:`BACKBONES`.
        pretrained: optional path of a local torchvision ResNet state dict (ImageNet weights).

    ``forward(left, right)`` takes two N×3×H×W float tensors (preprocessed, see
    :mod:`regrasp.dataset`) and returns N qualities in [0, 1]. Any input size the backbone can
    reduce works (paper: 224×224; default here the sensor's 96×128).
    """

    def __init__(self, backbone: str = "small", pretrained: str | Path | None = None) -> None:
        super().__init__()
        self.backbone_name = backbone
        self.backbone = make_backbone(backbone)
        if pretrained is not None:
            load_pretrained_backbone(self.backbone, pretrained)
        channels = int(self.backbone.out_channels)
        self.feature_channels = channels
        self.head = nn.Linear(2 * channels, 1)

    @torch.jit.export
    def features(self, x: Tensor) -> Tensor:
        """One imprint batch N×3×H×W → the backbone's N×K×h×w feature maps (before pooling)."""
        return self.backbone(x)

    @torch.jit.export
    def embedding(self, left: Tensor, right: Tensor) -> Tensor:
        """The joined features N×2K the dense layer reads: both imprints through the shared
        backbone, globally average-pooled, left then right."""
        n = left.shape[0]
        both = self.backbone(torch.cat([left, right], dim=0))
        pooled = both.mean(dim=(2, 3))
        return torch.cat([pooled[:n], pooled[n:]], dim=1)

    @torch.jit.export
    def logits(self, left: Tensor, right: Tensor) -> Tensor:
        """The pre-sigmoid grasp score, N values."""
        return self.head(self.embedding(left, right)).squeeze(1)

    def forward(self, left: Tensor, right: Tensor) -> Tensor:
        """Grasp quality in [0, 1] for N grasps: ``left``, ``right`` are N×3×H×W float tensors."""
        return torch.sigmoid(self.logits(left, right))

    @torch.jit.export
    def cam(self, left: Tensor, right: Tensor) -> tuple[Tensor, Tensor]:
        """Class-activation maps N×h×w for the left and right imprints: ``Σ_k w_k·feature_k`` with
        the dense layer's weights split into their left and right halves (bias not included)."""
        k = self.feature_channels
        weight = self.head.weight[0]
        cam_left = torch.einsum("nkhw,k->nhw", self.backbone(left), weight[:k])
        cam_right = torch.einsum("nkhw,k->nhw", self.backbone(right), weight[k:])
        return cam_left, cam_right


def count_parameters(model: nn.Module) -> int:
    """Number of trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
