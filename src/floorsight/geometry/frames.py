"""The transform tree: static links (sensor mounts) and stamped moving links (odometry,
localisation), chained and looked up at an image's time stamp, as tf2 does.

Moving links are interpolated between samples (linear in translation, shortest arc in
rotation), never "the latest"; a stamp outside the samples (beyond ``tolerance_ns``) or in a
gap longer than ``max_gap_ns`` raises :class:`~floorsight.errors.TransformLookupError`, so a
frame can be skipped and counted instead of mapped with a wrong pose.

Example (the TurtleBot3 Waffle's camera chain):
    >>> tree = TransformTree()
    >>> at = lambda *xyz: Transform.from_xyz_rpy(xyz, (0, 0, 0))
    >>> tree.set_static("base_footprint", "base_link", at(0, 0, 0.01))
    >>> tree.set_static("base_link", "camera_link", at(0.064, -0.065, 0.094))
    >>> tree.add("odom", "base_footprint", 0, Transform.identity())
    >>> tree.add("odom", "base_footprint", 10**9, at(1.0, 0, 0))
    >>> tree.lookup("odom", "camera_link", 5 * 10**8).t.round(3).tolist()
    [0.564, -0.065, 0.104]
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from floorsight.errors import TransformLookupError
from floorsight.geometry.transform import Transform
from floorsight.types import Pose2D


@dataclass
class TransformBuffer:
    """Stamped samples of one moving link, for interpolation at any stamp.

    Attributes:
        tolerance_ns: how far before the first or after the last sample a lookup may
            reach (the nearest sample is used there).
        max_gap_ns: two samples further apart than this are not interpolated across.
        max_samples: the oldest samples are dropped beyond this many.
        max_age_ns: samples older than this behind the newest are dropped (None: kept;
            a live tree keeps 30 s, as tf2's buffer does).

    Example:
        >>> buf = TransformBuffer()
        >>> buf.add(0, Transform.identity())
        >>> buf.add(10**9, Transform.from_xyz_rpy((1.0, 0, 0), (0, 0, 0.5)))
        >>> round(buf.at(250_000_000).to_pose2d().yaw, 3)
        0.125
    """

    tolerance_ns: int = 20_000_000
    max_gap_ns: int = 1_000_000_000
    max_samples: int = 100_000
    max_age_ns: int | None = None
    _stamps: list[int] = field(default_factory=list)
    _samples: list[Transform] = field(default_factory=list)

    def add(self, stamp_ns: int, T: Transform) -> None:
        """Add a sample (out-of-order samples are inserted in place)."""
        i = bisect.bisect_right(self._stamps, stamp_ns)
        self._stamps.insert(i, stamp_ns)
        self._samples.insert(i, T)
        if len(self._stamps) > self.max_samples:
            del self._stamps[0], self._samples[0]
        if self.max_age_ns is not None and self._stamps[-1] - self._stamps[0] > self.max_age_ns:
            cut = bisect.bisect_left(self._stamps, self._stamps[-1] - self.max_age_ns)
            del self._stamps[:cut], self._samples[:cut]

    def __len__(self) -> int:
        return len(self._stamps)

    @property
    def newest_ns(self) -> int:
        """The stamp of the newest sample (-1 when empty)."""
        return self._stamps[-1] if self._stamps else -1

    def at(self, stamp_ns: int) -> Transform:
        """The link's transform at ``stamp_ns``.

        Raises:
            TransformLookupError: no samples, or the stamp is not covered.
        """
        s = self._stamps
        if not s:
            raise TransformLookupError("no samples yet")
        if stamp_ns <= s[0]:
            if s[0] - stamp_ns <= self.tolerance_ns:
                return self._samples[0]
            raise TransformLookupError(
                f"stamp {stamp_ns} is {(s[0] - stamp_ns) / 1e6:.1f} ms before the first sample")
        if stamp_ns >= s[-1]:
            if stamp_ns - s[-1] <= self.tolerance_ns:
                return self._samples[-1]
            raise TransformLookupError(
                f"stamp {stamp_ns} is {(stamp_ns - s[-1]) / 1e6:.1f} ms after the last sample")
        i = bisect.bisect_right(s, stamp_ns)
        t0, t1 = s[i - 1], s[i]
        if t1 - t0 > self.max_gap_ns:
            raise TransformLookupError(
                f"stamp {stamp_ns} falls in a {(t1 - t0) / 1e9:.2f} s gap between samples")
        f = (stamp_ns - t0) / (t1 - t0) if t1 > t0 else 0.0
        return self._samples[i - 1].interpolate(self._samples[i], f)


@dataclass(frozen=True)
class FrameNames:
    """The names of the REP-105 frames a source uses (configurable, as on real robots).

    Attributes:
        map: the fixed world frame; when a tree has no such frame, ``odom`` stands in for
            it (a robot without a localiser).
        odom: the odometry frame.
        base: the robot's base; when a tree lacks it but has ``base_link`` (or
            ``base_footprint``), that one is used.
        camera: the camera's frame in the tree, overriding the images' ``frame_id`` (a
            driver that stamps a frame the URDF does not have); empty: the images' own.
    """

    map: str = "map"
    odom: str = "odom"
    base: str = "base_footprint"
    camera: str = ""


BASE_FALLBACKS = ("base_footprint", "base_link")


class TransformTree:
    """Frames linked child -> parent, each link static or a stamped :class:`TransformBuffer`.

    Example:
        >>> tree = TransformTree()
        >>> tree.set_static("base_footprint", "camera", Transform.from_xyz_rpy((0.1, 0, 0.4),
        ...                 (0, 0, 0)))
        >>> tree.add_pose("map", "base_footprint", 0, Pose2D(2.0, 0.0, 0.0))
        >>> tree.lookup("map", "camera", 0).t.round(3).tolist()
        [2.1, 0.0, 0.4]
    """

    def __init__(self, tolerance_ns: int = 20_000_000, max_gap_ns: int = 1_000_000_000,
                 max_age_ns: int | None = None) -> None:
        self.tolerance_ns = tolerance_ns
        self.max_gap_ns = max_gap_ns
        self.max_age_ns = max_age_ns
        self._parent: dict[str, str] = {}
        self._static: dict[str, Transform] = {}
        self._dynamic: dict[str, TransformBuffer] = {}

    # -- building ----------------------------------------------------------------------

    def set_static(self, parent: str, child: str, T_parent_child: Transform) -> None:
        """A fixed link (a sensor mount); a later one for the same child replaces it, as does
        a moving link added later with :meth:`add`.

        Args:
            parent: parent frame id.
            child: child frame id (each child has one parent).
            T_parent_child: maps points in ``child`` into ``parent`` (metres).
        """
        self._link(parent, child)
        self._dynamic.pop(child, None)
        self._static[child] = T_parent_child

    def add(self, parent: str, child: str, stamp_ns: int, T_parent_child: Transform) -> None:
        """A stamped sample of a moving link; it replaces a static link of the same child.

        Args:
            parent: parent frame id.
            child: child frame id (each child has one parent).
            stamp_ns: time of the sample, in int nanoseconds.
            T_parent_child: maps points in ``child`` into ``parent`` (metres).
        """
        self._link(parent, child)
        self._static.pop(child, None)
        buf = self._dynamic.get(child)
        if buf is None:
            buf = self._dynamic[child] = TransformBuffer(self.tolerance_ns, self.max_gap_ns,
                                                         max_age_ns=self.max_age_ns)
        buf.add(stamp_ns, T_parent_child)

    def put(self, parent: str, child: str, stamp_ns: int, T_parent_child: Transform,
            static: bool = False) -> None:
        """One transform as ``/tf`` (stamped) or ``/tf_static`` (``static``) gives it.

        Args:
            parent: the parent frame.
            child: the child frame.
            stamp_ns: the stamp (ignored for a static link).
            T_parent_child: maps points in ``child`` into ``parent``.
            static: valid at every stamp.

        Raises:
            TransformLookupError: see :meth:`add` and :meth:`set_static`.
        """
        if static:
            self.set_static(parent, child, T_parent_child)
        else:
            self.add(parent, child, stamp_ns, T_parent_child)

    def add_pose(self, parent: str, child: str, stamp_ns: int, pose: Pose2D) -> None:
        """A stamped planar pose of a moving link (odometry, localisation).

        Args:
            parent: parent frame id.
            child: child frame id.
            stamp_ns: time of the pose, in int nanoseconds.
            pose: the child's (x, y) in metres and yaw in radians, in the parent frame.
        """
        self.add(parent, child, stamp_ns, Transform.from_pose2d(pose))

    def _link(self, parent: str, child: str) -> None:
        if parent == child:
            raise TransformLookupError(f"frame {child!r} cannot be its own parent")
        old = self._parent.get(child)
        if old is not None and old != parent:
            raise TransformLookupError(
                f"frame {child!r} already has parent {old!r}, not {parent!r} (a tf tree "
                "gives each frame one parent)")
        f: str | None = parent
        while f is not None:          # no loops: the child must not be above its parent
            if f == child:
                raise TransformLookupError(f"{parent!r} -> {child!r} would close a loop")
            f = self._parent.get(f)
        self._parent[child] = parent

    # -- queries -----------------------------------------------------------------------

    @property
    def frames(self) -> set[str]:
        """Every frame the tree knows."""
        return set(self._parent) | set(self._parent.values())

    def has(self, frame: str) -> bool:
        """Whether the tree knows ``frame``."""
        return frame in self._parent or frame in self._parent.values()

    @property
    def newest_ns(self) -> int:
        """The newest stamp every moving link is known up to (-1 with none); frames up to
        it can be looked up without waiting (what a tf2 MessageFilter waits for)."""
        return min((b.newest_ns for b in self._dynamic.values()), default=-1)

    def covered_until(self, *frames: str) -> int:
        """The newest stamp up to which every moving link between ``frames`` and their
        root is known (a huge number when none moves; -1 when a frame is unknown): a
        lookup at a later stamp would extrapolate.

        Example:
            >>> tree = TransformTree()
            >>> tree.add_pose("map", "base", 5, Pose2D(0.0, 0.0, 0.0))
            >>> tree.set_static("base", "cam", Transform.identity())
            >>> tree.covered_until("map", "cam")
            5
        """
        newest = 2**62
        for f in frames:
            if not self.has(f):
                return -1
            while f in self._parent:
                buf = self._dynamic.get(f)
                if buf is not None:
                    newest = min(newest, buf.newest_ns)
                f = self._parent[f]
        return newest

    def clear_moving(self) -> None:
        """Forget every moving link's samples (time went back: a bag replayed again);
        static links stay, as ``/tf_static`` is not sent again."""
        for buf in self._dynamic.values():
            buf._stamps.clear()
            buf._samples.clear()

    @property
    def latest_ns(self) -> int:
        """The newest stamp of any moving link (-1 with none): how far ``/tf`` has got."""
        return max((b.newest_ns for b in self._dynamic.values()), default=-1)

    def _to_root(self, frame: str, stamp_ns: int) -> tuple[list[str], Transform]:
        chain, T = [frame], Transform.identity()
        while frame in self._parent:
            link = self._static.get(frame)
            if link is None:
                try:
                    link = self._dynamic[frame].at(stamp_ns)
                except TransformLookupError as err:
                    raise TransformLookupError(
                        f"{self._parent[frame]} -> {frame}: {err}") from err
            T = link @ T
            frame = self._parent[frame]
            chain.append(frame)
        return chain, T

    def lookup(self, target: str, source: str, stamp_ns: int) -> Transform:
        """``T_target_source`` at ``stamp_ns`` (maps points in ``source`` into ``target``).

        Both frames are chained up to their common root; static links ignore the stamp, moving
        links are interpolated by their buffers.

        Args:
            target: frame the result maps into.
            source: frame the result maps from.
            stamp_ns: time of the lookup, in int nanoseconds.

        Returns:
            The transform ``T_target_source`` (translation in metres).

        Raises:
            TransformLookupError: an unknown frame, unconnected frames, or a stamp that a
                moving link does not cover.
        """
        for f in (target, source):
            if not self.has(f):
                known = ", ".join(sorted(self.frames)) or "none"
                raise TransformLookupError(f"frame {f!r} is not in the tree (frames: {known})")
        chain_s, T_root_s = self._to_root(source, stamp_ns)
        chain_t, T_root_t = self._to_root(target, stamp_ns)
        if chain_s[-1] != chain_t[-1]:
            raise TransformLookupError(
                f"frames {source!r} and {target!r} are not connected "
                f"({' -> '.join(reversed(chain_s))} | {' -> '.join(reversed(chain_t))})")
        return T_root_t.inverse() @ T_root_s

    def resolve(self, names: FrameNames) -> FrameNames:
        """The names this tree really has: ``map`` falls back to ``odom`` when absent, and
        ``base`` to ``base_footprint`` / ``base_link``.

        Raises:
            TransformLookupError: no base frame at all.
        """
        base = names.base
        if not self.has(base):
            base = next((b for b in BASE_FALLBACKS if self.has(b)), "")
            if not base:
                raise TransformLookupError(
                    f"no base frame: none of {names.base!r}, "
                    f"{', '.join(repr(b) for b in BASE_FALLBACKS)} is in the tree "
                    f"(frames: {', '.join(sorted(self.frames)) or 'none'})")
        fixed = names.map if self.has(names.map) else names.odom
        return FrameNames(fixed, names.odom, base, names.camera)
