"""A multi-station lab under load: 8 stations x 12 demonstrations, on SQLite or PostgreSQL.

Starts the real server (``demoshape.web.server.serve``, uvicorn, one process or ``--workers``
worker processes, the 3D page as ``--viz`` says, off by default) in a child process on a fresh
database, creates one ``paper-ballthrow`` study and enrols one participant per station. Each
station is a thread with its own keep-alive HTTP/1.1 connection (stdlib client) that runs its
participant through the first task's familiarisation (throws until 3 valid in a row) and the
first 12-demonstration block (natural or active, as counterbalancing gives it), the way the
station's operator would: every throw is one ``POST /api/participants/{id}/demonstrations`` with
the landing distance and the throw's 30 x 6 joint and hand trajectories, and the response
carries the next instruction. Every submission's round trip is timed (familiarisation and block,
invalid throws included).

Pacing: ``--pace-s`` is the mean time between a station's throws (each pause uniform in
[0.5, 1.5] x that, and the stations start at random offsets within one pause), like stations
where a person throws and the operator enters the distance; ``--pace-s 0`` submits back to back,
all stations released at once. ``--pace both`` runs both.

Databases (``--databases sqlite,postgres``; the runs alternate between them with the same
seed, so both get the same throws under the same machine load): SQLite is a fresh file per run
(the embedded default); PostgreSQL a fresh database per run, dropped afterwards, on the server
``--database-url`` names (its user must be allowed to create databases, for example
``postgresql+psycopg://u:p@host/postgres``) or, without it, on a throwaway cluster of Debian's
server programs (``/usr/lib/postgresql/*/bin``) with the default durability settings (fsync and
synchronous_commit on), run as the ``postgres`` user when started as root and removed afterwards.
The 3D page (``--viz off,closed,open``, comma-separated, alternating within each run like the
databases; default ``off``): ``off`` runs the server with ``DEMOSHAPE_VIZ_PORT=0``, ``closed``
with the page's process running and no page open, ``open`` with one page connected through
``/viz/`` for the whole run (``viz_page.OpenPage``: viser's WebSocket as the browser opens it,
every frame read). ``--workers 1,2`` alternates 1 and 2 worker processes within each run
(above 1 on PostgreSQL only; SQLite runs with 1). After each run every station's throws are
counted in the database: a run whose stored throws differ from its submissions fails. The
last lines are a table of all runs pooled (nearest-rank p99) with the throughput.

    # SQLite, both pacings:
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/station_load.py
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/station_load.py \
        --databases sqlite,postgres --runs 3
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/station_load.py \
        --database-url URL --pace back-to-back --json
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/station_load.py \
        --pace station --viz off,closed,open --runs 2
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/station_load.py \
        --databases postgres --workers 1,2 --stations 64
"""

from __future__ import annotations

import argparse
import http.client
import json
import random
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from demoshape.client import connect, paths
from process_times import cpu_seconds, run_queue_seconds
from station_report import describe, render
from support.api import TOKEN
from support.postgres import PostgresServer, throwaway_cluster
from support.server import running_server
from viz_page import OpenPage

VALID_AREA_M = (0.3, 1.5)
# --- the server and the stations ------------------------------------------------------------


class Connection:
    """A station's keep-alive HTTP/1.1 connection, on the client's paths.

    The stdlib client rather than ``demoshape.client``'s httpx: the stations' CPU is taken from
    the server's on 2 cores, and httpx spends about three times as much a request.

    uvicorn closes a connection idle for 5 s (its ``timeout_keep_alive``): after a longer pause
    the next request opens a new connection first, as a browser would (``reconnects`` counts
    them; the connect is part of that request's round trip).
    """

    IDLE_S = 4.5

    def __init__(self, port: int) -> None:
        self._http = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        self._headers = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}
        self._last = time.monotonic()
        self.reconnects = 0

    def call(
        self, method: str, path: str, body: Any = None, headers: dict[str, str] | None = None
    ) -> Any:
        payload = None if body is None else json.dumps(body)
        if time.monotonic() - self._last > self.IDLE_S:
            self._http.close()  # the next request connects again
            self.reconnects += 1
        self._http.request(method, path, payload, self._headers | (headers or {}))
        response = self._http.getresponse()
        data = response.read()
        self._last = time.monotonic()
        if response.status >= 400:
            raise RuntimeError(f"{method} {path}: {response.status} {data!r}")
        return json.loads(data)

    def close(self) -> None:
        self._http.close()


def _trajectory(rng: random.Random) -> dict[str, list[list[float]]]:
    def rows() -> list[list[float]]:
        return [[round(rng.uniform(-2, 2), 4) for _ in range(6)] for _ in range(30)]

    return {"joints": rows(), "hand_poses": rows()}


def _throw(rng: random.Random, instruction: dict[str, Any]) -> float:
    """A landing distance: about the interval asked for (the valid area in familiarisation)."""
    low, high = instruction.get("target_interval_m") or VALID_AREA_M
    if rng.random() < 0.1:  # a throw outside the valid area: stored, does not count
        return round(rng.choice([rng.uniform(0.05, 0.28), rng.uniform(1.55, 2.0)]), 3)
    return round(rng.uniform(low - 0.1, high + 0.1), 3)


@dataclass
class StationResult:
    """One station's timed submissions (ms) and how many were familiarisation throws."""

    timings: list[float]
    familiarisation: int
    block_state: str
    reconnects: int


def run_station(
    port: int, pid: int, seed: int, pace_s: float, trajectories: bool, start: threading.Barrier
) -> StationResult:
    """Familiarisation and the first block of participant ``pid`` over one connection."""
    rng = random.Random(seed)
    connection = Connection(port)
    timings: list[float] = []
    familiarisation = 0
    try:
        session = connection.call("GET", paths.session(pid))
        state, instruction = session["state"], session["next"]
        start.wait()
        if pace_s > 0:
            time.sleep(rng.uniform(0, pace_s))
        block_step: int | None = None
        k = 0
        while True:
            if state == "block" and block_step in (None, instruction["step_index"]):
                block_step = instruction["step_index"]
            elif state != "familiarisation" or block_step is not None:
                break  # the first block is complete (or the session left it)
            if pace_s > 0:
                time.sleep(rng.uniform(0.5 * pace_s, 1.5 * pace_s))
            body: dict[str, Any] = {"landing_distance_m": _throw(rng, instruction)}
            if trajectories:
                body["trajectory"] = _trajectory(rng)
            started = time.perf_counter()
            answer = connection.call(
                "POST",
                paths.demonstrations(pid),
                body,
                {"Idempotency-Key": f"station-{pid}-{k}"},
            )
            timings.append((time.perf_counter() - started) * 1000)
            familiarisation += state == "familiarisation"
            k += 1
            state, instruction = answer["state"], answer["next"]
        return StationResult(timings, familiarisation, state, connection.reconnects)
    finally:
        connection.close()


def one_run(
    database_url: str,
    root: Path,
    stations: int,
    pace_s: float,
    trajectories: bool,
    seed: int,
    viz: str = "off",
    workers: int = 1,
) -> dict[str, Any]:
    """Start a server on ``database_url``, run the stations, return the measurements.

    ``viz``: the 3D page ``off``, on and ``closed``, or ``open`` (one page connected all along).
    """
    serving = running_server(
        root, database_url, viz_port=None if viz != "off" else 0, workers=workers
    )
    with serving as server, connect(server.url, TOKEN) as admin:
        port = server.port
        study = admin.create_study("paper-ballthrow")
        people = [admin.enrol(study["id"]) for _ in range(stations)]
        pids = server.pids()
        with OpenPage(port) if viz == "open" else nullcontext() as page:
            measured = _stations(port, pids, people, pace_s, trajectories, seed)
        if page is not None:
            measured |= {"viz_frames": page.frames, "viz_bytes": page.bytes}
        stored = sum(len(admin.demonstrations(p["id"])) for p in people)
        if "error" not in measured and stored != measured["submissions"]:
            measured["error"] = f"{stored} throws stored for {measured['submissions']} submitted"
    if "error" in measured:
        log = (root / "server.log").read_text(errors="replace")
        raise SystemExit(
            f"a station failed: {measured['error']}\nthe server's log:\n{log[-20000:]}"
        )
    return measured


def _stations(
    port: int,
    server: list[int],
    people: list[dict[str, Any]],
    pace_s: float,
    trajectories: bool,
    seed: int,
) -> dict[str, Any]:
    """One station per participant, each until its first block ends: the measurements."""
    stations = len(people)
    results: list[StationResult | None] = [None] * stations
    errors: list[BaseException] = []
    barrier = threading.Barrier(stations + 1)

    def work(index: int) -> None:
        try:
            results[index] = run_station(
                port, people[index]["id"], seed * 1000 + index, pace_s, trajectories, barrier
            )
        except BaseException as exc:
            errors.append(exc)
            barrier.abort()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(stations)]
    for thread in threads:
        thread.start()
    barrier.wait()
    cpu_before, waited_before = cpu_seconds(server), run_queue_seconds(server)
    started = time.perf_counter()
    for thread in threads:
        thread.join()
    wall = time.perf_counter() - started
    cpu = cpu_seconds(server) - cpu_before
    waited = run_queue_seconds(server) - waited_before
    if errors:
        return {"error": errors[0]}
    done = [r for r in results if r is not None]
    timings = [t for r in done for t in r.timings]
    conditions = [p["condition_order"][0] for p in people]
    return {
        "timings": timings,
        "submissions": len(timings),
        "familiarisation_submissions": sum(r.familiarisation for r in done),
        "reconnects": sum(r.reconnects for r in done),
        "wall_s": wall,
        "server_cpu_s": cpu,
        "server_run_queue_s": waited,
        "first_blocks": {c: conditions.count(c) for c in sorted(set(conditions))},
        "after_block": sorted({r.block_state for r in done}),
    }


def main() -> None:
    """Run the load; print one line per run, then a table of all runs pooled."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--databases",
        default="sqlite",
        help="comma-separated: sqlite, postgres (runs alternate between them; default sqlite)",
    )
    parser.add_argument(
        "--database-url",
        help="for postgres: a server whose user may create databases (default: a throwaway "
        "cluster)",
    )
    parser.add_argument("--stations", type=int, default=8)
    parser.add_argument(
        "--pace", choices=["station", "back-to-back", "both"], default="both", help="pacing"
    )
    parser.add_argument(
        "--pace-s", type=float, default=5.0, help="mean seconds between a station's throws"
    )
    parser.add_argument("--runs", type=int, default=1, help="runs per pacing and database")
    parser.add_argument("--no-trajectory", action="store_true", help="send distances only")
    parser.add_argument("--json", action="store_true", help="print JSON (with every timing)")
    parser.add_argument(
        "--viz",
        default="off",
        help="comma-separated: off, closed (the page's process on), open (a page through /viz/)",
    )
    parser.add_argument(
        "--workers", default="1", help="comma-separated server processes, e.g. 1,2 (default 1)"
    )
    args = parser.parse_args()
    vizs = [mode.strip() for mode in args.viz.split(",") if mode.strip()]
    if not vizs or set(vizs) - {"off", "closed", "open"}:
        parser.error("--viz takes off, closed and/or open")
    databases = [name.strip() for name in args.databases.split(",") if name.strip()]
    if not databases or set(databases) - {"sqlite", "postgres"}:
        parser.error("--databases takes sqlite and/or postgres")
    if args.database_url and "postgres" not in databases:
        databases = ["postgres"]
    try:
        counts = sorted({int(count) for count in args.workers.split(",") if count.strip()})
    except ValueError:
        parser.error("--workers takes whole numbers, e.g. 1,2")
    if not counts or counts[0] < 1:
        parser.error("--workers takes whole numbers from 1, e.g. 1,2")
    # Several workers serve PostgreSQL only: SQLite runs with one.
    settings = [
        (d, v, w) for d in databases for v in vizs for w in counts if w == 1 or d == "postgres"
    ]
    paces = {"station": [args.pace_s], "back-to-back": [0.0], "both": [args.pace_s, 0.0]}
    needs_cluster = "postgres" in databases and not args.database_url
    runs: list[dict[str, Any]] = []
    with (
        tempfile.TemporaryDirectory(prefix="station-load-") as tmp,
        throwaway_cluster(durable=True)
        if needs_cluster
        else _given_server(args.database_url) as postgres,
    ):
        for pace_s in paces[args.pace]:
            for run in range(args.runs):
                # Alternating settings within a run (same seed, so the same throws) keeps a
                # change in the machine's load from favouring one of them.
                for database, viz, workers in settings:
                    root = Path(tmp, f"{database}-pace{pace_s:g}-run{run}-viz-{viz}-w{workers}")
                    root.mkdir()
                    fresh = (
                        postgres.database()
                        if database == "postgres" and postgres
                        else _given(f"sqlite:///{root / 'demoshape.db'}")
                    )
                    with fresh as url:
                        assert url is not None
                        result = one_run(
                            url,
                            root,
                            args.stations,
                            pace_s,
                            not args.no_trajectory,
                            seed=run,
                            viz=viz,
                            workers=workers,
                        )
                    line = describe(database, args.stations, pace_s, result)
                    line |= {"viz": viz, "workers": workers}
                    runs.append(line | {"timings_ms": [round(t, 3) for t in result["timings"]]})
                    if not args.json:
                        print(render(line), flush=True)
    pooled = [
        _pooled(runs, pace_s, setting, args) for pace_s in paces[args.pace] for setting in settings
    ]
    if args.json:
        print(json.dumps({"runs": runs, "pooled": pooled}, indent=2))
        return
    print(
        "\n| database | workers | pacing | 3D page | runs | submissions | throughput "
        "| p50 | p99 | max |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for line in pooled:
        pace = "back to back" if line["pace_s"] == 0 else f"a throw every {line['pace_s']:g} s"
        page = {"off": "off", "closed": "on, closed", "open": "open via /viz/"}[line["viz"]]
        print(
            f"| {line['database']} | {line['workers']} | {pace} | {page} | {line['runs']} | "
            f"{line['submissions']} | {line['throughput_per_s']:.1f}/s | "
            f"{line['p50_ms']:.1f} ms | {line['p99_ms']:.1f} ms | {line['max_ms']:.1f} ms |"
        )


def _pooled(
    runs: list[dict[str, Any]], pace_s: float, setting: tuple[str, str, int], args: Any
) -> dict[str, Any]:
    """The runs of one pacing and setting (database, 3D page, workers) pooled."""
    database, viz, workers = setting
    mine = [
        line
        for line in runs
        if (line["database"], line["pace_s"], line["viz"], line["workers"])
        == (database, pace_s, viz, workers)
    ]
    timings = [t for line in mine for t in line["timings_ms"]]
    total = {"timings": timings, "submissions": len(timings)}
    described = describe(database, args.stations, pace_s, total)
    wall = sum(line["wall_s"] for line in mine)
    return described | {
        "runs": args.runs,
        "viz": viz,
        "workers": workers,
        "throughput_per_s": len(timings) / wall,
    }


@contextmanager
def _given(value: str | None) -> Iterator[str | None]:
    yield value


@contextmanager
def _given_server(url: str | None) -> Iterator[PostgresServer | None]:
    """The PostgreSQL server at ``--database-url``, if one was named."""
    yield PostgresServer(url) if url else None


if __name__ == "__main__":
    main()
