"""Browser tests: the dashboard in real headless Chromium (dash[testing] ``dash_duo``).

Each page is opened, checked for what it shows, and screenshotted to /tmp/dash_shots/<page>.png.
"""

from __future__ import annotations

import os
import time

from .conftest import GUI, SHOTS

pytestmark = GUI


def _shot(duo, name):
    os.makedirs(SHOTS, exist_ok=True)
    time.sleep(0.4)
    duo.driver.save_screenshot(os.path.join(SHOTS, f"{name}.png"))


def _tab(duo, page):
    duo.find_element(f"#tab-{page}").click()
    duo.wait_for_element(f"#page-{page}", timeout=10)


def _wait_text(duo, selector, text, timeout=15):
    duo.wait_for_contains_text(selector, text, timeout=timeout)


def _pick_races(duo, names):
    duo.wait_for_contains_text("#races-tablebox", "tc1-short", timeout=20)
    rows = duo.find_elements("#races-tablebox tbody tr")
    for r in rows:
        if any(n in r.text for n in names):
            r.find_element("css selector", "input[type=checkbox]").click()
            time.sleep(0.3)


def test_races_overview_leadlev_export(duo):
    # Races: readable races listed, the truncated / foreign ones listed as unreadable with the reason
    _wait_text(duo, "#unreadable-tablebox", "tc1-truncated")
    _wait_text(duo, "#unreadable-tablebox", "not a readable Parquet file")
    _wait_text(duo, "#unreadable-tablebox", "not a racelab recording")
    _wait_text(duo, "#sweeps-tablebox", "sweep.parquet")
    _pick_races(duo, ["tc1-short", "tc1-human"])
    _wait_text(duo, "#header-info", "3 boats")
    _shot(duo, "races")

    # Overview: the course with three tracks, results and leg tables
    _tab(duo, "overview")
    _wait_text(duo, "#overview-title", "tc1-")
    duo.wait_for_element("#course-box .js-plotly-plot .scatterlayer", timeout=15)
    _wait_text(duo, "#results-tablebox", "racing")
    _wait_text(duo, "#crews-tablebox", "awa_ref_deg")
    _shot(duo, "overview")

    # Lead / Leverage: switch the pair A-B to A-C
    _tab(duo, "leadlev")
    _wait_text(duo, "#leadlev-box", "Lead A on B")
    duo.select_dcc_dropdown("#ll-b", value="C")
    _wait_text(duo, "#leadlev-box", "Lead A on C")
    duo.select_dcc_dropdown("#ll-ref", value="B")
    _wait_text(duo, "#fleet-box", "Lead on B")
    _shot(duo, "leadlev")

    # Export the pair figure to PNG (kaleido + Chromium), then a table to CSV
    duo.find_element("#export-fig-btn").click()
    _wait_text(duo, "#export-msg", "exported", timeout=60)
    assert ".png" in duo.find_element("#export-msg").text
    duo.find_element("#export-csv-btn").click()
    _wait_text(duo, "#export-msg", ".csv", timeout=20)
    assert duo.get_logs() in ([], None) or not [e for e in duo.get_logs() if e.get("level") == "SEVERE"]


def test_tacks_headers_decisions(duo, recordings):
    from racelab.record import read_race

    ev = read_race(recordings / "tc1-human")["events"]
    expected_human = int((ev["who"] == "human").sum())
    _pick_races(duo, ["tc1-human"])
    _wait_text(duo, "#header-info", "3 boats")

    _tab(duo, "tacks")
    _wait_text(duo, "#tacks-title", "tacks in 1 race")
    _wait_text(duo, "#traces-box", "mean")
    _wait_text(duo, "#tack-source-box", "human")
    _shot(duo, "tacks")

    _tab(duo, "headers")
    _wait_text(duo, "#hdr-title", "tack decisions")
    _wait_text(duo, "#agreement-tablebox", "awa_ref")
    _shot(duo, "headers")
    duo.driver.execute_script("document.getElementById('missed-tablebox').scrollIntoView()")
    _shot(duo, "headers_lower")

    _tab(duo, "decisions")
    _wait_text(duo, "#dec-count", "decisions shown")
    n_all = int(duo.find_element("#dec-count").text.split()[0])
    # filter: human decisions only
    for label in duo.find_elements("#dec-sources label"):
        if label.text.strip() in ("automatic", "shadow"):
            label.click()
            time.sleep(0.3)
    duo.wait_for_text_to_equal("#dec-count", f"{expected_human} decisions shown", timeout=15)
    n_human = int(duo.find_element("#dec-count").text.split()[0])
    assert 0 < n_human < n_all
    rows = [r for r in duo.find_elements("#decisions-tablebox tbody tr") if r.find_elements("css selector", "td")]
    assert rows and all("human" in r.text for r in rows)
    # click a decision in the table: the track view shows where and when
    duo.find_elements("#decisions-tablebox tbody td")[0].click()
    _wait_text(duo, "#dec-detail", "boat A: human")
    duo.wait_for_element("#dec-where-box .scatterlayer", timeout=10)
    duo.driver.execute_script("window.scrollTo(0, 420)")
    _shot(duo, "decisions")


def test_setup_and_multisim(duo, recordings):
    _tab(duo, "setup")
    duo.wait_for_element("#setup-stage-5", timeout=15)
    _wait_text(duo, "#setup-stage-1", "true wind speed")
    duo.find_element("#setup-stage-2 summary").click()  # open the crew stage
    _wait_text(duo, "#setup-form", "AWA setpoint upwind")
    # a bad value: awa_ref 80 deg is outside [10, 60]
    inp = duo.find_element('#setup-form input[id*="boats[0].crew.awa_ref_deg"]')
    inp.clear()
    inp.send_keys("80\t")
    duo.find_element("#setup-check").click()
    _wait_text(duo, "#setup-msg", "boats[0].crew.awa_ref_deg")
    assert "[10, 60] deg" in duo.find_element("#setup-msg").text
    inp.clear()
    inp.send_keys("24\t")
    duo.find_element("#setup-save").click()
    _wait_text(duo, "#setup-msg", "saved")
    msg = duo.find_element("#setup-msg").text
    assert (recordings / "scenarios" / "table1_edited.toml").exists(), msg
    _shot(duo, "setup")

    _tab(duo, "multisim")
    _wait_text(duo, "#ms-sweep", "sweep.parquet")
    duo.wait_for_element("#sweep-box .js-plotly-plot .heatmaplayer, #sweep-box .js-plotly-plot .hm", timeout=15)
    _wait_text(duo, "#sweep-tablebox", "race_time_s")
    _shot(duo, "multisim")
