"""The 3D page lets go of an erased participant: gone from its list, another one followed."""

from __future__ import annotations

from demoshape.services import enrolment, erasure, sessions
from demoshape.services.context import ServiceContext
from demoshape.viz.live import VizHandle
from viz.steps import enrol_active_first, practise, wait_for


def test_an_erased_participant_leaves_the_page(viz: VizHandle, context: ServiceContext) -> None:
    first = enrol_active_first(context)
    practise(context, first)
    study_id = sessions.session(context, first).participant.study_id
    second = enrolment.enrol(context, study_id)
    practise(context, second.id)
    wait_for(lambda: viz.state is not None and viz.state.participant_id == second.id, 10.0)
    assert any(second.code in o for o in viz.scene.participant_dropdown.options)

    erasure.erase(context, second.id, "the participant asked", "a test")

    wait_for(lambda: viz.state is not None and viz.state.participant_id == first, 10.0)
    assert not any(second.code in o for o in viz.scene.participant_dropdown.options)
