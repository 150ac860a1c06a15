"""The live 3D page: a viser server that follows one participant's session.

Started with the study server (:func:`start_viz`), it polls the services every
:data:`POLL_PERIOD_S` for the selected participant and redraws when the session changes, so
an accepted demonstration shows within a second. The experimenter picks the study and the
participant in the page's dropdowns; until they do, the page follows the newest participant
of the newest study.

The design and its trade-offs: ``docs/design/viz-live.md``.
"""

from __future__ import annotations

import threading
import time
from http import HTTPStatus
from typing import Any
from urllib.parse import parse_qs

import viser
from websockets.asyncio.server import ServerConnection
from websockets.http11 import Request, Response

from demoshape.services import sessions, studies
from demoshape.services.context import ServiceContext
from demoshape.study.errors import StudyError
from demoshape.viz.gate import gated_viser
from demoshape.viz.scene import VizScene
from demoshape.viz.state import VizState, state_of
from demoshape.viz.wire import FOLLOW_PARAM, FOLLOW_PATH

POLL_PERIOD_S = 0.25
LIST_PERIOD_S = 1.0
"""How often the study and participant lists are refreshed."""
_NONE = "(none)"


class VizHandle:
    """A running 3D page: its port, the participant it follows, and :meth:`stop`."""

    def __init__(
        self, context: ServiceContext, secret: str, port: int = 0, host: str = "127.0.0.1"
    ) -> None:
        self.context = context
        self.state: VizState | None = None
        self._studies: dict[str, int] = {}
        self._participants: dict[str, int] = {}
        self._study_id: int | None = None
        self._participant_id: int | None = None
        self._follow_newest = True
        self._listed_at = 0.0
        self._lock = threading.Lock()
        self._stopped = threading.Event()
        self.server = gated_viser(secret, host, port, self._intercept)
        self.scene = VizScene(self.server)
        self.scene.study_dropdown.on_update(self._on_study)
        self.scene.participant_dropdown.on_update(self._on_participant)
        self._poller = threading.Thread(target=self._poll_loop, name="viz-poller", daemon=True)
        self._poller.start()

    @property
    def port(self) -> int:
        """The port the page is served on (the one asked for, or the next free one)."""
        return self.server.get_port()

    @property
    def url(self) -> str:
        """The page's address on this machine."""
        return f"http://{self.server.get_host()}:{self.port}"

    @property
    def participant_id(self) -> int | None:
        """The participant followed."""
        return self._participant_id

    def select(self, participant_id: int) -> None:
        """Follow ``participant_id`` (and its study) from now on; unknown ids raise NotFound."""
        snapshot = sessions.session(self.context, participant_id)
        with self._lock:
            self._follow_newest = False
            self._study_id = snapshot.participant.study_id
            self._participant_id = participant_id
            self._listed_at = 0.0

    def _intercept(self, connection: ServerConnection, request: Request) -> Response | None:
        """Follow the participant a request asks for; answer :data:`FOLLOW_PATH` here."""
        path, _, query = request.path.partition("?")
        asked = parse_qs(query).get(FOLLOW_PARAM, [""])[-1]
        followed = False
        if asked.isdigit() and path in ("/", "/index.html", FOLLOW_PATH):
            try:
                self.select(int(asked))
                followed = True
            except StudyError:
                followed = False  # the page keeps what it shows
        if path != FOLLOW_PATH:
            return None
        if followed:
            return connection.respond(HTTPStatus.NO_CONTENT, "")
        return connection.respond(HTTPStatus.NOT_FOUND, "No such participant\n")

    def stop(self) -> None:
        """Stop polling, the animator and the viser server."""
        self._stopped.set()
        self._poller.join(timeout=5.0)
        self.scene.close()
        self.server.stop()

    # -- GUI callbacks ---------------------------------------------------------------------

    def _on_study(self, event: viser.GuiEvent[Any]) -> None:
        if event.client is None:
            return
        study_id = self._studies.get(self.scene.study_dropdown.value)
        with self._lock:
            self._follow_newest = False
            self._study_id = study_id
            self._participant_id = None
            self._listed_at = 0.0

    def _on_participant(self, event: viser.GuiEvent[Any]) -> None:
        if event.client is None:
            return
        with self._lock:
            self._follow_newest = False
            self._participant_id = self._participants.get(self.scene.participant_dropdown.value)

    # -- polling ---------------------------------------------------------------------------

    def _poll_loop(self) -> None:
        while not self._stopped.is_set():
            try:
                self.poll()
            except StudyError:
                # The participant or study went away between two polls; choose again.
                with self._lock:
                    self._participant_id = None
            self._stopped.wait(POLL_PERIOD_S)

    def poll(self) -> None:
        """One poll: refresh the lists when due, then redraw the session if it changed."""
        if time.monotonic() - self._listed_at >= LIST_PERIOD_S:
            self._refresh_lists()
        participant_id = self._participant_id
        if participant_id is None:
            return
        previous = self.state
        known = previous.latest if previous and previous.participant_id == participant_id else None
        state = state_of(self.context, sessions.session(self.context, participant_id), known)
        if state != previous:
            self.scene.show(state, previous)
            self.state = state

    def _refresh_lists(self) -> None:
        infos = studies.studies(self.context)
        listed = {f"{i.id} · {i.name[:40]}": i.id for i in infos}
        with self._lock:
            if self._follow_newest and infos:
                self._study_id = infos[-1].id
            study_id = self._study_id
        participants: dict[str, int] = {}
        if study_id is not None:
            participants = {
                f"{s.participant.code} (#{s.participant.ordinal}, {s.view.state.value})": (
                    s.participant.id
                )
                for s in sessions.participants(self.context, study_id)
            }
        with self._lock:
            if participants and (self._follow_newest or self._participant_id is None):
                self._participant_id = max(participants.values())
            self._studies, self._participants = listed, participants
            chosen_study, chosen = self._study_id, self._participant_id
            self._listed_at = time.monotonic()
        _choose(self.scene.study_dropdown, listed, chosen_study)
        _choose(self.scene.participant_dropdown, participants, chosen)


def _choose(
    dropdown: viser.GuiDropdownHandle[str], options: dict[str, int], chosen: int | None
) -> None:
    """Show ``options`` in ``dropdown`` with the label of ``chosen`` selected."""
    labels = tuple(options) or (_NONE,)
    if dropdown.options != labels:
        dropdown.options = labels
    label = next((k for k, v in options.items() if v == chosen), labels[0])
    if dropdown.value != label:
        # viser types the dropdown's value as read-only; it is assignable (and synchronised).
        dropdown.value = label  # type: ignore[misc]


def start_viz(
    context: ServiceContext, secret: str, port: int = 0, host: str = "127.0.0.1"
) -> VizHandle:
    """Start the 3D page on ``host``:``port`` (0: any free port), admitting only ``secret``."""
    return VizHandle(context, secret, port, host)
