"""A typed client of the study server's REST API over an ``httpx.Client`` the caller gives it.

One method per endpoint, defined once for two faces: :class:`ApiClient` returns the answer's
body decoded (JSON as dicts and lists) and raises :class:`ApiError`, which carries the
problem+json, on any status but the one the endpoint answers with on success; its ``raw``
face (:class:`RawApi`) returns the ``httpx.Response`` itself, for callers that look at statuses
and headers. ``request`` sends anything at all (malformed bodies, odd headers). Any
``httpx.Client`` will do: a real one on a server's URL, or FastAPI's ``TestClient`` on an app.

The trade-off: answers are plain dicts, not models, so a renamed field fails where it is read
rather than at type checking; the price of models would be a second copy of the web layer's
schemas below it.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Generic, Literal, TypeVar

import httpx

from demoshape.client import paths
from demoshape.client.bodies import Demonstration
from demoshape.client.errors import ApiError, decoded
from demoshape.client.paths import Id

R = TypeVar("R")
ExportFormat = Literal["csv", "json", "paper", "questionnaire"]
_RETRY_PAUSE_S = 0.2


@dataclass(frozen=True)
class Call:
    """One request of an endpoint and the status the endpoint answers it with on success."""

    method: str
    path: str
    status: int
    json: Any = None
    headers: Mapping[str, str] = field(default_factory=dict)
    params: Mapping[str, str] | None = None


def bearer(token: str) -> dict[str, str]:
    """The ``Authorization`` header of an API token."""
    return {"Authorization": f"Bearer {token}"}


def _present(**fields: Any) -> dict[str, Any]:
    return {name: value for name, value in fields.items() if value is not None}


def _preconditions(idempotency_key: str | None, if_match: str | None) -> dict[str, str]:
    headers = {"Idempotency-Key": idempotency_key, "If-Match": if_match}
    return {name: value for name, value in headers.items() if value is not None}


def _reason(reason: str | None) -> dict[str, str]:
    return _present(reason=reason)


class Endpoints(ABC, Generic[R]):
    """The API's endpoints over ``http``; what a call returns is the face's (see ``_send``).

    ``headers`` go with every request (a request's own headers win). A request that fails in
    transport (refused, reset, timed out) is sent again up to ``retries`` times, after 0.2 s,
    0.4 s, ...: safe for submissions, which carry an ``Idempotency-Key``, but a retried
    enrolment whose answer was lost enrols a second participant.
    """

    def __init__(
        self, http: httpx.Client, *, headers: Mapping[str, str] | None = None, retries: int = 0
    ) -> None:
        if retries < 0:
            raise ValueError(f"retries must be at least 0, not {retries}")
        self.http = http
        self.headers = dict(headers or {})
        self.retries = retries

    def request(
        self,
        method: str,
        path: str,
        *,
        json: Any = None,
        content: str | bytes | None = None,
        headers: Mapping[str, str] | None = None,
        params: Mapping[str, str] | None = None,
    ) -> httpx.Response:
        """Send one request as given and return the answer, whatever its status."""
        merged = {**self.headers, **(headers or {})}
        attempt = 0
        while True:
            try:
                return self.http.request(
                    method, path, json=json, content=content, headers=merged, params=params
                )
            except httpx.TransportError:
                if attempt >= self.retries:
                    raise
                attempt += 1
                time.sleep(_RETRY_PAUSE_S * attempt)

    @abstractmethod
    def _send(self, call: Call) -> R:
        """Send ``call`` and return what this face returns."""

    # -- health, sign-in and tokens -----------------------------------------------------------

    def health(self) -> R:
        """``ok`` (200); ``degraded`` or ``unavailable`` (503) naming the failed checks."""
        return self._send(Call("GET", paths.HEALTH, 200))

    def health_details(self) -> R:
        """As :meth:`health`, with what each check found (an experimenter's token)."""
        return self._send(Call("GET", paths.HEALTH_DETAILS, 200))

    def login(self, username: str, password: str) -> R:
        """A new Bearer token for an account's credentials (``id``, ``token``, ``name``)."""
        body = {"username": username, "password": password}
        return self._send(Call("POST", paths.LOGIN, 201, body))

    def logout(self) -> R:
        """Revoke the token this client sends (204)."""
        return self._send(Call("POST", paths.LOGOUT, 204))

    def create_token(self, name: str, expires_in_s: int | None = None) -> R:
        """A new named API token of the caller's user (``id``, ``token``; shown once)."""
        body = _present(name=name, expires_in_s=expires_in_s)
        return self._send(Call("POST", paths.TOKENS, 201, body))

    def tokens(self) -> R:
        """The tokens the caller may see (the admin: all; an experimenter: their own)."""
        return self._send(Call("GET", paths.TOKENS, 200))

    def revoke_token(self, token_id: Id) -> R:
        """Revoke a token (204)."""
        return self._send(Call("DELETE", paths.token(token_id), 204))

    # -- studies ------------------------------------------------------------------------------

    def create_study(
        self,
        preset: str | None = None,
        *,
        protocol: Mapping[str, Any] | None = None,
        name: str | None = None,
    ) -> R:
        """A new study from a preset (``paper-ballthrow``, ...) or a protocol."""
        body = _present(preset=preset, protocol=protocol, name=name)
        return self._send(Call("POST", paths.STUDIES, 201, body))

    def studies(self, include_archived: bool = False) -> R:
        """Every study that is not archived (with ``include_archived``: every study)."""
        params = {"include_archived": "true"} if include_archived else None
        return self._send(Call("GET", paths.STUDIES, 200, params=params))

    def update_study(
        self, study_id: Id, *, name: str | None = None, archived: bool | None = None
    ) -> R:
        """Rename and/or archive (``archived=False``: unarchive) a study; returns the study."""
        body = _present(name=name, archived=archived)
        return self._send(Call("PATCH", paths.study(study_id), 200, body))

    def study(self, study_id: Id) -> R:
        """One study with its current protocol."""
        return self._send(Call("GET", paths.study(study_id), 200))

    def replace_protocol(self, study_id: Id, protocol: Mapping[str, Any]) -> R:
        """A new protocol version (409 once a participant is enrolled); returns the study."""
        return self._send(Call("PUT", paths.protocol(study_id), 200, {"protocol": protocol}))

    def enrol(
        self,
        study_id: Id,
        *,
        condition_order: Sequence[str] | None = None,
        task_order: Sequence[str] | None = None,
        override_reason: str | None = None,
        demographics: Mapping[str, str | None] | None = None,
    ) -> R:
        """Enrol a participant: counterbalanced orders unless both are given with a reason."""
        body = _present(
            condition_order=condition_order,
            task_order=task_order,
            override_reason=override_reason,
            demographics=demographics,
        )
        return self._send(Call("POST", paths.participants(study_id), 201, body))

    def participants(self, study_id: Id) -> R:
        """The study's participants in enrolment order."""
        return self._send(Call("GET", paths.participants(study_id), 200))

    def export(self, study_id: Id, format: ExportFormat = "json") -> R:
        """The study's export: JSON (parsed), long-format CSV or the questionnaire CSV (text),
        or the paper's zip (bytes)."""
        return self._send(Call("GET", paths.export(study_id), 200, params={"format": format}))

    def analysis(self, study_id: Id, edge_rule: str = "robust", pilots: str = "exclude") -> R:
        """The study's analysis (e_dev, questionnaire, BC results when evaluated)."""
        params = {"edge_rule": edge_rule, "pilots": pilots}
        return self._send(Call("GET", paths.analysis(study_id), 200, params=params))

    # -- a participant's session --------------------------------------------------------------

    def participant(self, participant_id: Id) -> R:
        """The participant with orders and questionnaire link."""
        return self._send(Call("GET", paths.participant(participant_id), 200))

    def erase(self, participant_id: Id, reason: str, vacuum: bool = False) -> R:
        """Erase the participant and all their data for good (then 404); what is left in the
        database's files (``scrubbed``, ``remains``)."""
        body = {"reason": reason, "vacuum": vacuum}
        return self._send(Call("DELETE", paths.participant(participant_id), 200, body))

    def scrub_erasures(self) -> R:
        """Scrub what erasures left in the database's files."""
        return self._send(Call("POST", paths.ERASURE_SCRUB, 200))

    def session(self, participant_id: Id) -> R:
        """The session's state, progress and next instruction (its ``version`` is the ETag)."""
        return self._send(Call("GET", paths.session(participant_id), 200))

    def submit_demonstration(
        self,
        participant_id: Id,
        demonstration: Demonstration,
        *,
        idempotency_key: str | None = None,
        if_match: str | None = None,
    ) -> R:
        """Record a throw; the answer holds it, the session's state and the next instruction.

        A retry with the same ``idempotency_key`` stores nothing (header
        ``Idempotent-Replayed: true``); ``if_match`` (an ETag as the server sent it, or ``*``)
        makes a session that changed since then answer 412.
        """
        headers = _preconditions(idempotency_key, if_match)
        path = paths.demonstrations(participant_id)
        return self._send(Call("POST", path, 201, demonstration, headers))

    def demonstrations(self, participant_id: Id) -> R:
        """Every demonstration of the participant, voided ones included, in order."""
        return self._send(Call("GET", paths.demonstrations(participant_id), 200))

    def correct_demonstration(
        self,
        participant_id: Id,
        demonstration_id: Id,
        reason: str,
        re_enter: Demonstration | None = None,
        *,
        if_match: str | None = None,
    ) -> R:
        """Void a demonstration with a reason and optionally re-enter it."""
        body = _present(reason=reason, re_enter=re_enter)
        path = paths.correction(participant_id, demonstration_id)
        return self._send(Call("POST", path, 201, body, _preconditions(None, if_match)))

    def end_familiarisation(
        self, participant_id: Id, reason: str | None = None, *, if_match: str | None = None
    ) -> R:
        """End the current familiarisation step; returns the session."""
        return self._step(paths.familiarisation_end(participant_id), reason, if_match)

    def pause(
        self, participant_id: Id, reason: str | None = None, *, if_match: str | None = None
    ) -> R:
        """Pause the session; returns it."""
        return self._step(paths.pause(participant_id), reason, if_match)

    def resume(
        self, participant_id: Id, reason: str | None = None, *, if_match: str | None = None
    ) -> R:
        """Resume a paused session; returns it."""
        return self._step(paths.resume(participant_id), reason, if_match)

    def withdraw(
        self, participant_id: Id, reason: str | None = None, *, if_match: str | None = None
    ) -> R:
        """Withdraw the participant (final); returns the session."""
        return self._step(paths.withdraw(participant_id), reason, if_match)

    def _step(self, path: str, reason: str | None, if_match: str | None) -> R:
        headers = _preconditions(None, if_match)
        return self._send(Call("POST", path, 200, _reason(reason), headers))

    # -- refused entries ------------------------------------------------------------------

    def refused_entries(self, participant_id: Id) -> R:
        """The participant's refused entries nobody has dealt with yet, oldest first."""
        return self._send(Call("GET", paths.refused_entries(participant_id), 200))

    def record_refused_entry(self, participant_id: Id, entry: Mapping[str, Any]) -> R:
        """Keep a queued entry the server refused (``key``, value, instruction shown, station,
        status, reason); recording the same key again stores nothing."""
        return self._send(Call("POST", paths.refused_entries(participant_id), 201, entry))

    def dismiss_refused_entry(self, participant_id: Id, refusal_id: Id, reason: str) -> R:
        """Close a refused entry without storing it, with a reason."""
        body = {"reason": reason}
        return self._send(Call("POST", paths.dismissal(participant_id, refusal_id), 200, body))

    # -- the station's robot, its recording, briefings and questionnaire exclusions ---------

    def recording(self, participant_id: Id, on: bool) -> R:
        """Start (``on``) or stop the station robot's kinesthetic recording; returns the robot."""
        return self._send(Call("POST" if on else "DELETE", paths.recording(participant_id), 200))

    def station_robot(self) -> R:
        """The robot attached to the station (``url`` null: none)."""
        return self._send(Call("GET", paths.STATION_ROBOT, 200))

    def attach_robot(self, url: str) -> R:
        """Attach the robot at ``url`` (``tcp://HOST:PORT`` or ``tcps://HOST:PORT``)."""
        return self._send(Call("PUT", paths.STATION_ROBOT, 200, {"url": url}))

    def detach_robot(self) -> R:
        """Detach the station's robot, releasing it (stiffness restored)."""
        return self._send(Call("DELETE", paths.STATION_ROBOT, 200))

    def briefings(self, participant_id: Id) -> R:
        """The briefings recorded as shown, by step."""
        return self._send(Call("GET", paths.briefings(participant_id), 200))

    def record_briefing(self, participant_id: Id, step_index: int) -> R:
        """Record that the block's briefing was shown (again: stores nothing)."""
        body = {"step_index": step_index}
        return self._send(Call("POST", paths.briefings(participant_id), 201, body))

    def exclusion(self, participant_id: Id) -> R:
        """Whether the questionnaire answer is excluded from the analysis, and the decisions."""
        return self._send(Call("GET", paths.exclusion(participant_id), 200))

    def exclude_answer(self, participant_id: Id, reason: str) -> R:
        """Exclude the questionnaire answer from the analysis, with a reason."""
        body = {"reason": reason}
        return self._send(Call("POST", paths.exclusion(participant_id), 201, body))

    def include_answer(self, participant_id: Id, reason: str) -> R:
        """Count an excluded questionnaire answer again, with a reason."""
        body = {"reason": reason}
        return self._send(Call("DELETE", paths.exclusion(participant_id), 200, body))

    # -- the participant's questionnaire ------------------------------------------------------

    def questionnaire(self, token: str) -> R:
        """The questionnaire's items in the participant's order, and whether it is open."""
        return self._send(Call("GET", paths.questionnaire(token), 200))

    def submit_questionnaire(self, token: str, answers: Mapping[str, int]) -> R:
        """The one submission: a score for every item."""
        body = {"answers": answers}
        return self._send(Call("POST", paths.questionnaire(token), 201, body))


class RawApi(Endpoints[httpx.Response]):
    """The endpoints answering with the ``httpx.Response``, whatever its status."""

    def _send(self, call: Call) -> httpx.Response:
        return self.request(
            call.method, call.path, json=call.json, headers=call.headers, params=call.params
        )


class ApiClient(Endpoints[Any]):
    """The endpoints answering with the decoded body; another status raises :class:`ApiError`."""

    @property
    def raw(self) -> RawApi:
        """The same endpoints, on the same connection, answering with the response itself."""
        return RawApi(self.http, headers=self.headers, retries=self.retries)

    def with_headers(self, headers: Mapping[str, str]) -> ApiClient:
        """This client on the same connection with ``headers`` added to (or replacing) its own."""
        return ApiClient(self.http, headers={**self.headers, **headers}, retries=self.retries)

    def _send(self, call: Call) -> Any:
        response = self.request(
            call.method, call.path, json=call.json, headers=call.headers, params=call.params
        )
        if response.status_code != call.status:
            raise ApiError(response, call.status)
        return decoded(response)


@contextmanager
def connect(
    base_url: str, token: str | None = None, *, timeout_s: float = 30.0, retries: int = 0
) -> Iterator[ApiClient]:
    """An :class:`ApiClient` on a new ``httpx.Client`` of ``base_url``, closed afterwards."""
    headers = {} if token is None else bearer(token)
    with httpx.Client(base_url=base_url.rstrip("/"), headers=headers, timeout=timeout_s) as http:
        yield ApiClient(http, retries=retries)
