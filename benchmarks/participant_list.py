"""The studies list and a study's participant list, in-process, from a cold and a warm cache.

The 3D page lists the followed study's participants every second, the dashboard's study
page on every refresh, and the dashboard's front page lists every study with its
participants' counts. ``--studies`` paper-ballthrow studies of ``--participants`` each, on a
fresh SQLite file or a fresh database of a throwaway PostgreSQL cluster (``--databases``);
each participant has ended familiarisation and made ``--throws`` throws of the first block.

Timed (median of ``--repeats`` calls; CPU time of this process and wall time):
``sessions.participants`` of the first study and ``studies.studies``, each *warm* (the
records cache holds every session, as in a server that has served them) and *cold* (a new
context over the same database, as in a worker just started or one whose entries another
worker made stale). The statements each listing runs are counted too.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/participant_list.py \
        [--participants 8] [--throws 10]
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/participant_list.py \
        --studies 20 --databases sqlite,postgres
"""

from __future__ import annotations

import argparse
import random
import statistics
import tempfile
import time
from collections.abc import Callable
from contextlib import ExitStack
from pathlib import Path

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import PRESETS
from demoshape.study.records import Throw
from support.postgres import throwaway_cluster
from support.statements import counted


def _populate(context: ServiceContext, args: argparse.Namespace) -> list[int]:
    rng = random.Random(0)
    ids = []
    for _ in range(args.studies):
        study = studies.create_study(context, PRESETS["paper-ballthrow"]()).id
        for _ in range(args.participants):
            pid = enrolment.enrol(context, study).id
            session_events.end_familiarisation(context, pid, None)
            for _ in range(args.throws):
                demonstrations.record(
                    context, pid, Throw(landing_distance_m=rng.uniform(0.35, 1.45))
                )
        ids.append(study)
    studies.ensure_planners(context)
    return ids


def _timed(
    make: Callable[[], ServiceContext], listing: Callable[[ServiceContext], object], repeats: int
) -> dict[str, float]:
    """Median CPU and wall milliseconds of ``listing``, warm (one context) and cold (a new
    context each call), and the statements one call runs."""
    warm = make()
    listing(warm)
    figures: dict[str, float] = {}
    for kind in ("warm", "cold"):
        cpu, wall = [], []
        for _ in range(repeats):
            context = warm if kind == "warm" else make()
            with counted(context) as statements:
                started_cpu, started = time.process_time(), time.perf_counter()
                listing(context)
                cpu.append(time.process_time() - started_cpu)
                wall.append(time.perf_counter() - started)
            figures[f"{kind}_statements"] = len(statements)
        figures[f"{kind}_cpu_ms"] = statistics.median(cpu) * 1e3
        figures[f"{kind}_wall_ms"] = statistics.median(wall) * 1e3
    return figures


def _measure(url: str, root: Path, args: argparse.Namespace) -> dict[str, dict[str, float]]:
    upgrade(url)
    databases: list[Database] = []

    def make() -> ServiceContext:
        databases.append(Database(url))
        return ServiceContext(databases[-1], root / "data")

    try:
        first = _populate(make(), args)[0]
        return {
            "participants": _timed(make, lambda c: sessions.participants(c, first), args.repeats),
            "studies": _timed(make, studies.studies, args.repeats),
        }
    finally:
        for database in databases:
            database.dispose()


def main() -> None:
    """Print one line per database and listing."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--studies", type=int, default=1)
    parser.add_argument("--participants", type=int, default=8)
    parser.add_argument("--throws", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--databases", default="sqlite", help="sqlite, postgres or both")
    args = parser.parse_args()
    for backend in args.databases.split(","):
        with tempfile.TemporaryDirectory() as folder, ExitStack() as stack:
            root = Path(folder)
            url = f"sqlite:///{root / 'demoshape.db'}"
            if backend == "postgres":
                cluster = stack.enter_context(throwaway_cluster(durable=True))
                url = stack.enter_context(cluster.database())
            for listing, f in _measure(url, root, args).items():
                print(
                    f"{backend} studies={args.studies} participants={args.participants} "
                    f"throws={args.throws} {listing}: "
                    + " ".join(
                        f"{kind} cpu={f[kind + '_cpu_ms']:.2f}ms wall={f[kind + '_wall_ms']:.2f}ms "
                        f"statements={f[kind + '_statements']:.0f};"
                        for kind in ("warm", "cold")
                    )
                )


if __name__ == "__main__":
    main()
