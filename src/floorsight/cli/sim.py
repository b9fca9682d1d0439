"""``floorsight sim …``: look at and drive the embedded simulator."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from floorsight.atomic import write_json_atomic, write_text_atomic
from floorsight.cli.common import (
    MAX_RATE_HZ,
    MAX_SIM_SECONDS,
    check_seed,
    console,
    finite,
    out_dir,
    out_file,
    rich_console,
    whole,
)
from floorsight.errors import InvalidParameterError, brief
from floorsight.io.images import write_depth_png, write_image
from floorsight.robots import robot_profile
from floorsight.vision.crop import parse_size

if TYPE_CHECKING:
    from floorsight.sim.simulator import Simulator

app = typer.Typer(rich_markup_mode=None, help="The embedded MuJoCo simulator (a Gazebo stand-in).",
                  no_args_is_help=True)


def _sim(world: str, profile: str, size: str | None, x: float | None, y: float | None,
         yaw: float | None, seed: int) -> Simulator:
    from floorsight.sim.simulator import Simulator
    from floorsight.sim.world import load_world

    for name, value in (("--x", x), ("--y", y), ("--yaw", yaw)):
        if value is not None:
            finite(name, value, -1e4, 1e4)
    seed = check_seed(seed)
    w = load_world(world).with_spawn(x, y, yaw)
    prof = robot_profile(profile, parse_size(size) if size else None)
    console.print(f"camera {prof.camera.width}x{prof.camera.height} ({profile}"
                  + (", from --size)" if size else "'s own; --size WxH to change)"))
    return Simulator(w, prof, seed=seed)


@app.command("worlds")
def worlds() -> None:
    """List the shipped worlds."""
    from floorsight.sim.world import load_world, world_names

    for name in world_names():
        w = load_world(name)
        console.print(f"[bold]{name}[/bold]  {w.description.strip()}")


@app.command("snapshot")
def snapshot(
    world: str = typer.Argument(..., help="Shipped world name or world YAML file."),
    x: float | None = typer.Option(None, help="Robot x (m); default: the world's spawn."),
    y: float | None = typer.Option(None, help="Robot y (m)."),
    yaw: float | None = typer.Option(None, help="Robot heading (rad)."),
    profile: str = typer.Option("waffle", help="Robot profile: waffle or d435_floor."),
    size: str | None = typer.Option(None, help="Camera size WxH (default: the profile's)."),
    seed: int = typer.Option(0, help="Noise seed."),
    out: Path = typer.Option(Path("out/snapshot.png"), readable=False,
                             help="Colour image to write."),
    depth: Path | None = typer.Option(None, help="Also write depth as 16-bit mm PNG here."),
) -> None:
    """Save what the robot's camera sees, as an image viewer's 'save' would."""
    out_file(out)
    if depth is not None:
        out_file(depth, "--depth")
    with _sim(world, profile, size, x, y, yaw, seed) as sim:
        frame = sim.sense(scan=False).frame
        assert frame is not None
        write_image(out, frame.bgr)
        if depth is not None and frame.depth is not None:
            write_depth_png(depth, frame.depth)
    console.print(f"wrote {out}" + (f" and {depth}" if depth else ""))


def _parse_cmd(text: str) -> tuple[float, float]:
    try:
        v, w = (float(p) for p in text.split(","))
    except ValueError as err:
        raise InvalidParameterError(
            f"--cmd {brief(text)}: expected LINEAR,ANGULAR in m/s and rad/s, e.g. 0.1,0.3"
        ) from err
    return finite("--cmd LINEAR", v, -10.0, 10.0), finite("--cmd ANGULAR", w, -20.0, 20.0)


@app.command("drive")
def drive(
    world: str = typer.Argument(..., help="Shipped world name or world YAML file."),
    cmd: str = typer.Option("0.1,0.0", help="Velocity command LINEAR,ANGULAR (m/s, rad/s)."),
    seconds: float = typer.Option(5.0, help="Simulated seconds to drive."),
    rate: float = typer.Option(15.0, help="Camera rate in Hz."),
    x: float | None = typer.Option(None, help="Start x (m)."),
    y: float | None = typer.Option(None, help="Start y (m)."),
    yaw: float | None = typer.Option(None, help="Start heading (rad)."),
    profile: str = typer.Option("waffle", help="Robot profile: waffle or d435_floor."),
    size: str | None = typer.Option(None, help="Camera size WxH (default: the profile's)."),
    seed: int = typer.Option(0, help="Noise seed."),
    out: Path = typer.Option(Path("out/drive"), readable=False,
                             help="Output folder."),
    view: bool = typer.Option(False, "--view", help="Watch the drive in the simulator "
                                                    "window (needs a display)."),
) -> None:
    """Drive with a constant command; write frames, a video, the trajectory, ground truth
    and the world's map."""
    from rich.progress import Progress

    from floorsight.sim.viewer import RunWatcher, require_display

    if view:
        require_display()

    from floorsight.io.maps import save_map_server
    from floorsight.io.video import FrameWriter
    from floorsight.sim.world_map import occupancy_from_world

    v, w = _parse_cmd(cmd)
    seconds = finite("--seconds", seconds, lo=0, lo_open=True, hi=MAX_SIM_SECONDS)
    rate = finite("--rate", rate, lo=0, lo_open=True, hi=MAX_RATE_HZ)
    out_dir(out)
    n = max(1, math.ceil(seconds * rate))
    trajectory = []
    with _sim(world, profile, size, x, y, yaw, seed) as sim, \
            FrameWriter(out, fps=rate) as frames, Progress(console=rich_console()) as progress:
        task = progress.add_task("simulating", total=n)
        watcher = RunWatcher(sim, view)
        for _ in range(n):
            step = sim.step((v, w), 1.0 / rate)
            watcher.on_step(step)
            assert step.frame is not None
            frames.add(step.frame.bgr)
            p, o = step.truth.pose, step.odom.pose
            trajectory.append({
                "stamp_ns": step.stamp_ns, "x": p.x, "y": p.y, "yaw": p.yaw,
                "odom_x": o.x, "odom_y": o.y, "odom_yaw": o.yaw,
                "collided": step.truth.collided,
            })
            progress.advance(task)
        watcher.close()
        objects = [o.to_dict() for o in sim.scene.objects]
        world_spec = sim.world
    write_json_atomic(out / "trajectory.json", trajectory)
    write_json_atomic(out / "ground_truth.json", {"world": world_spec.name, "objects": objects})
    save_map_server(occupancy_from_world(world_spec), out / "map.yaml")
    end = trajectory[-1]
    console.print(f"{n} frames in {out}/ (frames/, video.mp4, trajectory.json, "
                  f"ground_truth.json, map.yaml)")
    console.print(f"end pose x={end['x']:.2f} y={end['y']:.2f} yaw={end['yaw']:.2f}")


@app.command("view")
def view(
    world: str = typer.Argument(..., help="Shipped world name or world YAML file."),
    rate: float = typer.Option(15.0, help="Steps (and camera frames) per second."),
    seconds: float = typer.Option(0.0, help="Close after this many simulated seconds "
                                            "(0: when the window is closed)."),
    x: float | None = typer.Option(None, help="Start x (m)."),
    y: float | None = typer.Option(None, help="Start y (m)."),
    yaw: float | None = typer.Option(None, help="Start heading (rad)."),
    profile: str = typer.Option("waffle", help="Robot profile: waffle or d435_floor."),
    size: str | None = typer.Option("424x240", help="Camera size WxH."),
    seed: int = typer.Option(0, help="Noise seed."),
    pose_log: Path | None = typer.Option(None, help="Append one JSON line per step: stamp, "
                                                    "pose, command."),
) -> None:
    """Open the simulator window and drive the robot with the keyboard, like
    turtlebot3_teleop: Up/W and Down/X step the speed by 0.01 m/s, Left/A and Right/D the
    turn rate by 0.1 rad/s, Space/S stops. The camera image is in the lower-left corner."""
    import json
    import time

    from floorsight.sim.viewer import SimViewer, Teleop

    if rate <= 0 or seconds < 0:
        raise InvalidParameterError("--rate must be > 0 and --seconds >= 0")
    log = pose_log.open("a") if pose_log is not None else None
    with _sim(world, profile, size, x, y, yaw, seed) as sim:
        teleop = Teleop(sim.robot.max_linear, sim.robot.max_angular)
        with SimViewer(sim, teleop) as viewer:
            console.print("sim view: Up/W Down/X Left/A Right/D step the speed, Space/S "
                          "stops; close the window to quit")
            dt = 1.0 / rate
            next_t = time.monotonic()
            step = sim.sense(scan=False)
            while viewer.running and (seconds == 0 or sim.time_s < seconds):
                v, w = teleop.command()
                step = sim.step((v, w), dt, scan=False)
                p = step.truth.pose
                viewer.update(None if step.frame is None else step.frame.bgr,
                              f"linear {v:+.2f} m/s  angular {w:+.2f} rad/s\n"
                              f"x {p.x:+.2f}  y {p.y:+.2f}  yaw {p.yaw:+.2f}")
                if log is not None:
                    log.write(json.dumps({"stamp_ns": step.stamp_ns, "x": p.x, "y": p.y,
                                          "yaw": p.yaw, "linear": v, "angular": w,
                                          "keys": teleop.presses}) + "\n")
                    log.flush()
                next_t += dt                     # real time: one step per 1/rate s
                time.sleep(max(0.0, next_t - time.monotonic()))
            p = sim.pose
    if log is not None:
        log.close()
    console.print(f"end pose x={p.x:.2f} y={p.y:.2f} yaw={p.yaw:.2f}")


@app.command("board-images")
def board_images(
    count: int = typer.Option(15, help="How many views."),
    profile: str = typer.Option("waffle", help="Robot profile whose camera takes them."),
    size: str = typer.Option("848x480", help="Camera size WxH."),
    board: str = typer.Option("9x6", help="Inner corners COLSxROWS."),
    square: float = typer.Option(0.025, help="Square size (m)."),
    seed: int = typer.Option(0, help="Seed of the board poses."),
    out: Path = typer.Option(Path("out/board_images"), readable=False,
                             help="Folder for the images."),
) -> None:
    """Render checkerboard views through a known camera, to try `calibrate intrinsics`."""
    from floorsight.calibration.intrinsics import parse_board
    from floorsight.io.camera_info import save_camera_info
    from floorsight.sim.calibration_views import board_views

    count = whole("--count", count, 1, 1000)
    square = finite("--square", square, lo=0, lo_open=True, hi=10.0)
    seed = check_seed(seed)
    out_dir(out)
    cols, rows = parse_board(board)
    views = board_views(count, robot_profile(profile, parse_size(size)), seed, cols, rows,
                        square)
    for v in views:
        write_image(out / f"{v.name}.png", v.image)
    save_camera_info(out / "true_camera.yaml", views[0].camera, profile)
    console.print(f"wrote {count} images and the true camera model (true_camera.yaml) "
                  f"into {out}/")


@app.command("laser-board-views")
def laser_board_views_cmd(
    count: int = typer.Option(12, help="How many board poses (the first is upright)."),
    size: str = typer.Option("848x480", help="Camera size WxH."),
    noise: bool = typer.Option(True, help="Laser range noise."),
    seed: int = typer.Option(0, help="Seed of the poses."),
    out: Path = typer.Option(Path("out/laser_board"), readable=False,
                             help="Output folder."),
) -> None:
    """Render board views with laser scans (IMAGE + SCAN.json pairs) and the true
    camera -> laser transform, to try `calibrate camera-laser`."""
    import numpy as np

    from floorsight.calibration.extrinsics import scan_to_dict, static_transform_args
    from floorsight.io.camera_info import save_camera_info
    from floorsight.sim.calibration_views import laser_board_views, true_laser_camera

    count = whole("--count", count, 1, 1000)
    seed = check_seed(seed)
    out_dir(out)
    prof = robot_profile("waffle", parse_size(size))
    rng = np.random.default_rng(seed)
    poses = [(0.5, -0.03, 0.0, 0.0, 0.0)] + [
        (rng.uniform(0.4, 0.75), rng.uniform(-0.15, 0.1), rng.uniform(-0.5, 0.5),
         rng.uniform(-0.45, 0.45), rng.uniform(-0.09, -0.01)) for _ in range(count - 1)]
    views = laser_board_views(poses, prof, seed=seed, noise=noise)
    for i, v in enumerate(views):
        write_image(out / f"view_{i:02d}.png", v.image)
        write_json_atomic(out / f"view_{i:02d}.json", scan_to_dict(v.scan))
    save_camera_info(out / "camera.yaml", prof.camera.info(), "waffle")
    truth = static_transform_args(true_laser_camera(prof), "base_scan",
                                  "camera_rgb_optical_frame")
    write_text_atomic(out / "true_transform.txt", truth + "\n")
    console.print(f"wrote {count} views (view_NN.png + view_NN.json) and camera.yaml into "
                  f"{out}/; view_00 is upright with its first corner on the laser plane")
    console.print(f"true: {truth}")


@app.command("record")
def record(
    world: str = typer.Argument(..., help="Shipped world name or world YAML file."),
    seconds: float = typer.Option(10.0, help="Simulated seconds to record."),
    out: Path = typer.Option(..., readable=False,
                             help="Bag to write: NAME.bag (ros1), or a folder (ros2)."),
    fmt: str = typer.Option("ros1", "--format", help="ros1, ros2 (.db3) or mcap."),
    cmd: str | None = typer.Option(None, help="Constant LINEAR,ANGULAR instead of a patrol."),
    rate: float = typer.Option(15.0, help="Camera rate in Hz."),
    profile: str = typer.Option("d435_floor", help="Robot profile."),
    size: str = typer.Option("424x240", help="Camera size WxH."),
    seed: int = typer.Option(0, help="Seed of the world and the noise."),
    driver: str = typer.Option("sim", help="Stamp and link the camera as a real driver "
                               "does: sim, noetic_cv_camera (frame 'camera', JPEG, the "
                               "URDF chain, no depth) or jazzy_gazebo (body frame, no "
                               "depth)."),
) -> None:
    """Record a simulator run as a bag with the TurtleBot3 topic names and the world's map on
    /map (and the ground truth beside it as OUT.truth.json)."""
    from rich.progress import Progress

    from floorsight.control.waypoints import WaypointFollower
    from floorsight.io.bags import FORMATS, SimBagWriter
    from floorsight.io.drivers import driver_style
    from floorsight.sim.patrol import camera_waypoints
    from floorsight.sim.simulator import Simulator
    from floorsight.sim.world import load_world
    from floorsight.sim.world_map import occupancy_from_world

    if fmt not in FORMATS:
        raise InvalidParameterError(f"--format {fmt!r}: allowed {', '.join(FORMATS)}")
    seconds = finite("--seconds", seconds, lo=0, lo_open=True, hi=MAX_SIM_SECONDS)
    rate = finite("--rate", rate, lo=0, lo_open=True, hi=MAX_RATE_HZ)
    seed = check_seed(seed)
    out_file(out)
    driver_style(driver)
    sim = Simulator(load_world(world), robot_profile(profile, parse_size(size)), seed=seed,
                    garbage_seed=seed)
    follower = None if cmd is not None else WaypointFollower(camera_waypoints(sim))
    v_w = _parse_cmd(cmd) if cmd is not None else (0.0, 0.0)
    n = max(1, math.ceil(seconds * rate))
    with sim, SimBagWriter(out, fmt, sim.camera_info, sim.T_base_camera,
                           sim.robot.laser_xyz, driver=driver) as bag, \
            Progress(console=rich_console()) as progress:
        task = progress.add_task("recording", total=n)
        # the world's map, as map_server would publish it (process drops detections in it)
        bag.write_map(occupancy_from_world(sim.world), sim.stamp_ns)
        for _ in range(n):
            c = follower.command(sim.pose) if follower is not None else v_w
            step = sim.step(c, 1.0 / rate)
            bag.write_step(step.frame, step.odom, step.scan, step.truth.pose)
            progress.advance(task)
        objects = [o.to_dict() for o in sim.scene.objects]
        name = sim.world.name
    truth = out.with_name(out.name + ".truth.json")
    write_json_atomic(truth, {"world": name, "objects": objects})
    console.print(f"wrote {out} ({fmt}, {n} frames) and {truth}")


@app.command("map")
def export_map(
    world: str = typer.Argument(..., help="Shipped world name or world YAML file."),
    resolution: float = typer.Option(0.05, help="Metres per cell."),
    out: Path = typer.Option(Path("out/map.yaml"), readable=False,
                             help="map_server YAML to write."),
) -> None:
    """Export the world's occupancy grid as a ROS map_server map (YAML + PGM)."""
    from floorsight.io.maps import save_map_server
    from floorsight.sim.world import load_world
    from floorsight.sim.world_map import occupancy_from_world

    resolution = finite("--resolution", resolution, lo=0.001, hi=10.0)
    out_file(out)
    y, pgm = save_map_server(occupancy_from_world(load_world(world), resolution), out)
    console.print(f"wrote {y} and {pgm}")


