"""``floorsight ros2 topics`` and ``floorsight ros2 echo TOPIC``: what ``ros2 topic list
-t`` and ``ros2 topic echo`` show, for a laptop without ROS 2.

Example:
    >>> from floorsight.ros2 import wire
    >>> print(to_yaml(wire.make("geometry_msgs/msg/Vector3", x=1.0)))
    x: 1.0
    y: 0.0
    z: 0.0
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from floorsight.errors import FloorsightError
from floorsight.ros2 import wire
from floorsight.ros2.qos import QoS
from floorsight.ros2.transport import Endpoint, Transport

MAX_ARRAY = 16


def list_topics(transport: Transport, wait_s: float = 2.0) -> list[tuple[str, list[str]]]:
    """(topic, [types]) of everything published or subscribed in the graph."""
    seen: dict[str, set[str]] = {}
    for ep in transport.graph(wait_s):
        seen.setdefault(ep.topic, set()).add(ep.msgtype)
    return [(t, sorted(ts)) for t, ts in sorted(seen.items())]


def _is_msg(v: Any) -> bool:
    return hasattr(v, "__dataclass_fields__")


def _lines(msg: Any, indent: int) -> list[str]:
    pad = "  " * indent
    out: list[str] = []
    for name in msg.__dataclass_fields__:
        if name.startswith("__"):
            continue
        v = getattr(msg, name)
        if _is_msg(v):
            out.append(f"{pad}{name}:")
            out.extend(_lines(v, indent + 1))
        elif isinstance(v, list) and v and _is_msg(v[0]):
            out.append(f"{pad}{name}:")
            for it in v[:MAX_ARRAY]:
                sub = _lines(it, indent + 1)
                out.append(f"{pad}- " + (sub[0].strip() if sub else "{}"))
                out.extend(sub[1:])
            if len(v) > MAX_ARRAY:
                out.append(f"{pad}- '...' # {len(v)} items")
        elif isinstance(v, np.ndarray | list | tuple):
            more = f", '...'] # {len(v)} items" if len(v) > MAX_ARRAY else "]"
            out.append(f"{pad}{name}: [" + ", ".join(_scalar(x) for x in v[:MAX_ARRAY])
                       + more)
        else:
            out.append(f"{pad}{name}: {_scalar(v)}")
    return out


def _scalar(x: Any) -> str:
    if isinstance(x, str):
        return repr(x) if x == "" or ":" in x else x
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, bool):
        return str(x).lower()
    return str(x)


def to_yaml(msg: Any) -> str:
    """A message as ``ros2 topic echo`` prints it (long arrays cut to 16 items)."""
    return "\n".join(_lines(msg, 0))


def find_type(transport: Transport, topic: str, wait_s: float = 2.0) -> tuple[str, QoS]:
    """The message type of ``topic`` and the QoS to subscribe with (best effort if a
    publisher offers it, transient local when all publishers offer it).

    Args:
        transport: an open middleware session.
        topic: the absolute topic name.
        wait_s: seconds of discovery before giving up.

    Returns:
        (``pkg/msg/Name``, QoS).

    Raises:
        FloorsightError: nobody publishes the topic.
    """
    deadline = time.monotonic() + wait_s
    pubs: list[Endpoint] = []
    while not pubs:
        pubs = [e for e in transport.graph(min(0.5, wait_s)) if e.topic == topic
                and e.kind == "pub"]
        if time.monotonic() >= deadline:
            break
    if not pubs:
        raise FloorsightError(f"no publisher of {topic} seen in {wait_s:.0f} s "
                              "(check the middleware, ROS_DOMAIN_ID and --network)")
    offered = [e.qos for e in pubs if e.qos is not None]
    reliable = all(q.reliable for q in offered) if offered else False
    latched = all(q.transient_local for q in offered) if offered else False
    return pubs[0].msgtype, QoS(reliable=reliable, transient_local=latched, depth=10)


def echo(transport: Transport, topic: str, out: Callable[[str], None], *,
         count: int = 0, wait_s: float = 2.0, timeout: float | None = None) -> int:
    """Print messages of ``topic`` as ``ros2 topic echo`` does.

    Args:
        transport: an open middleware session.
        topic: the absolute topic name.
        out: where each message's text goes.
        count: stop after this many (0: forever).
        wait_s: seconds of discovery to find the topic's type.
        timeout: stop after this many seconds (None: never).

    Returns:
        How many messages were printed.
    """
    msgtype, qos = find_type(transport, topic, wait_s)
    got: list[bytes] = []
    cond = threading.Condition()

    def on_data(payload: bytes) -> None:
        with cond:
            got.append(payload)
            cond.notify()

    transport.subscribe(topic, msgtype, qos, on_data)
    printed = 0
    end = None if timeout is None else time.monotonic() + timeout
    while count <= 0 or printed < count:
        with cond:
            left = None if end is None else end - time.monotonic()
            if left is not None and left <= 0:
                break
            if not got:
                cond.wait(0.5 if left is None else min(left, 0.5))
            batch, got[:] = list(got), []
        for payload in batch:
            out(to_yaml(wire.deserialize(payload, msgtype)) + "\n---")
            printed += 1
            if count > 0 and printed >= count:
                break
    return printed


#: Topics a recorder keeps latched (published transient local, as their publishers did).
LATCHED_TOPICS = ("/tf_static", "/map")


def play(transport: Transport, bag: str, *, rate: float = 1.0, clock: bool = False,
         wait_s: float = 1.0, on_progress: Callable[[int, int], None] | None = None) -> int:
    """Publish a ROS 2 bag's messages (``.db3`` or ``.mcap``) as ``ros2 bag play`` does: the
    recorded CDR bytes as they are, at their recorded pace (``rate`` times), ``/tf_static``
    and ``/map`` transient local, and with ``clock`` the bag's time on ``/clock``.

    Args:
        transport: an open middleware session.
        bag: the bag folder or file.
        rate: playback speed (1: as recorded).
        clock: also publish ``/clock`` (rosgraph_msgs/msg/Clock) every message.
        wait_s: seconds of discovery before the first message, so subscribers are matched.
        on_progress: called with (messages sent, messages in the bag).

    Returns:
        How many messages were published.

    Raises:
        BagError: not a readable ROS 2 bag.
    """
    from floorsight.errors import BagError
    from floorsight.io.bags import open_bags
    from floorsight.ros2 import messages as msgs
    from floorsight.ros2 import qos as qos_mod

    reader = open_bags([bag])
    try:
        if not reader.is2:
            raise BagError(f"{bag}: a ROS 1 bag; ros2 play plays ROS 2 bags (.db3, .mcap); "
                           "use rosbag play for ROS 1")
        pubs = {c.topic: transport.publisher(c.topic, c.msgtype, qos_mod.LATCHED
                                             if c.topic in LATCHED_TOPICS else qos_mod.DEFAULT)
                for c in reader.connections}
        clock_pub = transport.publisher("/clock", "rosgraph_msgs/msg/Clock", qos_mod.DEFAULT) \
            if clock else None
        time.sleep(wait_s)
        total, sent = reader.message_count, 0
        start_bag, start_wall = None, time.monotonic()
        for conn, stamp, raw in reader.messages():
            start_bag = stamp if start_bag is None else start_bag
            ahead = (stamp - start_bag) / 1e9 / rate - (time.monotonic() - start_wall)
            if ahead > 0:
                time.sleep(ahead)
            if clock_pub is not None:
                clock_pub.write(wire.serialize(msgs.clock_msg(stamp), "rosgraph_msgs/msg/Clock"))
            pubs[conn.topic].write(bytes(raw), stamp)
            sent += 1
            if on_progress is not None:
                on_progress(sent, total)
        return sent
    finally:
        reader.close()
