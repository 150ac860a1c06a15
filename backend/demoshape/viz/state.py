"""What the 3D page shows of one session, read through the services.

A :class:`VizState` is a plain, comparable value: the page redraws only when it changes. The
frame is the robot's world frame of the protocol (:class:`~demoshape.study.protocol.Geometry`):
x along the robot's forward axis from its natural position, z up.

Over two features the stripes, the histogram and the status follow the landing distance (the
block's counts and target summed over the lateral intervals, the distance interval of the cell
asked for) and :attr:`VizState.cells` holds the grid, drawn on the floor with each cell's count
against its target; the robot is drawn where the instruction puts it in x and y (the station's
real robot follows x only, for now, so the page may show it sideways of the real one).

The latest throw (:attr:`VizState.latest`) is what the page animates, whichever step it
belongs to; the landing it reports (:attr:`VizState.landing`) is the current step's only, so
a block starts with no "last landing" although its first animation is the previous block's
last throw.
"""

from __future__ import annotations

from dataclasses import dataclass

from demoshape.services import sessions
from demoshape.services.context import ServiceContext
from demoshape.study.protocol import Protocol
from demoshape.study.session import SessionView
from demoshape.study.snapshot import SessionSnapshot
from demoshape.study.steps import StepKind


@dataclass(frozen=True)
class LatestThrow:
    """The session's latest demonstration: where the robot stood, where the ball landed."""

    id: int
    task: str
    direction: int
    base_position_m: float
    landing_distance_m: float | None
    valid: bool
    joints: tuple[tuple[float, ...], ...] | None
    base_position_y_m: float = 0.0


@dataclass(frozen=True)
class Landing:
    """Where a throw of the current step landed: its distance and the floor's x and y (world;
    over two features y is the robot's y plus the lateral offset, as the instruction measures
    it)."""

    distance_m: float
    x_m: float
    valid: bool
    y_m: float = 0.0


@dataclass(frozen=True)
class CellsView:
    """A block over two features: the lateral intervals, and per cell (row-major) the valid
    throws and the target; ``asked`` is the cell the robot asks for."""

    lateral_range_m: tuple[float, float]
    lateral_interval_m: float
    counts: tuple[int, ...]
    target_counts: tuple[int, ...]
    asked: int | None

    @property
    def n_lateral(self) -> int:
        """N2, the lateral intervals."""
        low, high = self.lateral_range_m
        return round((high - low) / self.lateral_interval_m)


@dataclass(frozen=True)
class VizState:
    """One participant's session as drawn: the block's histogram, the commanded position (its
    y is 0 over one feature)."""

    participant_id: int
    code: str
    state: str
    task: str
    direction: int
    condition: str | None
    commanded_base_m: float
    counts: tuple[int, ...]
    target_counts: tuple[int, ...]
    target_interval: int | None
    valid_range_m: tuple[float, float]
    interval_m: float
    target_area_x_m: float
    latest: LatestThrow | None
    landing: Landing | None
    cells: CellsView | None = None
    commanded_base_y_m: float = 0.0

    def interval_range_m(self, interval: int) -> tuple[float, float]:
        """The landing distances (m) of ``interval`` (0-based), as the page names it."""
        low = self.valid_range_m[0] + interval * self.interval_m
        return (low, low + self.interval_m)


def metres(distances: tuple[float, float]) -> str:
    """How the page names an interval: by its range of landing distances, e.g. "0.70–0.80 m"."""
    return f"{distances[0]:.2f}–{distances[1]:.2f} m"


def _along_distance(protocol: Protocol, per_cell: tuple[int, ...]) -> tuple[int, ...]:
    """Counts per distance interval: per cell counts summed over the lateral intervals."""
    cells = protocol.grid_binning()
    if cells is None:
        return per_cell
    n1, n2 = cells.shape
    return tuple(sum(per_cell[i * n2 : (i + 1) * n2]) for i in range(n1))


def _direction(protocol: Protocol, task: str) -> int:
    return next(t.direction for t in protocol.tasks if t.id == task)


def current_landing(view: SessionView) -> Landing | None:
    """The latest throw's landing in the current step (the whole session once it is over)."""
    current = view.current
    if current is None:
        demos = [d for d in view.demonstrations if d.voided_at is None]
    else:
        demos = list(view.live.get(current.step.index, ()))
    demo = demos[-1] if demos else None
    if demo is None or demo.landing_distance_m is None:
        return None
    distance = float(demo.landing_distance_m)
    direction = _direction(view.protocol, demo.task)
    y = (demo.robot_base_position_y_m or 0.0) + (demo.lateral_offset_m or 0.0)
    return Landing(distance, demo.robot_base_position_m + direction * distance, demo.valid, y)


def state_of(
    context: ServiceContext, snapshot: SessionSnapshot, known: LatestThrow | None = None
) -> VizState:
    """The drawn state of a session; ``known`` (the last throw drawn) saves re-reading joints."""
    view = snapshot.view
    protocol = view.protocol
    instruction = snapshot.instruction
    live = [d for d in view.demonstrations if d.voided_at is None]
    latest: LatestThrow | None = None
    if live:
        demo = live[-1]
        if known is not None and known.id == demo.id:
            latest = known
        else:
            latest = LatestThrow(
                id=demo.id,
                task=demo.task,
                direction=_direction(protocol, demo.task),
                base_position_m=demo.robot_base_position_m,
                landing_distance_m=demo.landing_distance_m,
                valid=demo.valid,
                joints=sessions.joints(context, demo.id) if demo.has_trajectory else None,
                base_position_y_m=demo.robot_base_position_y_m or 0.0,
            )
    current = view.current
    # The block on show: the current one, else the latest block with throws.
    block = current.step if current is not None and current.step.kind is StepKind.BLOCK else None
    if block is None:
        block = next(
            (s.step for s in reversed(view.steps) if s.step.kind is StepKind.BLOCK and s.attempts),
            None,
        )
    task = instruction.task or (latest.task if latest else protocol.tasks[0].id)
    commanded = instruction.base_position_m
    per_cell = view.counts(block) if block is not None else (0,) * protocol.n_cells
    return VizState(
        participant_id=snapshot.participant.id,
        code=snapshot.participant.code,
        state=view.state.value,
        task=task,
        direction=_direction(protocol, task),
        condition=block.condition if block is not None else None,
        commanded_base_m=view.robot_base_position_m if commanded is None else commanded,
        counts=_along_distance(protocol, per_cell),
        target_counts=_along_distance(protocol, protocol.target_counts()),
        target_interval=(
            instruction.target_interval
            if instruction.target_cell is None
            else instruction.target_cell[0]
        ),
        valid_range_m=(protocol.feature.low, protocol.feature.high),
        interval_m=protocol.feature.interval,
        target_area_x_m=protocol.geometry.target_area_x(_direction(protocol, task)),
        latest=latest,
        landing=current_landing(view),
        cells=_cells(protocol, per_cell, instruction.target_interval),
        commanded_base_y_m=_commanded_y(view, instruction.base_position_y_m),
    )


def _commanded_y(view: SessionView, instructed: float | None) -> float:
    """The robot's y: the instruction's, else where it stands (0 over one feature)."""
    if instructed is not None:
        return instructed
    return view.robot_base_position_y_m or 0.0


def _cells(protocol: Protocol, per_cell: tuple[int, ...], asked: int | None) -> CellsView | None:
    lateral = protocol.lateral
    if lateral is None:
        return None
    return CellsView(
        (lateral.low, lateral.high), lateral.interval, per_cell, protocol.target_counts(), asked
    )
