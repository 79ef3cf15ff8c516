"""Browser tests of the dashboard's actions: Play on the overview, SVG and PDF export from the page
(the downloaded files checked), and a race started from the set-up page run to its recording."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.keys import Keys

from .conftest import GUI

pytestmark = GUI


def _pick(duo, name):
    duo.wait_for_contains_text("#races-tablebox", name, timeout=20)
    for r in duo.find_elements("#races-tablebox tbody tr"):
        if name in r.text:
            r.find_element("css selector", "input[type=checkbox]").click()
            time.sleep(0.3)
            return
    raise AssertionError(f"no race {name} listed")


def _download(duo, suffix, timeout=60):
    d = Path(duo.download_path)
    t0 = time.time()
    while time.time() - t0 < timeout:
        done = [p for p in d.glob(f"*{suffix}") if p.stat().st_size > 0]
        if done and not list(d.glob("*.crdownload")):
            return done[0]
        time.sleep(0.3)
    raise AssertionError(f"no {suffix} file downloaded to {d}: {sorted(os.listdir(d))}")


def test_play_advances_the_time_and_pauses(duo):
    _pick(duo, "tc1-short")
    duo.find_element("#tab-overview").click()
    duo.wait_for_element("#page-overview", timeout=10)
    duo.wait_for_element("#course-box .js-plotly-plot .scatterlayer", timeout=15)
    before = duo.find_element("#overview-time-label").text
    duo.find_element("#overview-play").click()
    duo.wait_for_text_to_equal("#overview-play", "Pause", timeout=10)
    t0 = time.time()
    while duo.find_element("#overview-time-label").text == before and time.time() - t0 < 15:
        time.sleep(0.2)
    moved = duo.find_element("#overview-time-label").text
    assert moved != before and moved.startswith("t = ")
    duo.find_element("#overview-play").click()
    duo.wait_for_text_to_equal("#overview-play", "Play", timeout=10)
    time.sleep(1.0)
    held = duo.find_element("#overview-time-label").text
    time.sleep(1.5)
    assert duo.find_element("#overview-time-label").text == held          # paused: the timer is off


@pytest.mark.parametrize("fmt, magic", [("svg", b"<svg"), ("pdf", b"%PDF")])
def test_export_svg_and_pdf_from_the_page(duo, fmt, magic):
    _pick(duo, "tc1-short")
    duo.find_element("#tab-leadlev").click()
    duo.wait_for_contains_text("#leadlev-box", "Lead A on B", timeout=20)
    for label in duo.find_elements("#export-fmt label"):
        if label.text.strip() == fmt:
            label.click()
    duo.find_element("#export-fig-btn").click()
    duo.wait_for_contains_text("#export-msg", f".{fmt}", timeout=90)
    f = _download(duo, f".{fmt}")
    head = f.read_bytes()[:400]
    assert magic in head, head[:80]
    assert f.stat().st_size > 2000


def test_start_race_runs_it_to_a_recording(duo, tmp_path):
    out = tmp_path / "runs"
    duo.find_element("#tab-setup").click()
    duo.wait_for_element("#setup-stage-5", timeout=15)
    t0 = time.time()                   # the page fills in its defaults first: type over them after
    while not duo.find_element("#setup-out").get_attribute("value") and time.time() - t0 < 15:
        time.sleep(0.2)
    time.sleep(0.5)
    for sel, value in (("#setup-dir", str(tmp_path / "scen")), ("#setup-out", str(out)), ("#setup-name", "gui_race")):
        el = duo.find_element(sel)
        el.send_keys(Keys.CONTROL, "a")    # (a React input ignores Selenium's clear())
        el.send_keys(Keys.DELETE)
        el.send_keys(value)
    duo.find_element("#setup-run").click()
    duo.wait_for_contains_text("#setup-msg", "started the race", timeout=20)
    duo.wait_for_contains_text("#setup-status", ": finished", timeout=240)   # the process exited 0
    status = duo.find_element("#setup-status").text
    assert "gui_race" in status and "failed" not in status and str(out) in status
    races = [p for p in out.iterdir() if p.is_dir()]
    assert races and (races[0] / "states.parquet").exists() and list(out.glob("*.rrd"))
