"""CPU time of a study's participant list (``services.sessions.participants``), in-process.

The 3D page lists the followed study's participants every second and the dashboard's study
page on every refresh. A paper-ballthrow study on a fresh SQLite file; each participant has
ended familiarisation and entered the first block's throws.

    .venv/bin/python benchmarks/participant_list.py [--participants 8] [--throws 10]
"""

from __future__ import annotations

import argparse
import random
import statistics
import tempfile
import time
from pathlib import Path

from demoshape.services import demonstrations, enrolment, session_events, sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import PRESETS
from demoshape.study.records import Throw


def main() -> None:
    """Print the median CPU time of one listing over 20 calls."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=8)
    parser.add_argument("--throws", type=int, default=10)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        url = f"sqlite:///{root / 'demoshape.db'}"
        upgrade(url)
        database = Database(url)
        context = ServiceContext(database, root / "data")
        study = studies.create_study(context, PRESETS["paper-ballthrow"]()).id
        studies.ensure_planners(context)
        rng = random.Random(0)
        for _ in range(args.participants):
            pid = enrolment.enrol(context, study).id
            session_events.end_familiarisation(context, pid, None)
            for _ in range(args.throws):
                demonstrations.record(
                    context, pid, Throw(landing_distance_m=rng.uniform(0.35, 1.45))
                )
        sessions.participants(context, study)
        times = []
        for _ in range(20):
            started = time.process_time()
            sessions.participants(context, study)
            times.append(time.process_time() - started)
        database.dispose()
    median = statistics.median(times) * 1e3
    print(f"participants={args.participants} throws={args.throws} cpu={median:.2f}ms per listing")


if __name__ == "__main__":
    main()
