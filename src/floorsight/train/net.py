"""The litter network (PyTorch): a MobileNet-style backbone of depthwise-separable blocks
to 1/32, a small feature pyramid back up to 1/4, and two heads at 1/4: ``heat`` (the
sigmoid probability that a cell holds an item's centre) and ``box`` (offset x, y within
the cell, log width and log height in cells). About 0.43 M parameters; the image goes in as
RGB 0-255 and is normalised inside the network, so the exported model needs no
preprocessing beyond resizing.

Example:
    >>> import torch
    >>> net = LitterNet().eval()
    >>> heat, box = net(torch.zeros(1, 3, 64, 96))
    >>> tuple(heat.shape), tuple(box.shape)
    ((1, 1, 16, 24), (1, 4, 16, 24))
    >>> 100_000 < parameter_count(net) < 2_000_000
    True
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional

#: Heat-map bias at the start: a prior of 1 % item centres (focal-loss practice).
PRIOR = 0.01


def _cbr(cin: int, cout: int, k: int = 3, s: int = 1, groups: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, k, s, k // 2, groups=groups, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class SepBlock(nn.Module):
    """Depthwise 3x3 then pointwise 1x1 (MobileNet v1), with a residual when shapes match."""

    def __init__(self, cin: int, cout: int, stride: int = 1) -> None:
        super().__init__()
        self.dw = _cbr(cin, cin, 3, stride, groups=cin)
        self.pw = _cbr(cin, cout, 1)
        self.residual = stride == 1 and cin == cout

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y: torch.Tensor = self.pw(self.dw(x))
        return x + y if self.residual else y


class LitterNet(nn.Module):
    """The network; ``width`` scales every layer's channels."""

    def __init__(self, width: float = 1.5) -> None:
        super().__init__()

        def c(n: int) -> int:
            return max(8, round(n * width / 8) * 8)

        self.stem = _cbr(3, c(16), 3, 2)                                          # 1/2
        self.s4 = nn.Sequential(SepBlock(c(16), c(24), 2), SepBlock(c(24), c(24)))  # 1/4
        self.s8 = nn.Sequential(SepBlock(c(24), c(40), 2), SepBlock(c(40), c(40)))  # 1/8
        # the deep stages are wide: at 1/16 and 1/32 channels cost parameters, not time
        self.s16 = nn.Sequential(SepBlock(c(40), c(128), 2), SepBlock(c(128), c(128)),
                                 SepBlock(c(128), c(128)))                          # 1/16
        self.s32 = nn.Sequential(SepBlock(c(128), c(256), 2), SepBlock(c(256), c(256)))
        self.lat32 = _cbr(c(256), c(64), 1)
        self.lat16 = _cbr(c(128), c(64), 1)
        self.lat8 = _cbr(c(40), c(64), 1)
        self.lat4 = _cbr(c(24), c(48), 1)
        self.up16 = SepBlock(c(64), c(64))
        self.up8 = SepBlock(c(64), c(48))
        self.up4 = SepBlock(c(48), c(48))
        self.head = SepBlock(c(48), c(48))
        self.heat = nn.Conv2d(c(48), 1, 1)
        self.box = nn.Conv2d(c(48), 4, 1)
        nn.init.constant_(self.heat.bias,  # type: ignore[arg-type]
                           -math.log((1 - PRIOR) / PRIOR))
        nn.init.normal_(self.box.weight, std=0.01)
        nn.init.zeros_(self.box.bias)  # type: ignore[arg-type]

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``x``: N x 3 x H x W RGB in 0-255, H and W multiples of 32."""
        x = x / 127.5 - 1.0
        f4 = self.s4(self.stem(x))
        f8 = self.s8(f4)
        f16 = self.s16(f8)
        f32 = self.s32(f16)
        p = self.lat32(f32)
        p = self.up16(functional.interpolate(p, scale_factor=2.0, mode="nearest") + self.lat16(f16))
        p = self.up8(functional.interpolate(p, scale_factor=2.0, mode="nearest") + self.lat8(f8))
        p = self.up4(functional.interpolate(p, scale_factor=2.0, mode="nearest") + self.lat4(f4))
        p = self.head(p)
        return torch.sigmoid(self.heat(p)), self.box(p)


def parameter_count(net: nn.Module) -> int:
    """Trainable parameters."""
    return sum(p.numel() for p in net.parameters() if p.requires_grad)
