"""``floorsight run colour-search | line-follow``: the behaviours closed-loop in the simulator."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from floorsight.atomic import write_json_atomic
from floorsight.cli.common import MAX_SIM_SECONDS, console, finite, out_dir, rich_console
from floorsight.control.behaviours import ColourSearchConfig, LineFollowConfig
from floorsight.errors import InvalidParameterError, brief
from floorsight.robots import robot_profile
from floorsight.vision.crop import parse_size

if TYPE_CHECKING:       # the simulator and matplotlib load when a command runs
    from rich.progress import Progress

    from floorsight.robots import RobotProfile
    from floorsight.sim.runs import RunResult
    from floorsight.sim.simulator import SimStep

app = typer.Typer(rich_markup_mode=None, help="Run a behaviour closed-loop in the simulator.",
                  no_args_is_help=True)

PILLAR_MPL = {"blue": "tab:blue", "red": "tab:red", "green": "tab:green",
              "turquoise": "turquoise"}


def camera_profile(size: str | None, profile: str = "waffle") -> RobotProfile:
    """The robot profile at ``size`` (None: the profile's own camera, 1920x1080 for the
    Waffle as the course has it), and one line saying the size."""
    prof = robot_profile(profile, parse_size(size) if size else None)
    cam = prof.camera
    console.print(f"camera {cam.width}x{cam.height} ({profile}"
                  + (", from --size)" if size else
                     "'s own; --size 424x240 runs about 10x faster)"))
    return prof


def finish_phrase(past: float | None) -> str:
    """Where the robot stopped relative to the finish box's centre, in words.

    Example:
        >>> finish_phrase(-0.13), finish_phrase(0.05), finish_phrase(None)
        ('stopped 0.13 m short of the finish', 'stopped 0.05 m past the finish', '')
    """
    if past is None or math.isnan(past):
        return ""
    if abs(past) < 0.005:
        return "stopped on the finish"
    return f"stopped {abs(past):.2f} m {'short of' if past < 0 else 'past'} the finish"


def kp_from_px(kp_px: float, width: int) -> float:
    """The course's per-pixel gain as floorsight's per-width gain.

    The course computes ``y_error = cy - width / 2`` (pixels, measurement minus reference)
    and ``ang_vel = kp_px * y_error``; floorsight uses ``error = setpoint - cx / width``
    (a fraction of the width, reference minus measurement). So ``kp = -kp_px * width``: the
    course's negative kp is floorsight's positive one.

    Example:
        >>> kp_from_px(-0.01, 424)
        4.24
    """
    return -kp_px * width


def _progress() -> Progress:
    from rich.progress import BarColumn, Progress, TextColumn

    return Progress(TextColumn("[bold]{task.description}[/bold]"), BarColumn(),
                    TextColumn("{task.completed:.0f} sim s"), console=rich_console())


def _write(result: RunResult, folder: Path, marks: list, title: str, rate: float) -> None:
    """The behaviour run's files: trajectory and error plots, metrics, trajectory, frames,
    video and ``report.html``."""
    import numpy as np

    from floorsight.control.behaviours import CrossTrack
    from floorsight.io.video import FrameWriter
    from floorsight.sim.world_map import occupancy_from_world
    from floorsight.viz.report import write_report
    from floorsight.viz.runs_plot import plot_series, plot_trajectory

    grid = occupancy_from_world(result.world)
    plot_trajectory(folder / "trajectory.png", grid,
                    [(x, y, yaw) for _, x, y, yaw in result.trajectory],
                    result.world.track(), marks, title)
    write_json_atomic(folder / "metrics.json", result.metrics)
    write_json_atomic(folder / "trajectory.json",
               [{"stamp_ns": s, "x": x, "y": y, "yaw": yaw}
                for s, x, y, yaw in result.trajectory])
    if result.frames:
        with FrameWriter(folder, fps=rate / 5, png_every=10) as w:
            for f in result.frames:
                w.add(f)
    pictures = [("Trajectory", "trajectory.png")]
    track = result.world.track()
    t0 = result.trajectory[0][0] if result.trajectory else 0
    if track is not None and result.trajectory:
        ct = CrossTrack(np.asarray(track, float))
        plot_series(folder / "error.png", [(s - t0) / 1e9 for s, *_ in result.trajectory],
                    [100 * ct.distance(x, y) for _, x, y, _ in result.trajectory],
                    "distance to the line (cm)", "cross-track error")
        pictures.append(("Cross-track error", "error.png"))
    stops = result.metrics.get("stops")
    if isinstance(stops, list) and stops:
        plot_series(folder / "error.png", [float(s["time_s"]) for s in stops],
                    [float(s["centring_error_px"]) for s in stops],
                    "centring error (px)", "centring error at each stop", points=True)
        pictures.append(("Centring error at each stop", "error.png"))
    frames = sorted((folder / "frames").glob("*.png"))[:8]
    write_report(folder, title, json.loads((folder / "metrics.json").read_text()),
                 pictures=pictures,
                 frames=[(f"camera frame {p.stem}", f"frames/{p.name}") for p in frames],
                 facts=[("world", result.world.name),
                        ("steps", str(len(result.trajectory)))])


MCAP_OPT = typer.Option(None, "--mcap", help="Also write the run's Foxglove channels to "
                                              "this .mcap file.")
FOXGLOVE_OPT = typer.Option(None, "--foxglove", metavar="[HOST:]PORT",
                            help="Serve the run live to Foxglove (WebSocket, host 127.0.0.1 "
                                 "unless given).")
VIEW_OPT = typer.Option(False, "--view", help="Watch the run in the simulator window (needs "
                                              "a display).")


class _Live:
    """The live views of a behaviour run: a Foxglove sink (MCAP and/or server) fed with
    every simulator step."""

    def __init__(self, mcap: Path | None, foxglove: str | None, world: str,
                 robot: RobotProfile, view: bool = False) -> None:
        if view:                    # before anything starts: no display is one line
            from floorsight.sim.viewer import require_display

            require_display()
        from floorsight.runs.views import laser_mount, open_sink, server_url
        from floorsight.sim.simulator import BASE_FRAME, LASER_FRAME
        from floorsight.sim.world import load_world
        from floorsight.sim.world_map import occupancy_from_world

        self.mcap = mcap
        self.sink = open_sink(mcap, foxglove, BASE_FRAME,
                              [laser_mount(robot, BASE_FRAME, LASER_FRAME),
                               (BASE_FRAME, robot.camera.info().frame_id,
                                robot.camera.T_base_optical())])
        self.grid = occupancy_from_world(load_world(world)) if self.sink else None
        self.steps = 0
        if self.sink is not None and self.sink.port is not None:
            console.print(f"Foxglove: {server_url(foxglove or '', self.sink.port)}")

    @property
    def scan(self) -> bool:
        """Whether the run should simulate the laser (for the views)."""
        return self.sink is not None

    def on_sim_step(self, step: SimStep) -> None:
        """Log one simulator step."""
        if self.sink is None:
            return
        if self.steps % 50 == 0 and self.grid is not None:      # again for late viewers
            self.sink.log_grid(step.stamp_ns, self.grid)
        self.sink.log_step(step.stamp_ns, step.frame, step.truth.pose, step.scan)
        self.steps += 1

    def close(self) -> None:
        """Close the sinks; say what was written."""
        if self.sink is not None:
            self.sink.close()
            if self.mcap is not None:
                console.print(f"wrote {self.mcap} ({sum(self.sink.counts.values())} "
                              "messages)")


@app.command("colour-search")
def colour_search(
    world: str = typer.Option("coloured_pillars", help="World with coloured pillars."),
    colours: str = typer.Option("blue,turquoise,green,red", help="Colours to face."),
    size: str | None = typer.Option(
        None, help="Camera size WxH (default: the Waffle's 1920x1080)."),
    max_seconds: float = typer.Option(120.0, help="Simulated time limit."),
    wait: float = typer.Option(2.0, help="Seconds to wait in front of each pillar."),
    out: Path = typer.Option(Path("out/colour_search"), readable=False,
                             help="Output folder."),
    mcap: Path | None = MCAP_OPT,
    foxglove: str | None = FOXGLOVE_OPT,
    view: bool = VIEW_OPT,
) -> None:
    """Turn, face each coloured pillar in turn, stop, wait, go on until all were faced."""
    from floorsight.sim.runs import run_colour_search
    from floorsight.sim.world import load_world

    max_seconds = finite("--max-seconds", max_seconds, lo=0, lo_open=True, hi=MAX_SIM_SECONDS)
    wait = finite("--wait", wait, lo=0, hi=MAX_SIM_SECONDS)
    folder = out_dir(out)
    cfg = replace(ColourSearchConfig(), wait_s=wait)
    names = tuple(c.strip() for c in colours.split(",") if c.strip())
    prof = camera_profile(size)
    live = _Live(mcap, foxglove, world, prof, view)
    try:
        with _progress() as progress:
            task = progress.add_task("colour search", total=max_seconds)
            result = run_colour_search(world, names, prof, cfg, max_seconds=max_seconds,
                                       keep_every=5,
                                       on_step=lambda t, _: progress.update(task, completed=t),
                                       on_sim_step=live.on_sim_step, scan=live.scan,
                                       view=view)
    finally:
        live.close()
    w = load_world(world)
    marks = [(c.position[0], c.position[1], c.name, PILLAR_MPL.get(c.name, "grey"))
             for c in w.cylinders]
    _write(result, folder, marks, f"colour search: faced {result.metrics['faced']}", 15.0)
    m = result.metrics
    for s in m["stops"]:  # type: ignore[attr-defined]
        console.print(f"  {s['colour']:10s} at {s['time_s']:6.1f} s, centred within "
                      f"{s['centring_error_px']:.1f} px ({100 * s['centring_error_frac']:.1f} %)")
    console.print(f"faced {len(m['faced'])} of {len(names)} in {m['time_s']:.1f} s; "  # type: ignore[arg-type]
                  f"wrote {folder}/ (report.html, trajectory.png, error.png, metrics.json, "
                  "frames/, video.mp4)")


def _tracker(progress: Progress, name: str, total: float) -> Callable[[float, float], None]:
    """A progress callback for one task of ``progress``."""
    task = progress.add_task(name, total=total)

    def update(done: float, _: float) -> None:
        progress.update(task, completed=done)

    return update


def _parse_floats(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError as err:
        raise InvalidParameterError(f"{what} {brief(text)}: expected numbers A,B,C") from err
    if not 1 <= len(values) <= 50:
        raise InvalidParameterError(f"{what}: give 1 to 50 numbers")
    return [finite(what, v, -1e6, 1e6) for v in values]


@app.command("line-follow")
def line_follow(
    world: str = typer.Option("line_following", help="World with a track line."),
    spawn: str | None = typer.Option(
        None, help="'course': start beside the line with the line on the robot's LEFT, "
        "as the course has it (line_following, line_following_setup)."),
    x: float | None = typer.Option(None, help="Start x (m); default: the world's spawn."),
    y: float | None = typer.Option(None, help="Start y (m)."),
    yaw: float | None = typer.Option(None, help="Start heading (rad)."),
    kp: float = typer.Option(LineFollowConfig.kp, help="Proportional gain (per image width)."),
    kp_px: float | None = typer.Option(
        None, help="The course's per-pixel gain instead of --kp: kp = -kp_px * width "
        "(the course's kp is negative); P only unless --kd is given."),
    ki: float = typer.Option(LineFollowConfig.ki, help="Integral gain."),
    kd: float | None = typer.Option(
        None, help=f"Derivative gain (default {LineFollowConfig.kd:g}; 0 with --kp-px)."),
    linear: float = typer.Option(LineFollowConfig.linear, help="Forward speed (m/s)."),
    size: str | None = typer.Option(
        None, help="Camera size WxH (default: the Waffle's 1920x1080)."),
    max_seconds: float = typer.Option(300.0, help="Simulated time limit."),
    sweep_kp: str | None = typer.Option(None, help="Run once per kp, e.g. 0.5,1,2,4,8,16."),
    sweep_kp_px: str | None = typer.Option(
        None, help="Run once per per-pixel kp, e.g. -0.002,-0.01,-0.05."),
    out: Path = typer.Option(Path("out/line_follow"), readable=False,
                             help="Output folder."),
    mcap: Path | None = MCAP_OPT,
    foxglove: str | None = FOXGLOVE_OPT,
    view: bool = VIEW_OPT,
) -> None:
    """Follow the line with PID control to the finish; or sweep kp and plot the error."""
    from floorsight.sim.runs import COURSE_SPAWNS, run_line_follow
    from floorsight.sim.world import load_world
    from floorsight.viz.runs_plot import plot_sweep

    max_seconds = finite("--max-seconds", max_seconds, lo=0, lo_open=True, hi=MAX_SIM_SECONDS)
    kp, ki = (finite(n, v, -1e6, 1e6) for n, v in (("--kp", kp), ("--ki", ki)))
    if kd is not None:
        kd = finite("--kd", kd, -1e6, 1e6)
    if kp_px is not None:
        kp_px = finite("--kp-px", kp_px, -1e6, 1e6)
    linear = finite("--linear", linear)
    for name, value in (("--x", x), ("--y", y), ("--yaw", yaw)):
        if value is not None:
            finite(name, value, -1e4, 1e4)
    if spawn is not None:
        if spawn != "course":
            raise InvalidParameterError(f"--spawn {spawn!r}: allowed 'course'")
        if world not in COURSE_SPAWNS:
            raise InvalidParameterError(
                f"--spawn course: known for {', '.join(COURSE_SPAWNS)}, not {world!r}")
        cx, cy, cyaw = COURSE_SPAWNS[world]
        x, y, yaw = (cx if x is None else x), (cy if y is None else y), \
            (cyaw if yaw is None else yaw)
    folder = out_dir(out)
    prof = camera_profile(size)
    width = prof.camera.width
    per_px = kp_px is not None or sweep_kp_px is not None
    if kp_px is not None:
        kp = kp_from_px(kp_px, width)
    base = replace(LineFollowConfig(), kp=kp, ki=ki,
                   kd=(0.0 if per_px else LineFollowConfig.kd) if kd is None else kd,
                   linear=linear)
    if linear <= 0 or linear > prof.max_linear:
        raise InvalidParameterError(f"--linear {linear}: allowed (0, {prof.max_linear}] m/s")
    sweeping = sweep_kp is not None or sweep_kp_px is not None
    if not sweeping and (per_px or kp != LineFollowConfig.kp):
        console.print(f"kp = {base.kp:g} per image width = {-base.kp / width:g} rad/s per "
                      f"pixel (the course's units) at {width} px; kd = {base.kd:g}")
    if sweeping:
        pxs = _parse_floats(sweep_kp_px, "--sweep-kp-px") if sweep_kp_px else None
        kps = [kp_from_px(k, width) for k in pxs] if pxs else \
            _parse_floats(str(sweep_kp), "--sweep-kp")
        rows = []
        for i, k in enumerate(kps):
            label = f"kp_px={pxs[i]:g}" if pxs else f"kp={k:g}"
            with _progress() as progress:
                r = run_line_follow(world, (x, y, yaw), prof, replace(base, kp=k),
                                    max_seconds=max_seconds,
                                    on_step=_tracker(progress, label, max_seconds))
            r.metrics["kp_px"] = -k / width
            rows.append(r.metrics)
            console.print(f"  {label:<14} (kp={k:<7.4g}) finished={r.metrics['finished']!s:5} "
                          f"mean {100 * float(r.metrics['cross_track_mean_m']):.1f} cm, max "  # type: ignore[arg-type]
                          f"{100 * float(r.metrics['cross_track_max_m']):.1f} cm, steering "  # type: ignore[arg-type]
                          f"rms {float(r.metrics['steering_rms_rad_s']):.2f} rad/s, "  # type: ignore[arg-type]
                          f"{float(r.metrics['steering_reversals_per_s']):.2f} swings/s")  # type: ignore[arg-type]
        plot_sweep(folder / "sweep.png", kps, [float(m["cross_track_mean_m"]) for m in rows],  # type: ignore[arg-type]
                   [float(m["cross_track_max_m"]) for m in rows],  # type: ignore[arg-type]
                   [bool(m["finished"]) for m in rows])
        write_json_atomic(folder / "sweep.json", rows)
        console.print(f"wrote {folder}/sweep.png and sweep.json")
        return
    live = _Live(mcap, foxglove, world, prof, view)
    try:
        with _progress() as progress:
            task = progress.add_task("line follow", total=max_seconds)
            result = run_line_follow(world, (x, y, yaw), prof, base, max_seconds=max_seconds,
                                     keep_every=5,
                                     on_step=lambda t, _: progress.update(task, completed=t),
                                     on_sim_step=live.on_sim_step, scan=live.scan,
                                     view=view)
    finally:
        live.close()
    w = load_world(world)
    fin = w.finish()
    marks = [] if fin is None else [(fin.position[0], fin.position[1], "finish", "red")]
    m = result.metrics
    _write(result, folder, marks, f"line following: finished={m['finished']}", 15.0)
    mean, mx = float(m["cross_track_mean_m"]), float(m["cross_track_max_m"])  # type: ignore[arg-type]
    where = finish_phrase(m["stopped_past_finish_m"])  # type: ignore[arg-type]
    console.print(f"finished={m['finished']} in {m['time_s']:.1f} s; cross-track mean "
                  f"{100 * mean:.1f} cm, max {100 * mx:.1f} cm" + (f"; {where}" if where else ""))
    console.print(f"wrote {folder}/ (report.html, trajectory.png, error.png, metrics.json, "
                  "trajectory.json, frames/)")
