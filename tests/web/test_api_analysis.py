"""GET /api/studies/{id}/analysis: the stored study's analysis as JSON (§V-B)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from demoshape.analysis.paper_data import (
    Condition,
    Demonstration,
    ParticipantData,
    write_paper_data,
)
from demoshape.analysis.study_analysis import PilotMode, analyse_study
from demoshape.client import ApiClient, paths
from demoshape.core.binning import EdgeRule
from demoshape.services import bc_files
from demoshape.services.analysis_records import read_study_data
from demoshape.services.context import ServiceContext
from demoshape.services.paper_import import import_paper_data
from demoshape.web.app import create_app
from demoshape.web.routes import analysis
from support.api import AUTH, settings_for

ROUTE = paths.ANALYSIS
# Natural heaps the throws in the first intervals of [0.3, 1.5], active spreads them.
HEAPED = {1: [0.35] * 6 + [0.55] * 6, 2: [0.35, 0.55, 0.75] * 4, 3: [0.35] * 12}
SPREAD = [0.31, 0.35, 0.55, 0.6, 0.75, 0.8, 0.95, 1.0, 1.15, 1.2, 1.35, 1.5]


def with_analysis(app: FastAPI) -> FastAPI:
    """The app with the analysis router (until app.py includes it)."""
    if not any(getattr(r, "path", None) == ROUTE for r in app.routes):
        app.include_router(analysis.router)
    return app


@pytest.fixture
def api(tmp_path: Path, empty_database_url: str) -> Iterator[TestClient]:
    app = with_analysis(create_app(settings_for(tmp_path, empty_database_url)))
    with TestClient(app, headers=AUTH) as test_client:
        yield test_client


def imported(client: TestClient, tmp_path: Path) -> int:
    ramp = np.linspace(0.0, 1.0, 30)[:, None] * np.ones(6)
    people = [
        ParticipantData(k, condition, tuple(Demonstration(d, ramp, ramp) for d in values))
        for k in (1, 2, 3)
        for condition, values in ((Condition.NATURAL, HEAPED[k]), (Condition.ACTIVE, SPREAD))
    ]
    write_paper_data(people, tmp_path / "paper" / "forward")
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    return import_paper_data(context, tmp_path / "paper", study_name="api").study_id


def test_the_analysis_of_an_imported_study(api: TestClient, tmp_path: Path) -> None:
    study_id = imported(api, tmp_path)
    response = ApiClient(api).raw.analysis(study_id)
    assert response.status_code == 200, response.text
    body = response.json()
    deviation = body["tasks"]["forward"]["deviation"]
    # Against (2, ..., 2): (6, 6, 0, 0, 0, 0) 16 / 24, (4, 4, 4, 0, 0, 0) 12 / 24,
    # (12, 0, ..., 0) 20 / 24; spread: 0.
    assert deviation["deviations"]["natural"] == {"1": 16 / 24, "2": 12 / 24, "3": 20 / 24}
    assert deviation["summaries"]["active"] == {"mean": 0.0, "sd": 0.0, "n": 3}
    assert deviation["binning"]["tolerance"] == 0.025
    assert body["study"]["name"] == "api"
    assert body["bc"] is None


def test_each_session_block_carries_the_analysis_e_dev_and_its_counts(
    api: TestClient, tmp_path: Path
) -> None:
    study_id = imported(api, tmp_path)
    client = ApiClient(api).raw
    expected = client.analysis(study_id).json()["tasks"]["forward"]["deviation"]["deviations"]
    for participant in client.participants(study_id).json():
        steps = client.session(participant["id"]).json()["steps"]
        for step in (s for s in steps if s["kind"] == "block"):
            ordinal = str(participant["ordinal"])
            assert step["deviation"] == pytest.approx(expected[step["condition"]][ordinal])
            assert sum(step["counts"]) == step["valid"] == 12
        assert all(s["counts"] is None for s in steps if s["kind"] != "block")


def test_bc_results_in_the_default_models_folder_are_included(
    api: TestClient, tmp_path: Path
) -> None:
    study_id = imported(api, tmp_path)
    folder = bc_files.default_models_dir(tmp_path / "data", study_id)
    folder.mkdir(parents=True)
    evaluation = {
        "schema_version": bc_files.EVALUATION_SCHEMA,
        "study": {"name": "api"},
        "tasks": {
            "forward": [{"name": "unseen", "errors": {"natural": [0.4, 0.6], "active": [0.1, 0.2]}}]
        },
    }
    (folder / bc_files.EVALUATION).write_text(json.dumps(evaluation))
    bc = ApiClient(api).analysis(study_id)["bc"]
    assert bc["forward"]["unseen"]["summaries"]["natural"]["mean"] == pytest.approx(0.5)
    assert bc["forward"]["unseen"]["comparison"]["df"] == 1

    (folder / bc_files.EVALUATION).write_text("{")
    broken = ApiClient(api).raw.analysis(study_id)
    assert broken.status_code == 500
    assert broken.headers["content-type"] == "application/problem+json"
    assert "evaluation.json:1" in broken.json()["detail"]


def test_the_edge_rule_and_the_pilots_are_query_parameters(api: TestClient, tmp_path: Path) -> None:
    study_id = imported(api, tmp_path)
    client = ApiClient(api)
    default = client.analysis(study_id)
    assert (default["edge_rule"], default["pilots"]) == (
        "robust",
        {"mode": "exclude", "in_study": 0, "analysed": 0},
    )
    truncate = client.analysis(study_id, edge_rule="truncate")
    assert truncate["edge_rule"] == "truncate"
    assert truncate["tasks"]["forward"]["deviation"]["binning"]["edge"] == "truncate"
    separate = client.analysis(study_id, pilots="separate")
    assert separate["tasks"]["forward"]["deviation"] is None
    assert "--include-pilot" in separate["pilots"]["note"]
    for params in ({"edge_rule": "round"}, {"pilots": "all"}):
        refused = api.get(paths.analysis(study_id), params=params)
        assert refused.status_code == 422
        assert refused.headers["content-type"] == "application/problem+json"
        assert refused.json()["errors"][0]["field"].endswith(next(iter(params)))


def test_unknown_studies_and_missing_tokens(api: TestClient) -> None:
    missing = ApiClient(api).raw.analysis(99)
    assert missing.status_code == 404
    assert missing.headers["content-type"] == "application/problem+json"
    assert missing.json()["detail"] == "there is no study 99"
    assert ApiClient(api).raw.analysis(0).status_code == 422
    anonymous = ApiClient(api, headers={"Authorization": ""}).raw.analysis(1)
    assert anonymous.status_code == 401


def test_the_answer_is_the_analysis_dicts_byte_for_byte(api: TestClient, tmp_path: Path) -> None:
    """The response model (StudyAnalysisOut) types the answer without changing a byte: the
    keys in the analysis's order, each number of its type, an absent key still absent."""
    study_id = imported(api, tmp_path)
    folder = bc_files.default_models_dir(tmp_path / "data", study_id)
    folder.mkdir(parents=True)
    errors = {"natural": [0.4, 0.6, 0.5], "active": [0.1, 0.2, 0.1]}
    evaluation = {
        "schema_version": bc_files.EVALUATION_SCHEMA,
        "study": {"name": "api"},
        "tasks": {"forward": [{"name": "unseen", "errors": errors}]},
    }
    (folder / bc_files.EVALUATION).write_text(json.dumps(evaluation))
    context: ServiceContext = api.app.state.context  # type: ignore[attr-defined]
    bc = bc_files.read_evaluation(folder, study_id, "api")
    for pilots in PilotMode:
        data = read_study_data(context, study_id, pilots)
        expected = analyse_study(data, bc, EdgeRule.TRUNCATE).as_dict()
        answer = api.get(
            paths.analysis(study_id), params={"edge_rule": "truncate", "pilots": pilots}
        )
        assert answer.status_code == 200, answer.text
        assert (
            answer.content
            == json.dumps(
                expected, ensure_ascii=False, allow_nan=False, separators=(",", ":")
            ).encode()
        )
