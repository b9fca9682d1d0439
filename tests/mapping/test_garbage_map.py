"""The garbage map: fusion, confirmation, reflections, stale tracks, merging, files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from floorsight.errors import ConfigError
from floorsight.io.maps import load_garbage_map, save_garbage_map
from floorsight.mapping.garbage_map import MAX_SIGHTING_WEIGHT, GarbageMap, MapParams
from floorsight.mapping.localise import Detection
from floorsight.mapping.occupancy import OccupancyGrid


def det(x: float, y: float, stamp: int, view: tuple[float, float], kind: str = "paper"
        ) -> Detection:
    return Detection(stamp, x, y, np.eye(2) * 0.02**2, (0, 0, 5, 5), (2.0, 2.0), 25.0,
                     (200.0, 200.0, 200.0), kind, 0.9, view)


def drive_past(gm: GarbageMap, items: list[tuple[float, float]], steps: int = 40,
               noise: float = 0.01, reflection_at: float | None = None, seed: int = 0):
    rng = np.random.default_rng(seed)
    for k in range(steps):
        robot_x = -2.0 + 0.02 * k
        dets = [det(x + rng.normal(0, noise), y + rng.normal(0, noise), k * 66_000_000,
                    (robot_x, 0.0)) for x, y in items]
        if reflection_at is not None:   # a lamp's mirror image: 0.87 m per metre driven
            dets.append(det(reflection_at + 0.87 * (robot_x + 2.0), 0.0, k * 66_000_000,
                            (robot_x, 0.0)))
        gm.update(dets, k * 66_000_000)


def test_repeated_noisy_sightings_become_one_item_with_a_stable_id():
    gm = GarbageMap()
    drive_past(gm, [(0.5, 0.3), (1.0, -0.4)])
    items = gm.items()
    assert [t.id for t in items] == [1, 2]
    assert [round(t.x, 1) for t in items] == [0.5, 1.0]
    for t, (x, y) in zip(items, [(0.5, 0.3), (1.0, -0.4)], strict=True):
        assert np.hypot(t.x - x, t.y - y) < 0.01
        assert t.sightings == 40
    ids_before = [t.id for t in items]
    drive_past(gm, [(0.5, 0.3), (1.0, -0.4)], seed=1)
    assert [t.id for t in gm.items()] == ids_before


def test_a_reflection_moving_with_the_robot_is_never_confirmed():
    gm = GarbageMap()
    drive_past(gm, [(0.5, 0.3)], reflection_at=-1.0)
    items = gm.items()
    assert len(items) == 1 and abs(items[0].x - 0.5) < 0.02


def test_an_item_seen_from_one_place_only_is_not_confirmed():
    gm = GarbageMap()
    for k in range(20):
        gm.update([det(1.0, 0.0, k * 10**8, (0.0, 0.0))], k * 10**8)
    assert gm.items() == []
    assert len(gm.items(confirmed_only=False)) == 1


def test_stale_unconfirmed_tracks_are_dropped():
    gm = GarbageMap(MapParams(stale_s=1.0))
    gm.update([det(1.0, 0.0, 0, (0.0, 0.0))], 0)
    gm.update([], 2_000_000_000)
    assert gm.items(confirmed_only=False) == []


def test_near_duplicates_are_merged_and_keep_the_older_id():
    gm = GarbageMap(MapParams(gate_m=0.03, merge_m=0.08))
    drive_past(gm, [(0.5, 0.3)], noise=0.001)
    drive_past(gm, [(0.56, 0.3)], noise=0.001)
    items = gm.items()
    assert len(items) == 1 and items[0].id == 1


def test_detections_in_occupied_cells_are_rejected():
    data = np.zeros((40, 40), np.int8)
    data[20:, :] = 100
    grid = OccupancyGrid(data, 0.05, (-1.0, -1.0))
    gm = GarbageMap(grid=grid)
    drive_past(gm, [(0.5, 0.5), (0.5, -0.5)])
    assert [round(t.y, 1) for t in gm.items()] == [-0.5]
    assert gm.rejected_occupied == 40


def test_save_load_and_exports(tmp_path):
    gm = GarbageMap()
    drive_past(gm, [(0.5, 0.3), (1.0, -0.4)])
    save_garbage_map(gm, tmp_path / "garbage.json")
    assert not list(tmp_path.glob("*.tmp"))
    back = load_garbage_map(tmp_path / "garbage.json")
    assert [(t.id, round(t.x, 4)) for t in back.items()] == \
        [(t.id, round(t.x, 4)) for t in gm.items()]
    drive_past(back, [(2.0, 0.5)])
    assert [t.id for t in back.items()] == [1, 2, 3]
    geo = gm.to_geojson()
    assert geo["type"] == "FeatureCollection" and len(geo["features"]) == 2
    assert geo["features"][0]["geometry"]["coordinates"] == pytest.approx([0.5, 0.3], abs=0.01)
    lines = gm.to_csv().strip().splitlines()
    assert lines[0].startswith("id,x,y,kind") and len(lines) == 3
    (tmp_path / "bad.json").write_text(json.dumps({"items": [{"id": 1}]}))
    with pytest.raises(ConfigError, match=r"bad\.json: not a floorsight garbage map"):
        load_garbage_map(tmp_path / "bad.json")


def rgb_det(x: float, y: float, stamp: int, view: tuple[float, float], sigma: float
            ) -> Detection:
    """A floor-plane (RGB-only) sighting with the given position sigma."""
    return Detection(stamp, x, y, np.eye(2) * sigma**2 / 2, (0, 0, 5, 5), (2.0, 2.0), 25.0,
                     (200.0, 200.0, 200.0), "paper", 0.5, view)


def drive_past_noisily(gm: GarbageMap, x: float, sigma: float, drift: float = 0.0,
                       steps: int = 80, seed: int = 0, rate: float | None = None,
                       sway: float = 0.0) -> None:
    """Drive 1.6 m towards an item at (x, 0.4) at 0.3 m/s, its sightings as noisy as
    ``sigma`` (an RGB-only camera at a grazing angle); ``drift`` moves it per metre driven.
    With ``rate`` (Hz: 80 frames at 15) the map is told the camera's viewpoint and weighs
    the sightings by its travel; without, every frame counts one. ``sway``: the path bows
    that far sideways at its middle (a path not quite straight)."""
    weigh = rate is not None
    rate = 15.0 if rate is None else rate
    rng = np.random.default_rng(seed)
    n = round(steps * rate / 15.0)
    period = round(1e9 / rate)
    for k in range(n):
        robot_x = -1.0 + 0.02 * k * 15.0 / rate
        s = (robot_x + 1.0) / 1.6
        view = (robot_x, 4.0 * sway * s * (1.0 - s))
        sx = x + drift * (robot_x + 1.0) + rng.normal(0, sigma / 2**0.5)
        sy = 0.4 + rng.normal(0, sigma / 2**0.5)
        gm.update([rgb_det(sx, sy, k * period, view, sigma)], k * period,
                  view if weigh else None)


def confirmed_runs(params: MapParams, x: float, drift: float, runs: int = 20,
                   rate: float | None = None, sway: float = 0.0) -> int:
    """In how many of ``runs`` noisy drives (seeds 0..runs-1) the item was confirmed."""
    hits = 0
    for seed in range(runs):
        gm = GarbageMap(params)
        drive_past_noisily(gm, x, sigma=0.06, drift=drift, seed=seed, rate=rate,
                           sway=sway)
        hits += len(gm.items()) > 0
    return hits


def test_noisy_sightings_of_a_still_item_are_confirmed_by_their_own_noise():
    """Sightings scattered by 6 cm (their covariance says so) are one still item; judged
    by the fixed 5 cm spread and 6 cm vote window alone they were seldom confirmed
    (measured: 18 and 2 of 20 drives)."""
    gm = GarbageMap()
    drive_past_noisily(gm, 1.5, sigma=0.06)
    items = gm.items()
    assert len(items) == 1 and np.hypot(items[0].x - 1.5, items[0].y - 0.4) < 0.05
    assert confirmed_runs(MapParams(), 1.5, 0.0) >= 16
    assert confirmed_runs(MapParams(noise_sigmas=0.0), 1.5, 0.0) <= 4


def test_noisy_sightings_that_drift_with_the_robot_are_not_confirmed():
    """A mirror image sliding 0.6 m per metre driven stays unconfirmed in all 20 noisy
    drives, and one sliding 0.5 m/m in nearly all (measured: 2 of 20): the confirmation
    waits until the viewpoints' lever arm shows the drift above the noise. (At 0.4 m/m,
    just above the 0.3 limit, 17 of 20 are confirmed: the ghost class docs/garbage.md
    names.)"""
    assert confirmed_runs(MapParams(), 0.5, 0.6) == 0
    assert confirmed_runs(MapParams(), 0.5, 0.5) <= 3


def test_a_path_that_is_not_quite_straight_does_not_hide_a_still_item():
    """A robot whose path bows 2 mm to 3 cm sideways over the 1.6 m drive (no path is
    straight): the drift is fitted only along the directions the viewpoints really spread
    in, so the noise is not divided by a millimetre's sideways lever. Fitted in 2-D, a
    still item's slope across came out at metres per metre and no still item was
    confirmed in any of the 20 drives, depth or not (the aisle patrol's Waffle Pi on a lane
    0.4 m off the centre line, its path 5 cm off straight over 8 m, found 3 of 15 items
    instead of 9). Measured now: 18 of 20, as on a straight path; ghosts sliding 0.6 m/m:
    none."""
    for sway in (0.002, -0.01, 0.03):
        assert confirmed_runs(MapParams(), 1.5, 0.0, sway=sway) >= 16, sway
        assert confirmed_runs(MapParams(), 1.5, 0.0, sway=sway, rate=15.0) >= 16, sway
        assert confirmed_runs(MapParams(), 0.5, 0.6, sway=sway) == 0, sway
    # depth sightings (fixed limits) too
    rng = np.random.default_rng(1)
    gm = GarbageMap()
    for k in range(40):
        s = k / 39
        view = (-2.0 + 0.8 * s, 0.02 * s * (1 - s))
        gm.update([det(0.5 + rng.normal(0, 0.01), 0.3 + rng.normal(0, 0.01),
                       k * 66_000_000, view)], k * 66_000_000, view)
    assert len(gm.items()) == 1


@pytest.mark.slow
def test_the_cameras_rate_does_not_change_what_is_confirmed():
    """The same 1.6 m drive at 0.3 m/s filmed at 7.5, 15, 30 and 60 Hz: each floor-plane
    sighting counts for the camera's travel since the map's previous frame (in
    ``sighting_spacing_m``), so a ghost sliding 0.6 m per metre driven is confirmed in at
    most 4 of 20 drives at any rate (measured: 4, 0, 0, 1) and a still item in most
    (measured: 20, 18, 20, 20; asserted: 16 or more). Counted one per frame (the spacing
    set to the 60 Hz stream's own), the 60 Hz stream's extra frames confirmed the ghost in
    8 of 20 drives (asserted: 6 or more), and one sliding 0.5 m/m in 15 (asserted: 13 or
    more) rather than 10 (asserted: 11 or fewer)."""
    for rate in (7.5, 15.0, 30.0, 60.0):
        assert confirmed_runs(MapParams(), 1.5, 0.0, rate=rate) >= 16, rate
        assert confirmed_runs(MapParams(), 0.5, 0.6, rate=rate) <= 4, rate
    per_frame = MapParams(sighting_spacing_m=0.02 / 4)   # every 60 Hz frame counts one
    assert confirmed_runs(per_frame, 0.5, 0.6, rate=60.0) >= 6
    assert confirmed_runs(per_frame, 0.5, 0.5, rate=60.0) >= 13
    assert confirmed_runs(MapParams(), 0.5, 0.5, rate=60.0) <= 11


def test_a_sighting_counts_for_the_cameras_travel_since_the_previous_frame():
    """A frame 1/60 m on counts one; frames of a robot standing still count nothing (they
    repeat one view, and counted they would lengthen the lever arm as if seen from many
    places); a jump (a gap in the stream) counts ``MAX_SIGHTING_WEIGHT`` at most; without
    a viewpoint every frame counts one."""
    gm = GarbageMap()
    views = [(0.0, 0.0), (1 / 60, 0.0), (1 / 60, 0.0), (1 / 60, 0.0), (0.5, 0.0)]
    for k, v in enumerate(views):
        gm.update([rgb_det(1.0, 0.4, k * 66_666_667, v, 0.05)], k * 66_666_667, v)
    weights = [h[5] for h in gm.items(confirmed_only=False)[0].history]
    assert weights == pytest.approx([1.0, 1.0, 0.0, 0.0, MAX_SIGHTING_WEIGHT])
    gm = GarbageMap()
    for k in range(3):
        gm.update([rgb_det(1.0, 0.4, k, (0.1 * k, 0.0), 0.05)], k)
    assert [h[5] for h in gm.items(confirmed_only=False)[0].history] == [1.0, 1.0, 1.0]
    with pytest.raises(ValueError, match="sighting_spacing_m"):
        MapParams(sighting_spacing_m=0.0)


def test_many_noisy_sightings_over_a_short_drive_are_confirmed():
    """The drift is measured by the viewpoints' lever arm, not the drive's length alone:
    80 sightings over 0.5 m of a still item, 10 cm sigma, are confirmed (2 sigma / 0.3 =
    0.67 m of drive would be needed by length), 4 sightings over the same 0.5 m are not."""
    def drive(steps: int) -> GarbageMap:
        gm = GarbageMap()
        rng = np.random.default_rng(3)
        for k in range(steps):
            robot_x = -1.0 + 0.5 * k / (steps - 1)
            sx, sy = 1.0 + rng.normal(0, 0.03), 0.4 + rng.normal(0, 0.03)
            gm.update([rgb_det(sx, sy, k * 66_000_000, (robot_x, 0.0), 0.10)],
                      k * 66_000_000)
        return gm
    assert len(drive(80).items()) == 1
    assert len(drive(4).items()) == 0


def test_depth_sightings_keep_the_fixed_limits():
    """The noise allowance and the travel weights are for floor-plane sightings only:
    sightings with depth (confidence 0.9) give the same map whatever ``noise_sigmas`` is
    and whether the map is told the viewpoints or not, a robot that stands still for a
    while included."""
    def run(params: MapParams, views: bool) -> list[tuple[float, float, bool, int]]:
        gm = GarbageMap(params)
        rng = np.random.default_rng(3)
        for k in range(80):
            robot_x = -1.0 + 0.02 * (k if k < 20 else max(20, k - 20))  # still for 20
            sx, sy = 1.8 + rng.normal(0, 0.04), 0.4 + rng.normal(0, 0.04)
            d = Detection(k * 66_000_000, sx, sy, np.eye(2) * 0.03**2, (0, 0, 5, 5),
                          (2.0, 2.0), 25.0, (200.0, 200.0, 200.0), "paper", 0.9,
                          (robot_x, 0.0))
            gm.update([d], k * 66_000_000, (robot_x, 0.0) if views else None)
        return [(t.x, t.y, t.confirmed, t.id) for t in gm.items(confirmed_only=False)]
    plain = run(MapParams(), views=False)
    assert any(confirmed for *_, confirmed, _ in plain)
    assert plain == run(MapParams(), views=True) == run(MapParams(noise_sigmas=0.0), True) \
        == run(MapParams(noise_sigmas=10.0), True)


def test_noise_sigmas_is_checked():
    with pytest.raises(ValueError, match="noise_sigmas"):
        MapParams(noise_sigmas=-1.0)


def test_an_occupancy_map_applies_to_detections_in_its_own_frame_only(caplog):
    """A map in `map` drops what lies in its occupied cells; detections placed in `odom` (a
    bag without a map frame) are not judged by it, and the map says so once."""
    from dataclasses import replace

    from floorsight.mapping.occupancy import OccupancyGrid

    walls = OccupancyGrid(np.full((40, 40), 100, np.int8), 0.05, (-1.0, -1.0), "map")
    in_map = GarbageMap(grid=walls)
    in_map.update([rgb_det(0.0, 0.0, 0, (-1.0, 0.0), 0.02)], 0)
    assert in_map.rejected_occupied == 1 and not in_map.items(confirmed_only=False)
    in_odom = GarbageMap(grid=walls)
    with caplog.at_level("WARNING"):
        for k in range(2):
            in_odom.update([replace(rgb_det(0.0, 0.0, k, (-1.0, 0.0), 0.02), frame_id="odom")],
                           k)
    assert in_odom.rejected_occupied == 0 and len(in_odom.items(confirmed_only=False)) == 1
    assert sum("not applied" in r.message for r in caplog.records) == 1
