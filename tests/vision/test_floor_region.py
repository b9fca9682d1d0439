"""The floor from the picture alone: synthetic corridor scenes with known answers, and the
real development photos (recall and false detections per image with the 1.4x rule)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from floorsight.errors import InvalidImageError, InvalidParameterError
from floorsight.eval.labelled import LabelBox, box_iou, score_boxes, score_image, summarise
from floorsight.io.images import read_image
from floorsight.io.labels import read_yolo
from floorsight.vision.blobs import find_blobs
from floorsight.vision.floor_region import (
    FloorCandidate,
    FloorRegionParams,
    _join_parts,
    floor_region,
    litter_candidates,
    litter_cues,
    litter_on_floor,
    upright_top,
    vertical_edge_mask,
)
from floorsight.vision.garbage import segment

DEV = Path(__file__).resolve().parents[1] / "data" / "real" / "trashbot_corridor_dev"
WALL, BASEBOARD, FLOOR = (222, 226, 228), (92, 92, 96), (165, 182, 198)   # BGR


def corridor(w: int = 320, h: int = 240, seed: int = 0) -> np.ndarray:
    """A white wall, a dark baseboard (rows 100-111) and a speckled beige floor below."""
    rng = np.random.default_rng(seed)
    img = np.zeros((h, w, 3), np.float64)
    img[:100] = WALL
    img[100:112] = BASEBOARD
    img[112:] = FLOOR
    img += rng.normal(0, 3, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def can(img: np.ndarray, x: int, y: int, w: int = 12, h: int = 22) -> None:
    """A blue can with silver rims and a stripe: (x, y) top-left."""
    cv2.rectangle(img, (x, y), (x + w, y + h), (150, 60, 20), -1)
    cv2.rectangle(img, (x, y), (x + w, y + 3), (200, 200, 200), -1)
    cv2.rectangle(img, (x, y + h - 3), (x + w, y + h), (200, 200, 200), -1)
    cv2.line(img, (x, y + h // 2), (x + w, y + h // 2 - 4), (40, 40, 220), 2)


def centres(img: np.ndarray) -> list[tuple[int, int]]:
    return sorted((round(c.blob.cx), round(c.blob.cy)) for c in litter_on_floor(img))


def test_the_floor_is_the_bottom_coloured_region_and_stops_at_the_baseboard():
    img = corridor()
    r = floor_region(img)
    assert r.floor[200, 160] == 1 and r.floor[150, 10] == 1
    assert r.floor[:112].sum() == 0                  # neither baseboard nor wall
    assert r.hull[:110].sum() == 0
    assert abs(int(np.median(r.top)) - 112) <= 2     # the wall-floor edge, column by column
    assert 0.5 < r.fraction < 0.56                   # 128 of 240 rows
    assert litter_on_floor(img) == []                # an empty floor: nothing


def test_a_wall_reaching_the_bottom_corner_is_not_floor():
    img = corridor()
    # The wall comes down to the bottom-left corner behind a slanted baseboard.
    pts = np.array([[0, 112], [60, 112], [0, 240]], np.int32)
    cv2.fillPoly(img, [pts], WALL)
    cv2.line(img, (60, 112), (0, 240), BASEBOARD, 6)
    r = floor_region(img)
    assert r.floor[200, 8] == 0 and r.floor[200, 200] == 1


def test_a_can_on_the_floor_and_a_can_against_the_baseboard_are_found():
    img = corridor()
    can(img, 150, 170)                  # in the middle of the floor: a hole in it
    can(img, 60, 95, w=14, h=22)        # standing against the baseboard: a notch
    found = centres(img)
    assert len(found) == 2, found
    assert LabelBox(156, 181, 12, 22).contains(*found[1])
    assert LabelBox(67, 106, 14, 22).contains(*found[0])


def test_a_tall_can_against_the_wall_gets_its_whole_box_from_its_sides():
    img = corridor()
    can(img, 60, 70, w=14, h=50)        # rows 70-120: its foot on the floor, the rest up
    truth = (60, 70, 15, 51)            # the wall and the baseboard behind it
    whole = litter_on_floor(img)
    foot = litter_on_floor(img, params=FloorRegionParams(upright_reach=0))
    assert len(whole) == len(foot) == 1
    assert foot[0].blob.bbox[1] > 90    # found from its foot: the box starts at the baseboard
    assert abs(whole[0].blob.bbox[1] - 70) <= 3, whole[0].blob.bbox
    assert box_iou(whole[0].blob.bbox, truth) > box_iou(foot[0].blob.bbox, truth)
    assert whole[0].blob.cy < foot[0].blob.cy           # its centroid moves up with it


def test_the_sides_are_followed_only_while_both_go_on():
    v = np.zeros((60, 40), np.uint8)
    v[10:50, 10] = v[10:50, 20] = 1
    assert upright_top(v, (10, 44, 11, 6), reach=9) == 10
    v[30:33, 20] = 0                    # a three-row gap in one side: still one thing
    assert upright_top(v, (10, 44, 11, 6), reach=9) == 10
    v[26:33, 20] = 0                    # seven rows: the right side ends at row 33
    assert upright_top(v, (10, 44, 11, 6), reach=9) == 33
    assert upright_top(v, (10, 44, 30, 6), reach=9) == 44    # no side at column 39
    img = corridor()
    cv2.line(img, (0, 100), (319, 60), (60, 60, 60), 2)        # a slanting line: not a side
    assert vertical_edge_mask(img)[30:50].sum() == 0


def _part(box: tuple[int, int, int, int], shape=(200, 200)):
    mask = np.zeros(shape, np.uint8)
    x, y, w, h = box
    mask[y : y + h, x : x + w] = 1
    blob = find_blobs(mask)[0]
    return FloorCandidate(blob, "hole"), mask


@pytest.mark.parametrize(("upper", "lower", "joined"), [
    ((50, 40, 30, 30), (48, 76, 34, 30), True),    # 6 rows apart: one can, split by print
    ((60, 40, 15, 30), (48, 76, 34, 30), True),    # the upper part only its right half
    ((50, 40, 30, 30), (48, 82, 34, 30), False),   # 12 rows apart: two things
    ((50, 40, 30, 30), (75, 76, 34, 30), False),   # sharing too few columns
    ((50, 10, 8, 30), (50, 42, 8, 30), False),     # together longer than 4 widths
])
def test_parts_of_one_thing_are_joined_and_separate_things_are_not(upper, lower, joined):
    (a, ma), (b, mb) = _part(upper), _part(lower)
    out, _ = _join_parts([a, b], [ma, mb], [False, False], max_aspect=4.0)
    assert len(out) == (1 if joined else 2)
    if joined:
        assert out[0].blob.area == a.blob.area + b.blob.area
        assert out[0].blob.bbox[1] == upper[1] and sum(out[0].blob.bbox[1::2]) == 106
    else:
        assert out[0] is a and out[1] is b                   # untouched


def test_the_split_cans_of_the_dev_set_are_one_box_each(dev):
    # custom197, 245 and 269: a standing can whose print splits it into an upper and a
    # lower part; each gave two boxes before the parts were joined.
    for name, img, labs in dev:
        if name in ("custom197.jpg", "custom245.jpg", "custom269.jpg"):
            boxes = [c.blob.bbox for c in segment("floor", img).candidates]
            assert len(boxes) == 1, (name, boxes)
            assert score_boxes(labs, boxes).found == [True], (name, boxes)

def lying(img: np.ndarray, x: int, y: int, w: int, h: int) -> None:
    """A blue bottle lying on its side, its cap silver: (x, y) top-left."""
    cv2.rectangle(img, (x, y), (x + w, y + h), (150, 60, 20), -1)
    cv2.rectangle(img, (x, y), (x + 3, y + h), (200, 200, 200), -1)
    cv2.line(img, (x + w // 2, y), (x + w // 2 - 4, y + h), (40, 40, 220), 2)


def test_a_thing_whose_sides_do_not_go_on_keeps_its_box_and_area():
    img = corridor()
    can(img, 150, 170)                                       # on the open floor
    lying(img, 60, 98, 48, 16)                               # lying against the baseboard
    grown = litter_on_floor(img)
    found = litter_on_floor(img, params=FloorRegionParams(upright_reach=0))
    assert [(c.blob.bbox, c.blob.area) for c in grown] == \
        [(c.blob.bbox, c.blob.area) for c in found] and len(found) == 2


@pytest.mark.parametrize("wall", ["tiles", "radiator", "door"])
def test_a_lying_thing_in_front_of_vertical_lines_on_the_wall_does_not_grow(wall):
    img = corridor()
    if wall == "tiles":
        for cx in range(5, 320, 18):
            cv2.line(img, (cx, 0), (cx, 99), (150, 150, 150), 1)
    elif wall == "radiator":                 # many vertical fins that end at its top
        cv2.rectangle(img, (80, 40), (170, 90), (200, 200, 200), -1)
        for cx in range(82, 170, 6):
            cv2.line(img, (cx, 42), (cx, 88), (120, 120, 120), 1)
    else:
        cv2.rectangle(img, (95, 10), (150, 99), (60, 90, 120), 3)
    lying(img, 100, 98, 48, 16)
    found = litter_on_floor(img)
    assert len(found) == 1 and found[0].blob.bbox[1] >= 90, [c.blob.bbox for c in found]


def test_the_sides_of_a_wall_pattern_that_go_on_past_the_reach_are_not_a_thing():
    v = np.zeros((120, 40), np.uint8)
    v[:, 10] = v[:, 20] = 1                  # two lines from the top of the picture down
    assert upright_top(v, (10, 100, 11, 10), reach=4) == 100
    assert upright_top(v, (10, 100, 3, 10), reach=4) == 100   # too narrow for two sides


def test_two_cans_one_above_the_other_stay_two():
    img = corridor()
    can(img, 150, 200, w=16, h=28)           # a near can
    can(img, 152, 172, w=12, h=18)           # a farther one just above it, 10 px apart
    found = litter_on_floor(img)
    assert len(found) == 2, [c.blob.bbox for c in found]


def test_things_on_the_wall_are_not_on_the_floor():
    img = corridor()
    cv2.rectangle(img, (200, 30), (230, 60), (30, 160, 230), -1)   # a notice on the wall
    cv2.putText(img, "EXIT", (40, 50), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (20, 20, 200), 2)
    assert centres(img) == []


def test_a_large_plain_patch_has_no_edges_inside_and_is_not_litter():
    params = FloorRegionParams(max_area_frac=0.05)
    plain = corridor()
    cv2.rectangle(plain, (100, 160), (150, 200), (120, 120, 150), -1)   # a mat: one colour
    textured = corridor()
    rng = np.random.default_rng(1)
    patch = rng.integers(0, 255, (11, 13, 3)).astype(np.uint8)
    textured[160:201, 100:151] = cv2.resize(patch, (51, 41), interpolation=cv2.INTER_NEAREST)
    outcomes = []
    for img in (plain, textured):
        r = floor_region(img, params)
        found, _, rejected = litter_candidates(img, r, litter_cues(img, r, params), params)
        outcomes.append((len(found), rejected["no_edges"]))
    assert outcomes == [(0, 1), (1, 0)]


def test_items_cut_by_the_side_of_the_picture_are_left_for_another_view():
    img = corridor()
    can(img, 0, 170)
    assert centres(img) == []


def test_segment_floor_photo_alone_reports_the_floor_region_as_a_step_image():
    img = corridor()
    can(img, 150, 170)
    seg = segment("floor", img, keep_steps=True)
    assert len(seg.candidates) == 1
    assert {"f2_floor_region", "f2b_floor_extent", "f6_hole", "f8_final"} <= set(seg.steps)
    assert seg.steps["f2_floor_region"].shape == img.shape[:2]
    assert seg.steps["f2_floor_region"][200, 20] == 255
    assert seg.steps["f2_floor_region"][50, 20] == 0


def test_bad_input_and_parameters():
    with pytest.raises(InvalidImageError):
        floor_region(np.zeros((20, 20), np.uint8))
    with pytest.raises(InvalidParameterError, match="chroma_tol"):
        FloorRegionParams(chroma_tol=float("nan"))
    with pytest.raises(InvalidParameterError, match="seed_rows"):
        FloorRegionParams(seed_rows=1.5)


# ----------------------------------------------------------------- real photos ----


def dev_set() -> list[tuple[str, np.ndarray, list[LabelBox]]]:
    out = []
    for p in sorted((DEV / "images").glob("*.jpg")):
        img = read_image(p)
        out.append((p.name, img, read_yolo(DEV / "labels" / f"{p.stem}.txt",
                                           img.shape[1], img.shape[0])))
    return out


@pytest.fixture(scope="module")
def dev() -> list[tuple[str, np.ndarray, list[LabelBox]]]:
    data = dev_set()
    assert len(data) == 30, "tests/data/real/trashbot_corridor_dev is incomplete"
    return data


def run_set(data, transform=lambda img, labs: (img, labs), by_box=False):
    scores = []
    for _, img, labs in data:
        img, labs = transform(img, labs)
        seg = segment("floor", img)
        if by_box:
            scores.append(score_boxes(labs, [c.blob.bbox for c in seg.candidates]))
        else:
            scores.append(score_image(labs, [(c.blob.cx, c.blob.cy) for c in seg.candidates]))
    return summarise(scores)


def test_dev_set_photo_alone_recall_and_false_detections(dev):
    m = run_set(dev)
    assert m.recall >= 0.85 and m.false_per_image <= 0.5, m
    boxes = run_set(dev, by_box=True)               # 0.80 / 0.77; 0.57 / 0.50 from feet
    assert boxes.recall >= 0.7 and boxes.precision >= 0.65, boxes
    thesis = summarise([score_image(labs, [(b.cx, b.cy) for b in segment("thesis", img).blobs])
                        for _, img, labs in dev])
    assert thesis.false_per_image > 5 * max(m.false_per_image, 0.1)   # what it fixes


def _flip(img, labs):
    w = img.shape[1]
    return img[:, ::-1].copy(), [replace(b, cx=w - 1 - b.cx) for b in labs]


def _shrink(img, labs, s=0.8):
    out = cv2.resize(img, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
    return out, [LabelBox(b.cx * s, b.cy * s, b.w * s, b.h * s) for b in labs]


def _darker(img, labs):
    return np.clip(img.astype(np.int16) - 25, 0, 255).astype(np.uint8), labs


@pytest.mark.parametrize("transform", [_flip, _shrink, _darker],
                         ids=["flipped", "rescaled-0.8", "darker-25"])
def test_dev_set_holds_on_flipped_rescaled_and_darker_photos(dev, transform):
    m = run_set(dev, transform)
    assert m.recall >= 0.85 and m.false_per_image <= 0.5, m
    assert run_set(dev, transform, by_box=True).recall >= 0.7
