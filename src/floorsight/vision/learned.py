"""The ``learned`` litter detector: a small fully convolutional network (a CenterNet-style
heat map of item centres plus each centre's box), trained on the simulator's randomised
frames and real photos (:mod:`floorsight.train`), run here with onnxruntime.

The network sees the image at most ``input_long_side`` (416) pixels on its long side, padded
to a multiple of 32. Its outputs at a quarter of that size are ``heat`` (the probability
that a cell holds an item's centre) and ``box`` (the centre's offset within the cell and
the log of the box's width and height). A peak of the heat map (its 3x3 maximum) above
``score_threshold`` is a detection, scored by its heat; overlapping boxes keep the best.
With a camera model and mount (from geometry, depth or a robot profile), boxes are gated as
the ``floor`` pipeline gates its blobs: the foot of the box must be on the floor within
``max_distance``, the box as wide as litter can be (``min_size`` .. ``max_size`` m), and
with depth, its points no higher than ``max_height`` above the floor.

Example:
    >>> import numpy as np
    >>> heat = np.zeros((1, 1, 8, 8), np.float32); heat[0, 0, 3, 5] = 0.9
    >>> box = np.zeros((1, 4, 8, 8), np.float32); box[0, 2:, 3, 5] = np.log(3.0)
    >>> [(round(d.cx), round(d.cy), round(d.w), round(d.score, 2))
    ...  for d in decode(heat, box, stride=4, score_threshold=0.3)]
    [(22, 14, 12, 0.9)]
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from floorsight.errors import InvalidImageError, ModelError
from floorsight.geometry.camera import floor_points, pixel_rays
from floorsight.geometry.transform import Transform
from floorsight.types import CameraInfo
from floorsight.vision.blobs import Blob
from floorsight.vision.validate import require_bgr

if TYPE_CHECKING:
    from floorsight.vision.garbage import GarbageSegmentation

#: The model shipped in the package (floorsight/models/).
SHIPPED_MODEL = "litter_centernet.onnx"
STRIDE = 4
PAD = 32


@dataclass(frozen=True)
class LearnedParams:
    """Parameters of the ``learned`` pipeline.

    Attributes:
        model: path of an ONNX model; empty for the shipped one.
        score_threshold: the operating point: peaks of lower score are dropped (0 takes
            the model's own operating point, stored in its metadata).
        input_long_side: the image is shrunk to this long side before the network (0: the
            model's own, from its metadata).
        nms_iou: boxes overlapping a better one by more than this are the same item.
        max_detections: at most this many per image.
        max_distance / min_size / max_size / max_height: the floor gate (metres), with a
            camera model and mount.
        threads: onnxruntime's intra-op threads (1: one core, as on a robot's spare core).
        photo_floor: for a photo alone (no camera model), keep only boxes whose foot reaches
            the floor found in the picture (:func:`~floorsight.vision.floor_region.
            floor_region`'s extent), when that floor covers at least 5 % of it; things on
            walls, shelves and desks are not litter on the floor.
    """

    model: str = ""
    score_threshold: float = 0.0
    input_long_side: int = 0
    nms_iou: float = 0.4
    max_detections: int = 50
    max_distance: float = 4.0
    min_size: float = 0.02
    max_size: float = 0.6
    max_height: float = 0.3
    threads: int = 1
    photo_floor: bool = True

    def __post_init__(self) -> None:
        if not 0.0 <= self.score_threshold < 1.0:
            raise ValueError(f"score_threshold = {self.score_threshold}: allowed 0 <= t < 1 "
                             "(0: the model's own operating point)")
        if not (self.input_long_side == 0 or 64 <= self.input_long_side <= 1280):
            raise ValueError(f"input_long_side = {self.input_long_side}: allowed 64-1280 "
                             "(0: the model's own)")
        if not 0.0 < self.nms_iou <= 1.0:
            raise ValueError(f"nms_iou = {self.nms_iou}: allowed 0 < iou <= 1")
        if not 1 <= self.max_detections <= 1000:
            raise ValueError(f"max_detections = {self.max_detections}: allowed 1-1000")
        if not 1 <= self.threads <= 64:
            raise ValueError(f"threads = {self.threads}: allowed 1-64")
        for name in ("max_distance", "max_size", "max_height"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}: must be a finite number > 0")
        if not (math.isfinite(self.min_size) and 0 <= self.min_size <= self.max_size):
            raise ValueError(f"min_size = {self.min_size}: must be in 0 .. max_size")


@dataclass(frozen=True)
class BoxDetection:
    """One detection of the network, in the pixels of the image it was given."""

    cx: float
    cy: float
    w: float
    h: float
    score: float

    @property
    def xywh(self) -> tuple[float, float, float, float]:
        """``(x, y, w, h)`` with ``(x, y)`` the top-left corner."""
        return self.cx - self.w / 2, self.cy - self.h / 2, self.w, self.h


def decode(heat: np.ndarray, box: np.ndarray, stride: int = STRIDE,
           score_threshold: float = 0.3, max_detections: int = 50) -> list[BoxDetection]:
    """Detections from the network's outputs (before non-maximum suppression).

    Args:
        heat: ``1 x 1 x h x w`` centre probabilities.
        box: ``1 x 4 x h x w``: offset x, y within the cell (cells), log width, log height
            (in cells).
        stride: input pixels per output cell.
        score_threshold: the least score kept.
        max_detections: the best this many peaks.

    Returns:
        Detections in input pixels, best first.
    """
    hm = np.ascontiguousarray(heat[0, 0], np.float32)
    peaks = (hm >= cv2.dilate(hm, np.ones((3, 3), np.uint8))) & (hm >= score_threshold)
    ys, xs = np.nonzero(peaks)
    if len(ys) == 0:
        return []
    order = np.argsort(-hm[ys, xs], kind="stable")[:max_detections]
    out = []
    for i in order:
        y, x = int(ys[i]), int(xs[i])
        ox, oy, lw, lh = (float(v) for v in box[0, :, y, x])
        w = math.exp(min(lw, 8.0)) * stride
        h = math.exp(min(lh, 8.0)) * stride
        out.append(BoxDetection((x + 0.5 + ox) * stride, (y + 0.5 + oy) * stride, w, h,
                                float(hm[y, x])))
    return out


def suppress(dets: list[BoxDetection], iou: float = 0.4) -> list[BoxDetection]:
    """Non-maximum suppression: a box overlapping a better one by more than ``iou``, or
    whose centre lies inside a better box at least twice its area (a part of it), is
    dropped.

    Example:
        >>> a, b = BoxDetection(10, 10, 10, 10, 0.9), BoxDetection(11, 10, 10, 10, 0.5)
        >>> [d.score for d in suppress([a, b, BoxDetection(40, 40, 5, 5, 0.4)])]
        [0.9, 0.4]
    """
    kept: list[BoxDetection] = []
    for d in sorted(dets, key=lambda d: -d.score):
        if any(_iou(d, k) > iou or (_inside(d, k) and k.w * k.h >= 2 * d.w * d.h)
               for k in kept):
            continue
        kept.append(d)
    return kept


def _iou(a: BoxDetection, b: BoxDetection) -> float:
    ix = min(a.cx + a.w / 2, b.cx + b.w / 2) - max(a.cx - a.w / 2, b.cx - b.w / 2)
    iy = min(a.cy + a.h / 2, b.cy + b.h / 2) - max(a.cy - a.h / 2, b.cy - b.h / 2)
    inter = max(0.0, ix) * max(0.0, iy)
    union = a.w * a.h + b.w * b.h - inter
    return inter / union if union > 0 else 0.0


def _inside(a: BoxDetection, b: BoxDetection) -> bool:
    return abs(a.cx - b.cx) <= b.w / 2 and abs(a.cy - b.cy) <= b.h / 2


def input_size(width: int, height: int, long_side: int) -> tuple[int, int, float]:
    """The network's input (width, height), padded to a multiple of 32, and the scale from
    image pixels to input pixels (never above 1).

    Example:
        >>> input_size(424, 240, 416)
        (416, 256, 0.9811320754716981)

    Args:
        width: the image's width.
        height: the image's height.
        long_side: the input's largest long side.

    Returns:
        ``(input width, input height, scale)``.
    """
    scale = min(1.0, long_side / max(width, height))
    w, h = max(1, round(width * scale)), max(1, round(height * scale))
    return -(-w // PAD) * PAD, -(-h // PAD) * PAD, scale


def to_input(bgr: np.ndarray, long_side: int) -> tuple[np.ndarray, float]:
    """The ``1 x 3 x H x W`` float32 RGB (0-255) tensor of a BGR image, shrunk and padded
    with the mean grey at the bottom and right, and its scale (input px per image px)."""
    H, W = bgr.shape[:2]
    iw, ih, scale = input_size(W, H, long_side)
    w, h = max(1, round(W * scale)), max(1, round(H * scale))
    # area averaging as in training; bilinear within 10 % of the size (the same pixels, at
    # a fraction of the cost of a non-integer area resize)
    interp = cv2.INTER_AREA if scale < 0.9 else cv2.INTER_LINEAR
    small = bgr if (w, h) == (W, H) else cv2.resize(bgr, (w, h), interpolation=interp)
    canvas = cv2.copyMakeBorder(small, 0, ih - h, 0, iw - w, cv2.BORDER_CONSTANT,
                                value=(114, 114, 114))
    blob: np.ndarray = cv2.dnn.blobFromImage(canvas, swapRB=True)   # 1 x 3 x H x W float32
    return blob, scale


class LitterModel:
    """An ONNX litter model in onnxruntime; :meth:`detect` runs it on a BGR image.

    Args:
        path: the ``.onnx`` file; None for the shipped model.
        threads: intra-op threads.

    Raises:
        ModelError: a file that is missing or is not a model with the expected outputs.
    """

    def __init__(self, path: str | Path | None = None, threads: int = 1) -> None:
        import onnxruntime as ort

        self.path = Path(path) if path else shipped_model_path()
        if self.path.is_dir():
            raise ModelError(f"{self.path}: is a folder; give the .onnx file")
        if not self.path.is_file():
            raise ModelError(f"{self.path}: no such model file")
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = threads
        opts.inter_op_num_threads = 1
        opts.log_severity_level = 3
        try:
            self.session = ort.InferenceSession(str(self.path), opts,
                                                providers=["CPUExecutionProvider"])
        except Exception as err:  # onnxruntime raises its own types for bad files
            raise ModelError(f"{self.path}: not a readable ONNX model "
                             f"({str(err).splitlines()[0][:120]})") from err
        names = {o.name for o in self.session.get_outputs()}
        if not {"heat", "box"} <= names:
            raise ModelError(f"{self.path}: outputs {sorted(names)}; a litter model has "
                             "heat and box")
        meta = self.session.get_modelmeta().custom_metadata_map
        self.meta: dict[str, Any] = {k: _parse(v) for k, v in meta.items()}
        self.input_name = self.session.get_inputs()[0].name
        try:
            self.stride = int(self.meta.get("stride", STRIDE))
            self.operating_point = float(self.meta.get("score_threshold", 0.3))
            self.long_side = int(self.meta.get("input_long_side", 416))
        except (TypeError, ValueError) as err:
            raise ModelError(f"{self.path}: metadata stride, score_threshold or "
                             f"input_long_side is not a number ({err})") from err
        if not 0 < self.operating_point < 1:
            raise ModelError(f"{self.path}: score_threshold {self.operating_point} in its "
                             "metadata: must be in (0, 1)")
        # One small run checks the input, the outputs' shapes and the stride.
        heat, box = self.outputs(np.zeros((1, 3, 64, 64), np.float32))
        cells = 64 // max(self.stride, 1)
        if (self.stride not in (1, 2, 4, 8, 16, 32) or heat.shape != (1, 1, cells, cells)
                or box.shape != (1, 4, cells, cells)):
            raise ModelError(f"{self.path}: a 64x64 input gives heat {heat.shape} and box "
                             f"{box.shape}; stride {self.stride} needs (1, 1, {cells}, "
                             f"{cells}) and (1, 4, {cells}, {cells})")

    def outputs(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The raw ``heat`` and ``box`` outputs of an input tensor (:func:`to_input`).

        Raises:
            ModelError: onnxruntime refuses the input (a model of fixed or other input).
        """
        try:
            heat, box = self.session.run(["heat", "box"], {self.input_name: x})
        except Exception as err:  # onnxruntime's own error types
            raise ModelError(f"{self.path}: cannot run on a {x.shape} input "
                             f"({str(err).splitlines()[0][:160]})") from err
        return np.asarray(heat), np.asarray(box)

    def detect(self, bgr: np.ndarray, score_threshold: float = 0.0, long_side: int = 0,
               nms_iou: float = 0.4, max_detections: int = 50) -> list[BoxDetection]:
        """Detections in ``bgr``'s pixels, best first (``score_threshold`` 0: the model's
        operating point; ``long_side`` 0: the model's input size).

        Args:
            bgr: the colour image.
            score_threshold: the least score kept (0: the model's operating point).
            long_side: the input's long side (0: the model's).
            nms_iou: the overlap above which a box is the same item as a better one.
            max_detections: at most this many.

        Returns:
            The detections, best first.
        """
        return detect_boxes(self.outputs, bgr, self.stride,
                            score_threshold or self.operating_point,
                            long_side or self.long_side, nms_iou, max_detections)


def detect_boxes(run: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                 bgr: np.ndarray, stride: int, score_threshold: float, long_side: int = 416,
                 nms_iou: float = 0.4, max_detections: int = 50) -> list[BoxDetection]:
    """Detections of a network ``run`` (input tensor -> heat, box) in ``bgr``'s pixels:
    resize and pad (:func:`to_input`), decode, suppress, scale back, best first.

    Args:
        run: the network: input tensor -> (heat, box).
        bgr: the colour image.
        stride: input pixels per output cell.
        score_threshold: the least score kept.
        long_side: the input's long side.
        nms_iou: the overlap above which a box is the same item as a better one.
        max_detections: at most this many.

    Returns:
        The detections in ``bgr``'s pixels, best first.
    """
    require_bgr(bgr, "colour image")
    x, scale = to_input(bgr, long_side)
    heat, box = run(x)
    dets = suppress(decode(heat, box, stride, score_threshold, 4 * max_detections), nms_iou)
    H, W = bgr.shape[:2]
    out = []
    for d in dets[:max_detections]:
        cx, cy = d.cx / scale, d.cy / scale
        if not (0 <= cx < W and 0 <= cy < H):
            continue                        # a centre in the padding
        out.append(BoxDetection(cx, cy, d.w / scale, d.h / scale, d.score))
    return out


def _parse(v: str) -> Any:
    try:
        return json.loads(v)
    except ValueError:
        return v


def shipped_model_path() -> Path:
    """Where the shipped model lies in the installed package."""
    return Path(str(resources.files("floorsight") / "models" / SHIPPED_MODEL))


@lru_cache(maxsize=4)
def load_model(path: str = "", threads: int = 1) -> LitterModel:
    """The model at ``path`` (empty: the shipped one), loaded once per process."""
    return LitterModel(path or None, threads)


def box_blob(d: BoxDetection, width: int, height: int) -> Blob:
    """A detection's box as a :class:`Blob` (a rectangle clipped to the image).

    Args:
        d: the detection.
        width: the image's width.
        height: the image's height.

    Returns:
        The blob (area, centre, clipped box, its four corners as the contour).
    """
    x0 = int(np.clip(math.floor(d.cx - d.w / 2), 0, width - 1))
    y0 = int(np.clip(math.floor(d.cy - d.h / 2), 0, height - 1))
    x1 = int(np.clip(math.ceil(d.cx + d.w / 2), x0 + 1, width))
    y1 = int(np.clip(math.ceil(d.cy + d.h / 2), y0 + 1, height))
    contour = np.array([[x0, y0], [x1 - 1, y0], [x1 - 1, y1 - 1], [x0, y1 - 1]], np.int32)
    return Blob(float((x1 - x0) * (y1 - y0)), float(d.cx), float(d.cy),
                (x0, y0, x1 - x0, y1 - y0), contour)


@dataclass(frozen=True)
class FloorGate:
    """Where a detection lies on the floor and its real width, or why it is not litter."""

    floor_xy: tuple[float, float] | None
    width_m: float | None
    height_m: float | None
    reason: str | None


def gate(d: BoxDetection, camera: CameraInfo, T_base_cam: Transform,
         depth: np.ndarray | None, params: LearnedParams) -> FloorGate:
    """Check one detection against the floor (:func:`gate_all` of one).

    Args:
        d: the detection, in the image's pixels.
        camera: the camera model.
        T_base_cam: the camera mount.
        depth: registered depth (m) or None.
        params: the gate's limits.

    Returns:
        Where it lies on the floor, or why it is refused.
    """
    return gate_all([d], camera, T_base_cam, depth, params)[0][0]


def gate_all(dets: list[BoxDetection], camera: CameraInfo, T_base_cam: Transform,
             depth: np.ndarray | None, params: LearnedParams
             ) -> list[tuple[FloorGate, np.ndarray | None]]:
    """Check detections against the floor (see the module doc), all rays at once.

    The foot of a box (its bottom edge's centre) meets the floor plane; the bottom edge's
    two ends give the real width. With depth, the box's points give its height above the
    floor, and an item whose lowest points float above the floor (goods on a shelf) or
    that is higher than ``max_height`` is refused.

    Args:
        dets: the detections, in the image's pixels.
        camera: the camera model.
        T_base_cam: the camera mount.
        depth: registered depth (m) or None.
        params: the gate's limits.

    Returns:
        Per detection: the floor position (base frame, the foot moved back by half the
        width, at most 5 cm, towards the item's middle; with depth the median of its points
        when it stands up), the width in metres, the height, and None as the reason when
        it passes; and its base-frame points with depth (else None).
    """
    if not dets:
        return []
    u = np.array([[d.cx, d.cx - d.w / 2, d.cx + d.w / 2] for d in dets]).reshape(-1)
    v = np.repeat([d.cy + d.h / 2 for d in dets], 3)
    feet = floor_points(camera, T_base_cam, u, v).reshape(len(dets), 3, 3)
    clouds = _box_points_all(camera, depth, T_base_cam, dets) if depth is not None \
        else [None] * len(dets)
    cam_xy = T_base_cam.t[:2]
    out: list[tuple[FloorGate, np.ndarray | None]] = []
    for pts, pb in zip(feet, clouds, strict=True):
        out.append((_gate_one(pts, pb, cam_xy, params), pb))
    return out


def _gate_one(pts: np.ndarray, pb: np.ndarray | None, cam_xy: np.ndarray,
              params: LearnedParams) -> FloorGate:
    if not np.isfinite(pts).all():
        return FloorGate(None, None, None, "above_horizon")
    rng = float(np.linalg.norm(pts[0, :2] - cam_xy))
    if rng > params.max_distance:
        return FloorGate(None, None, None, "far")
    width = float(np.linalg.norm(pts[2, :2] - pts[1, :2]))
    if not params.min_size <= width <= params.max_size:
        return FloorGate(None, width, None, "size")
    away = pts[0, :2] - cam_xy
    n = float(np.linalg.norm(away))
    xy = pts[0, :2] + (away / n * min(width / 2, 0.05) if n > 1e-6 else 0.0)
    height = None
    if pb is not None and len(pb) >= 5:
        z = pb[:, 2]
        lo, hi = (float(q) for q in np.percentile(z, [5, 95]))
        height = max(0.0, hi)
        if lo > 0.05 or hi > params.max_height:
            return FloorGate(None, width, height, "off_floor")
        xy = np.median(pb[:, :2], axis=0) if hi > 0.02 else xy
    return FloorGate((float(xy[0]), float(xy[1])), width, height, None)


def _foot_on_floor(d: BoxDetection, top: np.ndarray, height: int) -> bool:
    """Whether a box's bottom edge reaches the floor's extent (whose top edge is ``top``,
    a row per column) under any of its middle columns, within a quarter of the box's height
    or 2 % of the picture."""
    W = len(top)
    x0 = int(np.clip(d.cx - d.w / 4, 0, W - 1))
    x1 = int(np.clip(d.cx + d.w / 4, x0, W - 1))
    foot = d.cy + d.h / 2
    return bool(foot >= float(top[x0:x1 + 1].min()) - max(0.25 * d.h, 0.02 * height))


def _box_points_all(camera: CameraInfo, depth: np.ndarray, T_base_cam: Transform,
                    dets: list[BoxDetection], samples: int = 12) -> list[np.ndarray]:
    """Base-frame points of each box, sampled on a grid over its middle 60 % across and
    from 20 % below its top to its foot, where depth is valid (the foot's rows hold the
    item's lowest points, which say whether it stands on the floor); one ray computation
    for all boxes."""
    H, W = depth.shape[:2]
    ku, kv = np.linspace(-0.3, 0.3, samples), np.linspace(-0.3, 0.48, samples)
    us = np.clip(np.array([d.cx + d.w * ku for d in dets]), 0, W - 1)      # N x s
    vs = np.clip(np.array([d.cy + d.h * kv for d in dets]), 0, H - 1)
    u = np.repeat(us[:, None, :], samples, axis=1).reshape(-1)           # N x s x s
    v = np.repeat(vs[:, :, None], samples, axis=2).reshape(-1)
    z = np.asarray(depth, np.float64)[v.astype(int), u.astype(int)]
    ok = np.isfinite(z) & (z > 0)
    pts = np.full((len(z), 3), np.nan)
    if ok.any():
        pts[ok] = T_base_cam.apply(pixel_rays(camera, u[ok], v[ok]) * z[ok, None])
    per = pts.reshape(len(dets), samples * samples, 3)
    return [p[np.isfinite(p[:, 0])] for p in per]


def segment_learned(bgr: np.ndarray, camera: CameraInfo | None = None,
                    T_base_cam: Transform | None = None, depth: np.ndarray | None = None,
                    params: LearnedParams = LearnedParams(), keep_steps: bool = False
                    ) -> GarbageSegmentation:
    """The ``learned`` pipeline on one image: the network's boxes, gated by the floor when
    the camera model and mount are known (:func:`gate`).

    Args:
        bgr: the colour image.
        camera, T_base_cam: the camera model and mount (both or neither); without them
            every box the network scores above the operating point is kept.
        depth: registered z-depth (m, NaN invalid), ``bgr``'s size, or None.
        params: the model, operating point and floor gate.
        keep_steps: keep ``l1_input``, ``l2_heat`` (the heat map, 0-255) and ``l3_final``.

    Returns:
        One candidate per kept box (cue ``learned``, ``score`` the network's), the boxes'
        mask, and what the gate rejected by reason.

    Raises:
        InvalidImageError: camera info or depth of another size than the image.
        ModelError: the model cannot be loaded.
    """
    from floorsight.vision.garbage import Candidate, GarbageSegmentation, _mean_bgr

    require_bgr(bgr, "colour image")
    H, W = bgr.shape[:2]
    if camera is not None and (camera.width, camera.height) != (W, H):
        raise InvalidImageError(f"camera info is for {camera.width}x{camera.height}, the "
                                f"image is {W}x{H}")
    if depth is not None and depth.shape != (H, W):
        raise InvalidImageError(f"depth image is {depth.shape[1]}x{depth.shape[0]}, the "
                                f"colour image {W}x{H}")
    model = load_model(params.model, params.threads)
    x, scale = to_input(bgr, params.input_long_side or model.long_side)
    heat, box = model.outputs(x)
    thr = params.score_threshold or model.operating_point
    found = suppress(decode(heat, box, model.stride, thr, 4 * params.max_detections),
                     params.nms_iou)
    cands = []
    rejected: dict[str, int] = {}
    mask = np.zeros((H, W), np.uint8)
    top = None
    if camera is None and params.photo_floor and found:
        from floorsight.vision.floor_region import floor_region

        region = floor_region(bgr)
        top = region.top if region.fraction >= 0.05 else None
    kept: list[BoxDetection] = []
    for d0 in found[:params.max_detections]:
        d = BoxDetection(d0.cx / scale, d0.cy / scale, d0.w / scale, d0.h / scale, d0.score)
        if not (0 <= d.cx < W and 0 <= d.cy < H):
            continue
        if top is not None and not _foot_on_floor(d, top, H):
            rejected["off_floor"] = rejected.get("off_floor", 0) + 1
            continue
        kept.append(d)
    gates: list[tuple[FloorGate, np.ndarray | None]]
    if camera is not None and T_base_cam is not None:
        gates = gate_all(kept, camera, T_base_cam, depth, params)
    else:
        gates = [(FloorGate(None, None, None, None), None)] * len(kept)
    for d, (g, pb) in zip(kept, gates, strict=True):
        if g.reason is not None:
            rejected[g.reason] = rejected.get(g.reason, 0) + 1
            continue
        blob = box_blob(d, W, H)
        points = pb if pb is not None and len(pb) >= 3 else None
        bx, by, bw, bh = blob.bbox
        mask[by:by + bh, bx:bx + bw] = 255
        cands.append(Candidate(blob, _mean_bgr(bgr, blob), "learned", points, g.width_m,
                               g.width_m, g.height_m, g.floor_xy, d.score))
    steps = {}
    if keep_steps:
        hm = (np.clip(heat[0, 0], 0, 1) * 255).astype(np.uint8)
        hm = cv2.resize(hm, (hm.shape[1] * model.stride, hm.shape[0] * model.stride),
                        interpolation=cv2.INTER_LINEAR)
        ih, iw = round(H * scale), round(W * scale)
        hm = cv2.resize(hm[:ih, :iw], (W, H), interpolation=cv2.INTER_LINEAR)
        steps = {"l1_input": bgr, "l2_heat": hm, "l3_final": mask}
    return GarbageSegmentation(mask, cands, steps, rejected)
