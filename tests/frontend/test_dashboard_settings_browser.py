"""The settings tab in Debian's Chromium: language (every string of the page in 中文), units,
the 3D view and the live plot's window, each remembered across a reload; and a robot's
refusal told in the page's language from its ``reason_code``, the robot's words beside it.
"""

from __future__ import annotations

import re

import pytest
from playwright.sync_api import expect

from tests.utils.dashboard_page import dashboard_page
from tests.utils.page_language import PAGE_TEXT, english_fragments

pytestmark = pytest.mark.browser

CARD = "article.robot-card[data-robot='sim-1']"


def field(page, name: str):
    return page.locator(f"{CARD} [data-field='{name}']")


def choose(page, name: str, value: str) -> None:
    page.click("button[data-tab=settings]")
    page.select_option(f"#settings select[name={name}]", value)


def test_in_chinese_no_string_of_the_english_catalogue_is_left_on_the_page(page, backend):
    english = english_fragments()
    shown = page.evaluate(PAGE_TEXT)
    assert [f for f in english if f in shown], "the English page shows its catalogue"
    choose(page, "language", "zh")
    expect(page.locator("html")).to_have_attribute("lang", "zh-CN")
    expect(page.locator("button[data-tab=settings]")).to_have_text("设置")
    page.click("button[data-tab=live]")
    page.click("button[data-command=pause]")  # a refusal: no session (a line under Commands)
    expect(page.locator("#command-acks .ack")).to_have_count(1)
    for tab in ("live", "archive", "condition", "defects", "alarms", "audit", "settings"):
        page.click(f"button[data-tab={tab}]")
        if tab == "archive":
            expect(page.locator("#archive-sessions table")).to_be_visible()
        # The signed-in person's name ("test-operator") is theirs, not the catalogue's.
        shown = page.evaluate(PAGE_TEXT).replace(backend.accounts["operator"].name, "")
        left = sorted(f for f in english if f in shown)
        assert left == [], f"untranslated on the {tab} tab: {left}"


def test_the_language_is_remembered_and_switches_back(page):
    choose(page, "language", "zh")
    expect(field(page, "mode")).to_have_text("空闲")
    page.reload()
    expect(page.locator("button[data-tab=live]")).to_have_text("实时")
    expect(page.locator("#settings select[name=language]")).to_have_value("zh")
    expect(page.locator("#commands button[data-command=start_session]")).to_have_text("开始会话")
    choose(page, "language", "en")
    expect(page.locator("#commands button[data-command=start_session]")).to_have_text(
        "Start session"
    )
    expect(field(page, "mode")).to_have_text("idle")


def test_a_refusal_is_told_in_the_pages_language_from_its_code_beside_the_robots_words(page):
    page.click("button[data-command=resume]")
    ack = page.locator("#command-acks .ack").first
    expect(ack).to_have_attribute("data-reason-code", "no_session")
    # In English the translation is the robot's own sentence: said once.
    expect(ack).to_have_text("sim-1 resume: refused — no session is active")
    choose(page, "language", "zh")
    expect(ack).to_have_text(re.compile(r"^sim-1 继续：被拒绝——没有进行中的会话"))
    expect(ack.locator(".robot-reason")).to_have_text(" · 机器人原文：no session is active")


def test_units_3d_view_and_plot_window_apply_at_once_and_are_remembered(page):
    expect(field(page, "speed")).to_have_text(re.compile(r" m/s$"))
    expect(field(page, "chainage")).to_have_text(re.compile(r"K\d+\+\d{3}\.\d$"))
    choose(page, "speed_unit", "kmh")
    choose(page, "chainage", "metres")
    choose(page, "scene3d", "off")
    choose(page, "plot_window_s", "600")
    page.click("button[data-tab=live]")
    expect(field(page, "speed")).to_have_text(re.compile(r"^-?\d+\.\d / -?\d+\.\d km/h$"))
    expect(field(page, "chainage")).to_have_text(re.compile(r"^-?\d+\.\d m$"))
    expect(page.locator("#scene-toggle")).to_have_text("Show 3D view")
    expect(page.locator("#viser-frame")).to_have_count(0)
    expect(page.locator("#plot")).to_have_attribute("data-window-s", "600")
    page.reload()
    expect(field(page, "speed")).to_have_text(re.compile(r" km/h$"))
    expect(page.locator("#plot")).to_have_attribute("data-window-s", "600")
    expect(page.locator("#viser-frame")).to_have_count(0)
    for name, value in [("speed_unit", "kmh"), ("chainage", "metres"), ("scene3d", "off")]:
        expect(page.locator(f"#settings select[name={name}]")).to_have_value(value)
    # The 3D view's own button and the settings are one switch.
    page.click("#scene-toggle")
    expect(page.locator("#settings select[name=scene3d]")).to_have_value("on")


def plot(page, name: str) -> str:
    return page.locator("#plot").get_attribute(f"data-{name}")


def touch(page, kind: str, xs: list[float], y: float) -> None:
    """A touch event on the plot with one finger per x (Chromium builds real Touch objects)."""
    page.evaluate(
        """([kind, xs, y]) => {
          const target = document.querySelector('#plot .live-plot-chart .u-over');
          const touches = xs.map((x, i) =>
            new Touch({ identifier: i, target, clientX: x, clientY: y }));
          target.dispatchEvent(new TouchEvent(kind, { touches, changedTouches: touches,
            bubbles: true, cancelable: true }));
        }""",
        [kind, xs, y],
    )


def test_the_live_plot_window_zooms_and_scrolls_with_mouse_and_touch_then_follows_again(page):
    expect(page.locator("#plot")).to_have_attribute("data-window-s", "120")
    expect(page.locator("#plot")).to_have_attribute("data-follow", "true")
    expect(page.locator("#plot .mode-legend .mode-key")).to_have_count(8)
    choose(page, "plot_window_s", "60")
    page.click("button[data-tab=live]")
    expect(page.locator("#plot")).to_have_attribute("data-window-s", "60")
    over = page.locator("#plot .live-plot-chart .u-over")
    box = over.bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    # Wheel up zooms in around the pointer and stops following.
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -300)
    expect(page.locator("#plot")).to_have_attribute("data-follow", "false")
    assert int(plot(page, "window-s")) < 60
    expect(page.locator("#plot-live")).to_be_visible()
    # Shift+wheel scrolls back in time, the span kept.
    span, start = int(plot(page, "window-s")), float(plot(page, "from"))
    page.keyboard.down("Shift")
    page.mouse.wheel(0, -250)
    page.keyboard.up("Shift")
    assert float(plot(page, "from")) < start - 1
    assert abs(int(plot(page, "window-s")) - span) <= 1
    # A span dragged with the mouse is zoomed to.
    page.mouse.move(box["x"] + box["width"] * 0.25, cy)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.5, cy, steps=5)
    page.mouse.up()
    assert int(plot(page, "window-s")) <= span // 4 + 2
    # One finger drags the plot back in time; two fingers pinch to zoom out.
    start, span = float(plot(page, "from")), int(plot(page, "window-s"))
    touch(page, "touchstart", [cx], cy)
    touch(page, "touchmove", [cx + box["width"] / 4], cy)
    touch(page, "touchend", [], cy)
    assert float(plot(page, "from")) < start
    touch(page, "touchstart", [cx - 100, cx + 100], cy)
    touch(page, "touchmove", [cx - 25, cx + 25], cy)
    touch(page, "touchend", [], cy)
    assert int(plot(page, "window-s")) >= 3 * span
    page.click("#plot-live")
    expect(page.locator("#plot")).to_have_attribute("data-follow", "true")
    expect(page.locator("#plot")).to_have_attribute("data-window-s", "60")


def test_a_whole_session_window_reaches_back_into_the_archived_track(browser, backend, page):
    page.click("button[data-command=start_session]")
    expect(page.locator("#command-acks .ack").first).to_have_attribute("data-ack", "accepted")
    expect(field(page, "mode")).not_to_have_text("idle")
    page.wait_for_timeout(4000)  # the archive keeps 1 Hz of the session before the next page
    with dashboard_page(browser, backend) as later:
        expect(later.locator(CARD)).to_be_visible(timeout=15_000)
        choose(later, "plot_window_s", "0")
        later.click("button[data-tab=live]")
        expect(later.locator("#plot")).not_to_have_attribute("data-archived", "0", timeout=30_000)
        assert int(later.locator("#plot").get_attribute("data-window-s")) >= 60
    page.click("button[data-command=stop]")
    expect(page.locator("#command-acks .ack").first).to_have_attribute("data-ack", "accepted")
