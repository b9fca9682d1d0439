"""``floorsight dataset make``: the files it writes, labels that agree with the simulator's
truth, determinism, clean images and the options it refuses."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import mujoco
import numpy as np
import pytest

from floorsight.io.labels import read_coco, read_yolo
from floorsight.sim.dataset import DatasetMaker, make_dataset, min_pixels, tight_box
from tests.cli.test_cli import run

W, H = 160, 120


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Six images at 160 x 120 made by the command, one of them clean."""
    out = tmp_path_factory.mktemp("ds") / "set"
    code = None
    try:
        from floorsight.cli.main import main

        main(["dataset", "make", "coloured_pillars", "supermarket_aisle", "--n", "6",
              "--size", f"{W}x{H}", "--out", str(out), "--seed", "5"])
    except SystemExit as exc:
        code = exc.code
    assert code in (None, 0)
    return out


def test_the_command_writes_images_labels_masks_coco_and_the_record(made: Path) -> None:
    names = [f"{i:06d}" for i in range(6)]
    assert sorted(p.name for p in (made / "images").iterdir()) == [f"{n}.jpg" for n in names]
    assert sorted(p.name for p in (made / "labels").iterdir()) == [f"{n}.txt" for n in names]
    assert sorted(p.name for p in (made / "masks").iterdir()) == [f"{n}.png" for n in names]
    record = json.loads((made / "dataset.json").read_text())
    assert record["seed"] == 5 and record["n"] == 6 and record["size"] == [W, H]
    assert record["worlds"] == ["coloured_pillars", "supermarket_aisle"]
    assert record["command"].startswith("floorsight dataset make coloured_pillars")
    first = record["images"][0]
    for key in ("floor", "camera", "lights", "post", "items"):
        assert key in first
    assert {"kind", "glossy", "span_m"} <= set(first["floor"])
    assert {"height_m", "pitch_deg", "fovy_deg", "roll_deg"} <= set(first["camera"])
    assert 1 <= first["lights"]["count"] <= 4
    coco = read_coco(made / "coco.json")
    total = 0
    for n in names:
        img = cv2.imread(str(made / "images" / f"{n}.jpg"))
        mask = cv2.imread(str(made / "masks" / f"{n}.png"), cv2.IMREAD_UNCHANGED)
        assert img.shape == (H, W, 3) and mask.dtype == np.uint16 and mask.shape == (H, W)
        boxes = read_yolo(made / "labels" / f"{n}.txt", W, H)
        assert int(mask.max()) == len(boxes)
        assert len(coco[f"{n}.jpg"]) == len(boxes)
        total += len(boxes)
        for k, (yolo, c) in enumerate(zip(boxes, coco[f"{n}.jpg"], strict=True), start=1):
            x, y, w, h = tight_box(mask == k)
            # YOLO's box is the tight box of its mask id (pixels are 1 x 1)
            assert (yolo.cx - yolo.w / 2, yolo.cy - yolo.h / 2, yolo.w, yolo.h) == \
                pytest.approx((x, y, w, h), abs=1e-3)
            assert (c.cx, c.cy, c.w, c.h) == pytest.approx((yolo.cx, yolo.cy, yolo.w, yolo.h),
                                                           abs=1e-3)
            assert yolo.cls == 0 and c.cls == 1
    assert total == record["labelled_items"] > 0
    ann = json.loads((made / "coco.json").read_text())
    assert ann["categories"] == [{"id": 1, "name": "litter", "supercategory": "litter"}]
    assert all(a["iscrowd"] == 0 and a["area"] > 0 for a in ann["annotations"])


def test_a_clean_image_has_an_empty_label_file_and_mask(made: Path) -> None:
    record = json.loads((made / "dataset.json").read_text())
    clean = [im["file"][:-4] for im in record["images"] if im["clean"]]
    assert len(clean) == 1 == record["clean_images"]      # round(6 * 0.15)
    assert (made / "labels" / f"{clean[0]}.txt").read_text() == ""
    mask = cv2.imread(str(made / "masks" / f"{clean[0]}.png"), cv2.IMREAD_UNCHANGED)
    assert not mask.any()
    assert record["images"][int(clean[0])]["placed"] == 0


def test_the_labels_agree_with_the_simulators_truth() -> None:
    """Every labelled item is a litter geom; no distractor or world geom is in a mask; the
    centre of a fully visible item projects into its box."""
    seen_distractor = False
    projected = 0
    with DatasetMaker(["supermarket_aisle", "line_following"], (W, H), seed=11,
                      texture_size=256) as maker:
        for i in range(8):
            s = maker.sample(i)
            scene = maker.scene(i % 2)
            m = scene.model
            seen_distractor |= bool(np.isin(s.geom_ids, list(scene.distractor_ids)).any())
            T_cw = np.linalg.inv(s.T_world_camera)
            for it in s.items:
                assert set(it.geoms) <= scene.litter_ids and it.geoms
                for g in it.geoms:
                    name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)
                    assert name.startswith("litter_")
                if it.label is None:
                    continue
                sel = s.mask == it.label + 1
                assert sel.sum() == it.visible_px >= min_pixels(W, H)
                # every mask pixel is one of this item's geoms in the render
                assert set(np.unique(s.geom_ids[sel])) <= set(it.geoms)
                x, y, w, h = s.boxes[it.label]
                inside = x > 0 and y > 0 and x + w < W and y + h < H
                if it.visible_fraction >= 0.9 and inside:
                    p = T_cw[:3, :3] @ np.array(it.centre) + T_cw[:3, 3]
                    u = s.camera.fx * p[0] / p[2] + s.camera.cx
                    v = s.camera.fy * p[1] / p[2] + s.camera.cy
                    assert x - 1 <= u <= x + w and y - 1 <= v <= y + h, (i, it.kind)
                    projected += 1
            # no distractor and no world geom is ever labelled
            labelled = s.geom_ids[s.mask > 0]
            assert not np.isin(labelled, list(scene.distractor_ids)).any()
            assert np.isin(labelled, list(scene.litter_ids)).all()
            # litter that the label rule left out is not in the mask either
            for it in s.items:
                if it.label is None:
                    assert not np.isin(s.geom_ids[s.mask > 0], it.geoms).any()
    assert seen_distractor and projected >= 5


@pytest.mark.slow
def test_the_same_seed_gives_the_same_dataset(tmp_path: Path) -> None:
    def labels(folder: Path) -> list[str]:
        return [p.read_text() for p in sorted((folder / "labels").iterdir())]

    def images(folder: Path) -> list[bytes]:
        return [p.read_bytes() for p in sorted((folder / "images").iterdir())]

    kw = {"size": (W, H), "texture_size": 256}
    make_dataset(["coloured_pillars"], 3, tmp_path / "a", seed=2, **kw)
    make_dataset(["coloured_pillars"], 3, tmp_path / "b", seed=2, **kw)
    make_dataset(["coloured_pillars"], 3, tmp_path / "c", seed=3, **kw)
    assert labels(tmp_path / "a") == labels(tmp_path / "b")
    assert images(tmp_path / "a") == images(tmp_path / "b")
    assert labels(tmp_path / "a") != labels(tmp_path / "c")
    # an image does not depend on the ones made before it
    with DatasetMaker(["coloured_pillars"], (W, H), seed=2, texture_size=256) as maker:
        late = maker.sample(2)
    first = read_yolo(tmp_path / "a" / "labels" / "000002.txt", W, H)
    assert len(first) == len(late.boxes)


@pytest.mark.parametrize(("args", "message"), [
    (["--n", "0"], "--n 0"),
    (["--n", "100001"], "--n 100001"),
    (["--n", "3", "--size", "10x10"], "--size 10x10"),
    (["--n", "3", "--size", "wide"], "--size 'wide'"),
    (["--n", "3", "--clean-fraction", "1.5"], "--clean-fraction"),
    (["--n", "3", "--seed", "-1"], "--seed"),
])
def test_bad_options_are_named(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                               args: list[str], message: str) -> None:
    code, _, err = run(capsys, "dataset", "make", "coloured_pillars", *args,
                       "--out", str(tmp_path / "o"))
    assert code == 2 and message in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "o" / "images").exists()


def test_an_unknown_world_and_an_out_that_is_a_file_are_refused(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run(capsys, "dataset", "make", "no_such_world", "--n", "2",
                       "--out", str(tmp_path / "o"))
    assert code == 2 and "'no_such_world'" in err and "shipped" in err, err
    a_file = tmp_path / "f.txt"
    a_file.write_text("x")
    code, _, err = run(capsys, "dataset", "make", "coloured_pillars", "--n", "2",
                       "--out", str(a_file))
    assert code == 2 and "--out" in err and "is a file" in err, err
