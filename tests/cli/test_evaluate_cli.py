"""``floorsight evaluate`` as a user runs it, on real labelled photos."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import pytest

from tests.cli.test_cli import run

DEV = Path(__file__).resolve().parents[1] / "data" / "real" / "trashbot_corridor_dev"
SOME = ["custom13", "custom37", "custom125", "custom181"]


@pytest.fixture
def small_set(tmp_path):
    img, lab = tmp_path / "images", tmp_path / "labels"
    img.mkdir()
    lab.mkdir()
    for n in SOME:
        shutil.copy(DEV / "images" / f"{n}.jpg", img)
        shutil.copy(DEV / "labels" / f"{n}.txt", lab)
    return img, lab


def test_evaluate_prints_both_pipelines_and_writes_json_and_contact_sheets(capsys, small_set,
                                                                           tmp_path):
    img, lab = small_set
    out = tmp_path / "ev"
    code, text, err = run(capsys, "evaluate", str(img), "--labels", str(lab), "--out", str(out))
    assert code == 0, err
    lines = text.splitlines()
    assert "4 image(s), 4 label(s)" in lines[0]
    floor_row = next(x for x in lines if x.startswith("floor"))
    thesis_row = next(x for x in lines if x.startswith("thesis"))
    assert "(for comparison)" in thesis_row
    data = json.loads((out / "evaluation.json").read_text())
    m = data["metrics"]
    assert set(m) == {"floor", "thesis", "learned"} and m["floor"]["images"] == 4
    assert f"{m['floor']['recall']:.2f}" in floor_row
    assert f"{m['thesis']['false_per_image']:.2f}" in thesis_row
    assert "R@IoU.5" in text and f"{m['floor']['recall_iou50']:.2f}" in floor_row
    per = {Path(r["image"]).stem: r for r in data["images"]}
    assert set(per) == set(SOME)
    assert m["floor"]["found"] >= 3 and 0 < m["floor"]["recall_iou50"] <= 1
    assert m["floor"]["recall_iou50"] == pytest.approx(
        sum(sum(r["floor"]["labels_found_iou50"]) for r in per.values()) / 4)
    assert all(isinstance(d["found_label_iou50"], bool) for r in per.values()
               for d in r["floor"]["detections"])
    assert per["custom13"]["floor"]["labels_found"] == [True]       # a near standing can
    assert m["floor"]["found"] == sum(sum(r["floor"]["labels_found"]) for r in per.values())
    assert m["floor"]["false_detections"] == sum(r["floor"]["false_detections"]
                                                 for r in per.values())
    assert m["thesis"]["false_detections"] > m["floor"]["false_detections"]
    sheet = cv2.imread(str(out / "contact_sheet.png"))
    assert sheet is not None and sheet.shape[1] == 4 * 256
    assert (out / "contact_sheet_thesis.png").exists()
    page = (out / "report.html").read_text()
    assert 'src="contact_sheet.png"' in page and 'src="contact_sheet_thesis.png"' in page
    assert f'data-key="floor.recall" data-value="{m["floor"]["recall"]!r}"' in page
    # every pipeline's detections are scored; AP and the curve are written and drawn
    assert 'src="pr_curve.png"' in page and cv2.imread(str(out / "pr_curve.png")) is not None
    for p in ("floor", "thesis", "learned"):
        assert all(0 <= d["score"] <= 1 for r in per.values() for d in r[p]["detections"])
        c = data["curves"][p]["iou"]
        assert 0 <= c["ap"] <= 1 and c["labels"] == 4
    learned = [d["score"] for r in per.values() for d in r["learned"]["detections"]]
    assert learned and min(learned) >= m["learned"]["operating_point"] > 0
    assert m["learned"]["found"] >= 3


def test_evaluate_coco_labels_and_the_thesis_pipeline(capsys, small_set, tmp_path):
    img, _ = small_set
    coco = {"images": [{"id": 1, "file_name": "custom13.jpg"}],
            "annotations": [{"image_id": 1, "bbox": [209, 77, 74, 153]}]}
    p = tmp_path / "c.json"
    p.write_text(json.dumps(coco))
    code, text, err = run(capsys, "evaluate", str(img / "custom13.jpg"), "--labels", str(p),
                          "--format", "coco", "--pipeline", "thesis", "--out",
                          str(tmp_path / "o"), "--json")
    assert code == 0, err
    data = json.loads(text)
    assert data["pipeline"] == "thesis" and list(data["metrics"]) == ["thesis", "floor", "learned"]
    assert data["metrics"]["floor"]["recall"] == 1.0


def test_evaluate_counts_images_without_a_label_file_as_empty(capsys, small_set, tmp_path):
    img, lab = small_set
    (lab / "custom37.txt").unlink()
    code, text, _ = run(capsys, "evaluate", str(img), "--labels", str(lab), "--out",
                        str(tmp_path / "o"))
    assert code == 0 and "1 without a label file" in text and "3 label(s)" in text


def test_evaluate_warns_of_images_a_coco_file_does_not_list(capsys, small_set, tmp_path):
    img, _ = small_set
    p = tmp_path / "c.json"
    p.write_text(json.dumps({"images": [{"id": 1, "file_name": "custom13.jpg"}],
                             "annotations": [{"image_id": 1, "bbox": [209, 77, 74, 153]}]}))
    code, text, err = run(capsys, "evaluate", str(img), "--labels", str(p), "--format",
                          "coco", "--out", str(tmp_path / "o"))
    assert code == 0, err
    assert "warning: 3 not in the COCO file's images" in " ".join(text.split())


def test_evaluate_bad_input_is_one_line(capsys, small_set, tmp_path):
    img, lab = small_set
    (tmp_path / "bad").mkdir()
    shutil.copy(img / "custom13.jpg", tmp_path / "bad")
    (tmp_path / "badlab").mkdir()
    (tmp_path / "badlab" / "custom13.txt").write_text("0 0.5 0.5 2 0.1\n")
    cases = [
        ([str(tmp_path / "bad"), "--labels", str(tmp_path / "badlab")], "custom13.txt:1:"),
        ([str(img), "--labels", str(lab), "--format", "voc"], "allowed yolo, coco"),
        ([str(img), "--labels", str(lab), "--pipeline", "magic"], "allowed floor, thesis, learned"),
        ([str(img), "--labels", str(lab), "--format", "coco"], "not a folder"),
        ([str(tmp_path / "nothing"), "--labels", str(lab)], "no such file or folder"),
        ([str(lab), "--labels", str(lab)], "no images"),
        ([str(img), "--labels", str(img)], "labels none of the 4 image(s)"),   # wrong folder
    ]
    for argv, words in cases:
        code, _, err = run(capsys, "evaluate", *argv, "--out", str(tmp_path / "o"))
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, (argv, err)
