"""A participant's data on their request: ``participant erase`` and ``participant scrub``.

Both work on ``DATABASE_URL`` directly and say what the database's files still hold after the
scrub, one line per place, rather than answer as if nothing did.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, study_errors, usage_errors

if TYPE_CHECKING:
    from demoshape.services.erasure import Scrub


def participant_erase(
    code: Annotated[str, typer.Argument(help="The participant's code, e.g. P-ABCD2345.")],
    reason: Annotated[
        str | None, typer.Option("--reason", help="Why (kept in the audit; nothing personal).")
    ] = None,
    vacuum: Annotated[
        bool,
        typer.Option(
            "--vacuum",
            help="On PostgreSQL, rewrite the erased tables (VACUUM (FULL), CHECKPOINT) so their "
            "files no longer hold the data; each table is locked while it is rewritten.",
        ),
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Erase a participant's data for good (older backups still hold them)."""
    from demoshape.services import erasure
    from demoshape.services.context import open_context

    with usage_errors(), study_errors():
        if reason is None:
            raise UsageError("--reason is required: why the participant's data are erased")
        with open_context() as context:
            actor = erasure.command_line_actor()
            erased = erasure.erase_by_code(context, code, reason, actor, vacuum)
    audit = erased.audit
    result = {
        "erasure_id": audit.id,
        "study_id": audit.study_id,
        "erased_at": audit.erased_at.isoformat(),
        "erased_by": audit.erased_by,
        **_scrub_result(erased.scrub),
    }
    emit(result, as_json, lambda r: f"erased {code} from study {r['study_id']}{_left(r)}")


def participant_scrub(as_json: JsonOption = False) -> None:
    """Scrub what erasures left in the database's files (SQLite: the write-ahead log;
    PostgreSQL: VACUUM (FULL) of the erased tables and CHECKPOINT; pg_wal stays)."""
    from demoshape.services import erasure
    from demoshape.services.context import open_context

    with usage_errors(), study_errors(), open_context() as context:
        result = _scrub_result(erasure.scrub(context))
    emit(result, as_json, lambda r: "scrubbed" + _left(r))


def _scrub_result(scrub: Scrub) -> dict[str, object]:
    return {"scrubbed": scrub.scrubbed, "remains": list(scrub.remains)}


def _left(result: dict[str, Any]) -> str:
    return "".join(f"\nstill in {place}" for place in result["remains"])
