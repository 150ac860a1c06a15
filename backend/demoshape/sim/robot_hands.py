"""``simulate-study --robot``: the experimenter's and the teacher's hands at the station.

``simulate-study --robot``: the experimenter's and the teacher's hands at a station whose
server drives the simulated Pepper.

The server moves the robot (``DEMOSHAPE_ROBOT_URL``) and records it; what a person would do
comes from here, through the simulated robot's test service (``DemoshapeSimulation``, over
qi): wait until the session shows the robot arrived at the instruction, press record, move
the compliant arm through the simulated teacher's joint trajectory (``teach``), press stop,
then type the landing. The throw is sent without a trajectory, so the stored one is the
recording the server made. With a stepped clock (``robot simulate --stepped-clock``) time
moves only from here, in small steps, each waiting for the recording to take a sample: the
recording then follows the teacher's path whatever the machine's load, at the price of a
fraction of a second per throw.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from numpy.typing import NDArray

from demoshape.client import ApiClient
from demoshape.robot.qi_runtime import new_session

TEACH_S = 1.0
"""Simulated seconds a teacher takes over one kinesthetic demonstration."""
TEACH_STEPS = 10
"""Steps of a stepped clock over a demonstration (each waits for a recording's sample)."""
ARRIVAL_STEP_S = 0.1
"""Simulated seconds a stepped clock moves between two reads of the session."""
WAIT_S = 60.0
"""How long to wait (in real time) for the robot to arrive or the recording to sample."""


class RobotHandsError(RuntimeError):
    """The simulated robot could not be reached, or did not do what the station expected."""


def _until(condition: Callable[[], bool], what: str, step: Callable[[], None]) -> None:
    """Call ``step`` until ``condition()`` holds; :class:`RobotHandsError` after ``WAIT_S``."""
    deadline = time.monotonic() + WAIT_S
    while not condition():
        if time.monotonic() > deadline:
            raise RobotHandsError(f"{what} did not happen within {WAIT_S:g} s")
        step()


class RobotHands:
    """The simulated robot's test service at ``url``, as a station's people use the robot."""

    def __init__(self, url: str) -> None:
        self.url = url
        self._session = new_session()
        try:
            self._session.connect(url)
            self._test: Any = self._session.service("DemoshapeSimulation")
            self.stepped = self._probe_stepped()
        except RuntimeError as exc:
            self._session.close()
            raise RobotHandsError(
                f"cannot reach the simulated robot's test service at {url}: {exc}"
            ) from None

    def _probe_stepped(self) -> bool:
        """Whether the robot's clock is stepped (a real clock refuses to be advanced)."""
        try:
            self._test.advance(0.0)
        except RuntimeError:
            return False
        return True

    def close(self) -> None:
        """Close the qi session."""
        self._session.close()

    def __enter__(self) -> RobotHands:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def _tick(self, seconds: float) -> None:
        if self.stepped:
            self._test.advance(seconds)
        else:
            time.sleep(0.02)  # real time: the robot moves on its own

    def arrived(self, api: ApiClient, participant_id: int) -> dict[str, Any]:
        """The session once its robot stands at the instruction's position."""
        seen: dict[str, Any] = {}

        def there() -> bool:
            seen.update(api.session(participant_id))
            robot = seen["robot"]
            if robot is None:
                raise RobotHandsError("the server has no robot attached (DEMOSHAPE_ROBOT_URL)")
            return bool(robot["state"] == "arrived")

        _until(there, "the robot's arrival", lambda: self._tick(ARRIVAL_STEP_S))
        return seen

    def demonstrate(self, api: ApiClient, participant_id: int, joints: NDArray[Any]) -> None:
        """Record, move the compliant arm through ``joints`` (30 x 6) as a teacher, stop."""
        api.recording(participant_id, True)
        self._test.teach(joints.tolist(), TEACH_S)
        steps = TEACH_STEPS if self.stepped else 1
        for _ in range(steps + 1):  # the last step lets the arm rest at the end
            self._sampled()
            if self.stepped:
                self._test.advance(TEACH_S / steps)
            else:
                time.sleep(TEACH_S)
        self._sampled()
        api.recording(participant_id, False)

    def _sampled(self) -> None:
        """Wait until the recording has read the arm once more."""
        before = int(self._test.angle_reads())
        _until(
            lambda: int(self._test.angle_reads()) > before,
            "a recording's sample",
            lambda: time.sleep(0.005),
        )
