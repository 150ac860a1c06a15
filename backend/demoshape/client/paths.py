"""Every path of the study server's REST API, written once: a template per route, a function each.

The templates are the server's own (``/api/participants/{participant_id}/session``), so a test
can check them against the app's OpenAPI paths; the functions fill them in. Every value is
percent-encoded as one path segment, so a caller may pass any text (tests send ids such as
``..`` or ``-1``) and it never leaves its segment; the price is that an already encoded value
is encoded a second time.
"""

from __future__ import annotations

from urllib.parse import quote

Id = int | str
"""A path parameter: a database id, or any text (tests send ids that are not numbers)."""

HEALTH = "/api/health"
HEALTH_DETAILS = "/api/health/details"
LOGIN = "/api/auth/login"
LOGOUT = "/api/auth/logout"
TOKENS = "/api/tokens"
TOKEN = "/api/tokens/{token_id}"
STUDIES = "/api/studies"
STUDY = "/api/studies/{study_id}"
PROTOCOL = "/api/studies/{study_id}/protocol"
PARTICIPANTS = "/api/studies/{study_id}/participants"
EXPORT = "/api/studies/{study_id}/export"
ANALYSIS = "/api/studies/{study_id}/analysis"
PARTICIPANT = "/api/participants/{participant_id}"
SESSION = "/api/participants/{participant_id}/session"
ERASURE_SCRUB = "/api/erasures/scrub"
DEMONSTRATIONS = "/api/participants/{participant_id}/demonstrations"
CORRECTION = "/api/participants/{participant_id}/demonstrations/{demonstration_id}/correction"
FAMILIARISATION_END = "/api/participants/{participant_id}/familiarisation/end"
PAUSE = "/api/participants/{participant_id}/pause"
RESUME = "/api/participants/{participant_id}/resume"
WITHDRAW = "/api/participants/{participant_id}/withdraw"
REFUSED_ENTRIES = "/api/participants/{participant_id}/refused-entries"
DISMISSAL = "/api/participants/{participant_id}/refused-entries/{refusal_id}/dismissal"
BRIEFINGS = "/api/participants/{participant_id}/briefings"
EXCLUSION = "/api/participants/{participant_id}/questionnaire/exclusion"
RECORDING = "/api/participants/{participant_id}/robot/recording"
STATION_ROBOT = "/api/station/robot"
QUESTIONNAIRE = "/api/questionnaire/{token}"

TEMPLATES = (
    HEALTH,
    HEALTH_DETAILS,
    LOGIN,
    LOGOUT,
    TOKENS,
    TOKEN,
    STUDIES,
    STUDY,
    PROTOCOL,
    PARTICIPANTS,
    EXPORT,
    ANALYSIS,
    ERASURE_SCRUB,
    PARTICIPANT,
    SESSION,
    DEMONSTRATIONS,
    CORRECTION,
    FAMILIARISATION_END,
    PAUSE,
    RESUME,
    WITHDRAW,
    REFUSED_ENTRIES,
    DISMISSAL,
    BRIEFINGS,
    EXCLUSION,
    RECORDING,
    STATION_ROBOT,
    QUESTIONNAIRE,
)
"""Every template above, for checking the client against the server's routes."""


def fill(template: str, **values: Id) -> str:
    """``template`` with each ``{name}`` replaced by its value as one encoded path segment."""
    return template.format(**{name: quote(str(value), safe="") for name, value in values.items()})


def token(token_id: Id) -> str:
    """One API token (revoked with ``DELETE``)."""
    return fill(TOKEN, token_id=token_id)


def study(study_id: Id) -> str:
    """One study."""
    return fill(STUDY, study_id=study_id)


def protocol(study_id: Id) -> str:
    """A study's protocol (replaced with ``PUT``)."""
    return fill(PROTOCOL, study_id=study_id)


def participants(study_id: Id) -> str:
    """A study's participants (listed with ``GET``, enrolled with ``POST``)."""
    return fill(PARTICIPANTS, study_id=study_id)


def export(study_id: Id) -> str:
    """A study's export (the format is the ``format`` query parameter)."""
    return fill(EXPORT, study_id=study_id)


def analysis(study_id: Id) -> str:
    """A study's analysis."""
    return fill(ANALYSIS, study_id=study_id)


def participant(participant_id: Id) -> str:
    """One participant."""
    return fill(PARTICIPANT, participant_id=participant_id)


def session(participant_id: Id) -> str:
    """A participant's session."""
    return fill(SESSION, participant_id=participant_id)


def demonstrations(participant_id: Id) -> str:
    """A participant's demonstrations (listed with ``GET``, submitted with ``POST``)."""
    return fill(DEMONSTRATIONS, participant_id=participant_id)


def correction(participant_id: Id, demonstration_id: Id) -> str:
    """The correction of one of a participant's demonstrations."""
    return fill(CORRECTION, participant_id=participant_id, demonstration_id=demonstration_id)


def familiarisation_end(participant_id: Id) -> str:
    """The end of a participant's current familiarisation step."""
    return fill(FAMILIARISATION_END, participant_id=participant_id)


def pause(participant_id: Id) -> str:
    """Pausing a participant's session."""
    return fill(PAUSE, participant_id=participant_id)


def resume(participant_id: Id) -> str:
    """Resuming a participant's paused session."""
    return fill(RESUME, participant_id=participant_id)


def withdraw(participant_id: Id) -> str:
    """Withdrawing a participant."""
    return fill(WITHDRAW, participant_id=participant_id)


def recording(participant_id: Id) -> str:
    """The station robot's kinesthetic recording for a participant's session."""
    return fill(RECORDING, participant_id=participant_id)


def refused_entries(participant_id: Id) -> str:
    """A participant's refused entries."""
    return fill(REFUSED_ENTRIES, participant_id=participant_id)


def dismissal(participant_id: Id, refusal_id: Id) -> str:
    """The dismissal of one refused entry."""
    return fill(DISMISSAL, participant_id=participant_id, refusal_id=refusal_id)


def briefings(participant_id: Id) -> str:
    """The briefings shown to a participant's experimenter."""
    return fill(BRIEFINGS, participant_id=participant_id)


def exclusion(participant_id: Id) -> str:
    """The exclusion of a participant's questionnaire answer from the analysis."""
    return fill(EXCLUSION, participant_id=participant_id)


def questionnaire(token: str) -> str:
    """The questionnaire a participant's link opens (the token is the link's last segment)."""
    return fill(QUESTIONNAIRE, token=token)


def questionnaire_token(questionnaire_url: str) -> str:
    """The token in a participant's questionnaire link (the link's last segment)."""
    return questionnaire_url.rstrip("/").rsplit("/", 1)[-1]
