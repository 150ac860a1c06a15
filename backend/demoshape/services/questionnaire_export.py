"""The questionnaire answers as a long-format CSV, one row per participant and item.

The questionnaire answers as a long-format CSV: one row per participant and item, with
whether the answer is excluded from the analysis and the reason of the decision in effect.

Withdrawn participants' answers are listed too (the analysis leaves them out on its own); the
whole history of decisions is in the JSON export, the CSV holds the newest, whose reason may
be an exclusion's or its undoing's (``excluded`` says which).
"""

from __future__ import annotations

import csv
import io

from demoshape.services.exports import StudyRecords, spreadsheet_text

COLUMNS = (
    "study_id",
    "participant_code",
    "participant_ordinal",
    "first_condition",
    "item",
    "score",
    "submitted_at",
    "excluded",
    "decision_reason",
    "decided_at",
)


def to_questionnaire_csv(records: StudyRecords) -> str:
    """One row per answered item, in enrolment order and the protocol's item order; free-text
    cells a spreadsheet would evaluate start with ``'``."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(COLUMNS)
    questionnaire = records.protocol.questionnaire
    items = [] if questionnaire is None else [item.id for item in questionnaire.items]
    for p in records.participants:
        answers = records.answers.get(p.id)
        if answers is None:
            continue
        decisions = records.exclusions[p.id]
        last = decisions[-1] if decisions else None
        scores, submitted_at = answers
        for item in [i for i in items if i in scores]:
            writer.writerow(
                [
                    records.study_id,
                    spreadsheet_text(p.code),
                    p.ordinal,
                    spreadsheet_text(str(p.condition_order[0])),
                    spreadsheet_text(item),
                    scores[item],
                    submitted_at,
                    int(last is not None and last.excluded),
                    "" if last is None else spreadsheet_text(last.reason),
                    "" if last is None else last.created_at.isoformat(),
                ]
            )
    return out.getvalue()
