"""The rows of ``planner_solves``: which exact policies are being solved, by whom, and how it went.

Every server process reads and writes the same rows, so the parent's start-up and each worker
agree on a policy's state. A row is taken by one conditional UPDATE (state ``solving``, no
solver yet), so two processes never both solve it, and only its taker may finish it. The
start-up of a server frees the rows its previous run held (no process of that run is alive:
its workers die with their parent) and puts the failed ones back to ``solving``, so a restart
resumes every solve. The price: a second server started on the same database frees the first
one's rows too, and both then solve the same policy (and write the same file).
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import select, update
from sqlalchemy.dialects import postgresql, sqlite
from sqlalchemy.orm import Session

from demoshape.store.models import PlannerSolve

SOLVING, READY, FAILED = "solving", "ready", "failed"


@dataclass(frozen=True)
class SolveRow:
    """A policy's row as read: its state and what it says."""

    policy: str
    state: str
    detail: str | None
    checksum: str | None
    problem: dict[str, Any]
    objective: str


def _row(solve: PlannerSolve) -> SolveRow:
    return SolveRow(
        solve.policy, solve.state, solve.detail, solve.checksum, solve.problem, solve.objective
    )


def every_row(session: Session) -> dict[str, SolveRow]:
    """Every policy's row, by policy name (one query)."""
    return {s.policy: _row(s) for s in session.scalars(select(PlannerSolve))}


def row_of(session: Session, policy: str) -> SolveRow | None:
    """The row of ``policy``, if it has one."""
    solve = session.get(PlannerSolve, policy)
    return None if solve is None else _row(solve)


def request(
    session: Session, policy: str, problem: dict[str, Any], objective: str, now: datetime
) -> None:
    """Ask for ``policy`` to be solved: a new row, or its row back to ``solving`` (a failed
    solve, or a policy file gone since it was ready); a solve under way stays as it is."""
    values = {
        "policy": policy,
        "state": SOLVING,
        "problem": problem,
        "objective": objective,
        "requested_at": now,
    }
    dialect = postgresql if session.get_bind().dialect.name == "postgresql" else sqlite
    session.execute(dialect.insert(PlannerSolve).values(values).on_conflict_do_nothing())
    session.execute(
        update(PlannerSolve)
        .where(PlannerSolve.policy == policy, PlannerSolve.state != SOLVING)
        .values(state=SOLVING, detail=None, solver=None, requested_at=now, finished_at=None)
    )


def take_next(session: Session, solver: str) -> SolveRow | None:
    """Take the oldest row nobody is solving for ``solver``; None when there is none."""
    waiting = select(PlannerSolve.policy).where(
        PlannerSolve.state == SOLVING, PlannerSolve.solver.is_(None)
    )
    for policy in session.scalars(waiting.order_by(PlannerSolve.requested_at)).all():
        taken = session.execute(
            update(PlannerSolve)
            .where(
                PlannerSolve.policy == policy,
                PlannerSolve.state == SOLVING,
                PlannerSolve.solver.is_(None),
            )
            .values(solver=solver)
        )
        if taken.rowcount == 1:  # type: ignore[attr-defined]
            return row_of(session, policy)
    return None


def finish(
    session: Session,
    policy: str,
    solver: str,
    now: datetime,
    checksum: str | None = None,
    failure: str | None = None,
) -> bool:
    """Record the end of ``solver``'s solve: ready with ``checksum``, or failed with
    ``failure``; False when the row is no longer the solver's (freed by a restart)."""
    state = READY if failure is None else FAILED
    done = session.execute(
        update(PlannerSolve)
        .where(PlannerSolve.policy == policy, PlannerSolve.solver == solver)
        .values(state=state, checksum=checksum, detail=failure, solver=None, finished_at=now)
    )
    return bool(done.rowcount == 1)  # type: ignore[attr-defined]


def free_all(session: Session) -> None:
    """At start-up: free every row a solver held and put the failed ones back to solving."""
    session.execute(
        update(PlannerSolve)
        .where(PlannerSolve.state.in_((SOLVING, FAILED)))
        .values(state=SOLVING, detail=None, solver=None, finished_at=None)
    )
