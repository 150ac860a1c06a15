"""A station and the health check during login floods: waves of 120 concurrent wrong logins.

Starts ``demoshape.web.server.serve`` (uvicorn, the 3D page off, passwords at the default OWASP
cost) in a child process, on a fresh SQLite file (one process) or, with ``--backend
postgresql``, on a fresh database of a throwaway PostgreSQL cluster served by ``--workers 2``.
A ``paper-ballthrow`` study is created, and each phase enrols a participant whose station, on
one keep-alive connection, posts a throw (outside the valid area, so every throw is stored)
every 200 ms and reads its session after each; a prober asks ``GET /api/health`` every 500 ms
on a new connection (as a health check does, and reaching either worker). Each round trip is
timed; any answer other than 201 / 200, or none within 10 s, is an error.

Phases, on one server: ``quiet`` (no flood), ``one address`` (4 waves of 120 concurrent wrong
logins, 2.5 s apart, each a new username, all from 127.0.0.1) and ``many addresses`` (the
same, each login from an address of its own, 127.1.x.y: no rate limit applies, so only the
password checks' queue stands between the flood and the cores). Every flooding login is its
own connection (asyncio streams, one client thread); its answer, status and ``Retry-After``
are counted. The table gives, per phase, the station's throws and session reads (p50, p99 by
nearest rank, max), the health check's max, the errors, and the flood's answers.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/login_flood.py \
        [--backend postgresql] [--json]
"""

from __future__ import annotations

import argparse
import asyncio
import http.client
import json
import os
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from demoshape.client import connect, paths
from support.api import TOKEN
from support.postgres import throwaway_cluster
from support.server import running_server

OUTSIDE_VALID_AREA_M = 0.1
WAVES, PER_WAVE, WAVE_GAP_S = 4, 120, 2.5
PACE_S, HEALTH_EVERY_S = 0.2, 0.5
SETTLE_S = 2.0  # the station runs alone this long before the flood and after it
TIMEOUT_S = 10.0


@dataclass
class Timings:
    """Round trips in ms by kind (``throw``, ``session``, ``health``) and the errors seen."""

    ms: dict[str, list[float]] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def add(self, kind: str, started: float, ok: bool, what: str) -> None:
        """Record one round trip that began at ``started`` (perf_counter)."""
        elapsed = (time.perf_counter() - started) * 1000
        with self.lock:
            self.ms.setdefault(kind, []).append(elapsed)
            if not ok:
                self.errors.append(f"{kind}: {what}")


def _request(
    connection: http.client.HTTPConnection, method: str, path: str, body: Any = None
) -> tuple[int, bytes]:
    headers = {"Authorization": f"Bearer {TOKEN}"}
    payload = None if body is None else json.dumps(body)
    if payload is not None:
        headers["Content-Type"] = "application/json"
    connection.request(method, path, payload, headers)
    response = connection.getresponse()
    return response.status, response.read()


def _timed(timings: Timings, kind: str, expected: int, call: Any) -> None:
    started = time.perf_counter()
    try:
        status, data = call()
    except (OSError, http.client.HTTPException) as exc:
        timings.add(kind, started, False, repr(exc))
        return
    timings.add(kind, started, status == expected, f"{status} {data[:200]!r}")


def station(port: int, pid: int, stop: threading.Event, timings: Timings) -> None:
    """A throw every ``PACE_S`` and a read of the session after each, until ``stop``."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=TIMEOUT_S)
    throw = {"landing_distance_m": OUTSIDE_VALID_AREA_M}
    began = time.monotonic()
    tick = 0
    try:
        while not stop.is_set():
            tick += 1
            stop.wait(max(0.0, began + tick * PACE_S - time.monotonic()))
            post = (connection, "POST", paths.demonstrations(pid), throw)
            _timed(timings, "throw", 201, lambda post=post: _request(*post))
            read = (connection, "GET", paths.session(pid))
            _timed(timings, "session", 200, lambda read=read: _request(*read))
    finally:
        connection.close()


def health(port: int, stop: threading.Event, timings: Timings) -> None:
    """``GET /api/health`` every ``HEALTH_EVERY_S`` on a new connection, until ``stop``."""
    while not stop.wait(HEALTH_EVERY_S):
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=TIMEOUT_S)
        try:
            _timed(timings, "health", 200, lambda c=connection: _request(c, "GET", paths.HEALTH))
        finally:
            connection.close()


async def _login(port: int, source: str, username: str) -> str:
    """One wrong login on its own connection: ``status`` or ``status Retry-After=n``."""
    body = json.dumps({"username": username, "password": "a wrong password"}).encode()
    head = (
        f"POST {paths.LOGIN} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n"
    )
    try:
        reader, writer = await asyncio.open_connection("127.0.0.1", port, local_addr=(source, 0))
        writer.write(head.encode() + body)
        answer = await asyncio.wait_for(reader.read(), 60)
        writer.close()
    except (OSError, TimeoutError) as exc:
        return type(exc).__name__
    lines = answer.decode(errors="replace").split("\r\n")
    status = lines[0].split(" ")[1] if lines[0] else "no answer"
    retry = [line.split(":", 1)[1].strip() for line in lines if line.lower().startswith("retry")]
    return f"{status} Retry-After={retry[0]}" if retry else status


async def _waves(port: int, spread: bool) -> list[str]:
    loop = asyncio.get_running_loop()
    began = loop.time()
    tasks = []
    for wave in range(WAVES):
        await asyncio.sleep(max(0.0, began + wave * WAVE_GAP_S - loop.time()))
        for index in range(PER_WAVE):
            n = wave * PER_WAVE + index
            source = f"127.1.{n // 250}.{n % 250 + 1}" if spread else "127.0.0.1"
            name = f"flood-{'spread' if spread else 'one'}-{n}"
            tasks.append(asyncio.create_task(_login(port, source, name)))
    return list(await asyncio.gather(*tasks))


@contextmanager
def _running(port: int, pid: int, timings: Timings) -> Iterator[None]:
    stop = threading.Event()
    threads = [
        threading.Thread(target=station, args=(port, pid, stop, timings)),
        threading.Thread(target=health, args=(port, stop, timings)),
    ]
    for thread in threads:
        thread.start()
    try:
        yield
    finally:
        stop.set()
        for thread in threads:
            thread.join()


def run_phase(port: int, study_id: int, flood: str | None) -> dict[str, Any]:
    """One phase: a new participant's station and the prober, with ``flood`` meanwhile."""
    timings = Timings()
    answers: Counter[str] = Counter()
    flood_s = 0.0
    with connect(f"http://127.0.0.1:{port}", TOKEN) as api:
        pid = int(api.enrol(study_id)["id"])
        with _running(port, pid, timings):
            time.sleep(SETTLE_S)
            started = time.perf_counter()
            if flood is None:
                time.sleep(WAVES * WAVE_GAP_S)
            else:
                answers.update(asyncio.run(_waves(port, flood == "many addresses")))
            flood_s = time.perf_counter() - started
            time.sleep(SETTLE_S)
        stored = len(api.demonstrations(pid))
    return _summary(flood or "quiet", timings, answers, flood_s, stored)


def percentile(sorted_ms: list[float], q: float) -> float:
    """Nearest-rank percentile ``q`` (0-100) of sorted values."""
    rank = max(1, -(-int(q * len(sorted_ms)) // 100))
    return sorted_ms[rank - 1]


def _summary(
    phase: str, timings: Timings, answers: Counter[str], flood_s: float, stored: int
) -> dict[str, Any]:
    line: dict[str, Any] = {"phase": phase, "stored": stored, "flood_s": round(flood_s, 1)}
    for kind, values in sorted(timings.ms.items()):
        ordered = sorted(values)
        line[kind] = {
            "n": len(ordered),
            "p50_ms": round(percentile(ordered, 50), 1),
            "p99_ms": round(percentile(ordered, 99), 1),
            "max_ms": round(ordered[-1], 1),
        }
    line["errors"] = timings.errors
    line["flood_answers"] = dict(sorted(answers.items()))
    return line


def _render(line: dict[str, Any]) -> str:
    def cell(kind: str) -> str:
        t = line.get(kind)
        return "-" if t is None else f"{t['p50_ms']} / {t['p99_ms']} / {t['max_ms']} ({t['n']})"

    answers = ", ".join(f"{n} x {s}" for s, n in line["flood_answers"].items()) or "-"
    return (
        f"| {line['phase']} | {cell('throw')} | {cell('session')} | "
        f"{line['health']['max_ms'] if 'health' in line else '-'} ms | {len(line['errors'])} | "
        f"{line['stored']} | {answers} | {line['flood_s']} s |"
    )


@contextmanager
def _server(backend: str, root: Path) -> Iterator[int]:
    if backend == "sqlite":
        with running_server(root) as server:
            yield server.port
        return
    with (
        throwaway_cluster(durable=True) as cluster,
        cluster.database() as url,
        running_server(root, url, workers=2) as server,
    ):
        yield server.port


def main() -> None:
    """Run the phases on one server and print the table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", choices=["sqlite", "postgresql"], default="sqlite")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    os.environ["DEMOSHAPE_PASSWORD_HASH_COST"] = "owasp"  # the default, whatever the shell says
    with tempfile.TemporaryDirectory() as folder, _server(args.backend, Path(folder)) as port:
        with connect(f"http://127.0.0.1:{port}", TOKEN) as api:
            study_id = int(api.create_study("paper-ballthrow")["id"])
        lines = [
            run_phase(port, study_id, kind) for kind in (None, "one address", "many addresses")
        ]
    if args.json:
        print(json.dumps(lines, indent=2))
        return
    print(
        "| phase | throw p50 / p99 / max (n) | session read | health max | errors | stored |"
        " flood | flood took |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for line in lines:
        print(_render(line))
    for line in lines:
        for error in line["errors"][:5]:
            print(f"{line['phase']}: {error}")


if __name__ == "__main__":
    main()
