"""The Waffle Pi's RGB-only garbage map through real ROS 1, against the aisle's truth.

Per seed: Debian's roscore; a Waffle Pi-profile ``sim_bridge`` (the Raspberry Pi camera,
RGB only, JPEG on ``camera/rgb/image_raw/compressed``, the URDF's TF chain) driven down the
aisle by this script (the in-process patrol's route and speed, steered from ``map ->
base_footprint``); Debian's ``rosbag record`` of the compressed images, camera_info, /tf,
/tf_static and /map; the live ``garbage_detector`` on the compressed stream; then ``floorsight
process`` on the recorded bag. Prints recall, precision and mean error of both maps, and
how many frames each one used (the live detector drops frames when it falls behind; the
bag keeps them all).

Target (issue 11): recall and mean error within 10 % of the RGB-D targets (recall >= 0.81,
error <= 5.5 cm) in the aisle world.

Run: MUJOCO_GL=egl .venv/bin/python benchmarks/ros_rgb_only.py [--seeds 0,1,2]
     [--size 640x480] [--rtf 0.5] [--route camera|centre]

``--route camera`` (the default) drives the patrol planned for the Pi camera's floor reach
(two lanes, ``floorsight.sim.patrol.aisle_waypoints`` with ``floor_reach``: about 175 s a
seed at half real time); ``--route centre`` the single lane down the middle (about 90 s).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from floorsight.eval.detection import DetectionMetrics as Score
from floorsight.eval.detection import evaluate
from floorsight.mapping.coverage import floor_reach
from floorsight.robots import robot_profile
from floorsight.ros1 import ensure_rospy
from floorsight.sim.patrol import aisle_waypoints
from floorsight.sim.scene import build_scene
from floorsight.sim.world import load_world

# the ROS tests' process helpers (a roscore on a free port, nodes in their own groups)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.ros.conftest import Processes, free_port, wait_for

TOPICS = ["/camera/rgb/image_raw/compressed", "/camera/rgb/camera_info", "/tf", "/tf_static",
          "/map"]


def one_seed(seed: int, size: str, rtf: float, folder: Path, route: str = "camera"
             ) -> dict[str, object]:
    """Record and map one aisle patrol through ROS; the two maps' scores."""
    w, h = (int(v) for v in size.split("x"))
    world = load_world("supermarket_aisle")
    prof = robot_profile("waffle_pi", (w, h))
    truth = [o for o in build_scene(world, prof, seed).objects if o.category == "garbage"]
    reach = floor_reach(prof.camera.info(), prof.camera.T_base_optical()) \
        if route == "camera" else None
    waypoints = aisle_waypoints(world, reach=reach)
    true_xy = np.array([o.position[:2] for o in truth])
    (folder / "truth.json").write_text(json.dumps(
        {"world": world.name, "objects": [o.to_dict() for o in truth]}))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOSTNAME="127.0.0.1", ROS_HOME=str(folder), ROS_LOG_DIR=str(folder / "log"),
               MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
    procs = Processes(env, folder)
    bag = folder / "waffle_pi.bag"
    t0 = time.monotonic()
    try:
        procs.start("roscore", "roscore", "-p", str(port))
        import rosgraph

        wait_for(lambda: rosgraph.is_master_online(env["ROS_MASTER_URI"]), 30, "roscore")
        rosgraph.Master("/bench").setParam("/use_sim_time", True)
        procs.node("sim_bridge", "_world:=supermarket_aisle", "_profile:=waffle_pi",
                   f"_size:={size}", "_camera_rate:=15", f"_seed:={seed}",
                   f"_garbage_seed:={seed}", f"_real_time_factor:={rtf}")
        detector = procs.node("garbage_detector", "_transport:=compressed")
        recorder = procs.start("rosbag", "rosbag", "record", "-O", str(bag), *TOPICS)
        live, frames_live = drive_and_listen(waypoints, rtf)
        time.sleep(3.0 / max(rtf, 0.1))          # the detector's queue, the recorder's buffer
        procs.stop(recorder)
        wait_for(bag.exists, 60, "rosbag to finish the bag")
        procs.stop(detector)
    finally:
        procs.stop_all()
    wall = time.monotonic() - t0
    out = folder / "process"
    proc = subprocess.run([sys.executable, "-m", "floorsight.cli.main", "process", str(bag),
                           "--out", str(out), "--truth", str(folder / "truth.json")],
                          capture_output=True, text=True, timeout=1800, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"process failed: {proc.stderr[-2000:]}")
    items = json.loads((out / "garbage.json").read_text())["items"]
    offline = np.array([it["position"][:2] for it in items], float).reshape(-1, 2)
    metrics = json.loads((out / "metrics.json").read_text())
    return {"seed": seed, "live": evaluate(live, true_xy), "offline": evaluate(offline, true_xy),
            "frames_live": frames_live, "frames_bag": metrics["run"].get("frames"),
            "wall_s": wall}


def drive_and_listen(waypoints: list[tuple[float, float]], rtf: float
                     ) -> tuple[np.ndarray, int]:
    """Drive the aisle route on /cmd_vel from map -> base_footprint; the detector's last
    PoseArray and the frames it reports."""
    import rospy
    import tf2_ros
    from geometry_msgs.msg import PoseArray, Twist
    from std_msgs.msg import String

    from floorsight.control.waypoints import WaypointFollower
    from floorsight.types import Pose2D

    rospy.init_node("bench_driver", anonymous=True, disable_signals=True)
    latest: dict[str, object] = {}
    rospy.Subscriber("/garbage/poses", PoseArray, lambda m: latest.update(poses=m))
    rospy.Subscriber("/garbage_detector/diagnostics", String,
                     lambda m: latest.update(diag=json.loads(m.data)))
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    wait_for(lambda: buf.can_transform("map", "base_footprint", rospy.Time(0)), 120,
             "map -> base_footprint from the bridge")
    # the detector and the recorder subscribed before the robot moves
    import rosgraph

    def listeners() -> list[str]:
        _, subs, _ = rosgraph.Master("/bench").getSystemState()
        return [n for t, ns in subs if t == TOPICS[0] for n in ns]

    wait_for(lambda: any(n.startswith("/record") for n in listeners()) and
             "/garbage_detector" in listeners(), 120, "recorder and detector")
    follower = WaypointFollower(waypoints, speed=0.25)
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(waypoints))
    deadline = time.monotonic() + (length / 0.25 + 60.0) / max(rtf, 0.05)
    while not follower.done and time.monotonic() < deadline:
        t = buf.lookup_transform("map", "base_footprint", rospy.Time(0)).transform
        q = t.rotation
        yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        v, w_ = follower.command(Pose2D(t.translation.x, t.translation.y, yaw))
        tw = Twist()
        tw.linear.x, tw.angular.z = v, w_
        cmd.publish(tw)
        time.sleep(0.05)
    cmd.publish(Twist())
    time.sleep(2.0)
    poses = latest.get("poses")
    xy = np.array([(p.position.x, p.position.y) for p in poses.poses]  # type: ignore[union-attr]
                  ).reshape(-1, 2) if poses is not None else np.zeros((0, 2))
    diag = latest.get("diag") or {}
    return xy, int(diag.get("frames", -1))  # type: ignore[union-attr]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--rtf", type=float, default=0.5, help="simulated seconds per wall second")
    ap.add_argument("--route", choices=("camera", "centre"), default="camera",
                    help="the patrol planned for the camera's floor reach (two lanes for the "
                    "Waffle Pi), or down the middle")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--keep", help="with --child: keep the bag and logs in this folder")
    args = ap.parse_args()
    ensure_rospy()
    if args.child:
        # one seed per process: rospy joins one master, once
        if args.keep:
            Path(args.keep).mkdir(parents=True, exist_ok=True)
            r = one_seed(int(args.seeds), args.size, args.rtf, Path(args.keep), args.route)
        else:
            with tempfile.TemporaryDirectory(prefix="ros_rgb_only_") as tmp:
                r = one_seed(int(args.seeds), args.size, args.rtf, Path(tmp), args.route)
        print(json.dumps({k: (v.to_dict() if isinstance(v, Score) else v)
                          for k, v in r.items()}, default=float))
        return
    rows = []
    for seed in (int(s) for s in args.seeds.split(",")):
        proc = subprocess.run([sys.executable, __file__, "--child", "--seeds", str(seed),
                               "--size", args.size, "--rtf", str(args.rtf),
                               "--route", args.route],
                              capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            sys.exit(f"seed {seed} failed:\n{proc.stderr[-3000:]}")
        raw = json.loads(proc.stdout.strip().splitlines()[-1])
        r = {**raw, "live": Score(**raw["live"]), "offline": Score(**raw["offline"])}
        rows.append(r)
        print(f"seed {seed}: " + "  ".join(
            f"{k} R {m.recall:.2f} P {m.precision:.2f} err {100 * (m.mean_error_m or 0):.1f} cm"
            for k, m in (("live", r["live"]), ("bag", r["offline"])))
            + f"  frames live {r['frames_live']} bag {r['frames_bag']}  {r['wall_s']:.0f} s",
            flush=True)
    print("\n| seed | live recall | live precision | live error cm | bag recall | bag precision "
          "| bag error cm |\n|---|---|---|---|---|---|---|")
    for r in rows:
        lv, bg = r["live"], r["offline"]
        print(f"| {r['seed']} | {lv.recall:.2f} | {lv.precision:.2f} | "
              f"{100 * (lv.mean_error_m or 0):.1f} | {bg.recall:.2f} | {bg.precision:.2f} | "
              f"{100 * (bg.mean_error_m or 0):.1f} |")


if __name__ == "__main__":
    main()
