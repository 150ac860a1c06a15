"""The station's robot across processes: the parent holds it, workers reach it by socket.

The station's robot across processes: the parent of ``serve --workers K`` holds it, and
every worker reaches it over a Unix socket.

The design and its trade-offs: ``docs/design/station-link.md``.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import secrets
import shutil
import socket
import tempfile
import threading
from contextlib import suppress
from dataclasses import dataclass
from multiprocessing import AuthenticationError
from multiprocessing.connection import Connection, answer_challenge, deliver_challenge
from pathlib import Path
from typing import Any

from demoshape.station.desk import (
    AttachedRobot,
    Attendance,
    LocalDesk,
    RecordingOrder,
)
from demoshape.station.orders import Held, RobotStatus, Spot
from demoshape.study.errors import StateConflictError, StationUnreachableError

HANDSHAKE_S = 2.0
"""The longest either end of a new connection waits for the key's handshake."""
_CALLS = (
    "attached",
    "attach",
    "detach",
    "attend",
    "arrived_at",
    "order",
    "finish_recording",
    "held",
)


@dataclass(frozen=True)
class ReplyBounds:
    """How long a worker waits for its parent's answer (s): to a session's call, which never
    waits for the robot; to a recording's order or end, which waits the station's bounded
    time; to an attach or detach, whose release joins the robot's two threads (30 s each at
    most)."""

    call_s: float = 5.0
    order_s: float = 15.0
    release_s: float = 90.0
    handshake_s: float = HANDSHAKE_S

    def of(self, call: str) -> float:
        """The bound of the desk's method ``call``."""
        if call in ("attach", "detach"):
            return self.release_s
        if call in ("order", "finish_recording"):
            return self.order_s
        return self.call_s


@dataclass(frozen=True)
class LinkAddress:
    """Where a worker reaches its parent's desk: the socket's path, the shared key, a flag
    in shared memory that is false only while the desk is not in use (no robot, nothing a
    released one kept; handed to a worker when it is spawned), and the desk's run."""

    path: str
    authkey: bytes
    robot_in_use: ctypes.c_bool
    run: str


def _shut(connection: Connection) -> None:
    """Shut ``connection`` down (not close it): a thread waiting on it wakes to its end."""
    with suppress(OSError), socket.socket(fileno=os.dup(connection.fileno())) as end:
        end.shutdown(socket.SHUT_RDWR)


def handshake(connection: Connection, authkey: bytes, accepting: bool, bound_s: float) -> None:
    """Both ends' proofs of ``authkey`` on a new ``connection`` (multiprocessing's challenge
    and answer, in the order its ``Listener`` (``accepting``) and ``Client`` take them), within
    ``bound_s``: past it the connection is shut down, and OSError, EOFError or
    AuthenticationError raised."""
    lock = threading.Lock()
    finished = cut = False

    def cut_off() -> None:
        nonlocal cut
        with lock:
            if not finished:
                cut = True
                _shut(connection)

    timer = threading.Timer(bound_s, cut_off)
    timer.daemon = True
    timer.start()
    try:
        steps = (deliver_challenge, answer_challenge)
        for step in steps if accepting else steps[::-1]:
            step(connection, authkey)
    finally:
        timer.cancel()
        with lock:
            finished = True
    if cut:  # it completed just as the timer fired, which shut it down
        raise OSError(f"no handshake within {bound_s:g} s")


class DeskHost:
    """The parent's side: serves ``desk``'s methods on a Unix socket, one thread a worker's
    connection (its handshake within ``handshake_s``), until :meth:`stop`."""

    def __init__(self, desk: LocalDesk, handshake_s: float = HANDSHAKE_S) -> None:
        self._desk = desk
        self._handshake_s = handshake_s
        self._folder = Path(tempfile.mkdtemp(prefix="demoshape-robot-"))  # mode 0700
        in_use = multiprocessing.get_context("spawn").RawValue(ctypes.c_bool, False)
        path, key = str(self._folder / "desk"), secrets.token_bytes(32)
        self.address = LinkAddress(path, key, in_use, desk.run)
        self._flagging = threading.Lock()
        self._flag()
        self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._listener.bind(self.address.path)
        self._listener.listen(64)
        self._stopping = threading.Event()
        self._lock = threading.Lock()
        self._served: set[Connection] = set()
        self._accepting = threading.Thread(target=self._accept, name="robot-desk", daemon=True)

    def start(self) -> None:
        """Accept the workers' connections from now on."""
        self._accepting.start()

    def stop(self) -> None:
        """Accept no more connections, end the ones served (their calls under way finish
        first) and remove the socket."""
        self._stopping.set()
        # A bare connection wakes the accepting thread, which then sees the stop.
        with suppress(OSError), socket.socket(socket.AF_UNIX) as wake:
            wake.connect(self.address.path)
        self._accepting.join(timeout=5)
        self._listener.close()
        with self._lock:
            served = list(self._served)
        for connection in served:
            _shut(connection)  # the thread waiting on it (or on its handshake) closes it
        shutil.rmtree(self._folder, ignore_errors=True)

    def _accept(self) -> None:
        while not self._stopping.is_set():
            try:
                peer, _ = self._listener.accept()
            except OSError:
                continue
            if self._stopping.is_set():
                peer.close()
                return
            threading.Thread(
                target=self._serve, args=(peer,), name="robot-desk-call", daemon=True
            ).start()

    def _serve(self, peer: socket.socket) -> None:
        connection = Connection(peer.detach())
        with self._lock:
            self._served.add(connection)
        try:
            handshake(connection, self.address.authkey, True, self._handshake_s)
            while True:
                name, args = connection.recv()
                connection.send(self._answer(name, args))
        except (OSError, EOFError, AuthenticationError):
            pass  # a peer without the key or silent, the worker stopped, or this host did
        finally:
            with self._lock:
                self._served.discard(connection)
            connection.close()

    def _answer(self, name: str, args: tuple[Any, ...]) -> tuple[str, Any]:
        if name not in _CALLS:
            return "failed", f"the robot's desk has no call {name!r}"
        if name == "attach":
            self._flag(True)  # from now on the workers ask, while it attaches
        try:
            return "ok", getattr(self._desk, name)(*args)
        except StateConflictError as exc:
            return "conflict", str(exc)
        except Exception as exc:  # reported to the worker, whose request answers 500
            return "failed", f"{type(exc).__name__}: {exc}"
        finally:
            if name in ("attach", "detach"):
                self._flag()

    def _flag(self, attaching: bool = False) -> None:
        """Set the workers' flag: whether the desk is in use (or a robot being attached).
        Read and written under one lock, so that an attach and a detach ending together leave
        it as the desk is."""
        with self._flagging:
            self.address.robot_in_use.value = attaching or self._desk.in_use


class RemoteDesk:
    """A worker's side: each call a round trip to the parent's desk, on a connection of its
    own taken from a pool (so concurrent requests do not queue on one)."""

    def __init__(self, address: LinkAddress, bounds: ReplyBounds | None = None) -> None:
        self._address = address
        self._bounds = bounds or ReplyBounds()
        self._idle: list[Connection] = []
        self._lock = threading.Lock()

    @property
    def run(self) -> str:
        """The parent's desk's run (no call: it was handed over with the address)."""
        return self._address.run

    @property
    def might_record(self) -> bool:
        """Whether the parent's desk is in use: a robot attached, or what a released one kept
        (otherwise no call could find anything, and none is made)."""
        return bool(self._address.robot_in_use.value)

    def attached(self) -> AttachedRobot:
        """The robot the parent holds now."""
        if not self.might_record:
            return AttachedRobot(None, None)
        answer: AttachedRobot = self._call("attached")
        return answer

    def attach(self, url: str) -> AttachedRobot:
        """Have the parent release its robot and attach the one at the checked ``url``."""
        answer: AttachedRobot = self._call("attach", url)
        return answer

    def detach(self) -> AttachedRobot:
        """Have the parent release its robot."""
        answer: AttachedRobot = self._call("detach")
        return answer

    def attend(self, session: Attendance) -> RobotStatus | None:
        """The parent's robot follows ``session``; its status for it (None: no robot)."""
        if not self.might_record:
            return None
        answer: RobotStatus | None = self._call("attend", session)
        return answer

    def arrived_at(self, participant_id: int, spot: Spot) -> bool:
        """Whether the parent's robot, serving ``participant_id``, arrived at ``spot``."""
        if not self.might_record:
            return False
        answer: bool = self._call("arrived_at", participant_id, spot)
        return answer

    def order(self, kind: RecordingOrder, participant_id: int, version: int) -> None:
        """Have the parent's robot start or stop a recording (its bounded wait)."""
        if not self.might_record:
            raise StateConflictError("no robot is attached to this station")
        self._call("order", kind, participant_id, version)

    def finish_recording(self, participant_id: int) -> None:
        """End ``participant_id``'s recording under way on the parent's robot, if any."""
        if self.might_record:
            self._call("finish_recording", participant_id)

    def held(self, participant_id: int, version: int) -> Held | None:
        """The trajectory the parent's robot recorded for the session at ``version``, or why
        a recording for it broke."""
        if not self.might_record:
            return None
        answer: Held | None = self._call("held", participant_id, version)
        return answer

    def close(self) -> None:
        """Close the pooled connections (the parent keeps its robot)."""
        with self._lock:
            idle, self._idle = self._idle, []
        for connection in idle:
            connection.close()

    def _call(self, name: str, *args: Any) -> Any:
        reply_s = self._bounds.of(name)
        connection = self._connection()
        try:
            connection.send((name, args))
            if not connection.poll(reply_s):
                raise StationUnreachableError(
                    f"the server's robot process did not answer within {reply_s:g} s"
                )
            kind, value = connection.recv()
        except (OSError, EOFError):
            connection.close()
            raise StationUnreachableError("the server's robot process closed the link") from None
        except BaseException:
            connection.close()  # a reply may still come: this connection is out of step
            raise
        with self._lock:
            self._idle.append(connection)
        if kind == "conflict":
            raise StateConflictError(value)
        if kind == "failed":
            raise RuntimeError(f"the server's robot process failed: {value}")
        return value

    def _connection(self) -> Connection:
        with self._lock:
            if self._idle:
                return self._idle.pop()
        bound_s = self._bounds.handshake_s
        try:
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as peer:
                peer.settimeout(bound_s)
                peer.connect(self._address.path)
                peer.setblocking(True)
                connection = Connection(peer.detach())
        except OSError as exc:
            raise StationUnreachableError(
                f"the server's robot process cannot be reached: {exc}"
            ) from None
        try:
            handshake(connection, self._address.authkey, False, bound_s)
        except (OSError, EOFError, AuthenticationError) as exc:
            connection.close()
            raise StationUnreachableError(
                "the server's robot process cannot be reached: the link's handshake failed "
                f"or took over {bound_s:g} s ({type(exc).__name__})"
            ) from None
        return connection
