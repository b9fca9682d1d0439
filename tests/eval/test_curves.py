"""Precision-recall curves and AP: the rules, the edge cases, and that scores order the
operating points (a higher threshold never finds more or flags more)."""

import numpy as np
import pytest

from floorsight.errors import InvalidParameterError
from floorsight.eval.curves import operating_point, pr_curve
from floorsight.eval.labelled import LabelBox, score_image, summarise


def _scene(seed: int, images: int = 20):
    rng = np.random.default_rng(seed)
    truth, dets = [], []
    for _ in range(images):
        labs = [LabelBox(float(rng.uniform(20, 300)), float(rng.uniform(20, 200)), 20, 20)
                for _ in range(int(rng.integers(0, 4)))]
        ds = []
        for lab in labs:
            if rng.random() < 0.8:     # found, with a box near the label
                ds.append((lab.cx - 10 + rng.normal(0, 2), lab.cy - 10 + rng.normal(0, 2),
                           20, 20, float(rng.uniform(0.3, 1.0))))
        for _ in range(int(rng.integers(0, 3))):   # false ones, mostly low scores
            ds.append((float(rng.uniform(0, 300)), float(rng.uniform(0, 200)), 15, 15,
                       float(rng.uniform(0.0, 0.6))))
        truth.append(labs)
        dets.append(ds)
    return truth, dets


def test_perfect_detections_have_ap_one_and_false_ones_before_lower_it():
    truth = [[LabelBox(50, 50, 20, 20)], [LabelBox(80, 80, 10, 10)]]
    good = [[(40, 40, 20, 20, 0.9)], [(75, 75, 10, 10, 0.8)]]
    assert pr_curve(truth, good).ap == pytest.approx(1.0)
    worse = [[(40, 40, 20, 20, 0.9), (0, 0, 5, 5, 0.95)], [(75, 75, 10, 10, 0.8)]]
    assert pr_curve(truth, worse).ap < 0.9
    after = [[(40, 40, 20, 20, 0.9), (0, 0, 5, 5, 0.1)], [(75, 75, 10, 10, 0.8)]]
    assert pr_curve(truth, after).ap == pytest.approx(1.0)


def test_iou_rule_counts_one_match_per_label_and_the_centroid_rule_any_hit():
    truth = [[LabelBox(50, 50, 20, 20)]]
    twice = [[(40, 40, 20, 20, 0.9), (41, 41, 20, 20, 0.8)]]
    iou = pr_curve(truth, twice, "iou")
    cen = pr_curve(truth, twice, "centroid")
    assert iou.precision[-1] == pytest.approx(0.5)          # the second box is false
    assert cen.precision[-1] == pytest.approx(1.0)          # both centroids are in the box
    assert iou.recall[-1] == cen.recall[-1] == 1.0


def test_no_labels_gives_no_recall_and_no_ap():
    c = pr_curve([[], []], [[(0, 0, 5, 5, 0.5)], []])
    assert c.ap is None and c.labels == 0
    assert c.at(0.4)["recall"] is None and c.at(0.4)["false_per_image"] == 0.5
    assert summarise([score_image([], [(1.0, 1.0)])]).recall is None


@pytest.mark.parametrize("seed", range(5))
def test_scores_are_monotone_with_the_operating_point(seed):
    truth, dets = _scene(seed)
    for rule in ("iou", "centroid"):
        c = pr_curve(truth, dets, rule)
        assert (np.diff(c.thresholds) < 0).all()              # one point per threshold
        assert (np.diff(c.recall) >= 0).all()                  # lower threshold: more found
        assert (np.diff(c.false_per_image) >= 0).all()         # ... and more false
    # the curve's centroid numbers at a threshold are those of scoring only what passes
    c = pr_curve(truth, dets, "centroid")
    for thr in (0.2, 0.5, 0.8):
        kept = [[d for d in ds if d[4] >= thr] for ds in dets]
        m = summarise([score_image(t, [(d[0] + d[2] / 2, d[1] + d[3] / 2) for d in k])
                       for t, k in zip(truth, kept, strict=True)])
        at = c.at(thr)
        assert at["recall"] == pytest.approx(m.recall)
        assert at["false_per_image"] == pytest.approx(m.false_per_image)


def test_operating_point_is_the_lowest_threshold_within_the_false_budget():
    truth, dets = _scene(3)
    c = pr_curve(truth, dets, "centroid")
    thr = operating_point(c, 0.3)
    assert c.at(thr)["false_per_image"] <= 0.3
    lower = c.thresholds[c.thresholds < thr]
    if len(lower):
        assert c.at(float(lower[0]))["false_per_image"] > 0.3


def test_bad_arguments_are_refused():
    with pytest.raises(InvalidParameterError, match="rule"):
        pr_curve([[]], [[]], "nope")
    with pytest.raises(InvalidParameterError, match="labelled images"):
        pr_curve([[]], [])
