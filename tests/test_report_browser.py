"""End-to-end: the quick report renders in headless Chromium, every figure loads, the
page logs no console errors, and the page is at most half as tall as the quick report's page
without folds (a measured baseline).

Chromium comes from Debian's ``chromium`` and ``chromium-driver`` packages (``.ci/run``
installs them). The test skips only when they are not installed, and says so.
"""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"

WINDOW = (1400, 1000)
"""Browser window [px]: a desktop width (the page's body is capped at 70 rem inside it)."""

BASELINE_HEIGHT_PX = 37731
"""Height of the quick report's page with no folds (every long table and secondary figure
inline), measured by :func:`page_height` in this harness (headless Debian Chromium 150, window
1400 × 1000) on 2026-12-20 at revision 7cbe6d6. The page must stay at most half of it."""


def _require_browser():
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not Path(p).exists()]
    if missing:
        pytest.skip(f"SKIPPED: headless Chromium not installed ({', '.join(missing)} missing); "
                    "install Debian's chromium and chromium-driver (see .ci/run)")
    try:
        import selenium  # noqa: F401
    except ImportError:
        pytest.skip("SKIPPED: selenium not installed (pip install -e '.[test]')")


@pytest.fixture(scope="module")
def report_dir(quick_report) -> Path:
    return quick_report[0]


@pytest.fixture(scope="module")
def served(report_dir):
    handler = functools.partial(_QuietHandler, directory=str(report_dir))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/index.html"
    server.shutdown()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep test output clean
        pass


@pytest.fixture(scope="module")
def driver():
    _require_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                f"--window-size={WINDOW[0]},{WINDOW[1]}"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    drv = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    yield drv
    drv.quit()


def _settled_images(driver) -> None:
    """Wait until every image of the page has loaded or failed (its size is known only then,
    and a slow server under load may still be sending the last figures)."""
    driver.execute_script(
        "return Promise.all(Array.from(document.images).map(i => i.complete ? 1 : "
        "new Promise(r => { i.onload = i.onerror = r; })));")


def test_every_figure_loads_and_no_console_errors(driver, served, report_dir):
    driver.get(served)
    _settled_images(driver)
    state = driver.execute_script(
        "return Array.from(document.images).map(i => "
        "({src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0}));"
    )
    pngs = sorted((report_dir / "figures").glob("*.png"))
    assert len(state) == len(pngs) > 0, "every PNG written must be on the page"
    broken = [s["src"] for s in state if not s["ok"]]
    assert not broken, f"figures that did not load: {broken}"
    errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert not errors, f"console errors: {errors}"


def test_table_of_contents_links_resolve(driver, served):
    driver.get(served)
    missing = driver.execute_script(
        "return Array.from(document.querySelectorAll('nav.toc a')).map(a => "
        "a.getAttribute('href').slice(1)).filter(id => !document.getElementById(id));"
    )
    assert missing == []
    n_links = driver.execute_script("return document.querySelectorAll('nav.toc a').length;")
    assert n_links >= 2


def test_page_has_no_external_resources(report_dir):
    html = (report_dir / "index.html").read_text()
    for marker in ("http://", "https://", "//cdn"):
        for attr in ("src=", "href="):
            assert f'{attr}"{marker}' not in html, f"external resource {attr}{marker}"


def page_height(driver, url: str) -> int:
    """Full height [px] of the page at ``url`` once every image has loaded (an image's
    height is known only then: the page gives none)."""
    driver.set_window_size(*WINDOW)
    driver.get(url)
    _settled_images(driver)
    return int(driver.execute_script("return document.documentElement.scrollHeight;"))


def test_the_page_is_at_most_half_as_tall_as_without_folds(driver, served):
    height = page_height(driver, served)
    assert driver.execute_script("return window.innerWidth;") == WINDOW[0]
    assert height <= BASELINE_HEIGHT_PX / 2, (
        f"the page is {height} px tall at {WINDOW[0]} px, more than half of "
        f"{BASELINE_HEIGHT_PX} px")
    # unfolding every <details> shows everything the page holds: much taller again, so the
    # folds, not lost content, made the page short
    driver.execute_script("document.querySelectorAll('details').forEach(d => d.open = true);")
    unfolded = int(driver.execute_script("return document.documentElement.scrollHeight;"))
    assert unfolded > 1.5 * height
