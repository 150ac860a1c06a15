"""The robot adapter over qi messaging, with NAOqi's own services and signatures.

Two kinds of robot: NAOqi 2.5 (``tcp://HOST:9559``, no authentication) and NAOqi 2.9
(``tcps://HOST:9503``, the robot's user and password through qi's client authenticator; never
over ``tcp``, where qi sends them in clear). libqi does not verify the robot's certificate on
``tcps``: a machine impersonating the robot would get the password, unless pinned digests are
given (:mod:`demoshape.robot.certificate_pin`, checked before each connection). The adapter
keeps the frame it fixed at its first connection across reconnections, since the robot's
odometry outlives a network loss (not a reboot).

Every call may come from any thread: one lock guards the state, motions exclude one another
(:class:`~demoshape.robot.adapter.RobotBusyError`), and qi's calls wait with timeouts, so a lost
robot shows as ``unavailable`` as soon as qi reports the lost connection.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import Any

import numpy as np
import qi
from numpy.typing import ArrayLike

from demoshape.core.trajectory import TRAJECTORY_JOINTS
from demoshape.robot.adapter import (
    ARRIVAL_TOLERANCE_M,
    RECORDING_PERIOD_S,
    Backoff,
    MoveFailedError,
    Pose2D,
    RobotBusyError,
    RobotError,
    RobotState,
    RobotUnavailableError,
    Trajectory,
    TravelLimits,
    resample,
)
from demoshape.robot.certificate_pin import check_pinned
from demoshape.robot.qi_runtime import Credentials, new_session
from demoshape.robot.recording import Pacer, RealPacer, Recorder

ARM = "RArm"
FRAME_ROBOT = 2
PLAY_LEAD_S = 1.0
"""Time to reach a played trajectory's first pose from wherever the arm is."""
_IDLE = (RobotState.CONNECTED,)
_CONNECT_SLICE_MS = 100
DEFAULT_LIMITS = TravelLimits()
DEFAULT_BACKOFF = Backoff()


class CallTimeoutError(RobotError):
    """A NAOqi call did not answer in time (the robot may still be carrying it out)."""


def _message(exc: BaseException) -> str:
    """The first line of a qi error (libqi appends the remote traceback)."""
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


class NaoqiRobot:
    """A Pepper reached at ``url`` (``tcp://`` or ``tcps://``) over qi."""

    def __init__(
        self,
        url: str,
        credentials: Credentials | None = None,
        limits: TravelLimits = DEFAULT_LIMITS,
        move_timeout_s: float = 30.0,
        call_timeout_s: float = 10.0,
        pacer: Pacer | None = None,
        pins: frozenset[bytes] = frozenset(),
    ) -> None:
        """A robot at ``url`` with the account ``credentials`` (``tcps`` only), sent only to a
        certificate with one of the SHA-256 digests ``pins`` (empty: any)."""
        if not url.startswith(("tcp://", "tcps://")):
            raise ValueError(
                "a robot's URL is tcp://HOST:9559 (NAOqi 2.5) or tcps://HOST:9503 (2.9)"
            )
        if credentials is not None and not url.startswith("tcps://"):
            raise ValueError("a robot's user and password go only over tcps://, never tcp://")
        self.url = url
        self.limits = limits
        self._credentials = credentials
        self._pins = pins
        self._move_timeout_s = move_timeout_s
        self._call_timeout_s = call_timeout_s
        self._pacer = pacer or RealPacer()
        self._lock = threading.RLock()
        self._state = RobotState.DISCONNECTED
        self._session: Any = None
        self._services: dict[str, Any] = {}
        self._origin: tuple[float, float, float] | None = None
        self._recording: Recorder | None = None
        self._stiffness: list[float] = []

    def __repr__(self) -> str:
        return f"NaoqiRobot({self.url!r}, state={self._state.value})"

    @property
    def state(self) -> RobotState:
        """The current state, without waiting for the robot."""
        return self._state

    def connect(self) -> None:
        """Connect; the first connection fixes the frame at the robot's pose. Returns at once
        when connected or while another thread connects; :meth:`disconnect` ends an attempt."""
        with self._lock:
            if self._state not in (RobotState.DISCONNECTED, RobotState.UNAVAILABLE):
                return
            self._state = RobotState.CONNECTING
        session = new_session(self._credentials)
        try:
            self._check_certificate()
            self._wait_connected(session.connect(self.url, _async=True))
            services = {
                name: session.service(name)
                for name in ("ALMotion", "ALTextToSpeech", "ALRobotPosture")
            }
            pose = services["ALMotion"].getRobotPosition(True)
            with self._lock:
                if self._state != RobotState.CONNECTING:  # disconnect() came meanwhile
                    raise RuntimeError("the attempt was ended")
                self._session, self._services = session, services
                if self._origin is None:
                    self._origin = (float(pose[0]), float(pose[1]), float(pose[2]))
                self._state = RobotState.CONNECTED
        except (RuntimeError, OSError) as exc:
            session.close()
            with self._lock:
                if self._state == RobotState.CONNECTING:
                    self._state = RobotState.UNAVAILABLE
            raise RobotUnavailableError(
                f"cannot reach the robot at {self.url}: {_message(exc)}"
            ) from None
        session.disconnected.connect(lambda _reason: self._lost(session))
        if not session.isConnected():  # lost before the signal was connected
            self._lost(session)

    def _check_certificate(self) -> None:
        """With the account and pins given, refuse (RuntimeError) a robot whose certificate
        has none of the pinned digests, before qi connects and sends the account."""
        if self._credentials is not None and self._pins:
            ended = lambda: self._state != RobotState.CONNECTING  # noqa: E731
            check_pinned(self.url, self._pins, self._call_timeout_s, ended)

    def _wait_connected(self, future: Any) -> None:
        """Wait for qi's connection in short slices, so that :meth:`disconnect` ends an
        attempt at once (a robot that does not answer would hold it the whole timeout)."""
        deadline = time.monotonic() + self._call_timeout_s
        while future.wait(_CONNECT_SLICE_MS) == qi.FutureState.Running:
            if self._state != RobotState.CONNECTING:
                raise RuntimeError("the attempt was ended")
            if time.monotonic() > deadline:
                raise RuntimeError(f"no answer within {self._call_timeout_s:g} s")
        future.value()  # raises the connection's error, if it failed

    def reconnect(self, stop: threading.Event, backoff: Backoff = DEFAULT_BACKOFF) -> bool:
        """Try to connect until it works (True) or ``stop`` is set (False), waiting longer
        after each failure."""
        delays = backoff.delays()
        while True:
            try:
                self.connect()
                return True
            except RobotUnavailableError:
                if stop.wait(next(delays)):
                    return False

    def _lost(self, session: Any) -> None:
        with self._lock:
            if session is self._session:
                self._state = RobotState.UNAVAILABLE
                self._session = None

    def disconnect(self) -> None:
        """Stop the base, end a recording (restoring stiffness) and close the connection."""
        with self._lock:
            recording, self._recording = self._recording, None
            moving = self._state == RobotState.MOVING
        try:
            if moving:
                self._stop_base()
            if recording is not None:
                with suppress(RobotError):
                    recording.stop()
                with suppress(RobotError):
                    self._restore_stiffness()
        finally:
            with self._lock:
                session, self._session = self._session, None
                self._state = RobotState.DISCONNECTED
            if session is not None:
                session.close()

    def _call(self, service: str, method: str, *args: Any, timeout_s: float | None = None) -> Any:
        """Call a NAOqi method and wait for its answer (:class:`CallTimeoutError` if none)."""
        session = self._session
        if session is None:
            raise RobotUnavailableError("the robot is not connected")
        timeout_ms = int((timeout_s or self._call_timeout_s) * 1000)
        try:
            future = getattr(self._services[service], method)(*args, _async=True)
            if future.wait(timeout_ms) == qi.FutureState.Running:
                raise CallTimeoutError(
                    f"{service}.{method} did not answer within {timeout_ms / 1000:g} s"
                )
            return future.value()
        except RuntimeError as exc:
            if self._session is None or not session.isConnected():
                raise RobotUnavailableError(f"lost the robot: {_message(exc)}") from None
            raise RobotError(f"{service}.{method}: {_message(exc)}") from None

    @contextmanager
    def _busy(self, state: RobotState) -> Iterator[None]:
        self._begin(state)
        try:
            yield
        finally:
            self._end(state)

    def _begin(self, state: RobotState) -> None:
        with self._lock:
            if self._state in (
                RobotState.DISCONNECTED,
                RobotState.UNAVAILABLE,
                RobotState.CONNECTING,
            ):
                raise RobotUnavailableError("the robot is not connected")
            if self._state not in _IDLE:
                raise RobotBusyError(f"the robot is {self._state.value}")
            self._state = state

    def _end(self, state: RobotState) -> None:
        with self._lock:
            if self._state == state:
                self._state = RobotState.CONNECTED

    def base_position(self) -> Pose2D:
        """The base's pose in the frame fixed at the first connection."""
        x, y, theta = self._call("ALMotion", "getRobotPosition", True)
        assert self._origin is not None
        ox, oy, otheta = self._origin
        c, s = math.cos(otheta), math.sin(otheta)
        dx, dy = x - ox, y - oy
        heading = (theta - otheta + math.pi) % (2 * math.pi) - math.pi
        return Pose2D(c * dx + s * dy, -s * dx + c * dy, heading)

    def move_base(
        self, x_offset: float, y_offset: float = 0.0, limits: TravelLimits | None = None
    ) -> Pose2D:
        """Move to (x, y) of the frame facing +x, within ``limits`` (default: the adapter's
        own, :attr:`limits`); the pose reached.

        :class:`MoveRefusedError` (nothing moves) outside the limits; :class:`MoveFailedError`
        when the move times out, is stopped or ends more than 1 cm away. The base is stopped on
        every way out but arrival.
        """
        (limits or self.limits).check(x_offset, y_offset)
        with self._busy(RobotState.MOVING):
            reached: Pose2D | None = None
            try:
                here = self.base_position()
                c, s = math.cos(here.theta), math.sin(here.theta)
                dx, dy = x_offset - here.x, y_offset - here.y
                move = (c * dx + s * dy, -s * dx + c * dy, -here.theta)
                if (
                    self._call("ALMotion", "moveTo", *move, timeout_s=self._move_timeout_s)
                    is not False
                ):
                    reached = self.base_position()
            except CallTimeoutError:
                raise MoveFailedError(
                    f"the robot did not arrive within {self._move_timeout_s:g} s"
                ) from None
            finally:
                if reached is None or reached.distance_to(x_offset, y_offset) > ARRIVAL_TOLERANCE_M:
                    self._stop_base()
            if reached is None:
                raise MoveFailedError("the move was stopped before the robot arrived")
            missed = reached.distance_to(x_offset, y_offset)
            if missed > ARRIVAL_TOLERANCE_M:
                raise MoveFailedError(
                    f"the robot stopped {missed:.3f} m from the instructed position"
                )
            return reached

    def stop_move(self) -> None:
        """Stop the base where it is (ALMotion.stopMove); safe from any thread, also while
        another waits in :meth:`move_base`, which then fails as stopped."""
        self._stop_base()

    def _stop_base(self) -> None:
        with suppress(RobotError):  # the robot is gone: nothing left to stop from here
            self._call("ALMotion", "stopMove")

    def start_recording(self) -> None:
        """Make the right arm compliant (stiffness 0) and sample it at the paper's rate."""
        self._begin(RobotState.RECORDING)
        try:
            self._stiffness = list(self._call("ALMotion", "getStiffnesses", ARM))
            self._call("ALMotion", "setStiffnesses", ARM, 0.0)
            recorder = Recorder(self._sample, RECORDING_PERIOD_S, self._pacer)
            with self._lock:
                self._recording = recorder
            recorder.start()
        except BaseException:
            self._restore_stiffness()
            self._end(RobotState.RECORDING)
            raise

    def _sample(self) -> tuple[list[float], list[float]]:
        joints = self._call("ALMotion", "getAngles", list(TRAJECTORY_JOINTS), True)
        hand = self._call("ALMotion", "getPosition", ARM, FRAME_ROBOT, True)
        return list(joints), list(hand)

    def stop_recording(self) -> Trajectory:
        """Restore the arm's stiffness; the recording resampled to 30 samples."""
        with self._lock:
            recorder, self._recording = self._recording, None
        if recorder is None:
            raise RobotError("no recording is under way")
        try:
            times, rows = recorder.stop()
        finally:
            try:
                self._restore_stiffness()
            finally:
                self._end(RobotState.RECORDING)
        samples = resample(rows, times)
        return Trajectory(joints=samples[:, :6], hand=samples[:, 6:])

    def _restore_stiffness(self) -> None:
        self._call("ALMotion", "setStiffnesses", ARM, self._stiffness or 1.0)

    def play(self, trajectory: ArrayLike, duration_s: float | None = None) -> None:
        """Move the arm through a (n, 6) joint trajectory, first reaching its first pose.

        The samples are ``duration_s / (n - 1)`` apart (default: the paper's period).
        """
        joints = np.asarray(trajectory, dtype=np.float64)
        if joints.ndim != 2 or joints.shape[1] != len(TRAJECTORY_JOINTS) or len(joints) < 2:
            raise ValueError("a trajectory is at least two rows of six joint values")
        if not np.all(np.isfinite(joints)):
            raise ValueError("a trajectory's joint values must be finite")
        period = RECORDING_PERIOD_S if duration_s is None else duration_s / (len(joints) - 1)
        if not period > 0:
            raise ValueError("a trajectory's duration must be positive")
        times = [PLAY_LEAD_S + k * period for k in range(len(joints))]
        with self._busy(RobotState.PLAYING):
            self._call("ALMotion", "setStiffnesses", ARM, 1.0)
            angles = [[float(v) for v in column] for column in joints.T]
            timeout = times[-1] + self._call_timeout_s
            self._call(
                "ALMotion",
                "angleInterpolation",
                list(TRAJECTORY_JOINTS),
                angles,
                [times] * len(angles),
                True,
                timeout_s=timeout,
            )

    def arm_angles(self) -> list[float]:
        """The right arm's six values now (RShoulderPitch ... RHand), from its sensors."""
        return [float(v) for v in self._call("ALMotion", "getAngles", ARM, True)]

    def arm_stiffness(self) -> list[float]:
        """The stiffness of the right arm's six joints (0..1)."""
        return [float(v) for v in self._call("ALMotion", "getStiffnesses", ARM)]

    def set_arm_stiffness(self, stiffness: float | list[float]) -> None:
        """Set the right arm's stiffness: one value for every joint, or one per joint."""
        self._call("ALMotion", "setStiffnesses", ARM, stiffness)

    def say(self, text: str) -> None:
        """Speak ``text`` (ALTextToSpeech.say)."""
        if not text.strip():
            raise ValueError("there is nothing to say")
        self._call("ALTextToSpeech", "say", text, timeout_s=self._call_timeout_s + len(text) / 5)

    def go_to_posture(self, name: str, speed: float = 0.5) -> None:
        """Go to a predefined posture at ``speed`` (a fraction of the maximum)."""
        if not 0 < speed <= 1:
            raise ValueError("a posture's speed is a fraction in (0, 1]")
        with self._busy(RobotState.MOVING):
            if (
                self._call(
                    "ALRobotPosture", "goToPosture", name, speed, timeout_s=self._move_timeout_s
                )
                is False
            ):
                raise RobotError(f"the robot could not reach the posture {name!r}")
