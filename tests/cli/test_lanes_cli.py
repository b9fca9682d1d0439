"""``floorsight patrol-lanes`` as a user runs it."""

from __future__ import annotations

import json

import pytest

from tests.cli.test_cli import run

CALIB = "tests/data/real/rtabmap_rgbd_floor/calib/17.yaml"


def test_a_robot_profile_gives_its_lanes_and_waypoints(capsys):
    code, out, err = run(capsys, "patrol-lanes", "--robot", "waffle_pi", "--strip",
                         "-0.75,0.75", "--from", "-4.3", "--to", "4.9", "--json")
    assert code == 0, err
    plan = json.loads(out)
    assert plan["reach_m"] == pytest.approx(0.60, abs=0.01)
    assert plan["lanes"] == pytest.approx([-0.375, 0.375])
    assert [tuple(p) for p in plan["waypoints"]] == [
        (-4.3, -0.375), (4.9, -0.375), (4.9, 0.375), (-4.3, 0.375)]
    # the profile at another size sees the same floor
    code, out, err = run(capsys, "patrol-lanes", "--robot", "waffle_pi", "--size", "320x240",
                         "--strip", "-0.75,0.75", "--json")
    assert code == 0, err
    assert json.loads(out)["reach_m"] == pytest.approx(0.60, abs=0.01)
    code, out, err = run(capsys, "patrol-lanes", "--hfov", "85.2", "--size", "848x480",
                         "--mount", "0.12,0,0.45,0,35,0", "--strip", "-0.75,0.75")
    assert code == 0, err
    assert "1 lane(s)" in out and "y = +0.000" in out


def test_a_real_calibration_with_its_mount(capsys):
    """rtabmap's calibration (a Kinect-class camera 0.43 m up, looking 3.4 degrees up) sees
    the floor only from 1.12 m ahead: the error says so; from 1.2 m it reaches 0.71 m."""
    code, _, err = run(capsys, "patrol-lanes", "--camera-info", CALIB, "--strip", "-1,1")
    assert code == 2 and "sees the floor straight ahead from 1.12 m" in err
    code, out, err = run(capsys, "patrol-lanes", "--camera-info", CALIB, "--strip", "-1,1",
                         "--close-range", "1.2", "--json")
    assert code == 0, err
    plan = json.loads(out)
    assert plan["reach_m"] == pytest.approx(0.71, abs=0.01) and len(plan["lanes"]) == 2


@pytest.mark.parametrize(("args", "message"), [
    (["--strip", "-1,1"], "give one camera: --robot, --camera-info or --hfov"),
    (["--robot", "waffle_pi", "--hfov", "60", "--strip", "-1,1"], "(got --robot, --hfov)"),
    (["--robot", "burger", "--strip", "-1,1"], "--robot 'burger': allowed"),
    (["--robot", "waffle_pi", "--strip", "1"], "--strip '1': two numbers"),
    (["--robot", "waffle_pi", "--strip", "0,nan"], "not finite"),
    (["--robot", "waffle_pi", "--strip", "-1,1", "--from", "0"], "--from and --to go together"),
    (["--hfov", "60", "--strip", "-1,1"], "--mount is needed"),
    (["--robot", "waffle_pi", "--strip", "-1,1", "--close-range", "0"], "--close-range"),
    (["--robot", "waffle_pi", "--strip", "-1,1", "--close-range", "nan"], "--close-range"),
    (["--robot", "waffle_pi", "--strip", "-1,1", "--from", "nan", "--to", "3"], "--from"),
    (["--robot", "waffle_pi", "--strip", "-1,1", "--from", "3", "--to", "3"], "need a length"),
    (["--camera-info", CALIB, "--size", "640x480", "--strip", "-1,1"], "--size goes with"),
    (["--hfov", "60", "--size", "640", "--mount", "0.1,0", "--strip", "-1,1"], "--size: size"),
])
def test_bad_input_is_named(capsys, args, message):
    code, _, err = run(capsys, "patrol-lanes", *args)
    assert code == 2 and message in err, err
