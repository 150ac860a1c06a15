"""``demoshape participant erase CODE --reason ...`` on DATABASE_URL."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sqlalchemy import select

from demoshape.services import enrolment, sessions, studies
from demoshape.services.context import open_context
from demoshape.settings import Settings
from demoshape.store.models import Erasure
from demoshape.study.protocol import paper_ballthrow
from support.cli_runner import run


@pytest.fixture
def settings(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Settings:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'study.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    return Settings()


def _enrolled(settings: Settings) -> tuple[int, str]:
    with open_context(settings) as context:
        study = studies.create_study(context, paper_ballthrow())
        participant = enrolment.enrol(context, study.id)
    return study.id, participant.code


def test_erase_deletes_the_participant_and_records_who(settings: Settings) -> None:
    study_id, code = _enrolled(settings)
    status, out, _ = run("participant", "erase", code, "--reason", "asked by e-mail", "--json")
    assert status == 0, out
    result = json.loads(out)
    assert result["study_id"] == study_id
    assert result["erased_by"].startswith("command line, system user")
    assert (result["scrubbed"], result["remains"]) == (True, [])
    with open_context(settings) as context:
        assert sessions.participants(context, study_id) == []
        with context.database.reading() as session:
            audit = session.scalars(select(Erasure)).one()
    assert (audit.reason, audit.erased_by) == ("asked by e-mail", result["erased_by"])
    assert code not in json.dumps(result)


@pytest.mark.parametrize(
    "arguments",
    [
        ("P-NOSUCH00", "--reason", "asked"),
        ("{code}",),
        ("{code}", "--reason", "  "),
    ],
    ids=["unknown code", "no reason", "blank reason"],
)
def test_bad_input_is_one_line_and_exit_2(settings: Settings, arguments: tuple[str, ...]) -> None:
    study_id, code = _enrolled(settings)
    status, out, err = run("participant", "erase", *(a.format(code=code) for a in arguments))
    assert status == 2, out
    assert err.startswith("error: ") and err.count("\n") == 1, err
    with open_context(settings) as context:
        assert [p.participant.code for p in sessions.participants(context, study_id)] == [code]


def test_a_second_erasure_is_refused(settings: Settings) -> None:
    _, code = _enrolled(settings)
    assert run("participant", "erase", code, "--reason", "asked")[0] == 0
    status, _, err = run("participant", "erase", code, "--reason", "asked again")
    assert status == 2
    assert err == f"error: there is no participant '{code}'\n"


def test_scrub_says_the_file_holds_nothing_erased(settings: Settings) -> None:
    _, code = _enrolled(settings)
    assert run("participant", "erase", code, "--reason", "asked")[0] == 0
    status, out, _ = run("participant", "scrub", "--json")
    assert status == 0, out
    assert json.loads(out) == {"scrubbed": True, "remains": []}
    assert run("participant", "scrub") == (0, "scrubbed\n", "")
