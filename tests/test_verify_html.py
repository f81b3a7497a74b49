"""report.html of seatfmu verify in a real headless browser (Debian
chromium and chromium-driver through selenium): it loads with no console
errors and shows every verdict and every image."""

import json

import pytest

from conftest import require_tool
from seatfmu.workflows import verify

PLAN = """
title = "report page"
[[load]]
name = "56 kg"
[[load]]
name = "80 kg"
parameters = { m0 = 80.0 }
[[test]]
name = "ride"
kind = "random"
spectrum = "EM3"
duration_s = 20
fs_hz = 500
input_tolerance = 0.10
limits = { seat_value = "<= 0.8", stop_impacts = "== 0" }
[[test]]
name = "damping"
kind = "resonance"
amplitude_pp_m = 0.025
frequencies_hz = [1.0, 1.5, 2.0]
loads = ["80 kg"]
limits = { peak_seat = "<= 3" }
"""


@pytest.fixture(scope="module")
def browser():
    chromium = require_tool("chromium", "chromium")
    driver_path = require_tool("chromedriver", "chromium-driver")
    webdriver = pytest.importorskip("selenium.webdriver", reason="needs selenium (pip install selenium)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    yield driver
    driver.quit()


def test_report_page(tmp_path, browser):
    from selenium.webdriver.common.by import By

    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN)
    summary = verify.run_plan(plan, out=tmp_path / "out", workers=2)
    page = tmp_path / "out" / "report.html"
    text = page.read_text()
    assert "src=\"http" not in text and "<script" not in text  # self-contained

    browser.get(page.as_uri())
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert errors == []

    checks = [(r["name"], r["load"], c) for r in summary["tests"] for c in r["checks"]]
    cells = browser.find_elements(By.CSS_SELECTOR, "#verdicts td.verdict")
    assert len(cells) == len(checks) == 2 * 3 + 1
    for cell, (_, _, c) in zip(cells, checks):
        assert cell.is_displayed() and cell.text == ("pass" if c["passed"] else "FAIL")
    overall = browser.find_element(By.ID, "overall")
    assert overall.is_displayed() and overall.text == ("PASSED" if summary["passed"] else "FAILED")

    images = browser.find_elements(By.TAG_NAME, "img")
    assert len(images) == 2 * 2 + 1  # PSDs and worst event per load of the random test, one transmissibility plot
    for img in images:
        browser.execute_script("arguments[0].scrollIntoView();", img)
        assert img.is_displayed()
        assert browser.execute_script("return arguments[0].complete && arguments[0].naturalWidth > 100;", img)

    body = browser.find_element(By.TAG_NAME, "body").text
    fmu = summary["fmu"]
    for value in (fmu["model_name"], fmu["guid"], fmu["sha256"]):
        assert value in body
    assert "m0" in body and "80" in body  # the parameters table
    assert json.loads((tmp_path / "out" / "results.json").read_text())["fmu"]["sha256"] == fmu["sha256"]
