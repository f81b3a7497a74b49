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


RICH = """
title = "what the report draws"
[[load]]
name = "light"
parameters = { m0 = 39.3 }
[[test]]
name = "rough ride"
kind = "random"
spectrum = "class2"
phi_max = 40.0
duration_s = 12
input_tolerance = 0.10
limits = { seat_rms_wk = "<= 5" }
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [1.0, 2.6, 4.0]
at = [{ frequency_hz = 2.6, seat = "<= 0.8", suspension = "<= 0.7" }]
[[test]]
name = "damping"
kind = "resonance"
amplitude_pp_m = 0.025
frequencies_hz = [1.0, 1.5, 2.0, 2.5]
limits = { peak_seat = "<= 3" }
[[test]]
name = "day"
kind = "exposure"
limits = { a8 = "<= 1.15" }
tasks = [{ name = "field", hours = 4, spectrum = "class2", duration_s = 10 }, { name = "idle", hours = 4, idle = true }]
"""


def test_report_draws_limits_markers_stops_and_units(tmp_path, browser):
    """What issue 29 asked of the page, read from the page in a browser: limits
    drawn and labelled, markers on sparse curves and on the peak, the end stops
    and their contacts on the time history, the tolerance band shaded, notes,
    a unit for every number in every table, the unused parameters folded away,
    images as wide as the page. The screenshots land in the test's tmp_path."""
    from selenium.webdriver.common.by import By

    plan = tmp_path / "plan.toml"
    plan.write_text(RICH)
    summary = verify.run_plan(plan, out=tmp_path / "out", workers=2)
    browser.set_window_size(1280, 1000)
    browser.get((tmp_path / "out" / "report.html").as_uri())
    assert [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")] == []

    drawn = {img.get_attribute("alt"): json.loads(img.get_attribute("data-drawn"))
             for img in browser.find_elements(By.TAG_NAME, "img")}
    sweep = drawn["transmissibility, isolation"]
    assert "text:<= 0.8 at 2.6 Hz" in sweep and "text:<= 0.7 at 2.6 Hz" in sweep  # labelled, one per panel
    assert sum(d.startswith("marker:light") for d in sweep) >= 2  # 3 points: markers on the curves
    resonance = drawn["transmissibility, damping"]
    assert "line:limit: peak <= 3" in resonance and "text:limit: peak <= 3" in resonance
    assert any(d.startswith("line:peak ") for d in resonance)  # the peak marked
    event = drawn["worst event, rough ride, light"]
    assert "line:end stops ±37.5 mm" in event and "hline:37.5" in event and "hline:-37.5" in event
    assert summary["tests"][0]["metrics"]["stop_impacts"] > 0 and "band:end-stop contact" in event
    psd = drawn["PSDs, rough ride, light"]
    assert any(d.startswith("band:tolerance band") for d in psd) and "line:floor received (periodogram)" in psd
    day = drawn["daily exposure, day, light"]
    assert "text:action value 0.5 m/s²" in day and "text:limit value 1.15 m/s²" in day

    for img in browser.find_elements(By.TAG_NAME, "img"):  # as wide as the page's text, not a thumbnail
        browser.execute_script("arguments[0].scrollIntoView();", img)
        assert img.size["width"] >= 900 and browser.execute_script("return arguments[0].naturalWidth;", img) >= 1000

    missing = browser.execute_script("""
        const out = [];
        for (const table of document.querySelectorAll('table')) {
          const heads = [...table.querySelectorAll('tr:first-child th')].map(th => th.textContent);
          for (const row of table.querySelectorAll('tr')) {
            const unit = row.querySelector('td.unit');
            row.querySelectorAll('td.num').forEach(td => {
              const head = heads[td.cellIndex] || '';
              const text = td.textContent.trim();
              const hasUnit = (unit && unit.textContent.trim()) || /\\(.+\\)/.test(head)
                              || /[a-z²]\\s*$/i.test(text) || text === '-';
              if (/[0-9]/.test(td.textContent) && !hasUnit) out.push(row.textContent);
            });
          }
        }
        return out;""")
    assert missing == []
    notes = browser.find_elements(By.CSS_SELECTOR, "#notes li")
    assert any("end-stop impact" in n.text for n in notes)
    details = browser.find_element(By.TAG_NAME, "details")
    assert "parameters the FMU does not read" in details.text and not details.get_attribute("open")
    body = browser.find_element(By.TAG_NAME, "body").text
    assert "body_mass_1" not in body  # folded away: the light load is rigid

    height = browser.execute_script("return document.body.scrollHeight")
    for i, y in enumerate(range(0, height, 1600)):
        browser.set_window_size(1280, 1600)
        browser.execute_script(f"window.scrollTo(0, {y})")
        browser.save_screenshot(str(tmp_path / f"report_{i}.png"))
