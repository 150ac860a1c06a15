"""An exact policy too large for a request, solved off the request path: the study is stored at
once, its active blocks wait (and only they), every process agrees on the state, a failed solve
says why, and a restart resumes the solve.

The test holds the policy file's lock (as a command solving the same file would) to keep the
solve from finishing while it looks, and releases it to let the solve end.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from demoshape.planning.exact import SolvedPolicy
from demoshape.planning.files import file_lock
from demoshape.services import (
    demonstrations,
    enrolment,
    planners,
    session_events,
    sessions,
    studies,
)
from demoshape.services.context import ServiceContext
from demoshape.services.enrolment import OrderOverride
from demoshape.services.health import Health, HealthChecks
from demoshape.services.storage_health import StorageWatch
from demoshape.store.backup_files import backup_folder
from demoshape.study.errors import PlannerNotReadyError
from demoshape.study.protocol import Protocol
from demoshape.study.records import Throw
from support.two_features import small_grid_protocol

SOLVE_S = 60.0
"""The bound on a solve of the small grid's policy (about 10 ms alone)."""


@pytest.fixture
def solving(context: ServiceContext, monkeypatch: pytest.MonkeyPatch) -> ServiceContext:
    """The context as the server has it (solves in the background), where the small grid's
    policy is more than a request may solve."""
    monkeypatch.setattr(planners, "MAX_EXACT_WORK", 10)
    context.background_solves = True
    return context


def _enrolled(context: ServiceContext, study_id: int, first: str = "active") -> int:
    """A participant starting with ``first``, past familiarisation (one throw there)."""
    conditions = (first, "natural" if first == "active" else "active")
    override = OrderOverride(conditions, ("forward", "backward"), "test order")
    pid = enrolment.enrol(context, study_id, override).id
    practice = demonstrations.record(context, pid, Throw(0.9, lateral_offset_m=0.0))
    assert practice.demonstration.phase == "familiarisation"
    session_events.end_familiarisation(context, pid, None)
    return pid


def _aimed(context: ServiceContext, pid: int) -> Throw:
    instruction = sessions.session(context, pid).instruction
    assert instruction.robot_to_target_m is not None
    return Throw(instruction.robot_to_target_m, lateral_offset_m=instruction.robot_to_target_y_m)


def test_the_study_is_stored_at_once_and_only_its_active_blocks_wait(
    solving: ServiceContext,
) -> None:
    protocol = small_grid_protocol()
    with file_lock(planners.policy_path(solving.data_dir, protocol)):
        study = studies.create_study(solving, protocol)
        assert study.planner.state == "solving" and study.planner.retry_after_s == 5
        assert studies.study(solving, study.id).planner.state == "solving"
        assert [s.planner.state for s in studies.studies(solving)] == ["solving"]
        active = _enrolled(solving, study.id, "active")
        waiting = sessions.session(solving, active).instruction
        assert waiting.condition == "active" and waiting.counts == (0, 0, 0, 0)
        assert waiting.planner_wait is not None and waiting.planner_wait.state == "solving"
        assert waiting.base_position_m is None and waiting.target_cell is None
        with pytest.raises(PlannerNotReadyError) as refused:
            demonstrations.record(solving, active, Throw(0.9, lateral_offset_m=0.0))
        assert refused.value.status.state == "solving"
        natural = _enrolled(solving, study.id, "natural")
        stored = demonstrations.record(solving, natural, Throw(0.9, lateral_offset_m=0.0))
        assert stored.demonstration.condition == "natural"
        assert not solving.solver.wait(0.05)  # the lock holds the solve back
    assert solving.solver.wait(SOLVE_S)
    assert studies.study(solving, study.id).planner.state == "ready"
    path = planners.policy_path(solving.data_dir, protocol)
    decided = demonstrations.record(solving, active, _aimed(solving, active)).demonstration
    assert decided.planner_checksum == SolvedPolicy.load(path).checksum()
    assert decided.target_cell is not None


def test_another_process_agrees_on_the_state(
    solving: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    protocol = small_grid_protocol()
    with file_lock(planners.policy_path(solving.data_dir, protocol)):
        study = studies.create_study(solving, protocol)
        pid = _enrolled(solving, study.id)
        other = fresh()
        assert studies.study(other, study.id).planner.state == "solving"
        assert sessions.session(other, pid).instruction.planner_wait is not None
    assert solving.solver.wait(SOLVE_S)
    assert studies.study(other, study.id).planner.state == "ready"
    assert demonstrations.record(other, pid, _aimed(other, pid)).demonstration.valid


def test_a_failed_solve_says_why_and_a_restart_tries_again(
    solving: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    protocol = small_grid_protocol()
    blocker = planners.policy_path(solving.data_dir, protocol)
    blocker.mkdir(parents=True)  # the policy cannot be written where it belongs
    study = studies.create_study(solving, protocol)
    pid = _enrolled(solving, study.id)
    assert solving.solver.wait(SOLVE_S)
    failed = studies.study(solving, study.id).planner
    assert failed.state == "failed" and failed.retry_after_s is None
    assert failed.detail is not None and "IsADirectoryError" in failed.detail
    wait = sessions.session(solving, pid).instruction.planner_wait
    assert wait is not None and wait.state == "failed"
    with pytest.raises(PlannerNotReadyError, match="IsADirectoryError"):
        demonstrations.record(solving, pid, Throw(0.9, lateral_offset_m=0.0))
    health = _health(solving)
    assert health.status == "degraded" and "planners" in health.failed
    assert f"study {study.id}" in health.checks["planners"].detail
    assert "IsADirectoryError" in health.checks["planners"].detail
    blocker.rmdir()
    restarted = _restarted(fresh, protocol)
    assert studies.study(restarted, study.id).planner.state == "ready"
    assert demonstrations.record(restarted, pid, _aimed(restarted, pid)).demonstration.valid


def test_a_restart_resumes_a_solve_its_previous_run_held(
    solving: ServiceContext, fresh: Callable[[], ServiceContext]
) -> None:
    protocol = small_grid_protocol()
    with file_lock(planners.policy_path(solving.data_dir, protocol)):
        study = studies.create_study(solving, protocol)
        restarted = fresh()
        restarted.background_solves = True
        # The first process's solver holds the row (waiting for the lock), as a server
        # killed in the middle of a solve leaves it: a new start-up frees it and solves it.
        assert studies.ensure_planners(restarted) == []
        restarted.solver.wake()
        assert studies.study(restarted, study.id).planner.state == "solving"
        health = _health(restarted)
        assert health.status == "ok", health
        assert f"being solved for studies {study.id}" in health.checks["planners"].detail
    assert restarted.solver.wait(SOLVE_S) and solving.solver.wait(SOLVE_S)
    assert studies.study(restarted, study.id).planner.state == "ready"
    assert _health(restarted).status == "ok"


def _health(context: ServiceContext) -> Health:
    """The health checks of a process with no background threads of its own."""
    watch = StorageWatch(context.data_dir, None, backup_folder(context.data_dir), 0)
    return HealthChecks(context, watch).run()


def _restarted(fresh: Callable[[], ServiceContext], protocol: Protocol) -> ServiceContext:
    """A new process's context after its start-up, its solver done."""
    restarted = fresh()
    restarted.background_solves = True
    assert studies.ensure_planners(restarted) == []
    restarted.solver.wake()
    assert restarted.solver.wait(SOLVE_S)
    assert planners.policy_path(restarted.data_dir, protocol).is_file()
    return restarted


def test_a_new_protocol_is_solved_off_the_request_path_too(solving: ServiceContext) -> None:
    first = studies.create_study(solving, small_grid_protocol(name="One first"))
    protocol = small_grid_protocol(demonstrations_per_block=8, target={"kind": "uniform"})
    with file_lock(planners.policy_path(solving.data_dir, protocol)):
        replaced = studies.replace_protocol(solving, first.id, protocol)
        assert replaced.protocol_version == 2 and replaced.planner.state == "solving"
    assert solving.solver.wait(SOLVE_S)
    assert studies.study(solving, first.id).planner.state == "ready"


def test_a_command_solves_the_policy_before_it_stores_the_study(
    context: ServiceContext, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(planners, "MAX_EXACT_WORK", 10)
    study = studies.create_study(context, small_grid_protocol())
    assert study.planner.state == "ready" and study.protocol.planner.checksum is not None
    assert context.solver.wait(0)
