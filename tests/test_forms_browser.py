"""The tablet page in a real headless Chromium (Debian's chromium + chromium-driver via Selenium):
each form filled and submitted, a missing answer refused with the entries kept, the does-not-fit
answer, the already-submitted page, JavaScript switched off, and the layout at tablet and phone size.

`HANDOVER_FORMS_SCREENSHOTS=DIR` writes the page's screenshots there (docs/images/ for the docs).
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import httpx
import pytest

from _forms_study import make_study
from _syslibs import require_system_library, require_tool
from analysis.scoring import load_questionnaires
from protocols import protocol_path
from study.forms.app import FormBoard, FormEntry
from study.forms.forms import block_form
from study.forms.serve import FormServer, base_url, bind, form_url
from study.forms.steps import open_form
from study.session.actors import DOES_NOT_FIT
from study.session.state import replay
from study.store import EventLog, read_demographics, read_events
from test_forms import _consent_given, _finish_block_trials

pytestmark = [pytest.mark.browser, pytest.mark.slow]
SHOTS = os.environ.get("HANDOVER_FORMS_SCREENSHOTS")


def _chrome(js: bool, size=(1280, 800)):
    webdriver = require_system_library("selenium.webdriver", "chromium-driver (and pip install selenium)")
    chromium = require_tool("chromium", "chromium")
    driver_path = require_tool("chromedriver", "chromium-driver")
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="handover-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--disable-background-networking", "--disable-component-update", "--no-first-run",
              f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}"):
        opts.add_argument(a)
    if not js:
        opts.add_experimental_option("prefs", {"profile.managed_default_content_settings.javascript": 2})
    driver = webdriver.Chrome(options=opts, service=Service(driver_path))
    driver.implicitly_wait(0)
    driver._handover_profile = profile
    return driver


def _quit(driver):
    driver.quit()
    shutil.rmtree(driver._handover_profile, ignore_errors=True)


@pytest.fixture(scope="module")
def browser():
    d = _chrome(js=True)
    yield d
    _quit(d)


@pytest.fixture(scope="module")
def browser_nojs():
    d = _chrome(js=False)
    yield d
    _quit(d)


class Page:
    """A form opened on a participant's real log, served by uvicorn on 127.0.0.1 in a thread."""

    def __init__(self, folder, form, pid="P01", condition="FS"):
        self.log = EventLog.open(folder.root, pid, repair=True)
        state = replay(self.log.events() if self.log.path.exists() else [])
        req = open_form(self.log, state, folder, pid, form, condition)
        self.board = FormBoard()
        self.entry = self.board.add(FormEntry(req.token, req.form, req.store))
        sock = bind("127.0.0.1", 0)
        self.url = form_url(base_url(sock, "127.0.0.1"), req.token)
        self.server = FormServer(self.board, sock).start()

    def close(self):
        self.server.stop()
        self.log.close()


@pytest.fixture
def folder(tmp_path):
    return make_study(tmp_path)


def _events(folder, pid="P01"):
    return read_events(folder.root / f"sub-{pid}" / "events.jsonl")


def _by(driver):
    from selenium.webdriver.common.by import By

    return By


def _radio(driver, name, value):
    By = _by(driver)
    el = driver.find_element(By.CSS_SELECTOR, f'input[name="{name}"][value="{value}"]')
    # click the label, as a finger on the tablet would
    el.find_element(By.XPATH, "./ancestor::label").click()
    return el


def _submit(driver):
    """Press Submit and wait for the answer page to replace the form."""
    from selenium.webdriver.support import expected_conditions as EC
    from selenium.webdriver.support.ui import WebDriverWait

    from selenium.common.exceptions import WebDriverException

    button = driver.find_element(_by(driver).ID, "send")
    button.click()

    def replaced(d) -> bool:
        # Chromium may answer a query on the old page's node, while the new page replaces it, with
        # "Node with given id does not belong to the document" instead of a stale-element error
        try:
            return EC.staleness_of(button)(d)
        except WebDriverException:
            return True

    WebDriverWait(driver, 20).until(replaced)
    WebDriverWait(driver, 20).until(lambda d: d.execute_script("return document.readyState") == "complete")


def test_consent_and_demographics_filled_in_the_browser(browser, folder):
    By = _by(browser)
    page = Page(folder, "consent")
    try:
        browser.get(page.url)
        assert browser.find_element(By.TAG_NAME, "h1").text == "Consent"
        assert "A robot hands you objects" in browser.page_source
        _radio(browser, "statement_1", "yes")
        _radio(browser, "statement_2", "yes")
        _submit(browser)
        assert browser.find_element(By.ID, "submitted").text == "Submitted"
    finally:
        page.close()
    assert [e.data["agreed"] for e in _events(folder) if e.type == "consent"] == [True]

    page = Page(folder, "demographics")
    try:
        browser.get(page.url)
        browser.find_element(By.ID, "in-age").send_keys("17")
        _radio(browser, "handedness", "left")
        browser.find_element(By.ID, "in-notes").send_keys("glasses")
        _submit(browser)
        # refused: the message next to the age field, the other entries still there
        err = browser.find_element(By.ID, "err-age")
        assert "17 is out of range: enter a whole number from 18 to 99" in err.text
        assert browser.find_element(By.CSS_SELECTOR, 'input[name="handedness"][value="left"]').is_selected()
        assert browser.find_element(By.ID, "in-notes").get_attribute("value") == "glasses"
        assert read_demographics_or_none(folder) is None
        age = browser.find_element(By.ID, "in-age")
        assert age.get_attribute("value") == "17"
        age.clear()
        age.send_keys("29")
        _submit(browser)
        assert browser.find_element(By.ID, "submitted").text == "Submitted"
    finally:
        page.close()
    assert read_demographics(folder.root, "P01") == {"age": 29, "handedness": "left", "notes": "glasses"}


def read_demographics_or_none(folder):
    try:
        return read_demographics(folder.root, "P01")
    except FileNotFoundError:
        return None


def _block_page(folder, pid="P01"):
    _consent_given(folder, pid)
    _finish_block_trials(folder, pid, 1)
    return Page(folder, "block-1", pid)


def test_block_form_missing_answer_kept_entries_does_not_fit_and_already_submitted(browser, folder):
    By = _by(browser)
    page = _block_page(folder)
    n0 = len(_events(folder))
    try:
        browser.get(page.url)
        assert [p.text for p in browser.find_elements(By.CSS_SELECTOR, ".step")] == ["Part 1 of 2", "Part 2 of 2"]
        _radio(browser, "trust_competent", DOES_NOT_FIT)
        _radio(browser, "trust_reliable", "6")
        _radio(browser, "safety_felt_safe", "2")  # safety_controlled left out
        assert "3 of 4 answered" in browser.find_element(By.ID, "answered").text  # the JavaScript convenience
        _submit(browser)
        assert browser.find_element(By.ID, "summary").is_displayed()
        err = browser.find_element(By.ID, "err-safety_controlled")
        assert err.text == "an answer is required: choose one of 1 to 7"
        # the message sits inside the item's own box
        assert err.find_element(By.XPATH, "./ancestor::fieldset").get_attribute("id") == "q-safety_controlled"
        for name, value in (("trust_competent", DOES_NOT_FIT), ("trust_reliable", "6"), ("safety_felt_safe", "2")):
            assert browser.find_element(By.CSS_SELECTOR, f'input[name="{name}"][value="{value}"]').is_selected()
        assert len(_events(folder)) == n0  # nothing stored, the runner would not move on
        if SHOTS:
            _shoot(browser, "forms_refused.png", full=True)
        _radio(browser, "safety_controlled", "5")
        _submit(browser)
        assert browser.find_element(By.ID, "submitted").text == "Submitted"
        stored = [e.data["answers"] for e in _events(folder)[n0:]]
        assert stored == [{"trust_competent": DOES_NOT_FIT, "trust_reliable": 6},
                          {"safety_felt_safe": 2, "safety_controlled": 5}]
        # the address again: the already-submitted page; a stale copy of the form sent again: 409, nothing stored
        browser.get(page.url)
        assert browser.find_element(By.ID, "submitted").text == "Already submitted"
        r = httpx.post(page.url, data={"trust_competent": "1", "trust_reliable": "1", "safety_felt_safe": "1",
                                       "safety_controlled": "1"})
        assert r.status_code == 409 and "Already submitted" in r.text
        assert len(_events(folder)) == n0 + 2
    finally:
        page.close()


def test_the_page_works_with_javascript_switched_off(browser_nojs, folder):
    By = _by(browser_nojs)
    page = _block_page(folder)
    n0 = len(_events(folder))
    try:
        browser_nojs.get(page.url)
        assert browser_nojs.find_element(By.ID, "answered").text == ""  # forms.js did not run
        _radio(browser_nojs, "trust_competent", "3")
        _submit(browser_nojs)
        assert browser_nojs.find_element(By.ID, "err-trust_reliable").text.startswith("an answer is required")
        assert browser_nojs.find_element(By.CSS_SELECTOR, 'input[name="trust_competent"][value="3"]').is_selected()
        for name in ("trust_reliable", "safety_felt_safe", "safety_controlled"):
            _radio(browser_nojs, name, "7")
        _submit(browser_nojs)
        assert browser_nojs.find_element(By.ID, "submitted").text == "Submitted"
    finally:
        page.close()
    assert [e.data["answers"] for e in _events(folder)[n0:]] == [
        {"trust_competent": 3, "trust_reliable": 7}, {"safety_felt_safe": 7, "safety_controlled": 7}]


def _shoot(driver, name, full=False):
    """The viewport as the participant sees it (`full`: the whole page, for a short one)."""
    Path(SHOTS).mkdir(parents=True, exist_ok=True)
    if full:
        width = driver.execute_script("return document.documentElement.clientWidth")
        height = driver.execute_script("return document.documentElement.scrollHeight")
        driver.set_window_size(max(width, 360), min(height + 120, 4000))
    driver.save_screenshot(str(Path(SHOTS) / name))


@pytest.mark.parametrize("size", [(1280, 800), (390, 844)], ids=["tablet", "phone"])
def test_the_shipped_questionnaires_fit_a_tablet_and_a_phone(size):
    """The paper's block form (MDMT, perceived safety, comfort): no sideways scrolling, every answer a
    touch target of at least 44 x 44 CSS pixels, the anchors shown."""
    qs = load_questionnaires([protocol_path("questionnaires", f"{n}.yaml")
                              for n in ("mdmt_v2", "perceived_safety", "interaction_comfort")])
    form = block_form("P07", 2, [(q, [i.id for i in q.items]) for q in qs])
    board = FormBoard()
    board.add(FormEntry("t" * 24, form, lambda values: "Thank you."))
    sock = bind("127.0.0.1", 0)
    server = FormServer(board, sock).start()
    driver = _chrome(js=True, size=size)
    try:
        driver.get(form_url(base_url(sock, "127.0.0.1"), "t" * 24))
        By = _by(driver)
        assert driver.execute_script("return document.documentElement.scrollWidth <= window.innerWidth")
        labels = driver.find_elements(By.CSS_SELECTOR, "label.option")
        assert len(labels) == 12 * 8 + 8 * 7  # MDMT: 7 points + does not fit; the others 7 points
        small = [(lb.size["width"], lb.size["height"]) for lb in labels
                 if lb.size["width"] < 44 or lb.size["height"] < 44]
        assert not small, small[:5]
        assert "Not at all" in driver.page_source and "Strongly agree" in driver.page_source
        if SHOTS:
            _radio(driver, "mdmt_competent", "6")
            _radio(driver, "mdmt_skilled", DOES_NOT_FIT)
            _shoot(driver, f"forms_block_{'tablet' if size[0] > 800 else 'phone'}.png")
    finally:
        _quit(driver)
        server.stop()
