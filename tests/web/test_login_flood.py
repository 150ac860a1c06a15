"""A login flood does not stall the stations: a real server on SQLite, 8 threads of wrong
passwords, and a station throwing meanwhile.

The flood is half on the admin's name and half on unknown names, so both the rate limit and
the one-hash-at-a-time lock are at work. The station makes a fixed number of throws (outside
the valid area, so it stays in familiarisation and every throw is stored) back to back.
The p99 threshold is loose for a loaded 2-core machine; before the fix the hashes ran inside
the write lock and the station's throws took hundreds of milliseconds.
"""

from __future__ import annotations

import http.client
import json
import threading
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from demoshape.client import connect, paths
from support.api import TOKEN
from support.server import Server

FLOODERS = 8
THROWS = 100
P99_LIMIT_MS = 100.0
OUTSIDE_VALID_AREA_M = 0.1


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    """A real server on a fresh SQLite file."""
    running = Server(tmp_path)
    running.start()
    yield running
    running.stop()


def _post(
    connection: http.client.HTTPConnection, path: str, body: dict[str, Any], token: bool
) -> tuple[int, bytes]:
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {TOKEN}"
    connection.request("POST", path, json.dumps(body), headers)
    response = connection.getresponse()
    return response.status, response.read()


class Flood:
    """``FLOODERS`` threads sending wrong passwords until stopped, counting the statuses."""

    def __init__(self, port: int) -> None:
        self.port = port
        self.statuses: Counter[int] = Counter()
        self.stop = threading.Event()
        self.sent = threading.Barrier(FLOODERS + 1)
        self._lock = threading.Lock()
        self._threads = [
            threading.Thread(target=self._run, args=(i,), daemon=True) for i in range(FLOODERS)
        ]

    def _run(self, index: int) -> None:
        username = "admin" if index % 2 == 0 else f"nobody-{index}"
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        attempt = 0
        try:
            while not self.stop.is_set():
                body = {"username": username, "password": f"wrong-{index}-{attempt}"}
                status, _ = _post(connection, paths.LOGIN, body, token=False)
                if attempt == 0:
                    self.sent.wait()
                with self._lock:
                    self.statuses[status] += 1
                attempt += 1
        finally:
            connection.close()

    def __enter__(self) -> Flood:
        for thread in self._threads:
            thread.start()
        self.sent.wait()
        return self

    def __exit__(self, *_: object) -> None:
        self.stop.set()
        for thread in self._threads:
            thread.join(timeout=60)


def _station(port: int, pid: int) -> list[float]:
    """``THROWS`` throws back to back; each round trip's milliseconds."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    timings = []
    try:
        for _ in range(THROWS):
            started = time.perf_counter()
            status, data = _post(
                connection,
                paths.demonstrations(pid),
                {"landing_distance_m": OUTSIDE_VALID_AREA_M},
                token=True,
            )
            timings.append((time.perf_counter() - started) * 1000)
            assert status == 201, data
    finally:
        connection.close()
    return timings


def _p99(timings: list[float]) -> float:
    ordered = sorted(timings)
    return ordered[max(0, -(-99 * len(ordered) // 100) - 1)]


@pytest.mark.solo
def test_a_login_flood_does_not_stall_a_station(server: Server) -> None:
    with connect(server.url, TOKEN) as api:
        study_id = int(api.create_study("paper-ballthrow")["id"])
        pid = int(api.enrol(study_id)["id"])
        with Flood(server.port) as flood:
            timings = _station(server.port, pid)
        exported = api.export(study_id, "json")
    stored = [d for p in exported["participants"] for d in p["demonstrations"]]
    assert len(stored) == THROWS
    assert set(flood.statuses) <= {401, 429, 503}, flood.statuses
    assert flood.statuses[429] > 0, flood.statuses
    assert _p99(timings) < P99_LIMIT_MS, (sorted(timings)[-5:], flood.statuses)
