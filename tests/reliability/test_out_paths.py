"""Finding 4: any unwritable or odd ``--out`` is one line and exit 2, for every command
that has ``--out`` (38 of 43 cases gave a traceback). The folder or file is checked before
any long work, and any write that still fails raises :class:`OutputError`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from floorsight.io.images import write_image
from floorsight.samples import pillars_scene

from .helpers import one_line_error, run

# Many commands end to end: make test runs them, make unit leaves them.
pytestmark = pytest.mark.slow

# Commands whose --out is a folder, with the rest of their arguments ({img} = an image).
FOLDER_COMMANDS = {
    "filter": ["filter", "{img}", "--color", "blue"],
    "edges": ["edges", "{img}", "--sobel"],
    "morph": ["morph", "{img}"],
    "tune": ["tune", "{img}"],
    "detect-garbage": ["detect-garbage", "{img}"],
    "demo": ["demo", "--max-seconds", "1"],
    "process": ["process", "{img}"],
    "sim drive": ["sim", "drive", "coloured_pillars", "--seconds", "0.1"],
    "sim board-images": ["sim", "board-images", "--count", "1"],
    "sim laser-board-views": ["sim", "laser-board-views", "--count", "1"],
    "run colour-search": ["run", "colour-search", "--max-seconds", "0.1"],
    "run line-follow": ["run", "line-follow", "--max-seconds", "0.1"],
}
# Commands whose --out is a file.
FILE_COMMANDS = {
    "calibrate intrinsics": ["calibrate", "intrinsics", "{img}"],
    "sim snapshot": ["sim", "snapshot", "coloured_pillars"],
    "sim map": ["sim", "map", "coloured_pillars"],
    "sim record": ["sim", "record", "coloured_pillars", "--seconds", "0.1"],
}


@pytest.fixture
def places(tmp_path: Path) -> dict[str, str]:
    a_file = tmp_path / "a_file.txt"
    a_file.write_text("x")
    return {
        "a file": str(a_file),
        "under a file": str(a_file / "sub"),
        "in /proc": "/proc/floorsight-out",
        "under /proc/self/status": "/proc/self/status/out",
        "empty": "",
        "/dev/null": "/dev/null",
    }


@pytest.fixture
def img(tmp_path: Path) -> str:
    p = tmp_path / "scene.png"
    write_image(p, pillars_scene(160, 120))
    return str(p)


def _argv(template: list[str], img: str) -> list[str]:
    return [a.format(img=img) for a in template]


@pytest.mark.parametrize("place", ["a file", "under a file", "in /proc",
                                   "under /proc/self/status", "empty", "/dev/null"])
@pytest.mark.parametrize("command", sorted(FOLDER_COMMANDS))
def test_odd_out_folder_is_one_line(capsys, places, img, command, place):
    line = one_line_error(run(capsys, *_argv(FOLDER_COMMANDS[command], img),
                              "--out", places[place]))
    assert "--out" in line, line


@pytest.mark.parametrize("place", ["under a file", "in /proc", "under /proc/self/status",
                                   "empty"])
@pytest.mark.parametrize("command", sorted(FILE_COMMANDS))
def test_odd_out_file_is_one_line(capsys, places, img, command, place, tmp_path):
    out = places[place]
    if place == "in /proc":
        out = "/proc/floorsight-dir/out.yaml"
    line = one_line_error(run(capsys, *_argv(FILE_COMMANDS[command], img), "--out", out))
    assert "--out" in line, line


@pytest.mark.parametrize("command", sorted(FILE_COMMANDS))
def test_out_file_that_is_a_folder_is_one_line(capsys, img, command, tmp_path):
    one_line_error(run(capsys, *_argv(FILE_COMMANDS[command], img), "--out", str(tmp_path)))


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a 0500 folder")
def test_unwritable_folder_is_one_line(capsys, img, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        line = one_line_error(run(capsys, "edges", img, "--sobel", "--out", str(locked)))
        assert "cannot write" in line
    finally:
        locked.chmod(0o700)


def test_unwritable_presets_file_for_save_as_is_one_line(capsys, img, tmp_path):
    a_file = tmp_path / "f"
    a_file.write_text("x")
    one_line_error(run(capsys, "tune", img, "--out", str(tmp_path / "t"), "--save-as", "x",
                       "--presets", str(a_file / "colors.yaml")))


def test_images_written_into_a_good_folder(capsys, tmp_path):
    p = tmp_path / "s.png"
    write_image(p, np.zeros((8, 8, 3), np.uint8))
    code, _, err = run(capsys, "edges", str(p), "--sobel", "--out", str(tmp_path / "new" / "o"))
    assert code == 0, err
    assert (tmp_path / "new" / "o" / "sobel_x.png").exists()


SETPRIV = shutil.which("setpriv")


def _nobody_can_run_floorsight() -> bool:
    """Whether ``nobody`` can import floorsight here (a checkout inside a 0700 folder, as
    ``mktemp -d`` makes, is not readable by other users)."""
    if os.geteuid() != 0 or SETPRIV is None:
        return False
    r = subprocess.run([SETPRIV, "--reuid=65534", "--regid=65534", "--clear-groups",
                        sys.executable, "-c", "import floorsight.cli.main"],
                       capture_output=True, text=True, timeout=120, check=False)
    return r.returncode == 0


@pytest.mark.skipif(not _nobody_can_run_floorsight(),
                    reason="needs root, setpriv, and a checkout the user nobody may read")
def test_paths_the_user_may_not_use_are_one_line(tmp_path_factory):
    """As a user who may not write in ``--out`` (root ignores permissions, so the command
    runs as ``nobody``)."""
    d = Path(tempfile.mkdtemp(prefix="fs-perm-"))
    try:
        d.chmod(0o755)
        img = d / "a.png"
        write_image(img, np.zeros((8, 8, 3), np.uint8))
        img.chmod(0o644)
        locked = d / "locked"
        locked.mkdir(mode=0o500)
        env = dict(os.environ, HOME=str(d), MPLCONFIGDIR=str(d / "mpl"))
        (d / "mpl").mkdir(mode=0o777)
        (d / "mpl").chmod(0o777)
        for argv in (["edges", str(img), "--sobel", "--out", str(locked)],
                     ["edges", str(img), "--sobel", "--out", str(locked / "sub")],
                     ["sim", "map", "coloured_pillars", "--out", str(locked / "m.yaml")]):
            r = subprocess.run([SETPRIV, "--reuid=65534", "--regid=65534", "--clear-groups",
                                sys.executable, "-m", "floorsight.cli.main", *argv],
                               capture_output=True, text=True, env=env, timeout=120,
                               check=False)
            line = one_line_error((r.returncode, r.stdout, r.stderr))
            assert "--out" in line and ("permission" in line.lower()
                                        or "cannot" in line), line
        # Inputs the user may not read are one line too.
        private = d / "private"
        private.mkdir(mode=0o700)
        write_image(private / "b.png", np.zeros((8, 8, 3), np.uint8))
        (private / "w.yaml").write_text("name: w\n")
        (private / "r.bag").write_bytes(b"x")
        for argv in (["info", str(private / "b.png")],
                     ["sim", "snapshot", str(private / "w.yaml"), "--out",
                      str(d / "mpl" / "s.png")],
                     ["process", str(private / "r.bag"), "--out", str(d / "mpl" / "p")]):
            r = subprocess.run([SETPRIV, "--reuid=65534", "--regid=65534", "--clear-groups",
                                sys.executable, "-m", "floorsight.cli.main", *argv],
                               capture_output=True, text=True, env=env, timeout=120,
                               check=False)
            line = one_line_error((r.returncode, r.stdout, r.stderr))
            assert "--out" not in line and "private" in line, line
    finally:
        shutil.rmtree(d, ignore_errors=True)
