"""Every threshold reachable and checked: one clear message per bad key or value."""

from __future__ import annotations

import pytest

from floorsight.errors import ConfigError, InvalidParameterError
from floorsight.io.params import load_garbage_params
from floorsight.pipeline import GarbagePipeline, garbage_params_from_dict
from tests.cli.test_cli import run


@pytest.mark.parametrize(("values", "words"), [
    ({"flor": {}}, "unknown section 'flor'; allowed: floor, thesis, learned, map"),
    ({"floor": {"bright_contarst": 3}}, "unknown key 'floor.bright_contarst'; allowed:"),
    ({"floor": {"max_distance": float("nan")}}, "floor.max_distance = nan: must be a finite"),
    ({"floor": {"max_distance": "far"}}, "floor.max_distance = 'far': must be a number"),
    ({"floor": {"work_width": 0}}, "floor.work_width = 0: must be >= 1"),
    ({"floor": {"min_size": 0.5}}, "min_size 0.5 > max_size 0.45"),
    ({"thesis": {"rgb_min": 300}}, "rgb_min and the YCrCb bounds must lie in 0-255"),
    ({"thesis": {"ycrcb_lower": [0, 0]}}, "thesis.ycrcb_lower = [0, 0]: must be a list of 3"),
    ({"map": {"gate_m": -0.1}}, "map.gate_m = -0.1: must be a finite number > 0"),
    ({"map": {"confirm_sightings": 2.5}}, "map.confirm_sightings = 2.5: must be a whole"),
    ({"floor": 3}, "'floor' must be a mapping"),
])
def test_bad_values_are_one_clear_message(values, words):
    with pytest.raises(ConfigError) as err:
        garbage_params_from_dict(values, "p.yaml")
    assert str(err.value).startswith("p.yaml: ") and words in str(err.value)


def test_values_reach_segmentation_localisation_and_the_map(tmp_path):
    f = tmp_path / "params.yaml"
    f.write_text("floor:\n  standing_height: 0.03\n  near_face_max_shift: 0.04\n"
                 "map:\n  merge_m: 0.2\n")
    p = load_garbage_params(f)
    gp = GarbagePipeline("floor", p)
    assert gp.params.floor.standing_height == 0.03 and gp.map.params.merge_m == 0.2
    assert gp.params.floor.bright_contrast == 40             # untouched keys keep defaults
    with pytest.raises(InvalidParameterError, match="pipeline 'Floor' is not known"):
        GarbagePipeline("Floor", p)


def test_the_cli_takes_a_params_file_and_refuses_a_bad_one(capsys, tmp_path):
    import cv2
    import numpy as np

    img = tmp_path / "floor.png"
    cv2.imwrite(str(img), np.full((60, 80, 3), 40, np.uint8))
    bad = tmp_path / "bad.yaml"
    bad.write_text("floor:\n  dark_contrast: lots\n")
    code, _, err = run(capsys, "detect-garbage", str(img), "--params", str(bad),
                       "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1
    assert "bad.yaml: floor.dark_contrast = 'lots': must be a whole number" in err


def test_nested_sections_are_checked_too():
    p = garbage_params_from_dict({"floor": {"photo": {}}})
    assert p.floor.photo == type(p.floor.photo)()
    with pytest.raises(ConfigError, match=r"unknown key 'floor\.photo\.nosuch'"):
        garbage_params_from_dict({"floor": {"photo": {"nosuch": 1}}})


def test_the_route_grid_stays_small_whatever_the_poses():
    import numpy as np

    from floorsight.runs.results import MAX_SIDE_CELLS, free_grid_around

    g = free_grid_around(np.array([[0.0, 0.0], [1000.0, 3.0], [np.nan, 1.0]]))
    assert max(g.data.shape) <= MAX_SIDE_CELLS + 1 and g.resolution > 0.4


def test_a_section_given_twice_is_refused(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("floor:\n  bright_contrast: 30\nmap: {}\nfloor:\n  dark_contrast: 10\n")
    with pytest.raises(ConfigError, match=r"p\.yaml: line 4: key 'floor' is given twice"):
        load_garbage_params(f)
