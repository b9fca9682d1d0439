"""Recorded bags: ROS 1 ``.bag``, ROS 2 ``.db3`` and ``.mcap`` (via rosbags), written from
simulator runs with the TurtleBot3 topic names and read back into core types.

Example:
    >>> fmt_of("run.bag"), fmt_of("run.mcap")
    ('ros1', 'mcap')
"""

from __future__ import annotations

import logging
import math
import os
import shutil
import struct
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from floorsight.atomic import ensure_folder
from floorsight.errors import BagError, InvalidParameterError, OutputError, brief
from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.io.drivers import driver_style
from floorsight.io.ros1_msgdefs import MSGDEFS as ROS1_MSGDEFS
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.types import CameraInfo, Frame, LaserScan, Odometry, Pose2D

FORMATS = ("ros1", "ros2", "mcap")
RGB, RGB_INFO = "/camera/rgb/image_raw", "/camera/rgb/camera_info"
DEPTH, DEPTH_INFO = "/camera/depth/image_raw", "/camera/depth/camera_info"
#: The camera topics of a recording: Noetic's TurtleBot3 names in ROS 1 bags, Jazzy's
#: (``/camera/image_raw``, ``/camera/camera_info``) in ROS 2 bags.
CAMERA_TOPICS = {True: (RGB, RGB_INFO, DEPTH, DEPTH_INFO),
                 False: ("/camera/image_raw", "/camera/camera_info", DEPTH, DEPTH_INFO)}
TF_MSG = "geometry_msgs/TransformStamped[] transforms\n"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
log = logging.getLogger(__name__)


def fmt_of(path: str | Path) -> str:
    """The bag format a path names: ``.bag`` ROS 1, ``.mcap`` MCAP, else ROS 2 sqlite."""
    p = Path(path)
    return "ros1" if p.suffix == ".bag" else "mcap" if p.suffix == ".mcap" else "ros2"


def _typestore(ros1: bool) -> Any:
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_JAZZY)
    if "tf2_msgs/msg/TFMessage" not in ts.types:
        ts.register(get_types_from_msg(TF_MSG, "tf2_msgs/msg/TFMessage"))
    return ts


def _qos(latched: bool) -> Any:
    """The offered QoS of a recorded publisher: reliable, keep last 10 (volatile), or for a
    latched topic keep last 1, transient local."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    never = QosTime(sec=0x7FFFFFFF, nsec=0xFFFFFFFF)
    return Qos(history=QosHistory.KEEP_LAST, depth=1 if latched else 10,
               reliability=QosReliability.RELIABLE,
               durability=QosDurability.TRANSIENT_LOCAL if latched else
               QosDurability.VOLATILE,
               deadline=never, lifespan=never, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=never, avoid_ros_namespace_conventions=False)


class _ChunkedWriter1(Writer1):
    """rosbags' ROS 1 writer, made to survive a kill as ``rosbag record`` does: each
    connection record is written into the chunk where the connection first appears (not
    only into the index at the end), and the file is flushed after every chunk (1 MB), so a
    bag cut anywhere can be read up to its last whole record (see
    :mod:`floorsight.io.bag_recovery`)."""

    def add_connection(self, *args: Any, **kwargs: Any) -> Any:
        conn = super().add_connection(*args, **kwargs)
        self.write_connection(conn, self.chunks[-1].data)
        return conn

    def write_chunk(self, chunk: Any) -> None:
        super().write_chunk(chunk)
        if self.bio is not None:
            self.bio.flush()


class SimBagWriter:
    """Writes simulator steps as a bag with the TurtleBot3 topic names.

    ROS 1: ``PATH.bag``, with connection records in its chunks and flushed chunk by chunk,
    so that a recording killed midway is read up to the cut. ROS 2: a folder ``PATH`` with
    ``metadata.yaml`` and the ``.db3`` or ``.mcap`` file, as ``ros2 bag record`` makes.

    ``compressed=True`` writes the camera as a real robot's recording usually holds it:
    image_transport's ``…/image_raw/compressed`` (JPEG) and ``…/compressedDepth`` (PNG of
    millimetres) instead of raw images. ``driver`` stamps the camera and links it in TF as
    a real driver and URDF do (:mod:`floorsight.io.drivers`: ``noetic_cv_camera``,
    ``jazzy_gazebo``).

    Raises:
        BagError: an unknown format, or ``path`` exists.
        OutputError: ``path`` cannot be created.
    """

    def __init__(self, path: str | Path, fmt: str, camera: CameraInfo,
                 T_base_cam: Transform, laser_xyz: tuple[float, float, float],
                 compressed: bool = False, driver: str = "sim") -> None:
        self.style = driver_style(driver)
        self.compressed = compressed or self.style.compressed
        if fmt not in FORMATS:
            raise BagError(f"bag format {fmt!r}: allowed {', '.join(FORMATS)}")
        self.path = Path(path)
        self.fmt = fmt
        self.ros1 = fmt == "ros1"
        self.ts = _typestore(self.ros1)
        if self.path.exists():
            raise BagError(f"{self.path}: already exists; nothing is overwritten")
        ensure_folder(self.path.parent, "--out")
        try:
            if self.ros1:
                self._w: Any = _ChunkedWriter1(self.path)
            else:
                plugin = StoragePlugin.MCAP if fmt == "mcap" else StoragePlugin.SQLITE3
                self._w = Writer2(self.path, version=9, storage_plugin=plugin)
            self._w.open()
        except OSError as err:
            raise OutputError(f"--out {self.path}: cannot write the bag "
                              f"({err.strerror or err})") from err
        self._conns: dict[str, Any] = {}
        self.camera = camera
        self.T_base_cam = T_base_cam
        self.laser_xyz = laser_xyz
        self._static_written = False
        self._seq = 0
        self._steps = 0

    # -- message builders --------------------------------------------------------------

    def _T(self, name: str) -> Any:
        return self.ts.types[name]

    def _stamp(self, stamp_ns: int) -> Any:
        return self._T("builtin_interfaces/msg/Time")(sec=stamp_ns // 10**9,
                                                      nanosec=stamp_ns % 10**9)

    def _header(self, stamp_ns: int, frame_id: str) -> Any:
        H = self._T("std_msgs/msg/Header")
        if self.ros1:
            self._seq += 1
            return H(seq=self._seq, stamp=self._stamp(stamp_ns), frame_id=frame_id)
        return H(stamp=self._stamp(stamp_ns), frame_id=frame_id)

    def _image(self, stamp_ns: int, frame_id: str, fields: dict[str, Any]) -> Any:
        return self._T("sensor_msgs/msg/Image")(header=self._header(stamp_ns, frame_id),
                                                **fields)

    def _compressed(self, stamp_ns: int, frame_id: str, fields: dict[str, Any]) -> Any:
        data = np.frombuffer(bytes(fields["data"]), np.uint8)
        return self._T("sensor_msgs/msg/CompressedImage")(
            header=self._header(stamp_ns, frame_id), format=fields["format"], data=data)

    def _camera_info(self, stamp_ns: int, frame_id: str) -> Any:
        f = msgconv.camera_info_fields(self.camera, ros2=not self.ros1)
        ROI = self._T("sensor_msgs/msg/RegionOfInterest")
        arrays = {k: np.asarray(v, np.float64) for k, v in f.items() if len(k) == 1}
        return self._T("sensor_msgs/msg/CameraInfo")(
            header=self._header(stamp_ns, frame_id), height=f["height"], width=f["width"],
            distortion_model=f["distortion_model"], **arrays, binning_x=0, binning_y=0,
            roi=ROI(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))

    def _transform(self, stamp_ns: int, parent: str, child: str, T: Transform) -> Any:
        G = self.ts.types
        (x, y, z), q = msgconv.transform_fields(T)
        return G["geometry_msgs/msg/TransformStamped"](
            header=self._header(stamp_ns, parent), child_frame_id=child,
            transform=G["geometry_msgs/msg/Transform"](
                translation=G["geometry_msgs/msg/Vector3"](x=x, y=y, z=z),
                rotation=G["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])))

    def _connect(self, topic: str, msgtype: str) -> Any:
        """A connection as ``rosbag record`` / ``ros2 bag record`` store it: ROS 1 with the
        full message definition (comments included, so ``rosbag check`` has nothing to
        migrate) and ``/tf_static`` and ``/map`` latched; ROS 2 with the type hash and the
        publisher's QoS (``/tf_static`` and ``/map`` reliable and transient-local, so a
        replay keeps them latched)."""
        latched = topic in ("/tf_static", "/map")
        if self.ros1:
            md5, text = ROS1_MSGDEFS.get(msgtype, (None, None))
            return self._w.add_connection(topic, msgtype, typestore=self.ts, msgdef=text,
                                          md5sum=md5, latching=1 if latched else None)
        return self._w.add_connection(topic, msgtype, typestore=self.ts,
                                      rihs01=self.ts.hash_rihs01(msgtype),
                                      offered_qos_profiles=[_qos(latched)])

    def _write(self, topic: str, msgtype: str, stamp_ns: int, msg: Any) -> None:
        if topic not in self._conns:
            self._conns[topic] = self._connect(topic, msgtype)
        data = self.ts.serialize_ros1(msg, msgtype) if self.ros1 else \
            self.ts.serialize_cdr(msg, msgtype)
        self._w.write(self._conns[topic], stamp_ns, data)

    # -- public ------------------------------------------------------------------------

    def write_step(self, frame: Frame | None, odom: Odometry, scan: LaserScan | None,
                   map_pose: Pose2D) -> None:
        """One simulator step: camera (colour, depth, infos), /odom, /scan and /tf
        (map -> odom -> base_footprint), plus /tf_static once."""
        s = odom.stamp_ns
        if not self._static_written:
            T_base_laser = Transform(np.eye(3), np.array(self.laser_xyz))
            tfs = [self._transform(s, parent, child, T) for parent, child, T in
                   self.style.links(self.T_base_cam, self.camera.frame_id)]
            tfs.append(self._transform(s, "base_footprint", "base_scan", T_base_laser))
            self._write("/tf_static", "tf2_msgs/msg/TFMessage", s,
                        self._T("tf2_msgs/msg/TFMessage")(transforms=tfs))
            self._static_written = True
        T_map_base = Transform.from_pose2d(map_pose)
        T_odom_base = Transform.from_pose2d(odom.pose)
        T_map_odom = T_map_base @ T_odom_base.inverse()
        self._write("/tf", "tf2_msgs/msg/TFMessage", s, self._T("tf2_msgs/msg/TFMessage")(
            transforms=[self._transform(s, "map", "odom", T_map_odom),
                        self._transform(s, "odom", "base_footprint", T_odom_base)]))
        G = self.ts.types
        p = odom.pose
        qz, qw = math.sin(p.yaw / 2), math.cos(p.yaw / 2)
        pose = G["geometry_msgs/msg/PoseWithCovariance"](
            pose=G["geometry_msgs/msg/Pose"](
                position=G["geometry_msgs/msg/Point"](x=p.x, y=p.y, z=0.0),
                orientation=G["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=qz, w=qw)),
            covariance=np.zeros(36))
        twist = G["geometry_msgs/msg/TwistWithCovariance"](
            twist=G["geometry_msgs/msg/Twist"](
                linear=G["geometry_msgs/msg/Vector3"](x=odom.linear, y=0.0, z=0.0),
                angular=G["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=odom.angular)),
            covariance=np.zeros(36))
        self._write("/odom", "nav_msgs/msg/Odometry", s, G["nav_msgs/msg/Odometry"](
            header=self._header(s, "odom"), child_frame_id="base_footprint", pose=pose,
            twist=twist))
        if scan is not None:
            n = len(scan.ranges)
            self._write("/scan", "sensor_msgs/msg/LaserScan", s, G["sensor_msgs/msg/LaserScan"](
                header=self._header(s, scan.frame_id), angle_min=scan.angle_min,
                angle_max=scan.angle_min + scan.angle_increment * (n - 1),
                angle_increment=scan.angle_increment, time_increment=0.0, scan_time=0.0,
                range_min=scan.range_min, range_max=scan.range_max,
                ranges=scan.ranges.astype(np.float32), intensities=np.zeros(0, np.float32)))
        if frame is not None:
            rgb, rgb_info, depth, depth_info = CAMERA_TOPICS[self.ros1]
            fid = self.style.stamped_frame(frame.camera_info.frame_id)
            if self.compressed:
                self._write(rgb + "/compressed", "sensor_msgs/msg/CompressedImage", s,
                            self._compressed(s, fid, msgconv.compressed_fields(frame.bgr)))
            else:
                self._write(rgb, "sensor_msgs/msg/Image", s,
                            self._image(s, fid, msgconv.image_fields(frame.bgr, "bgr8")))
            self._write(rgb_info, "sensor_msgs/msg/CameraInfo", s, self._camera_info(s, fid))
            if frame.depth is not None and self.style.depth:
                if self.compressed:
                    self._write(depth + "/compressedDepth", "sensor_msgs/msg/CompressedImage",
                                s, self._compressed(
                                    s, fid, msgconv.compressed_depth_fields(frame.depth)))
                else:
                    self._write(depth, "sensor_msgs/msg/Image", s, self._image(
                        s, fid, msgconv.depth_fields(frame.depth, "32FC1")))
                self._write(depth_info, "sensor_msgs/msg/CameraInfo", s,
                            self._camera_info(s, fid))
        self._steps += 1
        if not self.ros1 and self._steps % self.SYNC_EVERY == 0:
            self._sync()

    def write_map(self, grid: OccupancyGrid, stamp_ns: int) -> None:
        """The occupancy map on ``/map``, latched, as map_server publishes it (``process``
        then drops detections in its occupied cells, as with ``--map``)."""
        self.write_grid("/map", grid, stamp_ns)

    def write_grid(self, topic: str, grid: OccupancyGrid, stamp_ns: int,
                   yaw: float = 0.0) -> None:
        """Any ``nav_msgs/OccupancyGrid`` (a costmap; ``yaw`` rotates its origin)."""
        f = msgconv.grid_fields(grid)
        x, y = f["origin_xy"]
        origin = self._T("geometry_msgs/msg/Pose")(
            position=self._T("geometry_msgs/msg/Point")(x=x, y=y, z=0.0),
            orientation=self._T("geometry_msgs/msg/Quaternion")(
                x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))
        info = self._T("nav_msgs/msg/MapMetaData")(
            map_load_time=self._stamp(stamp_ns), resolution=f["resolution"],
            width=f["width"], height=f["height"], origin=origin)
        self._write(topic, "nav_msgs/msg/OccupancyGrid", stamp_ns,
                    self._T("nav_msgs/msg/OccupancyGrid")(
                        header=self._header(stamp_ns, grid.frame_id), info=info,
                        data=np.asarray(f["data"], np.int8)))

    #: Steps between commits of a ROS 2 sqlite bag (and flushes of an MCAP file), so that a
    #: killed recording keeps all but its last second or so.
    SYNC_EVERY = 15

    def _sync(self) -> None:
        storage = getattr(self._w, "storage", None)
        conn = getattr(storage, "conn", None)
        if conn is not None:
            conn.commit()
        bio = getattr(storage, "bio", None)
        if bio is not None:
            bio.flush()

    def close(self) -> None:
        """Finish the bag (index, metadata)."""
        self._w.close()

    def __enter__(self) -> SimBagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


# ------------------------------------------------------------------------ reading ----


@dataclass
class BagTopics:
    """Which topics hold what."""

    rgb: str
    depth: str | None
    info: str | None
    listing: dict[str, str] = field(default_factory=dict)


def _bag_paths(paths: Sequence[str | Path]) -> list[Path]:
    out = []
    for p in map(Path, paths):
        try:
            if not p.exists():
                raise BagError(f"{p}: no such bag")
            p.stat()
        except BagError:
            raise
        except OSError as err:
            raise BagError(f"{p}: cannot read ({err.strerror or err})") from err
        if p.is_file() and p.suffix in (".db3", ".mcap") and (p.parent / "metadata.yaml").exists():
            p = p.parent
        out.append(p)
    return out


def open_bags(paths: Sequence[str | Path]) -> AnyReader:
    """An opened rosbags AnyReader over the bags (ROS 1 files, ROS 2 folders or their
    ``.db3`` / ``.mcap`` files).

    Raises:
        BagError: a path that is missing or not a bag.
    """
    bag_paths = _bag_paths(paths)
    try:
        return _open_reader(bag_paths)
    except Exception as err:  # rosbags raises its own families per format
        first_err = err
    # A recording killed before it closed: a ROS 1 bag has no index, a ROS 2 folder no
    # metadata.yaml (and an MCAP file no summary). Read each as far as it goes.
    recovered: list[Path] = []
    try:
        for i, p in enumerate(bag_paths):
            fixed = _recover_if_unclosed(p)
            if fixed is not None:
                bag_paths[i] = fixed
                recovered.append(fixed)
        if not recovered:
            raise first_err
        return _open_reader(bag_paths)
    except BagError:
        raise
    except Exception as err:
        raise BagError(f"{', '.join(map(str, paths))}: cannot read as a bag "
                       f"({_cut(str(err))})") from err
    finally:
        for p in recovered:   # the readers hold their files open; the names can go
            if p.is_dir():
                shutil.rmtree(p.parent, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)


def _recover_if_unclosed(p: Path) -> Path | None:
    """A temporary, readable copy of what an unclosed recording holds, or None when ``p``
    is not an unclosed recording."""
    if p.is_file() and p.suffix == ".bag" and _looks_ros1(p) and not _ros1_opens(p):
        return _recover(p)
    # Only called when opening failed: a ROS 2 folder (or its storage file) that did not
    # open is read from its storage file directly, metadata.yaml or not.
    ros2 = any(p.glob("*.db3")) or any(p.glob("*.mcap")) if p.is_dir() else \
        p.suffix in (".db3", ".mcap")
    return _recover_ros2(p) if ros2 else None


def _recover_ros2(path: Path) -> Path:
    from floorsight.io.bag_recovery import recover_ros2

    dest = Path(tempfile.mkdtemp(prefix=f".{path.stem}.recovered.")) / "bag"
    try:
        scan = recover_ros2(path, dest, _typestore(False))
    except BaseException:
        shutil.rmtree(dest.parent, ignore_errors=True)
        raise
    log.warning("%s: the recording was not closed (killed?); recovered %d messages on %d "
                "topics from %s of %s bytes of %s%s", path, scan.messages, len(scan.topics),
                f"{scan.bytes_read:,}", f"{scan.size:,}", scan.storage,
                f" (stopped at {scan.stopped})" if scan.stopped else "")
    return dest


def _cut(text: str, limit: int = 300) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit] + "…"


def _open_reader(bag_paths: list[Path]) -> AnyReader:
    reader = AnyReader(bag_paths, default_typestore=_typestore(True))
    reader.open()
    return reader


def _looks_ros1(path: Path) -> bool:
    from floorsight.io.bag_recovery import MAGIC

    with path.open("rb") as f:
        return f.read(len(MAGIC)) == MAGIC


def _ros1_opens(path: Path) -> bool:
    from rosbags.rosbag1 import Reader

    try:
        with Reader(path):
            return True
    except Exception:
        return False


def _recover(path: Path) -> Path:
    """Rewrite the readable part of the unindexed ROS 1 bag ``path`` into a temporary bag;
    log how much was recovered."""
    from floorsight.io.bag_recovery import recover_ros1

    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.recovered.", suffix=".bag")
    os.close(fd)
    dest = Path(name)
    dest.unlink()
    try:
        scan = recover_ros1(path, dest)
    except BaseException:
        dest.unlink(missing_ok=True)
        raise
    log.warning("%s: the bag has no index (cut short?); recovered %d messages on %d "
                "topics from %s of %s bytes (stopped at %s)", path, scan.messages,
                len(scan.connections), f"{scan.bytes_read:,}", f"{scan.size:,}",
                scan.stopped or "the end")
    return dest


def find_topics(reader: AnyReader, rgb: str | None = None, depth: str | None = None,
                info: str | None = None) -> BagTopics:
    """Find the colour, depth and camera-info topics by type and encoding (or check the
    named ones).

    Raises:
        BagError: listing what the bag does contain.
    """
    listing = {c.topic: c.msgtype for c in reader.connections}

    def fail(what: str) -> BagError:
        lines = ", ".join(f"{t} ({m})" for t, m in sorted(listing.items()))
        return BagError(f"{what}; the bag has: {lines}")

    for name, topic in (("--rgb", rgb), ("--depth", depth), ("--info", info)):
        if topic is not None and topic not in listing:
            raise fail(f"{name} {topic} is not in the bag")
    images = [t for t, m in listing.items() if m == "sensor_msgs/msg/Image"]
    packed = [t for t, m in listing.items() if m == COMPRESSED]
    encodings = {}
    for t in images + packed:
        conns = [c for c in reader.connections if c.topic == t]
        for tries, (conn, _, raw) in enumerate(_messages(reader, conns)):
            try:
                first: Any = reader.deserialize(raw, conn.msgtype)
                encodings[t] = str(first.format if conn.msgtype == COMPRESSED
                                   else first.encoding)
                break
            except Exception:   # a corrupt message: look at the next ones
                if tries >= 20:
                    break
    # image_transport's compressed streams: "rgb8; jpeg compressed bgr8" (colour) and
    # "16UC1; compressedDepth png" (depth); raw topics are preferred when both are there.
    packed_depth = [t for t in packed if "compressedDepth" in encodings.get(t, "")]
    packed_colour = [t for t in packed if t in encodings and t not in packed_depth]
    if rgb is None:
        colour = [t for t in images if encodings.get(t) in ("bgr8", "rgb8", "bgra8", "rgba8")]
        colour = colour or packed_colour
        if not colour:
            raise fail("no colour image topic (sensor_msgs/Image bgr8/rgb8, or "
                       "CompressedImage)")
        rgb = sorted(colour, key=lambda t: ("color" not in t and "rgb" not in t, t))[0]
    if depth is None:
        d = [t for t in images if encodings.get(t) in msgconv.DEPTH_ENCODINGS] or packed_depth
        depth = sorted(d, key=lambda t: ("aligned" not in t, t))[0] if d else None
    if depth is not None and depth == rgb:
        raise BagError(f"{rgb} cannot be both the colour and the depth topic")
    if depth is not None and depth in encodings and depth not in packed_depth and \
            encodings[depth] not in msgconv.DEPTH_ENCODINGS:
        raise BagError(f"depth topic {depth} has encoding {brief(encodings[depth], 40)}; allowed: "
                       f"{', '.join(msgconv.DEPTH_ENCODINGS)}")
    if rgb in encodings and rgb not in packed and encodings[rgb] not in msgconv.ENCODINGS:
        raise BagError(f"colour topic {rgb} has encoding {brief(encodings[rgb], 40)}, which is not "
                       f"supported; allowed: {', '.join(msgconv.ENCODINGS)}")
    if info is None:
        prefix = rgb.removesuffix("/compressed").rsplit("/", 1)[0]
        infos = [t for t, m in listing.items() if m == "sensor_msgs/msg/CameraInfo"]
        same = [t for t in infos if t.startswith(prefix + "/")]
        candidates = same or infos
        info = candidates[0] if candidates else None
    if info is None:
        raise fail("no sensor_msgs/CameraInfo topic for the camera model")
    return BagTopics(rgb, depth, info, listing)


def read_map(reader: AnyReader, frame: str | None = None
             ) -> tuple[str, OccupancyGrid] | None:
    """The bag's occupancy map, if it recorded one: the last ``nav_msgs/OccupancyGrid`` on
    a topic named ``map`` (``/map``, ``/tb3_0/map``; the shortest name first), as
    map_server, gmapping or cartographer publish it; None without one. Other grids (a
    move_base costmap) are not maps of the shelves and are never taken.

    Raises:
        BagError: a map that cannot be read (rotated, empty, cells missing), or is in
            another frame than ``frame`` (when given).
    """
    maps = sorted({c.topic for c in reader.connections
                   if c.msgtype == "nav_msgs/msg/OccupancyGrid"
                   and c.topic.rstrip("/").rsplit("/", 1)[-1] == "map"},
                  key=lambda t: (len(t), t))
    if not maps:
        return None
    topic = maps[0]
    last = None
    for conn, _, raw in _messages(reader, [c for c in reader.connections if c.topic == topic]):
        last = (conn, raw)
    if last is None:
        return None
    try:
        return topic, msgconv.grid_from_msg(reader.deserialize(last[1], last[0].msgtype),
                                            frame)
    except InvalidParameterError as err:
        raise BagError(f"{topic}: {err}") from err
    except (AnyReaderError, struct.error, ValueError, TypeError, IndexError) as err:
        raise BagError(f"{topic}: the map message cannot be read ({_cut(str(err), 200)})"
                       ) from err


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 10**9 + int(header.stamp.nanosec)


def _T_of(tr: Any) -> Transform:
    """A recorded transform, checked as live ones are (:func:`msgconv.transform_from_msg`)."""
    try:
        return msgconv.transform_from_msg(tr)
    except InvalidParameterError as err:
        raise BagError(f"transform {tr.header.frame_id} -> {tr.child_frame_id}: "
                       f"{str(err).split(': ', 1)[-1]}") from err


def _tf_item(tr: Any, static: bool) -> tuple[int, str, str, Transform, bool]:
    return (_stamp_ns(tr.header), str(tr.header.frame_id), str(tr.child_frame_id), _T_of(tr),
            static)


def _messages(reader: AnyReader, conns: list[Any]) -> Iterator[tuple[Any, int, bytes]]:
    """``reader.messages(connections=conns)``, but nothing for an empty list (rosbags reads
    every connection then), and a damaged stream ends the iteration with a log line
    instead of an exception."""
    if not conns:
        return
    try:
        yield from reader.messages(connections=conns)
    except Exception as err:  # rosbags' reader errors of each format
        log.warning("stopped reading %s: %s", ", ".join(sorted({c.topic for c in conns})),
                    _cut(str(err), 200))


def read_stream(reader: AnyReader, topics: BagTopics, max_depth_gap_ns: int = 30_000_000
                ) -> Iterator[tuple[str, Any]]:
    """Everything the garbage pipeline needs, in time order:
    ``("tf", (stamp, parent, child, Transform, static))``, ``("info", CameraInfo)`` and
    ``("frame", Frame)`` (colour with the nearest depth, when within ``max_depth_gap_ns``).
    Undecodable messages are yielded as ``("bad", reason)`` and skipped."""
    # Static transforms hold at any time, but a recorder stamps a latched /tf_static when
    # it arrives, which may be after the first images: read them first.
    # rosbags reads *every* connection when given none: never pass an empty list.
    static = [c for c in reader.connections if c.topic == "/tf_static"]
    for conn, _, raw in _messages(reader, static):
        try:
            msg_s: Any = reader.deserialize(raw, conn.msgtype)
            items = [("tf", _tf_item(tr, True)) for tr in msg_s.transforms]
        except Exception as err:  # a malformed message: counted, not fatal
            yield "bad", f"{conn.topic}: {_cut(str(err), 200)}"
            continue
        yield from items
    wanted = {topics.rgb, topics.depth, topics.info, "/tf"}
    conns = [c for c in reader.connections if c.topic in wanted]
    depth_buf: list[tuple[int, np.ndarray]] = []
    pending: list[tuple[int, np.ndarray, str]] = []
    camera: CameraInfo | None = None

    def flush(final: bool = False) -> Iterator[tuple[str, Any]]:
        while pending and camera is not None:
            s, bgr, fid = pending[0]
            later = [d for d in depth_buf if d[0] >= s]
            if not final and not later and topics.depth is not None:
                return
            best = min(depth_buf, key=lambda d: abs(d[0] - s)) if depth_buf else None
            depth = best[1] if best is not None and abs(best[0] - s) <= max_depth_gap_ns \
                else None
            pending.pop(0)
            cam = CameraInfo(camera.width, camera.height, camera.K, camera.D, camera.R,
                             camera.P, camera.distortion_model, fid or camera.frame_id)
            yield "frame", Frame(s, cam.frame_id, bgr, cam, depth)
            while len(depth_buf) > 1 and depth_buf[0][0] < s - max_depth_gap_ns:
                depth_buf.pop(0)

    for conn, _, raw in _messages(reader, conns):
        try:
            msg: Any = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/tf":
                tfs = [_tf_item(tr, False) for tr in msg.transforms]
                for item in tfs:
                    yield "tf", item
            elif conn.topic == topics.info:
                if camera is None:
                    camera = msgconv.camera_info_from_msg(msg)
                    yield "info", camera
            elif conn.topic == topics.depth:
                d = msgconv.compressed_depth_to_metres(msg) if conn.msgtype == COMPRESSED \
                    else msgconv.depth_to_metres(msg)
                depth_buf.append((_stamp_ns(msg.header), d))
            elif conn.topic == topics.rgb:
                bgr = msgconv.compressed_to_bgr(msg) if conn.msgtype == COMPRESSED \
                    else msgconv.image_to_bgr(msg)
                pending.append((_stamp_ns(msg.header), bgr, str(msg.header.frame_id)))
        except Exception as err:  # a malformed message: counted, not fatal
            yield "bad", f"{conn.topic}: {_cut(str(err), 200)}"
            continue
        yield from flush()
    yield from flush(final=True)
