"""YOLO and COCO label readers: boxes in pixels; malformed files name the file and line."""

from __future__ import annotations

import json

import pytest

from floorsight.errors import LabelError
from floorsight.eval.labelled import LabelBox
from floorsight.io.labels import read_coco, read_yolo


def test_yolo_boxes_are_denormalised_and_blank_lines_skipped(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("0 0.5 0.25 0.125 0.25\n\n  \n3 0.0 1.0 1.0 0.5\n")
    assert read_yolo(p, 512, 384) == [LabelBox(256.0, 96.0, 64.0, 96.0, 0),
                                      LabelBox(0.0, 384.0, 512.0, 192.0, 3)]
    (tmp_path / "empty.txt").write_text("")
    assert read_yolo(tmp_path / "empty.txt", 10, 10) == []


@pytest.mark.parametrize(("line", "words"), [
    ("0 0.5 0.5 0.1", "expected 'class cx cy w h'"),
    ("0 0.5 0.5 0.1 0.1 0.9", "expected 'class cx cy w h'"),
    ("zero 0.5 0.5 0.1 0.1", "not numbers"),
    ("0.5 0.5 0.5 0.1 0.1", "not numbers"),
    ("0 0.5 nan 0.1 0.1", "not finite"),
    ("0 1.5 0.5 0.1 0.1", "normalised"),
    ("0 0.5 0.5 0 0.1", "normalised"),
    ("0 0.5 0.5 0.1 -0.1", "normalised"),
])
def test_yolo_bad_lines_name_file_and_line(tmp_path, line, words):
    p = tmp_path / "bad.txt"
    p.write_text(f"0 0.5 0.5 0.1 0.1\n{line}\n")
    with pytest.raises(LabelError, match=words) as err:
        read_yolo(p, 100, 100)
    assert f"{p}:2:" in str(err.value)


def test_yolo_missing_file(tmp_path):
    with pytest.raises(LabelError, match="cannot read"):
        read_yolo(tmp_path / "nope.txt", 10, 10)


def coco(tmp_path, images, annotations):
    p = tmp_path / "labels.json"
    p.write_text(json.dumps({"images": images, "annotations": annotations}))
    return p


def test_coco_boxes_by_file_name(tmp_path):
    p = coco(tmp_path,
             [{"id": 1, "file_name": "sub/a.jpg"}, {"id": 2, "file_name": "b.jpg"}],
             [{"image_id": 1, "bbox": [10, 20, 30, 40], "category_id": 5},
              {"image_id": 1, "bbox": [0, 0, 2, 2]}])
    labels = read_coco(p)
    assert labels == {"a.jpg": [LabelBox(25.0, 40.0, 30.0, 40.0, 5),
                                LabelBox(1.0, 1.0, 2.0, 2.0, 0)], "b.jpg": []}


@pytest.mark.parametrize(("images", "annotations", "words"), [
    ([{"id": 1}], [], r"images\[0\] needs 'id' and 'file_name'"),
    ([{"id": 1, "file_name": "a"}], [{"bbox": [0, 0, 1, 1]}], r"annotations\[0\] needs"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 9, "bbox": [0, 0, 1, 1]}], "not in 'images'"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 1, "bbox": [0, 0, 1]}], "bbox must be"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 1, "bbox": [0, 0, 0, 1]}], "bbox must be"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 1, "bbox": [0, "x", 1, 1]}], "bbox must be"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 1, "bbox": [0, 0, 10**400, 1]}],
     "bbox must be"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": 1, "bbox": [0, 0, 1e12, 1]}], "under 1e9"),
    ([{"id": [1], "file_name": "a"}], [], "id must be a number or a string"),
    ([{"id": 1, "file_name": None}], [], "file_name must be a file name"),
    ([{"id": 1, "file_name": ""}], [], "file_name must be a file name"),
    ([{"id": 1, "file_name": "a"}, {"id": 1, "file_name": "b"}], [], "used twice"),
    ([{"id": 1, "file_name": "a"}], [{"image_id": [1], "bbox": [0, 0, 1, 1]}],
     "not in 'images'"),
])
def test_coco_bad_entries_name_file_and_entry(tmp_path, images, annotations, words):
    p = coco(tmp_path, images, annotations)
    with pytest.raises(LabelError, match=words) as err:
        read_coco(p)
    assert str(p) in str(err.value)


def test_coco_not_json_or_not_coco(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("{\n  'images': ")
    with pytest.raises(LabelError, match=r"x.json:\d+: not JSON"):
        read_coco(p)
    p.write_text("[]")
    with pytest.raises(LabelError, match="'images' and 'annotations'"):
        read_coco(p)


def test_label_files_that_are_not_utf8_text_are_one_error_and_a_bom_is_fine(tmp_path):
    p = tmp_path / "a.txt"
    p.write_bytes(b"0 0.5 0.5 \xff\xfe 0.1\n")
    with pytest.raises(LabelError, match="not a UTF-8 text file"):
        read_yolo(p, 10, 10)
    p.write_bytes("\ufeff0 0.5 0.5 0.1 0.1\n".encode())
    assert read_yolo(p, 10, 10) == [LabelBox(5.0, 5.0, 1.0, 1.0, 0)]
    j = tmp_path / "c.json"
    j.write_bytes(b"\x89PNG\r\n\x1a\n")
    with pytest.raises(LabelError, match="not a UTF-8 text file"):
        read_coco(j)
    j.write_text("[" * 100000 + "]" * 100000)
    with pytest.raises(LabelError, match=r"c\.json"):
        read_coco(j)
