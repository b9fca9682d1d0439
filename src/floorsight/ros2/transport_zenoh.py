"""ROS 2 over Zenoh, as rmw_zenoh_cpp (Jazzy) puts it on the wire, with the
``eclipse-zenoh`` Python API.

- Data key expression: ``<domain>/<topic without leading slash>/<pkg::msg::dds_::Name_>/
  <RIHS01 hash>``; the payload is the message's plain ROS 2 CDR bytes.
- Each sample's attachment, as rmw_zenoh 0.2.4 and later (Jazzy's current releases) write
  and read it: the sequence number (int64), the source timestamp (int64 ns) and the GID
  (a 16-byte sequence), in that order, in zenoh-ext serialisation (:func:`attachment`,
  from rmw_zenoh's ``attachment_helpers.cpp``). :func:`parse_attachment` also reads the
  labelled layout (each value after its name) that floorsight wrote before.
- An entity's GID is rmw_zenoh's: the XXH3-128 hash of its liveliness key, low 64 bits
  then high 64 bits, little-endian (:func:`entity_gid`, from ``liveliness_utils.cpp``).
- Liveliness tokens ``@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<NN|MP|MS>/<enclave>/
  <namespace>/<node>[/<topic>/<type>/<hash>/<qos>]`` (slashes mangled to ``%``) so that the
  ROS 2 graph (``ros2 node list``, ``ros2 topic list``) sees the node and its topics.
- Transient-local topics use zenoh-ext's advanced publisher (a cache of ``depth``
  samples) and advanced subscriber (history from late-detected publishers), as rmw_zenoh.
- Session: peer mode, connecting to a router (``tcp/127.0.0.1:7447`` by default, like
  rmw_zenoh), listening on ``tcp/127.0.0.1:0`` and with multicast scouting off for
  ``localhost``; ``ZENOH_SESSION_CONFIG_URI`` (a Zenoh JSON5 file) and
  ``ZENOH_CONFIG_OVERRIDE`` (``key=value;...``) are honoured as rmw_zenoh does.

Example:
    >>> data_keyexpr(0, "/chatter", "std_msgs/msg/String")[:45]
    '0/chatter/std_msgs::msg::dds_::String_/RIHS01'
    >>> a = attachment(1, 2, bytes(16))
    >>> a[:16].hex(), a[16], len(a)
    ('01000000000000000200000000000000', 16, 33)
    >>> parse_attachment(attachment(7, 8, bytes(range(16))))["sequence_number"]
    7
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import os
import struct
import threading
import time
from collections.abc import Callable
from typing import Any

from floorsight.errors import InvalidParameterError
from floorsight.ros2 import names, wire
from floorsight.ros2.qos import QoS
from floorsight.ros2.transport import Endpoint, RawPublisher, Transport

log = logging.getLogger(__name__)

DEFAULT_ROUTER = "tcp/127.0.0.1:7447"
ADMIN_SPACE = "@ros2_lv"


def data_keyexpr(domain_id: int, topic: str, msgtype: str) -> str:
    """The key expression rmw_zenoh publishes a topic's samples on.

    Args:
        domain_id: the ROS domain.
        topic: the absolute ROS name.
        msgtype: ``pkg/msg/Name``.

    Returns:
        ``<domain>/<topic>/<pkg::msg::dds_::Name_>/<RIHS01 hash>``.
    """
    return (f"{domain_id}/{names.zenoh_name(topic)}/{wire.dds_type_name(msgtype)}/"
            f"{wire.type_hash(msgtype)}")


def _leb128(n: int) -> bytes:
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _zstr(s: str) -> bytes:
    raw = s.encode()
    return _leb128(len(raw)) + raw


def attachment(seq: int, stamp_ns: int, gid: bytes) -> bytes:
    """rmw_zenoh's sample attachment (0.2.4 and later): zenoh-ext serialisation of the
    sequence number, the source timestamp and the GID, in that order (integers
    little-endian, the GID as a sequence: its LEB128 length, 16, then its bytes).

    Args:
        seq: the publisher's sequence number, from 1.
        stamp_ns: the source timestamp.
        gid: the publisher's 16-byte GID (:func:`entity_gid`).

    Returns:
        The 33 bytes.
    """
    return struct.pack("<qq", seq, stamp_ns) + _leb128(len(gid)) + gid


def labelled_attachment(seq: int, stamp_ns: int, gid: bytes) -> bytes:
    """The labelled layout floorsight wrote before (each value after its name as a
    zenoh-ext string); :func:`parse_attachment` still reads it.

    Args:
        seq: the sequence number.
        stamp_ns: the source timestamp.
        gid: the 16-byte GID.

    Returns:
        The bytes.
    """
    return (_zstr("sequence_number") + struct.pack("<q", seq)
            + _zstr("source_timestamp") + struct.pack("<q", stamp_ns)
            + _zstr("source_gid") + _leb128(len(gid)) + gid)


def entity_gid(liveliness_key: str) -> bytes:
    """The GID rmw_zenoh gives an entity: XXH3-128 of its liveliness key expression, the
    low 64 bits then the high 64 bits, each little-endian.

    Example:
        >>> entity_gid("").hex()       # XXH3-128 of nothing: 99aa06d3014798d86001c324468d497f
        '7f498d4624c30160d8984701d306aa99'
    """
    import xxhash

    return xxhash.xxh3_128(liveliness_key.encode()).intdigest().to_bytes(16, "little")


def parse_attachment(raw: bytes) -> dict[str, Any]:
    """The fields of an rmw_zenoh attachment, positional (:func:`attachment`) or labelled
    (:func:`labelled_attachment`).

    Raises:
        InvalidParameterError: malformed bytes.
    """
    if raw.startswith(_zstr("sequence_number")):
        return _parse_labelled(raw)
    if len(raw) < 17 or raw[16] != 16 or len(raw) != 33:
        raise InvalidParameterError(f"Zenoh attachment of {len(raw)} bytes: expected 33 "
                                    "(int64, int64, 16-byte GID)")
    seq, stamp = struct.unpack_from("<qq", raw)
    return {"sequence_number": seq, "source_timestamp": stamp, "source_gid": bytes(raw[17:])}


def _parse_labelled(raw: bytes) -> dict[str, Any]:
    out: dict[str, Any] = {}
    i = 0

    def take_len() -> int:
        nonlocal i
        n, shift = 0, 0
        while True:
            if i >= len(raw):
                raise InvalidParameterError("truncated Zenoh attachment")
            b = raw[i]
            i += 1
            n |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                return n

    while i < len(raw):
        k = take_len()
        key = raw[i:i + k].decode()
        i += k
        if key == "source_gid":
            n = take_len()
            out[key] = bytes(raw[i:i + n])
            i += n
        else:
            if i + 8 > len(raw):
                raise InvalidParameterError("truncated Zenoh attachment")
            out[key] = struct.unpack_from("<q", raw, i)[0]
            i += 8
    return out


def session_config(network: str = "localhost", connect: str | None = None,
                   mode: str = "peer", listen: str | None = None) -> Any:
    """A ``zenoh.Config`` as rmw_zenoh's default session config, loopback-only for
    ``localhost``; ``ZENOH_SESSION_CONFIG_URI`` replaces it and ``ZENOH_CONFIG_OVERRIDE``
    (``key=json5;key=json5``) amends it.

    Args:
        network: ``localhost`` or ``subnet``.
        connect: the router's endpoint (default ``tcp/127.0.0.1:7447``; empty: none).
        mode: ``peer``, ``client`` or ``router``.
        listen: the endpoint to listen on (default ``tcp/127.0.0.1:0`` on localhost).

    Returns:
        The configuration.

    Raises:
        InvalidParameterError: a malformed ``ZENOH_CONFIG_OVERRIDE``.
    """
    import zenoh

    uri = os.environ.get("ZENOH_SESSION_CONFIG_URI")
    conf = zenoh.Config.from_file(uri) if uri else zenoh.Config()
    if not uri:
        conf.insert_json5("mode", json.dumps(mode))
        router = connect or DEFAULT_ROUTER
        conf.insert_json5("connect/endpoints", json.dumps([router] if router else []))
        if network == "localhost":
            conf.insert_json5("listen/endpoints", json.dumps([listen or "tcp/127.0.0.1:0"]))
            conf.insert_json5("scouting/multicast/enabled", "false")
        elif listen:
            conf.insert_json5("listen/endpoints", json.dumps([listen]))
        conf.insert_json5("scouting/gossip/enabled", "true")
        conf.insert_json5("timestamping/enabled", "true")
    for item in filter(None, os.environ.get("ZENOH_CONFIG_OVERRIDE", "").split(";")):
        key, sep, value = item.partition("=")
        if not sep:
            raise InvalidParameterError(
                f"ZENOH_CONFIG_OVERRIDE item {item!r}: write it as key=json5value")
        conf.insert_json5(key.strip(), value.strip())
    return conf


def open_router(listen: str = DEFAULT_ROUTER, network: str = "localhost") -> Any:
    """A Zenoh router session (what ``ros2 run rmw_zenoh_cpp rmw_zenohd`` runs), listening
    on ``listen``; multicast scouting off for ``localhost``. Close it to stop."""
    import zenoh

    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([listen]))
    if network == "localhost":
        conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


class _ZenohPublisher(RawPublisher):
    def __init__(self, pub: Any, gid: bytes) -> None:
        self._pub = pub
        self._gid = gid
        self._seq = itertools.count(1)

    def write(self, payload: bytes, stamp_ns: int | None = None) -> None:
        att = attachment(next(self._seq), time.time_ns(), self._gid)
        self._pub.put(payload, attachment=att)


class ZenohTransport(Transport):
    """One Zenoh session (one per node), with the node's liveliness token."""

    name = "zenoh"

    def __init__(self, domain_id: int = 0, network: str = "localhost",
                 node_name: str = "node", namespace: str = "/",
                 connect: str | None = None) -> None:
        import zenoh

        self.domain_id = domain_id
        self.session = zenoh.open(session_config(network, connect))
        self.zid = str(self.session.zid())
        self.node_name = node_name
        self.namespace = namespace
        self._ids = itertools.count(1)
        self._node_id = 0
        self._keep: list[Any] = []
        self._lock = threading.Lock()
        self._token(f"{self._node_id}/NN/%/{names.mangle(namespace)}/{node_name}")
        self._alive: set[str] = set()
        self._keep.append(self.session.liveliness().declare_subscriber(
            f"{ADMIN_SPACE}/{domain_id}/**", self._on_token, history=True))

    def _on_token(self, sample: Any) -> None:
        import zenoh

        key = str(sample.key_expr)
        with self._lock:
            if sample.kind == zenoh.SampleKind.DELETE:
                self._alive.discard(key)
            else:
                self._alive.add(key)

    def _token(self, tail: str) -> str:
        key = f"{ADMIN_SPACE}/{self.domain_id}/{self.zid}/{self._node_id}/" + tail
        self._keep.append(self.session.liveliness().declare_token(key))
        return key

    def _entity_token(self, kind: str, topic: str, msgtype: str, qos: QoS) -> str:
        """Declare an entity's liveliness token; returns its key (its GID's source)."""
        eid = next(self._ids)
        return self._token(f"{eid}/{kind}/%/{names.mangle(self.namespace)}/{self.node_name}/"
                           f"{names.mangle(topic)}/{wire.dds_type_name(msgtype)}/"
                           f"{wire.type_hash(msgtype)}/{qos.zenoh_keyexpr()}")

    def publisher(self, topic: str, msgtype: str, qos: QoS) -> RawPublisher:
        """A Zenoh publisher on the topic's key expression and its ``MP`` liveliness token
        (an advanced publisher with a cache for transient-local QoS).

        Args:
            topic: the absolute ROS name.
            msgtype: ``pkg/msg/Name``.
            qos: the publisher's QoS.

        Returns:
            Its raw (CDR bytes) writer, adding rmw_zenoh's attachment.
        """
        import zenoh
        from zenoh import ext

        key = data_keyexpr(self.domain_id, topic, msgtype)
        rel = zenoh.Reliability.RELIABLE if qos.reliable else zenoh.Reliability.BEST_EFFORT
        if qos.transient_local:
            pub: Any = ext.declare_advanced_publisher(
                self.session, key, reliability=rel,
                cache=ext.CacheConfig(max_samples=max(1, qos.depth)),
                publisher_detection=True)
        else:
            cc = (zenoh.CongestionControl.BLOCK if qos.reliable
                  else zenoh.CongestionControl.DROP)
            pub = self.session.declare_publisher(key, reliability=rel, congestion_control=cc)
        self._keep.append(pub)
        return _ZenohPublisher(pub, entity_gid(self._entity_token("MP", topic, msgtype, qos)))

    def subscribe(self, topic: str, msgtype: str, qos: QoS,
                  on_data: Callable[[bytes], None]) -> None:
        """A Zenoh subscriber on the topic's key expression and its ``MS`` liveliness token
        (an advanced subscriber with history for transient-local QoS).

        Args:
            topic: the absolute ROS name.
            msgtype: ``pkg/msg/Name``.
            qos: the subscription's QoS.
            on_data: gets the CDR bytes (from a Zenoh thread).
        """
        from zenoh import ext

        key = data_keyexpr(self.domain_id, topic, msgtype)

        def handler(sample: Any) -> None:
            on_data(sample.payload.to_bytes())

        if qos.transient_local:
            sub: Any = ext.declare_advanced_subscriber(
                self.session, key, handler,
                history=ext.HistoryConfig(detect_late_publishers=True,
                                          max_samples=max(1, qos.depth)),
                subscriber_detection=True)
        else:
            sub = self.session.declare_subscriber(key, handler)
        self._keep.append(sub)
        self._entity_token("MS", topic, msgtype, qos)

    def graph(self, wait_s: float = 1.0) -> list[Endpoint]:
        time.sleep(wait_s)  # discovery time: tokens keep arriving from the router
        out: dict[tuple[str, str, str], Endpoint] = {}
        own = f"{ADMIN_SPACE}/{self.domain_id}/{self.zid}/"
        with self._lock:
            alive = sorted(self._alive)
        for key in alive:
            ep = parse_token(key)
            if ep is not None and not key.startswith(own):
                out[(ep.topic, ep.msgtype, ep.kind)] = ep
        return sorted(out.values(), key=lambda e: (e.topic, e.kind))

    def close(self) -> None:
        for k in reversed(self._keep):
            with contextlib.suppress(Exception):  # already gone with the session
                k.undeclare()
        self._keep.clear()
        self.session.close()


def parse_token(key: str) -> Endpoint | None:
    """The endpoint a publisher/subscription liveliness token describes, None for others.

    Example:
        >>> parse_token("@ros2_lv/0/ab12/0/3/MP/%/%/talker/%chatter/"
        ...             "std_msgs::msg::dds_::String_/RIHS01_x/::,7:,:,:,,").topic
        '/chatter'
    """
    parts = key.split("/")
    if len(parts) < 13 or parts[0] != ADMIN_SPACE or parts[5] not in ("MP", "MS"):
        return None
    q = _qos_of_keyexpr(parts[12])
    ns = parts[7].replace("%", "/")
    node = (ns.rstrip("/") + "/" + parts[8]) if ns else parts[8]
    return Endpoint(parts[9].replace("%", "/"), wire.ros_type_name(parts[10]),
                    "pub" if parts[5] == "MP" else "sub", q, node)


def _qos_of_keyexpr(text: str) -> QoS | None:
    f = text.split(":")
    if len(f) < 3:
        return None
    hist = f[2].split(",")
    try:
        depth = int(hist[1]) if len(hist) > 1 and hist[1] else 10
    except ValueError:
        return None
    if hist[0] == "2":
        depth = 0
    return QoS(reliable=f[0] != "2", transient_local=f[1] == "1", depth=depth)
