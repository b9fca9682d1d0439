"""The command line as a user runs it: outputs written, bad input -> one line, exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from floorsight.cli.main import main
from floorsight.io.images import read_image, write_image
from floorsight.samples import pillars_scene


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """Run ``floorsight ARGV`` in-process; returns (exit status, stdout, stderr)."""
    try:
        main(list(argv))
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def scene(tmp_path: Path) -> Path:
    p = tmp_path / "scene.png"
    write_image(p, pillars_scene(320, 240))
    return p


def test_info_reports_size_channels_dtype_and_bytes(capsys, scene):
    code, out, _ = run(capsys, "info", str(scene), "--json")
    assert code == 0
    data = json.loads(out)
    assert (data["width"], data["height"], data["channels"]) == (320, 240, 3)
    assert data["dtype"] == "uint8" and data["bytes_in_memory"] == 320 * 240 * 3
    assert data["bytes_on_disk"] == scene.stat().st_size


def test_info_keeps_16_bit_depth(capsys, tmp_path):
    p = tmp_path / "depth.png"
    write_image(p, np.full((6, 8), 1234, np.uint16))
    code, out, _ = run(capsys, "info", str(p), "--json")
    data = json.loads(out)
    assert code == 0 and data["dtype"] == "uint16" and data["channels"] == 1


def test_filter_saves_steps_and_prints_centroid(capsys, scene, tmp_path):
    out_dir = tmp_path / "f"
    code, out, _ = run(
        capsys, "filter", str(scene), "--color", "blue", "--crop", "200x200",
        "--out", str(out_dir), "--json",
    )
    assert code == 0
    data = json.loads(out)
    assert data["found"]
    cx, _cy = data["blob"]["centroid"]
    assert abs(cx - 0.62 * 320) < 3          # the blue pillar's column, in full pixels
    names = {p.stem for p in out_dir.glob("*.png")}
    assert {"step1_original", "step2_cropping", "step3_image_mask",
            "step4_filtered_image", "step5_centroid"} <= names
    mask = read_image(out_dir / "step3_image_mask.png", colour=False)
    assert mask.shape == (200, 200)


def test_filter_with_hsv_range_and_text_output(capsys, scene, tmp_path):
    code, out, _ = run(
        capsys, "filter", str(scene), "--hsv", "170,150,80", "8,255,255",
        "--out", str(tmp_path / "r"),
    )
    assert code == 0 and "centroid" in out


def test_edges_and_morph_write_images(capsys, scene, tmp_path):
    code, _, _ = run(capsys, "edges", str(scene), "--sobel", "--canny", "50,150",
                     "--out", str(tmp_path / "e"))
    assert code == 0
    assert {p.stem for p in (tmp_path / "e").glob("*.png")} == {
        "sobel_x", "sobel_y", "sobel_magnitude", "canny"}
    code, _, _ = run(capsys, "morph", str(scene), "--op", "tophat", "--kernel", "ellipse:15",
                     "--out", str(tmp_path / "m"))
    assert code == 0 and (tmp_path / "m" / "tophat.png").exists()


def test_tune_suggests_a_wrapping_red_range_and_saves_a_preset(capsys, scene, tmp_path):
    presets = tmp_path / "colors.yaml"
    # The red pillar of the sample stands at 25 % of the width, rows 48-180.
    code, out, _ = run(capsys, "tune", str(scene), "--roi", "70,60,20,100", "--json",
                       "--out", str(tmp_path / "t"), "--save-as", "myred",
                       "--presets", str(presets))
    assert code == 0
    lower, upper = json.loads(out)["suggested"].values()
    assert lower[0] > upper[0]                       # wraps through 0
    assert (tmp_path / "t" / "hs_scatter.png").stat().st_size > 1000
    code, out, _ = run(capsys, "filter", str(scene), "--color", "myred", "--presets",
                       str(presets), "--out", str(tmp_path / "f2"), "--json")
    assert code == 0 and json.loads(out)["found"]


@pytest.mark.parametrize(
    "argv, words",
    [
        (["info", "{missing}"], "no such file"),
        (["info", "{notimage}"], "not an image"),
        (["info", "{empty}"], "empty"),
        (["info", "{tiny}"], "too small"),
        (["filter", "{scene}", "--color", "purple"], "known: blue"),
        (["filter", "{scene}", "--hsv", "200,0,0", "10,255,255"], "hue 200: allowed 0-179"),
        (["filter", "{scene}", "--hsv", "1,2", "10,255,255"], "three numbers"),
        (["filter", "{scene}", "--color", "blue", "--crop", "900x100"], "larger than"),
        (["filter", "{scene}"], "exactly one of"),
        (["filter", "{grey}", "--color", "blue"], None),
        (["edges", "{scene}", "--canny", "200,100"], "LOW <= HIGH"),
        (["morph", "{scene}", "--kernel", "ellipse:4"], "odd"),
        (["tune", "{scene}", "--roi", "300,200,50,50"], "does not fit"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, scene, argv, words):
    (tmp_path / "notimage.png").write_text("hello, I am text")
    (tmp_path / "empty.png").write_bytes(b"")
    write_image(tmp_path / "tiny.png", np.zeros((1, 1, 3), np.uint8))
    write_image(tmp_path / "grey.png", np.zeros((10, 10), np.uint8))
    names = {"missing": tmp_path / "missing.png", "notimage": tmp_path / "notimage.png",
             "empty": tmp_path / "empty.png", "tiny": tmp_path / "tiny.png",
             "scene": scene, "grey": tmp_path / "grey.png"}
    argv = [a.format(**names) for a in argv] + ["--out", str(tmp_path / "o")] * (
        argv[0] != "info")
    code, _, err = run(capsys, *argv)
    if words is None:           # a grey file is read as colour: it works
        assert code == 0
        return
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("floorsight: error:"), err
    assert words in lines[0]
    assert "Traceback" not in err


def test_console_script_runs_as_a_process(tmp_path, scene):
    proc = subprocess.run(
        [sys.executable, "-m", "floorsight.cli.main", "info", str(tmp_path / "nope.png")],
        capture_output=True, text=True, check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"floorsight: error: {tmp_path / 'nope.png'}: no such file"


def test_demo_writes_the_garbage_outputs(capsys, tmp_path):
    """A short demo run: every promised file, and metrics for both pipelines."""
    out = tmp_path / "d"
    code, stdout, err = run(capsys, "demo", "--out", str(out), "--size", "212x120",
                            "--max-seconds", "6")
    assert code == 0, err
    for name in ("garbage_map.png", "garbage.json", "garbage.geojson", "garbage.csv",
                 "route.json", "metrics.json"):
        assert (out / name).stat().st_size > 0, name
    metrics = json.loads((out / "metrics.json").read_text())
    for pipeline in ("floor", "thesis"):
        assert {"recall", "precision", "f1", "mean_error_m", "max_error_m", "duplicates",
                "grid_recall", "grid_precision"} <= set(metrics[pipeline])
    assert list((out / "frames").glob("*_floor.png"))
    assert "floor" in stdout and "thesis" in stdout
    check = metrics["run"]["mount_check"]["floor"]     # the simulated mount is exact
    assert check["verdict"] == "agrees" and check["frames_seen"] == 5, check
