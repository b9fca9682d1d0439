"""``garbage_detector``: a thin ROS 1 adapter over the live core
(:class:`floorsight.runs.live.LiveDetector`), which holds every decision.

In: ``camera/rgb/image_raw`` (``_transport:=compressed``: ``/compressed``, and depth as
``/compressedDepth``), ``camera/depth/image_raw``, ``camera/rgb/camera_info``, ``/tf``,
``/tf_static`` and ``map`` (map_server's, latched). Out: ``garbage/markers`` and
``garbage/poses`` (latched), the annotated ``garbage/image`` and ``~diagnostics`` (the
core's diagnostics as JSON in a std_msgs/String). Topics are relative, so ``ROS_NAMESPACE``
and remapping work. Parameters are private (``_name:=value``; thresholds as
``_floor/bright_contrast:=35``), the same names and defaults as the ROS 2 node's; an
unknown one stops the node with the list of known ones. With ``_out:=DIR`` the files of
``floorsight process`` are written there every ``write_every`` s and on shutdown.
"""

from __future__ import annotations

import json
import threading
from typing import Any

import rospy
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo as CameraInfoMsg
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from floorsight.io import msgconv
from floorsight.ros1 import convert
from floorsight.ros1.common import camera_info_topic, run_node, start_node
from floorsight.runs.live import LiveDetector, LiveOutput, live_params
from floorsight.viz.draw import draw_scored


def main() -> None:
    """Start the node."""
    run_node(_main)


class _Adapter:
    def __init__(self) -> None:
        try:
            given = rospy.get_param("~")
        except KeyError:
            given = {}
        params, garbage = live_params(given)       # run_node names the node
        self.core = LiveDetector(params, garbage, source="ros1")
        self.lock = threading.Lock()     # rospy calls back from one thread per topic
        self.frame_id = self.core.params.map_frame
        self.markers = rospy.Publisher("garbage/markers", MarkerArray, queue_size=1, latch=True)
        self.poses = rospy.Publisher("garbage/poses", PoseArray, queue_size=1, latch=True)
        self.image_pub = rospy.Publisher("garbage/image", Image, queue_size=1)
        self.diagnostics = rospy.Publisher("~diagnostics", String, queue_size=1, latch=True)
        self.shown: set[int] = set()
        self._markers([])
        raw = rospy.resolve_name("camera/rgb/image_raw")
        depth = rospy.resolve_name("camera/depth/image_raw")
        compressed = params.transport == "compressed"
        self.rgb_topic = raw + "/compressed" if compressed else raw
        self.info_topic = camera_info_topic(raw)
        rospy.Subscriber(self.rgb_topic, CompressedImage if compressed else Image,
                         self.on_image, queue_size=2, buff_size=2**24)
        if params.use_depth != "false":
            rospy.Subscriber(depth + "/compressedDepth" if compressed else depth,
                             CompressedImage if compressed else Image, self.on_depth,
                             queue_size=2, buff_size=2**24)
        rospy.Subscriber(self.info_topic, CameraInfoMsg, self.on_info, queue_size=5)
        rospy.Subscriber("/tf", TFMessage, lambda m: self.on_tf(m, False), queue_size=100)
        rospy.Subscriber("/tf_static", TFMessage, lambda m: self.on_tf(m, True), queue_size=100)
        if params.use_map:
            rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Timer(rospy.Duration(2.0), self.publish_diagnostics)
        rospy.loginfo("%s: %s pipeline on %s; markers on %s", rospy.get_name(),
                      params.pipeline, self.rgb_topic, rospy.resolve_name("garbage/markers"))

    def feed(self, call: Any, *args: Any) -> None:
        with self.lock:
            self.publish(call(*args))

    def on_image(self, msg: Any) -> None:
        decode = msgconv.compressed_to_bgr if hasattr(msg, "format") else msgconv.image_to_bgr
        self.feed(self.core.add_image, convert.stamp_ns(msg.header.stamp),
                  msg.header.frame_id, lambda: decode(msg))

    def on_depth(self, msg: Any) -> None:
        decode = msgconv.compressed_depth_to_metres if hasattr(msg, "format") else \
            msgconv.depth_to_metres
        self.feed(self.core.add_depth, convert.stamp_ns(msg.header.stamp), lambda: decode(msg))

    def on_info(self, msg: CameraInfoMsg) -> None:
        self.feed(self.core.add_camera_info_message, convert.stamp_ns(msg.header.stamp), msg)

    def on_tf(self, msg: Any, static: bool) -> None:
        self.feed(self.core.add_tf_message, msg, static, convert.stamp_ns)

    def on_map(self, msg: Any) -> None:
        with self.lock:
            self.core.add_map_message(msg)

    def publish(self, outputs: list[LiveOutput]) -> None:
        for out in outputs:
            if out.result is None:
                continue
            self._markers(self.core.pipeline.map.items(), out.frame.stamp_ns)
            if self.image_pub.get_num_connections():
                img = draw_scored(out.frame.bgr, out.result.detections)
                self.image_pub.publish(convert.image_msg(img, "bgr8", out.frame.stamp_ns,
                                                         out.frame.frame_id))

    def _markers(self, items: list[Any], stamp_ns: int = 0) -> None:
        arr, poses = convert.garbage_markers(items, self.core.pipeline.map.frame_id, stamp_ns,
                                             self.shown)
        self.shown = {it.id for it in items}
        self.markers.publish(arr)
        self.poses.publish(poses)

    def publish_diagnostics(self, _event: Any) -> None:
        with self.lock:
            self.core.check_inputs(self.rgb_topic, self.info_topic)
            self.diagnostics.publish(String(data=json.dumps(self.core.diagnostics(),
                                                            sort_keys=True)))


def _main() -> None:
    start_node("garbage_detector")
    adapter = _Adapter()

    def finish() -> None:
        with adapter.lock:
            adapter.core.write()
    rospy.on_shutdown(finish)
    rospy.spin()
