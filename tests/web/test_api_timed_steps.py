"""A step the time alone ends (a familiarisation's time limit) over the API, on a wall clock
moved by hand: the session's ETag changes with the step, so a write against the version seen
before is refused (412) instead of landing in the step that followed; a clock stepped back
never shows a negative elapsed time.
"""

from __future__ import annotations

from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.clocks import Clock

TIME_LIMIT_S = 300  # the paper's protocol
INVALID = {"landing_distance_m": None}  # a practice throw that does not end familiarisation


@pytest.fixture
def clock() -> Clock:
    """The service context's wall clock."""
    return Clock()


def _app_on(tmp_path: Path, url: str, clock: Clock) -> Iterator[ApiClient]:
    app = create_app(settings_for(tmp_path, url))
    app.state.context.clock = clock
    with TestClient(app, headers=AUTH) as client:
        yield ApiClient(client)


@pytest.fixture
def api(tmp_path: Path, empty_database_url: str, clock: Clock) -> Iterator[ApiClient]:
    """The API of an app on each backend whose wall clock is ``clock``."""
    yield from _app_on(tmp_path, empty_database_url, clock)


@pytest.fixture
def other(
    api: ApiClient, tmp_path: Path, empty_database_url: str, clock: Clock
) -> Iterator[ApiClient]:
    """A second app on the same database and clock: another process, with a cache of its own."""
    yield from _app_on(tmp_path, empty_database_url, clock)


def _practising(api: ApiClient) -> int:
    """A participant of a new paper study, with one practice throw stored."""
    study = api.raw.create_study("paper-ballthrow")
    assert study.status_code == 201, study.text
    enrolled = api.raw.enrol(study.json()["id"])
    assert enrolled.status_code == 201, enrolled.text
    pid = int(enrolled.json()["id"])
    assert api.raw.submit_demonstration(pid, INVALID).status_code == 201
    return pid


def _seen(api: ApiClient, pid: int) -> tuple[str, dict[str, Any]]:
    """The session's ETag and body as a station sees it."""
    response = api.raw.session(pid)
    assert response.status_code == 200, response.text
    body: dict[str, Any] = response.json()
    assert response.headers["ETag"] == f'"{body["version"]}"'
    return response.headers["ETag"], body


def test_the_time_limit_changes_the_etag_and_refuses_writes_against_the_old_one(
    api: ApiClient, other: ApiClient, clock: Clock
) -> None:
    pid = _practising(api)
    clock.advance(TIME_LIMIT_S - 1)
    practising, body = _seen(api, pid)
    assert body["state"] == "familiarisation"
    clock.advance(1)
    ended, body = _seen(api, pid)
    assert body["state"] == "block"
    assert ended != practising
    assert _seen(other, pid)[0] == ended
    late = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0}, if_match=practising)
    assert late.status_code == 412, late.text
    # The time ended the step already: the state's refusal, whatever If-Match says.
    assert api.raw.end_familiarisation(pid, if_match=practising).status_code == 409
    assert api.raw.pause(pid, if_match=practising).status_code == 412
    assert [d["phase"] for d in api.demonstrations(pid)] == ["familiarisation"]
    assert _seen(api, pid)[0] == ended  # refusing changed nothing
    stored = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0}, if_match=ended)
    assert stored.status_code == 201, stored.text
    assert stored.json()["demonstration"]["phase"] == "block"
    after, body = _seen(api, pid)
    assert stored.headers["ETag"] == after
    assert body["version"] == int(ended.strip('"')) + 1  # a write advances it by one
    assert body["steps"][0]["complete"] is True
    study_id = api.participant(pid)["study_id"]
    (exported,) = api.export(study_id)["participants"]
    (event,) = exported["events"]  # the write recorded the end, at the time it happened
    assert (event["kind"], event["step_index"]) == ("familiarisation_timed_out", 0)
    first = exported["demonstrations"][0]["created_at"]
    assert datetime.fromisoformat(event["created_at"]) - datetime.fromisoformat(first) == (
        timedelta(seconds=TIME_LIMIT_S)
    )


def test_a_wall_clock_stepped_forward_past_the_limit_is_caught_alike(
    api: ApiClient, clock: Clock
) -> None:
    pid = _practising(api)
    practising, _ = _seen(api, pid)
    clock.advance(3 * 3600)  # an NTP correction, or a laptop waking up
    ended, body = _seen(api, pid)
    assert body["state"] == "block" and ended != practising
    late = api.raw.submit_demonstration(pid, INVALID, if_match=practising)
    assert late.status_code == 412, late.text


def test_a_wall_clock_stepped_back_shows_no_negative_elapsed_time(
    api: ApiClient, clock: Clock
) -> None:
    pid = _practising(api)
    clock.advance(120)
    assert api.raw.submit_demonstration(pid, INVALID).status_code == 201
    clock.advance(-3600)
    _, body = _seen(api, pid)
    familiarisation = body["next"]["familiarisation"]
    assert body["state"] == "familiarisation"
    assert familiarisation["elapsed_s"] == pytest.approx(120)  # as long as its throws show
    assert api.raw.submit_demonstration(pid, INVALID).status_code == 201
    clock.advance(3600 + TIME_LIMIT_S - 120 - 1)
    assert _seen(api, pid)[1]["state"] == "familiarisation"
    clock.advance(1)
    assert _seen(api, pid)[1]["state"] == "block"


def test_a_time_limit_once_written_past_stays_when_the_clock_steps_back(
    api: ApiClient, other: ApiClient, clock: Clock
) -> None:
    pid = _practising(api)
    clock.advance(TIME_LIMIT_S)
    ended, _ = _seen(api, pid)
    stored = api.raw.submit_demonstration(pid, INVALID, if_match=ended)
    assert stored.status_code == 201, stored.text
    after, _ = _seen(api, pid)
    clock.advance(-3600)
    for station in (api, other):  # the cache is no part of it
        again, body = _seen(station, pid)
        assert (again, body["state"]) == (after, "block")
        assert body["steps"][0]["complete"] is True
    assert [d["phase"] for d in api.demonstrations(pid)] == ["familiarisation", "block"]
