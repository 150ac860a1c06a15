"""The simulated Pepper's parts without qi or a process.

Its base and arm motions, its clock (stepped or at a speed factor), and ``demoshape robot
simulate``'s refusals of bad input.
"""

from __future__ import annotations

import socket
import threading

import numpy as np
import pytest
from typer.testing import CliRunner

from demoshape.cli import app
from demoshape.sim.naoqi.clock import SimClock
from demoshape.sim.naoqi.motion import BASE_SPEED_M_S, BASE_TURN_RAD_S, ArmMotion, BaseMove


def test_a_base_move_goes_at_the_speed_limit_and_ends_exactly_at_the_target() -> None:
    move = BaseMove.towards(np.zeros(3), np.array([0.7, 0.0, 0.0]), t0=1.0)
    assert move.t1 == pytest.approx(1.0 + 0.7 / BASE_SPEED_M_S)
    np.testing.assert_allclose(move.at(1.0 + 0.35 / BASE_SPEED_M_S), [0.35, 0.0, 0.0])
    assert move.at(move.t1 + 5).tolist() == [0.7, 0.0, 0.0]
    turn = BaseMove.towards(np.zeros(3), np.array([0.0, 0.0, 1.5]), t0=0.0)
    assert turn.t1 == pytest.approx(1.5 / BASE_TURN_RAD_S)


def test_an_arm_motion_holds_its_ends() -> None:
    motion = ArmMotion(np.array([1.0, 2.0]), np.array([[0.0] * 6, [1.0] * 6]))
    assert motion.at(0.0).tolist() == [0.0] * 6
    assert motion.at(1.5).tolist() == [0.5] * 6
    assert motion.at(9.0).tolist() == [1.0] * 6


def test_a_stepped_clock_moves_only_when_advanced_and_wakes_its_waiters() -> None:
    clock = SimClock(stepped=True)
    arrived: list[bool] = []
    waiter = threading.Thread(target=lambda: arrived.append(clock.wait_until(2.0, lambda: False)))
    waiter.start()
    clock.advance(1.0)
    assert clock.now() == 1.0 and not arrived
    clock.advance(1.0)
    waiter.join(5)
    assert arrived == [True]
    with pytest.raises(ValueError):
        clock.advance(-1.0)
    with pytest.raises(ValueError):
        SimClock().advance(1.0)


def test_a_cancelled_wait_returns_false() -> None:
    clock = SimClock(stepped=True)
    cancelled = threading.Event()
    result: list[bool] = []
    waiter = threading.Thread(target=lambda: result.append(clock.wait_until(5.0, cancelled.is_set)))
    waiter.start()
    cancelled.set()
    clock.wake()
    waiter.join(5)
    assert result == [False]


def test_simulate_refuses_a_port_in_use() -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        url = f"tcp://127.0.0.1:{taken.getsockname()[1]}"
        result = CliRunner().invoke(app, ["robot", "simulate", "--listen", url])
    assert result.exit_code == 2 and "cannot listen" in result.stderr


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--listen", "tcps://127.0.0.1:0"], "tcps"),
        (["--listen", "tcp://127.0.0.1:99999"], "port from 0 to 65535"),
        (["--listen", "tcp://127.0.0.1"], "port from 0 to 65535"),
        (["--start-pose", "1,2"], "x,y,theta"),
        (["--speed", "0"], "speed"),
    ],
)
def test_simulate_refuses_bad_arguments_on_one_line(arguments: list[str], message: str) -> None:
    result = CliRunner().invoke(app, ["robot", "simulate", *arguments])
    assert result.exit_code == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_real_clock_runs_at_its_speed_factor() -> None:
    seconds = [100.0]
    clock = SimClock(speed=20.0, monotonic=lambda: seconds[0])
    seconds[0] += 0.5
    assert clock.now() == pytest.approx(10.0)
    with pytest.raises(ValueError):
        SimClock(speed=0.0)
