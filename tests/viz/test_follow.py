"""The 3D page follows the participant a request asks for: by the page's address or the
dashboard's follow path, both through the secret's gate."""

from __future__ import annotations

import httpx

from demoshape.services.context import ServiceContext
from demoshape.viz.gate import SECRET_HEADER
from demoshape.viz.live import FOLLOW_PATH, VizHandle
from viz.steps import SECRET, enrol_active_first, wait_for

GATE = {SECRET_HEADER: SECRET}


def followed(viz: VizHandle, participant_id: int) -> bool:
    """Whether the page draws ``participant_id``'s session."""
    return viz.state is not None and viz.state.participant_id == participant_id


def test_the_page_address_names_the_participant(viz: VizHandle, context: ServiceContext) -> None:
    first = enrol_active_first(context)
    second = enrol_active_first(context)
    wait_for(lambda: followed(viz, second), 10.0)
    page = httpx.get(viz.url + "/", params={"participant": first}, headers=GATE, timeout=30)
    assert page.status_code == 200 and "<title>Viser</title>" in page.text
    assert viz.participant_id == first
    wait_for(lambda: followed(viz, first), 10.0)
    # A newer participant (of a newer study) does not take over a participant asked for,
    # nor does the page's address without a participant.
    newest = enrol_active_first(context)
    httpx.get(viz.url + "/", headers=GATE, timeout=30)
    wait_for(lambda: len(viz.scene.study_dropdown.options) == 3, 10.0)
    assert viz.participant_id == first != newest


def test_the_follow_path_moves_the_page(viz: VizHandle, context: ServiceContext) -> None:
    first = enrol_active_first(context)
    second = enrol_active_first(context)
    follow = viz.url + FOLLOW_PATH
    assert httpx.get(follow, params={"participant": first}, headers=GATE).status_code == 204
    wait_for(lambda: followed(viz, first), 10.0)
    assert httpx.get(follow, params={"participant": second}, headers=GATE).status_code == 204
    wait_for(lambda: followed(viz, second), 10.0)
    assert viz.scene.participant_dropdown.value.startswith(viz.state.code if viz.state else "-")


def test_unknown_or_unadmitted_asks_change_nothing(viz: VizHandle, context: ServiceContext) -> None:
    first = enrol_active_first(context)
    second = enrol_active_first(context)
    follow = viz.url + FOLLOW_PATH
    assert httpx.get(follow, params={"participant": first}, headers=GATE).status_code == 204
    for asked in ("999999", "one", ""):
        answer = httpx.get(follow, params={"participant": asked}, headers=GATE)
        assert answer.status_code == 404, asked
    # Without the secret the gate refuses before anything is followed.
    assert httpx.get(follow, params={"participant": second}).status_code == 403
    assert httpx.get(viz.url + "/", params={"participant": second}).status_code == 403
    assert viz.participant_id == first
    wait_for(lambda: followed(viz, first), 10.0)
