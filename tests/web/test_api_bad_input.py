"""Property-based bad input on every write route: never a 500, and a refusal writes nothing."""

from __future__ import annotations

import math
from collections.abc import Iterator
from json import dumps
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from sqlalchemy import create_engine, text

from demoshape.client import ApiClient, paths
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.databases import BACKENDS, fresh_database

TABLES = (
    "studies",
    "protocol_versions",
    "participants",
    "demographics",
    "demonstrations",
    "session_events",
    "questionnaire_responses",
    "users",
    "api_tokens",
    "refused_entries",
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=12), children, max_size=4)
    ),
    max_leaves=12,
)
bad_numbers = st.one_of(
    st.just(math.nan),
    st.just(math.inf),
    st.just(-math.inf),
    st.floats(max_value=-1e-9, allow_nan=False, allow_infinity=False),
    st.floats(min_value=10.0001, allow_nan=False, allow_infinity=False),
    st.text(max_size=8),
    st.booleans(),
    st.lists(st.floats(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)
throw_bodies = st.one_of(
    json_values,
    st.fixed_dictionaries({"landing_distance_m": bad_numbers}),
    st.fixed_dictionaries(
        {"landing_distance_m": st.floats(0.0, 10.0)}, optional={"extra": json_values}
    ).filter(lambda body: "extra" in body),
    st.fixed_dictionaries(
        {"landing_distance_m": st.floats(0.0, 10.0), "robot_base_position_m": bad_numbers}
    ),
    st.fixed_dictionaries(
        {
            "landing_distance_m": st.floats(0.0, 10.0),
            "trajectory": st.fixed_dictionaries(
                {
                    "joints": st.lists(st.lists(st.floats(), max_size=7), max_size=31),
                    "hand_poses": json_values,
                }
            ),
        }
    ),
)
header_values = st.text(st.characters(min_codepoint=0x20, max_codepoint=0x7E), max_size=300)
# The path functions percent-encode each id as one segment.
ids = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70), st.text(min_size=1, max_size=10)
).map(str)


class Api:
    """A client, an engine of its own on the app's database, and two participants.

    One participant is in a block, the other withdrawn.
    """

    def __init__(self, root: Path, database_url: str) -> None:
        self.engine = create_engine(database_url)
        self.client = TestClient(create_app(settings_for(root, database_url)), headers=AUTH)
        self.client.__enter__()
        api = ApiClient(self.client)
        self.study_id = api.create_study("paper-ballthrow")["id"]
        self.pid = api.enrol(self.study_id)["id"]
        api.end_familiarisation(self.pid)
        response = api.submit_demonstration(self.pid, {"landing_distance_m": 0.7})
        self.demo_id = response["demonstration"]["id"]
        gone = api.enrol(self.study_id)
        self.withdrawn = gone["id"]
        self.token = gone["questionnaire_url"].rsplit("/", 1)[1]
        api.withdraw(self.withdrawn, "ill")

    def counts(self) -> tuple[int, ...]:
        """Rows in every table, and the participants' lock versions."""
        with self.engine.connect() as connection:
            rows = tuple(
                connection.execute(text(f"SELECT count(*) FROM {t}")).scalar_one() for t in TABLES
            )
            locks = tuple(
                connection.scalars(text("SELECT lock_version FROM participants ORDER BY id"))
            )
        return rows + locks

    def check(
        self, method: str, url: str, json: Any = None, headers: dict[str, str] | None = None
    ) -> int:
        """Send a request; assert no 500, problem+json on errors and no write on a refusal.

        The body is encoded by Python's json, which writes NaN and Infinity as JavaScript does.
        """
        before = self.counts()
        response = self.client.request(
            method,
            url,
            content=dumps(json),
            headers={"Content-Type": "application/json", **(headers or {})},
        )
        assert response.status_code < 500, response.text
        if response.status_code >= 400:
            assert response.headers["content-type"].startswith("application/problem+json")
            assert self.counts() == before
        return int(response.status_code)


@pytest.fixture(scope="module", params=BACKENDS)
def api(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Api]:
    """One app per backend for the module's examples (refusals leave it unchanged)."""
    root = tmp_path_factory.mktemp("bad-input")
    with fresh_database(request.param, root, request) as url:
        built = Api(root, url)
        yield built
        built.client.__exit__(None, None, None)
        built.engine.dispose()


common = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@common
@given(body=throw_bodies, key=st.one_of(st.none(), header_values))
def test_demonstrations(api: Api, body: Any, key: str | None) -> None:
    headers = {} if key is None else {"Idempotency-Key": key}
    for pid in (api.pid, api.withdrawn):
        api.check("POST", paths.demonstrations(pid), json=body, headers=headers)


@common
@given(body=throw_bodies)
def test_demonstration_body_must_be_a_number_that_makes_sense(api: Api, body: Any) -> None:
    status = api.check("POST", paths.demonstrations(api.pid), json=body)
    distance = body.get("landing_distance_m") if isinstance(body, dict) else None
    if isinstance(distance, float) and not (math.isfinite(distance) and 0 <= distance <= 10):
        assert status == 422


@common
@given(pid=ids, body=json_values)
@example(pid=str(2**31), body={})  # past PostgreSQL's INTEGER
def test_unknown_ids(api: Api, pid: str, body: Any) -> None:
    if pid in (str(api.pid), str(api.withdrawn)):
        return
    for path in (
        paths.demonstrations,
        paths.pause,
        paths.resume,
        paths.withdraw,
        paths.familiarisation_end,
    ):
        status = api.check("POST", path(pid), json=body)
        assert status in (404, 405, 422)  # 405: ids such as ".." leave the route


@common
@given(
    did=ids,
    body=st.one_of(
        json_values, st.fixed_dictionaries({"reason": json_values, "re_enter": throw_bodies})
    ),
)
def test_corrections(api: Api, did: Any, body: Any) -> None:
    api.check("POST", paths.correction(api.pid, did), json=body)
    bad = {"reason": "typo", "re_enter": body}
    api.check("POST", paths.correction(api.pid, api.demo_id), json=bad)


@common
@given(body=json_values)
def test_studies_and_protocols(api: Api, body: Any) -> None:
    api.check("POST", paths.STUDIES, json=body)
    api.check("POST", paths.STUDIES, json={"protocol": body})
    api.check("PUT", paths.protocol(api.study_id), json={"protocol": body})


@common
@given(body=json_values)
def test_enrolment(api: Api, body: Any) -> None:
    if isinstance(body, dict) and not body:
        return  # an empty body is a valid enrolment
    api.check("POST", paths.participants(api.study_id), json=body)


@common
@given(
    answers=st.one_of(
        json_values,
        st.dictionaries(
            st.sampled_from(
                ["landing_distance_diversity", "arm_average_velocity", "hand_final_position", "x"]
            ),
            json_values,
        ),
    ),
    token=st.text(max_size=70),
)
def test_questionnaire(api: Api, answers: Any, token: str) -> None:
    api.check("POST", paths.questionnaire(api.token), json={"answers": answers})
    api.check("POST", paths.questionnaire(token), json={"answers": answers})


@common
@given(body=json_values)
def test_auth(api: Api, body: Any) -> None:
    api.check("POST", paths.LOGIN, json=body)
    api.check("POST", paths.TOKENS, json=body if not isinstance(body, dict) else {"name": body})
