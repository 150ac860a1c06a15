"""``demoshape experiment bc``: the paper's Q2 (§IV-B.5, §V-B.2) where the truth is known.

Per seed: teachers drawn from the population fitted to the paper's natural landings
(:mod:`demoshape.sim.population`) walk a study of the paper's protocol, restricted to one task
and without the questionnaire, through the same session code the server runs (enrolment,
:func:`demonstrations.record`, the study's exact planner choosing each active instruction) on
an SQLite file of their own, migrated as the server's; familiarisation is ended at once by the
experimenter's event (a practice throw would teach nothing here). BC is then trained per
condition on the complete blocks (pooled as
:func:`~demoshape.experiments.bc_training.train_study` pools them) and both
policies are rolled out and thrown in the same simulator on the paper's test sets, the arm
clamped to its joint limits (:func:`~demoshape.sim.kinematics.within_limits`). Seeds run one
after the other; with ``workers`` = 2 the two conditions' policies train in two processes at
once, which halves the training (most of a seed's time) on two free cores (17.3 s -> 8.6 s for
two 60-epoch models, measured) but gains little when other jobs hold the cores, at the price
of a process start.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from demoshape.analysis.bc_experiment_stats import over_seeds, paired_row
from demoshape.analysis.paper_data import read_paper_data
from demoshape.core.reward import deviation
from demoshape.experiments.session_walk import SessionStuckError, WalkLimits, walk_session
from demoshape.learning.bc import BCConfig, BCPolicy, train_bc
from demoshape.learning.dataset import transitions
from demoshape.learning.evaluation import TEST_SETS, evaluate
from demoshape.services import demonstrations, enrolment, session_events, sessions
from demoshape.services.analysis_records import training_pools
from demoshape.services.context import ServiceContext, context_at
from demoshape.services.exports import StudyRecords, read_study
from demoshape.services.studies import create_study
from demoshape.sim.guided import PopulationTeacher, task_throw
from demoshape.sim.kinematics import hand_positions, within_limits
from demoshape.sim.population import (
    BIAS_SD,
    SIGMA_RANGE,
    Population,
    TeacherTraits,
    fit_population,
)
from demoshape.sim.throw_simulator import BallisticSimulator
from demoshape.store.migrate import upgrade
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.records import Throw
from demoshape.study.snapshot import SessionSnapshot

CONDITIONS = ("natural", "active")
# A session of two 12-throw blocks takes about 30 throws; 500 means it is stuck. No practice.
_LIMITS = WalkLimits(practice=0, throws=500)


class ExperimentError(RuntimeError):
    """A simulated session could not be finished (the message says whose and why)."""


@dataclass(frozen=True)
class ExperimentSettings:
    """What to run: the task, the seeds, teachers per seed, BC epochs, the guidance model."""

    task: str = "forward"
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    teachers: int = 17
    epochs: int = 300
    workers: int = 1
    bias_sd: float = BIAS_SD
    sigma_range: tuple[float, float] = SIGMA_RANGE
    test_sets: Mapping[str, NDArray[np.float64]] = field(default_factory=lambda: TEST_SETS)

    def __post_init__(self) -> None:
        task_throw(self.task)
        if not self.seeds:
            raise ValueError("--seeds must be at least 1")
        if self.teachers < 2:
            raise ValueError("--teachers must be at least 2 (a paired test needs them)")
        if self.epochs < 1:
            raise ValueError("--epochs must be at least 1")
        if self.workers not in (1, 2):
            raise ValueError("--workers must be 1 or 2 (one process per condition)")


def paper_population(root: Path, task: str) -> Population:
    """The population fitted to the natural landings of ``task`` in the paper's data at
    ``root`` (the folder holding ``forward/`` and ``backward/``)."""
    participants = read_paper_data(Path(root) / task).condition("natural")
    return fit_population([p.landing_distances for p in participants])


def experiment_protocol(task: str) -> Protocol:
    """The paper's protocol with only ``task`` and no questionnaire."""
    protocol = paper_ballthrow()
    tasks = [t for t in protocol.tasks if t.id == task]
    if not tasks:
        raise ValueError(f"the paper's protocol has no task {task!r}")
    return protocol.model_copy(
        update={"name": f"In-silico Q2, {task}", "tasks": tasks, "questionnaire": None}
    )


def _aim(snapshot: SessionSnapshot, protocol: Protocol) -> float | None:
    """The target area's position (interval units) when the robot asks for an interval."""
    instruction = snapshot.instruction
    if instruction.condition != "active" or instruction.robot_to_target_m is None:
        return None
    return float(protocol.binning().position(instruction.robot_to_target_m))


class ServiceStation:
    """A simulated station walking one participant's session through the use cases
    in-process; its familiarisation is ended at once (a practice throw would teach nothing)."""

    def __init__(
        self,
        context: ServiceContext,
        participant_id: int,
        teacher: PopulationTeacher,
        protocol: Protocol,
    ) -> None:
        self.context, self.participant_id = context, participant_id
        self.teacher, self.protocol = teacher, protocol
        self.snapshot = sessions.session(context, participant_id)

    def state(self) -> str:
        """The session's state as last read."""
        return self.snapshot.instruction.state

    def waiting_for_planner(self) -> bool:
        """Never: the experiment's planners are solved before the study is created."""
        return False

    def answer_questionnaire(self) -> None:
        """The experiment's protocol has no questionnaire."""
        raise SessionStuckError("the experiment's protocol asks for no questionnaire")

    def end_familiarisation(self) -> None:
        """End the practice step by the experimenter's event."""
        self.snapshot = session_events.end_familiarisation(
            self.context, self.participant_id, "simulated teacher: no practice needed"
        )

    def throw(self, index: int) -> None:
        """The teacher throws at the instruction's aim; the throw is recorded."""
        throw = self.teacher.demonstrate(
            _aim(self.snapshot, self.protocol), self.protocol.binning()
        )
        entry = Throw(
            landing_distance_m=round(max(throw.landing_distance_m, 0.0), 4),
            robot_base_position_m=self.snapshot.instruction.base_position_m,
            joints=tuple(tuple(float(v) for v in r) for r in throw.joint_trajectory),
            hand_poses=tuple(tuple(float(v) for v in r) for r in throw.hand_trajectory),
        )
        recorded = demonstrations.record(self.context, self.participant_id, entry)
        self.snapshot = recorded.snapshot


def collect(
    context: ServiceContext, protocol: Protocol, traits: Sequence[TeacherTraits], seed: int
) -> StudyRecords:
    """A study of ``protocol`` whose participants are the teachers ``traits``; its records."""
    study = create_study(context, protocol, name=f"{protocol.name}, seed {seed}")
    task = protocol.tasks[0].id
    children = np.random.SeedSequence([seed, 1]).spawn(len(traits))
    for child, trait in zip(children, traits, strict=True):
        participant = enrolment.enrol(context, study.id)
        teacher_seed = int(child.generate_state(1)[0])
        with PopulationTeacher(trait, teacher_seed, task) as teacher:
            station = ServiceStation(context, participant.id, teacher, protocol)
            try:
                walk_session(station, _LIMITS)
            except SessionStuckError as exc:
                raise ExperimentError(f"participant {participant.id}: {exc}") from exc
    return read_study(context, study.id)


def collection_summary(records: StudyRecords, protocol: Protocol) -> dict[str, Any]:
    """Per condition, the complete blocks' demonstrations and the mean over participants of
    their e_dev (eq. 6)."""
    binning = protocol.binning()
    target = np.asarray(protocol.target_counts())
    e_dev: dict[str, float] = {}
    stored: dict[str, int] = {}
    for by_condition in training_pools(records).values():
        for condition, demos in by_condition.items():
            per: dict[int | str, list[float]] = {}
            for d in demos:
                per.setdefault(d.participant, []).append(d.landing_distance)
            e_dev[condition] = float(
                np.mean([deviation(binning.counts(v), target) for v in per.values()])
            )
            stored[condition] = len(demos)
    return {"e_dev": e_dev, "demonstrations": stored}


def train_conditions(
    records: StudyRecords, config: BCConfig, workers: int = 1
) -> dict[str, BCPolicy]:
    """One policy per condition from the complete blocks (x_targ: the measured landing),
    trained in ``workers`` processes; the same policies whatever ``workers``."""
    ((_, pools),) = training_pools(records).items()
    jobs = []
    for condition in CONDITIONS:
        demos = pools.get(condition, [])
        if not demos:
            raise ExperimentError(f"no complete {condition} block to train on")
        participants = sorted({d.participant for d in demos}, key=str)
        jobs.append((transitions(demos), condition, participants))
    if workers == 1:
        return {
            c: train_bc(data, condition=c, participants=p, config=config) for data, c, p in jobs
        }
    with ProcessPoolExecutor(workers) as pool:
        futures = {
            c: pool.submit(train_bc, data, condition=c, participants=p, config=config)
            for data, c, p in jobs
        }
        return {c: future.result() for c, future in futures.items()}


def run_seed(
    population: Population, settings: ExperimentSettings, seed: int, work_dir: Path
) -> dict[str, Any]:
    """One seed: collect both conditions, train BC on each, evaluate on the test sets."""
    started = time.perf_counter()
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    traits = population.draw(settings.teachers, rng, settings.bias_sd, settings.sigma_range)
    url = f"sqlite:///{work_dir / f'seed-{seed}.db'}"
    upgrade(url)
    context = context_at(url, work_dir, password_cost="minimal")
    protocol = experiment_protocol(settings.task)
    try:
        records = collect(context, protocol, traits, seed)
    finally:
        context.dispose()
    collected = time.perf_counter()
    per_condition = train_conditions(
        records, BCConfig(epochs=settings.epochs, seed=seed), settings.workers
    )
    trained = time.perf_counter()
    config, _ = task_throw(settings.task)

    def fk(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(hand_positions(within_limits(np.atleast_2d(q)), config.posture)[0])

    with BallisticSimulator(config) as simulator:
        results = evaluate(per_condition, fk, simulator.landing_within_limits, settings.test_sets)
    return {
        "seed": seed,
        **collection_summary(records, protocol),
        "final_loss": {c: p.metadata.final_loss for c, p in per_condition.items()},
        "test_sets": {r.name: paired_row(r.errors["natural"], r.errors["active"]) for r in results},
        "seconds": {
            "collection": collected - started,
            "training": trained - collected,
            "evaluation": time.perf_counter() - trained,
        },
    }


def run_experiment(
    population: Population,
    settings: ExperimentSettings,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Every seed of ``settings`` (:func:`run_seed`) and the spread over seeds."""
    started = time.perf_counter()
    per_seed = []
    with tempfile.TemporaryDirectory(prefix="demoshape-bc-experiment-") as work:
        for seed in settings.seeds:
            per_seed.append(run_seed(population, settings, seed, Path(work)))
            if progress is not None:
                times = ", ".join(f"{k} {v:.1f} s" for k, v in per_seed[-1]["seconds"].items())
                progress(f"seed {seed} done: {times}")
    names = list(settings.test_sets)
    return {
        "task": settings.task,
        "seeds": list(settings.seeds),
        "teachers": settings.teachers,
        "demonstrations_per_block": experiment_protocol(settings.task).demonstrations_per_block,
        "epochs": settings.epochs,
        "workers": settings.workers,
        "population": population.as_dict(),
        "assumptions": {"bias_sd": settings.bias_sd, "sigma_range": list(settings.sigma_range)},
        "per_seed": per_seed,
        "over_seeds": {n: over_seeds([s["test_sets"][n] for s in per_seed]) for n in names},
        "seconds": time.perf_counter() - started,
    }
