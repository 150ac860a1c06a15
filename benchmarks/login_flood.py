"""A station's throws during a login flood: the real server, 8 threads of wrong passwords.

Starts ``demoshape.web.server.serve`` (uvicorn, one process, the 3D page off) in a child process
on a fresh SQLite file, creates a ``paper-ballthrow`` study and, for each phase, enrols a
participant whose station submits ``--throws`` throws back to back (or ``--pace-s`` apart)
over one keep-alive connection, each a ``POST /api/participants/{id}/demonstrations`` with a
landing distance outside the valid area (so the session stays in familiarisation and every
throw is stored). Each round trip is timed.

Phases: ``quiet`` (no flood), then the floods of ``--floods``: ``admin`` (every flooding
thread sends wrong passwords for the admin, from one address: the rate limit answers most of
them with 429) and ``spray`` (every attempt a new username, which no per-username limit
catches: every attempt costs a password hash). The flooding threads (``--flooders``, 8) start
before the station and stop when it is done; each has its own keep-alive connection (stdlib
client: cheaper than httpx on a 2-core machine where the clients share the cores with the
server). The table gives the throws' p50, p99 (nearest rank) and max per phase, and the
flood's answers by status.

    .venv/bin/python benchmarks/login_flood.py [--throws 200] [--floods admin,spray] [--json]
"""

from __future__ import annotations

import argparse
import http.client
import json
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Any

from demoshape.client import connect, paths
from serving import TOKEN, running_server

OUTSIDE_VALID_AREA_M = 0.1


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
    """Threads sending wrong passwords until stopped; their answers counted by status."""

    def __init__(self, port: int, threads: int, kind: str) -> None:
        self.port = port
        self.kind = kind
        self.statuses: Counter[int] = Counter()
        self.stop = threading.Event()
        self.started = threading.Barrier(threads + 1)
        self._lock = threading.Lock()
        self._threads = [threading.Thread(target=self._run, args=(i,)) for i in range(threads)]
        self.seconds = 0.0
        self._began = 0.0

    def _username(self, index: int, attempt: int) -> str:
        return "admin" if self.kind == "admin" else f"nobody-{index}-{attempt}"

    def _run(self, index: int) -> None:
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
        attempt = 0
        try:
            while not self.stop.is_set():
                body = {"username": self._username(index, attempt), "password": f"x{attempt}"}
                if attempt == 0:
                    connection.request(
                        "POST", paths.LOGIN, json.dumps(body), {"Content-Type": "application/json"}
                    )
                    self.started.wait()
                    response = connection.getresponse()
                    status, _ = response.status, response.read()
                else:
                    status, _ = _post(connection, paths.LOGIN, body, token=False)
                with self._lock:
                    self.statuses[status] += 1
                attempt += 1
        finally:
            connection.close()

    def __enter__(self) -> Flood:
        self._began = time.perf_counter()
        for thread in self._threads:
            thread.start()
        self.started.wait()
        return self

    def __exit__(self, *_: object) -> None:
        self.stop.set()
        for thread in self._threads:
            thread.join()
        self.seconds = time.perf_counter() - self._began


def station(port: int, pid: int, throws: int, pace_s: float) -> list[float]:
    """``throws`` throws of participant ``pid``; each round trip in ms."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    timings = []
    try:
        for _ in range(throws):
            if pace_s > 0:
                time.sleep(pace_s)
            body = {"landing_distance_m": OUTSIDE_VALID_AREA_M}
            started = time.perf_counter()
            status, data = _post(connection, paths.demonstrations(pid), body, token=True)
            timings.append((time.perf_counter() - started) * 1000)
            if status != 201:
                raise SystemExit(f"a throw failed: {status} {data!r}")
    finally:
        connection.close()
    return timings


def percentile(sorted_ms: list[float], q: float) -> float:
    """Nearest-rank percentile ``q`` (0-100) of sorted values."""
    rank = max(1, -(-int(q * len(sorted_ms)) // 100))
    return sorted_ms[rank - 1]


def run_phase(
    port: int, study_id: int, flood: str | None, args: argparse.Namespace
) -> dict[str, Any]:
    """One phase: a new participant's throws, with ``flood`` running meanwhile (or none)."""
    with connect(f"http://127.0.0.1:{port}", TOKEN) as api:
        pid = int(api.enrol(study_id)["id"])
        if flood is None:
            timings = station(port, pid, args.throws, args.pace_s)
            statuses: Counter[int] = Counter()
            seconds = 0.0
        else:
            with Flood(port, args.flooders, flood) as running:
                timings = station(port, pid, args.throws, args.pace_s)
            statuses, seconds = running.statuses, running.seconds
        stored = len(api.demonstrations(pid))
    ordered = sorted(timings)
    return {
        "phase": flood or "quiet",
        "throws": len(timings),
        "stored": stored,
        "p50_ms": round(percentile(ordered, 50), 1),
        "p99_ms": round(percentile(ordered, 99), 1),
        "max_ms": round(ordered[-1], 1),
        "flood_statuses": dict(sorted(statuses.items())),
        "flood_per_s": round(sum(statuses.values()) / seconds, 1) if seconds else 0.0,
    }


def _render(line: dict[str, Any]) -> str:
    answers = ", ".join(f"{n} x {s}" for s, n in line["flood_statuses"].items()) or "-"
    return (
        f"| {line['phase']} | {line['throws']} ({line['stored']} stored) | {line['p50_ms']} ms "
        f"| {line['p99_ms']} ms | {line['max_ms']} ms | {answers} | {line['flood_per_s']}/s |"
    )


def main() -> None:
    """Run the phases on one server and print the table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=200, help="throws per phase")
    parser.add_argument("--flooders", type=int, default=8)
    parser.add_argument("--floods", default="admin,spray", help="admin, spray or both")
    parser.add_argument("--pace-s", type=float, default=0.0, help="pause before each throw")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    floods = [kind for kind in args.floods.split(",") if kind]
    if not set(floods) <= {"admin", "spray"}:
        parser.error("--floods takes admin and spray")
    with tempfile.TemporaryDirectory() as folder, running_server(Path(folder)) as (port, _):
        with connect(f"http://127.0.0.1:{port}", TOKEN) as api:
            study_id = int(api.create_study("paper-ballthrow")["id"])
        lines = [run_phase(port, study_id, kind, args) for kind in [None, *floods]]
    if args.json:
        print(json.dumps(lines, indent=2))
        return
    print("| phase | throws | p50 | p99 | max | flood's answers | flood rate |")
    print("|---|---|---|---|---|---|---|")
    for line in lines:
        print(_render(line))


if __name__ == "__main__":
    main()
