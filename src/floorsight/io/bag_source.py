"""Recorded bags as a source of posed frames: colour (+ depth) frames with the robot's pose
in the map and the camera mount, both looked up in the bag's own transform tree (/tf and
/tf_static, chained) at each image's stamp.

A frame waits until every moving link is known past its stamp (as a tf2 MessageFilter
does), so a /tf written just after the image of the same instant is still used. A bag with no
``map`` frame is placed in ``odom``; a bag whose base is ``base_link`` rather than
``base_footprint`` is read as such (:meth:`~floorsight.geometry.frames.TransformTree.resolve`).

Example:
    >>> BagSource(["missing.bag"])
    Traceback (most recent call last):
    ...
    floorsight.errors.BagError: missing.bag: no such bag
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from types import TracebackType
from typing import Any

from floorsight.errors import BagError, TransformLookupError
from floorsight.geometry.frames import FrameNames, TransformTree
from floorsight.geometry.optical import optical_mount
from floorsight.geometry.transform import Transform
from floorsight.io.bags import BagTopics, find_topics, open_bags, read_map, read_stream
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline.garbage import PosedFrame
from floorsight.types import Frame

log = logging.getLogger(__name__)

#: A frame waits for its pose at most this far behind the newest ``/tf`` stamp.
WAIT_NS = 2 * 10**9


class BagSource:
    """Posed frames from one or more bags (ROS 1 ``.bag``, ROS 2 folders, ``.db3``, ``.mcap``).

    Args:
        paths: the bags.
        rgb, depth, info: topic names (default: found by type and encoding).
        names: the map / odom / base frame names to look up.

    Attributes:
        topics: the topics used. skipped: frames not yielded, by reason (``no_pose``).
        bad_messages: undecodable messages per topic. trajectory: (stamp, x, y, yaw) of the
        base in the map frame at each yielded frame.

    Raises:
        BagError: a missing or unreadable bag, or missing topics (listing what it has).
    """

    def __init__(self, paths: Sequence[str | Path], rgb: str | None = None,
                 depth: str | None = None, info: str | None = None,
                 names: FrameNames = FrameNames()) -> None:
        self._reader = open_bags(paths)
        try:
            self.topics: BagTopics = find_topics(self._reader, rgb, depth, info)
        except BaseException:
            self._reader.close()
            raise
        self.names = names
        self.tree = TransformTree()
        self.skipped: Counter[str] = Counter()
        self.bad_messages: Counter[str] = Counter()
        self.trajectory: list[tuple[int, float, float, float]] = []
        self.frames_read = 0
        self._said_names = False
        self._said_body = False

    def occupancy_map(self) -> tuple[OccupancyGrid | None, dict[str, Any]]:
        """The map the bag recorded (:func:`~floorsight.io.bags.read_map`), for the run's
        map frame, and what ``metrics.json`` says of it (``map``: its topic or None;
        ``map_problem``: why a recorded map is not used). A map that cannot be read
        (rotated, cells missing) or is in another frame than ``names.map`` is left out
        with a warning: it was not asked for, so the run goes on without it."""
        try:
            found = read_map(self._reader, self.names.map)
        except BagError as err:
            log.warning("the bag's map is not used: %s", err)
            return None, {"map": None, "map_problem": str(err)}
        if found is None:
            return None, {"map": None}
        return found[1], {"map": found[0]}

    def topic_names(self) -> dict[str, str | None]:
        """The colour, depth and camera-info topics in use."""
        return {"rgb": self.topics.rgb, "depth": self.topics.depth, "info": self.topics.info}

    def __iter__(self) -> Iterator[PosedFrame]:
        waiting: list[Frame] = []
        for kind, item in read_stream(self._reader, self.topics):
            if kind == "tf":
                stamp, parent, child, T, static = item
                try:
                    self.tree.put(parent, child, stamp, T, static)
                except TransformLookupError as err:
                    self._bad("/tf", str(err))
                    continue
                if not static:
                    # ready: every moving link is known past the frame; or /tf has gone
                    # WAIT_NS past it (a link sent once, then never again, must not hold
                    # every later frame in memory to the end of the bag)
                    newest = max(self.tree.newest_ns, self.tree.latest_ns - WAIT_NS)
                    ready = [f for f in waiting if f.stamp_ns <= newest]
                    waiting = [f for f in waiting if f.stamp_ns > newest]
                    yield from self._posed(ready)
            elif kind == "bad":
                topic, _, why = str(item).partition(":")
                self._bad(topic, why.strip())
            elif kind == "frame":
                self.frames_read += 1
                waiting.append(item)
        yield from self._posed(waiting)

    def _bad(self, topic: str, why: str) -> None:
        self.bad_messages[topic] += 1
        if self.bad_messages.total() <= 3:
            log.warning("skipped a malformed message on %s: %s", topic, why)

    def _posed(self, frames: list[Frame]) -> Iterator[PosedFrame]:
        for f in frames:
            posed = self.pose(f)
            if posed is not None:
                yield posed

    def pose(self, frame: Frame) -> PosedFrame | None:
        """``frame`` with its map pose and mount from the bag's tree; None (counted as
        ``no_pose``) when a moving link does not cover its stamp.

        Raises:
            BagError: the camera's frame is not connected to the base at all (no mount).
        """
        try:
            names = self.tree.resolve(self.names)
        except TransformLookupError as err:
            raise BagError(f"{err}; record /tf and /tf_static with the bag") from err
        if names != self.names and not self._said_names:
            self._said_names = True
            log.warning("the bag has no frame %s: using %s", " / ".join(
                f"{a!r}" for a, b in ((self.names.map, names.map),
                                      (self.names.base, names.base)) if a != b),
                " / ".join(f"{b!r}" for a, b in ((self.names.map, names.map),
                                                  (self.names.base, names.base)) if a != b))
        if names.camera and frame.frame_id != names.camera:
            frame = replace(frame, frame_id=names.camera,
                            camera_info=replace(frame.camera_info, frame_id=names.camera))
        try:
            T_base_cam = self.mount(names.base, frame.frame_id, frame.stamp_ns)
        except TransformLookupError as err:
            if self._mount_missing(names.base, frame.frame_id):
                raise BagError(self._no_mount(names.base, frame.frame_id)) from err
            self._no_pose(frame, err)
            return None
        try:
            T_map_base = self.tree.lookup(names.map, names.base, frame.stamp_ns)
        except TransformLookupError as err:
            self._no_pose(frame, err)
            return None
        p = T_map_base.to_pose2d()
        self.trajectory.append((frame.stamp_ns, p.x, p.y, p.yaw))
        return PosedFrame(frame, T_map_base, T_base_cam, map_frame=names.map)

    def mount(self, base: str, camera: str, stamp_ns: int) -> Transform:
        """The camera's optical frame in ``base`` at ``stamp_ns``; a body-convention
        camera frame (x forward, z up) is turned into its optical frame (said once)."""
        T, converted = optical_mount(self.tree.lookup(base, camera, stamp_ns))
        if converted and not self._said_body:
            self._said_body = True
            log.warning("the camera frame %r is a body frame (x forward, z up): using its "
                        "optical frame (z forward, x right, y down; REP 103)", camera)
        return T

    def _no_mount(self, base: str, camera: str) -> str:
        frames = ", ".join(sorted(self.tree.frames)) or "none"
        if not self.tree.has(camera):
            return (f"the images' frame {camera!r} is not in the bag's TF (frames: {frames}): "
                    "record /tf_static (the camera mount) with the bag, or give "
                    "--camera-frame FRAME, the camera's frame in TF (e.g. "
                    "camera_rgb_optical_frame)")
        return (f"no transform from {base} to the camera frame {camera!r} in /tf_static or "
                f"/tf (the camera mount; frames: {frames}); record /tf_static with the bag, "
                "or give --camera-frame FRAME")

    def _mount_missing(self, base: str, camera: str) -> bool:
        if not self.tree.has(camera):
            return True
        try:     # connected at some time: the stamp is what is missing, not the mount
            self.tree.lookup(base, camera, self.tree.newest_ns)
            return False
        except TransformLookupError as err:
            return "not connected" in str(err) or "not in the tree" in str(err)

    def _no_pose(self, frame: Frame, err: Exception) -> None:
        self.skipped["no_pose"] += 1
        if self.skipped["no_pose"] <= 3:
            log.warning("frame at %d has no pose at its stamp: %s", frame.stamp_ns, err)

    def close(self) -> None:
        """Close the bags."""
        self._reader.close()

    def __enter__(self) -> BagSource:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def bag_info(source: BagSource) -> dict[str, Any]:
    """What a run over ``source`` saw: frames, skips, bad messages, topics."""
    return {"frames_read": source.frames_read, "skipped_frames": dict(source.skipped),
            "bad_messages": dict(source.bad_messages), "topics": source.topic_names()}
