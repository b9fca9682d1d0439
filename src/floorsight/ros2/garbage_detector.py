"""The ROS 2 garbage_detector: colour (+ depth) + camera info in, matched by stamp within
``-p slop:=0.05`` s (``-p image_transport:=compressed`` and
``-p depth_transport:=compressedDepth`` take image_transport's compressed streams); the
map -> base pose looked up in ``/tf`` at the image's stamp and the camera mount in
``/tf_static``; ``/garbage/markers`` (MarkerArray, stable ids) and ``/garbage/poses``
(PoseArray), both transient local, and ``/garbage/image`` out.

A camera without depth (the ROS 2 TurtleBot3 simulation's, a Waffle Pi's) is detected when
no depth has come for a second of image stamps (``-p use_depth:=auto``), said once in the
log, and items are placed on the floor plane from the camera mount; ``use_depth:=false``
forces it, ``true`` waits for depth. The occupancy map on ``/map`` (Nav2 map_server's,
transient local; ``-p use_map:=false`` ignores it) drops detections in its occupied cells.
With depth the mount from ``/tf_static`` is checked against the floor in the first frames
and corrected for the run when most of them put the floor over 1 cm off (``-p
check_mount:=false`` turns it off; ``~/state`` says ``mount=agrees|corrected|...``).

Every frame goes through :func:`process_frame`, the one call into the garbage pipeline.
``-p record:=DIR`` keeps each processed frame (``frame_NNNNN.npz``) and, on shutdown, the
map (``map.json``), so the run can be replayed offline through the same pipeline.

Example:
    floorsight ros2 garbage_detector --ros-args -p pipeline:=floor -p use_sim_time:=true
"""

from __future__ import annotations

import json
import logging
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from floorsight.errors import ConfigError, FloorsightError, TransformLookupError
from floorsight.geometry.frames import TransformTree
from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.io.params import parse_flag
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline import FrameResult, GarbagePipeline, PosedFrame
from floorsight.ros2 import messages as msgs
from floorsight.ros2 import tb3
from floorsight.ros2.node import Node
from floorsight.types import CameraInfo, Frame
from floorsight.viz.draw import detection_labels, draw_detections

log = logging.getLogger(__name__)

KEEP = 30  # unmatched messages kept per stream


def make_pipeline(pipeline: str, T_base_cam: Transform, map_frame: str = "map",
                  check_mount: bool = True) -> GarbagePipeline:
    """The garbage pipeline of the node.

    Args:
        pipeline: ``floor``, ``thesis`` or ``learned``.
        T_base_cam: the camera mount (optical frame -> base) from ``/tf_static``.
        map_frame: the frame the map is kept in.
        check_mount: check the mount against the floor in depth once (see
            :class:`~floorsight.pipeline.garbage.MountChecker`).

    Returns:
        The pipeline (the mount comes with each frame: :func:`process_frame`).
    """
    return GarbagePipeline(pipeline, map_frame=map_frame, check_mount=check_mount)


def process_frame(gp: GarbagePipeline, frame: Frame, T_map_base: Transform,
                  T_base_cam: Transform, map_frame: str = "map") -> FrameResult | None:
    """THE one call into the garbage pipeline: a frame with its pose in the map and the
    camera mount at its stamp in, the frame's result out.

    Everything the pipeline needs is passed here explicitly, as the posed frame every
    source gives it.

    Args:
        gp: the node's pipeline (see :func:`make_pipeline`).
        frame: the colour + depth frame with its camera model.
        T_map_base: the robot's pose in the map at the frame's stamp.
        T_base_cam: the camera mount at the frame's stamp.
        map_frame: the frame ``T_map_base`` is in.

    Returns:
        The frame's segmentation and detections, or None when the pipeline skipped it.
    """
    return gp.process(PosedFrame(frame, T_map_base, T_base_cam, map_frame))


def save_frame(path: Path, frame: Frame, T_map_base: Transform, T_base_cam: Transform
               ) -> None:
    """One processed frame as ``.npz`` (see :func:`load_frame`).

    Args:
        path: the file to write.
        frame: the frame as the pipeline got it.
        T_map_base: the pose used for it.
        T_base_cam: the camera mount.
    """
    c = frame.camera_info
    np.savez(path, bgr=frame.bgr, depth=frame.depth if frame.depth is not None else
             np.zeros((0, 0), np.float32), stamp_ns=frame.stamp_ns, frame_id=frame.frame_id,
             K=c.K, D=c.D, R=c.R, P=c.P if c.P is not None else np.zeros((3, 4)),
             size=(c.width, c.height), model=c.distortion_model,
             T_map_base=T_map_base.matrix(), T_base_cam=T_base_cam.matrix())


def load_frame(path: Path) -> tuple[Frame, Transform, Transform]:
    """(frame, T_map_base, T_base_cam) of a recorded ``.npz``."""
    z = np.load(path)
    w, h = (int(v) for v in z["size"])
    fid = str(z["frame_id"])
    cam = CameraInfo(w, h, z["K"], z["D"], z["R"], z["P"], str(z["model"]), fid)
    depth = z["depth"] if z["depth"].size else None
    return (Frame(int(z["stamp_ns"]), fid, z["bgr"], cam, depth),
            Transform.from_matrix(z["T_map_base"]), Transform.from_matrix(z["T_base_cam"]))


class _Detector:
    def __init__(self, node: Node) -> None:
        p = node.param
        self.node = node
        self.pipeline = str(p("pipeline", "floor"))
        self.map_frame = str(p("map_frame", "map"))
        self.base_frame = str(p("base_frame", "base_footprint"))
        self.slop_ns = int(float(p("slop", 0.05)) * 1e9)
        self.check_mount = parse_flag(p("check_mount", True), "check_mount")
        self.use_depth = str(p("use_depth", "auto")).lower()
        if self.use_depth not in ("auto", "true", "false"):
            raise ConfigError(f"use_depth = {self.use_depth!r}: allowed auto, true, false")
        self.first_rgb: int | None = None
        self.said_rgb_only = False
        self.grid: OccupancyGrid | None = None
        self.map_info = "none"
        rec = str(p("record", ""))
        self.record = Path(rec) if rec else None
        if self.record is not None:
            self.record.mkdir(parents=True, exist_ok=True)
        self.tree = TransformTree()
        self.newest_tf: dict[str, int] = {}
        self.gp: GarbagePipeline | None = None
        self.T_base_cam: Transform | None = None
        self.rgb: dict[int, Any] = {}
        self.depth: dict[int, Any] = {}
        self.info: dict[int, Any] = {}
        self.done: set[int] = set()
        self.bad: Counter[str] = Counter()
        self.processed = 0
        self.markers = tb3.publisher(node, tb3.MARKERS)
        self.poses = tb3.publisher(node, tb3.POSES)
        self.image = tb3.publisher(node, tb3.GARBAGE_IMAGE)
        self.state = node.create_publisher("~/state", msgs.STRING)
        streams = (
            (*tb3.camera_topic(tb3.IMAGE, str(p("image_transport", "raw"))), self.rgb),
            (*tb3.camera_topic(tb3.DEPTH, str(p("depth_transport", "raw"))), self.depth),
            (tb3.CAMERA_INFO, msgs.CAMERA_INFO, self.info))
        for topic, msgtype, store in streams:
            tb3.subscription(node, topic, self._keep(store), msgtype)
        if parse_flag(p("use_map", True), "use_map"):
            tb3.subscription(node, tb3.MAP, self.on_map)
        tb3.subscription(node, tb3.TF_TOPIC, self.on_tf)
        tb3.subscription(node, tb3.TF_STATIC, self.on_tf_static)

    def _warn(self, what: str, err: Exception) -> None:
        self.bad[what] += 1
        if self.bad[what] <= 3 or self.bad[what] % 100 == 0:
            log.warning("%s: skipped (%d so far): %s", what, self.bad[what], err)

    def _keep(self, store: dict[int, Any]) -> Callable[[Any], None]:
        def cb(msg: Any) -> None:
            store[msgs.stamp_ns(msg.header.stamp)] = msg
            while len(store) > KEEP:
                store.pop(min(store))
            self.try_frames()
        return cb

    def on_map(self, msg: Any) -> None:
        """The occupancy map (Nav2 map_server's, transient local): detections in its
        occupied cells are dropped, as ``floorsight process --map`` drops them."""
        try:
            self.grid = msgconv.grid_from_msg(msg, self.map_frame)
        except FloorsightError as err:
            self._warn("map", err)
            return
        grid = self.grid
        if self.gp is not None:
            self.gp.map.grid = self.grid
        info = f"{grid.width}x{grid.height}"
        if info != self.map_info:
            log.info("map %s (%s cells at %g m): detections in its occupied cells are "
                     "dropped", tb3.MAP, info, grid.resolution)
        self.map_info = info

    def on_tf(self, msg: Any) -> None:
        for t in msg.transforms:
            child, stamp = str(t.child_frame_id), msgs.stamp_ns(t.header.stamp)
            try:
                self.tree.add(str(t.header.frame_id), child, stamp, msgs.transform_of(t))
                self.newest_tf[child] = max(stamp, self.newest_tf.get(child, stamp))
            except FloorsightError as err:
                self._warn("tf", err)
        self.try_frames()

    def on_tf_static(self, msg: Any) -> None:
        for t in msg.transforms:
            try:
                self.tree.set_static(str(t.header.frame_id), str(t.child_frame_id),
                                     msgs.transform_of(t))
            except FloorsightError as err:
                self._warn("tf_static", err)
        self.try_frames()

    @staticmethod
    def _near(store: dict[int, Any], stamp: int, slop: int) -> Any:
        if stamp in store:
            return store[stamp]
        best = min(store, key=lambda s: abs(s - stamp), default=None)
        return store[best] if best is not None and abs(best - stamp) <= slop else None

    def _without_depth(self, stamp: int) -> bool:
        """Whether the frame at ``stamp`` goes without depth: forced, or (auto) no depth
        within the second of image stamps before it, once a second of images has come."""
        if self.use_depth != "auto":
            return self.use_depth == "false"
        assert self.first_rgb is not None
        if stamp - self.first_rgb < 10**9:
            return False                 # depth may still be on its way
        newest = max(self.depth, default=None)
        if newest is not None and stamp - newest < 10**9:
            return False
        if not self.said_rgb_only:
            self.said_rgb_only = True
            log.info("no depth on %s: placing items on the floor plane from the camera "
                     "mount (RGB only)", tb3.DEPTH)
        return True

    def try_frames(self) -> None:
        if self.rgb and (self.first_rgb is None or min(self.rgb) < self.first_rgb):
            self.first_rgb = min(self.rgb)       # the first image (again, if time went back)
        for stamp in sorted(self.rgb):
            if stamp in self.done:
                continue
            info = self._near(self.info, stamp, self.slop_ns)
            depth = None if self.use_depth == "false" else \
                self._near(self.depth, stamp, self.slop_ns)
            if info is None or (depth is None and not self._without_depth(stamp)):
                continue
            status = self.try_frame(stamp, self.rgb[stamp], depth, info)
            if status == "wait":
                return  # poses not there yet: later frames cannot be either
            self.done.add(stamp)
        for s in [s for s in self.done if s < max(self.rgb, default=0) - 10**9]:
            self.done.discard(s)
            self.rgb.pop(s, None)

    def try_frame(self, stamp: int, rgb: Any, depth: Any | None, info: Any) -> str:
        fid = str(rgb.header.frame_id)
        try:
            T_mb = self.tree.lookup(self.map_frame, self.base_frame, stamp)
            if self.T_base_cam is None:
                self.T_base_cam = self.tree.lookup(self.base_frame, fid, stamp)
        except TransformLookupError as err:
            newest = min(self.newest_tf.values(), default=0)  # of every moving link
            not_yet = stamp > newest or self.T_base_cam is None
            if not_yet and max(self.rgb) - stamp < 2 * 10**9:
                return "wait"
            self._warn("tf", err)
            return "skip"
        try:
            cam = msgconv.camera_info_from_msg(info, fid)
            frame = Frame(stamp, fid, msgs.bgr_of(rgb), cam,
                          msgs.depth_of(depth) if depth is not None else None)
        except FloorsightError as err:
            self._warn("camera", err)
            return "skip"
        if self.gp is None:
            self.gp = make_pipeline(self.pipeline, self.T_base_cam, self.map_frame,
                                    self.check_mount)
            self.gp.map.grid = self.grid
        if self.record is not None:
            save_frame(self.record / f"frame_{self.processed:05d}.npz", frame, T_mb,
                       self.T_base_cam)
        self.processed += 1
        result = process_frame(self.gp, frame, T_mb, self.T_base_cam, self.map_frame)
        self.publish(stamp, frame, result)
        return "done"

    def publish(self, stamp: int, frame: Frame, result: FrameResult | None) -> None:
        assert self.gp is not None
        items = self.gp.map.items()
        self.state.publish(msgs.string_msg(
            f"frames={self.processed} items={len(items)} map={self.map_info} "
            f"rejected_in_map={self.gp.map.rejected_occupied} "
            + ("" if self.gp.mount_checker is None or not self.gp.mount_checker.tried
               else f"mount={self.gp.mount_checker.to_dict()['verdict']} ")
            + f"stamp={stamp}"))
        if result is None:
            return
        markers, poses = msgs.garbage_markers(items, self.map_frame, stamp)
        self.markers.publish(markers)
        self.poses.publish(poses)
        img = draw_detections(frame.bgr, [d.bbox for d in result.detections],
                              detection_labels(result.detections))
        self.image.publish(msgs.image_msg(img, "bgr8", stamp, frame.frame_id))

    def finish(self) -> None:
        if self.record is None:
            return
        items = self.gp.map.items() if self.gp is not None else []
        (self.record / "map.json").write_text(json.dumps({
            "frames": self.processed, "pipeline": self.pipeline,
            "items": [{"id": int(i.id), "x": i.x, "y": i.y, "kind": str(i.kind)}
                      for i in items]}, indent=1))


def run(node: Node) -> None:
    """Detect and map garbage until shutdown."""
    det = _Detector(node)
    try:
        node.spin()
    finally:
        det.finish()
