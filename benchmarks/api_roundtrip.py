"""Submit-and-next round trip against a real uvicorn server, 8 participants at once.

Starts ``demoshape.web.server.serve`` in a child process on a fresh SQLite file (the embedded
default, WAL, synchronous=NORMAL) on a free loopback port, enrols the participants of a
``paper-ballthrow`` study and lets each participant's thread submit throws until the whole
session is done (the questionnaire and the end of familiarisation are not timed). Prints the
p50 and p99 of ``POST /api/participants/{id}/demonstrations`` and exits 1 if p99 >= 25 ms.
Also prints the CPU time the server and this client spent per timed submission (their other
requests included; the server's is read from ``/proc``, so only on Linux): on a 2-core machine
the two share the cores.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/api_roundtrip.py \
        [--participants 8] [--think-ms 0]
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import random
import resource
import statistics
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from demoshape.client import connect, paths
from support.api import TOKEN
from support.server import running_server

FLOOR_P99_MS = 25.0


def _server_cpu_s(pid: int) -> float | None:
    """User + system CPU seconds of process ``pid`` so far (``None`` without ``/proc``)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _client_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


class _Connection:
    """A keep-alive HTTP/1.1 connection for the timed sessions, on the client's paths.

    The stdlib client rather than ``demoshape.client``'s httpx: this client's CPU is taken from
    the server's on 2 cores, and httpx spends about three times as much a request.
    """

    def __init__(self, port: int) -> None:
        self._http = http.client.HTTPConnection("127.0.0.1", port)
        self._headers = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}

    def call(
        self, method: str, path: str, body: Any = None, headers: dict[str, str] | None = None
    ) -> Any:
        payload = None if body is None else json.dumps(body)
        self._http.request(method, path, payload, self._headers | (headers or {}))
        response = self._http.getresponse()
        data = response.read()
        if response.status >= 400:
            raise RuntimeError(f"{method} {path}: {response.status} {data!r}")
        return json.loads(data)

    def close(self) -> None:
        self._http.close()


def _participant(
    connection: _Connection, pid: int, token: str, seed: int, think_s: float
) -> list[float]:
    """Run one whole session; returns the timed round trips in milliseconds.

    ``think_s`` is a pause (uniform in [0, 2 think_s]) before each throw, as an experimenter
    measuring a throw would leave; 0 submits back to back.
    """
    rng = random.Random(seed)
    timings: list[float] = []
    session = connection.call("GET", paths.session(pid))
    state, instruction = session["state"], session["next"]
    k = 0
    while state != "done":
        if state == "familiarisation":
            connection.call("POST", paths.familiarisation_end(pid))
        elif state == "questionnaire":
            items = connection.call("GET", paths.questionnaire(token))["items"]
            answers = {item["id"]: rng.randint(1, 5) for item in items}
            connection.call("POST", paths.questionnaire(token), {"answers": answers})
        else:
            bounds = instruction.get("target_interval_m") or [0.3, 1.5]
            distance = round(rng.uniform(bounds[0] - 0.1, bounds[1] + 0.1), 3)
            if think_s > 0:
                time.sleep(rng.uniform(0, 2 * think_s))
            started = time.perf_counter()
            body = connection.call(
                "POST",
                paths.demonstrations(pid),
                {"landing_distance_m": distance},
                {"Idempotency-Key": f"{pid}-{k}"},
            )
            timings.append((time.perf_counter() - started) * 1000)
            k += 1
            state, instruction = body["state"], body["next"]
            continue
        session = connection.call("GET", paths.session(pid))
        state, instruction = session["state"], session["next"]
    return timings


def main() -> None:
    """Run the benchmark and print the result."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=8)
    parser.add_argument(
        "--think-ms", type=float, default=0.0, help="mean pause before each throw (0: none)"
    )
    args = parser.parse_args()
    with (
        tempfile.TemporaryDirectory() as tmp,
        running_server(Path(tmp), viz_port=None) as server,
    ):
        port = server.port
        with connect(server.url, TOKEN) as admin:
            study = admin.create_study("paper-ballthrow")
            people = [admin.enrol(study["id"]) for _ in range(args.participants)]
        results: list[list[float]] = [[] for _ in people]
        barrier = threading.Barrier(len(people))

        def run(index: int) -> None:
            person = people[index]
            token = paths.questionnaire_token(person["questionnaire_url"])
            connection = _Connection(port)
            try:
                connection.call("GET", paths.HEALTH)
                barrier.wait()
                results[index] = _participant(
                    connection, person["id"], token, index, args.think_ms / 1000
                )
            finally:
                connection.close()

        threads = [threading.Thread(target=run, args=(i,)) for i in range(len(people))]
        server_before, client_before = _server_cpu_s(server.pid), _client_cpu_s()
        started = time.perf_counter()
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        elapsed = time.perf_counter() - started
        server_after, client_after = _server_cpu_s(server.pid), _client_cpu_s()
    timings = sorted(t for per in results for t in per)
    p50 = statistics.median(timings)
    p99 = timings[min(len(timings) - 1, round(0.99 * (len(timings) - 1)))]
    per_submission = 1000 / len(timings)
    server_cpu = (
        "n/a"
        if server_before is None or server_after is None
        else f"{(server_after - server_before) * per_submission:.2f}ms"
    )
    print(
        f"participants={len(people)} think={args.think_ms:g}ms submissions={len(timings)} "
        f"wall={elapsed:.1f}s load={os.getloadavg()[0]:.1f} "
        f"p50={p50:.1f}ms p99={p99:.1f}ms max={timings[-1]:.1f}ms "
        f"cpu/submission: server={server_cpu} "
        f"client={(client_after - client_before) * per_submission:.2f}ms"
    )
    if p99 >= FLOOR_P99_MS:
        raise SystemExit(f"p99 {p99:.1f} ms is not under the {FLOOR_P99_MS:g} ms floor")


if __name__ == "__main__":
    main()
