"""The study station's robot: one owner thread drives it, requests only read what it saw.

The server process holds the robot's one connection. Its owner thread connects (reconnecting
with backoff when the connection is lost), moves the base to the position the followed
session's instruction gives, and after every reconnection moves it there again; a second
thread reads the base's position every ``poll_s``. A request never calls the robot: it
records what to follow (:meth:`RobotStation.follow`, a lock and a notify) and reads the
state the threads last saw, so an unreachable robot costs a request nothing.

The design and its trade-offs: ``docs/design/station-owner.md``.
"""

from __future__ import annotations

import threading
from contextlib import suppress
from dataclasses import replace
from typing import Literal

from demoshape.robot.adapter import (
    Backoff,
    RobotBusyError,
    RobotError,
    RobotState,
    RobotUnavailableError,
    Trajectory,
)
from demoshape.station.orders import (
    Goal,
    Held,
    Order,
    Recording,
    RobotStatus,
    Spot,
    StationRobot,
)
from demoshape.study.errors import StateConflictError
from demoshape.study.records import RecordingLost

_LOST = (RobotState.DISCONNECTED, RobotState.CONNECTING, RobotState.UNAVAILABLE)


class RobotStation:
    """The robot attached to this server and the threads that own it."""

    def __init__(
        self,
        robot: StationRobot,
        backoff: Backoff | None = None,
        poll_s: float = 0.2,
        order_wait_s: float = 2.0,
    ):
        self.robot = robot
        self._backoff = backoff or Backoff(first_s=0.2, max_s=2.0)
        self._poll_s = poll_s
        self._order_wait_s = order_wait_s
        self._changed = threading.Condition()
        self._stop = threading.Event()
        self._participant: int | None = None
        self._active = False  # the followed session takes throws (not paused, withdrawn...)
        self._goal: Goal | None = None
        self._arrived: Spot | None = None  # where the last move arrived, this connection
        self._failed: tuple[Spot, str] | None = None
        self._position: Spot | None = None
        self._moving_to: Goal | None = None
        self._halt = False
        self._orders: list[Order] = []
        self._recording: tuple[int, int] | None = None  # participant, version
        self._broken: dict[int, Held] = {}  # each participant's broken recording, if any
        self._superseded: dict[int, Held] = {}  # a trajectory another session recorded over
        self._held: Held | None = None
        self._threads = [
            threading.Thread(target=self._drive, name="robot-owner", daemon=True),
            threading.Thread(target=self._watch, name="robot-position", daemon=True),
        ]

    def start(self) -> None:
        """Start the threads (the owner connects on its own time)."""
        for thread in self._threads:
            thread.start()

    def stop(self) -> tuple[Held, ...]:
        """Stop the threads and disconnect the robot (stopping any motion, ending a recording
        with the arm's stiffness restored); what it kept for throws not yet stored, for the
        desk to carry: a trajectory recorded, and each recording that broke (one under way
        now: ``detached``)."""
        self._stop.set()
        with self._changed:
            self._note(RecordingLost.DETACHED)
            self._changed.notify_all()
        self.robot.disconnect()  # stops a move under way, so the owner returns at once
        for thread in self._threads:
            thread.join(timeout=30)
        self.robot.disconnect()  # the owner may have reconnected before it saw the stop
        with self._changed:
            held = () if self._held is None else (self._held,)
            return held + tuple(self._broken.values()) + tuple(self._superseded.values())

    def follow(self, participant_id: int, goal: Goal | None, active: bool = True) -> None:
        """Serve ``participant_id`` from now on and move to ``goal`` (None: stay). A session
        that is not ``active`` (paused, withdrawn, finished) stops a move under way and ends
        its recording. Returns at once."""
        with self._changed:
            if goal != self._goal:
                self._failed = None  # a new goal (or the old one again): try it
            self._participant, self._goal, self._active = participant_id, goal, active
            self._halt = self._halt or (not active and self._moving_to is not None)
            self._changed.notify_all()

    def status(
        self, participant_id: int, version: int, origin: Spot, lateral: bool = False
    ) -> RobotStatus:
        """The robot as ``participant_id``'s session (at ``version``) shows it, in the room
        (the adapter's frame starts at ``origin``; its y only when ``lateral``), without
        calling the robot."""
        with self._changed:
            recording = self._recording_of(participant_id, version)
            if self.robot.state in _LOST or self._position is None:
                return RobotStatus("unavailable", None, recording=recording)
            here = origin.plus(self._position)
            y = here.y if lateral else None
            goal = None if self._goal is None else self._goal.spot
            state, problem = "moving", None
            if participant_id != self._participant or goal is None:
                state = "connected"
            elif goal.near(self._arrived):
                state = "arrived"
            elif self._failed is not None and goal.near(self._failed[0]):
                state, problem = "connected", self._failed[1]
            return RobotStatus(state, here.x, problem, recording, y)

    def _recording_of(self, participant_id: int, version: int) -> Recording:
        under_way = self._recording
        if under_way is not None and under_way[0] == participant_id:
            return "lost" if self.robot.state in _LOST else "recording"
        superseded = self._superseded.get(participant_id)
        replaced = superseded is not None and superseded.version == version
        if participant_id in self._broken or replaced:
            return "lost"  # a superseded trajectory may have been thrown: only at its version
        if self._trajectory(participant_id, version) is not None:
            return "recorded"
        return "none"

    def arrived_at(self, participant_id: int, spot: Spot) -> bool:
        """Whether the robot, serving ``participant_id``, arrived at ``spot`` (adapter frame)
        and has stayed connected since."""
        with self._changed:
            return (
                participant_id == self._participant
                and self.robot.state not in _LOST
                and spot.near(self._arrived)
            )

    def order(self, kind: Literal["start", "stop"], participant_id: int, version: int) -> None:
        """Have the owner start or stop ``participant_id``'s recording (the session at
        ``version``), waiting at most ``order_wait_s``; :class:`StateConflictError` when the
        robot cannot. An order taken but not done in time completes on its own."""
        order = Order(kind, participant_id, version)
        with self._changed:
            if self.robot.state in _LOST:
                raise StateConflictError("the robot is unavailable (the server reconnects)")
            if kind == "start" and self._moving_to is not None:
                raise StateConflictError("the robot is moving: record once it has arrived")
            self._orders.append(order)
            self._changed.notify_all()
        if order.done.wait(self._order_wait_s):
            if order.error is not None:
                raise StateConflictError(order.error)
            return
        with self._changed:
            if order in self._orders:
                self._orders.remove(order)
                raise StateConflictError(
                    f"the robot did not take the order within {self._order_wait_s:g} s "
                    f"(it is {self.robot.state.value}); try again"
                )

    def finish_recording(self, participant_id: int) -> None:
        """End ``participant_id``'s recording under way, if any, keeping it for the throw
        (bounded wait; a recording not ended in time is not stored)."""
        with self._changed:
            under_way = self._recording
        if under_way is not None and under_way[0] == participant_id:
            with suppress(StateConflictError):
                self.order("stop", participant_id, under_way[1])

    def held(self, participant_id: int, version: int) -> Held | None:
        """What is kept for the throw of ``participant_id``'s session at ``version``: the
        trajectory recorded for it or, none, why a recording under way for it broke (None:
        neither), also once the station is stopped."""
        if self._trajectory(participant_id, version) is not None:
            return self._held
        with self._changed:
            if self.robot.state in _LOST:  # the owner notes it too, once it sees the loss
                self._note(RecordingLost.CONNECTION)
            kept = self._broken.get(participant_id) or self._superseded.get(participant_id)
        return kept if kept is not None and kept.version == version else None

    def _trajectory(self, participant_id: int, version: int) -> Trajectory | None:
        held = self._held
        if held is None or (held.participant_id, held.version) != (participant_id, version):
            return None
        return held.trajectory

    def _note(self, why: RecordingLost) -> None:
        """Keep the trace of the recording under way, broken by ``why`` (the first cause
        stays: a connection lost, then the robot detached, says connection). Call it holding
        the lock."""
        if self._recording is None:
            return
        participant_id, version = self._recording
        broken = self._broken.get(participant_id)
        if broken is None or broken.version != version:
            self._broken[participant_id] = Held(participant_id, version, None, why)

    def _drive(self) -> None:
        """The owner: keep connected, carry out orders, end abandoned recordings, and move
        whenever the goal is not where it arrived."""
        while not self._stop.is_set():
            if self.robot.state in _LOST:
                self._forget()
                if not self.robot.reconnect(self._stop, self._backoff):
                    return
                self._end_recording()  # the arm stayed compliant while the link was down
                self._read_position()
                continue
            work = self._next_work()
            if isinstance(work, Order):
                self._carry_out(work)
            elif work == "abandoned":
                self._abandon()
            elif work is not None:
                self._move(work)

    def _next_work(self) -> Order | Literal["abandoned"] | Goal | None:
        """An order, an abandoned recording or a goal to move to, once there is one (None
        after ``poll_s`` without any)."""
        with self._changed:
            self._changed.wait_for(
                lambda: (
                    bool(self._orders)
                    or self._abandoned()
                    or self._pending()
                    or self._stop.is_set()
                ),
                self._poll_s,
            )
            if self._orders:
                return self._orders.pop(0)
            if self._abandoned():
                return "abandoned"
            return self._goal if self._pending() else None

    def _abandoned(self) -> bool:
        """A recording whose session was paused, withdrawn, finished or taken over."""
        return self._recording is not None and (
            self._recording[0] != self._participant or not self._active
        )

    def _pending(self) -> bool:
        goal = self._goal
        if goal is None or self._recording is not None:
            return False
        failed = self._failed is not None and goal.spot.near(self._failed[0])
        return not failed and not goal.spot.near(self._arrived)

    def _carry_out(self, order: Order) -> None:
        try:
            if order.kind == "start":
                self._start_recording(order)
            else:
                self._stop_recording(order)
        except RobotError as exc:
            order.error = str(exc)
        finally:
            order.done.set()

    def _start_recording(self, order: Order) -> None:
        if self._recording is not None:
            if self._recording[0] != order.participant_id:
                raise RobotBusyError("the robot is recording another session")
            return
        self.robot.start_recording()
        with self._changed:
            superseded = self._held
            if superseded is not None and superseded.participant_id != order.participant_id:
                self._superseded[superseded.participant_id] = replace(
                    superseded, trajectory=None, lost=RecordingLost.TAKEN_OVER
                )
            self._recording, self._held = (order.participant_id, order.version), None
            self._broken.pop(order.participant_id, None)
            self._superseded.pop(order.participant_id, None)

    def _stop_recording(self, order: Order) -> None:
        under_way = self._recording
        if under_way is None or under_way[0] != order.participant_id:
            if self._trajectory(order.participant_id, order.version) is None:
                raise RobotError("no recording is under way")
            return
        try:
            trajectory = self.robot.stop_recording()
        finally:
            with self._changed:
                self._recording = None
        with self._changed:
            self._held = Held(under_way[0], under_way[1], trajectory)

    def _abandon(self) -> None:
        """End a recording whose session stopped taking it; one that another session took
        over leaves a trace (its own session's version is unchanged: its throw is next)."""
        with self._changed:
            if self._recording is not None and self._recording[0] != self._participant:
                self._note(RecordingLost.TAKEN_OVER)
        self._end_recording()

    def _end_recording(self) -> None:
        """End a recording nobody will store, restoring the arm's stiffness."""
        if self._recording is None:
            return
        with suppress(RobotError):
            self.robot.stop_recording()
        with self._changed:
            self._recording = None

    def _move(self, goal: Goal) -> None:
        with self._changed:
            if not self._pending() or self._goal != goal:
                return  # paused or redirected since it was taken
            self._moving_to = goal
        try:
            pose = self.robot.move_base(goal.spot.x, goal.spot.y, goal.limits)
        except RobotBusyError:
            self._stop.wait(self._poll_s)
            return
        except RobotUnavailableError:
            return  # the loop reconnects, then moves again
        except RobotError as exc:
            with self._changed:
                self._failed = (goal.spot, str(exc))
            return
        finally:
            with self._changed:
                self._moving_to = None
        with self._changed:
            self._arrived, self._failed = goal.spot, None
            self._position = Spot(pose.x, pose.y)

    def _forget(self) -> None:
        """A lost connection: the robot may have been moved by hand since it arrived, and a
        recording under way is broken (it is ended, stiffness restored, on reconnection)."""
        with self._changed:
            self._arrived = self._failed = self._position = None
            self._note(RecordingLost.CONNECTION)

    def _watch(self) -> None:
        """Read the base's position every ``poll_s``; stop the base when told to halt."""
        while not self._stop.is_set():
            with self._changed:
                self._changed.wait_for(lambda: self._halt or self._stop.is_set(), self._poll_s)
                halt, self._halt = self._halt, False
            if halt:
                self.robot.stop_move()
            elif self.robot.state not in _LOST:
                self._read_position()

    def _read_position(self) -> None:
        try:
            pose = self.robot.base_position()
        except RobotError:
            return
        with self._changed:
            if self.robot.state not in _LOST:
                self._position = Spot(pose.x, pose.y)
