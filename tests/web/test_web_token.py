"""A server that requires bearer tokens: the page asks for one once, keeps it, and uses it."""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import expect

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def secured(make_server):
    srv = make_server("secured", {"KERF_TOKEN_REQUIRED": "true"}, "--no-worker")
    srv.wait_healthy()
    try:
        token = (
            srv.kerf("token", "create", "browser-test", "--scope", "write").strip().splitlines()[-1]
        )
        yield srv.base, token
    finally:
        srv.stop()


def test_401_asks_for_a_token_once_and_keeps_it(open_page, secured):
    base, token = secured
    context, page, watch = open_page(base)
    watch.allow(r"status of 401")  # the refusal that makes the page ask
    try:
        page.goto("/#/studies")
        dialog = page.locator("#token-dialog")
        expect(dialog).to_be_visible()
        expect(dialog).to_contain_text("bearer token")
        page.fill("#token-input", token)
        page.click("#token-form button[type=submit]")
        expect(dialog).to_be_hidden()
        expect(page.locator(".studies-out")).to_contain_text(re.compile("No studies yet"))
        assert page.evaluate("() => localStorage.getItem('kerf.token')") == token
        # a fresh load uses the kept token: no second question
        page.reload()
        expect(page.locator(".studies-out")).to_contain_text("No studies yet")
        expect(dialog).to_be_hidden()
        page.goto("/#/new")
        expect(page.locator("#add-factor")).to_be_visible()
        assert not watch.unexpected(), watch.unexpected()
        assert sum("401" in p for p in watch.problems) == 1, watch.problems
    finally:
        context.close()
