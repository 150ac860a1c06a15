"""CPU time of a study's participant list (``StudyService.participants``), in-process.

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

from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import PRESETS
from demoshape.study.records import Throw
from demoshape.study.service import StudyService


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
        service = StudyService(database, root / "data")
        study = service.create_study(PRESETS["paper-ballthrow"]()).study.id
        service.ensure_planners()
        rng = random.Random(0)
        for _ in range(args.participants):
            pid = service.enrol(study).id
            service.end_familiarisation(pid, None)
            for _ in range(args.throws):
                service.record(pid, Throw(landing_distance_m=rng.uniform(0.35, 1.45)))
        service.participants(study)
        times = []
        for _ in range(20):
            started = time.process_time()
            service.participants(study)
            times.append(time.process_time() - started)
        database.dispose()
    median = statistics.median(times) * 1e3
    print(f"participants={args.participants} throws={args.throws} cpu={median:.2f}ms per listing")


if __name__ == "__main__":
    main()
