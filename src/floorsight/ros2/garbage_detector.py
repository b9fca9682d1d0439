"""The ROS 2 garbage_detector: a thin adapter over the live core
(:class:`floorsight.runs.live.LiveDetector`), which holds every decision.

In: ``/camera/image_raw`` (``-p transport:=compressed``: ``/compressed``, and depth as
``/compressedDepth``), ``/camera/depth/image_raw``, ``/camera/camera_info``, ``/tf``,
``/tf_static`` and ``/map`` (Nav2 map_server's, transient local). Out: ``/garbage/markers``
(MarkerArray, stable ids) and ``/garbage/poses`` (PoseArray), both transient local, the
annotated ``/garbage/image``, and ``~/state`` (the core's diagnostics as JSON in a
std_msgs/String). The parameters are the ROS 1 node's (``-p name:=value``; thresholds as
``-p floor.bright_contrast:=35``); an unknown one stops the node with the list of known ones.

Example:
    floorsight ros2 garbage_detector --ros-args -p pipeline:=learned -p out:=/tmp/run
"""

from __future__ import annotations

import json
from typing import Any

from floorsight.ros2 import messages as msgs
from floorsight.ros2 import tb3
from floorsight.ros2.node import Node
from floorsight.runs.live import LiveDetector, LiveOutput, live_params
from floorsight.viz.draw import draw_scored

#: ROS 2's own parameters, which every node accepts.
STANDARD = ("use_sim_time",)


def nested(params: dict[str, Any]) -> dict[str, Any]:
    """``-p floor.bright_contrast:=35`` as ``{"floor": {"bright_contrast": 35}}``.

    Example:
        >>> nested({"floor.bright_contrast": 35, "pipeline": "thesis", "use_sim_time": True})
        {'floor': {'bright_contrast': 35}, 'pipeline': 'thesis'}
    """
    out: dict[str, Any] = {}
    for name, value in params.items():
        if name in STANDARD:
            continue
        section, dot, key = name.partition(".")
        if dot:
            out.setdefault(section, {})[key] = value
        else:
            out[name] = value
    return out


class _Adapter:
    def __init__(self, node: Node) -> None:
        params, garbage = live_params(nested(node.args.params), node.name)
        self.core = LiveDetector(params, garbage, source="ros2")
        self.node = node
        self.markers = tb3.publisher(node, tb3.MARKERS)
        self.poses = tb3.publisher(node, tb3.POSES)
        self.image = tb3.publisher(node, tb3.GARBAGE_IMAGE)
        self.state = node.create_publisher("~/state", msgs.STRING)
        self.shown: set[int] = set()
        rgb_topic, rgb_type = tb3.camera_topic(tb3.IMAGE, params.transport)
        depth_topic, depth_type = tb3.camera_topic(
            tb3.DEPTH, "compressedDepth" if params.transport == "compressed" else "raw")
        tb3.subscription(node, rgb_topic, self.on_image, rgb_type)
        tb3.subscription(node, depth_topic, self.on_depth, depth_type)
        tb3.subscription(node, tb3.CAMERA_INFO, self.on_info, msgs.CAMERA_INFO)
        tb3.subscription(node, tb3.TF_TOPIC, lambda m: self.on_tf(m, False))
        tb3.subscription(node, tb3.TF_STATIC, lambda m: self.on_tf(m, True))
        if params.use_map:
            tb3.subscription(node, tb3.MAP, self.core.add_map_message)

    def on_image(self, msg: Any) -> None:
        self.publish(self.core.add_image(msgs.stamp_ns(msg.header.stamp),
                                         str(msg.header.frame_id), lambda: msgs.bgr_of(msg)))

    def on_depth(self, msg: Any) -> None:
        self.publish(self.core.add_depth(msgs.stamp_ns(msg.header.stamp),
                                         lambda: msgs.depth_of(msg)))

    def on_info(self, msg: Any) -> None:
        self.publish(self.core.add_camera_info_message(msgs.stamp_ns(msg.header.stamp), msg))

    def on_tf(self, msg: Any, static: bool) -> None:
        self.publish(self.core.add_tf_message(msg, static, msgs.stamp_ns))

    def publish_state(self) -> None:
        self.state.publish(msgs.string_msg(json.dumps(self.core.diagnostics(), sort_keys=True)))

    def publish(self, outputs: list[LiveOutput]) -> None:
        for out in outputs:
            stamp = out.frame.stamp_ns
            self.publish_state()
            if out.result is None:
                continue
            items = self.core.pipeline.map.items()
            markers, poses = msgs.garbage_markers(items, self.core.pipeline.map.frame_id,
                                                  stamp, self.shown)
            self.shown = {int(it.id) for it in items}
            self.markers.publish(markers)
            self.poses.publish(poses)
            img = draw_scored(out.frame.bgr, out.result.detections)
            self.image.publish(msgs.image_msg(img, "bgr8", stamp, out.frame.frame_id))


def run(node: Node) -> None:
    """Detect and map garbage until shutdown; with ``out``, write the results at the end."""
    adapter = _Adapter(node)
    try:
        while node.ok:                   # ~/state every 2 s too, and why nothing maps
            node.spin(timeout=2.0)
            adapter.core.check_inputs(tb3.IMAGE, tb3.CAMERA_INFO)
            adapter.publish_state()
    finally:
        adapter.core.write()
