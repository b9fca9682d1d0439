"""Training data for the litter network: labelled image folders (``images/`` and YOLO
``labels/``, as ``floorsight dataset make`` writes them and as the real photo sets come),
a fixed train/validation split by file name, augmentation, and heat-map targets.

The split is by a hash of each image's name, so it never changes with the order of files,
the seed or the other folders: an image is in validation when
``sha1(name) mod 1000 < 1000 * val_fraction``.

Example:
    >>> import numpy as np
    >>> heat, box, mask = targets([(40.0, 30.0, 16.0, 12.0)], (64, 96), stride=4)
    >>> heat.shape, float(heat.max()), int(mask.sum())
    ((16, 24), 1.0, 1)
    >>> is_validation("custom5.jpg", 0.0), is_validation("custom5.jpg", 1.0)
    (False, True)
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from floorsight.errors import LabelError
from floorsight.io.images import read_image
from floorsight.io.labels import read_yolo

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".webp")
#: Images are kept in memory at most this long side (augmentation shrinks further).
CACHE_LONG_SIDE = 640
GREY = 114


@dataclass
class Sample:
    """One labelled image in memory: BGR and boxes ``(cx, cy, w, h)`` in its pixels."""

    name: str
    bgr: np.ndarray
    boxes: np.ndarray   # N x 4 float32


@dataclass
class LabelledSet:
    """The images of one folder, split into training and validation."""

    root: Path
    train: list[Sample]
    val: list[Sample]
    weight: float = 1.0

    @property
    def name(self) -> str:
        """The folder's name."""
        return self.root.name


def is_validation(name: str, val_fraction: float) -> bool:
    """Whether the image ``name`` is in the validation split (see the module doc)."""
    h = int(hashlib.sha1(name.encode()).hexdigest(), 16) % 1000
    return h < round(1000 * val_fraction)


def parse_set(spec: str) -> tuple[Path, float]:
    """``DIR`` or ``DIR:WEIGHT`` (how often the folder is sampled relative to the others).

    Example:
        >>> parse_set("data/sim:2")
        (PosixPath('data/sim'), 2.0)
    """
    path, sep, w = spec.rpartition(":")
    if sep and path and _is_float(w):
        weight = float(w)
        if not (math.isfinite(weight) and weight > 0):
            raise LabelError(f"{spec}: the weight after ':' must be a number > 0")
        return Path(path), weight
    return Path(spec), 1.0


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_set(root: Path, val_fraction: float, weight: float = 1.0,
             limit: int | None = None) -> LabelledSet:
    """A folder with ``images/`` and ``labels/`` (YOLO, ``NAME.txt`` per image; an image
    without one has no litter), shrunk to :data:`CACHE_LONG_SIDE`.

    Raises:
        LabelError: no such folder, no ``images/`` in it, or no images.

    Args:
        root: the folder.
        val_fraction: the share held out (by name, :func:`is_validation`).
        weight: how often the folder is sampled.
        limit: at most this many images (in name order), or None for all.

    Returns:
        The folder's training and validation images.
    """
    images = root / "images"
    labels = root / "labels"
    if not images.is_dir():
        raise LabelError(f"{root}: not a labelled set (expected {images}/ and {labels}/)")
    files = sorted(p for p in images.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if limit is not None:
        files = files[:limit]
    if not files:
        raise LabelError(f"{images}: no images ({', '.join(IMAGE_SUFFIXES)})")
    train: list[Sample] = []
    val: list[Sample] = []
    for p in files:
        bgr = read_image(p)
        H, W = bgr.shape[:2]
        lp = labels / f"{p.stem}.txt"
        boxes = np.array([[b.cx, b.cy, b.w, b.h] for b in read_yolo(lp, W, H)]
                         if lp.exists() else [], np.float32).reshape(-1, 4)
        s = min(1.0, CACHE_LONG_SIDE / max(H, W))
        if s < 1:
            bgr = cv2.resize(bgr, (round(W * s), round(H * s)), interpolation=cv2.INTER_AREA)
            boxes = boxes * s
        (val if is_validation(p.name, val_fraction) else train).append(
            Sample(p.name, bgr, boxes))
    return LabelledSet(root, train, val, weight)


def gaussian_radius(h: float, w: float, min_overlap: float = 0.7) -> float:
    """CenterNet's radius: how far a box's corner can move with its overlap with the true
    box still ``min_overlap`` (Law and Deng's CornerNet, as CenterNet uses it).

    Args:
        h: the box's height (output cells).
        w: the box's width (output cells).
        min_overlap: the overlap a corner's move must keep.

    Returns:
        The radius, in output cells.
    """
    a1, b1 = 1.0, h + w
    c1 = w * h * (1 - min_overlap) / (1 + min_overlap)
    r1 = (b1 + math.sqrt(b1 * b1 - 4 * a1 * c1)) / 2
    a2, b2 = 4.0, 2 * (h + w)
    c2 = (1 - min_overlap) * w * h
    r2 = (b2 + math.sqrt(b2 * b2 - 4 * a2 * c2)) / 2
    a3, b3 = 4 * min_overlap, -2 * min_overlap * (h + w)
    c3 = (min_overlap - 1) * w * h
    r3 = (b3 + math.sqrt(b3 * b3 - 4 * a3 * c3)) / 2
    return min(r1, r2, r3)


def targets(boxes: Sequence[Sequence[float]] | np.ndarray, shape: tuple[int, int], stride: int = 4
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The heat map, box regression and centre mask of one image's boxes.

    Args:
        boxes: ``(cx, cy, w, h)`` in input pixels.
        shape: the input's (height, width).
        stride: input pixels per output cell.

    Returns:
        ``heat`` (h x w, a Gaussian of 1 at each centre cell), ``box`` (4 x h x w: offset
        x, y in the cell, log width, log height in cells) and ``mask`` (h x w, 1 at
        centres).
    """
    oh, ow = shape[0] // stride, shape[1] // stride
    heat = np.zeros((oh, ow), np.float32)
    reg = np.zeros((4, oh, ow), np.float32)
    mask = np.zeros((oh, ow), np.float32)
    yy, xx = np.mgrid[0:oh, 0:ow].astype(np.float32)
    for cx, cy, w, h in boxes:
        gx, gy = cx / stride, cy / stride
        ix, iy = int(gx), int(gy)
        if not (0 <= ix < ow and 0 <= iy < oh):
            continue
        r = max(0.0, gaussian_radius(h / stride, w / stride))
        sigma = max(0.5, (2 * r + 1) / 6)
        g = np.exp(-((xx - ix) ** 2 + (yy - iy) ** 2) / (2 * sigma * sigma))
        np.maximum(heat, g, out=heat)
        heat[iy, ix] = 1.0
        reg[:, iy, ix] = (gx - ix - 0.5, gy - iy - 0.5, math.log(max(w, 1.0) / stride),
                          math.log(max(h, 1.0) / stride))
        mask[iy, ix] = 1.0
    return heat, reg, mask


class Augmenter:
    """Random crops at random scales, flips and the look of other cameras (exposure,
    white balance, saturation, blur, noise, JPEG, contrast enhancement, grey)."""

    def __init__(self, crop: tuple[int, int] = (320, 256), seed: int = 0) -> None:
        self.cw, self.ch = crop
        self.rng = np.random.default_rng(seed)
        self.clahe = cv2.createCLAHE(clipLimit=3.0, tileGridSize=(8, 8))

    def __call__(self, s: Sample) -> tuple[np.ndarray, np.ndarray]:
        """One augmented ``crop``-sized BGR image and its boxes ``(cx, cy, w, h)``."""
        rng = self.rng
        H, W = s.bgr.shape[:2]
        long_side = rng.uniform(0.6, 1.6) * max(self.cw, self.ch)
        scale = long_side / max(H, W)
        w, h = max(8, round(W * scale)), max(8, round(H * scale))
        img = cv2.resize(s.bgr, (w, h), interpolation=cv2.INTER_AREA if scale < 1
                         else cv2.INTER_LINEAR)
        boxes = s.boxes.copy() * scale
        x0 = int(rng.integers(min(0, w - self.cw), max(0, w - self.cw) + 1))
        y0 = int(rng.integers(min(0, h - self.ch), max(0, h - self.ch) + 1))
        canvas = np.full((self.ch, self.cw, 3), GREY, np.uint8)
        sx0, sy0 = max(0, x0), max(0, y0)
        dx0, dy0 = max(0, -x0), max(0, -y0)
        cw = min(w - sx0, self.cw - dx0)
        ch = min(h - sy0, self.ch - dy0)
        canvas[dy0:dy0 + ch, dx0:dx0 + cw] = img[sy0:sy0 + ch, sx0:sx0 + cw]
        boxes = _crop_boxes(boxes, x0, y0, self.cw, self.ch)
        if rng.random() < 0.5:
            canvas = canvas[:, ::-1].copy()
            if len(boxes):
                boxes[:, 0] = self.cw - boxes[:, 0]
        return self.look(canvas), boxes

    def look(self, img: np.ndarray) -> np.ndarray:
        """Photometric changes only."""
        rng = self.rng
        f = img.astype(np.float32)
        f *= rng.uniform(0.85, 1.15, 3).astype(np.float32)             # white balance
        gain = rng.uniform(0.6, 1.5)
        f = 255.0 * (np.clip(f * gain, 0, 255) / 255.0) ** rng.uniform(0.7, 1.4)
        out = np.clip(f, 0, 255).astype(np.uint8)
        if rng.random() < 0.5:
            hsv = cv2.cvtColor(out, cv2.COLOR_BGR2HSV).astype(np.float32)
            hsv[..., 0] = (hsv[..., 0] + rng.uniform(-8, 8)) % 180
            hsv[..., 1] *= rng.uniform(0.5, 1.4)
            out = cv2.cvtColor(np.clip(hsv, 0, 255).astype(np.uint8), cv2.COLOR_HSV2BGR)
        if rng.random() < 0.3:   # strong contrast enhancement, as some robots' drivers do
            lab = cv2.cvtColor(out, cv2.COLOR_BGR2LAB)
            self.clahe.setClipLimit(float(rng.uniform(2, 6)))
            lab[..., 0] = self.clahe.apply(lab[..., 0])
            out = cv2.cvtColor(lab, cv2.COLOR_LAB2BGR)
        if rng.random() < 0.05:
            out = cv2.cvtColor(cv2.cvtColor(out, cv2.COLOR_BGR2GRAY), cv2.COLOR_GRAY2BGR)
        if rng.random() < 0.2:
            k = int(rng.choice([3, 5]))
            out = cv2.GaussianBlur(out, (k, k), 0)
        if rng.random() < 0.2:
            noise = rng.normal(0, rng.uniform(2, 10), out.shape).astype(np.float32)
            out = np.clip(out.astype(np.float32) + noise, 0, 255).astype(np.uint8)
        if rng.random() < 0.3:
            ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY,
                                                 int(rng.integers(30, 90))])
            if ok:
                out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
        return out


def _crop_boxes(boxes: np.ndarray, x0: int, y0: int, cw: int, ch: int) -> np.ndarray:
    """Boxes moved into a crop at ``(x0, y0)``, clipped to it; boxes with less than 40 %
    of their area (or under 3 px a side) left are dropped."""
    if len(boxes) == 0:
        return boxes.reshape(0, 4)
    x1 = boxes[:, 0] - boxes[:, 2] / 2 - x0
    y1 = boxes[:, 1] - boxes[:, 3] / 2 - y0
    x2, y2 = x1 + boxes[:, 2], y1 + boxes[:, 3]
    cx1, cy1 = np.clip(x1, 0, cw), np.clip(y1, 0, ch)
    cx2, cy2 = np.clip(x2, 0, cw), np.clip(y2, 0, ch)
    area = boxes[:, 2] * boxes[:, 3]
    kept = (cx2 - cx1) * (cy2 - cy1)
    ok = (kept >= 0.4 * area) & (cx2 - cx1 >= 3) & (cy2 - cy1 >= 3)
    out = np.stack([(cx1 + cx2) / 2, (cy1 + cy2) / 2, cx2 - cx1, cy2 - cy1], axis=1)
    return out[ok].astype(np.float32)
