"""Every message type the ROS 2 nodes use: rosbags' Jazzy CDR bytes and cyclonedds' XCDR1
bytes are the same, both ways; names, type names, hashes, QoS and the Zenoh attachment
follow the ROS 2 conventions."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
from cyclonedds.idl import IdlStruct

from floorsight.errors import InvalidParameterError
from floorsight.geometry.transform import Transform
from floorsight.mapping.garbage_map import GarbageItem
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.ros2 import messages as msgs
from floorsight.ros2 import names, tb3, wire
from floorsight.ros2.qos import DEFAULT, LATCHED, SENSOR_DATA, TF, QoS
from floorsight.ros2.transport_zenoh import (
    attachment,
    data_keyexpr,
    labelled_attachment,
    parse_attachment,
)
from floorsight.types import CameraInfo, LaserScan, Pose2D

S = 1_234_567_891_011


def _item(i: int, x: float, y: float) -> GarbageItem:
    return GarbageItem(key=i, x=x, y=y, cov=np.eye(2), first_ns=S, last_ns=S, id=i,
                       confirmed=True, kinds=Counter({"can": 2}))


def samples() -> dict[str, object]:
    rng = np.random.default_rng(0)
    cam = CameraInfo.from_fov(64, 48, 1.2, "camera_rgb_optical_frame")
    bgr = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
    depth = rng.uniform(0.3, 3.0, (48, 64)).astype(np.float32)
    scan = LaserScan(S, "base_scan", 0.0, 2 * math.pi / 360, 0.12, 3.5,
                     rng.uniform(0.2, 3.0, 360).astype(np.float32))
    T = Transform.from_xyz_rpy((0.1, -0.2, 0.4), (0.1, 0.5, -0.3))
    return {
        "image": msgs.image_msg(bgr[..., ::-1], "rgb8", S, cam.frame_id),
        "depth": msgs.depth_msg(depth, S, cam.frame_id),
        "compressed": msgs.compressed_msg(bgr, S, cam.frame_id),
        "compressed_depth": msgs.compressed_depth_msg(depth, S, cam.frame_id),
        "camera_info": msgs.camera_info_msg(cam, S),
        "scan": msgs.scan_msg(scan),
        "odom": msgs.odom_msg(S, Pose2D(1.5, -0.5, 0.7), 0.2, -0.4),
        "tf": msgs.tf_msg([msgs.transform_msg(S, "map", "odom", T),
                           msgs.transform_msg(S, "odom", "base_footprint", T.inverse())]),
        "clock": msgs.clock_msg(S),
        "twist": msgs.twist_msg(0.2, -0.5),
        "twist_stamped": msgs.twist_stamped_msg(0.2, -0.5, S),
        "string": msgs.string_msg("follow faced=blue,green"),
        "markers": msgs.garbage_markers([_item(1, 1.0, 2.0), _item(4, -0.5, 0.25)], "map",
                                        S, {1, 9})[0],      # 9 merged away: a DELETE
        "poses": msgs.garbage_markers([_item(1, 1.0, 2.0)], "map", S)[1],
        "imu": msgs.imu_msg(S, 0.7, -0.4, (0.1, -0.08, 9.81)),
        "joint_states": msgs.joint_state_msg(S, ["wheel_left_joint", "wheel_right_joint"],
                                             [1.5, -2.25]),
        "map": msgs.occupancy_msg(OccupancyGrid(np.array([[0, 100, -1], [0, 0, 100]], np.int8),
                                                0.05, (-1.0, 0.5)), S),
    }


def _msgtype(msg: object) -> str:
    return str(msg.__msgtype__)  # type: ignore[attr-defined]


def test_every_node_type_is_covered() -> None:
    assert {_msgtype(m) for m in samples().values()} == set(msgs.ALL_TYPES)
    assert {t for t, _ in tb3.TOPICS.values()} <= set(msgs.ALL_TYPES)


@pytest.mark.parametrize("name", list(samples()))
def test_cdr_bytes_equal_cyclonedds_xcdr1_both_ways(name: str) -> None:
    msg = samples()[name]
    msgtype = _msgtype(msg)
    ours = wire.serialize(msg, msgtype)
    assert ours[:4] == b"\x00\x01\x00\x00"  # CDR little endian (XCDR1), no options
    Idl = wire.idl_type(msgtype)
    assert issubclass(Idl, IdlStruct)
    assert Idl.__idl_typename__ == wire.dds_type_name(msgtype)
    Idl.__idl__.populate()
    assert Idl.__idl__.keyless  # unkeyed ...
    pairs = Idl.__idl__.get_type_mapping().identifier_object_pair_minimal
    for pair in pairs:  # ... and final, the type and every type it holds, as ROS 2's
        flags = pair.type_object.minimal.struct_type.struct_flags
        assert flags.IS_FINAL and not flags.IS_APPENDABLE
    # rosbags bytes -> cyclonedds sample -> cyclonedds bytes
    dds_sample = Idl.deserialize(ours)
    theirs = dds_sample.serialize(use_version_2=False)
    assert theirs == ours
    # cyclonedds bytes -> rosbags message -> rosbags bytes (and padded as written on DDS)
    back = wire.deserialize(theirs, msgtype)
    assert wire.serialize(back, msgtype) == theirs
    padded = theirs + b"\0" * (-len(theirs) % 4)
    assert wire.serialize(wire.deserialize(padded, msgtype), msgtype) == ours


def test_values_survive_the_round_trip() -> None:
    s = samples()
    img = wire.deserialize(wire.serialize(s["image"], msgs.IMAGE), msgs.IMAGE)
    from floorsight.io import msgconv

    assert np.array_equal(msgconv.image_to_bgr(img), msgconv.image_to_bgr(s["image"]))
    odom = wire.deserialize(wire.serialize(s["odom"], msgs.ODOM), msgs.ODOM)
    p = msgs.pose_of_odom(odom)
    assert (round(p.x, 6), round(p.y, 6), round(p.yaw, 6)) == (1.5, -0.5, 0.7)
    assert msgs.velocity_of(s["twist_stamped"]) == (0.2, -0.5)
    info = wire.deserialize(wire.serialize(s["camera_info"], msgs.CAMERA_INFO),
                            msgs.CAMERA_INFO)
    cam = msgconv.camera_info_from_msg(info)
    assert cam.width == 64 and cam.frame_id == "camera_rgb_optical_frame"


def test_compressed_streams_decode() -> None:
    s = samples()
    yy, xx = np.mgrid[0:48, 0:64]
    smooth = np.dstack([xx * 4, yy * 5, 255 - xx * 2]).astype(np.uint8)
    jpg = msgs.compressed_msg(smooth, S, "cam")
    bgr = msgs.bgr_of(wire.deserialize(wire.serialize(jpg, msgs.COMPRESSED), msgs.COMPRESSED))
    assert np.abs(bgr.astype(int) - smooth.astype(int)).mean() < 3
    depth = msgs.depth_of(s["compressed_depth"])
    assert np.nanmax(np.abs(depth - msgs.depth_of(s["depth"]))) <= 0.0005 + 1e-6
    assert tb3.camera_topic(tb3.DEPTH, "compressedDepth") == (
        "/camera/depth/image_raw/compressedDepth", msgs.COMPRESSED)
    with pytest.raises(InvalidParameterError, match="theora"):
        tb3.camera_topic(tb3.IMAGE, "theora")


def test_type_names_and_hashes() -> None:
    assert wire.dds_type_name("geometry_msgs/msg/TwistStamped") == \
        "geometry_msgs::msg::dds_::TwistStamped_"
    assert wire.ros_type_name("sensor_msgs::msg::dds_::Image_") == "sensor_msgs/msg/Image"
    # The hash ROS 2 Jazzy publishes for std_msgs/msg/String (rmw_zenoh's examples).
    assert wire.type_hash("std_msgs/msg/String") == (
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18")
    for t in msgs.ALL_TYPES:
        h = wire.type_hash(t)
        assert h.startswith("RIHS01_") and len(h) == 7 + 64


def test_topic_names() -> None:
    assert names.dds_topic("/camera/image_raw") == "rt/camera/image_raw"
    assert names.ros_topic("rt/cmd_vel") == "/cmd_vel"
    assert names.ros_topic("DCPSParticipant") is None
    assert names.resolve("~/state", "/", "line_follower") == "/line_follower/state"
    assert names.resolve("/cmd_vel", "/tb3_0", "x", {"/cmd_vel": "cmd"}) == "/tb3_0/cmd"
    assert data_keyexpr(7, "/camera/image_raw", msgs.IMAGE) == (
        "7/camera/image_raw/sensor_msgs::msg::dds_::Image_/" + wire.type_hash(msgs.IMAGE))


def test_qos_follow_ros2_conventions() -> None:
    image_qos = tb3.TOPICS[tb3.IMAGE][1]
    assert (image_qos.reliable, image_qos.transient_local) == (False, False)
    assert tb3.TOPICS[tb3.SCAN][1] == SENSOR_DATA
    assert tb3.TOPICS[tb3.CMD_VEL] == ("geometry_msgs/msg/TwistStamped", DEFAULT)
    assert DEFAULT.reliable and not DEFAULT.transient_local and DEFAULT.depth == 10
    assert tb3.TOPICS[tb3.TF_STATIC][1] == LATCHED and LATCHED.transient_local
    assert tb3.TOPICS[tb3.MARKERS][1].transient_local
    assert tb3.TOPICS[tb3.TF_TOPIC][1] == TF
    # A reliable subscriber does not match a best-effort publisher; the reverse matches.
    assert not QoS(reliable=True).compatible_with(SENSOR_DATA)
    assert SENSOR_DATA.compatible_with(DEFAULT)
    assert not LATCHED.compatible_with(DEFAULT)


def test_dds_qos_carries_xcdr1_and_the_type_hash() -> None:
    from cyclonedds.core import Policy

    from floorsight.ros2.transport_dds import endpoint_qos

    q = endpoint_qos(msgs.IMAGE, SENSOR_DATA)
    assert q[Policy.DataRepresentation] == Policy.DataRepresentation(
        use_cdrv0_representation=True)
    assert q[Policy.Reliability] == Policy.Reliability.BestEffort
    assert q[Policy.Userdata].data == f"typehash={wire.type_hash(msgs.IMAGE)};".encode()
    latched = endpoint_qos(msgs.TF, LATCHED)
    assert latched[Policy.Durability] == Policy.Durability.TransientLocal


def test_zenoh_attachment_is_zenoh_ext_serialisation() -> None:
    """rmw_zenoh 0.2.4+ serialises (int64 sequence number, int64 timestamp,
    std::array<uint8_t, 16> GID) with zenoh-ext's serializer; zenoh's own Python
    serialiser gives the same bytes for the same values. The older labelled layout is
    still read."""
    from zenoh.ext import Int64, z_serialize

    gid = bytes(range(16))
    ours = attachment(42, S, gid)
    theirs = z_serialize((Int64(42), Int64(S), gid)).to_bytes()
    assert ours == theirs and len(ours) == 33
    want = {"sequence_number": 42, "source_timestamp": S, "source_gid": gid}
    assert parse_attachment(ours) == want
    old = z_serialize(("sequence_number", Int64(42), "source_timestamp", Int64(S),
                       "source_gid", gid)).to_bytes()
    assert labelled_attachment(42, S, gid) == old and parse_attachment(old) == want
    with pytest.raises(InvalidParameterError):
        parse_attachment(ours[:-1])
    assert SENSOR_DATA.zenoh_keyexpr() == "2::,5:,:,:,,"
    assert LATCHED.zenoh_keyexpr() == ":1:,1:,:,:,,"
