"""The study page shows the server's analysis as GET /api/studies/{id}/analysis has it."""

from __future__ import annotations

import re
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path
from typing import Any

from playwright.sync_api import Page, ViewportSize, expect

from demoshape.client import ApiClient
from support.browser import PHONE, screenshot, study_with_participant
from support.server import Server
from support.walk import walk

LAPTOP: ViewportSize = {"width": 1366, "height": 768}


def fixed(value: float | None, digits: int = 3) -> str:
    """As JavaScript's ``toFixed`` (half away from zero on the exact value); null is a dash."""
    if value is None:
        return "—"
    return str(Decimal(value + 0.0).quantize(Decimal(1).scaleb(-digits), rounding=ROUND_HALF_UP))


def mean_sd(summary: dict[str, Any] | None) -> str:
    return "—" if summary is None else f"{fixed(summary['mean'])} ({fixed(summary['sd'])})"


def comparison_cells(groups: dict[str, Any], n: int) -> list[str]:
    """The cells the page shows for natural vs active: M (SD) twice, t(df), p, d, n."""
    c = groups["comparison"]
    if c is None or c["t"] is None or c["df"] is None:
        t = "—"
    else:
        df = c["df"]
        t = f"t({int(df) if float(df).is_integer() else fixed(df, 1)}) = {fixed(c['t'], 2)}"
    p = "—" if c is None or c["p"] is None else ("< 0.001" if c["p"] < 0.001 else fixed(c["p"]))
    d = "—" if c is None else fixed(c["cohens_d"], 2)
    s = groups["summaries"]
    return [mean_sd(s.get("natural")), mean_sd(s.get("active")), t, p, d, str(n)]


def analysis_of(api: ApiClient, study_id: int) -> dict[str, Any]:
    response = api.raw.analysis(study_id)
    assert response.status_code == 200, response.text
    body: dict[str, Any] = response.json()
    return body


def enrol(api: ApiClient, study_id: int) -> dict[str, Any]:
    response = api.raw.enrol(study_id)
    assert response.status_code == 201, response.text
    body: dict[str, Any] = response.json()
    return body


def cells(page: Page, selector: str) -> list[str]:
    return [text.strip() for text in page.locator(f"{selector} td").all_inner_texts()]


def test_the_study_page_shows_the_api_analysis(
    page: Page, server: Server, api: ApiClient, shots: Path
) -> None:
    study_id, first = study_with_participant(api)

    # Nobody done yet: every statistic is pending, and says so.
    page.goto(f"{server.url}/#/studies/{study_id}")
    expect(page.locator("#analysis-pending")).to_contain_text("not enough data yet")
    expect(page.locator("#questionnaire-pending")).to_contain_text("not enough data yet")
    expect(page.locator('#analysis-tasks tr[data-task="forward"] td')).to_have_text(
        ["Forward ball-throwing", "—", "—", "—", "—", "—", "0"]
    )

    # One complete participant: means, but no paired test yet.
    walk(api, first["id"], seed=1)
    page.reload()
    expect(page.locator("#analysis-pending")).to_contain_text("not enough data yet")
    body = analysis_of(api, study_id)
    forward = body["tasks"]["forward"]["deviation"]
    assert forward["comparison"] is None
    expect(page.locator('#analysis-tasks tr[data-task="forward"] td')).to_have_text(
        ["Forward ball-throwing", *comparison_cells(forward, 1)]
    )

    # Three more complete participants and one who has not started.
    people = [first] + [enrol(api, study_id) for _ in range(3)]
    for k, person in enumerate(people[1:], start=2):
        walk(api, person["id"], seed=k)
    idle = enrol(api, study_id)
    body = analysis_of(api, study_id)
    page.reload()
    expect(page.locator("#analysis-tasks tbody tr")).to_have_count(2)
    expect(page.locator("#analysis-pending")).to_have_count(0)

    study = api.study(study_id)
    for task in study["protocol"]["tasks"]:
        deviation = body["tasks"][task["id"]]["deviation"]
        assert deviation["comparison"] is not None
        assert len(deviation["paired_participants"]) == 4
        expect(page.locator(f'#analysis-tasks tr[data-task="{task["id"]}"] td')).to_have_text(
            [task["label"], *comparison_cells(deviation, 4)]
        )

    # The per-participant e_dev comes from the same response (enrolment number keys).
    columns = [
        (c, t["id"]) for c in study["protocol"]["conditions"] for t in study["protocol"]["tasks"]
    ]
    for person in [*people, idle]:
        row = f'#participants tr[data-participant="{person["code"]}"]'
        expected = [
            fixed(body["tasks"][t]["deviation"]["deviations"][c].get(str(person["ordinal"])))
            for c, t in columns
        ]
        assert cells(page, row)[6 : 6 + len(columns)] == expected
    assert all(
        v == "—" for v in cells(page, f'#participants tr[data-participant="{idle["code"]}"]')[6:10]
    )
    footer = [mean_sd(body["tasks"][t]["deviation"]["summaries"][c]) for c, t in columns]
    assert cells(page, "#participants tfoot")[: len(columns)] == footer

    # The questionnaire: per item, by the condition met first.
    items = body["questionnaire"]
    assert len(items) == 3
    questions = {q["id"]: q["text"] for q in study["protocol"]["questionnaire"]["items"]}
    assert "robot arm's average velocity" in questions["arm_average_velocity"]
    expect(page.locator("#analysis-questionnaire tbody tr")).to_have_count(3)
    for item in items:
        n = sum(s["n"] for s in item["summaries"].values())
        assert n == 4
        expect(
            page.locator(f'#analysis-questionnaire tr[data-item="{item["item"]}"] td')
        ).to_have_text([questions[item["item"]], *comparison_cells(item, n)])
    expect(page.locator("#analysis-bc")).to_have_count(0)
    screenshot(page, shots, "study-analysis", "#analysis")

    # With e_dev values in the table its action stays in view, on a laptop and on a phone.
    action = f'#participants tr[data-participant="{first["code"]}"] .sticky-action a'
    for viewport in (LAPTOP, PHONE):
        page.set_viewport_size(viewport)
        assert_in_view(page, action)
    screenshot(page, shots, "study-participants", "#participants-title + div")
    page.locator(action).focus()
    page.keyboard.press("Enter")
    expect(page).to_have_url(re.compile(rf"#/participants/{first['id']}$"))


def assert_in_view(page: Page, selector: str) -> None:
    """The element is on screen where it can be clicked, the page scrolled only vertically."""
    found = page.evaluate(
        """(selector) => {
          const el = document.querySelector(selector);
          window.scrollTo(0, el.getBoundingClientRect().top + window.scrollY - 200);
          const box = el.getBoundingClientRect();
          const hit = document.elementFromPoint(box.left + box.width / 2, box.top + box.height / 2);
          return {
            left: box.left, right: box.right, width: window.innerWidth,
            page: document.documentElement.scrollWidth, hit: hit !== null && el.contains(hit),
          };
        }""",
        selector,
    )
    assert found["page"] <= found["width"], found
    assert found["left"] >= 0 and found["right"] <= found["width"], found
    assert found["hit"], found
