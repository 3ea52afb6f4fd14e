"""The SSD network: a small backbone, multiscale feature maps and 3x3 convolution predictors.

Liu et al.'s SSD (paper B, Sec. II-A, Fig. 1) on a backbone small enough to train on a CPU, in
place of the paper's VGG-16: a 4x4 convolution of stride 4 (a "patchify" stem: no layer runs at
half resolution, where a 3x3 stride-2 stem spent 40 % of a training step), then four stages of
3x3 convolutions with batch normalisation and ReLU (``block="dense"``, the default), the first of
each of stride 2, ending in the feature maps of strides 8, 16, 32 and 64. ``block="separable"``
uses MobileNet's depthwise-separable blocks instead (a 3x3 depthwise and a 1x1 pointwise
convolution); on this CPU they ran 4-7 GMAC/s against 19-23 for plain 3x3 convolutions in
training, so the plain network has 3x the parameters for ~1.5x the time per step and fit the
training images much better. On each feature map, two 3x3 convolutions (paper B's
"3x3xp convolution kernel") predict, for each of the map's ``K`` default boxes per cell, the
``C + 1`` class scores (index 0 background, then :data:`~clutterbt.skills.clear_then_grasp.types.CLASSES`)
and the 4 offsets (:func:`~.boxes.encode`): ``(C + 5) K`` outputs per cell.

Input: float32 (B, 3, H, W), RGB, :func:`normalise`-d from uint8 pixels; any ``H``, ``W`` (the
network is fully convolutional; an input is padded on the right and bottom to a multiple of 4
first, so each map of stride ``s`` has ``ceil(n / s)`` cells, as :func:`~.boxes.feature_map_size`
says; the default boxes follow the input's size, :func:`~.boxes.default_boxes`). The detector's
input is :attr:`SSDConfig.input_size`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import torch
import torch.nn.functional as F  # noqa: N812 - torch's own convention
from torch import Tensor, nn

from ..types import CLASSES
from .boxes import FeatureMapSpec, boxes_per_cell, default_boxes

__all__ = ["DEFAULT_SPECS", "SSD", "SSDConfig", "fold_batch_norm", "normalise"]

DEFAULT_SPECS: tuple[FeatureMapSpec, ...] = (
    FeatureMapSpec(stride=8, scale=16.0, next_scale=30.0, aspect_ratios=(2.0,)),
    FeatureMapSpec(stride=16, scale=30.0, next_scale=56.0, aspect_ratios=(2.0, 3.0)),
    FeatureMapSpec(stride=32, scale=56.0, next_scale=100.0, aspect_ratios=(2.0, 3.0)),
    FeatureMapSpec(stride=64, scale=100.0, next_scale=160.0, aspect_ratios=(2.0, 3.0)),
)
"""Default boxes for the 512 x 288 input (objects 16-110 px there, 30-200 px in the 960 x 540 frame):
squares of 16 to 160 px, and boxes of aspect ratio 2 and 1/2 (all maps) and 3 and 1/3 (all but the
finest: a lying bottle or banana)."""

PIXEL_MEAN = 127.5
PIXEL_STD = 64.0


def normalise(images: Tensor) -> Tensor:
    """uint8 (B, H, W, 3) RGB pixels -> float32 (B, 3, H, W) network input, ``(x - 127.5) / 64``."""
    return (images.permute(0, 3, 1, 2).to(torch.float32) - PIXEL_MEAN) / PIXEL_STD


@dataclass(frozen=True)
class SSDConfig:
    """The network's shape (saved with its weights).

    Attributes:
        input_size: ``(width, height)`` of the detector's input, pixels (the 960 x 540 frame scaled by 8/15).
        widths: channels at strides 4 (the stem's), 8, 16 and 32 (the stride-64 stage has ``widths[-1]``).
        depths: blocks of stride 1 after the stem (stride 4) and after each stage's downsampling
            block (strides 8, 16, 32).
        specs: the default boxes of the four feature maps (strides 8, 16, 32, 64).
        num_classes: object classes, background excluded.
        block: ``dense`` (3x3 convolution, BN, ReLU) or ``separable`` (MobileNet's block).
    """

    input_size: tuple[int, int] = (512, 288)
    widths: tuple[int, int, int, int] = (32, 64, 96, 128)
    depths: tuple[int, int, int, int] = (0, 1, 1, 1)
    specs: tuple[FeatureMapSpec, ...] = field(default=DEFAULT_SPECS)
    num_classes: int = len(CLASSES)
    block: Literal["dense", "separable"] = "dense"

    def __post_init__(self) -> None:
        if self.block not in ("dense", "separable"):
            raise ValueError(f"block must be 'dense' or 'separable', got {self.block!r}")

    def as_dict(self) -> dict[str, Any]:
        """JSON-able form (what a weights file stores)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SSDConfig:
        """Inverse of :meth:`as_dict`."""
        specs = tuple(FeatureMapSpec(int(s["stride"]), float(s["scale"]), float(s["next_scale"]), tuple(s["aspect_ratios"])) for s in data["specs"])
        return cls(
            input_size=(int(data["input_size"][0]), int(data["input_size"][1])),
            widths=tuple(int(w) for w in data["widths"]),  # type: ignore[arg-type]
            depths=tuple(int(d) for d in data["depths"]),  # type: ignore[arg-type]
            specs=specs,
            num_classes=int(data["num_classes"]),
            block=data["block"],
        )


STEM = 4
"""The stem's kernel and stride: 4 x 4 patches."""


def _patchify(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, STEM, STEM, 0, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


def _separable(cin: int, cout: int, stride: int) -> nn.Sequential:
    """MobileNet's block: 3x3 depthwise (stride ``stride``) and 1x1 pointwise convolutions, each with BN and ReLU."""
    return nn.Sequential(
        nn.Conv2d(cin, cin, 3, stride, 1, groups=cin, bias=False),
        nn.BatchNorm2d(cin),
        nn.ReLU(inplace=True),
        nn.Conv2d(cin, cout, 1, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


def _dense(cin: int, cout: int, stride: int) -> nn.Sequential:
    """A 3x3 convolution (stride ``stride``) with BN and ReLU."""
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


def _stage(cin: int, cout: int, depth: int, block: str) -> nn.Sequential:
    make = _dense if block == "dense" else _separable
    return nn.Sequential(make(cin, cout, 2), *(make(cout, cout, 1) for _ in range(depth)))


class SSD(nn.Module):
    """The network (module docstring). ``forward(x)`` -> ``(offsets (B, P, 4), logits (B, P, C + 1))``.

    ``P`` is the number of default boxes of the input's size, in :func:`~.boxes.default_boxes`' order.
    """

    def __init__(self, config: SSDConfig | None = None) -> None:
        super().__init__()
        self.config = config or SSDConfig()
        c = self.config
        if len(c.specs) != 4 or [s.stride for s in c.specs] != [8, 16, 32, 64]:
            raise ValueError("the network has four feature maps, of strides 8, 16, 32 and 64")
        w = c.widths
        make = _dense if c.block == "dense" else _separable
        self.stem = nn.Sequential(_patchify(3, w[0]), *(make(w[0], w[0], 1) for _ in range(c.depths[0])))  # stride 4
        self.stages = nn.ModuleList(
            [
                _stage(w[0], w[1], c.depths[1], c.block),
                _stage(w[1], w[2], c.depths[2], c.block),
                _stage(w[2], w[3], c.depths[3], c.block),
                _stage(w[3], w[3], 0, c.block),
            ]
        )  # strides 8, 16, 32, 64
        channels = (w[1], w[2], w[3], w[3])
        k = boxes_per_cell(c.specs)
        self.classes = c.num_classes + 1
        self.loc_heads = nn.ModuleList([nn.Conv2d(ch, n * 4, 3, 1, 1) for ch, n in zip(channels, k, strict=True)])
        self.conf_heads = nn.ModuleList([nn.Conv2d(ch, n * self.classes, 3, 1, 1) for ch, n in zip(channels, k, strict=True)])

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """``x`` float32 (B, 3, H, W) -> offsets float32 (B, P, 4), class logits float32 (B, P, C + 1)."""
        pad_w, pad_h = -x.shape[3] % STEM, -x.shape[2] % STEM
        f = self.stem(F.pad(x, (0, pad_w, 0, pad_h)) if pad_w or pad_h else x)
        maps: list[Tensor] = []
        for stage in self.stages:
            f = stage(f)
            maps.append(f)
        b = x.shape[0]
        locs = [head(m).permute(0, 2, 3, 1).reshape(b, -1, 4) for head, m in zip(self.loc_heads, maps, strict=True)]
        confs = [head(m).permute(0, 2, 3, 1).reshape(b, -1, self.classes) for head, m in zip(self.conf_heads, maps, strict=True)]
        return torch.cat(locs, dim=1), torch.cat(confs, dim=1)

    def priors(self, image_size: tuple[int, int]) -> Tensor:
        """The default boxes (P, 4, centres form, input pixels) of an input of ``image_size = (width, height)``."""
        return default_boxes(image_size, self.config.specs)


def fold_batch_norm(model: SSD) -> SSD:
    """A copy of ``model`` for inference: every batch normalisation folded into the convolution before it.

    In eval mode a BN is the affine map ``y = g (x - m) / sqrt(v + e) + b`` per channel, so the
    convolution's weights scale by ``g / sqrt(v + e)`` and it gains the bias ``b - g m / sqrt(v + e)``;
    the BN becomes an identity. The copy computes the same function (to float rounding) with one
    pass over each feature map fewer. ``model`` is not modified.
    """
    import copy  # noqa: PLC0415 - used here only

    folded = copy.deepcopy(model).eval()
    for module in folded.modules():
        if not isinstance(module, nn.Sequential):
            continue
        for i in range(len(module) - 1):
            conv, bn = module[i], module[i + 1]
            if isinstance(conv, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d):
                assert bn.running_var is not None
                assert bn.running_mean is not None
                scale = bn.weight.detach() / torch.sqrt(bn.running_var + bn.eps)
                with torch.no_grad():
                    conv.weight.mul_(scale.reshape(-1, 1, 1, 1))
                    bias = bn.bias.detach() - scale * bn.running_mean
                    conv.bias = nn.Parameter(bias if conv.bias is None else conv.bias * scale + bias)
                module[i + 1] = nn.Identity()
    return folded
