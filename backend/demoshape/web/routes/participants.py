"""A participant's session: state, throws, corrections, familiarisation, pause, withdraw."""

from __future__ import annotations

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from demoshape.services import (
    demonstrations,
    robot_recording,
    session_events,
    sessions,
)
from demoshape.services.context import ServiceContext
from demoshape.services.demonstrations import Recorded
from demoshape.services.transactions import run_transaction
from demoshape.station import follow
from demoshape.study.records import MovedBy, Throw, measured
from demoshape.study.snapshot import SessionSnapshot
from demoshape.web.convert import (
    demonstration_out,
    instruction_out,
    participant_detail_out,
    robot_out,
    session_out,
)
from demoshape.web.deps import (
    ContextDep,
    Experimenter,
    IdempotencyKey,
    SettingsDep,
)
from demoshape.web.openapi_problems import link
from demoshape.web.participant_schemas import ParticipantDetailOut
from demoshape.web.preconditions import ExpectedVersion, QueuePlace, etag, tag
from demoshape.web.problems import PLANNER_FAILED, PLANNER_SOLVING, PREDECESSOR_NOT_STORED
from demoshape.web.routes.ids import DemonstrationId, ParticipantId
from demoshape.web.routing import ApiRoute
from demoshape.web.schemas import (
    CorrectionIn,
    DemonstrationIn,
    DemonstrationOut,
    ReasonIn,
    SessionOut,
    SubmissionIn,
    SubmissionOut,
)

router = APIRouter(
    prefix="/api/participants", tags=["sessions"], dependencies=[Experimenter], route_class=ApiRoute
)


def _throw(body: DemonstrationIn) -> Throw:
    trajectory = body.trajectory
    return Throw(
        **measured(body),
        joints=None if trajectory is None else tuple(tuple(r) for r in trajectory.joints),
        hand_poses=None if trajectory is None else tuple(tuple(r) for r in trajectory.hand_poses),
    )


def _submission(context: ServiceContext, recorded: Recorded) -> SubmissionOut:
    return SubmissionOut(
        demonstration=demonstration_out(recorded.demonstration),
        next=instruction_out(recorded.snapshot.instruction),
        state=recorded.snapshot.view.state.value,
        version=recorded.snapshot.version,
        robot=robot_out(follow.attend(context.robot, recorded.snapshot)),
    )


def _stepped(context: ServiceContext, snapshot: SessionSnapshot, response: Response) -> SessionOut:
    out = session_out(snapshot, follow.attend(context.robot, snapshot))
    tag(response, out.version)
    return out


def _reason(body: ReasonIn | None) -> str | None:
    return None if body is None else body.reason


# The routes are ``async`` and run their transaction with ``run_transaction``: on SQLite all
# of a station's requests then run on the event loop, without thread hand-offs (see
# demoshape.services.transactions).


@router.get("/{participant_id}")
async def get_participant(
    participant_id: ParticipantId, context: ContextDep, settings: SettingsDep
) -> ParticipantDetailOut:
    """The participant with orders, questionnaire link and the demographics typed at
    enrolment."""
    detail = await run_transaction(context, sessions.participant, participant_id)
    return participant_detail_out(detail, settings.public_url)


_WRITES = {
    "SubmitDemonstration": "demonstrations",
    "EndFamiliarisation": "familiarisation/end",
    "Pause": "pause",
    "Resume": "resume",
    "Withdraw": "withdraw",
}
# A session's ETag is what its next write sends as If-Match.
_WITH_ITS_VERSION = {
    "headers": {"ETag": {"description": "The session's version.", "schema": {"type": "string"}}},
    "links": {
        name: link(
            "post",
            f"/api/participants/{{participant_id}}/{path}",
            participant_id="$request.path.participant_id",
            **{"header.If-Match": "$response.header.ETag"},
        )
        for name, path in _WRITES.items()
    }
    | {
        "SubmitFirstOfQueue": link(
            "post",
            "/api/participants/{participant_id}/demonstrations",
            participant_id="$request.path.participant_id",
            **{"header.If-Match": "$response.header.ETag", "header.Queue-Predecessor": "none"},
        )
    },
}


@router.get("/{participant_id}/session", responses={200: _WITH_ITS_VERSION})
async def get_session(
    participant_id: ParticipantId, context: ContextDep, response: Response
) -> SessionOut:
    """The session's state, progress and the next instruction; its version is the ``ETag``.

    With a robot attached, the answer gives the robot this session's instruction (it serves
    the session that last received one) and shows its state, which is not part of the
    version."""
    snapshot = await run_transaction(context, sessions.session, participant_id)
    return _stepped(context, snapshot, response)


@router.post(
    "/{participant_id}/demonstrations",
    status_code=201,
    response_model=SubmissionOut,
    responses={
        201: {
            "headers": {"ETag": {"description": "The session's version after it."}},
            "links": {
                "CorrectDemonstration": link(
                    "post",
                    "/api/participants/{participant_id}/demonstrations/{demonstration_id}"
                    "/correction",
                    participant_id="$request.path.participant_id",
                    demonstration_id="$response.body#/demonstration/id",
                ),
                # The throw a station queued after this one names it and expects this ETag.
                "SubmitNextOfQueue": link(
                    "post",
                    "/api/participants/{participant_id}/demonstrations",
                    participant_id="$request.path.participant_id",
                    **{
                        "header.If-Match": "$response.header.ETag",
                        "header.Queue-Predecessor": "$request.header.Idempotency-Key",
                    },
                ),
            },
        },
        409: {
            "description": "Not allowed in the session's state, a refused entry dealt with "
            f"already, (type {PREDECESSOR_NOT_STORED}) a throw from a station's queue whose "
            "predecessor (Queue-Predecessor) was not stored: an earlier entry was refused, or "
            f"an active block whose planner is not ready (type {PLANNER_SOLVING}: ask again "
            f"after Retry-After seconds; {PLANNER_FAILED}).",
            "headers": {
                "Retry-After": {
                    "description": "While the planner is being solved: seconds to wait.",
                    "schema": {"type": "integer"},
                }
            },
        },
    },
)
async def submit_demonstration(
    participant_id: ParticipantId,
    body: SubmissionIn,
    context: ContextDep,
    expected: ExpectedVersion,
    queued: QueuePlace,
    idempotency_key: IdempotencyKey = None,
) -> Response:
    """Record a throw (committed before the response) and return the next instruction.

    A retry with the same ``Idempotency-Key`` stores nothing and answers with the original
    demonstration (header ``Idempotent-Replayed: true``). With ``If-Match``, a session that
    changed since that version is refused with 412. A throw sent from a station's queue
    names the throw queued before it (``Queue-Predecessor``: its ``Idempotency-Key``, or
    ``none``) and carries its own key and ``If-Match``; unless that predecessor was stored
    it is refused with 409 (its problem type says so): once an entry of a queue is refused
    every later one is too, and none is stored after a write it did not see. Naming a
    refused entry (``resolves_refused_entry_id``) re-enters it: it is closed with the throw,
    in the same transaction (409 when it was dealt with already); stored in another step
    than it was typed under, the throw says which (``re_entered_from_step_index``). An active
    block whose exact policy is still being solved off the request path answers 409 with
    the problem type ``.../planner-solving`` and ``Retry-After`` (``.../planner-failed`` when
    its solve failed); its session's instruction says so too. The robot never refuses a
    throw (and delays one only while a recording ends, below): the throw stores how the
    robot got to its position (``robot`` when it reported arriving there before the throw,
    ``manual`` when the body says so, else ``unconfirmed``), and the robot is then sent to
    the next instruction's position. A throw without a trajectory of its own stores the one
    the robot recorded for it (a recording still under way is ended first, waiting at most
    2 s for the robot).
    """
    if context.robot.might_record:
        await run_in_threadpool(robot_recording.finish, context, participant_id)
    recorded = await run_transaction(
        context,
        demonstrations.record,
        participant_id,
        _throw(body),
        idempotency_key,
        expected,
        body.resolves_refused_entry_id,
        body.robot_moved_by is MovedBy.MANUAL,
        queued,
    )
    out = _submission(context, recorded)
    headers = {"ETag": etag(out.version)}
    if recorded.replayed:
        headers["Idempotent-Replayed"] = "true"
    # Sent as built: the model is ours, so FastAPI's re-validation of it is skipped.
    return Response(out.model_dump_json(), 201, headers, media_type="application/json")


@router.get("/{participant_id}/demonstrations")
async def list_demonstrations(
    participant_id: ParticipantId, context: ContextDep
) -> list[DemonstrationOut]:
    """Every demonstration of the participant, voided ones included, in order."""
    snapshot = await run_transaction(context, sessions.session, participant_id)
    return [demonstration_out(d) for d in snapshot.view.demonstrations]


@router.post("/{participant_id}/demonstrations/{demonstration_id}/correction", status_code=201)
async def correct_demonstration(
    participant_id: ParticipantId,
    demonstration_id: DemonstrationId,
    body: CorrectionIn,
    context: ContextDep,
    response: Response,
    expected: ExpectedVersion,
) -> SubmissionOut:
    """Void a demonstration with a reason and optionally re-enter it (nothing is overwritten)."""
    throw = None if body.re_enter is None else _throw(body.re_enter)
    recorded = await run_transaction(
        context,
        demonstrations.correct,
        participant_id,
        demonstration_id,
        body.reason,
        throw,
        expected,
    )
    out = _submission(context, recorded)
    tag(response, out.version)
    return out


@router.post("/{participant_id}/familiarisation/end", responses={200: _WITH_ITS_VERSION})
async def end_familiarisation(
    participant_id: ParticipantId,
    context: ContextDep,
    response: Response,
    expected: ExpectedVersion,
    body: ReasonIn | None = None,
) -> SessionOut:
    """The experimenter ends the current familiarisation step."""
    snapshot = await run_transaction(
        context, session_events.end_familiarisation, participant_id, _reason(body), expected
    )
    return _stepped(context, snapshot, response)


@router.post("/{participant_id}/pause", responses={200: _WITH_ITS_VERSION})
async def pause(
    participant_id: ParticipantId,
    context: ContextDep,
    response: Response,
    expected: ExpectedVersion,
    body: ReasonIn | None = None,
) -> SessionOut:
    """Pause the session."""
    snapshot = await run_transaction(
        context, session_events.pause, participant_id, _reason(body), expected
    )
    return _stepped(context, snapshot, response)


@router.post("/{participant_id}/resume", responses={200: _WITH_ITS_VERSION})
async def resume(
    participant_id: ParticipantId,
    context: ContextDep,
    response: Response,
    expected: ExpectedVersion,
    body: ReasonIn | None = None,
) -> SessionOut:
    """Resume a paused session."""
    snapshot = await run_transaction(
        context, session_events.resume, participant_id, _reason(body), expected
    )
    return _stepped(context, snapshot, response)


@router.post("/{participant_id}/withdraw", responses={200: _WITH_ITS_VERSION})
async def withdraw(
    participant_id: ParticipantId,
    context: ContextDep,
    response: Response,
    expected: ExpectedVersion,
    body: ReasonIn | None = None,
) -> SessionOut:
    """Withdraw the participant (final)."""
    snapshot = await run_transaction(
        context, session_events.withdraw, participant_id, _reason(body), expected
    )
    return _stepped(context, snapshot, response)
