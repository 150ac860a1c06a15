"""The robot's commands: ``robot simulate`` serves the simulated Pepper over qi.

The robot: ``robot simulate`` serves the simulated Pepper over qi for the adapter's tests
and for trying the app without a robot.
"""

from __future__ import annotations

import signal
import threading
from typing import Annotated

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, usage_errors


def _pose(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        x, y, theta = (float(p) for p in parts)
    except ValueError:
        raise UsageError("--start-pose is x,y,theta (metres, metres, radians)") from None
    return x, y, theta


def robot_simulate(
    listen: Annotated[
        str, typer.Option("--listen", help="tcp://HOST:PORT to serve on (port 0: any free one).")
    ] = "tcp://127.0.0.1:9559",
    stepped_clock: Annotated[
        bool,
        typer.Option(
            "--stepped-clock",
            help="Simulated time moves only by DemoshapeSimulation.advance (for tests).",
        ),
    ] = False,
    speed: Annotated[
        float, typer.Option("--speed", help="How much faster than real time a real clock runs.")
    ] = 1.0,
    start_pose: Annotated[
        str, typer.Option("--start-pose", help="The base's odometry pose at start: x,y,theta.")
    ] = "0,0,0",
    arm_stiffness: Annotated[
        float,
        typer.Option(
            "--arm-stiffness",
            min=0.0,
            max=1.0,
            help="The right arm's stiffness at start (0: compliant, as an arm a network loss "
            "left so during a recording; for tests).",
        ),
    ] = 1.0,
    as_json: JsonOption = False,
) -> None:
    """Serve the simulated Pepper (ALMotion, ALTextToSpeech, ALRobotPosture and the test
    service DemoshapeSimulation) on a local qi session until interrupted.

    Once it listens it prints the URL it listens on (with ``--json``: a JSON object, and
    nothing else on stdout: libqi's log is silenced).
    """
    from demoshape.sim.naoqi.clock import SimClock
    from demoshape.sim.naoqi.server import serve

    stop = threading.Event()
    with usage_errors():
        clock = SimClock(stepped=stepped_clock, speed=speed)
        pose = _pose(start_pose)

        def ready(url: str) -> None:
            for number in (signal.SIGINT, signal.SIGTERM):
                signal.signal(number, lambda *_: stop.set())
            clock_kind = "stepped" if stepped_clock else "real"
            result = {"listening": url, "clock": clock_kind, "speed": speed}
            emit(result, as_json, lambda r: f"simulated Pepper on {r['listening']}")

        serve(listen, clock, ready, stop, pose, arm_stiffness)
