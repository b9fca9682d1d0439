"""``--mcap FILE``: the run's Foxglove channels read back with the ``mcap`` library (and
protobuf decoding from the schemas stored in the file): the same channels, schemas and
message counts as were sent, and messages that say what the run saw."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from floorsight.robots import robot_profile
from floorsight.runs.views import GarbageViews, laser_mount, open_sink
from floorsight.sim.patrol import run_patrol
from floorsight.sim.simulator import BASE_FRAME, LASER_FRAME
from floorsight.sim.world import load_world
from floorsight.sim.world_map import occupancy_from_world
from floorsight.viz.foxglove import SCHEMAS, TOPICS
from tests.cli.test_cli import run

pytestmark = pytest.mark.integration


def read_back(path: Path) -> tuple[dict[str, str], Counter[str], dict[str, list]]:
    """(topic -> schema, topic -> count, topic -> decoded messages) of an MCAP file."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        schemas = {c.topic: summary.schemas[c.schema_id].name
                   for c in summary.channels.values()}
        assert all(c.message_encoding == "protobuf" for c in summary.channels.values())
        counts: Counter[str] = Counter()
        decoded: dict[str, list] = {}
        for _schema, channel, _message, msg in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            decoded.setdefault(channel.topic, []).append(msg)
        stats = {summary.channels[cid].topic: n
                 for cid, n in summary.statistics.channel_message_counts.items()}
        assert stats == dict(counts)                 # the index agrees with the messages
    return schemas, counts, decoded


def test_a_patrol_reads_back_with_the_channels_and_counts_that_were_sent(tmp_path):
    robot = robot_profile("d435_floor", (212, 120))
    world = load_world("supermarket_aisle")
    path = tmp_path / "patrol.mcap"
    sink = open_sink(path, None, BASE_FRAME, [laser_mount(robot, BASE_FRAME, LASER_FRAME)])
    assert sink is not None
    views = GarbageViews(sink, occupancy_from_world(world), map_every=5)
    result = run_patrol(world, seed=0, robot=robot, max_seconds=8.0, pipelines=("floor",),
                        on_result=views.on_result, on_sim_step=views.on_sim_step, scan=True)
    items = result.run.main.map.items()
    views.finish(items)
    sink.close()

    schemas, counts, decoded = read_back(path)
    assert schemas == {TOPICS[n]: SCHEMAS[n] for n in TOPICS}
    assert counts == sink.counts
    frames = result.run.frames
    assert counts["/camera/image_raw"] == counts["/camera/image/compressed"] == frames > 50
    assert counts["/detections"] == counts["/tf"] == counts["/robot/pose"] == frames
    assert counts["/scan"] >= frames

    raw = decoded["/camera/image_raw"][0]
    assert (raw.width, raw.height, raw.encoding, len(raw.data)) == (212, 120, "bgr8",
                                                                     212 * 120 * 3)
    assert decoded["/camera/image/compressed"][0].format == "jpeg"
    assert decoded["/camera/image/compressed"][0].data[:2] == b"\xff\xd8"
    boxes = sum(len(a.points) for a in decoded["/detections"])
    assert boxes > 0 and all(len(p.points) == 4 for a in decoded["/detections"]
                             for p in a.points)
    last_map = decoded["/garbage_map"][-1]
    assert len(items) > 0
    assert sorted(e.id for e in last_map.entities) == sorted(f"item{t.id}" for t in items)
    assert {e.texts[0].text for e in last_map.entities} == {
        f"#{t.id} {t.kind} {t.score:.2f}" for t in items}
    tf = decoded["/tf"][-1]
    assert {(t.parent_frame_id, t.child_frame_id) for t in tf.transforms} == {
        ("map", BASE_FRAME), (BASE_FRAME, LASER_FRAME),
        (BASE_FRAME, "camera_rgb_optical_frame")}
    pose = decoded["/robot/pose"][-1].pose.position
    x, y = result.run.trajectory[-1][1:3]
    assert abs(pose.x - x) < 1e-6 and abs(pose.y - y) < 1e-6
    grid = decoded["/map"][0]
    g = occupancy_from_world(world)
    assert (grid.column_count, len(grid.data)) == (g.width, g.width * g.height)
    scan = decoded["/scan"][0]
    assert len(scan.ranges) == robot.laser_beams and scan.frame_id == LASER_FRAME


@pytest.mark.parametrize("argv", [
    ("run", "line-follow", "--max-seconds", "3"),
    ("run", "colour-search", "--max-seconds", "3"),
])
def test_behaviour_commands_write_mcap(capsys, tmp_path, argv):
    path = tmp_path / "run.mcap"
    code, out, err = run(capsys, *argv, "--out", str(tmp_path / "o"), "--mcap", str(path))
    assert code == 0, err
    # rich wraps long lines at a space (where the tmp path's length puts it): join them
    said = re.search(r"run\.mcap \((\d+) messages\)", re.sub(r"\s+", " ", out))
    assert said, out
    schemas, counts, _decoded = read_back(path)
    # A behaviour has no detections or garbage map; an unused channel is not in the file.
    assert set(schemas) == set(TOPICS.values()) - {"/detections", "/garbage_map"}
    assert sum(counts.values()) == int(said.group(1))
    for topic in ("/camera/image_raw", "/camera/image/compressed", "/robot/pose", "/tf",
                  "/scan", "/map", "/robot/path"):
        assert counts[topic] > 0, topic
    assert (tmp_path / "o" / "report.html").is_file()


def test_process_writes_mcap_from_a_bag(capsys, tmp_path):
    bag = tmp_path / "run.bag"
    code, _, err = run(capsys, "sim", "record", "supermarket_aisle", "--seconds", "3",
                       "--out", str(bag))
    assert code == 0, err
    path = tmp_path / "bag.mcap"
    code, _out, err = run(capsys, "process", str(bag), "--out", str(tmp_path / "p"),
                         "--mcap", str(path))
    assert code == 0, err
    schemas, counts, _ = read_back(path)
    # process reads posed frames only (no laser); the grid is the bag's own /map
    assert set(schemas) == set(TOPICS.values()) - {"/scan"}
    assert counts["/camera/image_raw"] == counts["/detections"] == counts["/tf"] > 10
    assert counts["/garbage_map"] > 0
    assert (tmp_path / "p" / "report.html").is_file()


def test_the_shipped_foxglove_layout_shows_every_channel():
    import json

    layout = json.loads((Path(__file__).parents[2] / "docs" /
                         "floorsight.foxglove-layout.json").read_text())
    text = json.dumps(layout["configById"])
    for topic in TOPICS.values():
        if topic != "/tf":                    # TF is used by the 3-D panel, not a topic entry
            assert f'"{topic}"' in text, topic

    def panels(node):
        return [node] if isinstance(node, str) else panels(node["first"]) + \
            panels(node["second"])

    assert sorted(panels(layout["layout"])) == sorted(layout["configById"])
