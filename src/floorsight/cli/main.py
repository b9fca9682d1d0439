"""Entry point of the ``floorsight`` command.

User mistakes (:class:`floorsight.errors.FloorsightError`) become one line on stderr and exit
status 2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import logging
import os
import sys
import warnings

import typer

from floorsight.cli import (
    calibrate,
    dataset,
    demo,
    detect,
    edges,
    evaluate,
    filter,
    info,
    lanes,
    morph,
    process,
    ros,
    ros2,
    run,
    sim,
    train,
    tune,
)
from floorsight.errors import FloorsightError, OutputError

app = typer.Typer(
    rich_markup_mode=None,
    help="Camera vision for ROS mobile robots: see, act, find garbage on the floor.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
def _version(value: bool) -> None:
    if value:
        from floorsight import __version__

        print(f"floorsight {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """Camera vision for ROS mobile robots: see, act, find garbage on the floor."""


app.command("info")(info.info)
app.command("filter")(filter.filter_image)
app.command("edges")(edges.edges)
app.command("morph")(morph.morph)
app.command("tune")(tune.tune)
app.command("demo")(demo.demo)
app.command("detect-garbage")(detect.detect_garbage)
app.command("process")(process.process)
app.command("evaluate")(evaluate.evaluate)
app.command("patrol-lanes")(lanes.patrol_lanes)
app.command("train")(train.train)
app.command("ros", context_settings={"allow_extra_args": True,
                                     "ignore_unknown_options": True,
                                     "help_option_names": []})(ros.ros)
app.command("ros2", context_settings={"allow_extra_args": True,
                                      "ignore_unknown_options": True,
                                      "help_option_names": []})(ros2.ros2)
app.add_typer(sim.app, name="sim")
app.add_typer(run.app, name="run")
app.add_typer(calibrate.app, name="calibrate")
app.add_typer(dataset.app, name="dataset")


#: Options that name a file or folder: an empty value would silently become "." (typer
#: turns "" into Path(".")), so it is refused before parsing.
PATH_OPTIONS = ("--out", "--presets", "--depth", "--camera-info", "--map", "--truth",
                "--model")


def reject_empty_paths(args: list[str]) -> None:
    """Raise :class:`OutputError` for ``--out ""`` (or ``--out=``) and the like.

    Example:
        >>> reject_empty_paths(["edges", "a.png", "--out", "x"])
        >>> try:
        ...     reject_empty_paths(["edges", "a.png", "--out", ""])
        ... except OutputError as err:
        ...     print(err)
        --out '': is empty; give a path
    """
    for i, arg in enumerate(args):
        name, eq, value = arg.partition("=")
        if name not in PATH_OPTIONS:
            continue
        given = value if eq else (args[i + 1] if i + 1 < len(args) else "x")
        if not given.strip():
            raise OutputError(f"{name} '': is empty; give a path")


def quiet_libraries() -> None:
    """Silence what libraries print on their own (OpenCV's ``[ WARN:0@…]`` lines, Python
    warnings): every failure floorsight can name is reported as its own one line. The
    user's own settings (``OPENCV_LOG_LEVEL``, ``-W`` / ``PYTHONWARNINGS``) win."""
    import cv2

    if "OPENCV_LOG_LEVEL" not in os.environ:
        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_FATAL)
    if not sys.warnoptions:
        warnings.simplefilter("ignore")


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; exit 2 with one readable line on a user error."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    quiet_libraries()
    try:
        try:
            reject_empty_paths(list(sys.argv[1:] if argv is None else argv))
            app(args=argv, prog_name="floorsight")
        except FloorsightError as err:
            print(f"floorsight: error: {err}", file=sys.stderr)
            sys.exit(2)
    except SystemExit as done:
        _exit_past_the_window(done)
        raise


def _exit_past_the_window(done: SystemExit) -> None:
    """After a run that opened MuJoCo's window, end the process now, with the run's exit
    code: the viewer's own teardown at interpreter shutdown can crash with SIGSEGV
    (:data:`floorsight.sim.viewer.WINDOW_OPENED`). Everything the run writes is written and
    closed by then; only stdio and logging are left to flush."""
    viewer = sys.modules.get("floorsight.sim.viewer")
    if viewer is None or not getattr(viewer, "WINDOW_OPENED", False):
        return
    code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    if isinstance(done.code, str):
        print(done.code, file=sys.stderr)
    sys.stdout.flush()
    sys.stderr.flush()
    logging.shutdown()
    os._exit(code)


if __name__ == "__main__":
    main()
