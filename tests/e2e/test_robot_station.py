"""The station's robot on the run-a-session page, in Chromium, against a real server that
drives the simulated Pepper (a separate ``demoshape robot simulate`` process, stepped clock):
the entry waits, visibly, for the robot to arrive or for "moved by hand" (sent with the next
throw), and R / S bracket a kinesthetic recording that the next throw stores. The Robot card
attaches a robot by its address and detaches it, from the keyboard. Without a robot the page
shows none of the rest. A throw whose recording the robot's detachment broke says so in the
entries."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from playwright.sync_api import Browser, Page, expect

from demoshape.client import ApiClient, connect
from e2e.test_accessibility import assert_accessible
from support.api import TOKEN
from support.browser import acknowledge_step, new_context, study_with_participant
from support.robot_station import (
    arrived_at_instruction,
    at_instruction,
    enrol_in_a_new_study,
    robot_server,
    session_when,
    submit_throw,
    teach,
)
from support.server import Server
from support.simulated_robot import SimulatedRobot


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[tuple[Server, SimulatedRobot]]:
    """A server with the simulated robot attached."""
    with robot_server(tmp_path) as running:
        yield running


@contextmanager
def _session_page(browser: Browser, server: Server) -> Iterator[tuple[Page, ApiClient, int]]:
    """A signed-in page (axe can be injected) on the session of a participant of a new
    study, the briefing of its active first block acknowledged: the page, the API, the
    participant."""
    context = new_context(browser, signed_in=True, bypass_csp=True)  # to inject axe
    try:
        with connect(server.url, TOKEN, timeout_s=30.0) as api:
            pid = enrol_in_a_new_study(api)
            page = context.new_page()
            page.goto(f"{server.url}/#/participants/{pid}")
            expect(page.locator("#step-announcement")).to_be_visible()  # the block's briefing
            acknowledge_step(page)
            yield page, api, pid
    finally:
        context.close()


def test_the_entry_waits_for_the_robot_or_for_moved_by_hand_and_records_a_demonstration(
    browser: Browser, lab: tuple[Server, SimulatedRobot]
) -> None:
    server, simulated = lab
    with _session_page(browser, server) as (page, api, pid):
        # The stepped clock has not moved: the robot cannot have arrived, and the entry waits.
        wait = page.locator("#entry-wait")
        expect(wait).to_contain_text("Waiting for the robot to arrive")
        expect(page.locator("#robot-state")).to_contain_text("Moving to")
        expect(page.locator("#record")).to_be_disabled()
        assert_accessible(page, "a session waiting for the robot")
        session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
        expect(page.locator("#robot-state")).to_contain_text("Arrived at")
        expect(wait).to_be_hidden()
        _record_and_throw(page, api, pid, simulated)
        _throw_until_the_robot_moves(page, api, pid)
        expect(wait).to_contain_text("Waiting for the robot")
        page.locator("#distance").press("h")  # moved by hand: the entry opens
        expect(wait).to_be_hidden()
        expect(page.locator("#moved-by-hand")).to_have_attribute("aria-pressed", "true")
        page.keyboard.type("1.2")
        page.keyboard.press("Enter")
        expect(page.locator("#feedback")).to_contain_text("Recorded 1.200")
        assert api.demonstrations(pid)[-1]["robot_moved_by"] == "manual"


def _record_and_throw(page: Page, api: ApiClient, pid: int, simulated: SimulatedRobot) -> None:
    """R records, the teacher moves the arm, S stops; the next throw stores the recording."""
    page.locator("#distance").press("r")
    expect(page.locator("#recording-state")).to_contain_text("Recording")
    assert list(simulated.motion.getStiffnesses("RArm")) == [0.0] * 6
    teach(simulated)
    page.locator("#distance").press("s")
    expect(page.locator("#recording-state")).to_contain_text("Recorded")
    assert list(simulated.motion.getStiffnesses("RArm")) == [1.0] * 6
    expect(page.locator("#distance")).to_have_value("")  # the letters went nowhere
    page.keyboard.type("1.0")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.000")
    stored = api.demonstrations(pid)[-1]
    assert stored["has_trajectory"] is True
    assert stored["robot_moved_by"] == "robot"


def _throw_until_the_robot_moves(page: Page, api: ApiClient, pid: int) -> None:
    """Throw (without advancing the robot's clock) until an instruction moves the robot."""
    for _ in range(20):
        if api.session(pid)["robot"]["state"] == "moving":
            return
        page.keyboard.type("1.0")
        page.keyboard.press("Enter")
        expect(page.locator("#feedback")).to_contain_text("Recorded 1.000")
    raise AssertionError("no instruction moved the robot")


def test_without_a_robot_the_page_shows_none_and_the_entry_never_waits_for_one(
    page: Page, server: Server, api: ApiClient
) -> None:
    _, participant = study_with_participant(api)
    page.goto(f"{server.url}/#/participants/{participant['id']}")
    expect(page.locator("#distance")).to_be_focused()
    expect(page.locator("#robot-attached")).to_have_text("No robot is attached to this station.")
    expect(page.locator("#robot-state")).to_have_count(0)
    expect(page.locator("#detach-robot")).to_be_disabled()
    expect(page.locator("#entry-wait")).to_be_hidden()
    page.keyboard.type("1.0")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.000")
    assert api.demonstrations(participant["id"])[-1]["robot_moved_by"] == "unconfirmed"


def test_the_experimenter_attaches_and_detaches_the_robot_from_the_session_page(
    browser: Browser, tmp_path: Path
) -> None:
    with robot_server(tmp_path, attached=False) as (server, simulated):
        with _session_page(browser, server) as (page, api, pid):
            expect(page.locator("#robot-attached")).to_contain_text("No robot is attached")
            field = page.get_by_label("Robot address")
            field.focus()
            page.keyboard.type("tcps://nao:s3cret-pw@pepper:9503")  # letters are no shortcuts
            page.keyboard.press("Enter")
            expect(page.locator("#robot-url-error")).to_contain_text("no user or password")
            expect(field).to_have_attribute("aria-invalid", "true")
            expect(field).to_be_focused()
            assert_accessible(page, "a refused robot address")
            field.fill("")
            page.keyboard.type(simulated.url)
            page.keyboard.press("Enter")
            expect(page.locator("#robot-attached")).to_have_text(f"Attached: {simulated.url}.")
            expect(field).not_to_have_attribute("aria-invalid", "true")
            session_when(lambda: api.session(pid), arrived_at_instruction, simulated)
            expect(page.locator("#robot-state")).to_contain_text("Arrived at")
            assert_accessible(page, "a robot attached from the session page")
            page.locator("#detach-robot").focus()
            page.keyboard.press("Enter")
            expect(page.locator("#robot-attached")).to_contain_text("No robot is attached")
            expect(page.locator("#robot-state")).to_have_count(0)
            assert api.station_robot()["url"] is None
        assert "s3cret" not in (server.root / "server.log").read_text()


def test_a_throw_whose_recording_was_lost_says_why_in_the_entries(
    browser: Browser, lab: tuple[Server, SimulatedRobot]
) -> None:
    server, simulated = lab
    context = new_context(browser, signed_in=True, bypass_csp=True)  # to inject axe
    try:
        with connect(server.url, TOKEN, timeout_s=30.0) as api:
            pid, _ = at_instruction(api, simulated)
            api.recording(pid, True)
            api.detach_robot()  # during the recording
            submit_throw(api, pid, "lost")
            page = context.new_page()
            page.goto(f"{server.url}/#/participants/{pid}")  # a block under way: no briefing
            row = page.locator("#entries-table tbody tr").first
            expect(row.locator(".recording-lost")).to_contain_text("no trajectory: the robot was")
            expect(row).to_contain_text("valid · no trajectory: the robot was detached")
            assert_accessible(page, "an entry whose recording was lost")
    finally:
        context.close()
