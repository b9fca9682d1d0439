"""``floorsight detect-garbage`` as a user runs it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from floorsight.io.camera_info import save_camera_info
from floorsight.io.images import write_depth_png, write_image
from floorsight.robots import robot_profile
from floorsight.sim.simulator import Simulator
from floorsight.types import Pose2D
from tests.cli.test_cli import run


@pytest.fixture(scope="module")
def aisle_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("aisle")
    prof = robot_profile("d435_floor", (424, 240))
    with Simulator("supermarket_aisle", prof, seed=0, depth_noise=False) as sim:
        sim.set_pose(Pose2D(-1.0, 0.0, 0.0))
        frame = sim.sense(scan=False).frame
        truth = [o for o in sim.scene.objects if o.category == "garbage"]
    write_image(d / "rgb.png", frame.bgr)
    write_depth_png(d / "depth.png", frame.depth)
    save_camera_info(d / "camera.yaml", frame.camera_info)
    return d, truth


def test_detect_with_depth_gives_3d_positions_of_true_items(capsys, aisle_files, tmp_path):
    d, truth = aisle_files
    code, out, err = run(capsys, "detect-garbage", str(d / "rgb.png"), "--depth",
                         str(d / "depth.png"), "--camera-info", str(d / "camera.yaml"),
                         "--out", str(tmp_path / "o"), "--json")
    assert code == 0, err
    dets = json.loads(out)["detections"]
    assert dets and all(len(x["bbox"]) == 4 for x in dets)
    check = json.loads(out)["mount_check"]     # no mount given: the floor's, the D435 mount's
    assert check["verdict"] == "from_floor", check
    assert abs(check["floor"]["height_m"] - 0.45) < 0.003
    assert abs(check["floor"]["pitch_deg"] - 35) < 0.2, check
    code, out, err = run(capsys, "detect-garbage", str(d / "rgb.png"), "--depth",
                         str(d / "depth.png"), "--camera-info", str(d / "camera.yaml"),
                         "--robot", "d435_floor", "--out", str(tmp_path / "o"), "--json")
    check = json.loads(out)["mount_check"]     # the simulated robot's mount is exact
    assert code == 0 and check["verdict"] == "agrees" and check["offset_m"] < 0.002, check
    # Positions are in the base frame; the robot stands at (-1, 0) facing +x.
    true_base = np.array([[o.position[0] + 1.0, o.position[1]] for o in truth])
    # the items standing up from the floor in depth (whichever cue marked most of them)
    errors = [np.min(np.linalg.norm(true_base - x["position"][:2], axis=1)) for x in dets
              if x["position"] is not None and (x["height_m"] or 0) > 0.02]
    assert errors and max(errors) < 0.06
    assert (tmp_path / "o" / "f2_floor_region.png").exists()
    assert (tmp_path / "o" / "detections.png").exists()


def test_detect_on_a_photo_alone_and_with_the_thesis_pipeline(capsys, aisle_files, tmp_path):
    d, _ = aisle_files
    for pipeline in ("floor", "thesis", "learned"):
        code, out, err = run(capsys, "detect-garbage", str(d / "rgb.png"), "--pipeline",
                             pipeline, "--out", str(tmp_path / pipeline), "--json")
        assert code == 0, err
        dets = json.loads(out)["detections"]
        assert dets and all(x["position"] is None for x in dets)
        assert all(0 <= x["score"] <= 1 for x in dets)
    assert (tmp_path / "learned" / "l2_heat.png").exists()


def test_detect_bad_input(capsys, aisle_files, tmp_path):
    d, _ = aisle_files
    write_depth_png(tmp_path / "small.png", np.ones((10, 10), np.float32))
    (tmp_path / "broken.yaml").write_text("image_width: 424\nimage_height: 240\n")
    cases = [
        (["--depth", str(tmp_path / "small.png"), "--camera-info", str(d / "camera.yaml")],
         "depth is 10x10"),
        (["--depth", str(d / "depth.png")], "--depth needs --camera-info"),
        (["--camera-info", str(tmp_path / "broken.yaml")], "key 'camera_matrix' is missing"),
        (["--pipeline", "magic"], "allowed: floor, thesis, learned"),
        (["--pipeline", "learned", "--model", str(tmp_path / "none.onnx")],
         "none.onnx: no such model file"),
        (["--pipeline", "learned", "--model", str(tmp_path)], "is a folder"),
        (["--pipeline", "learned", "--model", ""], "--model '': is empty"),
    ]
    for extra, words in cases:
        code, _, err = run(capsys, "detect-garbage", str(d / "rgb.png"), *extra,
                           "--out", str(tmp_path / "x"))
        assert code == 2 and words in err, (extra, err)
