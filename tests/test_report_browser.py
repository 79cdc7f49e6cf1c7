"""The report as a reader sees it: the test workflow's page opened in headless Chromium (Debian's
``chromium``, driven by Playwright for Python through ``executable_path``; nothing downloaded) at
1100 × 900. Skipped where either is missing, unless ``R3ENERGY_BROWSER_TEST=1`` (``.ci/run``
installs both and sets it): then a missing browser fails."""

from __future__ import annotations

import os
import shutil

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
REQUIRED = os.environ.get("R3ENERGY_BROWSER_TEST") == "1"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update"]


@pytest.fixture(scope="module")
def page(small_workflow):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if REQUIRED:
            raise
        pytest.skip("playwright is not installed (the test extra installs it)")
    if not os.path.exists(CHROMIUM):
        if REQUIRED:
            pytest.fail(f"no chromium at {CHROMIUM} (apt-get install chromium)")
        pytest.skip("Debian's chromium is not installed")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        view = browser.new_page(viewport={"width": 1100, "height": 900})
        errors = []
        view.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        view.on("pageerror", lambda e: errors.append(str(e)))
        view.goto((small_workflow / "reports" / "index.html").resolve().as_uri(), wait_until="load")
        yield view, errors
        browser.close()


def test_the_page_is_no_wider_than_the_window_and_logs_no_error(page):
    view, errors = page
    assert view.evaluate("document.documentElement.scrollWidth") <= 1100
    assert errors == []


def test_every_figure_loads_and_has_its_caption(page):
    view, _ = page
    images = view.evaluate(
        "[...document.images].map(i => ({ok: i.complete && i.naturalWidth > 0,"
        " caption: (i.closest('figure')?.querySelector('figcaption')?.textContent || '').trim()}))"
    )
    assert len(images) >= 9
    assert all(i["ok"] for i in images), "an image did not load"
    assert all(len(i["caption"]) > 20 for i in images), [i["caption"] for i in images]
