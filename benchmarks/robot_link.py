"""The price of reaching the station's robot from a worker of ``serve --workers K``.

A worker asks its parent's desk over a Unix socket (:mod:`demoshape.station.link`) on
every session read and throw. This times that round trip the way a worker makes it: the desk
and its host run in a spawned child process (the parent's role), and ``--callers`` threads
of this process (a worker's thread pool and event loop) each call ``attend`` back to back,
``--calls`` times, through one :class:`RemoteDesk`. The same calls on the desk in this
process (what one server process does) are timed beside them. Two desks: none attached (what
every worker pays: its flag says so, and it asks nothing), and the simulated Pepper attached
over qi (``--robot``, a separate ``demoshape robot simulate`` process), whose ``attend``
follows the session and reads the station's state without calling the robot.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/robot_link.py \
        [--callers 1,8] [--calls 2000] [--robot] [--json]
"""

from __future__ import annotations

import argparse
import ctypes
import json
import multiprocessing
import statistics
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing.connection import Connection
from typing import Any

from demoshape.settings import Settings
from demoshape.station import attachment
from demoshape.station.desk import Attendance, LocalDesk, RobotDesk
from demoshape.station.link import DeskHost, LinkAddress, RemoteDesk
from demoshape.station.orders import Spot

SESSION = Attendance(1, 1, None, True, Spot(1.5), False)


def _host(url: str | None, pipe: Connection) -> None:
    """The parent's role: a desk (with the robot at ``url``, if any) served until told."""
    desk = _desk(url)
    host = DeskHost(desk)
    host.start()
    # The flag in shared memory cannot go through a pipe: the caller makes its own copy.
    address = host.address
    pipe.send((address.path, address.authkey, bool(address.robot_in_use.value), address.run))
    pipe.recv()
    host.stop()
    desk.close()


def _desk(url: str | None) -> LocalDesk:
    """A desk, with the robot at ``url`` attached and connected (if any)."""
    desk = LocalDesk(attachment.connector(Settings()))
    if url is not None:
        desk.attach(url)
        deadline = time.monotonic() + 60
        while desk.attached().state != "connected":
            assert time.monotonic() < deadline, "the simulated robot did not connect"
            time.sleep(0.05)
    return desk


@contextmanager
def _remote(url: str | None) -> Iterator[LinkAddress]:
    spawn = multiprocessing.get_context("spawn")
    ours, theirs = spawn.Pipe()
    process = spawn.Process(target=_host, args=(url, theirs))
    process.start()
    try:
        path, authkey, in_use, run = ours.recv()
        yield LinkAddress(path, authkey, multiprocessing.RawValue(ctypes.c_bool, in_use), run)
    finally:
        ours.send("stop")
        process.join(60)


def _times_us(desk: RobotDesk, callers: int, calls: int) -> list[float]:
    """Each ``attend``'s round trip (µs), ``callers`` threads released at once."""
    barrier = threading.Barrier(callers)
    times: list[float] = []
    lock = threading.Lock()

    def call() -> None:
        mine = []
        barrier.wait()
        for _ in range(calls):
            started = time.perf_counter()
            desk.attend(SESSION)
            mine.append((time.perf_counter() - started) * 1e6)
        with lock:
            times.extend(mine)

    threads = [threading.Thread(target=call) for _ in range(callers)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return times


def _row(desk_name: str, where: str, callers: int, times: list[float]) -> dict[str, Any]:
    ordered = sorted(times)
    return {
        "desk": desk_name,
        "where": where,
        "callers": callers,
        "calls": len(ordered),
        "p50_us": round(statistics.median(ordered), 1),
        "p99_us": round(ordered[int(0.99 * (len(ordered) - 1))], 1),
        "max_us": round(ordered[-1], 1),
    }


@contextmanager
def _simulated_robot() -> Iterator[str]:
    code = "from demoshape.cli import main; main()"
    args = ["robot", "simulate", "--listen", "tcp://127.0.0.1:0", "--speed", "1", "--json"]
    process = subprocess.Popen(
        [sys.executable, "-c", code, *args], stdout=subprocess.PIPE, text=True
    )
    assert process.stdout is not None
    text = ""
    for line in process.stdout:
        text += line
        if line.startswith("}"):
            break
    try:
        yield str(json.loads(text)["listening"])
    finally:
        process.terminate()
        process.wait(30)


def _measure(url: str | None, name: str, callers: list[int], calls: int) -> list[dict[str, Any]]:
    rows = []
    local = _desk(url)  # one desk at a time holds the robot
    for count in callers:
        rows.append(_row(name, "in process", count, _times_us(local, count, calls)))
    local.close()
    with _remote(url) as address:
        remote = RemoteDesk(address)
        for count in callers:
            _times_us(remote, count, 50)  # the pool's connections opened
            rows.append(_row(name, "worker -> parent", count, _times_us(remote, count, calls)))
        remote.close()
    return rows


def main() -> None:
    """Time ``attend`` over the link and in process; print a table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--callers", default="1,8")
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--robot", action="store_true", help="also with the simulated Pepper")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    callers = [int(c) for c in args.callers.split(",")]
    rows = _measure(None, "no robot", callers, args.calls)
    if args.robot:
        with _simulated_robot() as url:
            rows += _measure(url, "simulated Pepper", callers, args.calls)
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print("| desk | where | callers | calls | p50 | p99 | max |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['desk']} | {r['where']} | {r['callers']} | {r['calls']} | "
            f"{r['p50_us']} µs | {r['p99_us']} µs | {r['max_us']} µs |"
        )


if __name__ == "__main__":
    main()
