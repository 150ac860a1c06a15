"""``simulate-study``: a whole study with simulated teachers, through the study server's API.

The design and its trade-offs: ``docs/design/experiments-simulated_study.md``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from contextlib import nullcontext
from typing import Any

import numpy as np

from demoshape.client import ApiClient, ApiError, Demonstration, connect, paths
from demoshape.experiments.session_walk import SessionStuckError, WalkLimits, walk_session
from demoshape.experiments.simulated_study_report import analyse_export
from demoshape.sim.lateral import LateralTeachers
from demoshape.sim.robot_hands import RobotHands
from demoshape.sim.teacher import TaskTeachers, Throw

SESSION_THROW_LIMIT = 1000
"""A session of the paper's protocol takes about 60 throws; this many means it is stuck."""
PRACTICE_LIMIT = 30
"""Practice throws after which the experimenter ends a familiarisation step by hand."""
# Requests failing in transport are sent again this many times (submissions carry an
# Idempotency-Key, so a retry after a dropped connection cannot store a throw twice).
_RETRIES = 2
# Plausible questionnaire means on a 1-5 scale: the paper's participants rated the diversity of
# landing distances as more important than the arm's speed or the hand's final position.
_ITEM_MEANS = {"landing_distance_diversity": 4.2}
_DEFAULT_ITEM_MEAN = 3.2
_MOVED_BY = ("robot", "manual", "unconfirmed")
PLANNER_WAIT_S = 600.0
"""How long an active block waits for the server to solve its planner in the background."""


class StudyRunError(RuntimeError):
    """The server refused a step of the simulated study (the message says which)."""


def teacher_seeds(seed: int, participants: int) -> list[int]:
    """Independent teacher seeds derived from the study's seed, one per participant."""
    children = np.random.SeedSequence(seed).spawn(participants)
    return [int(child.generate_state(1)[0]) for child in children]


def demonstration_body(
    throw: Throw, base_position_m: float | None, lateral_offset_m: float | None = None
) -> Demonstration:
    """The API body of a simulated throw: landing distance, where the robot stood, trajectory
    (and over two features the lateral offset)."""
    body: Demonstration = {
        "landing_distance_m": round(max(throw.landing_distance_m, 0.0), 4),
        "trajectory": {
            "joints": throw.joint_trajectory.tolist(),
            "hand_poses": throw.hand_trajectory.tolist(),
        },
    }
    if base_position_m is not None:
        body["robot_base_position_m"] = float(base_position_m)
    if lateral_offset_m is not None:
        body["lateral_offset_m"] = round(lateral_offset_m, 4)
    return body


def aim_of(instruction: Mapping[str, Any]) -> float | None:
    """Where the teacher aims: the target area when the robot asks for an interval, else None."""
    if instruction.get("condition") == "active" and instruction.get("target_interval") is not None:
        return float(instruction["robot_to_target_m"])
    return None


def lateral_aim_of(instruction: Mapping[str, Any]) -> float | None:
    """Where the teacher aims sideways: the target area when the robot asks for a cell."""
    if instruction.get("condition") == "active" and instruction.get("target_cell") is not None:
        return float(instruction["robot_to_target_y_m"])
    return None


def _lateral(instruction: Mapping[str, Any], sideways: LateralTeachers) -> float | None:
    """The throw's lateral offset over two features (``None``: the protocol bins one)."""
    if instruction.get("base_position_y_m") is None:
        return None
    return sideways.offset(instruction.get("task"), lateral_aim_of(instruction))


def questionnaire_answers(
    items: list[str], scale_min: int, scale_max: int, rng: np.random.Generator
) -> dict[str, int]:
    """Seeded Likert scores around plausible item means (see ``_ITEM_MEANS``)."""
    stretch = (scale_max - scale_min) / 4
    answers = {}
    for item in items:
        mean = scale_min + (_ITEM_MEANS.get(item, _DEFAULT_ITEM_MEAN) - 1) * stretch
        score = round(mean + rng.normal(0.0, 0.8 * stretch))
        answers[item] = int(min(max(score, scale_min), scale_max))
    return answers


def _answer_questionnaire(api: ApiClient, participant_id: int, rng: np.random.Generator) -> None:
    participant = api.participant(participant_id)
    token = paths.questionnaire_token(str(participant["questionnaire_url"]))
    form = api.questionnaire(token)
    items = [str(item["id"]) for item in form["items"]]
    answers = questionnaire_answers(items, int(form["scale_min"]), int(form["scale_max"]), rng)
    api.submit_questionnaire(token, answers)


def _throw_body(
    api: ApiClient,
    participant_id: int,
    throw: Throw,
    instruction: Mapping[str, Any],
    hands: RobotHands | None,
    lateral_offset_m: float | None,
) -> Demonstration:
    """The throw's body; with ``hands``, once the robot arrived and recorded the throw."""
    if hands is None:
        return demonstration_body(throw, instruction.get("base_position_m"), lateral_offset_m)
    hands.arrived(api, participant_id)
    hands.demonstrate(api, participant_id, throw.joint_trajectory)
    body: Demonstration = {"landing_distance_m": round(max(throw.landing_distance_m, 0.0), 4)}
    if lateral_offset_m is not None:
        body["lateral_offset_m"] = round(lateral_offset_m, 4)
    return body


class PlannerWait:
    """How long a session has waited for its planner, up to :data:`PLANNER_WAIT_S`."""

    def __init__(
        self,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.sleep = sleep
        self.clock = clock
        self.deadline: float | None = None

    def waited(self, instruction: Mapping[str, Any]) -> bool:
        """Whether ``instruction`` waits for its planner, after sleeping its ``retry_after_s``
        (an active block waits for a planner being solved; a failed one raises)."""
        planner = instruction.get("planner")
        if planner is None:
            self.deadline = None
            return False
        if planner["state"] == "failed":
            raise StudyRunError(f"the study's planner failed: {planner['detail']}")
        if self.deadline is None:
            self.deadline = self.clock() + PLANNER_WAIT_S
        if self.clock() >= self.deadline:
            raise StudyRunError(f"the study's planner was not ready within {PLANNER_WAIT_S} s")
        self.sleep(min(float(planner["retry_after_s"] or 1), self.deadline - self.clock()))
        return True


class ApiStation:
    """A simulated station walking one participant's session through the REST API."""

    def __init__(
        self,
        api: ApiClient,
        participant_id: int,
        teachers: TaskTeachers,
        seed: int,
        hands: RobotHands | None,
        planner: PlannerWait,
    ) -> None:
        self.api, self.participant_id = api, participant_id
        self.teachers, self.hands, self.planner = teachers, hands, planner
        self.rng = np.random.default_rng(seed)
        self.sideways = LateralTeachers(seed)
        self.session = api.session(participant_id)

    def state(self) -> str:
        """The session's state as last read."""
        return str(self.session["state"])

    def waiting_for_planner(self) -> bool:
        """Whether an active block waits for its planner being solved (then read again)."""
        if not self.planner.waited(self.session["next"]):
            return False
        self.session = self.api.session(self.participant_id)
        return True

    def answer_questionnaire(self) -> None:
        """Answer with plausible ratings (:func:`questionnaire_answers`)."""
        _answer_questionnaire(self.api, self.participant_id, self.rng)
        self.session = self.api.session(self.participant_id)

    def end_familiarisation(self) -> None:
        """End the practice step as the experimenter does."""
        self.api.end_familiarisation(self.participant_id)
        self.session = self.api.session(self.participant_id)

    def throw(self, index: int) -> None:
        """The task's teacher throws at the instruction's aim; the answer carries the
        session's state and next instruction, so no extra read."""
        instruction = self.session["next"]
        throw = self.teachers.for_task(instruction.get("task")).demonstrate(aim_of(instruction))
        lateral = _lateral(instruction, self.sideways)
        body = _throw_body(self.api, self.participant_id, throw, instruction, self.hands, lateral)
        self.session = self.api.submit_demonstration(
            self.participant_id, body, idempotency_key=f"sim-{self.participant_id}-{index}"
        )


def run_session(
    api: ApiClient,
    participant_id: int,
    teachers: TaskTeachers,
    seed: int,
    hands: RobotHands | None = None,
    planner: PlannerWait | None = None,
) -> int:
    """Walk one participant's session to its end; returns the number of throws submitted.

    With ``hands`` each throw waits for the station's robot and is recorded on it; an active
    block waits for its planner (``planner``). A refused request raises
    :class:`~demoshape.client.ApiError`, a session that cannot go on :class:`StudyRunError`.
    """
    station = ApiStation(api, participant_id, teachers, seed, hands, planner or PlannerWait())
    try:
        return walk_session(station, WalkLimits(PRACTICE_LIMIT, SESSION_THROW_LIMIT))
    except SessionStuckError as exc:
        raise StudyRunError(f"participant {participant_id}: {exc}") from exc


def _study_id(api: ApiClient, study: str | None, preset: str) -> int:
    """A new study's id (of ``preset``), or the id of the study ``study`` names (all
    digits: an id, else a name, which must be one study's)."""
    if study is None:
        return int(api.create_study(preset)["id"])
    value = study.strip()
    if value.isascii() and value.isdigit():
        return int(api.study(int(value))["id"])
    every = api.studies(include_archived=True)
    ids = [int(s["id"]) for s in every if s["name"] == value]
    if len(ids) == 1:
        return ids[0]
    if ids:
        raise StudyRunError(f"{len(ids)} studies are named {value!r} (ids {ids}): give the id")
    known = ", ".join(f"{s['id']} ({s['name']!r})" for s in every) or "none"
    raise StudyRunError(f"there is no study named {value!r}; the studies' ids: {known}")


def _run_study(
    api: ApiClient,
    participants: int,
    seed: int,
    study: str | None,
    preset: str,
    hands: RobotHands | None,
) -> tuple[int, list[int], int, dict[str, Any]]:
    """The study's id, the enrolled participants, the throws submitted and the JSON export."""
    study_id = _study_id(api, study, preset)
    enrolled: list[int] = []
    submitted = 0
    for teacher_seed in teacher_seeds(seed, participants):
        enrolled.append(int(api.enrol(study_id)["id"]))
        with TaskTeachers(teacher_seed) as teachers:
            submitted += run_session(api, enrolled[-1], teachers, teacher_seed, hands)
    return study_id, enrolled, submitted, api.export(study_id)


def run_simulated_study(
    server_url: str,
    token: str | None,
    participants: int,
    seed: int,
    study: str | None = None,
    preset: str = "paper-ballthrow",
    robot: str | None = None,
) -> dict[str, Any]:
    """Run ``participants`` simulated sessions on the server and analyse the study's export.

    Creates a study of ``preset`` unless ``study`` names one (by id or name). Same seed and a
    fresh study, same throws. ``robot`` is the URL of the simulated Pepper the server drives:
    each throw is then recorded on it. Returns the study, the participants, counts (with how
    each throw's robot got there), timing and the analysis (see
    :func:`~demoshape.experiments.simulated_study_report.analyse_export`). A
    request the server refuses raises :class:`StudyRunError`, the simulated robot failing
    :class:`~demoshape.sim.robot_hands.RobotHandsError`.
    """
    if participants < 1:
        raise ValueError("--participants must be at least 1")
    started = time.perf_counter()
    try:
        with (
            connect(server_url, token, retries=_RETRIES) as api,
            RobotHands(robot) if robot is not None else nullcontext() as hands,
        ):
            study_id, enrolled, submitted, export = _run_study(
                api, participants, seed, study, preset, hands
            )
    except ApiError as exc:
        raise StudyRunError(str(exc)) from exc
    elapsed = time.perf_counter() - started
    demos = [d for p in export["participants"] for d in p["demonstrations"]]
    moved_by = {how: sum(d["robot_moved_by"] == how for d in demos) for how in _MOVED_BY}
    return {
        "server": server_url,
        "robot": robot,
        "study_id": study_id,
        "seed": seed,
        "participants": enrolled,
        "demonstrations_submitted": submitted,
        "demonstrations_in_export": len(demos),
        "robot_moved_by": moved_by,
        "seconds": elapsed,
        "analysis": analyse_export(export),
    }
