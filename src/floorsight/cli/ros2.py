"""``floorsight ros2 NODE [--ros-args -p name:=value -r from:=to]``, ``floorsight ros2
topics`` and ``floorsight ros2 echo TOPIC``: ROS 2 (Jazzy) over DDS or Zenoh, no rclpy."""

from __future__ import annotations

import typer

from floorsight.errors import InvalidParameterError

NODE_NAMES = ("sim_bridge", "line_follower", "colour_search", "garbage_detector")
TOOLS = ("topics", "echo", "router", "play")


def ros2(
    ctx: typer.Context,
    what: str = typer.Argument("--help", help=f"A node ({', '.join(NODE_NAMES)}), or "
                               "'topics', 'echo TOPIC', 'play BAG', 'router' (a Zenoh router)."),
    middleware: str = typer.Option(None, "--middleware", help="dds or zenoh (default: "
                                   "from RMW_IMPLEMENTATION, else dds)."),
    domain_id: int = typer.Option(None, "--domain-id", help="ROS domain id (default: "
                                  "ROS_DOMAIN_ID, else 0)."),
    network: str = typer.Option("localhost", "--network", help="localhost (127.0.0.1 "
                                "only, no multicast) or subnet (the robot's LAN)."),
    zenoh_connect: str = typer.Option(None, "--zenoh-connect", help="Zenoh router "
                                      "endpoint (default tcp/127.0.0.1:7447)."),
    count: int = typer.Option(0, "--count", help="echo: stop after N messages."),
    once: bool = typer.Option(False, "--once", help="echo: one message."),
    wait: float = typer.Option(2.0, "--wait", help="topics/echo: seconds of discovery."),
    timeout: float = typer.Option(None, "--timeout", help="echo: give up after S s."),
    rate: float = typer.Option(1.0, "--rate", help="play: speed (1: as recorded)."),
    clock: bool = typer.Option(False, "--clock", help="play: publish the bag's time on "
                               "/clock."),
    listen: str = typer.Option("tcp/127.0.0.1:7447", "--listen",
                               help="router: the endpoint to listen on."),
) -> None:
    """Run a ROS 2 node, or list / echo ROS 2 topics (DDS or Zenoh; see docs/ros2.md)."""
    if what in ("--help", "-h"):
        typer.echo(ctx.get_help())
        typer.echo("\nnodes: " + ", ".join(NODE_NAMES)
                   + "; 'garbage_detector --help' lists its parameters (docs/ros2.md: all)")
        return
    if what == "garbage_detector" and ("--help" in ctx.args or "-h" in ctx.args):
        from floorsight.ros1.catalogue import node_help

        typer.echo(node_help(what, ros2=True))
        return
    if what not in NODE_NAMES + TOOLS:
        raise InvalidParameterError(f"ros2 {what!r} is not known; allowed: "
                                    f"{', '.join(NODE_NAMES + TOOLS)}")
    _require_wire_libraries()
    if what in NODE_NAMES:
        from floorsight.ros2.nodes import run_node

        run_node(what, list(ctx.args), middleware=middleware, zenoh_connect=zenoh_connect,
                 domain_id=domain_id, network=network)
        return
    if what == "router":
        _router(listen, network)
        return
    from floorsight.ros2 import tools
    from floorsight.ros2.transport import open_transport

    if what == "play" and len(ctx.args) != 1:
        raise InvalidParameterError("ros2 play needs one BAG (a ROS 2 .db3 or .mcap bag)")
    if what == "play" and not 0.01 <= rate <= 100:
        raise InvalidParameterError(f"--rate {rate}: allowed 0.01-100")
    if what == "echo" and len(ctx.args) != 1:
        raise InvalidParameterError("ros2 echo needs one TOPIC, e.g. ros2 echo /odom")
    t = open_transport(middleware, node_name="floorsight_cli", zenoh_connect=zenoh_connect,
                       domain_id=domain_id, network=network)
    try:
        if what == "topics":
            for topic, types in tools.list_topics(t, wait):
                typer.echo(f"{topic} [{', '.join(types)}]")
            return
        if what == "play":
            sent = tools.play(t, ctx.args[0], rate=rate, clock=clock)
            typer.echo(f"played {sent} messages of {ctx.args[0]}")
            return
        tools.echo(t, ctx.args[0], typer.echo, count=1 if once else count, wait_s=wait,
                   timeout=timeout)
    finally:
        t.close()


def _router(listen: str, network: str) -> None:
    """Run a Zenoh router until SIGINT/SIGTERM (rmw_zenoh's ``rmw_zenohd`` stand-in)."""
    import signal
    import threading

    from floorsight.ros2.transport_zenoh import open_router

    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    session = open_router(listen, network)
    typer.echo(f"zenoh router listening on {listen}")
    try:
        stop.wait()
    finally:
        session.close()


def _require_wire_libraries() -> None:
    """One clear line, not a traceback, when the ``ros2`` extra is not installed."""
    import importlib.util

    missing = [m for m, pkg in (("cyclonedds", "cyclonedds"), ("zenoh", "eclipse-zenoh"))
               if importlib.util.find_spec(m) is None]
    if missing:
        raise InvalidParameterError(
            f"floorsight ros2 needs {' and '.join(missing)}: pip install 'floorsight[ros2]'")
