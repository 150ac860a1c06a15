"""A long run of many stations: the server's memory (RSS) while 16 stations run whole sessions.

Starts the real server (``demoshape.web.server.serve``, as ``demoshape serve`` runs it: uvicorn,
one process, the 3D page off) on a fresh SQLite file, creates one ``paper-ballthrow`` study, and
runs ``--stations`` stations for ``--minutes``. Each station is a thread with its own keep-alive
HTTP/1.1 connection (``station_load.Connection``) that enrols a participant, runs their whole
session (familiarisation, every block, the questionnaire through the participant's link) and
enrols the next one, as a lab does over days. Every throw is one ``POST
/api/participants/{id}/demonstrations`` with the landing distance and its 30 x 6 joint and hand
trajectories, a throw every ``--pace-s`` seconds on average per station (each pause uniform in
[0.5, 1.5] x that; about 10 % land outside the valid area, as in ``station_load``).

The server's resident memory (``VmRSS`` of its process) is sampled every ``--sample-s``; the
verdict compares every sample from minute 2 to the end with the sample at minute 2: flat when
none is more than 10 % above or below it. At the end every acknowledged throw must be in the
database (else the run fails). ``--backend DIR`` runs the server from another tree's
``backend`` folder, to measure older code beside the current one (for example ``git archive
<commit> backend migrations | tar -x -C DIR``, then ``--backend DIR/backend``).

    # 16 stations, 10 minutes:
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/cache_soak.py
    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/cache_soak.py \
        --minutes 2 --stations 4 --json
"""

from __future__ import annotations

import argparse
import json
import os
import random
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from demoshape.client import connect, paths
from station_load import Connection, _throw, _trajectory
from support.api import TOKEN
from support.server import running_server

FLAT_FROM_MIN = 2.0
FLAT_WITHIN = 0.10


@dataclass
class Tally:
    """What the stations did, shared between their threads."""

    throws: int = 0
    sessions_done: int = 0
    errors: list[str] = field(default_factory=list)
    participants: list[int] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)
    stop: threading.Event = field(default_factory=threading.Event)


def rss_mib(pid: int) -> float:
    """The resident memory of process ``pid`` (``VmRSS``), in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f"process {pid} reports no VmRSS")


def _questionnaire(connection: Connection, pid: int, rng: random.Random) -> None:
    participant = connection.call("GET", paths.participant(pid))
    token = paths.questionnaire_token(participant["questionnaire_url"])
    answers = {item: rng.randint(1, 5) for item in participant["questionnaire_order"]}
    connection.call("POST", paths.questionnaire(token), {"answers": answers})


def _session(connection: Connection, pid: int, rng: random.Random, args: Any, tally: Tally) -> bool:
    """Participant ``pid``'s whole session, or until the run stops: whether it was done."""
    session = connection.call("GET", paths.session(pid))
    state, instruction = session["state"], session["next"]
    stop = tally.stop
    throws = 0
    while state != "done" and not stop.is_set():
        if state == "questionnaire":
            _questionnaire(connection, pid, rng)
            state = connection.call("GET", paths.session(pid))["state"]
            continue
        if state not in ("familiarisation", "block"):
            raise RuntimeError(f"participant {pid}'s session is {state}")
        if stop.wait(rng.uniform(0.5 * args.pace_s, 1.5 * args.pace_s)):
            break
        body = {"landing_distance_m": _throw(rng, instruction), "trajectory": _trajectory(rng)}
        key = {"Idempotency-Key": f"soak-{pid}-{throws}"}
        answer = connection.call("POST", paths.demonstrations(pid), body, key)
        throws += 1
        with tally.lock:
            tally.throws += 1
        state, instruction = answer["state"], answer["next"]
    return state == "done"


def run_station(port: int, study_id: int, index: int, args: Any, tally: Tally) -> None:
    """Enrol and run participants one after the other until the run stops."""
    rng = random.Random(args.seed * 1000 + index)
    connection = Connection(port)
    stop = tally.stop
    try:
        if stop.wait(rng.uniform(0, args.pace_s)):
            return
        while not stop.is_set():
            pid = int(connection.call("POST", paths.participants(study_id), {})["id"])
            with tally.lock:
                tally.participants.append(pid)
            done = _session(connection, pid, rng, args, tally)
            with tally.lock:
                tally.sessions_done += done
    except Exception as exc:  # a failed station fails the run, with its reason
        with tally.lock:
            tally.errors.append(f"station {index}: {exc}")
        stop.set()
    finally:
        connection.close()


def _sample(pid: int, args: Any, tally: Tally, started: float) -> list[dict[str, float]]:
    """The server's RSS every ``args.sample_s`` until the run's end (or a station failed)."""
    stop = tally.stop
    samples = []
    deadline = started + args.minutes * 60
    while True:
        now = time.monotonic()
        with tally.lock:
            throws = tally.throws
        samples.append(
            {
                "minute": round((now - started) / 60, 3),
                "rss_mib": round(rss_mib(pid), 1),
                "throws_done": throws,
                "load": round(os.getloadavg()[0], 2),
            }
        )
        if now >= deadline or stop.wait(min(args.sample_s, max(0.0, deadline - now))):
            return samples


def verdict(samples: list[dict[str, float]]) -> dict[str, Any]:
    """Every sample from minute 2 on, against the one at minute 2: within 10 % (flat)?"""
    after = [s for s in samples if s["minute"] >= FLAT_FROM_MIN]
    if not after:
        return {"flat": None, "reason": f"the run ended before minute {FLAT_FROM_MIN:g}"}
    base = after[0]["rss_mib"]
    low = min(s["rss_mib"] for s in after)
    high = max(s["rss_mib"] for s in after)
    return {
        "rss_at_minute_2_mib": base,
        "rss_last_mib": after[-1]["rss_mib"],
        "rss_min_mib": low,
        "rss_max_mib": high,
        "max_above_minute_2": round(high / base - 1, 4),
        "max_below_minute_2": round(1 - low / base, 4),
        "flat": high <= base * (1 + FLAT_WITHIN) and low >= base * (1 - FLAT_WITHIN),
    }


def soak(args: Any, root: Path) -> dict[str, Any]:
    """Start the server, run the stations for ``args.minutes``, return the measurements."""
    tally = Tally()
    with running_server(root) as server, connect(server.url, TOKEN) as api:
        port = server.port
        study_id = int(api.create_study("paper-ballthrow")["id"])
        threads = [
            threading.Thread(target=run_station, args=(port, study_id, i, args, tally))
            for i in range(args.stations)
        ]
        started = time.monotonic()
        for thread in threads:
            thread.start()
        samples = _sample(server.pids()[0], args, tally, started)
        tally.stop.set()
        for thread in threads:
            thread.join()
        stored = sum(len(api.demonstrations(pid)) for pid in tally.participants)
    if not tally.errors and stored != tally.throws:
        tally.errors.append(f"{stored} throws stored for {tally.throws} acknowledged")
    return {
        "stations": args.stations,
        "minutes": args.minutes,
        "pace_s": args.pace_s,
        "throws": tally.throws,
        "throws_stored": stored,
        "participants": len(tally.participants),
        "sessions_done": tally.sessions_done,
        "errors": tally.errors,
        "samples": samples,
    } | verdict(samples)


def main() -> None:
    """Run the soak; print the samples a minute apart and the verdict (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stations", type=int, default=16)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--pace-s", type=float, default=1.0, help="mean seconds between throws")
    parser.add_argument("--sample-s", type=float, default=5.0, help="seconds between samples")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--backend", type=Path, help="run the server from this backend folder")
    parser.add_argument("--json", action="store_true", help="print JSON with every sample")
    args = parser.parse_args()
    if args.backend is not None:
        os.environ["PYTHONPATH"] = str(args.backend.resolve())
    with tempfile.TemporaryDirectory(prefix="cache-soak-") as tmp:
        result = soak(args, Path(tmp))
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        _print(result)
    if result["errors"]:
        raise SystemExit("the soak failed: " + "; ".join(result["errors"]))


def _print(result: dict[str, Any]) -> None:
    print("| minute | RSS (MiB) | throws | load |")
    print("|---|---|---|---|")
    shown = -1
    for sample in result["samples"]:
        if int(sample["minute"]) > shown or sample is result["samples"][-1]:
            shown = int(sample["minute"])
            print(
                f"| {sample['minute']:.1f} | {sample['rss_mib']:.1f} | "
                f"{sample['throws_done']} | {sample['load']:.2f} |"
            )
    keys = ("throws", "throws_stored", "participants", "sessions_done", "flat")
    print({key: result.get(key) for key in keys})
    print({key: value for key, value in result.items() if key.startswith(("rss_", "max_"))})


if __name__ == "__main__":
    main()
