"""Finding 5: every writer is atomic (temporary file in the same folder, fsync, rename), so
``kill -9`` during a write leaves the previous complete file; temporaries of killed runs are
cleaned up by the next write; files come out 0644.

The kill trials run a writer process that rewrites a large PNG, a JSON file and the garbage
map's files in a loop, and kill it at varied moments; after each kill every file must be
complete and decodable, and hold one whole version.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from floorsight.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from floorsight.errors import OutputError
from floorsight.io.images import write_image
from floorsight.io.maps import (
    load_map_server,
    save_garbage_csv,
    save_garbage_geojson,
    save_garbage_map,
    save_map_server,
)
from floorsight.mapping.garbage_map import GarbageMap
from floorsight.mapping.occupancy import OccupancyGrid

WRITER = r"""
import sys, numpy as np
from pathlib import Path
from floorsight.io.images import write_image
from floorsight.atomic import write_json_atomic
from floorsight.io.maps import (
    save_garbage_csv,
    save_garbage_geojson,
    save_garbage_map,
    save_map_server,
)
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.viz.garbage_plot import plot_garbage_map
import os
folder = Path(sys.argv[1])
pause_at = int(sys.argv[2])
calls = 0
real_fsync = os.fsync


def fsync(fd):
    # Pause (for the parent's kill -9) just before the pause_at-th fsync: a temporary file
    # is written and the destination still holds the previous version.
    global calls
    calls += 1
    if calls == pause_at:
        print("paused", flush=True)
        sys.stdin.readline()
    real_fsync(fd)


os.fsync = fsync
rng = np.random.default_rng(0)
noise = rng.integers(0, 255, (1200, 1600, 3), np.uint8)
grid = OccupancyGrid(np.zeros((800, 800), np.int8), 0.05, (0.0, 0.0))
i = 0
while True:
    v = i % 250
    print("start", i, flush=True)
    img = noise.copy(); img[0, 0] = v
    write_image(folder / "big.png", img)
    write_json_atomic(folder / "result.json", {"version": i, "values": list(range(200_000))})
    g = OccupancyGrid(np.full((800, 800), 100 if i % 2 else 0, np.int8), 0.05, (0.0, i))
    save_map_server(g, folder / "map.yaml")
    plot_garbage_map(folder / "garbage_map.png", grid, [(0.0, 0.0, 0.0), (1.0, i * 0.01, 0.0)],
                     [(1, 1.0, 1.0, "can")])
    i += 1
"""


def _check_complete(folder: Path) -> None:
    img = cv2.imread(str(folder / "big.png"), cv2.IMREAD_UNCHANGED)
    assert img is not None and img.shape == (1200, 1600, 3)
    data = json.loads((folder / "result.json").read_text())
    assert len(data["values"]) == 200_000
    grid = load_map_server(folder / "map.yaml")
    assert grid.data.shape == (800, 800)
    assert cv2.imread(str(folder / "garbage_map.png")) is not None
    for p in folder.iterdir():
        if p.name.startswith(".") and p.name.endswith(".tmp"):
            continue    # a write cut by the kill: removed by the next write of that file
        assert stat.S_IMODE(p.stat().st_mode) == 0o644, p


@pytest.mark.integration
def test_kill_9_during_writes_leaves_every_previous_file_complete(tmp_path):
    trials, kills_mid_write = 12, 0
    rng = np.random.default_rng(1)
    for trial in range(trials):
        p = subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), "0"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert p.stdout is not None
        # The first trial lets one full round finish; later ones kill within the rounds.
        wanted = 2 if trial == 0 else 1 + int(rng.integers(0, 2))
        for _ in range(wanted):
            line = p.stdout.readline()
            assert line.startswith("start"), p.stderr.read() if p.stderr else line
        time.sleep(float(rng.uniform(0.0, 0.4)))   # land the kill at varied points
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        if any(f.name.endswith(".tmp") for f in tmp_path.iterdir()):
            kills_mid_write += 1
        _check_complete(tmp_path)
    # Temporaries of killed runs are removed by the next write of the same file.
    write_image(tmp_path / "big.png", np.zeros((4, 4, 3), np.uint8))
    write_json_atomic(tmp_path / "result.json", {})
    save_map_server(OccupancyGrid(np.zeros((2, 2), np.int8), 0.05), tmp_path / "map.yaml")
    from floorsight.viz.garbage_plot import plot_garbage_map
    plot_garbage_map(tmp_path / "garbage_map.png",
                     OccupancyGrid(np.zeros((2, 2), np.int8), 0.05), [], [(1, 0.0, 0.0, "can")])
    assert [f.name for f in tmp_path.iterdir() if f.name.endswith(".tmp")] == []
    print(f"{trials} kills, {kills_mid_write} during a write")


# One round writes five files with two fsyncs each (the file, then its folder); the 11th,
# 13th … 19th fsync are those of the second round's files, before their rename.
@pytest.mark.parametrize("pause_at", [15] + [pytest.param(n, marks=pytest.mark.slow)
                                             for n in (11, 13, 17, 19)])
def test_kill_9_inside_a_write_keeps_the_previous_version(tmp_path, pause_at):
    p = subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), str(pause_at)],
                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    assert p.stdout is not None
    lines = []
    while not lines or lines[-1] != "paused":
        line = p.stdout.readline()
        assert line, p.stderr.read() if p.stderr else "writer ended"
        lines.append(line.strip())
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    temps = [f for f in tmp_path.iterdir() if f.name.endswith(".tmp")]
    assert len(temps) == 1           # the write that was cut
    _check_complete(tmp_path)
    assert json.loads((tmp_path / "result.json").read_text())["version"] in (0, 1)
    if pause_at == 13:
        assert json.loads((tmp_path / "result.json").read_text())["version"] == 0
    if pause_at == 11:
        assert int(cv2.imread(str(tmp_path / "big.png"))[0, 0, 0]) == 0


def test_failed_write_leaves_previous_file_and_no_temporary(tmp_path):
    p = tmp_path / "a.json"
    write_json_atomic(p, {"v": 1})

    class Boom:
        pass

    with pytest.raises(TypeError):
        write_json_atomic(p, {"v": Boom()})
    assert json.loads(p.read_text()) == {"v": 1}
    assert sorted(f.name for f in tmp_path.iterdir()) == ["a.json"]


def test_a_running_writers_temporary_is_not_removed(tmp_path):
    other = tmp_path / f".a.txt.{os.getppid()}.xyz.tmp"   # our parent is alive
    dead = tmp_path / ".a.txt.999999999.xyz.tmp"
    other.write_text("in progress")
    dead.write_text("left by a killed run")
    write_text_atomic(tmp_path / "a.txt", "new")
    assert other.exists() and not dead.exists()


def test_modes_0644_and_kept_on_replace(tmp_path):
    p = tmp_path / "s.bin"
    write_bytes_atomic(p, b"1")
    assert stat.S_IMODE(p.stat().st_mode) == 0o644
    os.chmod(p, 0o600)
    write_bytes_atomic(p, b"2")
    assert stat.S_IMODE(p.stat().st_mode) == 0o600
    write_bytes_atomic(tmp_path / "secret", b"k", mode=0o600)
    assert stat.S_IMODE((tmp_path / "secret").stat().st_mode) == 0o600


def test_garbage_map_exports_are_atomic(tmp_path):
    gm = GarbageMap()
    for name, save in (("g.json", save_garbage_map), ("g.geojson", save_garbage_geojson),
                       ("g.csv", save_garbage_csv)):
        save(gm, tmp_path / name)
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644
    with pytest.raises(OutputError):
        save_garbage_map(gm, tmp_path / "g.json" / "x.json")


def test_writing_where_a_folder_is_fails_cleanly(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        write_bytes_atomic(tmp_path / "d", b"x")


def test_video_is_renamed_into_place_when_finished(tmp_path):
    from floorsight.io.video import FrameWriter

    with FrameWriter(tmp_path, fps=10) as w:
        for _ in range(3):
            w.add(np.zeros((48, 64, 3), np.uint8))
    if w.video_path is None:
        pytest.skip("this OpenCV build writes no MP4")
    before = (tmp_path / "video.mp4").read_bytes()
    w2 = FrameWriter(tmp_path, fps=10)
    for _ in range(30):
        w2.add(np.full((48, 64, 3), 200, np.uint8))
    # Mid-recording (a kill here keeps it): the previous video is untouched.
    assert (tmp_path / "video.mp4").read_bytes() == before
    w2.close()
    assert (tmp_path / "video.mp4").read_bytes() != before
    assert not list(tmp_path.glob(".video.*"))
