"""Garbage pipeline speed, single thread: ms per frame for segmentation (thesis vs floor vs
learned) and for the whole floor step (segmentation + localisation + fusion into the map),
at four camera sizes, each as a ratio to the thesis segmentation in the same run. The
learned pipeline runs its network in onnxruntime on one thread (input long side 416, so its
cost hardly grows past 848x480; the target is <= 10 ms at 424x240).

Targets (performance issue): step ratio <= 2 at 424x240, <= 1 at 848x480, <= 0.7 at
1280x720, <= 0.5 at 1920x1080.

Run: .venv/bin/python benchmarks/garbage.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import cv2

from floorsight.geometry.transform import Transform
from floorsight.pipeline import GarbagePipeline, PosedFrame
from floorsight.robots import robot_profile
from floorsight.sim.simulator import Simulator
from floorsight.types import Frame, Pose2D
from floorsight.vision.garbage import segment_floor, segment_thesis
from floorsight.vision.learned import LearnedParams, segment_learned

SIZES = ((424, 240), (848, 480), (1280, 720), (1920, 1080))
TARGETS = (2.0, 1.0, 0.7, 0.5)


def frames_at(size: tuple[int, int], n: int) -> tuple[list[Frame], list[Pose2D], Transform]:
    """``n`` aisle frames along the patrol line at this camera size."""
    with Simulator("supermarket_aisle", robot_profile("d435_floor", size), seed=0) as sim:
        frames, poses = [], []
        for i in range(n):
            sim.set_pose(Pose2D(-4.6 + 0.9 * i, 0.0, 0.0))
            step = sim.sense(scan=False)
            assert step.frame is not None
            frames.append(step.frame)
            poses.append(sim.pose)
        return frames, poses, sim.T_base_camera


def per_frame_ms(fn: Callable[[int], object], frames: list, repeat: int) -> float:
    """ms per call of ``fn(i)`` over all frames: the fastest of ``repeat`` passes, after a
    warm-up (the fastest pass is the least disturbed by other work on shared cores)."""
    fn(0)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for i in range(len(frames)):
            fn(i)
        best = min(best, (time.perf_counter() - t0) / len(frames))
    return best * 1e3


def measure(size: tuple[int, int], n: int, repeat: int
            ) -> tuple[float, float, float, float]:
    """(thesis segmentation, floor segmentation, whole floor step, learned segmentation)
    ms per frame."""
    frames, poses, T_bc = frames_at(size, n)
    thesis = per_frame_ms(lambda i: segment_thesis(frames[i].bgr), frames, repeat)
    floor_seg = per_frame_ms(
        lambda i: segment_floor(frames[i].bgr, frames[i].camera_info, T_bc, frames[i].depth),
        frames, repeat)
    gp = GarbagePipeline("floor")      # the one path every source uses
    posed = [PosedFrame(f, Transform.from_pose2d(p), T_bc) for f, p in zip(frames, poses,
                                                                           strict=True)]
    step = per_frame_ms(lambda i: gp.process(posed[i]), frames, repeat)
    lp = LearnedParams(threads=1)
    learned = per_frame_ms(
        lambda i: segment_learned(frames[i].bgr, frames[i].camera_info, T_bc, frames[i].depth,
                                  lp), frames, repeat)
    return thesis, floor_seg, step, learned


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--frames", type=int, default=8)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    print(f"single thread (cv2.setNumThreads(1)), {args.frames} aisle frames, fastest of "
          f"{args.repeat} passes")
    print(f"{'size':>10} {'thesis ms':>10} {'floor seg ms':>13} {'floor step ms':>14} "
          f"{'learned ms':>11} {'seg ratio':>10} {'step ratio':>11} {'learned ratio':>14}")
    for size, target in zip(SIZES, TARGETS, strict=True):
        thesis, floor_seg, step, learned = measure(size, args.frames, args.repeat)
        print(f"{size[0]:>5}x{size[1]:<4} {thesis:10.2f} {floor_seg:13.2f} {step:14.2f} "
              f"{learned:11.2f} {floor_seg / thesis:10.2f} {step / thesis:11.2f} "
              f"{learned / thesis:14.2f}  (step target <= {target})")


if __name__ == "__main__":
    main()
