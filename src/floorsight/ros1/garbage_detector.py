"""``garbage_detector``: camera frames in, the robot's pose and the camera mount looked up in
tf at each image's stamp, the one garbage pipeline, and ``garbage/markers``,
``garbage/poses`` and an annotated ``garbage/image`` out (all topics relative, so
``ROS_NAMESPACE`` and remapping work).

With depth (``camera/depth/image_raw``, raw or ``compressedDepth``) each frame is an RGB-D
frame; a camera without depth (a Waffle Pi, the ROS 2 TurtleBot3 simulation) is detected
when no depth has arrived for a second, said once in the log, and items are placed on the
floor plane from the camera mount. A node that gets nothing it can use says why, throttled:
no camera_info, no transform to the base, an encoding it cannot read. The occupancy map
on ``map`` (map_server's, latched), when one is published, drops detections in its occupied
cells (shelves, walls), as ``floorsight process --map`` does.

Private parameters: ``~pipeline`` (floor|thesis|learned), ``~map_frame``, ``~base_frame``,
``~transport`` (raw|compressed, for colour; depth follows: ``compressedDepth``),
``~use_depth`` (auto|true|false), ``~params_file`` (a YAML file of thresholds),
``~floor/NAME``, ``~thesis/NAME``, ``~learned/NAME``, ``~map/NAME`` (single thresholds, e.g.
``_floor/bright_contrast:=35``), ``~use_map`` (true: use the ``map`` topic),
``~check_mount`` (true: with depth, the camera mount from TF is checked against the floor
in the first frames and corrected for the run when most of 5 checks put the floor over 1 cm
off; :class:`~floorsight.pipeline.garbage.MountChecker`),
``~out`` (a folder: the results files are written there on shutdown, as ``floorsight
process`` writes them).
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import rospy
import tf2_ros
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo as CameraInfoMsg
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from floorsight.errors import ConfigError, InvalidParameterError
from floorsight.io import msgconv
from floorsight.io.params import parse_flag
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline import GarbageParams, GarbagePipeline, PosedFrame
from floorsight.pipeline.params import SECTIONS, garbage_params_from_dict
from floorsight.ros1 import convert
from floorsight.ros1.common import Counted, camera_info_topic, param, run_node, start_node
from floorsight.runs.garbage import GarbageRun
from floorsight.types import Frame
from floorsight.viz.draw import detection_labels, draw_detections

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
             tf2_ros.ConnectivityException)


def node_params() -> GarbageParams:
    """The pipeline's thresholds from ``~params_file`` and then ``~floor/…``, ``~thesis/…``,
    ``~map/…`` (the same validation as a params YAML file).

    Returns:
        The validated parameters.

    Raises:
        ConfigError: an unknown or bad value (the node does not start).
    """
    base = None
    path = param("params_file", "")
    if path:
        from floorsight.io.params import load_garbage_params

        base = load_garbage_params(path)
    given = {s: param(s, {}) for s in SECTIONS}
    return garbage_params_from_dict({s: v for s, v in given.items() if v},
                                    f"{rospy.get_name()} parameters", base)


def main() -> None:
    """Start the node."""
    run_node(_main)


class _Detector:
    """The node's state: the pipeline, the tf buffer, what it publishes and counts."""

    def __init__(self) -> None:
        self.map_frame = str(param("map_frame", "map"))
        self.base_frame = str(param("base_frame", "base_footprint"))
        self.gp = GarbagePipeline(str(param("pipeline", "floor")), node_params(),
                                  map_frame=self.map_frame,
                                  check_mount=parse_flag(param("check_mount", True),
                                                         "~check_mount"))
        self.run = GarbageRun({self.gp.name: self.gp})
        self.use_depth = str(param("use_depth", "auto")).lower()
        if self.use_depth not in ("auto", "true", "false"):
            raise ConfigError(f"~use_depth = {self.use_depth!r}: allowed auto, true, false")
        self.transport = str(param("transport", "raw"))
        if self.transport not in ("raw", "compressed"):
            raise ConfigError(f"~transport = {self.transport!r}: allowed raw, compressed")
        self.buf = tf2_ros.Buffer(rospy.Duration(30.0))
        tf2_ros.TransformListener(self.buf)
        self.markers = rospy.Publisher("garbage/markers", MarkerArray, queue_size=1, latch=True)
        self.poses = rospy.Publisher("garbage/poses", PoseArray, queue_size=1, latch=True)
        self.image_pub = rospy.Publisher("garbage/image", Image, queue_size=1)
        self.diagnostics = rospy.Publisher("~diagnostics", String, queue_size=1, latch=True)
        self.counted = Counted()
        self.lock = threading.Lock()
        self.last_depth = 0.0           # wall time of the last depth message
        self.first_rgb: float | None = None     # wall time of the first colour image
        self.said: set[str] = set()
        self.shown: set[int] = set()
        self.images = 0
        self.infos = 0
        self.use_map = parse_flag(param("use_map", True), "~use_map")
        self.map_info: str | None = None
        self._clear_markers()

    # -- inputs ------------------------------------------------------------------------

    def on_map(self, msg: Any) -> None:
        """The occupancy map (map_server's latched ``map``): detections in its occupied
        cells (shelves, walls) are dropped, as ``process --map`` drops them."""
        try:
            grid = msgconv.grid_from_msg(msg, self.map_frame)
        except InvalidParameterError as err:
            self.counted.bad_message("map", err)
            rospy.logwarn_throttle(30.0, "%s: the map on %s is not used: %s", rospy.get_name(),
                                   rospy.resolve_name("map"), err)
            return
        with self.lock:
            self.gp.map.grid = grid
        info = f"{grid.width}x{grid.height} cells at {grid.resolution:g} m"
        if info != self.map_info:       # gmapping republishes every few seconds
            rospy.loginfo("%s: map %s (%s): detections in its occupied cells (and beyond "
                          "its edge) are dropped", rospy.get_name(), rospy.resolve_name("map"),
                          info)
        self.map_info = info

    def posed(self, rgb: Any, depth: Any | None, info: CameraInfoMsg) -> PosedFrame:
        stamp = rgb.header.stamp
        cam = msgconv.camera_info_from_msg(info, rgb.header.frame_id)
        bgr = msgconv.compressed_to_bgr(rgb) if hasattr(rgb, "format") else \
            msgconv.image_to_bgr(rgb)
        d = None
        if depth is not None:
            d = msgconv.compressed_depth_to_metres(depth) if hasattr(depth, "format") else \
                msgconv.depth_to_metres(depth)
        frame = Frame(convert.stamp_ns(stamp), rgb.header.frame_id, bgr, cam, d)
        T_mb = msgconv.transform_from_msg(self.buf.lookup_transform(
            self.map_frame, self.base_frame, stamp, rospy.Duration(0.3)))
        T_bc = msgconv.transform_from_msg(self.buf.lookup_transform(
            self.base_frame, rgb.header.frame_id, stamp, rospy.Duration(0.3)))
        return PosedFrame(frame, T_mb, T_bc, self.map_frame)

    def on_depth(self, _msg: Any) -> None:
        self.last_depth = time.monotonic()

    def on_rgbd(self, rgb: Any, depth: Any, info: CameraInfoMsg) -> None:
        self.handle(rgb, depth, info)

    def on_rgb(self, rgb: Any, info: CameraInfoMsg) -> None:
        now = time.monotonic()
        if self.first_rgb is None:
            self.first_rgb = now
        # Auto: RGB only once a second of images has come without depth (at the start, the
        # first depth image may come a little after the first colour images).
        if self.use_depth == "true" or (self.use_depth == "auto" and
                                        now - max(self.last_depth, self.first_rgb) < 1.0):
            return                     # depth is (or may be) coming: the RGB-D path has it
        if "rgb_only" not in self.said:
            self.said.add("rgb_only")
            rospy.loginfo("%s: no depth on %s: placing items on the floor plane from the "
                          "camera mount (RGB only)", rospy.get_name(), self.depth_topic)
        self.handle(rgb, None, info)

    def handle(self, rgb: Any, depth: Any | None, info: CameraInfoMsg) -> None:
        # Nothing may escape into message_filters (its lock would stay taken).
        with self.lock:
            try:
                posed = self.posed(rgb, depth, info)
            except TF_ERRORS as err:
                self.counted.bad_message("tf", err)
                rospy.logwarn_throttle(10.0, "%s: no transform from %s to %s or %s at the "
                                       "image stamp: %s", rospy.get_name(), self.base_frame,
                                       self.map_frame, rgb.header.frame_id, err)
                return
            except Exception as err:  # malformed messages are counted
                self.counted.bad_message("camera", err)
                return
            try:
                self.process(posed, rgb.header.stamp)
            except Exception as err:  # a failing frame must not stop the node
                self.counted.bad_message("pipeline", err)

    def process(self, posed: PosedFrame, stamp: Any) -> None:
        result = self.gp.process(posed)
        self.run.frames += 1
        p = posed.T_map_base.to_pose2d()
        self.run.trajectory.append((posed.stamp_ns, p.x, p.y, p.yaw))
        if result is None:
            return
        self._publish_map(stamp)
        if self.image_pub.get_num_connections():
            img = draw_detections(posed.frame.bgr, [d.bbox for d in result.detections],
                                  detection_labels(result.detections))
            self.image_pub.publish(convert.image_msg(img, "bgr8", posed.stamp_ns,
                                                     posed.frame.frame_id))

    # -- outputs -----------------------------------------------------------------------

    def _clear_markers(self) -> None:
        m = Marker()
        m.ns, m.action = "garbage", Marker.DELETEALL
        m.header.frame_id = self.map_frame
        self.markers.publish(MarkerArray(markers=[m]))

    def _publish_map(self, stamp: Any) -> None:
        items = self.gp.map.items()
        arr = MarkerArray()
        pa = PoseArray()
        pa.header.frame_id, pa.header.stamp = self.map_frame, stamp
        ids = {it.id for it in items}
        for gone in sorted(self.shown - ids):      # merged away: no ghost in RViz
            m = Marker()
            m.header.frame_id, m.header.stamp = self.map_frame, stamp
            m.ns, m.id, m.action = "garbage", gone, Marker.DELETE
            arr.markers.append(m)
        for it in items:
            m = Marker()
            m.header.frame_id, m.header.stamp = self.map_frame, stamp
            m.ns, m.id, m.type, m.action = "garbage", it.id, Marker.CYLINDER, Marker.ADD
            m.pose = convert.pose_msg(it.x, it.y)
            m.pose.position.z = 0.02
            m.scale.x = m.scale.y = 0.12
            m.scale.z = 0.04
            m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.3, 0.1, 0.9
            m.text = it.kind
            arr.markers.append(m)
            pa.poses.append(convert.pose_msg(it.x, it.y))
        self.shown = ids
        self.markers.publish(arr)
        self.poses.publish(pa)

    def counts(self) -> dict[str, Any]:
        """What the node has done: frames mapped, items, skips and bad messages by kind."""
        return {"frames": self.run.frames, "items": len(self.gp.map.items()),
                "skipped_frames": dict(self.gp.skipped), "bad_messages": dict(self.counted.bad),
                "images": self.images, "camera_infos": self.infos, "map": self.map_info,
                "rejected_in_map": self.gp.map.rejected_occupied,
                "mount_check": None if self.gp.mount_checker is None
                else self.gp.mount_checker.to_dict()}

    def publish_diagnostics(self, _event: Any) -> None:
        """``~diagnostics`` (JSON in a std_msgs/String) and a debug log line."""
        import json

        text = json.dumps(self.counts(), sort_keys=True)
        self.diagnostics.publish(String(data=text))
        rospy.logdebug("%s: %s", rospy.get_name(), text)

    def check_inputs(self, _event: Any) -> None:
        """Say (throttled) why nothing is being mapped."""
        if self.images and not self.infos:
            rospy.logwarn_throttle(30.0, "%s: images arrive but no camera_info on %s: "
                                   "nothing can be placed", rospy.get_name(), self.info_topic)
        elif not self.images:
            rospy.logwarn_throttle(30.0, "%s: no image on %s yet", rospy.get_name(),
                                   self.rgb_topic)

    def subscribe(self) -> None:
        import message_filters

        raw = rospy.resolve_name("camera/rgb/image_raw")
        self.info_topic = camera_info_topic(raw)
        depth_raw = rospy.resolve_name("camera/depth/image_raw")
        if self.transport == "compressed":
            self.rgb_topic, rgb_type = raw + "/compressed", CompressedImage
            self.depth_topic, depth_type = depth_raw + "/compressedDepth", CompressedImage
        else:
            self.rgb_topic, rgb_type = raw, Image
            self.depth_topic, depth_type = depth_raw, Image
        rgb = message_filters.Subscriber(self.rgb_topic, rgb_type, buff_size=2**24)
        info = message_filters.Subscriber(self.info_topic, CameraInfoMsg)
        rgb.registerCallback(lambda _m: setattr(self, "images", self.images + 1))
        info.registerCallback(lambda _m: setattr(self, "infos", self.infos + 1))
        if self.use_depth != "false":
            depth = message_filters.Subscriber(self.depth_topic, depth_type, buff_size=2**24)
            depth.registerCallback(self.on_depth)
            sync3 = message_filters.ApproximateTimeSynchronizer([rgb, depth, info],
                                                                queue_size=10, slop=0.05)
            sync3.registerCallback(self.on_rgbd)
        sync2 = message_filters.ApproximateTimeSynchronizer([rgb, info], queue_size=10,
                                                            slop=0.05)
        sync2.registerCallback(self.on_rgb)
        if self.use_map:
            rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Timer(rospy.Duration(5.0), self.check_inputs)
        rospy.Timer(rospy.Duration(2.0), self.publish_diagnostics)
        rospy.loginfo("%s: %s pipeline on %s (+ %s, %s); markers on %s", rospy.get_name(),
                      self.gp.name, self.rgb_topic, self.depth_topic, self.info_topic,
                      rospy.resolve_name("garbage/markers"))


def _main() -> None:
    start_node("garbage_detector")
    det = _Detector()
    out = param("out", "")
    if out:
        rospy.on_shutdown(lambda: _write(Path(out), det.run, det.gp.map.grid, det.map_info))
    det.subscribe()
    rospy.spin()


def _write(folder: Path, run: GarbageRun, grid: OccupancyGrid | None, map_info: str | None
           ) -> None:
    from floorsight.runs.results import write_results

    write_results(folder, run, grid=grid, run_info={"source": "ros1", "node": rospy.get_name(),
                                                    "map": map_info})
