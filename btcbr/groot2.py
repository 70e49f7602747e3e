"""Live monitoring in Groot2: serve the running py_trees tree over BehaviorTree.CPP's protocol.

An observer, as BT.CPP's `Groot2Publisher` is a logger: the run does not know it. Whoever drives
the run calls `show(task)` after each tick; a server thread answers Groot2 (or `btview`) from
the last snapshot, so a slow client never slows the robot. The wire protocol is BT.CPP 4's
(`groot2_protocol.h`, `groot2_publisher.cpp`): ZeroMQ REP on PORT, PUB on PORT+1 (breakpoint
notices; btcbr sends none), multipart requests whose first frame is a 6-byte header
(protocol 2, request type, request id) echoed in a 22-byte reply header with the tree's UUID:

- `T` full tree: BT.CPP v4 XML of the tree (`btcpp.live_xml`), each node with its `_uid`;
- `S` status: 3 bytes a node, uid (uint16 LE) and status (0 idle, 1 running, 2 success,
  3 failure);
- `B` blackboard: MessagePack of {tree ID: {entry: value}} for the names asked (`a;b`);
- `r`/`t` recording and transitions (9 bytes each: 48-bit µs, uid, status); hooks
  (breakpoints) are answered as "none" and refused when inserted: btcbr does not pause nodes.

When the tree changes shape while it runs (the manager inserts or substitutes a sub-task) the
nodes are numbered again and the UUID changes, which tells the client to fetch the tree again.
Every node is served; there is no node limit on this side.
"""

from __future__ import annotations

import random
import struct
import threading
import time
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import msgpack
import zmq
from py_trees import behaviour
from py_trees.common import Status

from btcbr.compile.btcpp import live_xml
from btcbr.compile.recovery import expand_defaults
from btcbr.core.errors import CommandError
from btcbr.nodes.blackboard import Scope

DEFAULT_PORT = 1667  # Groot2's own default
PROTOCOL = 2
HEADER = struct.Struct("<BBI")  # protocol, request type, request id
NAMESPACE = "/btcbr/"

STATUS = {Status.INVALID: 0, Status.RUNNING: 1, Status.SUCCESS: 2, Status.FAILURE: 3}


@dataclass
class _Snapshot:
    """What the server thread answers from: made by `show`, replaced whole (never edited)."""

    tree_id: bytes = b"\0" * 16
    tree_name: str = ""
    xml: bytes = b""
    status: bytes = b""
    blackboard: dict[str, Any] = field(default_factory=dict)


class Groot2Publisher:
    """Serve a btcbr run to Groot2 on `host:port` (`port=0`: any free pair of ports)."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1") -> None:
        self._context = zmq.Context()
        self._server = self._context.socket(zmq.REP)
        self._notices = self._context.socket(zmq.PUB)
        for socket in (self._server, self._notices):
            socket.setsockopt(zmq.LINGER, 0)
        self._server.setsockopt(zmq.RCVTIMEO, 100)
        self._server.setsockopt(zmq.SNDTIMEO, 1000)
        self.host = host
        self.port = self._bind(port)
        self._lock = threading.Lock()
        self._snapshot = _Snapshot()
        self._shape: tuple[int, ...] = ()
        self._nodes: list[behaviour.Behaviour] = []
        self._last: bytes = b""
        self._recording: float | None = None  # time.monotonic() when recording began
        self._transitions = bytearray()
        self._running = True
        self._thread = threading.Thread(target=self._serve, name="groot2", daemon=True)
        self._thread.start()

    # -- binding ------------------------------------------------------------------------------
    def _bind(self, port: int) -> int:
        """Bind REP on `port` and PUB on `port + 1`, as BT.CPP does (0: try free pairs)."""
        for _ in range(20 if port == 0 else 1):
            want = port or random.randrange(20000, 40000)
            bound: list[tuple[zmq.Socket, str]] = []
            try:
                for socket, number in ((self._server, want), (self._notices, want + 1)):
                    socket.bind(f"tcp://{self.host}:{number}")
                    bound.append((socket, f"tcp://{self.host}:{number}"))
                return want
            except zmq.ZMQError as error:
                for socket, address in bound:
                    socket.unbind(address)
                problem = f"{self.host}:{want} and {want + 1} ({error.strerror})"
        self.close()
        raise CommandError(f"cannot serve Groot2 on {problem}", "give --groot2 another port")

    @property
    def address(self) -> str:
        return f"tcp://{self.host}:{self.port}"

    # -- the run side ---------------------------------------------------------------------------
    def show(self, task: Any, blackboard: Scope | None = None) -> None:
        """Take a snapshot of `task` (a TaskTree, a py_trees tree or its root; None: keep) and
        of `blackboard` (the run's part of it; None: the default `/btcbr` namespace)."""
        root = getattr(getattr(task, "tree", task), "root", task)
        if root is None:
            return
        nodes = list(expand_defaults(root).iterate())
        shape = tuple(id(n) for n in nodes) + tuple(hash(n.name) for n in nodes)
        snapshot = self._snapshot
        if shape != self._shape or snapshot.tree_name != root.name:
            uids = {id(n): uid for uid, n in enumerate(nodes, 1)}
            snapshot = _Snapshot(uuid.uuid4().bytes, root.name,
                                 live_xml(root, lambda n: uids[id(n)]))
            self._shape, self._nodes, self._last = shape, nodes, b""
        status = b"".join(struct.pack("<HB", uid, STATUS[n.status])
                          for uid, n in enumerate(self._nodes, 1))
        new = _Snapshot(snapshot.tree_id, snapshot.tree_name, snapshot.xml, status,
                        _blackboard(blackboard or Scope()))
        with self._lock:
            if self._recording is not None:
                self._record(status)
            self._snapshot = new
        self._last = status

    def after_step(self, run: Any) -> None:
        """An observer of a manager `Run` (the dashboard's session calls it every tick)."""
        self.show(getattr(run, "task", None), getattr(run, "blackboard", None))

    def _record(self, status: bytes) -> None:
        t = int((time.monotonic() - (self._recording or 0.0)) * 1e6) & 0xFFFF_FFFF_FFFF
        for i in range(0, len(status), 3):
            if status[i:i + 3] != self._last[i:i + 3]:
                self._transitions += t.to_bytes(6, "little") + status[i:i + 3]
        del self._transitions[:-9 * 1000]  # BT.CPP keeps the last 1000

    # -- the server side --------------------------------------------------------------------------
    def _serve(self) -> None:
        while self._running:
            try:
                frames = self._server.recv_multipart()
            except zmq.Again:
                continue
            except zmq.ZMQError:
                return
            try:
                self._server.send_multipart(self._reply(frames))
            except zmq.ZMQError:
                continue

    def _reply(self, frames: list[bytes]) -> list[bytes]:
        if not frames or len(frames[0]) != HEADER.size:
            return [b"error", b"wrong request header"]
        _, kind, request_id = HEADER.unpack(frames[0])
        with self._lock:
            snapshot = self._snapshot
            head = HEADER.pack(PROTOCOL, kind, request_id) + snapshot.tree_id
            request = chr(kind)
            if request == "T":
                return [head, snapshot.xml]
            if request == "S":
                return [head, snapshot.status]
            if request == "B":
                if len(frames) != 2:
                    return [b"error", b"must be 2 parts message"]
                names = frames[1].decode("utf-8", "replace").split(";")
                dump = {n: snapshot.blackboard for n in names if n == snapshot.tree_name}
                return [head, msgpack.packb(dump)]
            if request == "D":
                return [head, b"[]"]
            if request in "AX":
                return [head]
            if request == "r":
                if len(frames) != 2:
                    return [b"error", b"must be 2 parts message"]
                if frames[1] == b"start":
                    self._recording, self._transitions = time.monotonic(), bytearray()
                    return [head, str(int(time.time() * 1e6)).encode()]
                self._recording = None
                return [head]
            if request == "t":
                out, self._transitions = bytes(self._transitions), bytearray()
                return [head, out]
            if request in "IRU":
                return [b"error", b"btcbr does not pause nodes: breakpoints are not supported"]
        return [b"error", b"Request not recognized"]

    # -- lifetime -------------------------------------------------------------------------------
    def close(self) -> None:
        self._running = False
        thread = getattr(self, "_thread", None)
        if thread is not None and thread.is_alive():
            thread.join()
        self._context.destroy(linger=0)

    def __enter__(self) -> Groot2Publisher:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _blackboard(scope: Scope) -> dict[str, Any]:
    """A run's blackboard entries as JSON-like values (BT.CPP's ExportBlackboardToJSON)."""
    return {key[len(NAMESPACE):]: _json(value) for key, value in scope.items()}


def _json(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return str(value)


def parse_address(text: str) -> tuple[str, int]:
    """`--groot2` argument: "PORT" or "HOST:PORT" (a bad one: CommandError)."""
    host, _, port = text.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        number = -1
    if not 0 <= number < 65535:
        raise CommandError(f"--groot2 {text!r} is not a port", "give a port, e.g. --groot2 1667, "
                           "or HOST:PORT")
    return host or "127.0.0.1", number
