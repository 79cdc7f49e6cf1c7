"""The report as a reader sees it: the test workflow's page opened in headless Chromium (Debian's
``chromium``, driven by Playwright for Python through ``executable_path``; nothing downloaded) at
1100 × 900. Skipped where either is missing, unless ``R3ENERGY_BROWSER_TEST=1`` (``.ci/run``
installs both and sets it): then a missing browser fails."""

from __future__ import annotations

import os
import re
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


def test_no_table_scrolls_inside_its_box_and_no_cell_prints_an_exponent(page):
    """At 1100 px every table is whole (nothing behind a horizontal scroll, the sessions folded
    open too), and no table cell prints a number as 1.2e-05."""
    view, _ = page
    view.evaluate("document.querySelectorAll('details').forEach(d => d.open = true)")
    scrolling = view.evaluate(
        "[...document.querySelectorAll('table')].filter(t => t.scrollWidth > t.clientWidth + 1)"
        ".map(t => (t.querySelector('caption') || t.rows[0]).textContent.slice(0, 80))"
    )
    assert scrolling == []
    cells = view.evaluate("[...document.querySelectorAll('td, th')].map(c => c.textContent)")
    assert [c for c in cells if re.search(r"\d[eE][+-]?\d", c)] == []


def test_the_opening_says_what_the_page_is(page):
    view, _ = page
    opening = view.evaluate("document.querySelector('p.opening').textContent")
    assert "Every session on this page is simulated" in opening and "not logged on a robot" in opening
    assert "geometry" in opening and "Losses of the drive objectives" in opening
