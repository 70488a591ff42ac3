"""The other pages: the studies list (filter, open), an API error shown at its field,
schedules (create from the new-study form's JSON, pause, resume)."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import expect

pytestmark = pytest.mark.browser


def _measured_body(name: str) -> dict:
    return {
        "name": name,
        "mode": "measured",
        "array": "L4",
        "factors": [
            {"name": "feed", "levels": [0.1, 0.2], "unit": "mm"},
            {"name": "speed", "levels": [60, 120], "unit": "m/min"},
        ],
        "response": {"output": "surface.ra_um", "characteristic": "smaller_is_better"},
        "replicates": 1,
    }


def test_studies_list_filters_and_opens(page, api_json, shoot):
    api_json("/studies", "POST", _measured_body("list check alpha"))
    other = api_json("/studies", "POST", _measured_body("list check beta"))
    api_json(f"/studies/{other['id']}/runs/1/observations", "PUT", {"values": [0.8]})
    page.goto("/")
    page.wait_for_url(re.compile("#/studies"))
    table = page.locator("table.studies")
    expect(table.locator("tbody tr").first).to_be_visible()
    header = table.locator("thead th").all_inner_texts()
    assert header == ["Name", "Array", "Mode", "Progress", "Status", "Created"]
    page.fill("#studies-q", "list check")
    expect(table.locator("tbody tr")).to_have_count(2)
    page.fill("#studies-q", "list check beta")
    expect(table.locator("tbody tr")).to_have_count(1)
    row = table.locator("tbody tr").first
    expect(row).to_contain_text("L4")
    expect(row).to_contain_text("measured")
    expect(row).to_contain_text("1 / 4 runs")
    page.fill("#studies-q", "list check")
    page.select_option("#studies-status", "draft")
    expect(table.locator("tbody tr")).to_have_count(1)
    expect(table.locator("tbody tr").first).to_contain_text("alpha")
    page.select_option("#studies-status", "")
    page.fill("#studies-q", "")
    expect(table.locator("tbody tr").first).to_be_visible()
    shoot(page, "studies-list")
    page.fill("#studies-q", "list check beta")
    expect(table.locator("tbody tr")).to_have_count(1)
    table.locator("tbody tr a").first.click()
    page.wait_for_url(re.compile(rf"#/studies/{other['id']}"))
    expect(page.locator("h1")).to_have_text("list check beta")


def test_api_error_is_shown_at_its_field(page):
    page.console.allow(r"status of 422")  # the refusal this test asks for
    page.goto("/#/new")
    page.fill("#study-name", "out of range")
    page.check("input[name=mode][value=simulated]")
    page.click("#add-factor")
    page.click("#add-factor")
    rows = page.locator(".factor-row")
    rows.nth(0).locator("select.param").select_option("tool.rake_deg")
    rows.nth(0).locator("input.flevels").fill("0, 100")
    rows.nth(1).locator("select.param").select_option("cut.speed_m_min")
    rows.nth(1).locator("input.flevels").fill("60, 120")
    expect(page.locator("#preview-array")).not_to_have_text("—", timeout=10000)
    page.click("#create")
    error = rows.nth(0).locator(".field-error")
    expect(error).to_contain_text("tool.rake_deg")
    expect(error).to_contain_text("outside")
    expect(rows.nth(0).locator("input.flevels")).to_have_attribute("aria-invalid", "true")
    assert page.url.endswith("#/new")
    # a local problem is named before asking the server
    rows.nth(1).locator("input.flevels").fill("60")
    expect(rows.nth(1).locator(".field-error")).to_contain_text("at least 2 levels")


def test_schedules_create_pause_resume(page):
    page.goto("/#/new")
    page.click("#reset-form")
    page.fill("#study-name", "nightly template")
    page.check("input[name=mode][value=measured]")
    page.click("#add-factor")
    page.click("#add-factor")
    expect(page.locator(".factor-row")).to_have_count(2)
    page.select_option("#array", "L9")
    expect(page.locator("#preview-array")).to_have_text("L9", timeout=10000)
    page.click("#as-template")
    page.wait_for_url(re.compile("#/schedules"))
    template = page.locator("#schedule-template")
    expect(template).to_have_value(re.compile('"name": "nightly template"'))
    page.fill("#schedule-name", "nightly check")
    page.fill("#schedule-cron", "not a cron")
    page.console.allow(r"status of 422")
    page.click("#create-schedule")
    expect(page.locator("label:has(#schedule-cron) .field-error")).to_contain_text("cron")
    page.fill("#schedule-cron", "0 2 * * *")
    page.click("#create-schedule")
    row = page.locator("table.schedules tbody tr", has_text="nightly check")
    expect(row).to_have_count(1)
    expect(row).to_contain_text("0 2 * * *")
    expect(row.locator(".badge")).to_have_text("active")
    row.locator("button.toggle").click()
    expect(row.locator(".badge")).to_have_text("paused")
    expect(row.locator("button.toggle")).to_have_text("Resume")
    row.locator("button.toggle").click()
    expect(row.locator(".badge")).to_have_text("active")


def test_interaction_is_assigned_and_plotted(page):
    page.goto("/#/new")
    page.fill("#study-name", "interaction check")
    page.check("input[name=mode][value=measured]")
    for _ in range(3):
        page.click("#add-factor")
    rows = page.locator(".factor-row")
    for i in range(3):
        rows.nth(i).locator("input.flevels").fill("1, 2")
    page.select_option("#ix-a", "A")
    page.select_option("#ix-b", "B")
    page.click("text=Add interaction")
    expect(page.locator(".chips .chip")).to_have_text(re.compile("A×B"))
    expect(page.locator("#preview-array")).to_have_text("L8", timeout=10000)
    expect(page.locator(".preview")).to_contain_text("A×B → 3")
    page.click("#create")
    page.wait_for_url(re.compile(r"#/studies/\d+"))
    expect(page.locator("table.obs-grid tbody tr")).to_have_count(8)
    page.evaluate(
        """(text) => {
          const cell = document.querySelector('input.cell[data-row="0"][data-rep="0"]');
          const dt = new DataTransfer();
          dt.setData('text/plain', text);
          cell.dispatchEvent(new ClipboardEvent('paste', {clipboardData: dt, bubbles: true, cancelable: true}));
        }""",
        "1.2\n1.5\n0.9\n1.1\n1.4\n2.0\n1.0\n1.3\n",
    )
    page.click("#save-observations")
    expect(page.locator(".row-status .ok-text")).to_have_count(8, timeout=15000)
    page.click("a.tab >> text=Results")
    expect(page.locator('table.anova tr[data-source="A×B"]')).to_have_count(1, timeout=15000)
    expect(page.locator(".ix-plot .main-svg").first).to_be_visible()
    expect(page.locator(".ix-plot .scatterlayer .trace")).to_have_count(2)
    expect(page.locator("figure.ix figcaption")).to_contain_text("A×B")
