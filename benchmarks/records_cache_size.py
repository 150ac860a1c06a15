"""What a stored throw costs the records cache, in process: Python bytes per throw (tracemalloc).

On a fresh SQLite file, ``--participants`` participants of a ``paper-ballthrow`` study each
make up to ``--throws`` throws through ``demonstrations.record`` (the use case the API's
submission runs), with the 30 x 6 joint and hand trajectories unless ``--no-trajectory``. The
bytes traced after the throws, less those before, per throw: once with the cache as the writes
left it, once after every participant was dropped from it (what the rest of the process keeps).
With ``PYTHONPATH`` on another tree's ``backend/`` it measures that tree's cache.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/records_cache_size.py
"""

from __future__ import annotations

import argparse
import gc
import random
import tempfile
import tracemalloc
from pathlib import Path

from demoshape.services import demonstrations, enrolment, studies
from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.errors import StateConflictError
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.records import Throw


def _rows(rng: random.Random) -> tuple[tuple[float, ...], ...]:
    return tuple(tuple(rng.uniform(-2, 2) for _ in range(6)) for _ in range(30))


def main() -> None:
    """Print the bytes per throw, cached and after the cache was emptied."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=20)
    parser.add_argument("--throws", type=int, default=40)
    parser.add_argument("--no-trajectory", action="store_true")
    args = parser.parse_args()
    rng = random.Random(0)
    with tempfile.TemporaryDirectory(prefix="cache-size-") as tmp:
        url = f"sqlite:///{Path(tmp, 'demoshape.db')}"
        upgrade(url)
        context = ServiceContext(Database(url), Path(tmp, "data"))
        study = studies.create_study(context, paper_ballthrow())
        pids = [enrolment.enrol(context, study.id).id for _ in range(args.participants)]
        gc.collect()
        tracemalloc.start()
        before = tracemalloc.get_traced_memory()[0]
        stored = 0
        for pid in pids:
            for _ in range(args.throws):
                joints = None if args.no_trajectory else _rows(rng)
                hands = None if args.no_trajectory else _rows(rng)
                throw = Throw(round(rng.uniform(0.3, 1.5), 3), joints=joints, hand_poses=hands)
                try:
                    demonstrations.record(context, pid, throw)
                except StateConflictError:
                    break  # the session takes no more throws (its questionnaire is next)
                stored += 1
        gc.collect()
        cached = tracemalloc.get_traced_memory()[0] - before
        for pid in pids:
            context.records.forget(pid)
        gc.collect()
        emptied = tracemalloc.get_traced_memory()[0] - before
        context.dispose()
    print(
        f"{stored} throws: {cached / stored:.0f} bytes a throw with the cache as the writes "
        f"left it, {emptied / stored:.0f} after emptying it"
    )


if __name__ == "__main__":
    main()
