"""The live garbage detector's core, with no ROS in it: both ROS nodes (ROS 1 and ROS 2) are
thin adapters that turn their messages into calls here, and publish what comes back.

Messages in: colour images, depth images, camera infos (each with its stamp), transforms
(``/tf`` and ``/tf_static``) and the occupancy map. A colour image becomes a frame when a
camera info lies within ``slop`` of its stamp, a depth image too (or the camera is known to
have none), and every moving link of the transform tree is known past its stamp (what a tf2
MessageFilter waits for). Every decision is on message stamps, never on the wall clock, so a
bag replayed live and the same bag processed offline give the same frames.

Frames that real drivers use: ``camera_frame`` overrides the images' ``frame_id`` (a Noetic
cv_camera stamps ``camera``, which no TurtleBot3 URDF has); a body-convention camera frame
(x forward, z up: ROS 2 Jazzy's ``camera_rgb_frame``) is recognised from its mount and
turned into its optical frame (:mod:`floorsight.geometry.optical`). A camera frame that TF
does not have is one warning naming it, the frames TF has and the parameter to set, at most
every 30 s.

Results out: :meth:`LiveDetector.add_image` (and the other inputs) return the frames they
completed with the pipeline's result; the garbage map is ``detector.pipeline.map``; the
diagnostics are one dictionary (:meth:`LiveDetector.diagnostics`, JSON on both ROS sides);
with ``out`` set, the files of ``floorsight process`` are written there every
``write_every`` seconds and at the end, through the one results writer.

Example:
    >>> import numpy as np
    >>> from floorsight.pipeline import mount_from_height_pitch
    >>> from floorsight.types import CameraInfo
    >>> det = LiveDetector(LiveParams(use_depth="false"))
    >>> det.add_transform("map", "base_footprint", 0, Transform.identity())
    []
    >>> det.add_transform("base_footprint", "cam", 0, mount_from_height_pitch(0.3, 0.5),
    ...                   static=True)
    []
    >>> cam = CameraInfo.from_fov(160, 120, 1.2, "cam")
    >>> det.add_camera_info(10**8, cam)
    []
    >>> det.add_image(10**8, "cam", lambda: np.full((120, 160, 3), 60, np.uint8))
    []
    >>> [o.frame.stamp_ns for o in det.add_transform("map", "base_footprint", 2 * 10**8,
    ...                                               Transform.identity())]
    [100000000]
"""

from __future__ import annotations

import dataclasses
import io
import logging
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from floorsight.atomic import write_bytes_atomic
from floorsight.errors import ConfigError, FloorsightError, TransformLookupError
from floorsight.geometry.frames import TransformTree
from floorsight.geometry.optical import optical_mount
from floorsight.geometry.transform import Transform
from floorsight.io import msgconv
from floorsight.io.params import parse_flag, pipeline_params
from floorsight.mapping.occupancy import OccupancyGrid
from floorsight.pipeline import FrameResult, GarbageParams, GarbagePipeline, PosedFrame
from floorsight.pipeline.params import SECTIONS, garbage_params_from_dict
from floorsight.runs.garbage import GarbageRun
from floorsight.types import CameraInfo, Frame

log = logging.getLogger(__name__)

#: Unmatched messages kept per stream.
KEEP = 30
#: A frame waits for its pose at most this long (of image stamps) before it is skipped.
WAIT_NS = 2 * 10**9
#: Seconds between repeats of the same warning.
WARN_EVERY_S = 30.0
#: Annotated sample frames kept for the report (every ``SAMPLE_EVERY``-th frame).
SAMPLES, SAMPLE_EVERY = 8, 25


@dataclass(frozen=True)
class LiveParams:
    """The live detector's parameters: the same names and defaults on ROS 1 (``_name:=``)
    and ROS 2 (``-p name:=``). Thresholds come as sections (``floor``, ``thesis``,
    ``learned``, ``map``) beside these: see :func:`live_params`."""

    pipeline: str = "floor"
    map_frame: str = "map"
    base_frame: str = "base_footprint"
    camera_frame: str = ""
    transport: str = "raw"
    use_depth: str = "auto"
    slop: float = 0.05
    use_map: bool = True
    check_mount: bool = True
    params_file: str = ""
    model: str = ""
    out: str = ""
    keep_frames: bool = False
    write_every: float = 30.0


#: What each parameter means (``--help`` of both nodes lists these).
PARAM_HELP = {
    "pipeline": "floor | thesis | learned",
    "map_frame": "the frame items are mapped in (odom stands in when TF has no map)",
    "base_frame": "the robot's base frame",
    "camera_frame": "the camera's frame in TF, overriding the images' frame_id "
                    "(e.g. camera_rgb_optical_frame for cv_camera's 'camera')",
    "transport": "raw | compressed (colour; depth follows as compressedDepth)",
    "use_depth": "auto | true | false (auto: RGB only once a second of images has no depth)",
    "slop": "seconds between an image's stamp and its depth / camera_info",
    "use_map": "drop detections in the occupied cells of the map topic",
    "check_mount": "with depth, check the camera mount against the floor and correct it",
    "params_file": "a YAML file of thresholds (sections floor, thesis, learned, map)",
    "model": "the learned pipeline's ONNX model (default: the shipped one)",
    "out": "a folder: process's result files, written every write_every s and at the end",
    "keep_frames": "also keep each processed frame in OUT/posed/ (.npz, see load_frame)",
    "write_every": "seconds between writes of the result files into out",
}

CHOICES = {"pipeline": ("floor", "thesis", "learned"), "transport": ("raw", "compressed"),
           "use_depth": ("auto", "true", "false")}


def live_params(values: Mapping[str, Any], source: str = "") -> tuple[LiveParams, GarbageParams]:
    """The node's parameters and thresholds from what ROS gives (a mapping of names to
    values; threshold sections as nested mappings).

    Args:
        values: e.g. ``{"pipeline": "learned", "floor": {"bright_contrast": 30}}``.
        source: what the values are (a node's name), for messages; empty: none.

    Returns:
        The parameters and the pipeline's thresholds (``params_file``, then the sections).

    Raises:
        ConfigError: an unknown parameter (the message lists the known ones) or a bad
            value (naming it and what is allowed).

    Example:
        >>> p, g = live_params({"use_depth": "false", "floor": {"bright_contrast": 30}}, "n")
        >>> p.use_depth, g.floor.bright_contrast
        ('false', 30)
        >>> live_params({"camera_fame": "x"}, "n")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        floorsight.errors.ConfigError: n: unknown parameter 'camera_fame'; known: ...
    """
    where = f"{source}: " if source else ""
    known = {f.name: f for f in fields(LiveParams)}
    given: dict[str, Any] = {}
    for name, value in values.items():
        if name in SECTIONS:
            continue
        if name not in known:
            raise ConfigError(f"{where}unknown parameter {name!r}; known: "
                              f"{', '.join([*known, *SECTIONS])}")
        default = known[name].default
        if isinstance(default, bool):
            given[name] = parse_flag(value, name)
        elif isinstance(default, float):
            try:
                if isinstance(value, bool):
                    raise TypeError
                given[name] = float(value)
            except (TypeError, ValueError):
                raise ConfigError(f"{where}{name} = {value!r}: expected a number") from None
        else:
            given[name] = "" if value is None else str(value)
        if name in CHOICES and str(given[name]).lower() not in CHOICES[name]:
            raise ConfigError(f"{where}{name} = {value!r}: allowed "
                              f"{', '.join(CHOICES[name])}")
        if name in CHOICES:
            given[name] = str(given[name]).lower()
    p = LiveParams(**given)
    for name in ("map_frame", "base_frame"):
        if not getattr(p, name).strip():
            raise ConfigError(f"{where}{name} is empty: give a frame name")
    if not 0.0 <= p.slop <= 1.0:
        raise ConfigError(f"{where}slop = {p.slop}: allowed 0-1 s")
    if not p.write_every > 0:
        raise ConfigError(f"{where}write_every = {p.write_every}: must be > 0")
    base = pipeline_params(p.params_file or None, p.model or None)
    sections = {s: values[s] for s in SECTIONS if values.get(s)}
    return p, garbage_params_from_dict(sections, f"{where}parameters", base)


@dataclass
class LiveOutput:
    """A frame the detector completed and its pipeline's result (None: skipped)."""

    frame: Frame
    result: FrameResult | None


@dataclass
class _Pending:
    decode: Callable[[], Any]
    frame_id: str = ""


@dataclass
class _Streams:
    rgb: dict[int, _Pending] = field(default_factory=dict)
    depth: dict[int, _Pending] = field(default_factory=dict)
    info: dict[int, CameraInfo] = field(default_factory=dict)


class LiveDetector:
    """The live garbage detector (see the module docstring).

    Args:
        params: the node's parameters.
        garbage: the pipeline's thresholds (default: the defaults).
        source: what runs it (``ros1``, ``ros2``), for the results' ``metrics.json``.
        clock: seconds, for throttling warnings and periodic writes only.

    Raises:
        ConfigError: ``out`` is not a writable folder.
        ModelError: the learned pipeline's model cannot be loaded.
    """

    def __init__(self, params: LiveParams = LiveParams(), garbage: GarbageParams | None = None,
                 source: str = "live", clock: Callable[[], float] = time.monotonic) -> None:
        self.params = params
        self.source = source
        self.clock = clock
        self.out = Path(params.out) if params.out else None
        if self.out is not None:
            _check_folder(self.out)
        self.pipeline = GarbagePipeline(params.pipeline, garbage, map_frame=params.map_frame,
                                        check_mount=params.check_mount)
        self.run = GarbageRun({self.pipeline.name: self.pipeline})
        self.tree = TransformTree(max_age_ns=30 * 10**9)    # tf2's 30 s buffer
        self.map_frame: str | None = None
        self.streams = _Streams()
        self.done: set[int] = set()
        self.counts: Counter[str] = Counter()        # messages in, by kind
        self.bad: Counter[str] = Counter()           # unusable messages, by kind
        self.skipped: Counter[str] = Counter()       # frames not mapped, by reason
        self.first_rgb: int | None = None
        self.rgb_only = False
        self.body_frame: str | None = None
        self.grid: OccupancyGrid | None = None
        self.map_info: str | None = None
        self.last_stamp: int | None = None
        self._warned: dict[str, float] = {}
        self._written = clock()

    # -- inputs ------------------------------------------------------------------------

    def add_image(self, stamp_ns: int, frame_id: str, decode: Callable[[], np.ndarray]
                  ) -> list[LiveOutput]:
        """A colour image.

        Args:
            stamp_ns: its header's stamp.
            frame_id: its header's frame.
            decode: gives the BGR uint8 image (called only if the frame is used).

        Returns:
            The frames completed now, with their results.
        """
        self.counts["images"] += 1
        if self.streams.rgb and stamp_ns < max(self.streams.rgb) - 10**9:
            self._restart(stamp_ns)
        self._keep(self.streams.rgb, stamp_ns, _Pending(decode, frame_id))
        if self.first_rgb is None or stamp_ns < self.first_rgb:
            self.first_rgb = stamp_ns       # the first image (again, if time went back)
        return self.step()

    def add_depth(self, stamp_ns: int, decode: Callable[[], np.ndarray]) -> list[LiveOutput]:
        """A depth image (``decode()`` gives metres, float32, 0 or NaN where invalid)."""
        self.counts["depth_images"] += 1
        if self.params.use_depth != "false":
            self._keep(self.streams.depth, stamp_ns, _Pending(decode))
        return self.step()

    def add_camera_info(self, stamp_ns: int, info: CameraInfo) -> list[LiveOutput]:
        """A camera model, already checked (:func:`floorsight.io.msgconv.camera_info_from_msg`)."""
        self.counts["camera_infos"] += 1
        self._keep(self.streams.info, stamp_ns, info)
        return self.step()

    def add_transform(self, parent: str, child: str, stamp_ns: int, T: Transform,
                      static: bool = False) -> list[LiveOutput]:
        """One transform of ``/tf`` (or ``/tf_static``).

        Args:
            parent: the header's frame.
            child: the child frame.
            stamp_ns: the header's stamp.
            T: ``T_parent_child``.
            static: from ``/tf_static`` (valid at every stamp).

        Returns:
            The frames completed now, with their results.
        """
        try:
            self.tree.put(parent, child, stamp_ns, T, static)
        except FloorsightError as err:
            self.bad_message("tf", err)
            return []
        return self.step()

    # the same messages on both ROS sides (fields read by name: rospy, rosbags or DDS)

    def add_tf_message(self, msg: Any, static: bool, stamp_ns: Callable[[Any], int]
                       ) -> list[LiveOutput]:
        """A ``tf2_msgs/TFMessage``; a malformed transform is counted, the others used.

        Args:
            msg: the message (``transforms``: TransformStamped).
            static: from ``/tf_static``.
            stamp_ns: reads a header stamp in nanoseconds (ROS 1 and ROS 2 differ).

        Returns:
            The frames completed now, with their results.
        """
        out: list[LiveOutput] = []
        for t in msg.transforms:
            try:
                T = msgconv.transform_from_msg(t)
            except FloorsightError as err:
                self.bad_message("tf", err)
                continue
            out += self.add_transform(str(t.header.frame_id), str(t.child_frame_id),
                                      stamp_ns(t.header.stamp), T, static)
        return out

    def add_camera_info_message(self, stamp_ns: int, msg: Any) -> list[LiveOutput]:
        """A ``sensor_msgs/CameraInfo`` (a bad one is counted)."""
        try:
            info = msgconv.camera_info_from_msg(msg, str(msg.header.frame_id))
        except FloorsightError as err:
            self.bad_message("camera_info", err)
            return []
        return self.add_camera_info(stamp_ns, info)

    def add_map_message(self, msg: Any) -> None:
        """A ``nav_msgs/OccupancyGrid`` (a bad one is counted)."""
        try:
            self.set_grid(msgconv.grid_from_msg(msg, self.params.map_frame))
        except FloorsightError as err:
            self.bad_message("map", err)

    def set_grid(self, grid: OccupancyGrid) -> None:
        """The occupancy map: detections in its occupied cells are dropped."""
        if not self.params.use_map:
            return
        self.grid = self.pipeline.map.grid = grid
        info = f"{grid.width}x{grid.height} cells at {grid.resolution:g} m"
        if info != self.map_info:        # gmapping republishes every few seconds
            log.info("map of %s: detections in its occupied cells (and beyond its edge) are "
                     "dropped", info)
        self.map_info = info

    def bad_message(self, kind: str, err: BaseException) -> None:
        """Count a message that cannot be used, and say so (the first 3, then every 100th)."""
        self.bad[kind] += 1
        if self.bad[kind] <= 3 or self.bad[kind] % 100 == 0:
            log.warning("skipped a malformed %s message (%d so far): %s", kind,
                        self.bad[kind], err)

    # -- frames ------------------------------------------------------------------------

    def step(self) -> list[LiveOutput]:
        """Every waiting image that can become a frame now, in stamp order."""
        out: list[LiveOutput] = []
        streams = self.streams
        for stamp in sorted(streams.rgb):
            if stamp in self.done:
                continue
            info = _near(streams.info, stamp, self._slop)
            depth = None if self.params.use_depth == "false" else \
                _near(streams.depth, stamp, self._slop)
            if info is None or (depth is None and not self._without_depth(stamp)):
                continue
            status, posed = self._pose(stamp, streams.rgb[stamp], depth, info)
            if status == "wait":
                break               # poses not there yet: later frames cannot be either
            self.done.add(stamp)
            if posed is not None:
                out.append(LiveOutput(posed.frame, self._process(posed)))
        newest = max(streams.rgb, default=0)
        for s in [s for s in self.done if s < newest - WAIT_NS]:
            self.done.discard(s)
            streams.rgb.pop(s, None)
        if out:
            self._write_if_due()
        return out

    @property
    def _slop(self) -> int:
        return int(self.params.slop * 1e9)

    def _keep(self, store: dict[int, Any], stamp_ns: int, value: Any) -> None:
        store[stamp_ns] = value
        while len(store) > KEEP:
            gone = min(store)
            store.pop(gone)
            if store is self.streams.rgb and gone not in self.done:
                self.skipped["not_matched"] += 1   # no camera_info (or depth) within slop

    def _restart(self, stamp_ns: int) -> None:
        """Time went back (a bag played again, a simulator restarted): start again, as tf2
        does, keeping the static links."""
        log.warning("time went back (an image at %.3f s after one at %.3f s): starting "
                    "again", stamp_ns / 1e9, max(self.streams.rgb) / 1e9)
        self.streams = _Streams()
        self.done.clear()
        self.tree.clear_moving()
        self.first_rgb = None

    def _expired(self, stamp: int) -> bool:
        """Whether the frame at ``stamp`` has waited long enough: 2 s of image stamps, or it
        is the oldest image of a full buffer (the next image would push it out)."""
        rgb = self.streams.rgb
        return max(rgb) - stamp >= WAIT_NS or (len(rgb) >= KEEP and stamp == min(rgb))

    def _without_depth(self, stamp: int) -> bool:
        """Whether the frame at ``stamp`` goes without depth: forced, or (auto) no depth
        within the second before it, once a second of images has come without any."""
        if self.params.use_depth != "auto":
            return self.params.use_depth == "false"
        newest = max(self.streams.depth, default=None)
        if newest is not None and stamp - newest < 10**9:
            return False                 # depth is coming: wait for this frame's
        if not self.rgb_only:
            assert self.first_rgb is not None
            if max(self.streams.rgb) - self.first_rgb < 10**9 and \
                    len(self.streams.rgb) < KEEP:
                return False             # depth may still be on its way
            self.rgb_only = True
            log.info("no depth: placing items on the floor plane from the camera mount "
                     "(RGB only)")
        return True

    def camera_frame(self, frame_id: str) -> str:
        """The TF frame of an image stamped ``frame_id`` (``camera_frame`` overrides it)."""
        return self.params.camera_frame or frame_id

    def mount(self, camera: str, stamp_ns: int) -> Transform:
        """The camera's optical frame in the base frame at ``stamp_ns`` (a body-convention
        frame is turned into its optical frame, said once).

        Raises:
            TransformLookupError: TF does not connect the camera to the base at the stamp.
        """
        T, converted = optical_mount(self.tree.lookup(self.params.base_frame, camera,
                                                      stamp_ns))
        if converted and self.body_frame != camera:
            self.body_frame = camera
            log.info("the camera frame %r is a body frame (x forward, z up): using its "
                     "optical frame (z forward, x right, y down; REP 103)", camera)
        return T

    def _pose(self, stamp: int, rgb: _Pending, depth: _Pending | None, info: CameraInfo
              ) -> tuple[str, PosedFrame | None]:
        camera = self.camera_frame(rgb.frame_id)
        p = self.params
        assert self.first_rgb is not None
        early = max(self.streams.rgb) - self.first_rgb < WAIT_NS and not self._expired(stamp)
        if not self.tree.has(camera):
            if early:
                return "wait", None      # /tf_static may come a little after the images
            self.skipped["no_camera_frame"] += 1
            self.warn("camera_frame", f"the images' frame {camera!r} is not in TF (TF has: "
                      f"{', '.join(sorted(self.tree.frames))}): nothing can be mapped; set "
                      "the camera_frame parameter to the camera's frame in TF")
            return "skip", None
        if self.map_frame is None:       # decided once: one map is in one frame
            if self.tree.has(p.map_frame):
                self.map_frame = p.map_frame
            elif early:
                return "wait", None      # a localiser may publish map -> odom soon
            elif self.tree.has("odom"):
                self.map_frame = "odom"
                log.warning("TF has no frame %r: mapping in 'odom' for this run",
                            p.map_frame)
            else:
                self.map_frame = p.map_frame
        map_frame = self.map_frame
        if stamp > self.tree.covered_until(map_frame, camera) and not self._expired(stamp):
            return "wait", None          # the pose is interpolated, never extrapolated
        try:
            T_map_base = self.tree.lookup(map_frame, p.base_frame, stamp)
            T_base_cam = self.mount(camera, stamp)
        except TransformLookupError as err:
            self.skipped["no_pose"] += 1
            self.warn("tf", f"no transform from {p.base_frame} to {map_frame} or {camera} "
                      f"at the image stamp: {err}")
            return "skip", None
        try:
            cam = dataclasses.replace(info, frame_id=camera)
            frame = Frame(stamp, camera, rgb.decode(), cam,
                          depth.decode() if depth is not None else None)
        except Exception as err:  # a decoder's own errors: the message is unusable
            self.bad_message("camera", err)
            return "skip", None
        return "done", PosedFrame(frame, T_map_base, T_base_cam, map_frame)

    def _process(self, posed: PosedFrame) -> FrameResult | None:
        run = self.run
        keep = run.frames % SAMPLE_EVERY == 0
        try:
            result = self.pipeline.process(posed, keep_steps=keep)
        except Exception as err:  # a failing frame must not stop the node
            self.bad_message("pipeline", err)
            return None
        if self.params.keep_frames and self.out is not None:
            try:
                save_frame(self.out / "posed" / f"frame_{run.frames:05d}.npz", posed)
            except (OSError, FloorsightError) as err:
                self.warn("keep_frames", f"could not keep the frame: {err}")
        p = posed.T_map_base.to_pose2d()
        run.trajectory.append((posed.stamp_ns, p.x, p.y, p.yaw))
        run.note_views(posed.frame, result)
        if keep:
            run.samples = [*run.samples, (posed.frame, {self.pipeline.name: result})][-SAMPLES:]
        run.frames += 1
        self.last_stamp = posed.stamp_ns
        return result

    # -- outputs -----------------------------------------------------------------------

    def warn(self, key: str, text: str) -> None:
        """Log ``text`` unless the warning ``key`` was logged in the last 30 s."""
        now = self.clock()
        if now - self._warned.get(key, -1e18) >= WARN_EVERY_S:
            self._warned[key] = now
            log.warning("%s", text)

    def check_inputs(self, image_topic: str, info_topic: str) -> None:
        """Say (at most every 30 s) why nothing is being mapped: no image, or images
        without a camera_info."""
        if self.counts["images"] and not self.counts["camera_infos"]:
            self.warn("inputs", f"images arrive but no camera_info on {info_topic}: "
                      "nothing can be placed")
        elif not self.counts["images"]:
            self.warn("inputs", f"no image on {image_topic} yet")

    def diagnostics(self) -> dict[str, Any]:
        """What the detector has done, one format on both ROS sides (published as JSON)."""
        gp = self.pipeline
        return {"frames": self.run.frames, "items": len(gp.map.items()),
                "pipeline": gp.name, "stamp": self.last_stamp, "rgb_only": self.rgb_only,
                "skipped_frames": dict(gp.skipped + self.skipped),
                "bad_messages": dict(self.bad), "images": self.counts["images"],
                "depth_images": self.counts["depth_images"],
                "camera_infos": self.counts["camera_infos"], "map": self.map_info,
                "rejected_in_map": gp.map.rejected_occupied,
                "mount_check": None if gp.mount_checker is None or not gp.mount_checker.tried
                else gp.mount_checker.to_dict()}

    def write(self, folder: Path | None = None) -> None:
        """The files of ``floorsight process`` (:func:`~floorsight.runs.results.write_results`)
        into ``folder`` (default: ``out``)."""
        from floorsight.runs.results import write_results

        target = folder if folder is not None else self.out
        if target is None:
            return
        write_results(target, self.run, grid=self.grid,
                      run_info={"source": self.source, "map": self.map_info,
                                **{k: v for k, v in self.diagnostics().items()
                                   if k in ("bad_messages", "rgb_only", "images")}})
        self._written = self.clock()

    def _write_if_due(self) -> None:
        if self.out is not None and self.clock() - self._written >= self.params.write_every:
            try:
                self.write()
            except (OSError, FloorsightError) as err:   # a full disk: say so, map on
                self._written = self.clock()
                self.warn("write", f"could not write the results into {self.out}: {err}")


def _near(store: dict[int, Any], stamp: int, slop: int) -> Any:
    if stamp in store:
        return store[stamp]
    best = min(store, key=lambda s: abs(s - stamp), default=None)
    return store[best] if best is not None and abs(best - stamp) <= slop else None


def _check_folder(folder: Path) -> None:
    import os

    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ConfigError(f"out = {str(folder)!r}: cannot make the folder ({err})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ConfigError(f"out = {str(folder)!r}: the folder is not writable")


def save_frame(path: Path, posed: PosedFrame) -> None:
    """One processed frame, its pose and mount as ``.npz`` (atomically; :func:`load_frame`).

    Args:
        path: the file to write.
        posed: the frame as the pipeline got it.
    """
    frame, c = posed.frame, posed.frame.camera_info
    buf = io.BytesIO()
    assert posed.T_base_cam is not None
    np.savez(buf, bgr=frame.bgr, depth=frame.depth if frame.depth is not None else
             np.zeros((0, 0), np.float32), stamp_ns=frame.stamp_ns, frame_id=frame.frame_id,
             K=c.K, D=c.D, R=c.R, P=c.P if c.P is not None else np.zeros((3, 4)),
             size=(c.width, c.height), model=c.distortion_model, map_frame=posed.map_frame,
             T_map_base=posed.T_map_base.matrix(), T_base_cam=posed.T_base_cam.matrix())
    write_bytes_atomic(path, buf.getvalue())


def load_frame(path: Path) -> PosedFrame:
    """The posed frame of a ``.npz`` that :func:`save_frame` wrote."""
    z = np.load(path)
    w, h = (int(v) for v in z["size"])
    fid = str(z["frame_id"])
    cam = CameraInfo(w, h, z["K"], z["D"], z["R"], z["P"], str(z["model"]), fid)
    depth = z["depth"] if z["depth"].size else None
    return PosedFrame(Frame(int(z["stamp_ns"]), fid, z["bgr"], cam, depth),
                      Transform.from_matrix(z["T_map_base"]),
                      Transform.from_matrix(z["T_base_cam"]), str(z["map_frame"]))
