"""The precision-recall picture of an evaluation: one curve per pipeline, its operating
point marked, AP in the legend; beside it, recall against false detections per image (what
a cleaning robot's user feels: items found against items to check).

Example:
    >>> import tempfile, os
    >>> from floorsight.eval.curves import pr_curve
    >>> from floorsight.eval.labelled import LabelBox
    >>> c = pr_curve([[LabelBox(5, 5, 4, 4)]], [[(3, 3, 4, 4, 0.8), (30, 30, 4, 4, 0.4)]])
    >>> p = os.path.join(tempfile.mkdtemp(), "pr.png")
    >>> pr_figure({"learned": (c, c)}, {"learned": 0.8}, p)
    >>> open(p, "rb").read(4)
    b'\\x89PNG'
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from floorsight.eval.curves import PRCurve
from floorsight.viz.save import save_figure


def pr_figure(curves: dict[str, tuple[PRCurve, PRCurve]], operating: dict[str, float],
              path: str | Path, title: str = "") -> None:
    """Save the picture (see the module doc).

    Args:
        curves: per pipeline, its (IoU 0.5, centroid rule) curves.
        operating: per pipeline, the score threshold it runs at.
        path: the PNG to write (atomically).
        title: the figure's title.
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, (name, (iou, cen)) in enumerate(curves.items()):
        colour = f"C{k}"
        if len(iou.thresholds) == 0:
            continue
        ap = "n/a" if iou.ap is None else f"{iou.ap:.2f}"
        ax1.plot(np.r_[0, iou.recall], np.r_[iou.precision[0], iou.precision], colour,
                 label=f"{name} (AP50 {ap}, IoU 0.5)")
        ax1.plot(cen.recall, cen.precision, colour, ls="--", alpha=0.7,
                 label=f"{name} (centroid in box)")
        ax2.plot(cen.false_per_image, cen.recall, colour, label=name)
        thr = operating.get(name)
        if thr is not None:
            at_iou, at_cen = iou.at(thr), cen.at(thr)
            if at_iou["recall"] is not None and at_iou["precision"] is not None:
                ax1.plot([at_iou["recall"]], [at_iou["precision"]], "o", color=colour)
            if at_cen["recall"] is not None:
                ax2.plot([at_cen["false_per_image"]], [at_cen["recall"]], "o", color=colour)
                ax2.annotate(f"score >= {thr:.2f}", (at_cen["false_per_image"] or 0.0,
                                                     at_cen["recall"] or 0.0),
                             textcoords="offset points", xytext=(5, -12 - 11 * k),
                             fontsize=8, color=colour)
    ax1.set(xlabel="recall", ylabel="precision", xlim=(0, 1.02), ylim=(0, 1.02),
            title="precision-recall (dot: operating point)")
    ax2.set(xlabel="false detections per image", ylabel="recall (centroid in box)",
            ylim=(0, 1.02), title="recall against false detections")
    ax2.set_xscale("symlog", linthresh=1.0)
    ax2.set_xlim(left=0)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower left" if ax is ax1 else "lower right")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
