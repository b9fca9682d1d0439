"""Precision-recall curves and average precision of scored detections in labelled images.

Two rules, as :mod:`floorsight.eval.labelled` has them:

- ``iou`` (the object-detection benchmarks' rule, greedy by score as COCO matches):
  detections are taken in order of score, best first, over all images; each is matched to
  the still unmatched label it overlaps most, when that overlap (intersection over union)
  is at least 0.5, else it is false. (PASCAL VOC instead matches each detection to its best
  label overall, and a detection whose best label is taken is false; the two differ only
  where labels overlap each other.) AP is the area under the precision envelope
  (all-point interpolation, as VOC 2010+ and COCO compute it), at IoU 0.5 ("AP50").
  :func:`~floorsight.eval.labelled.score_boxes`, which gives ``evaluate``'s ``R@IoU.5``
  at the operating point, pairs greedily by overlap instead: a box that overlaps two
  labels may count for another one there.
- ``centroid`` (the project's rule): a detection is a hit when its centroid lies in a
  label's box grown 1.4x; a label is found at a threshold when a detection of at least that
  score lies in it. The centroid is the box's centre unless ``centroids`` are given (the
  rule-based pipelines' blob centroids, as ``evaluate`` scores them).

At every threshold (each detection's score) the curve gives recall, precision and false
detections per image; :func:`operating_point` picks the threshold of a curve.

Example:
    >>> from floorsight.eval.labelled import LabelBox
    >>> truth = [[LabelBox(50, 50, 20, 20)], []]
    >>> dets = [[(40, 40, 20, 20, 0.9), (0, 0, 5, 5, 0.3)], [(10, 10, 8, 8, 0.6)]]
    >>> c = pr_curve(truth, dets, "iou")
    >>> c.thresholds.tolist(), c.recall.tolist(), c.ap
    ([0.9, 0.6, 0.3], [1.0, 1.0, 1.0], 1.0)
    >>> c.false_per_image.tolist()
    [0.0, 0.5, 1.0]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.eval.labelled import GROW, LabelBox, box_iou

#: One scored detection: ``(x, y, w, h, score)`` in pixels.
ScoredBox = tuple[float, float, float, float, float]
RULES = ("iou", "centroid")


@dataclass(frozen=True)
class PRCurve:
    """Recall, precision and false detections per image at each threshold (descending).

    ``ap`` is the average precision; None when there are no labels (recall is undefined,
    "n/a", not 1.0).
    """

    rule: str
    thresholds: np.ndarray
    recall: np.ndarray
    precision: np.ndarray
    false_per_image: np.ndarray
    labels: int
    images: int
    ap: float | None

    def at(self, threshold: float) -> dict[str, float | None]:
        """The curve's numbers at ``threshold`` (detections scoring at least it)."""
        k = int(np.searchsorted(-self.thresholds, -threshold, side="right")) - 1
        if k < 0:
            return {"threshold": threshold, "recall": 0.0 if self.labels else None,
                    "precision": None, "false_per_image": 0.0}
        return {"threshold": threshold,
                "recall": float(self.recall[k]) if self.labels else None,
                "precision": float(self.precision[k]),
                "false_per_image": float(self.false_per_image[k])}

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form: the curve thinned to at most 200 points, its first and last
        kept; recall None when there are no labels."""
        n = len(self.thresholds)
        k = np.unique(np.linspace(0, n - 1, min(n, 200)).round().astype(int)) if n else \
            np.zeros(0, int)
        return {"rule": self.rule, "ap": self.ap, "labels": self.labels,
                "images": self.images,
                "thresholds": self.thresholds[k].round(4).tolist(),
                "recall": self.recall[k].round(4).tolist() if self.labels else None,
                "precision": self.precision[k].round(4).tolist(),
                "false_per_image": self.false_per_image[k].round(4).tolist()}


def pr_curve(truth: Sequence[Sequence[LabelBox]], detections: Sequence[Sequence[ScoredBox]],
             rule: str = "iou", min_iou: float = 0.5, grow: float = GROW,
             centroids: Sequence[Sequence[tuple[float, float]]] | None = None) -> PRCurve:
    """The precision-recall curve of scored boxes over labelled images (module doc).

    Args:
        truth: per image, its labelled boxes.
        detections: per image, ``(x, y, w, h, score)`` boxes.
        rule: ``iou`` or ``centroid``.
        min_iou: the least overlap of a match (``iou``).
        grow: how many times the label boxes are grown (``centroid``).
        centroids: per image, each detection's centroid (``centroid``; default: the box's
            centre).

    Raises:
        InvalidParameterError: an unknown rule, or lists of different lengths.

    Returns:
        The curve: one point per distinct score, best first, and AP (None without labels).
    """
    if rule not in RULES:
        raise InvalidParameterError(f"rule {rule!r}: allowed {', '.join(RULES)}")
    if len(truth) != len(detections):
        raise InvalidParameterError(f"{len(truth)} labelled images but "
                                    f"{len(detections)} with detections")
    n_img, n_lab = len(truth), sum(len(t) for t in truth)
    flat = sorted(((d[4], i, j) for i, ds in enumerate(detections) for j, d in enumerate(ds)),
                  key=lambda t: (-t[0], t[1], t[2]))
    scores = np.array([s for s, _, _ in flat], np.float64)
    hit = np.zeros(len(flat), bool)
    new_found = np.zeros(len(flat), np.int64)     # labels each detection finds first
    if rule == "iou":
        used = [np.zeros(len(t), bool) for t in truth]
        for k, (_, i, j) in enumerate(flat):
            d = detections[i][j]
            best, arg = min_iou, -1
            for m, lab in enumerate(truth[i]):
                if not used[i][m]:
                    o = box_iou(lab.xywh, d[:4])
                    if o >= best:
                        best, arg = o, m
            if arg >= 0:
                used[i][arg] = True
                hit[k] = True
                new_found[k] = 1
    else:
        seen = [np.zeros(len(t), bool) for t in truth]
        for k, (_, i, j) in enumerate(flat):
            x, y, w, h = detections[i][j][:4]
            cx, cy = (x + w / 2, y + h / 2) if centroids is None else centroids[i][j]
            inside = [lab.contains(cx, cy, grow) for lab in truth[i]]
            hit[k] = any(inside)
            new = [m for m, yes in enumerate(inside) if yes and not seen[i][m]]
            for m in new:
                seen[i][m] = True
            new_found[k] = len(new)
    found = np.cumsum(new_found)
    tp = np.cumsum(hit)
    n = np.arange(1, len(flat) + 1)
    # One point per distinct threshold: the last detection of each score.
    last = np.r_[scores[1:] != scores[:-1], True] if len(flat) else np.zeros(0, bool)
    recall = found / n_lab if n_lab else np.zeros(len(flat))   # reported as None
    precision = tp / np.maximum(n, 1)
    fpi = (n - tp) / max(n_img, 1)
    ap = _average_precision(recall[last], precision[last]) if n_lab else None
    return PRCurve(rule, scores[last], recall[last], precision[last], fpi[last], n_lab, n_img,
                   ap)


def _average_precision(recall: np.ndarray, precision: np.ndarray) -> float:
    """Area under the precision envelope (all-point interpolation)."""
    if len(recall) == 0:
        return 0.0
    r = np.concatenate([[0.0], recall, [recall[-1]]])
    p = np.concatenate([[precision[0]], precision, [0.0]])
    p = np.maximum.accumulate(p[::-1])[::-1]
    return float(np.sum((r[1:] - r[:-1]) * p[1:]))


def operating_point(curve: PRCurve, max_false_per_image: float = 0.3,
                    min_threshold: float = 0.05) -> float:
    """The lowest threshold (most recall), not under ``min_threshold``, whose false
    detections per image stay at or under ``max_false_per_image``; the highest threshold of
    the curve when none does.

    Example:
        >>> from floorsight.eval.labelled import LabelBox
        >>> c = pr_curve([[LabelBox(5, 5, 4, 4)]], [[(3, 3, 4, 4, 0.8), (30, 30, 4, 4, 0.4)]])
        >>> operating_point(c, 0.5)
        0.8

    Args:
        curve: a curve (:func:`pr_curve`).
        max_false_per_image: the most false detections per image allowed.
        min_threshold: thresholds under this are not taken.

    Returns:
        The score threshold.
    """
    ok = (curve.false_per_image <= max_false_per_image) & (curve.thresholds >= min_threshold)
    if not ok.any():
        return float(curve.thresholds[0]) if len(curve.thresholds) else 0.5
    return float(curve.thresholds[np.nonzero(ok)[0][-1]])
