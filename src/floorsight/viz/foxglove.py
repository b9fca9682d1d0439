"""Foxglove channels of a run, to an MCAP file and/or a live Foxglove WebSocket server.

One :class:`FoxgloveSink` logs the same messages (Foxglove's own schemas, protobuf-encoded
by ``foxglove-sdk``) to every sink it opened, so that what a live viewer sees and what a
replayed ``.mcap`` holds are the same:

========================== ============================ =====================================
topic                      schema                       what
========================== ============================ =====================================
``/camera/image_raw``      ``foxglove.RawImage``        the camera frame (``bgr8``)
``/camera/image/compressed`` ``foxglove.CompressedImage`` the same frame as JPEG
``/detections``            ``foxglove.ImageAnnotations`` detection boxes and kinds on the image
``/garbage_map``           ``foxglove.SceneUpdate``     the mapped items (cube + "#id kind")
``/robot/pose``            ``foxglove.PoseInFrame``     the base's pose in the map frame
``/robot/path``            ``foxglove.PosesInFrame``    the path so far
``/tf``                    ``foxglove.FrameTransforms`` map → base, base → camera, base → laser
``/scan``                  ``foxglove.LaserScan``       the laser scan
``/map``                   ``foxglove.Grid``            the occupancy grid (int8, -1 unknown)
========================== ============================ =====================================

``docs/floorsight.foxglove-layout.json`` is a Foxglove layout that shows them all.

The ``foxglove`` package is imported when a sink is made, not with this module.

Example:
    >>> parse_endpoint("8765"), parse_endpoint("0.0.0.0:9000")
    (('127.0.0.1', 8765), ('0.0.0.0', 9000))
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from floorsight.errors import InvalidParameterError
from floorsight.geometry.transform import Transform
from floorsight.mapping.garbage_map import GarbageItem
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline.garbage import FrameResult
from floorsight.types import Frame, LaserScan, Pose2D
from floorsight.viz.draw import detection_labels, scored_label

TOPICS = {
    "image_raw": "/camera/image_raw",
    "image_compressed": "/camera/image/compressed",
    "detections": "/detections",
    "garbage_map": "/garbage_map",
    "pose": "/robot/pose",
    "path": "/robot/path",
    "tf": "/tf",
    "scan": "/scan",
    "grid": "/map",
}
"""Channel name -> topic."""

SCHEMAS = {
    "image_raw": "foxglove.RawImage", "image_compressed": "foxglove.CompressedImage",
    "detections": "foxglove.ImageAnnotations", "garbage_map": "foxglove.SceneUpdate",
    "pose": "foxglove.PoseInFrame", "path": "foxglove.PosesInFrame",
    "tf": "foxglove.FrameTransforms", "scan": "foxglove.LaserScan", "grid": "foxglove.Grid",
}
"""Channel name -> Foxglove schema name."""

KIND_RGBA = {"paper": (0.95, 0.95, 0.9, 1.0), "can": (0.85, 0.1, 0.1, 1.0),
             "bottle": (0.5, 0.8, 1.0, 1.0), "fruit_peel": (0.95, 0.8, 0.1, 1.0),
             "dark_item": (0.3, 0.2, 0.1, 1.0)}


def parse_endpoint(text: str) -> tuple[str, int]:
    """``[HOST:]PORT`` -> (host, port); the host defaults to 127.0.0.1 (loopback only).

    Raises:
        InvalidParameterError: not a port number in 0-65535 (0 picks a free port).
    """
    host, _, port = text.rpartition(":")
    try:
        p = int(port)
    except ValueError:
        p = -1
    if not 0 <= p <= 65535:
        raise InvalidParameterError(f"--foxglove {text!r}: expected [HOST:]PORT, "
                                    "PORT in 0-65535")
    return (host or "127.0.0.1"), p


def _ts(stamp_ns: int) -> Any:
    from foxglove.messages import Timestamp

    return Timestamp(stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000)


def _pose(T: Transform) -> Any:
    from foxglove.messages import Pose, Quaternion, Vector3

    x, y, z, w = T.quaternion()
    return Pose(position=Vector3(x=float(T.t[0]), y=float(T.t[1]), z=float(T.t[2])),
                orientation=Quaternion(x=x, y=y, z=z, w=w))


class FoxgloveSink:
    """Logs frames, detections, the garbage map, poses, TF, scans and the grid on Foxglove
    channels, into an MCAP file, a live WebSocket server, or both.

    Args:
        mcap: the ``.mcap`` file to write (overwritten), or None.
        server: (host, port) of the live server (port 0 picks one), or None.
        map_frame: the fixed frame.
        base_frame: the robot base's frame.
        static: (parent, child, transform) pairs sent with every TF message (the mounts).

    Attributes:
        counts: messages logged per topic.
        path_every: the path is sent with every n-th pose.
        port: the live server's port (None without a server).

    Raises:
        InvalidParameterError: neither sink asked for, foxglove-sdk not installed, or the
            server cannot bind.
    """

    def __init__(self, mcap: Path | None = None, server: tuple[str, int] | None = None,
                 map_frame: str = "map", base_frame: str = "base_footprint",
                 static: Sequence[tuple[str, str, Transform]] = ()) -> None:
        try:
            import foxglove
            from foxglove import channels as ch
        except ImportError as err:
            raise InvalidParameterError(
                "--mcap and --foxglove need foxglove-sdk: pip install 'floorsight[view]'"
            ) from err
        if mcap is None and server is None:
            raise InvalidParameterError("a Foxglove sink needs an MCAP file or a server")
        self.map_frame, self.base_frame = map_frame, base_frame
        self.static = list(static)
        self.counts: Counter[str] = Counter()
        self._ctx = foxglove.Context()
        self._writer = None
        self._server = None
        self.port: int | None = None
        if mcap is not None:
            Path(mcap).parent.mkdir(parents=True, exist_ok=True)
            self._writer = foxglove.open_mcap(str(mcap), allow_overwrite=True,
                                              context=self._ctx)
        if server is not None:
            try:
                self._server = foxglove.start_server(name="floorsight", host=server[0],
                                                     port=server[1], context=self._ctx)
            except Exception as err:   # the SDK raises its own error types
                self.close()
                raise InvalidParameterError(
                    f"--foxglove {server[0]}:{server[1]}: cannot serve there ({err})") from err
            self.port = int(self._server.port)
        kinds = {
            "image_raw": ch.RawImageChannel, "image_compressed": ch.CompressedImageChannel,
            "detections": ch.ImageAnnotationsChannel, "garbage_map": ch.SceneUpdateChannel,
            "pose": ch.PoseInFrameChannel, "path": ch.PosesInFrameChannel,
            "tf": ch.FrameTransformsChannel, "scan": ch.LaserScanChannel,
            "grid": ch.GridChannel}
        self._ch: dict[str, Any] = {n: cls(TOPICS[n], context=self._ctx)
                                    for n, cls in kinds.items()}
        self._path: list[Any] = []
        self.path_every = 10

    def _log(self, name: str, msg: Any, stamp_ns: int) -> None:
        self._ch[name].log(msg, log_time=stamp_ns)
        self.counts[TOPICS[name]] += 1

    def log_frame(self, frame: Frame, result: FrameResult | None = None,
                  jpeg_quality: int = 80) -> None:
        """The camera frame (raw and JPEG) and, with a result, its detections.

        Args:
            frame: the camera frame.
            result: the pipeline's result for it (its detections become annotations).
            jpeg_quality: JPEG quality of the compressed image, 0-100.
        """
        from foxglove.messages import CompressedImage, RawImage

        s = frame.stamp_ns
        h, w = frame.bgr.shape[:2]
        img = np.ascontiguousarray(frame.bgr)
        self._log("image_raw", RawImage(timestamp=_ts(s), frame_id=frame.frame_id, width=w,
                                        height=h, encoding="bgr8", step=w * 3,
                                        data=img.tobytes()), s)
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality])
        if ok:
            self._log("image_compressed", CompressedImage(
                timestamp=_ts(s), frame_id=frame.frame_id, data=buf.tobytes(), format="jpeg"),
                s)
        if result is not None:
            self.log_detections(s, [d.bbox for d in result.detections],
                                detection_labels(result.detections))

    def log_detections(self, stamp_ns: int, boxes: Sequence[tuple[int, int, int, int]],
                       labels: Sequence[str]) -> None:
        """Boxes with labels as image annotations (an empty list clears the image's).

        Args:
            stamp_ns: the image's stamp.
            boxes: (x, y, width, height) in pixels.
            labels: one label per box (the kind).
        """
        from foxglove.messages import (
            Color,
            ImageAnnotations,
            Point2,
            PointsAnnotation,
            PointsAnnotationType,
            TextAnnotation,
        )

        green = Color(r=0.1, g=1.0, b=0.2, a=1.0)
        points, texts = [], []
        for (x, y, w, h), label in zip(boxes, labels, strict=True):
            corners = [Point2(x=float(px), y=float(py)) for px, py in
                       ((x, y), (x + w, y), (x + w, y + h), (x, y + h))]
            points.append(PointsAnnotation(timestamp=_ts(stamp_ns),
                                           type=PointsAnnotationType.LineLoop,
                                           points=corners, outline_color=green,
                                           thickness=2.0))
            texts.append(TextAnnotation(timestamp=_ts(stamp_ns),
                                        position=Point2(x=float(x), y=float(max(0, y - 2))),
                                        text=label, font_size=12.0, text_color=green,
                                        background_color=Color(r=0, g=0, b=0, a=0.6)))
        self._log("detections", ImageAnnotations(points=points, texts=texts), stamp_ns)

    def log_pose(self, stamp_ns: int, T_map_base: Transform,
                 more: Sequence[tuple[str, str, Transform]] = ()) -> None:
        """The base's pose, the path so far and the TF tree.

        Args:
            stamp_ns: the pose's stamp.
            T_map_base: the base's pose in the map frame.
            more: (parent, child, transform) sent in the same TF message besides map → base
                and the static mounts (a camera mount looked up at this stamp, say).
        """
        from foxglove.messages import (
            FrameTransform,
            FrameTransforms,
            PoseInFrame,
            PosesInFrame,
            Quaternion,
            Vector3,
        )

        pose = _pose(T_map_base)
        self._log("pose", PoseInFrame(timestamp=_ts(stamp_ns), frame_id=self.map_frame,
                                      pose=pose), stamp_ns)
        self._path.append(pose)
        if len(self._path) % self.path_every == 1 or self.path_every == 1:
            step = max(1, len(self._path) // 500)       # at most ~500 poses a message
            self._log("path", PosesInFrame(timestamp=_ts(stamp_ns), frame_id=self.map_frame,
                                           poses=self._path[::step]), stamp_ns)
        tfs = []
        for parent, child, T in [(self.map_frame, self.base_frame, T_map_base), *self.static,
                                 *more]:
            x, y, z, w = T.quaternion()
            tfs.append(FrameTransform(
                timestamp=_ts(stamp_ns), parent_frame_id=parent, child_frame_id=child,
                translation=Vector3(x=float(T.t[0]), y=float(T.t[1]), z=float(T.t[2])),
                rotation=Quaternion(x=x, y=y, z=z, w=w)))
        self._log("tf", FrameTransforms(transforms=tfs), stamp_ns)

    def log_step(self, stamp_ns: int, frame: Frame | None, pose: Pose2D,
                 scan: LaserScan | None = None) -> None:
        """One simulator step of a behaviour: the frame, the planar pose (with TF and path)
        and the scan, where present.

        Args:
            stamp_ns: the step's stamp.
            frame: the camera frame, or None.
            pose: the base's pose in the map frame.
            scan: the laser scan, or None.
        """
        if frame is not None:
            self.log_frame(frame)
        self.log_pose(stamp_ns, Transform.from_pose2d(pose))
        if scan is not None:
            self.log_scan(scan)

    def log_scan(self, scan: LaserScan) -> None:
        """A laser scan in its own frame (invalid ranges are sent as +inf)."""
        from foxglove.messages import LaserScan as FoxScan

        n = len(scan.ranges)
        self._log("scan", FoxScan(
            timestamp=_ts(scan.stamp_ns), frame_id=scan.frame_id,
            pose=_pose(Transform.identity()), start_angle=scan.angle_min,
            end_angle=scan.angle_min + scan.angle_increment * max(0, n - 1),
            ranges=[float(r) for r in scan.ranges]), scan.stamp_ns)

    def log_grid(self, stamp_ns: int, grid: OccupancyGrid) -> None:
        """The occupancy grid (int8 cells, row 0 at the origin, rows along +y)."""
        from foxglove.messages import (
            Grid,
            PackedElementField,
            PackedElementFieldNumericType,
            Vector2,
        )

        data = np.ascontiguousarray(grid.data.astype(np.int8))
        origin = Transform(np.eye(3), np.array([grid.origin[0], grid.origin[1], 0.0]))
        self._log("grid", Grid(
            timestamp=_ts(stamp_ns), frame_id=grid.frame_id or self.map_frame,
            pose=_pose(origin), column_count=grid.width,
            cell_size=Vector2(x=grid.resolution, y=grid.resolution), row_stride=grid.width,
            cell_stride=1, fields=[PackedElementField(
                name="occupancy", offset=0, type=PackedElementFieldNumericType.Int8)],
            data=data.tobytes()), stamp_ns)

    def log_map(self, stamp_ns: int, items: Sequence[GarbageItem]) -> None:
        """The garbage map as a 3-D scene: one entity ``item<ID>`` per item, a cube coloured
        by kind and a "#ID kind" label; entities no longer mapped are deleted."""
        from foxglove.messages import (
            Color,
            CubePrimitive,
            SceneEntity,
            SceneEntityDeletion,
            SceneEntityDeletionType,
            SceneUpdate,
            TextPrimitive,
            Vector3,
        )

        ents = []
        for it in items:
            r, g, b, a = KIND_RGBA.get(it.kind, (0.6, 0.6, 0.6, 1.0))
            T = Transform(np.eye(3), np.array([it.x, it.y, 0.03]))
            label_T = Transform(np.eye(3), np.array([it.x, it.y, 0.25]))
            ents.append(SceneEntity(
                timestamp=_ts(stamp_ns), frame_id=self.map_frame, id=f"item{it.id}",
                metadata=[],
                cubes=[CubePrimitive(pose=_pose(T), size=Vector3(x=0.1, y=0.1, z=0.06),
                                     color=Color(r=r, g=g, b=b, a=a))],
                texts=[TextPrimitive(pose=_pose(label_T), billboard=True, font_size=14.0,
                                     scale_invariant=True,
                                     color=Color(r=1, g=1, b=1, a=1),
                                     text=scored_label(f"#{it.id} {it.kind}", it.score))]))
        self._log("garbage_map", SceneUpdate(
            deletions=[SceneEntityDeletion(timestamp=_ts(stamp_ns),
                                           type=SceneEntityDeletionType.All)],
            entities=ents), stamp_ns)

    def close(self) -> None:
        """Close the MCAP file and stop the server (idempotent)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._server is not None:
            self._server.stop()
            self._server = None

    def __enter__(self) -> FoxgloveSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

