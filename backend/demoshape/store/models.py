"""The database schema as typed SQLAlchemy 2 models.

Nothing recorded about a session is overwritten: a wrong demonstration is marked void (once,
with a reason) and re-entered as a new row pointing at it, and every session step (pause,
resume, withdraw, end of familiarisation) is an appended event. The participant's lock version
is bumped by every write to its session, so two concurrent writers cannot both succeed.
A throw the server refused to store from a station's offline queue is kept as a refused entry
until the experimenter re-enters or dismisses it; that changes no session state, so it leaves
the lock version alone.
A briefing shown and a questionnaire answer's exclusion (or its undoing) are kept in tables
of their own, which the session's derivation never reads, so they leave it alone as well.
An erased participant's rows are deleted; what is left is an :class:`Erasure`, an audit row
with nothing personal in it.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any, ClassVar

from sqlalchemy import JSON, Boolean, Float, ForeignKey, Integer, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from demoshape.store.types import UTCDateTime


class Base(DeclarativeBase):
    """Declarative base of every model."""

    type_annotation_map: ClassVar[dict[Any, Any]] = {
        datetime: UTCDateTime(),
        dict[str, Any]: JSON,
        list[Any]: JSON,
    }


class User(Base):
    """An account, ``admin`` or ``experimenter`` (the first admin is created on first run)."""

    __tablename__ = "users"

    id: Mapped[int] = mapped_column(primary_key=True)
    username: Mapped[str] = mapped_column(String(80), unique=True)
    password_hash: Mapped[str] = mapped_column(String(255))
    role: Mapped[str] = mapped_column(String(20), server_default="experimenter")
    created_at: Mapped[datetime]


class ApiToken(Base):
    """A Bearer token; only its sha256 is stored, and revoking it deletes the row. A token
    without a user (issued before there was one) speaks for the first admin. ``minted_by``:
    the token whose revocation revokes this one too (see ``store.accounts.revoke_token``)."""

    __tablename__ = "api_tokens"

    id: Mapped[int] = mapped_column(primary_key=True)
    token_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    name: Mapped[str] = mapped_column(String(120))
    user_id: Mapped[int | None] = mapped_column(ForeignKey("users.id"))
    created_at: Mapped[datetime]
    expires_at: Mapped[datetime | None]
    minted_by: Mapped[int | None] = mapped_column(index=True)


class LoginAttempt(Base):
    """A counted login attempt of ``username`` from ``address``, kept while it is in the rate
    limit's window (:mod:`demoshape.services.login_limits`); a success deletes the key's."""

    __tablename__ = "login_attempts"

    id: Mapped[int] = mapped_column(primary_key=True)
    address: Mapped[str] = mapped_column(String(100), index=True)
    username: Mapped[str] = mapped_column(String(80))
    started_at: Mapped[datetime] = mapped_column(index=True)


class Study(Base):
    """A study: a name, its versioned protocol, and when it was archived (if it is)."""

    __tablename__ = "studies"

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime]
    archived_at: Mapped[datetime | None]
    protocols: Mapped[list[ProtocolVersion]] = relationship(
        back_populates="study", order_by="ProtocolVersion.version"
    )


class ProtocolVersion(Base):
    """One version of a study's protocol, as canonical JSON with its sha256."""

    __tablename__ = "protocol_versions"
    __table_args__ = (UniqueConstraint("study_id", "version"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id"), index=True)
    version: Mapped[int] = mapped_column(Integer)
    body: Mapped[dict[str, Any]]
    checksum: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime]
    study: Mapped[Study] = relationship(back_populates="protocols")


class PlannerSolve(Base):
    """An exact policy solved off the request path, one row per policy file: ``solving``
    (``solver``: the process that took it, null until one does), ``ready`` (``checksum``: the
    policy's) or ``failed`` (``detail``: why); ``problem`` and ``objective`` say what to solve."""

    __tablename__ = "planner_solves"

    policy: Mapped[str] = mapped_column(String(200), primary_key=True)
    state: Mapped[str] = mapped_column(String(16))
    detail: Mapped[str | None] = mapped_column(Text)
    checksum: Mapped[str | None] = mapped_column(String(64))
    problem: Mapped[dict[str, Any]]
    objective: Mapped[str] = mapped_column(String(16))
    solver: Mapped[str | None] = mapped_column(String(100))
    requested_at: Mapped[datetime]
    finished_at: Mapped[datetime | None]


class Participant(Base):
    """A pseudonymous participant with their counterbalanced orders."""

    __tablename__ = "participants"
    __table_args__ = (UniqueConstraint("study_id", "ordinal"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id"), index=True)
    protocol_version_id: Mapped[int] = mapped_column(ForeignKey("protocol_versions.id"))
    ordinal: Mapped[int] = mapped_column(Integer)
    code: Mapped[str] = mapped_column(String(32), unique=True)
    condition_order: Mapped[list[Any]]
    task_order: Mapped[list[Any]]
    questionnaire_order: Mapped[list[Any]]
    questionnaire_token: Mapped[str] = mapped_column(String(64), unique=True)
    override_reason: Mapped[str | None] = mapped_column(Text)
    enrolled_at: Mapped[datetime]
    lock_version: Mapped[int] = mapped_column(Integer)
    # The kinesthetic recording last started for the session (migration 0014): the version it
    # belongs to and the server run that holds it; read and written only by store.recordings.
    recording_version: Mapped[int | None] = mapped_column(Integer, deferred=True)
    recording_run: Mapped[str | None] = mapped_column(String(32), deferred=True)
    protocol: Mapped[ProtocolVersion] = relationship()


class Demographics(Base):
    """Optional demographics, kept apart from the pseudonymous session data."""

    __tablename__ = "demographics"

    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), primary_key=True)
    age_bracket: Mapped[str | None] = mapped_column(String(40))
    gender: Mapped[str | None] = mapped_column(String(40))
    coding_experience: Mapped[str | None] = mapped_column(String(40))
    ball_throwing_experience: Mapped[str | None] = mapped_column(String(40))


class Demonstration(Base):
    """One throw: a practice throw or a block demonstration, with the planner's decision."""

    __tablename__ = "demonstrations"
    __table_args__ = (UniqueConstraint("participant_id", "idempotency_key"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), index=True)
    step_index: Mapped[int] = mapped_column(Integer)
    phase: Mapped[str] = mapped_column(String(20))
    task: Mapped[str] = mapped_column(String(40))
    condition: Mapped[str | None] = mapped_column(String(40))
    attempt: Mapped[int] = mapped_column(Integer)
    landing_distance_m: Mapped[float | None] = mapped_column(Float)
    valid: Mapped[bool] = mapped_column(Boolean)
    interval: Mapped[int | None] = mapped_column(Integer)
    robot_base_position_m: Mapped[float] = mapped_column(Float)
    robot_moved_by: Mapped[str] = mapped_column(String(20), server_default="unconfirmed")
    counts_before: Mapped[list[Any] | None] = mapped_column(JSON)
    target_interval: Mapped[int | None] = mapped_column(Integer)
    robot_to_target_m: Mapped[float | None] = mapped_column(Float)
    base_offset_m: Mapped[float | None] = mapped_column(Float)
    planner_name: Mapped[str | None] = mapped_column(String(40))
    planner_checksum: Mapped[str | None] = mapped_column(String(64))
    planner_belief: Mapped[dict[str, Any] | None] = mapped_column(JSON)
    # Trajectories are read only by exports, so session queries leave them out.
    has_trajectory: Mapped[bool] = mapped_column(Boolean)
    joints: Mapped[list[Any] | None] = mapped_column(JSON, deferred=True)
    hand_poses: Mapped[list[Any] | None] = mapped_column(JSON, deferred=True)
    created_at: Mapped[datetime]
    idempotency_key: Mapped[str | None] = mapped_column(String(200))
    request_sha256: Mapped[str | None] = mapped_column(String(64))
    replaces_id: Mapped[int | None] = mapped_column(ForeignKey("demonstrations.id"))
    voided_at: Mapped[datetime | None]
    void_reason: Mapped[str | None] = mapped_column(Text)
    # A protocol over two features (migration 0011): the second measurement, the robot's y
    # and the cell asked for as its two intervals; null for one feature.
    lateral_offset_m: Mapped[float | None] = mapped_column(Float)
    robot_base_position_y_m: Mapped[float | None] = mapped_column(Float)
    target_cell: Mapped[list[Any] | None] = mapped_column(JSON)
    # Why a throw has no trajectory although a recording for it was under way (migration
    # 0013: connection, detached, taken_over; restarted since 0014); null when nothing was lost.
    recording_lost: Mapped[str | None] = mapped_column(String(20))
    # The step a refused entry was typed under, when the throw re-entering it was stored in
    # another step (migration 0015); null otherwise.
    re_entered_from_step_index: Mapped[int | None] = mapped_column(Integer)


class SessionEvent(Base):
    """An appended session event: pause, resume, withdraw, familiarisation ended."""

    __tablename__ = "session_events"

    id: Mapped[int] = mapped_column(primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), index=True)
    kind: Mapped[str] = mapped_column(String(40))
    step_index: Mapped[int] = mapped_column(Integer)
    reason: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[datetime]


class QuestionnaireResponse(Base):
    """The participant's single questionnaire submission."""

    __tablename__ = "questionnaire_responses"

    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), primary_key=True)
    answers: Mapped[dict[str, Any]]
    submitted_at: Mapped[datetime]


class BriefingShown(Base):
    """A condition's briefing shown to the experimenter at the start of a block (once a step)."""

    __tablename__ = "briefings_shown"
    __table_args__ = (UniqueConstraint("participant_id", "step_index"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"))
    step_index: Mapped[int] = mapped_column(Integer)
    condition: Mapped[str] = mapped_column(String(40))
    shown_at: Mapped[datetime]


class QuestionnaireExclusion(Base):
    """One decision on a questionnaire answer: ``excluded`` from the analysis, or included
    again; appended, never changed (the newest row is in effect)."""

    __tablename__ = "questionnaire_exclusions"

    id: Mapped[int] = mapped_column(primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), index=True)
    excluded: Mapped[bool] = mapped_column(Boolean)
    reason: Mapped[str] = mapped_column(Text)
    decided_by: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime]


class RefusedEntry(Base):
    """A throw a station typed that the server refused to store, kept until dealt with.

    ``instruction`` is what the station showed when it was typed (step, condition, aim, robot
    position); over two features the lateral offset and the robot's y are kept too (null over
    one). It is closed once, either ``re-entered`` (``demonstration_id``: the stored
    throw) or ``dismissed`` with a reason.
    """

    __tablename__ = "refused_entries"
    __table_args__ = (UniqueConstraint("participant_id", "idempotency_key"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    participant_id: Mapped[int] = mapped_column(ForeignKey("participants.id"), index=True)
    idempotency_key: Mapped[str] = mapped_column(String(200))
    landing_distance_m: Mapped[float | None] = mapped_column(Float)
    robot_base_position_m: Mapped[float | None] = mapped_column(Float)
    # A protocol over two features (migration 0012): the lateral offset typed, the robot's y.
    lateral_offset_m: Mapped[float | None] = mapped_column(Float)
    robot_base_position_y_m: Mapped[float | None] = mapped_column(Float)
    instruction: Mapped[dict[str, Any]]
    station: Mapped[str] = mapped_column(String(120))
    status: Mapped[int] = mapped_column(Integer)
    reason: Mapped[str] = mapped_column(Text)
    typed_at: Mapped[datetime]
    created_at: Mapped[datetime]
    closed_at: Mapped[datetime | None]
    resolution: Mapped[str | None] = mapped_column(String(20))
    dismiss_reason: Mapped[str | None] = mapped_column(Text)
    demonstration_id: Mapped[int | None] = mapped_column(ForeignKey("demonstrations.id"))


class Erasure(Base):
    """The audit of one erasure: which study, when, by whom and why; nothing personal.

    ``ordinals_issued`` is the highest enrolment number the study had given out when the
    participant was erased and ``participant_ids_issued`` the highest participant id, so that
    neither is ever given to someone else (SQLite would reuse the highest id); neither says
    which participant was erased.
    """

    __tablename__ = "erasures"

    id: Mapped[int] = mapped_column(primary_key=True)
    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id"), index=True)
    ordinals_issued: Mapped[int] = mapped_column(Integer)
    participant_ids_issued: Mapped[int] = mapped_column(Integer)
    erased_at: Mapped[datetime]
    erased_by: Mapped[str] = mapped_column(String(200))
    reason: Mapped[str] = mapped_column(Text)


class RobotEvaluation(Base):
    """One evaluation of a study's BC policies played on the robot (§V-B.2): the targets,
    the models it plays (the manifest's checksums), the seed of its stored trial order."""

    __tablename__ = "robot_evaluations"

    id: Mapped[int] = mapped_column(primary_key=True)
    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id"), index=True)
    test_set: Mapped[str] = mapped_column(String(200))
    targets: Mapped[list[Any]]
    seed: Mapped[int] = mapped_column(Integer)
    models_dir: Mapped[str] = mapped_column(Text)
    models_checksum: Mapped[str] = mapped_column(String(64))
    robot_url: Mapped[str] = mapped_column(String(300))
    created_at: Mapped[datetime]
    completed_at: Mapped[datetime | None]


class RobotEvaluationTrial(Base):
    """One throw of an evaluation, in its stored place of the order: the trajectory played
    (clipped to the joint limits) and, once typed, the measured landing (``measured``) or
    that there is none (``skipped``)."""

    __tablename__ = "robot_evaluation_trials"
    __table_args__ = (UniqueConstraint("evaluation_id", "position"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    evaluation_id: Mapped[int] = mapped_column(ForeignKey("robot_evaluations.id"), index=True)
    position: Mapped[int] = mapped_column(Integer)
    task: Mapped[str] = mapped_column(String(40))
    condition: Mapped[str] = mapped_column(String(40))
    target_m: Mapped[float] = mapped_column(Float)
    joints: Mapped[list[Any]]
    # How far the policy's rollout went beyond a joint limit before it was clipped (rad).
    beyond_limits_rad: Mapped[float] = mapped_column(Float)
    played_at: Mapped[datetime | None]
    outcome: Mapped[str | None] = mapped_column(String(20))
    landing_m: Mapped[float | None] = mapped_column(Float)
    entered_at: Mapped[datetime | None]
