"""The studies list from the keyboard: participant counts, rename in the page's dialog (a name
taken is refused there), archive after a confirmation, unarchive; the entries' id column; the
icon the browser asks for."""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from support.browser import screenshot
from support.server import Server


def _study(api: ApiClient, name: str) -> dict[str, object]:
    created = api.raw.create_study("paper-ballthrow", name=name)
    assert created.status_code == 201, created.text
    return dict(created.json())


def test_rename_archive_and_unarchive_with_the_keyboard(
    page: Page, server: Server, api: ApiClient, shots: Path
) -> None:
    study = _study(api, "Keyboard study")
    other = _study(api, "Other study")
    sid = study["id"]
    withdrawn, _ = (api.enrol(sid)["id"] for _ in range(2))
    api.withdraw(withdrawn, "changed their mind")
    page.goto(f"{server.url}/#/studies")
    row = page.locator(f'#studies tr[data-study="{sid}"]')
    expect(row.locator(".counts")).to_have_text("2 enrolled · 0 done · 1 withdrawn")

    page.locator(f"#rename-{sid}").focus()
    page.keyboard.press("Enter")
    dialog = page.locator("#study-dialog")
    expect(dialog).to_be_visible()
    expect(page.locator("#rename-name")).to_be_focused()
    page.keyboard.type(str(other["name"]))
    page.keyboard.press("Enter")
    expect(page.locator("#rename-error")).to_contain_text("already exists")
    expect(page.locator("#rename-name")).to_be_focused()
    screenshot(page, shots, "studies-rename")
    page.keyboard.press("Control+A")
    page.keyboard.type("2024")
    page.keyboard.press("Enter")
    expect(page.locator("#rename-error")).to_contain_text("all digits")
    assert api.study(sid)["name"] == "Keyboard study"
    page.keyboard.press("Control+A")
    page.keyboard.type("Spring pilot")
    page.keyboard.press("Enter")
    expect(dialog).to_be_hidden()
    expect(row.locator("a")).to_have_text("Spring pilot")
    expect(page.locator(f"#rename-{sid}")).to_be_focused()
    assert api.study(sid)["name"] == "Spring pilot"

    page.keyboard.press("Tab")
    expect(page.locator(f"#archive-{sid}")).to_be_focused()
    page.keyboard.press("Enter")
    expect(page.locator("#confirm-text")).to_contain_text("Nothing is deleted")
    page.keyboard.press("Escape")
    expect(dialog).to_be_hidden()
    assert api.study(sid)["archived"] is False
    expect(page.locator(f"#archive-{sid}")).to_be_focused()
    page.keyboard.press("Enter")
    expect(page.locator("#confirm-no")).to_be_focused()
    page.keyboard.press("Shift+Tab")
    expect(page.locator("#confirm-yes")).to_be_focused()
    page.keyboard.press("Enter")
    archived = page.locator(f'#archived-studies tr[data-study="{sid}"]')
    expect(archived).to_contain_text("archived")
    expect(row).to_have_count(0)
    expect(page.locator(f"#unarchive-{sid}")).to_be_focused()
    assert api.study(sid)["archived"] is True
    screenshot(page, shots, "studies-archived")
    assert sid not in [s["id"] for s in api.studies()]
    assert api.raw.enrol(sid).status_code == 409
    assert len(api.participants(sid)) == 2

    page.goto(f"{server.url}/#/studies/{sid}")
    expect(page.locator("#archived-notice")).to_contain_text("archived")
    page.goto(f"{server.url}/#/studies")
    page.locator(f"#unarchive-{sid}").focus()
    page.keyboard.press("Enter")
    expect(page.locator(f"#archive-{sid}")).to_be_focused()
    expect(page.locator("#studies-status")).to_contain_text("unarchived")
    assert api.study(sid)["archived"] is False


def test_the_entries_are_labelled_by_their_id(page: Page, server: Server, api: ApiClient) -> None:
    study = _study(api, "Entries study")
    pid = api.enrol(study["id"])["id"]
    stored = api.submit_demonstration(pid, {"landing_distance_m": 0.8})
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#entries-table thead th").first).to_have_text("Entry")
    demonstration = stored["demonstration"]["id"]
    expect(page.locator("#entries-table tbody tr td").first).to_have_text(str(demonstration))


def test_the_icon_is_linked_and_served(page: Page, server: Server) -> None:
    missing: list[str] = []
    page.on("response", lambda r: missing.append(r.url) if r.status == 404 else None)
    page.goto(f"{server.url}/#/studies")
    expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()
    icon = page.locator('link[rel="icon"]').get_attribute("href")
    assert icon == "/favicon.svg"
    for path in (icon, "/favicon.ico"):
        response = page.request.get(server.url + path)
        assert response.status == 200, path
        assert response.headers["content-type"] == "image/svg+xml"
    assert missing == []
