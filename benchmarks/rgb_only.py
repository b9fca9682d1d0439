"""The garbage map's accuracy on simulated aisle patrols, per seed: RGB only or with depth.

An accuracy measurement, not a speed one (docs/garbage.md's RGB-only figures come from it):
each seed's patrol is rendered once (``--cache DIR`` keeps the posed frames, so that runs
with other settings reuse them), then the pipeline (``floor`` unless ``--pipeline``) maps
it and the map is scored against the aisle's truth (recall, precision, mean error; a match
is within 10 cm).

Run: MUJOCO_GL=egl .venv/bin/python benchmarks/rgb_only.py [--seeds 0-11]
     [--profile waffle_pi] [--size 640x480] [--rate 15] [--route camera|centre] [--drop N]
     [--jpeg] [--depth] [--cache DIR] [--pipeline floor|thesis|learned]

``--route camera`` (the default) drives the patrol planned for the camera's floor reach
(``floorsight.sim.patrol.camera_waypoints``: two lanes for the Waffle Pi, one down the
middle for the D435 mount); ``--route centre`` drives down the middle whatever the camera.

``--drop N`` leaves out every N-th frame (2: half the rate), ``--jpeg`` passes each frame
through JPEG at quality 90 (what raspicam_node sends), ``--depth`` uses the depth image
(profiles with a depth camera). About 50 s a seed to render at 640x480 a lane, 5 s to map.
"""

from __future__ import annotations

import argparse
import dataclasses
import pickle
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from floorsight.eval.detection import evaluate
from floorsight.io.msgconv import compressed_fields, compressed_to_bgr
from floorsight.pipeline.garbage import GarbagePipeline, PosedFrame
from floorsight.robots import robot_profile
from floorsight.sim.patrol import aisle_waypoints, camera_waypoints, patrol_frames
from floorsight.sim.simulator import Simulator
from floorsight.sim.world import load_world
from floorsight.sim.world_map import occupancy_from_world


def seeds_arg(text: str) -> list[int]:
    """``0-11`` or ``0,3,5``."""
    if "-" in text:
        a, b = (int(v) for v in text.split("-"))
        return list(range(a, b + 1))
    return [int(v) for v in text.split(",")]


def patrol(seed: int, profile: str, size: tuple[int, int], rate: float, route: str,
           cache: Path | None) -> dict:
    """The seed's posed frames, garbage truth and occupancy grid (rendered, or cached)."""
    tag = "" if route == "centre" else f"_{route}"
    path = None if cache is None else \
        cache / f"{profile}_{size[0]}x{size[1]}_{rate:g}Hz{tag}_{seed}.pkl"
    if path is not None and path.exists():
        return pickle.loads(path.read_bytes())
    world = load_world("supermarket_aisle")
    with Simulator(world, robot_profile(profile, size), seed=seed, garbage_seed=seed) as sim:
        waypoints = camera_waypoints(sim) if route == "camera" else aisle_waypoints(sim.world)
        frames = list(patrol_frames(sim, waypoints, rate=rate, max_seconds=300.0))
        truth = np.array([o.position[:2] for o in sim.scene.objects
                          if o.category == "garbage"])
        data = {"frames": frames, "truth": truth, "grid": occupancy_from_world(sim.world)}
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(pickle.dumps(data))
    return data


def jpeg(posed: PosedFrame) -> PosedFrame:
    """The frame through JPEG at quality 90, encoded as sim_bridge publishes it and decoded
    as the detectors read it."""
    msg = SimpleNamespace(**compressed_fields(posed.frame.bgr))
    frame = dataclasses.replace(posed.frame, bgr=compressed_to_bgr(msg))
    return PosedFrame(frame, posed.T_map_base, posed.T_base_cam)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=seeds_arg, default=seeds_arg("0-11"))
    ap.add_argument("--profile", default="waffle_pi")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--rate", type=float, default=15.0, help="camera frames a second")
    ap.add_argument("--route", choices=("camera", "centre"), default="camera",
                    help="the camera's coverage patrol, or down the middle")
    ap.add_argument("--drop", type=int, default=0, help="leave out every N-th frame")
    ap.add_argument("--jpeg", action="store_true")
    ap.add_argument("--depth", action="store_true")
    ap.add_argument("--cache", type=Path)
    ap.add_argument("--pipeline", default="floor", help="floor, thesis or learned")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    print("| seed | recall | precision | mean error cm | items |\n|---|---|---|---|---|")
    rows = []
    for seed in args.seeds:
        data = patrol(seed, args.profile, size, args.rate, args.route,
                      args.cache)  # type: ignore[arg-type]
        gp = GarbagePipeline(args.pipeline, grid=data["grid"], use_depth=args.depth)
        for i, posed in enumerate(data["frames"]):
            if args.drop and i % args.drop == args.drop - 1:
                continue
            gp.process(jpeg(posed) if args.jpeg else posed)
        m = evaluate(gp.positions(), data["truth"])
        rows.append((m.recall, m.precision, m.mean_error_m or 0.0))
        print(f"| {seed} | {m.recall:.2f} | {m.precision:.2f} | "
              f"{100 * (m.mean_error_m or 0):.1f} | {len(gp.positions())} |", flush=True)
    r, p, e = np.mean(rows, axis=0)
    print(f"| mean of {len(rows)} | {r:.3f} | {p:.3f} | {100 * e:.1f} | |")


if __name__ == "__main__":
    main()
