"""The garbage pipeline offline on recorded bags: topics found by type and encoding, poses
from /tf at each image's stamp, the camera mount from /tf_static.

Example:
    >>> planar(Transform.from_xyz_rpy((1.0, 2.0, 0.0), (0.0, 0.0, 0.5))).yaw
    0.5
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from floorsight.errors import BagError, TransformLookupError
from floorsight.geometry.frames import PoseBuffer
from floorsight.geometry.transform import Transform
from floorsight.io.bags import find_topics, open_bags, read_stream
from floorsight.mapping.garbage_pipeline import GarbagePipeline
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.types import Frame, Pose2D

log = logging.getLogger(__name__)


def planar(T: Transform) -> Pose2D:
    """The planar part (x, y, yaw) of a transform."""
    return Pose2D(float(T.t[0]), float(T.t[1]), math.atan2(T.R[1, 0], T.R[0, 0]))


@dataclass
class TfCache:
    """/tf and /tf_static of a bag: static links and stamped planar links."""

    static: dict[tuple[str, str], Transform] = field(default_factory=dict)
    dynamic: dict[tuple[str, str], PoseBuffer] = field(default_factory=dict)

    def add(self, stamp: int, parent: str, child: str, T: Transform, is_static: bool) -> None:
        """Record one transform."""
        if is_static:
            self.static[(parent, child)] = T
        else:
            self.dynamic.setdefault((parent, child), PoseBuffer()).add(stamp, planar(T))

    def link(self, parent: str, child: str, stamp: int) -> Transform:
        """One link's transform at ``stamp``."""
        if (parent, child) in self.static:
            return self.static[(parent, child)]
        if (parent, child) in self.dynamic:
            return Transform.from_matrix(self.dynamic[(parent, child)].at(stamp).to_matrix())
        raise TransformLookupError(f"no transform {parent} -> {child}")

    def map_pose(self, stamp: int, base: str = "base_footprint") -> Pose2D:
        """map -> base at ``stamp`` (map -> odom -> base, or odom -> base when the bag has
        no map frame)."""
        if ("map", "odom") in self.dynamic or ("map", "odom") in self.static:
            return planar(self.link("map", "odom", stamp) @ self.link("odom", base, stamp))
        return planar(self.link("odom", base, stamp))


@dataclass
class BagRun:
    """What processing a bag gave."""

    pipeline: GarbagePipeline
    trajectory: list[tuple[int, float, float, float]]
    topics: dict[str, str | None]
    bad_messages: Counter = field(default_factory=Counter)


def process_bags(paths: Sequence[str | Path], pipeline: str = "floor",
                 rgb: str | None = None, depth: str | None = None, info: str | None = None,
                 grid: OccupancyGrid | None = None,
                 on_frame: Callable[[int], None] | None = None) -> BagRun:
    """Run ``pipeline`` over the bags' camera frames.

    Raises:
        BagError: missing topics (listing what the bag contains), or no camera mount in
            /tf_static.
    """
    reader = open_bags(paths)
    try:
        topics = find_topics(reader, rgb, depth, info)
        tf = TfCache()
        gp: GarbagePipeline | None = None
        traj: list[tuple[int, float, float, float]] = []
        bad: Counter[str] = Counter()
        waiting: list[Frame] = []   # frames newer than the newest pose (a tf2 MessageFilter)
        newest_tf = -1

        def ready(final: bool = False) -> list[Frame]:
            nonlocal waiting
            done = [f for f in waiting if final or f.stamp_ns <= newest_tf]
            waiting = [f for f in waiting if not (final or f.stamp_ns <= newest_tf)]
            return done

        def frames_in_order() -> Iterator[Frame]:
            nonlocal newest_tf
            for kind, item in read_stream(reader, topics):
                if kind == "tf":
                    tf.add(*item)
                    if not item[4]:     # every moving link is known up to its oldest newest
                        newest_tf = min(b.newest_ns for b in tf.dynamic.values())
                    yield from ready()
                elif kind == "bad":
                    bad[item.split(":", 1)[0]] += 1
                    if bad.total() <= 3:
                        log.warning("skipped a malformed message: %s", item)
                elif kind == "frame":
                    waiting.append(item)
                    yield from ready()
            yield from ready(final=True)

        for frames, frame in enumerate(frames_in_order(), start=1):
            if gp is None:
                mount = [T for (p, c), T in tf.static.items()
                         if p == "base_footprint" and c == frame.frame_id]
                if not mount:
                    raise BagError(
                        f"/tf_static has no base_footprint -> {frame.frame_id} transform "
                        "(the camera mount); record /tf_static with the bag")
                gp = GarbagePipeline(pipeline, mount[0], grid=grid)
            gp.process(frame, pose_at=tf.map_pose)
            try:
                p = tf.map_pose(frame.stamp_ns)
                traj.append((frame.stamp_ns, p.x, p.y, p.yaw))
            except TransformLookupError:
                pass
            if on_frame is not None:
                on_frame(frames)
        if gp is None:
            raise BagError(f"no colour frame could be read from {topics.rgb}")
        return BagRun(gp, traj, {"rgb": topics.rgb, "depth": topics.depth,
                                 "info": topics.info}, bad)
    finally:
        reader.close()
