"""Play the human-baseline page in a real headless Chromium, by key presses and buttons.

Needs Debian's ``chromium`` and ``chromium-driver`` (``apt-get install -y chromium
chromium-driver``) and ``pip install selenium``; skipped with that reason otherwise.
``TORCHNAV_HUMAN_SCREENSHOTS=docs`` also saves the page in the middle of an evaluation
episode as ``docs/human_baseline.png``.
"""

import pytest
from _human_util import (
    SHORT_EPISODES,
    browser,
    log_in,
    needs_browser,
    oracle_actions,
    press_stop,
    screenshot,
    serve,
    stop,
    text,
    url,
    wait_for,
)

from torchnav.eval.metrics import episode_metrics
from torchnav.eval.runner import run_episodes, traces
from torchnav.human.app import HumanBaselineApp
from torchnav.human.participants import ParticipantStore
from torchnav.human.protocol import Protocol
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import load_split

pytestmark = needs_browser
EVAL = SHORT_EPISODES[:2]


def test_practice_then_play_by_keys_to_a_stop_and_resume(tmp_path, store):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    root = tmp_path / "results"
    app = HumanBaselineApp(root, Protocol(split="val_mini", episodes=EVAL, practice_episodes=1,
                                          practice_min=1), store=store)
    server = serve(app)
    episodes = load_split("val_mini").episodes
    actions = oracle_actions(episodes[EVAL[0]], store)
    keys = {1: ["w", Keys.ARROW_UP], 2: ["a", Keys.ARROW_LEFT], 3: ["d", Keys.ARROW_RIGHT]}
    driver = browser(tmp_path / "profile")
    try:
        log_in(driver, server, " Tester-1")
        assert text(driver, "iwho") == "tester-1"  # normalised
        assert not driver.find_element(By.ID, "evaluation").is_enabled()  # practice first
        driver.find_element(By.ID, "practice").click()
        wait_for(driver, "body[data-state=playing][data-mode=practice][data-step='0']")
        press_stop(driver)
        assert "Not a success" in text(driver, "feedback")  # the outcome, in practice
        driver.find_element(By.ID, "toeval").click()
        wait_for(driver, "body[data-state=playing][data-mode=evaluation][data-step='0']")
        assert text(driver, "goal") == episodes[EVAL[0]].object_category
        img = driver.find_element(By.ID, "rgb")
        assert driver.execute_script("return arguments[0].naturalWidth", img) == 160
        assert driver.execute_script("return arguments[0].naturalHeight", img) == 120
        assert img.size["width"] == 480  # scaled up in CSS only
        body = driver.find_element(By.TAG_NAME, "body")
        for i, a in enumerate(actions[:-1]):
            body.send_keys(keys[a][i % len(keys[a])])
            wait_for(driver, f"body[data-step='{i + 1}']")
            if i == len(actions) - 3:
                screenshot(driver, "human_baseline")
        assert actions[-1] == 0
        press_stop(driver)
        assert text(driver, "feedback") == "Episode recorded. 1 evaluation episode remains."
        # the next episode by on-screen buttons, then the browser is closed mid-episode
        body.send_keys(Keys.ENTER)
        wait_for(driver, "body[data-state=playing][data-step='0']")
        driver.find_element(By.CSS_SELECTOR, "button[data-action='1']").click()
        wait_for(driver, "body[data-step='1']")
        driver.find_element(By.CSS_SELECTOR, "button[data-action='2']").click()
        wait_for(driver, "body[data-step='2']")
    finally:
        driver.quit()

    rec = ParticipantStore(root, "evaluation", "tester-1").record(f"e{EVAL[0]}")
    env = ObjectNavEnv(num_envs=1, store=store, source=EpisodeSource(
        "val_mini", store, episodes=[episodes[EVAL[0]]], sample=False))
    agent = run_episodes(env, GeodesicOracle(env), 1, progress=False)[0]
    ref = {k: float(v[0]) for k, v in episode_metrics(traces([agent])).items()}
    print(f"\nbrowser episode e{EVAL[0]}: {rec['steps']} key presses, success "
          f"{rec['success']}, metrics {rec['metrics']}")
    assert rec["actions"] == actions and rec["success"] and rec["stopped"]
    assert rec["metrics"] == pytest.approx(ref)
    assert rec["metrics"]["spl"] > 0.5

    # a reopened browser (same profile) continues the episode in progress, at its step
    driver = browser(tmp_path / "profile")
    try:
        driver.get(url(server))
        wait_for(driver, "body[data-state=playing][data-step='2']")
        assert text(driver, "progress") == "2 / 2"
        driver.find_element(By.CSS_SELECTOR, "button[data-action='0']").click()
        wait_for(driver, "body[data-confirm='1']")
        driver.find_element(By.ID, "yes").click()
        wait_for(driver, "body[data-state=done]")
        assert text(driver, "feedback") == "Episode recorded. That was the last evaluation " \
                                          "episode."
        assert text(driver, "next") == "Finish (Enter)"
        driver.find_element(By.ID, "next").click()
        wait_for(driver, "body[data-state=finished]")
        assert "All 2 evaluation episodes are recorded" in text(driver, "feedback")
        screenshot(driver, "human_baseline_end")
    finally:
        driver.quit()
        stop(server)
    second = ParticipantStore(root, "evaluation", "tester-1").record(f"e{EVAL[1]}")
    assert second["actions"] == [1, 2, 0]
