"""``floorsight process`` speed: frames per second of the whole path (read + decode + the
garbage pipeline) against reading and decoding the same bag alone, for ROS 1, ROS 2 sqlite
and MCAP bags (raw images) and a ROS 1 bag of JPEG / compressedDepth images (decoded with
numpy and OpenCV's own decoders, no per-pixel Python); the speed-up of
``--workers 2`` over one process on four bags. Ratios in the same run.

Target (performance issue): the whole path at >= 0.8x the frames/s of read + decode.

Run: MUJOCO_GL=egl .venv/bin/python benchmarks/process.py [--seconds S]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cv2

from floorsight.io.bag_source import BagSource
from floorsight.io.bags import SimBagWriter, find_topics, open_bags, read_stream
from floorsight.robots import robot_profile
from floorsight.runs.batch import process_bags_in_parallel, process_one_bag
from floorsight.runs.garbage import run_garbage
from floorsight.sim.patrol import aisle_waypoints, patrol_frames
from floorsight.sim.simulator import Simulator


def record(folder: Path, seconds: float, size: tuple[int, int]) -> dict[str, Path]:
    """One aisle drive written as ROS 1, ROS 2 and MCAP bags at once, and as a ROS 1 bag of
    compressed images (JPEG colour, PNG compressedDepth)."""
    out = {"ros1": folder / "run.bag", "ros2": folder / "run_ros2", "mcap": folder / "run_mcap",
           "ros1 jpeg": folder / "run_jpeg.bag"}
    with Simulator("supermarket_aisle", robot_profile("d435_floor", size), seed=0) as sim:
        ws = {f: SimBagWriter(p, f.split()[0], sim.camera_info, sim.T_base_camera,
                              sim.robot.laser_xyz, compressed=f.endswith("jpeg"))
              for f, p in out.items()}

        def write(step: object) -> None:
            for w in ws.values():
                w.write_step(step.frame, step.odom, step.scan, step.truth.pose)  # type: ignore[attr-defined]

        for _ in patrol_frames(sim, aisle_waypoints(sim.world), max_seconds=seconds,
                               on_sim_step=write, scan=True):
            pass
        for w in ws.values():
            w.close()
    return out


def decode_only(bag: Path) -> tuple[int, float]:
    """(frames, seconds) to read and decode every colour/depth frame and /tf."""
    t0 = time.perf_counter()
    reader = open_bags([bag])
    try:
        n = sum(kind == "frame" for kind, _ in read_stream(reader, find_topics(reader)))
    finally:
        reader.close()
    return n, time.perf_counter() - t0


def whole_path(bag: Path) -> tuple[int, float]:
    """(frames, seconds) of the one path: BagSource -> run_garbage."""
    t0 = time.perf_counter()
    with BagSource([bag]) as source:
        run = run_garbage(source)
    return run.frames, time.perf_counter() - t0


def main() -> None:
    """Print the tables."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--size", default="424x240", help="camera WxH")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    with tempfile.TemporaryDirectory() as tmp:
        w, h = (int(v) for v in args.size.split("x"))
        bags = record(Path(tmp), args.seconds, (w, h))
        print(f"camera {w}x{h}, one thread")
        print(f"{'bag':>9} {'frames':>7} {'decode fps':>11} {'process fps':>12} {'ratio':>6}")
        for fmt, bag in bags.items():
            n, td = decode_only(bag)
            m, tp = whole_path(bag)
            print(f"{fmt:>9} {n:7d} {n / td:11.1f} {m / tp:12.1f} {(m / tp) / (n / td):6.2f}")
        copies = []
        for i in range(4):
            p = Path(tmp) / f"copy{i}.bag"
            p.write_bytes(bags["ros1"].read_bytes())
            copies.append(p)
        t0 = time.perf_counter()
        for i, p in enumerate(copies):
            process_one_bag(str(p), str(Path(tmp) / "seq" / str(i)), "floor", None,
                            __import__("floorsight").FrameNames())
        seq = time.perf_counter() - t0
        t0 = time.perf_counter()
        process_bags_in_parallel(copies, Path(tmp) / "par", 2)
        par = time.perf_counter() - t0
        print(f"4 bags: one process {seq:.1f} s, --workers 2 {par:.1f} s, "
              f"speed-up {seq / par:.2f}x")


if __name__ == "__main__":
    main()
