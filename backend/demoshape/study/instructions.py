"""The next instruction: where the robot stands and, when active, which interval to aim for.

Natural collection: the robot stays at its natural position. Active collection: the planner
decides from the block's counts (and, if it learns the teacher, the block's throws so far)
where the teacher should aim; the robot stands so that the fixed target landing area lies at
that distance from it (interval i's centre for the paper's planners), clamped to its base
travel limits (see :class:`~demoshape.study.protocol.Geometry`). The offset is from where the
robot is now.

The design and its trade-offs: ``docs/design/study-instructions.md``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from demoshape.planning.base import Observation, Planner, PlannerDecision, decide
from demoshape.planning.baselines import NaturalPlanner
from demoshape.study.planner_state import PlannerStatus
from demoshape.study.session import FamiliarisationStatus, SessionView, StepStatus
from demoshape.study.steps import StepKind

_NATURAL = NaturalPlanner()
# Positions are reported to the tenth of a millimetre, which also hides float noise.
_DECIMALS = 4


@dataclass(frozen=True)
class Instruction:
    """What to do next; the placement fields are set for familiarisation and blocks."""

    state: str
    step_index: int | None = None
    task: str | None = None
    condition: str | None = None
    demonstration_number: int | None = None
    demonstrations_needed: int | None = None
    counts: tuple[int, ...] | None = None
    target_interval: int | None = None
    target_interval_m: tuple[float, float] | None = None
    base_position_m: float | None = None
    base_offset_m: float | None = None
    robot_to_target_m: float | None = None
    toward_target_area: bool | None = None
    clamped: bool = False
    planner_name: str | None = None
    planner_checksum: str | None = None
    planner_belief: dict[str, float] | None = None
    familiarisation: FamiliarisationStatus | None = None
    target_cell: tuple[int, int] | None = None
    target_lateral_m: tuple[float, float] | None = None
    base_position_y_m: float | None = None
    base_offset_y_m: float | None = None
    robot_to_target_y_m: float | None = None
    planner_wait: PlannerStatus | None = None


@dataclass(frozen=True)
class _Sideways:
    """An instruction's y placement over two features (all ``None`` over one)."""

    target_cell: tuple[int, int] | None = None
    target_lateral_m: tuple[float, float] | None = None
    base_position_y_m: float | None = None
    base_offset_y_m: float | None = None
    robot_to_target_y_m: float | None = None
    clamped: bool = False


def _bounds(edges: np.ndarray, interval: int) -> tuple[float, float]:
    return round(float(edges[interval]), _DECIMALS), round(float(edges[interval + 1]), _DECIMALS)


def _sideways(view: SessionView, lateral_interval: int | None) -> _Sideways:
    """Where the robot stands in y: the natural y, or so that the target area (on the natural
    throw line) lies at the lateral interval's centre from it, within the y limits."""
    cells = view.protocol.grid_binning()
    limits = view.protocol.geometry.y_limits()
    here = view.robot_base_position_y_m
    if cells is None or limits is None or here is None:
        return _Sideways()
    area = view.protocol.geometry.base_y
    desired = area
    bounds = None
    if lateral_interval is not None:
        bounds = _bounds(cells.second.edges, lateral_interval)
        desired = area - (cells.second.low + (lateral_interval + 0.5) * cells.second.width)
    base = min(max(desired, limits[0]), limits[1])
    return _Sideways(
        target_lateral_m=bounds,
        base_position_y_m=round(base, _DECIMALS),
        base_offset_y_m=round(base - here, _DECIMALS),
        robot_to_target_y_m=round(area - base, _DECIMALS),
        clamped=abs(base - desired) > 1e-9,
    )


def _toward(here: float, base: float, area: float) -> bool | None:
    """Whether moving from ``here`` to ``base`` brings the robot closer to the target area
    (``None``: it stays)."""
    if abs(base - here) < 10**-_DECIMALS / 2:
        return None
    return abs(area - base) < abs(area - here)


def _direction(view: SessionView, task: str) -> int:
    return next(t.direction for t in view.protocol.tasks if t.id == task)


def next_instruction(view: SessionView, active_planner: Planner | None) -> Instruction:
    """The instruction in effect for the session's current step.

    ``active_planner`` is needed only when the current step is an active block.
    """
    current = view.current
    if current is None or current.step.kind is StepKind.QUESTIONNAIRE:
        index = None if current is None else current.step.index
        return Instruction(state=view.state.value, step_index=index)
    step = current.step
    geometry = view.protocol.geometry
    task = str(step.task)
    here = view.robot_base_position_m
    area = geometry.target_area_x(_direction(view, task))
    if step.kind is StepKind.FAMILIARISATION:
        return _practice(view, current, area)
    counts = view.counts(step)
    planner: Planner = _NATURAL
    if step.condition == "active":
        if active_planner is None:
            raise ValueError("an active block needs the protocol's planner")
        planner = active_planner
    decision = decide(planner, np.asarray(counts, dtype=np.int64), _history(view, step.index))
    desired, interval, bounds, sideways = _aim(view, task, area, decision)
    base = min(max(desired, geometry.travel_min), geometry.travel_max)
    return Instruction(
        state=view.state.value,
        step_index=step.index,
        task=task,
        condition=step.condition,
        demonstration_number=current.valid + 1,
        demonstrations_needed=view.protocol.demonstrations_per_block,
        counts=counts,
        target_interval=interval,
        target_interval_m=bounds,
        base_position_m=round(base, _DECIMALS),
        base_offset_m=round(base - here, _DECIMALS),
        robot_to_target_m=round(abs(area - base), _DECIMALS),
        toward_target_area=_toward(here, base, area),
        clamped=abs(base - desired) > 1e-9 or sideways.clamped,
        planner_name=planner.name,
        planner_checksum=planner.checksum,
        planner_belief=None if decision is None else decision.belief,
        **_sideways_fields(sideways),
    )


def waiting_instruction(view: SessionView, status: PlannerStatus) -> Instruction:
    """The instruction of an active block whose planner is not ready: its progress, no
    placement, and the planner's ``status``."""
    current = view.current
    if current is None or current.step.condition != "active":
        raise ValueError("only an active block waits for its planner")
    step = current.step
    return Instruction(
        state=view.state.value,
        step_index=step.index,
        task=str(step.task),
        condition=step.condition,
        demonstration_number=current.valid + 1,
        demonstrations_needed=view.protocol.demonstrations_per_block,
        counts=view.counts(step),
        planner_wait=status,
    )


def _sideways_fields(sideways: _Sideways) -> dict[str, Any]:
    fields = asdict(sideways)
    del fields["clamped"]
    return fields


def _aim(
    view: SessionView, task: str, area: float, decision: PlannerDecision | None
) -> tuple[float, int | None, tuple[float, float] | None, _Sideways]:
    """The desired x, the interval (or cell) asked for, its distance bounds and the y
    placement: the paper's placement along the throw, and over two features the cell's."""
    binning = view.protocol.binning()
    if decision is None:
        return view.protocol.geometry.natural_base_x, None, None, _sideways(view, None)
    aim_m = binning.low + decision.aim * binning.width
    interval = decision.interval
    distance_interval, lateral_interval = interval, None
    cells = view.protocol.grid_binning()
    if cells is not None:
        distance_interval, lateral_interval = divmod(interval, cells.second.n_bins)
        aim_m = binning.low + (distance_interval + 0.5) * binning.width
    sideways = _sideways(view, lateral_interval)
    if lateral_interval is not None:
        sideways = replace(sideways, target_cell=(distance_interval, lateral_interval))
    bounds = _bounds(binning.edges, distance_interval)
    return area - _direction(view, task) * aim_m, interval, bounds, sideways


def _practice(view: SessionView, current: StepStatus, area: float) -> Instruction:
    """Familiarisation: the robot stands at its natural position."""
    base = view.protocol.geometry.natural_base_x
    return Instruction(
        state=view.state.value,
        step_index=current.step.index,
        task=str(current.step.task),
        base_position_m=round(base, _DECIMALS),
        base_offset_m=round(base - view.robot_base_position_m, _DECIMALS),
        robot_to_target_m=round(abs(area - base), _DECIMALS),
        toward_target_area=_toward(view.robot_base_position_m, base, area),
        familiarisation=current.familiarisation,
        **_sideways_fields(_sideways(view, None)),
    )


def _history(view: SessionView, step_index: int) -> list[Observation]:
    """The block's measured throws as (aim, landing) positions in interval units."""
    binning = view.protocol.binning()
    low, width = binning.low, binning.width
    # Binning.position in plain floats (the same IEEE operations, without numpy's per-call cost).
    history = []
    for demo in view.live.get(step_index, ()):
        aim, landing = demo.robot_to_target_m, demo.landing_distance_m
        if aim is not None and landing is not None:
            history.append(Observation((aim - low) / width, (landing - low) / width))
    return history
