"""The participant's page in a real headless Chromium: collision feedback, every key press
one action, stop confirmation, the unregistered id, the layout, an unreachable server.

Skipped without Debian's ``chromium``, ``chromium-driver`` and selenium (see
``tests/test_human_browser.py``). ``TORCHNAV_HUMAN_SCREENSHOTS=docs`` saves the
screenshots of docs/human_baseline.md.
"""

import threading
import time

import pytest
from _human_util import (
    SHORT_EPISODES,
    browser,
    forwards_to_first_collision,
    log_in,
    needs_browser,
    press_stop,
    screenshot,
    serve,
    stop,
    text,
    wait_for,
)

from torchnav.human.app import HumanBaselineApp
from torchnav.human.page import QUEUE_MAX
from torchnav.human.participants import ParticipantStore
from torchnav.human.protocol import Protocol
from torchnav.human.server import make_server
from torchnav.sim.episodes import load_split

pytestmark = needs_browser
EVAL = SHORT_EPISODES[:2]


@pytest.fixture()
def page(tmp_path, store):
    """A study without practice minimum, a browser logged in and playing evaluation e25."""
    app = HumanBaselineApp(tmp_path / "results", Protocol(
        split="val_mini", episodes=EVAL, practice_episodes=1, practice_min=0), store=store)
    server = serve(app, idle_timeout=0.5)  # short: a stopped server's connections close soon
    driver = browser(tmp_path / "profile")
    try:
        log_in(driver, server, "p1")
        driver.find_element("id", "evaluation").click()
        wait_for(driver, "body[data-state=playing][data-step='0']")
        yield driver, server, app
    finally:
        driver.quit()
        stop(server)


def body(driver):
    return driver.find_element("tag name", "body")


def active_actions(app, pid="p1"):
    return ParticipantStore(app.root, "evaluation", pid).active()["actions"]


def test_a_blocked_move_is_shown(page, store):
    driver, server, app = page
    k = forwards_to_first_collision(load_split("val_mini").episodes[EVAL[0]], store)
    for i in range(k - 1):
        body(driver).send_keys("w")
        wait_for(driver, f"body[data-step='{i + 1}']")
        assert "blocked" not in driver.find_element("id", "rgbpane").get_attribute("class")
    body(driver).send_keys("w")
    wait_for(driver, f"body[data-step='{k}'][data-collisions='1']")
    assert "blocked" in driver.find_element("id", "rgbpane").get_attribute("class")
    assert text(driver, "feedback") == "Blocked: the robot bumped into something."
    assert text(driver, "bumps") == "1"
    screenshot(driver, "human_baseline_collision")
    body(driver).send_keys("a")  # the next move clears the message, the count stays
    wait_for(driver, f"body[data-step='{k + 1}']")
    assert text(driver, "feedback") == "" and text(driver, "bumps") == "1"
    rec = app._games[("evaluation", "p1")]
    assert rec.collided == [False] * (k - 1) + [True, False]


def test_every_key_press_is_one_action_in_order(page):
    driver, server, app = page
    # record the longest queue the page shows while the burst is on its way
    driver.execute_script("""window.maxQueue = 0; new MutationObserver(() => {
        window.maxQueue = Math.max(window.maxQueue, Number(document.body.dataset.queue));
      }).observe(document.body, {attributes: true, attributeFilter: ['data-queue']});""")
    burst = ("adadwdad" * QUEUE_MAX)[:QUEUE_MAX]  # one send_keys call: presses ms apart
    body(driver).send_keys(burst)
    wait_for(driver, f"body[data-step='{len(burst)}'][data-queue='0']")
    actions = active_actions(app)
    peak = driver.execute_script("return window.maxQueue")
    print(f"\nburst of {len(burst)} presses: {len(actions)} actions, longest queue {peak}")
    assert actions == [{"w": 1, "a": 2, "d": 3}[c] for c in burst]
    assert peak >= 2  # presses did arrive while a step was on its way
    # held keys: the browser's auto-repeat events are not extra presses
    driver.execute_script("""for (let i = 0; i < 9; i++) document.dispatchEvent(
        new KeyboardEvent('keydown', {key: 'a', repeat: true, bubbles: true}));""")
    body(driver).send_keys("d")
    wait_for(driver, f"body[data-step='{len(burst) + 1}'][data-queue='0']")
    assert active_actions(app)[len(burst):] == [3]
    # a burst longer than the queue: what is not taken is counted and shown, never lost
    before = len(active_actions(app))
    presses = 3 * QUEUE_MAX
    body(driver).send_keys("ad" * (presses // 2))
    wait_for(driver, "body[data-queue='0']")
    done = len(active_actions(app)) - before
    refused = int(driver.execute_script("return document.body.dataset.refused"))
    print(f"burst of {presses} presses: {done} actions + {refused} refused (shown)")
    assert done + refused == presses and done >= QUEUE_MAX
    if refused:
        assert f"{refused} key press" in text(driver, "queue")
        assert "not taken" in text(driver, "queue")


def test_taps_40_ms_apart_are_all_applied(page):
    driver, server, app = page
    taps = "adad" * 5
    for key in taps:  # a fast person: 25 taps a second, faster than the server's steps
        body(driver).send_keys(key)
        time.sleep(0.04)
    wait_for(driver, f"body[data-step='{len(taps)}'][data-queue='0']")
    print(f"\n{len(taps)} taps 40 ms apart: {len(active_actions(app))} actions")
    assert active_actions(app) == [{"a": 2, "d": 3}[c] for c in taps]
    assert driver.execute_script("return document.body.dataset.refused") == "0"


def test_stop_needs_confirmation(page):
    from selenium.webdriver.common.keys import Keys

    driver, server, app = page
    body(driver).send_keys(Keys.SPACE)
    wait_for(driver, "body[data-confirm='1']")
    assert driver.find_element("id", "confirm").is_displayed()
    assert text(driver, "step") == "0" and active_actions(app) == []
    screenshot(driver, "human_baseline_stop")
    body(driver).send_keys(Keys.ESCAPE)  # cancelled
    wait_for(driver, "body[data-confirm='0'][data-state=playing]")
    body(driver).send_keys(Keys.SPACE)
    wait_for(driver, "body[data-confirm='1']")
    body(driver).send_keys("w")  # a move cancels and is applied
    wait_for(driver, "body[data-confirm='0'][data-step='1']")
    driver.find_element("css selector", "button[data-action='0']").click()
    wait_for(driver, "body[data-confirm='1']")
    driver.find_element("id", "no").click()
    wait_for(driver, "body[data-confirm='0']")
    assert active_actions(app) == [1] and document_state(driver) == "playing"
    press_stop(driver)
    rec = ParticipantStore(app.root, "evaluation", "p1").record(f"e{EVAL[0]}")
    assert rec["actions"] == [1, 0]
    assert text(driver, "feedback") == "Episode recorded. 1 evaluation episode remains."


def document_state(driver):
    return driver.execute_script("return document.body.dataset.state")


def test_an_unreachable_server_is_named_and_the_episode_continues(page, store):
    driver, server, app = page
    body(driver).send_keys("a")
    wait_for(driver, "body[data-step='1']")
    host, port = server.server_address[:2]
    stop(server)
    time.sleep(1.5)  # the browser's kept-alive connection reaches its 0.5 s idle timeout
    body(driver).send_keys("a")
    wait_for(driver, "#retry:not([hidden])")
    assert "server is unreachable" in text(driver, "msg")
    assert "Your episode is safe" in text(driver, "msg")
    assert "Failed to fetch" not in text(driver, "msg")
    again = make_server(app, host, port)  # back on the same address
    threading.Thread(target=again.serve_forever, daemon=True).start()
    try:
        driver.find_element("id", "retry").click()
        wait_for(driver, "body[data-state=playing][data-step='1']")
        assert text(driver, "msg") == ""
    finally:
        stop(again)


def test_narrow_window_shows_both_panes_and_failures_in_red(tmp_path, store):
    app = HumanBaselineApp(tmp_path / "results", Protocol(
        split="val_mini", episodes=EVAL, practice_episodes=1, practice_min=1), store=store)
    server = serve(app)
    driver = browser(tmp_path / "profile", size=(800, 800))
    try:
        log_in(driver, server, "p2")
        driver.find_element("id", "practice").click()
        wait_for(driver, "body[data-state=playing][data-mode=practice]")
        width = driver.execute_script("return document.documentElement.clientWidth")
        for pane in ("rgbpane", "depthpane"):
            rect = driver.execute_script(
                "return arguments[0].getBoundingClientRect().toJSON()",
                driver.find_element("id", pane))
            assert rect["left"] >= 0 and rect["right"] <= width, (pane, rect, width)
            assert rect["width"] > 300
        assert "0.5 m or nearer" in text(driver, "legend")
        assert "5 m or farther" in text(driver, "legend")
        body(driver).send_keys("a")
        wait_for(driver, "body[data-step='1']")
        press_stop(driver)
        feedback = driver.find_element("id", "feedback")
        assert feedback.get_attribute("class") == "bad"
        assert "Not a success" in feedback.text and "2 steps" in feedback.text
        assert "0 blocked moves" in feedback.text
        screenshot(driver, "human_baseline_practice")
    finally:
        driver.quit()
        stop(server)


def test_an_unregistered_id_cannot_open_the_evaluation(tmp_path, store):
    app = HumanBaselineApp(tmp_path / "results", Protocol(
        split="val_mini", episodes=EVAL, practice_episodes=1, practice_min=1), store=store,
        participants=["p01", "p02"])
    server = serve(app)
    driver = browser(tmp_path / "profile")
    try:
        log_in(driver, server, "P01")
        assert text(driver, "iwho") == "p01" and text(driver, "unregistered") == ""
        screenshot(driver, "human_baseline_landing")
        driver.find_element("id", "leave").click()
        wait_for(driver, "#pid")
        log_in(driver, server, "p1")  # a typo of p01
        assert "not registered" in text(driver, "unregistered")
        driver.find_element("id", "practice").click()
        wait_for(driver, "body[data-state=playing][data-mode=practice]")
        press_stop(driver)
        driver.find_element("id", "back").click()
        wait_for(driver, "body[data-state=instructions]")
        assert not driver.find_element("id", "evaluation").is_enabled()
        assert "'p1' is not registered" in text(driver, "standing")
        # the API refuses it too, whatever the page shows
        status = driver.execute_script("""return fetch('/api/episode', {method: 'POST',
            headers: {'Content-Type': 'application/json'},
            body: JSON.stringify({participant: 'p1', mode: 'evaluation'})})
            .then(r => r.status);""")
        assert status == 403
    finally:
        driver.quit()
        stop(server)
    assert not (app.root / "evaluation" / "p1").exists()
