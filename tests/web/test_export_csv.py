"""The CSV export: free-text cells a spreadsheet would evaluate are neutralised, numbers never."""

from __future__ import annotations

import csv
import io

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.services import exports
from demoshape.services.context import ServiceContext
from support.walk import submit


@pytest.mark.parametrize(
    ("value", "cell"),
    [
        ('=HYPERLINK("x")', '\'=HYPERLINK("x")'),
        ("+1", "'+1"),
        ("-2+3", "'-2+3"),
        ("@SUM(A1)", "'@SUM(A1)"),
        ("  =1+1", "'  =1+1"),
        ("\tx", "'\tx"),
        ("\rx", "'\rx"),
        ("typed on the wrong participant", "typed on the wrong participant"),
        ("a=b", "a=b"),
        ("", ""),
        ("   ", "   "),
    ],
)
def test_a_free_text_cell_that_starts_a_formula_gets_a_quote(value: str, cell: str) -> None:
    assert exports.spreadsheet_text(value) == cell


def test_the_csv_quotes_formulas_in_text_columns_and_leaves_numbers(
    client: TestClient, api: ApiClient, study_id: int
) -> None:
    pid = int(api.enrol(study_id)["id"])
    first = submit(api, pid, 0.5, "first")["demonstration"]
    voided = api.raw.correct_demonstration(pid, first["id"], "=cmd|' /C calc'!A0")
    assert voided.status_code in (200, 201), voided.text
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    records = exports.read_study(context, study_id)
    records.participants[0].code = "@P-01"  # a code from an older import, say
    demo = records.demonstrations[pid][0]
    demo.robot_base_position_m = -0.25
    demo.planner_name = "+planner"
    rows = list(csv.DictReader(io.StringIO(exports.to_csv(records))))
    row = next(r for r in rows if r["demonstration_id"] == str(first["id"]))
    assert row["void_reason"] == "'=cmd|' /C calc'!A0"
    assert row["participant_code"] == "'@P-01"
    assert row["planner_name"] == "'+planner"
    assert row["robot_base_position_m"] == "-0.25"
    assert row["landing_distance_m"] == "0.5"
