"""What refusing bad input costs a real uvicorn server, and what the largest accepted study costs.

Starts the server on a fresh SQLite file and times, on one keep-alive connection, each kind of
request the API refuses: protocols whose interval would make millions of intervals (10^7, 1e-8
m, 5e-324 m), a 2 MiB body to an unknown questionnaire token, 1 MiB of a body streamed in
chunks, and a body without a token; then, for several numbers of intervals, the largest study
the exact planner still accepts (the most throws under ``MAX_EXACT_WORK``, solved in the
request). Prints the median and the worst of ``--repeat`` runs of each refusal; exits 1 when
one's worst takes 50 ms or more, or an accepted study 2 s or more.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/refusals.py [--repeat 20]
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from demoshape.client import paths
from demoshape.services.planners import MAX_EXACT_WORK
from demoshape.study.protocol import paper_ballthrow
from support.api import TOKEN
from support.server import running_server

FLOOR_REFUSAL_MS = 50.0
FLOOR_ACCEPTED_S = 2.0
AUTH = {"Authorization": f"Bearer {TOKEN}"}
JSON = {"Content-Type": "application/json"}


def _protocol(low: float, high: float, interval: float, blocks: int, counts: list[int]) -> str:
    protocol = paper_ballthrow().model_dump(mode="json")
    protocol["feature"] |= {"low": low, "high": high, "interval": interval, "plausible_max": 100}
    protocol["target"] = {"kind": "counts", "counts": counts}
    protocol["demonstrations_per_block"] = blocks
    return json.dumps({"protocol": protocol})


def _largest_exact(n: int) -> int:
    """The most throws a block of ``n`` intervals may have for the exact planner."""
    return max(t for t in range(1, 101) if math.comb(n + t, n) * n <= MAX_EXACT_WORK)


def _timed(connection: http.client.HTTPConnection, send: Callable[[], None], status: int) -> float:
    start = time.perf_counter()
    send()
    response = connection.getresponse()
    response.read()
    elapsed = time.perf_counter() - start
    if response.status != status:
        raise SystemExit(f"expected {status}, got {response.status}")
    return elapsed


def _chunked(connection: http.client.HTTPConnection, size: int) -> Callable[[], None]:
    def send() -> None:
        connection.putrequest("POST", paths.STUDIES)
        for name, value in (AUTH | JSON | {"Transfer-Encoding": "chunked"}).items():
            connection.putheader(name, value)
        connection.endheaders()
        block = b" " * 65_536
        for _ in range(size // len(block)):
            connection.send(b"%x\r\n%s\r\n" % (len(block), block))
        connection.send(b"0\r\n\r\n")

    return send


Cases = dict[str, tuple[Callable[[], None], int]]


def _refusals(connection: http.client.HTTPConnection) -> Cases:
    many = _protocol(0.0, 1.0, 1e-7, 12, [12])
    tiny = _protocol(0.3, 1.5, 1e-8, 12, [12])
    denormal = _protocol(0.3, 1.5, 5e-324, 12, [12])
    big = b" " * (2 << 20)

    def post(
        body: str | bytes, headers: dict[str, str], path: str = paths.STUDIES
    ) -> Callable[[], None]:
        return lambda: connection.request("POST", path, body, headers)

    unknown = paths.questionnaire("unknown-token-0000")
    return {
        "10^7 intervals": (post(many, AUTH | JSON), 422),
        "interval 1e-8 m": (post(tiny, AUTH | JSON), 422),
        "interval 5e-324 m": (post(denormal, AUTH | JSON), 422),
        "2 MiB to an unknown token": (post(big, JSON, unknown), 413),
        "malformed body, no token": (post(b"{not json", JSON), 401),
        "chunked 1 MiB + 64 KiB": (_chunked(connection, (1 << 20) + 65_536), 413),
    }


def main() -> None:
    """Time each refusal and the largest accepted study; exit 1 past a floor."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    failed = False
    with tempfile.TemporaryDirectory() as scratch, running_server(Path(scratch)) as server:
        connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=60)
        for name, (send, status) in _refusals(connection).items():
            times = [_timed(connection, send, status) * 1000 for _ in range(args.repeat)]
            if status == 413:  # the server closes a connection whose body it did not read
                connection.close()
            worst = max(times)
            failed |= worst >= FLOOR_REFUSAL_MS
            print(
                f"{name:28} {status}  median {statistics.median(times):7.2f} ms  "
                f"worst {worst:7.2f} ms"
            )
        for n in (6, 10, 20, 50, 100):
            t = _largest_exact(n)
            body = _protocol(0.0, n * 0.1, 0.1, t, [t] + [0] * (n - 1))
            start = time.perf_counter()
            connection.request("POST", paths.STUDIES, body, AUTH | JSON)
            status = connection.getresponse()
            status.read()
            elapsed = time.perf_counter() - start
            failed |= status.status != 201 or elapsed >= FLOOR_ACCEPTED_S
            states = math.comb(n + t, n)
            print(
                f"exact study N = {n:3}, T = {t:3} ({states:,} vectors): {status.status} "
                f"in {elapsed:.2f} s"
            )
    raise SystemExit(1 if failed else 0)


if __name__ == "__main__":
    main()
