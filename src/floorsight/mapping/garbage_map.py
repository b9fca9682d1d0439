"""The garbage map: repeated sightings fused into one item each, with stable ids.

Each detection is gated to the nearest track (one detection per track per frame); a track
keeps a running position estimate and its sightings. A track is *confirmed*, and only then
given its id (1, 2, 3 … in order of confirmation, never reused), when it has been seen
``confirm_sightings`` times (a floor-plane sighting counting for the camera's travel since
the previous frame) from viewpoints at least ``min_travel_m`` apart while staying put:
things that move across the floor as the robot moves (lamp reflections on a glossy floor
drift at about 0.9 m per metre the robot drives) are voted 'moving', over a sliding window of
sightings, and never confirmed. Noisy sightings (RGB only, at a grazing angle) are judged
against their own covariance (``MapParams.noise_sigmas``). Unconfirmed tracks not seen for
``stale_s`` are dropped; confirmed items closer than ``merge_m`` are merged (older id,
better-seen position).

Example:
    >>> from floorsight.mapping.localise import Detection
    >>> gm = GarbageMap()
    >>> for i in range(4):     # the same can seen from four places 15 cm apart
    ...     d = Detection(i * 10**8, 1.0, 0.5, np.eye(2) * 1e-4, (0, 0, 1, 1), (0, 0), 1,
    ...                   (0, 0, 200), "can", 0.9, (0.15 * i, 0.0))
    ...     _ = gm.update([d], i * 10**8)
    >>> [(it.id, round(it.x, 2), it.sightings) for it in gm.items()]
    [(1, 1.0, 4)]
"""

from __future__ import annotations

import csv
import io
import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from floorsight.errors import ConfigError
from floorsight.mapping.localise import Detection
from floorsight.mapping.occupancy import OccupancyGrid

log = logging.getLogger(__name__)


MAX_SIGHTING_WEIGHT = 3.0
"""The most one floor-plane sighting counts for (in ``MapParams.sighting_spacing_m`` of
drive): a gap in the stream (a paused bag, a stalled detector) is not taken for many
frames' worth of views."""


@dataclass(frozen=True)
class MapParams:
    """How detections are fused (metres, seconds).

    Attributes:
        gate_m: a detection joins the nearest track within this distance.
        confirm_sightings, min_travel_m, max_spread_m, max_drift_ratio: a track is
            confirmed after this many sightings (floor-plane ones weighed as
            ``sighting_spacing_m`` says, with half a sighting's slack) from viewpoints at
            least ``min_travel_m`` apart, with their RMS distance from their mean at most
            ``max_spread_m`` and moving less than ``max_drift_ratio`` per metre the
            viewpoint moved.
        window, window_travel_m, max_window_drift: the moving vote: over the latest
            ``window`` sightings (viewpoints at least ``window_travel_m`` apart) the
            sightings moved more than ``max_window_drift`` per metre the robot moved.
        stale_s: unconfirmed tracks not seen for this long are dropped.
        merge_m: confirmed items closer than this are one item.
        max_history: sightings kept per track.
        noise_sigmas: for sightings placed on the floor plane (no depth: confidence
            <= 0.8) the spread and the moving vote allow for their own noise (their
            covariance): the spread may be this many times their RMS position sigma, the
            viewpoints' lever arm (the root of the summed, weighted squared distances from
            their mean, which the drift's standard error is the sigma over) must be long enough
            for a drift at ``max_drift_ratio`` to move them that much, and the vote's
            window reaches back until a drift at its ratio would. RGB-only positions at a
            grazing angle (sigma 5-10 cm at 1.5-2 m) would otherwise never be confirmed,
            or be voted moving by their noise.
            Depth sightings keep the fixed limits (0 turns the allowance off).
        sighting_spacing_m: the drive one floor-plane sighting stands for in
            ``confirm_sightings`` and the lever arm (1/60 m: 0.25 m/s at 15 Hz, what they
            are tuned on). A sighting counts for the camera's travel since the map's
            previous frame over this, at most ``MAX_SIGHTING_WEIGHT``: frames at 30 Hz
            count half, a stream that drops every other frame double, frames of a robot
            standing still nothing (they repeat one view; counted, they would lengthen
            the lever arm as if seen from many places), so the map confirms after the same
            drive whatever rate the camera (or a detector falling behind) gives it. Without
            the viewpoint (``update`` called without it), and for the map's first frame,
            a frame counts one; depth sightings, far less noisy, count one each (also in a
            track that has floor-plane ones); ``noise_sigmas`` 0 turns the weights off.
    """

    gate_m: float = 0.15
    confirm_sightings: int = 4
    min_travel_m: float = 0.3
    max_spread_m: float = 0.05
    max_drift_ratio: float = 0.3
    window: int = 6
    window_travel_m: float = 0.06
    max_window_drift: float = 0.6
    stale_s: float = 3.0
    merge_m: float = 0.15
    max_history: int = 200
    noise_sigmas: float = 2.0
    sighting_spacing_m: float = 1.0 / 60.0

    def __post_init__(self) -> None:
        for name in ("gate_m", "min_travel_m", "max_spread_m", "max_drift_ratio",
                     "window_travel_m", "max_window_drift", "stale_s", "sighting_spacing_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v}: must be a finite number > 0")
        if not (math.isfinite(self.noise_sigmas) and self.noise_sigmas >= 0):
            raise ValueError(f"noise_sigmas = {self.noise_sigmas}: must be a finite number >= 0")
        if not (math.isfinite(self.merge_m) and self.merge_m >= 0):
            raise ValueError(f"merge_m = {self.merge_m}: must be a finite number >= 0")
        for name in ("confirm_sightings", "window", "max_history"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} = {getattr(self, name)}: must be >= 1")
        if self.confirm_sightings > self.max_history:
            raise ValueError(f"confirm_sightings = {self.confirm_sightings}: must be <= "
                             f"max_history ({self.max_history}), the sightings a track keeps")


@dataclass
class GarbageItem:
    """One item of the map (a track until confirmed)."""

    key: int
    x: float
    y: float
    cov: np.ndarray
    first_ns: int
    last_ns: int
    id: int = 0
    sightings: int = 1
    confirmed: bool = False
    moving: bool = False
    moving_votes: int = 0
    kinds: Counter = field(default_factory=Counter)
    colour_bgr: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size_m: tuple[float, float] | None = None
    height_m: float | None = None
    history: list[tuple[float, float, float, float, float, float]] = \
        field(default_factory=list)
    score: float | None = None
    scored: int = 0

    @property
    def kind(self) -> str:
        """The most frequent kind guess."""
        return self.kinds.most_common(1)[0][0] if self.kinds else "unknown"

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form."""
        return {
            "id": self.id, "position": [self.x, self.y], "cov": self.cov.tolist(),
            "sightings": self.sightings, "first_seen_ns": self.first_ns,
            "last_seen_ns": self.last_ns, "kind": self.kind,
            "colour_bgr": list(self.colour_bgr),
            "size_m": None if self.size_m is None else list(self.size_m),
            "height_m": self.height_m,
            "score": None if self.score is None else round(self.score, 4),
        }


class GarbageMap:
    """Fuses detections (all in one map frame) into confirmed garbage items."""

    def __init__(self, params: MapParams = MapParams(), grid: OccupancyGrid | None = None,
                 frame_id: str = "map") -> None:
        self.params = params
        self.grid = grid
        self.frame_id = frame_id
        self._tracks: list[GarbageItem] = []
        self._next_key = 1
        self._next_id = 1
        self.rejected_occupied = 0
        self._said_frame = False
        self._last_view: tuple[float, float] | None = None

    # -- fusion ------------------------------------------------------------------------

    def update(self, detections: list[Detection], stamp_ns: int,
               viewpoint: tuple[float, float] | None = None) -> list[GarbageItem]:
        """Fuse one frame's detections.

        Args:
            detections: the frame's sightings, in the map's frame.
            stamp_ns: the frame's stamp.
            viewpoint: the camera's (x, y) in the map's frame at this frame, given for
                every frame (with detections or not): a floor-plane sighting then counts
                for the camera's travel since the previous frame (``sighting_spacing_m``).

        Returns:
            The items confirmed by this update.
        """
        p = self.params
        # what this frame's floor-plane sightings count for
        weight = 1.0
        if viewpoint is not None and self._last_view is not None:
            moved = math.hypot(viewpoint[0] - self._last_view[0],
                               viewpoint[1] - self._last_view[1])
            weight = min(MAX_SIGHTING_WEIGHT, moved / p.sighting_spacing_m)
        self._last_view = viewpoint
        dets = []
        for d in detections:
            # a grid is applied only to detections in its own frame (a bag placed in odom
            # when it has no map frame keeps its detections)
            if self.grid is not None and d.frame_id != self.grid.frame_id:
                if not self._said_frame:
                    self._said_frame = True
                    log.warning("the occupancy map is in frame %s, the detections in %s: "
                                "it is not applied", self.grid.frame_id, d.frame_id)
            elif self.grid is not None and self.grid.is_occupied(d.x, d.y):
                self.rejected_occupied += 1
                continue
            dets.append(d)
        pairs = []
        for i, d in enumerate(dets):
            for j, t in enumerate(self._tracks):
                dist = math.hypot(d.x - t.x, d.y - t.y)
                if dist < p.gate_m:
                    pairs.append((dist, i, j))
        pairs.sort()
        used_d: set[int] = set()
        used_t: set[int] = set()
        for _, i, j in pairs:
            if i in used_d or j in used_t:
                continue
            used_d.add(i)
            used_t.add(j)
            self._absorb(self._tracks[j], dets[i], weight)
        seen = {self._tracks[j].key for j in used_t}
        for i, d in enumerate(dets):
            if i not in used_d:
                t = self._new_track(d, weight)
                self._tracks.append(t)
                seen.add(t.key)
        # a track not seen in this frame has the history it had: no new verdict
        newly = [t for t in self._tracks
                 if not t.confirmed and t.key in seen and self._confirmable(t)]
        for t in newly:
            t.confirmed = True
            t.id = self._next_id
            self._next_id += 1
        stale = int(p.stale_s * 1e9)
        self._tracks = [t for t in self._tracks
                        if t.confirmed or stamp_ns - t.last_ns <= stale]
        self._merge()
        return newly

    def _new_track(self, d: Detection, weight: float) -> GarbageItem:
        t = GarbageItem(self._next_key, d.x, d.y, d.cov.copy(), d.stamp_ns, d.stamp_ns)
        self._next_key += 1
        self._note(t, d, weight)
        return t

    def _absorb(self, t: GarbageItem, d: Detection, weight: float) -> None:
        # Inverse-covariance weighted fusion (a static Kalman update).
        info_t = _inv2(t.cov + np.eye(2) * 1e-9)
        info_d = _inv2(d.cov + np.eye(2) * 1e-9)
        cov = _inv2(info_t + info_d)
        mean = cov @ (info_t @ [t.x, t.y] + info_d @ [d.x, d.y])
        t.x, t.y, t.cov = float(mean[0]), float(mean[1]), cov
        t.sightings += 1
        t.last_ns = max(t.last_ns, d.stamp_ns)
        self._note(t, d, weight)

    def _note(self, t: GarbageItem, d: Detection, weight: float) -> None:
        t.kinds[d.kind] += 1
        if d.score is not None:
            # the track's score: the mean of its scored sightings' scores
            t.scored += 1
            t.score = d.score if t.score is None else t.score + (d.score - t.score) / t.scored
        t.colour_bgr = d.colour_bgr
        if d.length_m is not None and d.width_m is not None:
            t.size_m = (d.length_m, d.width_m)
        if d.height_m is not None:
            t.height_m = d.height_m
        # the noise allowance is for floor-plane (RGB-only) sightings; depth keeps the
        # fixed limits it is tuned to
        sigma = 0.0 if d.confidence > 0.8 else \
            math.sqrt(max(0.0, float(d.cov[0, 0] + d.cov[1, 1])))
        t.history.append((d.x, d.y, d.viewpoint[0], d.viewpoint[1], sigma, weight))
        if len(t.history) > self.params.max_history:
            t.history.pop(0)
        self._check_motion(t)

    def _check_motion(self, t: GarbageItem) -> None:
        """Vote 'moving' when the latest sightings follow the robot (a reflection)."""
        p = self.params
        if len(t.history) < p.window or t.confirmed:
            return
        h = np.array(t.history[-p.window:])
        # a noisy track's window reaches back until a real drift would show above its noise
        need = max(p.window_travel_m,
                   p.noise_sigmas * _rms(h[:, 4]) / p.max_window_drift)
        if need > p.window_travel_m:
            full = np.array(t.history)
            gone = np.hypot(*(full[:, 2:4] - full[-1, 2:4]).T)
            far = np.flatnonzero(gone >= need)
            if len(far) == 0:
                return
            h = full[min(int(far[-1]), len(full) - p.window):]
        view = h[:, 2:4]
        if float(np.linalg.norm(view.max(axis=0) - view.min(axis=0))) < need:
            return
        if _drift_ratio(h[:, :2], view) > p.max_window_drift:
            t.moving_votes += 1
            if t.moving_votes >= 2:
                t.moving = True

    def _confirmable(self, t: GarbageItem) -> bool:
        p = self.params
        if t.moving:
            return False
        h = np.array(t.history)
        pos, view = h[:, :2], h[:, 2:4]
        # floor-plane sightings count for the drive they stand for (sighting_spacing_m;
        # half a sighting's slack for a camera's jitter); depth ones keep one each
        w = np.where(h[:, 4] > 0, h[:, 5], 1.0) if p.noise_sigmas > 0 else np.ones(len(h))
        if float(w.sum()) + 0.5 < p.confirm_sightings:
            return False
        travel = float(np.linalg.norm(view.max(axis=0) - view.min(axis=0)))
        noise = p.noise_sigmas * _rms(h[:, 4])
        # The drift (a least-squares slope on the viewpoints) has a standard error of the
        # sightings' sigma over the viewpoints' lever arm, sqrt(sum w |v - mean v|^2): the
        # lever must be long enough for a drift at the limit ratio to show above the noise
        # (many sightings over a short drive measure it as well as a few over a long one;
        # each counts for the drive it stands for, so the camera's rate does not matter;
        # the slope and the spread below stay unweighted fits). The count check above
        # keeps sum(w) >= 0.5.
        dv = view - np.average(view, axis=0, weights=w)
        lever = math.sqrt(float(np.sum(w[:, None] * dv * dv)))
        if travel < p.min_travel_m or lever < noise / p.max_drift_ratio:
            return False
        if _drift_ratio(pos, view) > p.max_drift_ratio:
            return False
        spread = float(np.sqrt(np.mean(np.sum((pos - pos.mean(axis=0)) ** 2, axis=1))))
        return spread <= max(p.max_spread_m, noise)

    def _merge(self) -> None:
        conf = sorted((t for t in self._tracks if t.confirmed), key=lambda t: t.id)
        gone: set[int] = set()
        for i, a in enumerate(conf):
            if a.key in gone:
                continue
            for b in conf[i + 1:]:
                if b.key in gone or math.hypot(a.x - b.x, a.y - b.y) > self.params.merge_m:
                    continue
                # One item reported twice (often by its mirror image's track): keep the older
                # id and the better-seen position, not an average of the two.
                if b.sightings > a.sightings:
                    a.x, a.y, a.cov = b.x, b.y, b.cov
                if a.score is None or b.score is None:
                    a.score = a.score if b.score is None else b.score
                else:
                    a.score = (a.score * a.scored + b.score * b.scored) / \
                        max(1, a.scored + b.scored)
                a.scored += b.scored
                a.sightings += b.sightings
                a.kinds.update(b.kinds)
                a.first_ns, a.last_ns = min(a.first_ns, b.first_ns), max(a.last_ns, b.last_ns)
                gone.add(b.key)
        if gone:
            self._tracks = [t for t in self._tracks if t.key not in gone]

    # -- results -----------------------------------------------------------------------

    def items(self, confirmed_only: bool = True) -> list[GarbageItem]:
        """The confirmed items in id order (all tracks with ``confirmed_only=False``)."""
        ts = [t for t in self._tracks if t.confirmed or not confirmed_only]
        return sorted(ts, key=lambda t: (not t.confirmed, t.id, t.key))

    def to_dict(self) -> dict[str, object]:
        """The confirmed items as saved in ``garbage.json``."""
        return {"frame_id": self.frame_id, "items": [t.to_dict() for t in self.items()]}

    @classmethod
    def from_dict(cls, raw: dict, params: MapParams = MapParams(),
                  source: str = "garbage map") -> GarbageMap:
        """A map from its ``to_dict`` form (confirmed items keep their ids; new ones
        continue after them).

        Every item is loaded as a confirmed track; ``kind``, ``size_m``, ``height_m`` and
        ``colour_bgr`` are optional.

        Args:
            raw: the mapping written by ``to_dict`` (``frame_id`` and ``items``).
            params: fusion parameters of the new map.
            source: name of the data (a file path) for error messages.

        Returns:
            The map, in the frame ``raw["frame_id"]`` (``map`` when absent).

        Raises:
            ConfigError: naming ``source`` and what is wrong.
        """
        try:
            gm = cls(params, frame_id=str(raw.get("frame_id", "map")))
            for it in raw["items"]:
                x, y = (float(v) for v in it["position"])
                t = GarbageItem(gm._next_key, x, y, np.array(it["cov"], float),
                                int(it["first_seen_ns"]), int(it["last_seen_ns"]),
                                id=int(it["id"]), sightings=int(it["sightings"]),
                                confirmed=True)
                t.kinds[str(it.get("kind", "unknown"))] += 1
                size = it.get("size_m")
                t.size_m = None if size is None else (float(size[0]), float(size[1]))
                t.height_m = it.get("height_m")
                score = it.get("score")
                t.score = None if score is None else float(score)
                t.scored = 0 if score is None else t.sightings
                b, g, r = (float(v) for v in it.get("colour_bgr", (0, 0, 0)))
                t.colour_bgr = (b, g, r)
                gm._tracks.append(t)
                gm._next_key += 1
                gm._next_id = max(gm._next_id, t.id + 1)
        except (ValueError, KeyError, TypeError, AttributeError) as err:
            raise ConfigError(f"{source}: not a floorsight garbage map ({err})") from err
        return gm

    def to_geojson(self) -> dict[str, object]:
        """A GeoJSON FeatureCollection of Points; coordinates are map-frame metres (x, y)."""
        return {
            "type": "FeatureCollection",
            "properties": {"frame_id": self.frame_id, "units": "m"},
            "features": [
                {"type": "Feature", "id": t.id,
                 "geometry": {"type": "Point", "coordinates": [t.x, t.y]},
                 "properties": {k: v for k, v in t.to_dict().items() if k != "position"}}
                for t in self.items()
            ],
        }

    def to_csv(self) -> str:
        """The confirmed items as CSV: id, x, y, kind, sightings, first/last seen, score."""
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(["id", "x", "y", "kind", "sightings", "first_seen_ns", "last_seen_ns",
                    "score"])
        for t in self.items():
            w.writerow([t.id, f"{t.x:.4f}", f"{t.y:.4f}", t.kind, t.sightings, t.first_ns,
                        t.last_ns, "" if t.score is None else f"{t.score:.3f}"])
        return buf.getvalue()



def _inv2(m: np.ndarray) -> np.ndarray:
    """The inverse of a 2 x 2 matrix in closed form (np.linalg.inv costs ~10x more on one
    this small).

    Example:
        >>> _inv2(np.array([[2.0, 1.0], [1.0, 1.0]])).tolist()
        [[1.0, -1.0], [-1.0, 2.0]]
    """
    a, b, c, d = float(m[0, 0]), float(m[0, 1]), float(m[1, 0]), float(m[1, 1])
    det = a * d - b * c
    if det == 0.0 or not math.isfinite(det):
        return np.linalg.inv(m)          # raises LinAlgError as before
    return np.array([[d / det, -b / det], [-c / det, a / det]])


def _rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(v * v)))


# The drift is fitted only along the directions the viewpoints spread in by at least this
# fraction of their main spread: a robot's path is never quite straight, and the slope across
# a path that bows by millimetres is the sightings' noise over those millimetres. A
# reflection or a ghost at the wrong height moves a fixed fraction of the viewpoint's motion
# in every direction, so the main direction alone shows it (for the moving vote too).
DRIFT_FIT_RCOND = 0.25


def _drift_ratio(pos: np.ndarray, view: np.ndarray) -> float:
    """How far the sightings moved per metre the viewpoint moved (0 for a static item,
    about 0.9 for a ceiling lamp's reflection on the floor), measured along the directions
    the viewpoints spread in (``DRIFT_FIT_RCOND``)."""
    dv = view - view.mean(axis=0)
    var = float(np.sum(dv * dv))
    if var < 1e-9:
        return 0.0
    dp = pos - pos.mean(axis=0)
    # Least-squares slope of sighting position on viewpoint position (a 2x2 map), the
    # viewpoints' minor direction left out when it spreads too little to measure a slope.
    A, *_ = np.linalg.lstsq(dv, dp, rcond=DRIFT_FIT_RCOND)
    return float(np.linalg.norm(A, 2))
