"""The transform tree: static mounts plus stamped poses, looked up at an image's time stamp.

Poses between samples are interpolated (linear in position, shortest arc in yaw), never
"the latest"; a stamp outside the samples (beyond ``tolerance_ns``) raises
:class:`~floorsight.errors.TransformLookupError`, so a frame can be skipped and counted
instead of mapped with a wrong pose.

Example:
    >>> buf = PoseBuffer()
    >>> buf.add(0, Pose2D(0.0, 0.0, 0.0)); buf.add(1_000_000_000, Pose2D(1.0, 0.0, 0.5))
    >>> p = buf.at(250_000_000)
    >>> round(p.x, 3), round(p.yaw, 3)
    (0.25, 0.125)
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

from floorsight.errors import TransformLookupError
from floorsight.geometry.transform import Transform
from floorsight.types import Pose2D


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass
class PoseBuffer:
    """Stamped planar poses of one frame in another, for interpolation at any stamp.

    Attributes:
        tolerance_ns: how far before the first or after the last sample a lookup may
            reach (the nearest sample is used there).
        max_gap_ns: two samples further apart than this are not interpolated across.
    """

    tolerance_ns: int = 20_000_000
    max_gap_ns: int = 1_000_000_000
    max_samples: int = 100_000
    _stamps: list[int] = field(default_factory=list)
    _poses: list[Pose2D] = field(default_factory=list)

    def add(self, stamp_ns: int, pose: Pose2D) -> None:
        """Add a sample (out-of-order samples are inserted in place)."""
        i = bisect.bisect_right(self._stamps, stamp_ns)
        self._stamps.insert(i, stamp_ns)
        self._poses.insert(i, pose)
        if len(self._stamps) > self.max_samples:
            del self._stamps[0], self._poses[0]

    def __len__(self) -> int:
        return len(self._stamps)

    @property
    def newest_ns(self) -> int:
        """The stamp of the newest sample (-1 when empty)."""
        return self._stamps[-1] if self._stamps else -1

    def at(self, stamp_ns: int) -> Pose2D:
        """The pose at ``stamp_ns``.

        Raises:
            TransformLookupError: no samples, or the stamp is not covered.
        """
        s = self._stamps
        if not s:
            raise TransformLookupError("no pose samples yet")
        if stamp_ns <= s[0]:
            if s[0] - stamp_ns <= self.tolerance_ns:
                return self._poses[0]
            raise TransformLookupError(
                f"stamp {stamp_ns} is {(s[0] - stamp_ns) / 1e6:.1f} ms before the first pose"
            )
        if stamp_ns >= s[-1]:
            if stamp_ns - s[-1] <= self.tolerance_ns:
                return self._poses[-1]
            raise TransformLookupError(
                f"stamp {stamp_ns} is {(stamp_ns - s[-1]) / 1e6:.1f} ms after the last pose"
            )
        i = bisect.bisect_right(s, stamp_ns)
        t0, t1 = s[i - 1], s[i]
        if t1 - t0 > self.max_gap_ns:
            raise TransformLookupError(
                f"stamp {stamp_ns} falls in a {(t1 - t0) / 1e9:.2f} s gap between poses"
            )
        a, b = self._poses[i - 1], self._poses[i]
        f = (stamp_ns - t0) / (t1 - t0) if t1 > t0 else 0.0
        return Pose2D(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
                      _wrap(a.yaw + f * _wrap(b.yaw - a.yaw)))


class TransformTree:
    """Frames linked child -> parent, each link static or a stamped :class:`PoseBuffer`.

    Example:
        >>> tree = TransformTree()
        >>> tree.set_static("base_footprint", "camera", Transform.from_xyz_rpy((0.1, 0, 0.4),
        ...                 (0, 0, 0)))
        >>> tree.add_pose("map", "base_footprint", 0, Pose2D(2.0, 0.0, 0.0))
        >>> tree.lookup("map", "camera", 0).t.round(3).tolist()
        [2.1, 0.0, 0.4]
    """

    def __init__(self) -> None:
        self._parent: dict[str, str] = {}
        self._static: dict[str, Transform] = {}
        self._dynamic: dict[str, PoseBuffer] = {}

    def set_static(self, parent: str, child: str, T_parent_child: Transform) -> None:
        """A fixed link (a sensor mount)."""
        self._link(parent, child)
        self._static[child] = T_parent_child

    def add_pose(self, parent: str, child: str, stamp_ns: int, pose: Pose2D) -> None:
        """A stamped sample of a moving link (odometry, localisation)."""
        self._link(parent, child)
        self._dynamic.setdefault(child, PoseBuffer()).add(stamp_ns, pose)

    def _link(self, parent: str, child: str) -> None:
        old = self._parent.get(child)
        if old is not None and old != parent:
            raise TransformLookupError(f"frame {child!r} already has parent {old!r}")
        self._parent[child] = parent

    def _to_root(self, frame: str, stamp_ns: int) -> tuple[list[str], Transform]:
        chain, T = [frame], Transform.identity()
        while frame in self._parent:
            if frame in self._static:
                link = self._static[frame]
            else:
                link = Transform.from_matrix(self._dynamic[frame].at(stamp_ns).to_matrix())
            T = link @ T
            frame = self._parent[frame]
            chain.append(frame)
        return chain, T

    def lookup(self, target: str, source: str, stamp_ns: int) -> Transform:
        """``T_target_source`` at ``stamp_ns`` (maps points in ``source`` into ``target``).

        Raises:
            TransformLookupError: unconnected frames, or a stamp a pose does not cover.
        """
        chain_s, T_root_s = self._to_root(source, stamp_ns)
        chain_t, T_root_t = self._to_root(target, stamp_ns)
        if chain_s[-1] != chain_t[-1]:
            raise TransformLookupError(f"frames {source!r} and {target!r} are not connected")
        return T_root_t.inverse() @ T_root_s
