"""The ROS 2 sim_bridge over Zenoh (rmw_zenoh's protocol), in its own process, with a Zenoh
router started here (eclipse-zenoh in router mode; no zenohd on PyPI/Debian 12), seen and
driven by a plain zenoh session written here. Everything on 127.0.0.1, no scouting."""

from __future__ import annotations

import struct
import threading
import time

import zenoh
from rosbags.typesys import Stores, get_typestore

from tests.ros2.conftest import Procs, start_router, wait_for, zenoh_session

TS = get_typestore(Stores.ROS2_JAZZY)


def key(domain: int, topic: str, msgtype: str) -> str:
    """rmw_zenoh's key expression of a topic, from rosbags' type hash."""
    pkg, kind, name = msgtype.split("/")
    return f"{domain}/{topic}/{pkg}::{kind}::dds_::{name}_/{TS.hash_rihs01(msgtype)}"


def _attachment(seq: int, stamp: int, gid: bytes) -> bytes:
    """rmw_zenoh 0.2.4+'s attachment, built from its attachment_helpers.cpp: int64 sequence
    number, int64 source timestamp, the GID as a zenoh-ext sequence (length 16, bytes)."""
    return struct.pack("<qq", seq, stamp) + bytes([len(gid)]) + gid


def test_plain_zenoh_sees_images_and_drives_the_sim_bridge(procs: Procs, domain_id: int
                                                           ) -> None:
    router, endpoint = start_router(procs)
    bridge = procs.start("ros2", "sim_bridge", "--middleware", "zenoh", "--zenoh-connect",
                         endpoint, "--domain-id", str(domain_id), "--ros-args",
                         "-p", "size:=160x120", "-p", "depth:=false", "-p", "duration:=60",
                         name="sim_bridge")
    session = zenoh_session(endpoint)
    lock = threading.Lock()
    images: list[tuple[object, bytes]] = []
    odoms: list[object] = []

    def on_image(sample: zenoh.Sample) -> None:
        msg = TS.deserialize_cdr(sample.payload.to_bytes(), "sensor_msgs/msg/Image")
        att = sample.attachment.to_bytes() if sample.attachment is not None else b""
        with lock:
            images.append((msg, att))

    def on_odom(sample: zenoh.Sample) -> None:
        msg = TS.deserialize_cdr(sample.payload.to_bytes(), "nav_msgs/msg/Odometry")
        with lock:
            odoms.append(msg)

    tokens: set[str] = set()

    def on_token(sample: zenoh.Sample) -> None:
        with lock:
            tokens.add(str(sample.key_expr))

    graph = session.liveliness().declare_subscriber(f"@ros2_lv/{domain_id}/**", on_token,
                                                    history=True)
    subs = [graph, session.declare_subscriber(key(domain_id, "camera/image_raw",
                                            "sensor_msgs/msg/Image"), on_image),
            session.declare_subscriber(key(domain_id, "odom", "nav_msgs/msg/Odometry"),
                                       on_odom)]
    cmd_key = key(domain_id, "cmd_vel", "geometry_msgs/msg/TwistStamped")
    cmd = session.declare_publisher(cmd_key)
    try:
        wait_for(lambda: len(images) >= 2 and bool(odoms), 60,
                 "camera images and odometry over zenoh", procs=[router, bridge])
        with lock:
            (img, att0), (_, att1) = images[0], images[1]
        assert (img.width, img.height, img.encoding) == (160, 120, "rgb8")  # type: ignore
        assert len(img.data) == 160 * 120 * 3  # type: ignore[attr-defined]
        # rmw_zenoh 0.2.4+'s attachment: sequence number (counting up), timestamp, the
        # 16-byte GID, positionally (33 bytes)
        assert len(att0) == len(att1) == 33 and att0[16] == 16
        seq0, stamp = struct.unpack_from("<qq", att0)
        seq1 = struct.unpack_from("<q", att1)[0]
        assert seq1 > seq0 >= 1
        assert att0[17:] == att1[17:]
        assert abs(stamp - time.time_ns()) < 60 * 10**9

        # liveliness tokens: the node, its publishers and its subscriber are in the graph
        wanted = ("/NN/%/%/sim_bridge",
                  "/MP/%/%/sim_bridge/%camera%image_raw/sensor_msgs::msg::dds_::Image_/RIHS01_",
                  "/MS/%/%/sim_bridge/%cmd_vel/geometry_msgs::msg::dds_::TwistStamped_/")
        def seen() -> bool:
            with lock:
                return all(any(w in t for t in tokens) for w in wanted)
        wait_for(seen, 20,
                 "the sim_bridge's liveliness tokens", procs=[router, bridge])
        # the GID is rmw_zenoh's: XXH3-128 of the publisher's liveliness key
        import xxhash

        with lock:
            image_token = next(t for t in tokens if wanted[1] in t)
        digest = xxhash.xxh3_128(image_token.encode()).intdigest()
        assert att0[17:] == digest.to_bytes(16, "little")

        x0 = odoms[-1].pose.pose.position.x  # type: ignore[attr-defined]
        T = TS.types
        gid = bytes(range(16))
        seq = 0

        def moved() -> bool:
            nonlocal seq
            seq += 1
            now = time.time_ns()
            msg = T["geometry_msgs/msg/TwistStamped"](
                header=T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](sec=now // 10**9,
                                                           nanosec=now % 10**9),
                    frame_id="base_link"),
                twist=T["geometry_msgs/msg/Twist"](
                    linear=T["geometry_msgs/msg/Vector3"](x=0.2, y=0.0, z=0.0),
                    angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)))
            cmd.put(bytes(TS.serialize_cdr(msg, "geometry_msgs/msg/TwistStamped")),
                    attachment=_attachment(seq, now, gid))
            with lock:
                return odoms[-1].pose.pose.position.x > x0 + 0.15  # type: ignore
        wait_for(moved, 30, "odometry to show the robot moved 15 cm", poll=0.1,
                 procs=[router, bridge])
        assert odoms[-1].twist.twist.linear.x > 0.05  # type: ignore[attr-defined]

        # `ros2 topic list -t` / `echo` from the floorsight CLI, over Zenoh
        common = ("--middleware", "zenoh", "--zenoh-connect", endpoint,
                  "--domain-id", str(domain_id))
        topics = procs.run("ros2", "topics", "--wait", "2", *common)
        assert topics.returncode == 0, topics.stderr
        lines = topics.stdout.splitlines()
        assert "/camera/image_raw [sensor_msgs/msg/Image]" in lines, lines
        assert "/cmd_vel [geometry_msgs/msg/TwistStamped]" in lines, lines
        static = procs.run("ros2", "echo", "/tf_static", "--once", *common)
        assert "child_frame_id: camera_rgb_optical_frame" in static.stdout, static.stderr
        assert procs.stop(bridge) == 0, procs.logs()
    finally:
        for s in subs:
            s.undeclare()
        cmd.undeclare()
        session.close()
