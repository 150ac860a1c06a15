"""Session rules in the domain: steps, familiarisation, instructions, corrections, planners."""

from __future__ import annotations

from pathlib import Path

import pytest

from demoshape.planning.exact import SolvedPolicy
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
from demoshape.study.errors import (
    InvalidInputError,
    PlannerUnavailableError,
    StateConflictError,
)
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.protocol_parts import Geometry, PlannerSpec
from demoshape.study.records import Throw
from demoshape.study.steps import StepKind, plan_steps
from support.clocks import Clock


def _participant(
    context: ServiceContext, conditions: tuple[str, ...] = ("natural", "active")
) -> int:
    study = studies.create_study(context, paper_ballthrow())
    override = OrderOverride(conditions, ("forward", "backward"), "test order")
    return enrolment.enrol(context, study.id, override).id


def test_steps_familiarise_each_task_once_and_ask_after_the_first_condition() -> None:
    steps = plan_steps(paper_ballthrow(), ["active", "natural"], ["backward", "forward"])
    assert [(s.kind, s.task, s.condition) for s in steps] == [
        (StepKind.FAMILIARISATION, "backward", None),
        (StepKind.BLOCK, "backward", "active"),
        (StepKind.FAMILIARISATION, "forward", None),
        (StepKind.BLOCK, "forward", "active"),
        (StepKind.QUESTIONNAIRE, None, None),
        (StepKind.BLOCK, "backward", "natural"),
        (StepKind.BLOCK, "forward", "natural"),
    ]


def test_familiarisation_ends_after_five_minutes(context: ServiceContext, clock: Clock) -> None:
    pid = _participant(context)
    demonstrations.record(context, pid, Throw(2.0))
    clock.advance(299)
    assert sessions.session(context, pid).view.state.value == "familiarisation"
    status = sessions.session(context, pid).instruction.familiarisation
    assert status is not None and status.elapsed_s == pytest.approx(299)
    clock.advance(1)
    snapshot = sessions.session(context, pid)
    assert snapshot.view.state.value == "block"
    assert snapshot.view.steps[0].familiarisation is not None
    assert snapshot.view.steps[0].familiarisation.ended == "time_limit"


def test_natural_keeps_the_robot_where_it_stands(context: ServiceContext) -> None:
    pid = _participant(context)
    session_events.end_familiarisation(context, pid, "skip")
    for distance in (0.4, 0.8, 1.2):
        instruction = demonstrations.record(context, pid, Throw(distance)).snapshot.instruction
        assert instruction.target_interval is None
        assert instruction.base_position_m == 0.0
        assert instruction.base_offset_m == 0.0
        assert instruction.planner_name == "natural"


def test_active_places_the_target_area_at_the_intervals_centre(context: ServiceContext) -> None:
    pid = _participant(context, ("active", "natural"))
    session_events.end_familiarisation(context, pid, "skip")
    here = 0.0
    for distance in (0.45, 1.25, 0.95, 0.65):
        instruction = sessions.session(context, pid).instruction
        assert instruction.target_interval is not None
        centre = 0.4 + 0.2 * instruction.target_interval
        assert instruction.base_position_m is not None
        assert instruction.base_position_m == pytest.approx(0.9 - centre)
        assert instruction.robot_to_target_m == pytest.approx(centre)
        assert instruction.base_offset_m == pytest.approx(instruction.base_position_m - here)
        recorded = demonstrations.record(context, pid, Throw(distance)).demonstration
        assert recorded.robot_base_position_m == instruction.base_position_m
        assert recorded.target_interval == instruction.target_interval
        assert recorded.counts_before == list(instruction.counts or ())
        here = recorded.robot_base_position_m


@pytest.mark.parametrize("task", ["forward", "backward"])
def test_a_move_says_whether_it_brings_the_robot_toward_the_target_area(
    context: ServiceContext, task: str
) -> None:
    study = studies.create_study(context, paper_ballthrow())
    other = "backward" if task == "forward" else "forward"
    override = OrderOverride(("active", "natural"), (task, other), "test order")
    pid = enrolment.enrol(context, study.id, override).id
    session_events.end_familiarisation(context, pid, "skip")
    before: float | None = 0.9  # the robot starts at its natural position
    moves = set()
    for distance in (0.45, 1.25, 0.95, 0.65, 0.35, 1.45):
        instruction = sessions.session(context, pid).instruction
        assert instruction.base_offset_m is not None and before is not None
        after = instruction.robot_to_target_m
        if abs(instruction.base_offset_m) < 1e-9:
            assert instruction.toward_target_area is None
        else:
            assert instruction.toward_target_area == (after is not None and after < before)
            # The target area lies ahead in the forward task, behind in the backward one.
            ahead = instruction.base_offset_m > 0
            assert instruction.toward_target_area == (ahead if task == "forward" else not ahead)
            moves.add(instruction.toward_target_area)
        demonstrations.record(context, pid, Throw(distance))
        before = after
    assert moves == {True, False}


def test_travel_limits_clamp_the_base(context: ServiceContext) -> None:
    geometry = Geometry(
        natural_base_x=0.0, target_area_distance=0.9, travel_min=-0.1, travel_max=0.1
    )
    protocol = paper_ballthrow().model_copy(update={"geometry": geometry})
    study = studies.create_study(context, protocol)
    override = OrderOverride(("active", "natural"), ("forward", "backward"), "test")
    pid = enrolment.enrol(context, study.id, override).id
    session_events.end_familiarisation(context, pid, None)
    instruction = sessions.session(context, pid).instruction
    assert instruction.base_position_m is not None
    assert -0.1 <= instruction.base_position_m <= 0.1
    centre = 0.4 + 0.2 * (instruction.target_interval or 0)
    assert instruction.clamped == (abs(0.9 - centre) > 0.1)


def test_only_the_latest_steps_entries_can_be_corrected(context: ServiceContext) -> None:
    pid = _participant(context)
    practice = demonstrations.record(context, pid, Throw(0.5)).demonstration
    for distance in (0.6, 0.7):
        demonstrations.record(context, pid, Throw(distance))
    block = demonstrations.record(context, pid, Throw(0.9)).demonstration
    assert block.phase == "block"
    with pytest.raises(StateConflictError):
        demonstrations.correct(context, pid, practice.id, "late", Throw(0.4))
    fixed = demonstrations.correct(context, pid, block.id, "misread tape", Throw(1.1)).demonstration
    assert fixed.replaces_id == block.id and fixed.interval == 4


def test_the_planner_is_solved_once_and_checked_when_loaded(tmp_path: Path) -> None:
    protocol = planners.prepare(paper_ballthrow(), tmp_path)
    path = planners.policy_path(tmp_path, protocol)
    assert protocol.planner.checksum == SolvedPolicy.load(path).checksum()
    stamp = path.stat().st_mtime_ns
    assert planners.prepare(paper_ballthrow(), tmp_path) == protocol
    assert path.stat().st_mtime_ns == stamp
    cache = planners.PlannerCache(tmp_path)
    assert cache.get(protocol).checksum == protocol.planner.checksum
    forged = protocol.model_copy(
        update={"planner": protocol.planner.model_copy(update={"checksum": "0" * 64})}
    )
    with pytest.raises(PlannerUnavailableError):
        planners.PlannerCache(tmp_path).get(forged)
    path.unlink()
    with pytest.raises(PlannerUnavailableError):
        planners.PlannerCache(tmp_path).get(protocol)


def _ppo(model_path: str) -> Protocol:
    spec = PlannerSpec(kind="ppo", model_path=model_path)
    return paper_ballthrow().model_copy(update={"planner": spec})


def test_a_missing_or_broken_ppo_model_is_refused(tmp_path: Path) -> None:
    models = planners.models_dir(tmp_path)
    models.mkdir()
    with pytest.raises(InvalidInputError, match="does not exist"):
        planners.prepare(_ppo(str(models / "missing.zip")), tmp_path)
    broken = models / "broken.zip"
    broken.write_bytes(b"not a model")
    for path in (str(broken), "broken.zip"):  # absolute, or relative to the models folder
        with pytest.raises(InvalidInputError, match="not a usable PPO model"):
            planners.prepare(_ppo(path), tmp_path)


def test_a_ppo_model_outside_the_models_folder_is_refused_alike(tmp_path: Path) -> None:
    models = planners.models_dir(tmp_path)
    models.mkdir()
    outside = tmp_path / "elsewhere.zip"
    outside.write_bytes(b"not a model")
    (models / "link.zip").symlink_to(outside)
    messages = set()
    for path in (str(outside), str(tmp_path / "missing.zip"), "../elsewhere.zip", "link.zip"):
        with pytest.raises(InvalidInputError) as refused:
            planners.prepare(_ppo(path), tmp_path)
        assert refused.value.field == "protocol.planner.model_path"
        messages.add(str(refused.value))
    assert len(messages) == 1  # nothing says whether the file exists
    assert "DEMOSHAPE_DATA_DIR/models" in messages.pop()


def test_a_refused_write_leaves_the_session_readable(context: ServiceContext) -> None:
    pid = _participant(context)
    demonstrations.record(context, pid, Throw(0.5))
    # A new lock version, nothing cached for it.
    session_events.end_familiarisation(context, pid, None)
    with pytest.raises(InvalidInputError):
        demonstrations.record(context, pid, Throw(50.0))  # reads the records, then rolls back
    with pytest.raises(InvalidInputError):
        demonstrations.record(context, pid, Throw(0.5, robot_base_position_m=-3.0))
    snapshot = sessions.session(context, pid)
    assert [d.landing_distance_m for d in snapshot.view.demonstrations] == [0.5]
    assert snapshot.view.steps[0].familiarisation is not None
    assert snapshot.view.steps[0].familiarisation.ended == "experimenter"
    assert (
        demonstrations.record(context, pid, Throw(0.7)).snapshot.instruction.demonstration_number
        == 2
    )
