"""Findings 2 and 6: bags without /tf_static, corrupt messages anywhere, ROS 1 bags cut
short and recordings killed midway.

Bags are real: written by the simulator's bag writer and rewritten with rosbags (a
topic dropped, a message's bytes cut) in all three formats.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2

from floorsight.errors import BagError
from floorsight.io.bag_recovery import scan_ros1
from floorsight.io.bag_source import BagSource
from floorsight.io.bags import _typestore, find_topics, open_bags, read_stream
from floorsight.runs.garbage import run_garbage

from .conftest import FORMATS, STEPS
from .helpers import one_line_error, run

# Every test here reads or writes real bags: make test runs them, make unit leaves them.
pytestmark = pytest.mark.slow

Edit = Callable[[str, int, bytes], bytes | None]


def rewrite(src: Path, dst: Path, fmt: str, edit: Edit) -> Path:
    """Copy bag ``src`` to ``dst`` through ``edit(topic, index_on_topic, raw)`` (None drops
    the message), with rosbags' own writers."""
    ts = _typestore(fmt == "ros1")
    with AnyReader([src], default_typestore=ts) as reader:
        if fmt == "ros1":
            w: object = Writer1(dst)
        else:
            plugin = StoragePlugin.MCAP if fmt == "mcap" else StoragePlugin.SQLITE3
            w = Writer2(dst, version=9, storage_plugin=plugin)
        w.open()  # type: ignore[attr-defined]
        conns, counts = {}, {}
        for c in reader.connections:
            conns[c.id] = w.add_connection(c.topic, c.msgtype, typestore=ts)  # type: ignore[attr-defined]
        for c, stamp, raw in reader.messages():
            i = counts.get(c.topic, 0)
            counts[c.topic] = i + 1
            out = edit(c.topic, i, bytes(raw))
            if out is not None:
                w.write(conns[c.id], stamp, out)  # type: ignore[attr-defined]
        w.close()  # type: ignore[attr-defined]
    return dst


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_bag_without_tf_static_is_the_documented_one_line_error(recorded, tmp_path, capsys,
                                                                fmt):
    bag = rewrite(recorded / FORMATS[fmt], tmp_path / FORMATS[fmt], fmt,
                  lambda topic, i, raw: None if topic == "/tf_static" else raw)
    line = one_line_error(run(capsys, "process", str(bag), "--out", str(tmp_path / "o")))
    assert "/tf_static" in line and "camera mount" in line


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_corrupt_first_image_is_counted_and_skipped(recorded, tmp_path, fmt):
    rgb = "/camera/rgb/image_raw" if fmt == "ros1" else "/camera/image_raw"
    bag = rewrite(recorded / FORMATS[fmt], tmp_path / FORMATS[fmt], fmt,
                  lambda topic, i, raw: raw[:10] if topic == rgb and i == 0 else raw)
    source, run = process_bags([bag])
    assert source.bad_messages[rgb] == 1
    assert run.main.frames == STEPS - 1


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_corrupt_tf_static_is_counted_then_one_line(recorded, tmp_path, capsys, fmt):
    bag = rewrite(recorded / FORMATS[fmt], tmp_path / FORMATS[fmt], fmt,
                  lambda topic, i, raw: raw[:7] if topic == "/tf_static" else raw)
    kinds = [item for k, item in _stream(bag) if k == "bad" and item.startswith("/tf_static")]
    assert len(kinds) == 1
    line = one_line_error(run(capsys, "process", str(bag), "--out", str(tmp_path / "o")))
    assert "/tf_static" in line


def test_nan_and_inf_in_tf_are_counted_not_a_traceback(recorded, tmp_path):
    ts = _typestore(True)
    msgtype = "tf2_msgs/msg/TFMessage"

    def poison(topic: str, i: int, raw: bytes) -> bytes:
        if topic != "/tf" or i not in (3, 4):
            return raw
        msg = ts.deserialize_ros1(raw, msgtype)
        msg.transforms[0].transform.translation.x = float("nan") if i == 3 else float("inf")
        return bytes(ts.serialize_ros1(msg, msgtype))

    bag = rewrite(recorded / "run.bag", tmp_path / "nan.bag", "ros1", poison)
    source, run = process_bags([bag])
    assert source.bad_messages["/tf"] == 2
    assert run.main.frames == STEPS


def process_bags(paths: list[Path]) -> tuple[BagSource, object]:
    """The bag through the one pipeline: (the source with its counts, the run)."""
    with BagSource(paths) as source:
        run = run_garbage(source)
    return source, run


def _stream(bag: Path) -> list[tuple[str, object]]:
    reader = open_bags([bag])
    try:
        return list(read_stream(reader, find_topics(reader)))
    finally:
        reader.close()


def _frames(bag: Path) -> int:
    return sum(1 for k, _ in _stream(bag) if k == "frame")


def test_cut_ros1_bag_is_read_up_to_the_cut(recorded, tmp_path, caplog):
    data = (recorded / "run.bag").read_bytes()
    assert _frames(recorded / "run.bag") == STEPS
    seen = []
    for frac in (0.25, 0.5, 0.75, 0.9, 0.999, 0.99999):
        cut = tmp_path / f"cut_{frac}.bag"
        cut.write_bytes(data[:int(len(data) * frac)])
        with pytest.raises(Exception):   # noqa: B017 - rosbags itself refuses it
            AnyReader([cut]).open()
        seen.append(_frames(cut))
        assert "recovered" in caplog.text
    print(f"frames read from cuts at 25, 50, 75, 90, 99.9, 99.999 %: {seen} of {STEPS}")
    assert seen == sorted(seen) and seen[0] > 0 and seen[-1] == STEPS
    # Each cut keeps at least the frames of the whole chunks before it (1 MB chunks).
    assert seen[1] >= STEPS * 0.5 - 3, seen
    assert scan_ros1(tmp_path / "cut_0.5.bag").bytes_read <= len(data) // 2
    assert list(tmp_path.glob(".*recovered*")) == []


@pytest.mark.parametrize("fmt", ["ros2", "mcap"])
def test_cut_ros2_storage_is_read_up_to_the_cut(recorded, tmp_path, fmt):
    src = recorded / FORMATS[fmt]
    storage = next(f for f in src.iterdir() if f.suffix in (".db3", ".mcap"))
    cut = tmp_path / FORMATS[fmt]
    cut.mkdir()
    data = storage.read_bytes()
    keep = 0.6 if fmt == "mcap" else 1.0     # sqlite pages cannot be cut meaningfully
    (cut / storage.name).write_bytes(data[:int(len(data) * keep)])
    frames = _frames(cut)                     # no metadata.yaml at all
    assert 0 < frames <= STEPS
    if fmt == "ros2":
        assert frames == STEPS


def test_bag_cut_in_its_header_is_one_line(recorded, tmp_path, capsys):
    cut = tmp_path / "header.bag"
    cut.write_bytes((recorded / "run.bag").read_bytes()[:3000])
    with pytest.raises(BagError, match="no message could be recovered"):
        open_bags([cut])
    line = one_line_error(run(capsys, "process", str(cut), "--out", str(tmp_path / "o")))
    assert "recovered" in line
    not_a_bag = tmp_path / "junk.bag"
    not_a_bag.write_bytes(b"\x00" * 5000)
    one_line_error(run(capsys, "process", str(not_a_bag), "--out", str(tmp_path / "o")))


def _size(path: Path) -> int:
    if path.is_dir():
        return sum(f.stat().st_size for f in path.iterdir() if f.is_file())
    return path.stat().st_size if path.exists() else 0


@pytest.mark.parametrize("fmt", list(FORMATS))
def test_killed_sim_record_yields_its_frames(tmp_path, fmt):
    bag = tmp_path / ("killed.bag" if fmt == "ros1" else "killed")
    p = subprocess.Popen([sys.executable, "-m", "floorsight.cli.main", "sim", "record",
                          "supermarket_aisle", "--seconds", "600", "--cmd", "0.2,0.0",
                          "--size", "212x120", "--format", fmt, "--out", str(bag)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and _size(bag) < 4 << 20:
        assert p.poll() is None, p.stderr.read() if p.stderr else ""
        time.sleep(0.05)   # polling the file's size, not waiting for a guess
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    size = _size(bag)
    assert size >= 4 << 20
    assert fmt == "ros1" or not (bag / "metadata.yaml").exists()   # it was never closed
    frames = _frames(bag)
    print(f"killed {fmt} recording: {size:,} bytes, {frames} frames read")
    # A whole 1 MB chunk (ROS 1, MCAP) or one commit (every 15 steps, sqlite) holds about
    # 5 frames of 212x120 colour + depth.
    assert frames >= (size >> 20) * 2, (frames, size)
    assert list(Path(tempfile.gettempdir()).glob(".killed.recovered.*")) == []


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["ros1", "mcap"])
def test_an_output_onto_an_input_is_refused_and_the_input_kept(recorded, tmp_path, capsys,
                                                                fmt):
    """Issue finding 1: ``process BAG --mcap BAG`` truncated the input to 199 bytes; a
    symlinked ``--mcap`` wrote onto its target. Now: one line, exit 2, nothing changed."""
    import hashlib
    import shutil

    src = recorded / FORMATS[fmt]
    bag = tmp_path / src.name
    (shutil.copytree if src.is_dir() else shutil.copy)(src, bag)
    files = sorted(p for p in ([bag] if bag.is_file() else bag.rglob("*")) if p.is_file())
    before = {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in files}
    target = files[-1]
    line = one_line_error(run(capsys, "process", str(bag), "--out", str(tmp_path / "o"),
                              "--mcap", str(target)))
    assert "input of this command" in line
    other = tmp_path / "precious.txt"
    other.write_text("keep me")
    link = tmp_path / "view.mcap"
    link.symlink_to(other)
    line = one_line_error(run(capsys, "process", str(bag), "--out", str(tmp_path / "o"),
                              "--mcap", str(link)))
    assert "symbolic link" in line
    if bag.is_dir():      # a ROS 2 bag folder as --out: its files would be mixed with ours
        line = one_line_error(run(capsys, "process", str(bag), "--out", str(bag)))
    assert other.read_text() == "keep me"
    assert {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in files} == before


@pytest.mark.slow
def test_a_tf_link_sent_once_does_not_hold_every_frame_to_the_end(tmp_path):
    """Issue finding 6: one extra /tf link, sent once, made every later frame wait in memory
    to the end of the bag. Now a frame waits at most 2 s of /tf behind."""
    import numpy as np

    from floorsight.geometry.transform import Transform
    from floorsight.io.bags import SimBagWriter
    from floorsight.robots import robot_profile
    from floorsight.sim.simulator import Simulator

    bag = tmp_path / "blink.bag"
    rate = 10
    with Simulator("supermarket_aisle", robot_profile("d435_floor", (64, 48)), seed=0) as sim, \
            SimBagWriter(bag, "ros1", sim.camera_info, sim.T_base_camera,
                         sim.robot.laser_xyz) as w:
        s0 = sim.stamp_ns
        blink = w._transform(s0, "base_footprint", "blinker", Transform(np.eye(3),
                                                                           np.ones(3)))
        w._write("/tf", "tf2_msgs/msg/TFMessage", s0,
                 w._T("tf2_msgs/msg/TFMessage")(transforms=[blink]))
        for _ in range(8 * rate):
            step = sim.step((0.2, 0.0), 1 / rate)
            w.write_step(step.frame, step.odom, None, step.truth.pose)
    lags = []
    with BagSource([bag]) as source:
        for n, _posed in enumerate(source, 1):
            lags.append(source.frames_read - n)
    assert len(lags) >= 8 * rate - 2
    assert max(lags) <= 3 * rate, max(lags)       # not all 80 frames held to the end
