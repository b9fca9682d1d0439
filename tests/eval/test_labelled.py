"""The labelled-image scoring rules: a label is found by a detection centroid inside its box
grown 1.4x about its centre, every detection finding no label is false; and the stricter one
to one match by box overlap (intersection over union at least 0.5)."""

from __future__ import annotations

import pytest

from floorsight.errors import InvalidParameterError
from floorsight.eval.labelled import LabelBox, box_iou, score_boxes, score_image, summarise

BOX = LabelBox(100, 50, 20, 10)     # grown 1.4x: x 86..114, y 43..57


@pytest.mark.parametrize(("point", "inside"), [
    ((113.9, 50), True), ((114.1, 50), False),     # right edge of the grown box
    ((86.1, 50), True), ((85.9, 50), False),       # left edge
    ((100, 56.9), True), ((100, 57.1), False),     # bottom edge (height grows too)
    ((113.9, 56.9), True), ((111, 42.5), False),
])
def test_the_label_box_grows_1_4_times_about_its_centre(point, inside):
    assert score_image([BOX], [point]).found == [inside]
    assert BOX.contains(*point) is inside


def test_outside_the_label_box_but_inside_the_grown_box_is_a_hit():
    s = score_image([BOX], [(112.0, 50.0)])       # 2 px outside the drawn box
    assert s.found == [True] and s.hits == [True] and s.false_detections == 0
    assert score_image([BOX], [(112.0, 50.0)], grow=1.0).found == [False]


def test_every_detection_that_finds_no_label_is_false_and_two_on_one_label_both_hit():
    other = LabelBox(300, 200, 30, 30)
    s = score_image([BOX, other], [(100, 50), (101, 51), (10, 10), (500, 500)])
    assert s.found == [True, False]
    assert s.hits == [True, True, False, False] and s.false_detections == 2


def test_totals_over_images():
    scores = [score_image([BOX], [(100, 50), (0, 0)]), score_image([BOX], []),
              score_image([], [(5, 5)])]
    m = summarise(scores)
    assert (m.images, m.labels, m.found, m.detections, m.false_detections) == (3, 2, 1, 3, 2)
    assert m.recall == 0.5 and m.precision == pytest.approx(1 / 3)
    assert m.false_per_image == pytest.approx(2 / 3)
    assert m.to_dict()["false_per_image"] == pytest.approx(2 / 3)
    empty = summarise([])
    assert (empty.recall, empty.precision, empty.false_per_image) == (None, 1.0, 0.0)


def test_grow_must_be_positive():
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(InvalidParameterError, match="grow"):
            score_image([BOX], [(1, 1)], grow=bad)


def test_box_overlap_is_intersection_over_union():
    assert box_iou((0, 0, 10, 10), (0, 0, 10, 10)) == 1.0
    assert box_iou((0, 0, 10, 10), (20, 0, 10, 10)) == 0.0
    assert box_iou((0, 0, 10, 10), (0, 0, 10, 5)) == 0.5
    assert box_iou((0, 0, 0, 0), (0, 0, 0, 0)) == 0.0


def test_by_overlap_a_thing_found_as_two_boxes_counts_once_and_a_small_box_misses():
    truth = [BOX]                                  # x 90..110, y 45..55
    halves = [(90, 45, 20, 5), (90, 50, 20, 5)]    # upper and lower half: IoU 0.5 each
    s = score_boxes(truth, halves)
    assert s.found == [True] and s.hits == [True, False]
    assert score_image(truth, [(100, 47.5), (100, 52.5)]).hits == [True, True]  # centroids
    small = score_boxes(truth, [(90, 50, 20, 4)])  # the lower 40 %: found by its centroid
    assert small.found == [False] and small.false_detections == 1
    assert score_image(truth, [(100, 52)]).found == [True]


def test_by_overlap_each_label_takes_its_best_box():
    a, b = LabelBox(50, 50, 20, 20), LabelBox(62, 50, 20, 20)
    s = score_boxes([a, b], [(52, 40, 20, 20), (41, 40, 20, 20)])
    assert s.found == [True, True] and s.hits == [True, True]
    assert summarise([s]).precision == 1.0


def test_by_overlap_the_best_pair_is_matched_first():
    # Box 0 overlaps label 0 by 0.74 and label 1 by 0.82; box 1 label 0 by 0.67 and label 1
    # by 0.38. Matching label 0 first to its best box (0) would leave label 1 with nothing.
    a, b = LabelBox(10, 10, 20, 20), LabelBox(15, 10, 20, 20)
    boxes = [(3, 0, 20, 20), (-4, 0, 20, 20)]
    assert [round(box_iou(lab.xywh, bx), 2) for lab in (a, b) for bx in boxes] == \
        [0.74, 0.67, 0.82, 0.38]
    s = score_boxes([a, b], boxes)
    assert s.found == [True, True] and s.hits == [True, True]


def test_min_iou_must_be_in_range():
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(InvalidParameterError, match="min_iou"):
            score_boxes([BOX], [], min_iou=bad)
