"""The one garbage pipeline: a posed frame in, detections in the map frame and map updates
out (segment → localise → fuse). Pure: no ROS, no files, no simulator.

Every source (the simulator patrol, bags, live ROS nodes, a single picture) turns its world
into :class:`PosedFrame` values — a camera frame plus the robot's pose in the map and the
camera's mount at the frame's stamp — and hands them to :meth:`GarbagePipeline.process`.
The pipeline's name and parameters are checked when it is built; a frame that cannot be
used (depth of another size, an unusable mount) is skipped, logged and counted by reason.

Example:
    >>> import numpy as np
    >>> from floorsight.types import CameraInfo, Frame
    >>> cam = CameraInfo.from_fov(160, 120, np.deg2rad(80))
    >>> mount = mount_from_height_pitch(0.3, np.deg2rad(30))
    >>> frame = Frame(0, cam.frame_id, np.full((120, 160, 3), 60, np.uint8), cam)
    >>> gp = GarbagePipeline("floor")
    >>> r = gp.process(PosedFrame(frame, Transform.identity(), mount))
    >>> len(r.detections), gp.frames
    (0, 1)
    >>> GarbagePipeline("Floor")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    floorsight.errors.InvalidParameterError: pipeline 'Floor' is not known; allowed: ...learned
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from floorsight.errors import (
    FloorsightError,
    InvalidImageError,
    InvalidParameterError,
    ModelError,
)
from floorsight.geometry.camera import depth_cloud
from floorsight.geometry.plane import (
    MountCheck,
    adjust_mount,
    check_mount_on_floor,
    mount_dict,
    mount_from_transform,
)
from floorsight.geometry.transform import R_LINK_OPTICAL, Transform, rpy_to_matrix, wrap_angle
from floorsight.mapping.garbage_map import GarbageItem, GarbageMap
from floorsight.mapping.localise import Detection, localise
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline.params import GarbageParams
from floorsight.types import CameraInfo, Frame
from floorsight.vision.garbage import (
    PIPELINES,
    Candidate,
    GarbageSegmentation,
    segment_floor,
    segment_thesis,
)
from floorsight.vision.learned import load_model, segment_learned

log = logging.getLogger(__name__)


def check_mount(T_base_cam: Transform, what: str = "camera mount") -> Transform:
    """``T_base_cam`` if it is a usable camera mount (finite, a proper rotation, the camera
    above the floor), else an error naming what is wrong.

    Raises:
        InvalidParameterError: NaN/inf, a non-rotation, or a camera at or below the floor.
    """
    R, t = T_base_cam.R, T_base_cam.t
    if not (np.isfinite(R).all() and np.isfinite(t).all()):
        raise InvalidParameterError(f"{what}: not finite ({t.tolist()})")
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0.99:
        raise InvalidParameterError(f"{what}: the rotation is not a proper rotation matrix")
    if t[2] <= 0.0:
        raise InvalidParameterError(
            f"{what}: the camera is {t[2]:.3f} m above the floor; it must be above it (> 0)")
    return T_base_cam


def mount_from_height_pitch(height: float, pitch: float, roll: float = 0.0, x: float = 0.0,
                            y: float = 0.0, yaw: float = 0.0) -> Transform:
    """The optical-frame -> base transform of a camera ``height`` m above the floor, tilted
    down by ``pitch`` radians (REP-103: positive pitch looks down), as ``T_base_cam``.

    Args:
        height: camera height above the floor (base z), in metres; must be > 0.
        pitch: tilt about the base y axis, in radians (positive looks down).
        roll: rotation about the camera's forward axis, in radians.
        x: camera position ahead of the base origin, in metres.
        y: camera position left of the base origin, in metres.
        yaw: rotation about the base z axis, in radians (positive looks left).

    Returns:
        ``T_base_cam``: maps optical-frame points (z forward, x right, y down) into the base
        frame (x forward, y left, z up).

    Raises:
        InvalidParameterError: ``height``, ``pitch`` or ``roll`` not finite, or the camera
            not above the floor (see :func:`check_mount`).

    Example:
        >>> T = mount_from_height_pitch(0.5, 0.0)
        >>> T.apply([0.0, 0.0, 1.0]).round(6).tolist()      # optical z is base x
        [1.0, 0.0, 0.5]
    """
    for name, v in (("height", height), ("pitch", pitch), ("roll", roll)):
        if not math.isfinite(v):
            raise InvalidParameterError(f"mount {name} {v}: must be a finite number")
    R = rpy_to_matrix(roll, pitch, yaw) @ R_LINK_OPTICAL
    return check_mount(Transform(R, np.array([x, y, height])))


class MountChecker:
    """The camera mount checked against the floor once a run, in frames with depth at least
    ``spacing_s`` apart: each is checked (:func:`~floorsight.geometry.plane.check_mount_on_floor`)
    and used with its own verdict's mount; after ``frames`` checks that saw the floor
    (``agrees`` or ``corrected``), the median of all their corrections (height, pitch,
    roll; angles wrapped) is applied to later frames when most were ``corrected``, else
    none. A later frame gets the correction only while its camera frame and mount are the
    ones checked (within 2 cm and 2 degrees; a tilt joint or another robot's bag is not
    corrected). Frames that do not show the floor do not count; after ``attempts``
    checks without a decision it stops looking.

    Example:
        >>> from floorsight.geometry.camera import floor_depth
        >>> cam = CameraInfo.from_fov(160, 120, np.deg2rad(80))
        >>> true = mount_from_height_pitch(0.40, np.deg2rad(20))
        >>> depth = floor_depth(cam, true)
        >>> checker = MountChecker(frames=3)
        >>> recorded = mount_from_height_pitch(0.42, np.deg2rad(20))    # 2 cm too high
        >>> for k in range(3):
        ...     used = checker.mount(recorded, cam, depth, stamp_ns=k * 10**9)
        >>> checker.verdict, round(float(checker.mount(recorded, cam, depth, 4 * 10**9).t[2]), 3)
        ('corrected', 0.4)
    """

    def __init__(self, frames: int = 5, attempts: int = 60, spacing_s: float = 0.5,
                 step: int = 4) -> None:
        self.frames, self.attempts, self.step = frames, attempts, step
        self.spacing_ns = int(spacing_s * 1e9)
        self.checks: list[MountCheck] = []
        self.tried = 0
        self.verdict: str | None = None     # None while checking; agrees/corrected/unknown
        self.correction = (0.0, 0.0, 0.0)   # height (m), pitch, roll (rad)
        self._last_ns: int | None = None
        self._checked: tuple[str, tuple[float, float, float]] | None = None
        self._said_other = False

    def mount(self, T_base_cam: Transform, cam: CameraInfo, depth: np.ndarray,
              stamp_ns: int = 0) -> Transform:
        """The mount to use for one frame with depth.

        Args:
            T_base_cam: the frame's recorded mount.
            cam: the camera model of the depth image.
            depth: the frame's registered depth (metres, NaN invalid), ``cam``'s size.
            stamp_ns: the frame's stamp (checks are ``spacing_s`` apart).

        Returns:
            The recorded mount, or the corrected one.
        """
        if self.verdict is not None:
            return self._corrected(T_base_cam, cam.frame_id)
        if self._last_ns is not None and 0 <= stamp_ns - self._last_ns < self.spacing_ns:
            return T_base_cam
        self._last_ns = stamp_ns
        self.tried += 1
        try:
            check = check_mount_on_floor(T_base_cam, depth_cloud(cam, depth, self.step))
        except InvalidParameterError:
            check = None                        # no floor in view
        if check is not None and check.verdict in ("agrees", "corrected"):
            self.checks.append(check)
            self._checked = (cam.frame_id, check.recorded)
        if len(self.checks) >= self.frames:
            self._decide()
        elif self.tried >= self.attempts:
            self.verdict = "unknown"
            log.warning("camera mount: the floor was seen in %d of %d checked frames with "
                        "depth; the mount is not checked", len(self.checks), self.tried)
        if check is not None and check.verdict == "corrected":
            return check.T_base_cam
        return T_base_cam

    def _corrected(self, T_base_cam: Transform, frame_id: str) -> Transform:
        if self.verdict != "corrected" or self._checked is None:
            return T_base_cam
        checked_id, (h, p, r) = self._checked
        h1, p1, r1 = mount_from_transform(T_base_cam)
        same = (frame_id == checked_id and abs(h1 - h) <= 0.02
                and max(abs(wrap_angle(p1 - p)), abs(wrap_angle(r1 - r))) <= math.radians(2.0))
        if not same:
            if not self._said_other:
                self._said_other = True
                log.warning("camera mount: frame %s's mount is not the one checked; it is "
                            "used as it is", frame_id)
            return T_base_cam
        return adjust_mount(T_base_cam, *self.correction)

    def _decide(self) -> None:
        fixed = sum(c.verdict == "corrected" for c in self.checks)
        if 2 * fixed <= len(self.checks):
            self.verdict = "agrees"
            log.info("camera mount checked against the floor in %d frames: it agrees",
                     len(self.checks))
            return
        diffs = np.array([[c.floor[0] - c.recorded[0], wrap_angle(c.floor[1] - c.recorded[1]),
                           wrap_angle(c.floor[2] - c.recorded[2])] for c in self.checks])
        delta = np.median(diffs, axis=0)
        self.correction = (float(delta[0]), float(delta[1]), float(delta[2]))
        self.verdict = "corrected"
        log.warning("camera mount checked against the floor in %d frames: corrected by "
                    "%+.1f cm in height, %+.2f deg pitch, %+.2f deg roll", len(self.checks),
                    100 * delta[0], math.degrees(delta[1]), math.degrees(delta[2]))

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly summary."""
        return {"verdict": self.verdict or "checking", "frames_seen": len(self.checks),
                "frames_tried": self.tried, **mount_dict(self.correction)}


@dataclass(frozen=True)
class PosedFrame:
    """A camera frame with where it was taken: what every source yields.

    Attributes:
        frame: the camera frame (colour, optional registered depth, camera model).
        T_map_base: the robot base's pose in ``map_frame`` at ``frame.stamp_ns``.
        T_base_cam: the camera's optical frame in the base frame (the mount) at that stamp;
            None for a picture with no known mount (then only image-space segmentation).
        map_frame: the name of the frame detections are placed in.
    """

    frame: Frame
    T_map_base: Transform
    T_base_cam: Transform | None
    map_frame: str = "map"

    @property
    def stamp_ns(self) -> int:
        """The frame's stamp (ns)."""
        return self.frame.stamp_ns


@dataclass(frozen=True)
class FrameResult:
    """What one frame gave: the segmentation, the detections in the map frame and the
    items this frame confirmed."""

    stamp_ns: int
    segmentation: GarbageSegmentation
    detections: list[Detection]
    confirmed: list[GarbageItem] = field(default_factory=list)
    localised: bool = True

    def records(self) -> list[dict[str, object]]:
        """One JSON-friendly record per detection (:meth:`Detection.to_dict`); for a frame
        with no mount, image-space records with ``position`` None."""
        if self.localised:
            return [d.to_dict() for d in self.detections]
        return [candidate_record(c) for c in self.segmentation.candidates]


def candidate_record(c: Candidate) -> dict[str, object]:
    """The image-space part of a detection record (no position), for photos alone."""
    b = c.blob
    return {
        "stamp_ns": None, "frame_id": None, "position": None, "cov": None,
        "bbox": list(b.bbox), "centroid": [b.cx, b.cy], "area": b.area,
        "colour_bgr": list(c.mean_bgr), "kind": None, "confidence": None,
        "size_m": None if c.length_m is None else [c.length_m, c.width_m],
        "height_m": c.height_m, "cue": c.cue, "source_frame": None,
        "score": None if c.score is None else round(c.score, 4),
    }


class GarbagePipeline:
    """Segmentation, localisation and the garbage map of one pipeline (``floor``,
    ``thesis`` or ``learned``).

    Args:
        name: ``floor`` (default), ``thesis`` (the reference method) or ``learned`` (the
            network of :mod:`floorsight.vision.learned`, gated by the floor).
        params: every threshold (segmentation and fusion); checked here.
        grid: an occupancy grid; detections in occupied cells (shelves) are rejected.
        use_depth: False ignores depth (localise on the floor plane from the mount).
        map_frame: the frame the garbage map is kept in.
        check_mount: with depth, check the mount against the floor seen in the first
            frames (:class:`MountChecker`) and correct it when it puts the floor more than
            1 cm off (a URDF or hand-measured mount rarely is exact to the 2 cm that tell
            litter from floor).

    Raises:
        InvalidParameterError: an unknown pipeline name.
        ModelError: the learned pipeline's model is missing or not a litter model.
    """

    def __init__(self, name: str = "floor", params: GarbageParams | None = None,
                 grid: OccupancyGrid | None = None, use_depth: bool = True,
                 map_frame: str = "map", check_mount: bool = True) -> None:
        if name not in PIPELINES:
            raise InvalidParameterError(
                f"pipeline {name!r} is not known; allowed: {', '.join(PIPELINES)}")
        self.name = name
        self.params = params if params is not None else GarbageParams()
        if not isinstance(self.params, GarbageParams):
            raise InvalidParameterError("params must be a GarbageParams")
        if name == "learned":
            # the model is loaded (and checked) now: a missing or broken model is an error
            # before any frame is read, not a run that skips every frame
            load_model(self.params.learned.model, self.params.learned.threads)
        self.map = GarbageMap(self.params.map, grid, frame_id=map_frame)
        self.use_depth = use_depth
        self.mount_checker = MountChecker() if check_mount and name != "thesis" else None
        self.frames = 0
        self.skipped: Counter[str] = Counter()

    def segment(self, posed: PosedFrame, keep_steps: bool = False) -> GarbageSegmentation:
        """The segmentation of one posed frame (no map update).

        Raises:
            FloorsightError: a frame this pipeline cannot use (mismatched depth, bad mount).
        """
        f = posed.frame
        depth = f.depth if self.use_depth else None
        if depth is not None and depth.shape != f.bgr.shape[:2]:
            raise InvalidImageError(
                f"depth {depth.shape[1]}x{depth.shape[0]} does not match the colour "
                f"image {f.bgr.shape[1]}x{f.bgr.shape[0]}")
        if self.name == "thesis":
            return segment_thesis(f.bgr, self.params.thesis, keep_steps=keep_steps)
        mount = posed.T_base_cam
        if self.name == "learned":
            return segment_learned(f.bgr, None if mount is None else f.camera_info,
                                   None if mount is None else check_mount(mount), depth,
                                   self.params.learned, keep_steps)
        if mount is None:
            return segment_floor(f.bgr, None, None, None, self.params.floor, keep_steps)
        return segment_floor(f.bgr, f.camera_info, check_mount(mount), depth,
                             self.params.floor, keep_steps)

    def process(self, posed: PosedFrame, keep_steps: bool = False) -> FrameResult | None:
        """Run one frame: segment, localise in the map frame, fuse into the map.

        Returns:
            The frame's result, or None (and a counted skip) when the frame is unusable.
        """
        self.frames += 1
        f = posed.frame
        if (self.mount_checker is not None and self.use_depth and f.depth is not None
                and posed.T_base_cam is not None and f.depth.shape == f.bgr.shape[:2]
                and (f.camera_info.width, f.camera_info.height) == f.bgr.shape[1::-1]):
            try:
                T = self.mount_checker.mount(check_mount(posed.T_base_cam), f.camera_info,
                                             f.depth, f.stamp_ns)
            except FloorsightError as err:
                self._skip("bad_frame", posed.stamp_ns, err)
                return None
            posed = replace(posed, T_base_cam=T)
        try:
            seg = self.segment(posed, keep_steps)
        except ModelError:
            raise                               # the run's model, not this frame
        except FloorsightError as err:
            self._skip("bad_frame", posed.stamp_ns, err)
            return None
        if posed.T_base_cam is None:
            return FrameResult(posed.stamp_ns, seg, [], localised=False)
        dets = localise(seg.candidates, f.camera_info, posed.T_base_cam, posed.T_map_base,
                        f.stamp_ns, f.depth if self.use_depth else None,
                        frame_id=posed.map_frame, params=self.params.floor)
        cam = (posed.T_map_base @ posed.T_base_cam).t
        self.map.frame_id = posed.map_frame   # the frame the source placed it in (odom)
        confirmed = self.map.update(dets, f.stamp_ns, (float(cam[0]), float(cam[1])))
        return FrameResult(f.stamp_ns, seg, dets, confirmed)

    def _skip(self, reason: str, stamp_ns: int, err: Exception) -> None:
        self.skipped[reason] += 1
        if self.skipped[reason] <= 3:
            log.warning("%s pipeline: skipped frame at %d (%s): %s", self.name, stamp_ns,
                        reason, err)

    def positions(self) -> np.ndarray:
        """Confirmed item positions (N x 2) in the map frame."""
        return np.array([[t.x, t.y] for t in self.map.items()]).reshape(-1, 2)
