"""The learned pipeline: decoding and suppression, the floor gate, bad model files, and the
shipped model on simulator frames it was not trained on (checked against the per-pixel
ground truth)."""

from __future__ import annotations

import numpy as np
import pytest

from floorsight.errors import ConfigError, InvalidImageError, ModelError
from floorsight.geometry.transform import Transform
from floorsight.pipeline import GarbagePipeline, PosedFrame, mount_from_height_pitch
from floorsight.pipeline.params import garbage_params_from_dict
from floorsight.robots import robot_profile
from floorsight.sim.simulator import Simulator
from floorsight.types import CameraInfo, Frame, Pose2D
from floorsight.vision.learned import (
    BoxDetection,
    LearnedParams,
    LitterModel,
    decode,
    gate,
    input_size,
    load_model,
    segment_learned,
    suppress,
)


def test_decode_keeps_peaks_over_the_threshold_best_first():
    heat = np.zeros((1, 1, 10, 10), np.float32)
    heat[0, 0, 2, 2], heat[0, 0, 2, 3] = 0.8, 0.7          # one peak and its shoulder
    heat[0, 0, 7, 7] = 0.5
    heat[0, 0, 5, 0] = 0.1                                  # under the threshold
    box = np.zeros((1, 4, 10, 10), np.float32)
    dets = decode(heat, box, stride=4, score_threshold=0.3)
    assert [round(d.score, 2) for d in dets] == [0.8, 0.5]
    assert (dets[0].cx, dets[0].cy, dets[0].w) == (10.0, 10.0, 4.0)


def test_suppress_drops_overlaps_and_parts_of_a_better_box():
    big = BoxDetection(50, 50, 40, 40, 0.9)
    part = BoxDetection(55, 55, 10, 10, 0.6)                # inside, a quarter of the size
    other = BoxDetection(120, 50, 20, 20, 0.4)
    assert suppress([part, other, big]) == [big, other]


def test_input_is_padded_to_32_and_never_enlarged():
    assert input_size(1920, 1080, 416) == (416, 256, 416 / 1920)
    assert input_size(200, 100, 416) == (224, 128, 1.0)


def test_the_floor_gate_refuses_far_huge_and_off_floor_boxes():
    cam = CameraInfo.from_fov(424, 240, np.deg2rad(87))
    T = mount_from_height_pitch(0.3, np.deg2rad(25))
    p = LearnedParams()
    near = BoxDetection(212, 200, 30, 20, 0.9)               # a small thing near the robot
    g = gate(near, cam, T, None, p)
    assert g.reason is None and 0.02 < g.width_m < 0.3 and g.floor_xy[0] > 0
    assert gate(BoxDetection(212, 200, 400, 60, 0.9), cam, T, None, p).reason == "size"
    level = mount_from_height_pitch(0.3, np.deg2rad(5))     # horizon at row ~100
    assert gate(BoxDetection(212, 60, 20, 20, 0.9), cam, level, None, p).reason \
        == "above_horizon"
    assert gate(BoxDetection(212, 106, 6, 4, 0.9), cam, level, None, p).reason == "far"
    # depth 30 cm nearer than the floor along the box: it stands off the floor (a shelf)
    from floorsight.geometry.camera import floor_depth
    depth = floor_depth(cam, T).astype(np.float32)
    high = depth.copy()
    high[150:230, 150:280] *= 0.4
    assert gate(near, cam, T, depth, p).reason is None
    assert gate(near, cam, T, high, p).reason == "off_floor"


def test_bad_model_files_are_one_clear_error(tmp_path):
    with pytest.raises(ModelError, match="no such model file"):
        LitterModel(tmp_path / "none.onnx")
    with pytest.raises(ModelError, match="is a folder"):
        LitterModel(tmp_path)
    with pytest.raises(ModelError, match="no such model file"):   # at build, not per frame
        GarbagePipeline("learned", garbage_params_from_dict(
            {"learned": {"model": str(tmp_path / "none.onnx")}}))
    with pytest.raises(ConfigError, match=r"learned\.model = 12: must be a string"):
        garbage_params_from_dict({"learned": {"model": 12}}, "p.yaml")
    junk = tmp_path / "junk.onnx"
    junk.write_bytes(b"not a model at all")
    with pytest.raises(ModelError, match="not a readable ONNX model"):
        LitterModel(junk)
    p = garbage_params_from_dict({"learned": {"model": str(junk)}})
    with pytest.raises(ModelError):
        GarbagePipeline("learned", p).segment(PosedFrame(
            Frame(0, "c", np.zeros((48, 64, 3), np.uint8), CameraInfo.from_fov(64, 48, 1.0)),
            Transform.identity(), None))


def test_mismatched_camera_or_depth_is_refused():
    img = np.zeros((48, 64, 3), np.uint8)
    with pytest.raises(InvalidImageError, match="camera info"):
        segment_learned(img, CameraInfo.from_fov(32, 24, 1.0), mount_from_height_pitch(0.3, 0.4))
    with pytest.raises(InvalidImageError, match="depth"):
        segment_learned(img, CameraInfo.from_fov(64, 48, 1.0), mount_from_height_pitch(0.3, 0.4),
                        np.zeros((10, 10), np.float32))


def test_the_shipped_model_loads_with_its_operating_point():
    m = load_model()
    assert 0 < m.operating_point < 1 and m.stride == 4
    assert m.path.stat().st_size < 10 * 2**20


@pytest.fixture(scope="module")
def aisle():
    # Seed 7 of the scatter: the demo's aisle with litter placed as in no training frame
    # (the training set is rendered with its own randomised scenes).
    sim = Simulator("supermarket_aisle", robot_profile("d435_floor", (424, 240)), seed=3,
                    garbage_seed=7)
    yield sim
    sim.close()


def _litter_ids(sim: Simulator) -> set[int]:
    return {o.id for o in sim.scene.objects if o.category == "garbage"}


def test_the_shipped_model_finds_litter_in_rendered_frames_it_was_not_trained_on(aisle):
    gp = GarbagePipeline("learned", check_mount=False)
    litter = _litter_ids(aisle)
    seen = found = false = 0
    for x in (-4.6, -3.4, -2.2, -1.0, 0.2, 1.4, 2.6):
        aisle.set_pose(Pose2D(x, 0.0, 0.0))
        step = aisle.sense(scan=False, object_ids=True)
        ids = step.truth.object_ids
        vals, counts = np.unique(ids, return_counts=True)
        visible = {int(v) for v, c in zip(vals, counts, strict=True) if v in litter and c >= 60}
        r = gp.process(PosedFrame(step.frame, Transform.from_pose2d(aisle.pose),
                                  aisle.T_base_camera))
        hit = set()
        for c in r.segmentation.candidates:
            x0, y0, w, h = c.blob.bbox
            inside = set(np.unique(ids[y0:y0 + h, x0:x0 + w]).tolist()) & litter
            hit |= inside
            false += not inside
            assert 0 < c.score <= 1 and c.cue == "learned"
        seen += len(visible)
        found += len(visible & hit)
    assert seen >= 8
    assert found / seen >= 0.6, (found, seen)
    assert false <= 2 * 7          # per frame: mostly lamp reflections, which the map drops


@pytest.mark.slow
def test_a_model_of_other_outputs_is_refused(tmp_path):
    torch = pytest.importorskip("torch")

    class TwoChannels(torch.nn.Module):
        def forward(self, x):
            y = torch.nn.functional.avg_pool2d(x, 4)
            return y[:, :1], y[:, :2]          # box with 2 channels, not 4

    path = tmp_path / "other.onnx"
    torch.onnx.export(TwoChannels(), (torch.zeros(1, 3, 64, 64),), str(path), dynamo=False,
                      input_names=["image"], output_names=["heat", "box"],
                      dynamic_axes={"image": {2: "h", 3: "w"}}, opset_version=17)
    with pytest.raises(ModelError, match="box"):
        LitterModel(path)
