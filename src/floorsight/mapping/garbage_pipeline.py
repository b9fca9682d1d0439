"""One garbage pipeline over a stream of frames: segment → localise → fuse.

Frames whose pose is not known at their stamp, whose depth does not match, or whose camera
info is missing are skipped, logged and counted by reason (``skipped``); nothing is guessed
into the map.

Example:
    >>> gp = GarbagePipeline("thesis")
    >>> dict(gp.skipped)
    {}
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from floorsight.errors import FloorsightError, InvalidImageError, TransformLookupError
from floorsight.geometry.frames import PoseBuffer
from floorsight.geometry.transform import Transform
from floorsight.mapping.garbage_map import GarbageMap, MapParams
from floorsight.mapping.localise import Detection, localise
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.types import Frame, Pose2D
from floorsight.vision.garbage import GarbageSegmentation, segment

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FrameResult:
    """What one frame gave: the segmentation and the detections in the map frame."""

    stamp_ns: int
    segmentation: GarbageSegmentation
    detections: list[Detection]


class GarbagePipeline:
    """Segmentation, localisation and the garbage map for one pipeline (``floor``/``thesis``).

    Args:
        T_base_cam: the camera mount (optical frame -> base); the frame's own camera info
            gives the intrinsics.
        poses: map -> base poses to look up at each frame's stamp.
    """

    def __init__(self, pipeline: str = "floor", T_base_cam: Transform | None = None,
                 poses: PoseBuffer | None = None, grid: OccupancyGrid | None = None,
                 params: MapParams = MapParams(), use_depth: bool = True) -> None:
        self.pipeline = pipeline
        self.T_base_cam = T_base_cam
        self.poses = poses if poses is not None else PoseBuffer()
        self.map = GarbageMap(params, grid)
        self.use_depth = use_depth
        self.frames = 0
        self.skipped: Counter[str] = Counter()

    def process(self, frame: Frame, keep_steps: bool = False,
                pose_at: Callable[[int], Pose2D] | None = None) -> FrameResult | None:
        """Run one frame; None (and a counted skip) when it cannot be placed on the map.

        Args:
            pose_at: map -> base pose lookup at a stamp (default: this pipeline's poses).
        """
        self.frames += 1
        try:
            if self.T_base_cam is None:
                raise FloorsightError("no camera mount (camera -> base transform) given")
            pose = (pose_at or self.poses.at)(frame.stamp_ns)
            depth = frame.depth if self.use_depth else None
            if depth is not None and depth.shape != frame.bgr.shape[:2]:
                raise InvalidImageError(
                    f"depth {depth.shape[1]}x{depth.shape[0]} does not match the colour "
                    f"image {frame.bgr.shape[1]}x{frame.bgr.shape[0]}"
                )
            seg = segment(self.pipeline, frame.bgr, frame.camera_info, self.T_base_cam,
                          depth, keep_steps=keep_steps)
        except TransformLookupError as err:
            self._skip("no_pose", frame, err)
            return None
        except FloorsightError as err:
            self._skip("bad_frame", frame, err)
            return None
        T_map_base = Transform.from_matrix(pose.to_matrix())
        dets = localise(seg.candidates, frame.camera_info, self.T_base_cam, T_map_base,
                        frame.stamp_ns, depth)
        self.map.update(dets, frame.stamp_ns)
        return FrameResult(frame.stamp_ns, seg, dets)

    def _skip(self, reason: str, frame: Frame, err: Exception) -> None:
        self.skipped[reason] += 1
        if self.skipped[reason] <= 3:
            log.warning("%s pipeline: skipped frame at %d (%s): %s", self.pipeline,
                        frame.stamp_ns, reason, err)

    def positions(self) -> np.ndarray:
        """Confirmed item positions (N x 2)."""
        return np.array([[t.x, t.y] for t in self.map.items()]).reshape(-1, 2)
