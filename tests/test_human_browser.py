"""Play the human-baseline page in a real headless Chromium, by key presses and buttons.

Needs Debian's ``chromium`` and ``chromium-driver`` (``apt-get install -y chromium
chromium-driver``) and ``pip install selenium``; skipped with that reason otherwise.
``TORCHNAV_HUMAN_SCREENSHOT=docs/human_baseline.png`` also saves a screenshot of the page
in the middle of an episode.
"""

import os
import shutil

import pytest
from _human_util import SHORT_EPISODES, oracle_actions, serve, url

from torchnav.eval.metrics import episode_metrics
from torchnav.eval.runner import run_episodes, traces
from torchnav.human.app import HumanBaselineApp
from torchnav.human.participants import ParticipantStore
from torchnav.human.protocol import Protocol
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import load_split

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
try:
    import selenium  # noqa: F401

    HAVE_SELENIUM = True
except ImportError:
    HAVE_SELENIUM = False

pytestmark = pytest.mark.skipif(
    not (CHROMIUM and DRIVER and HAVE_SELENIUM),
    reason="browser test needs Debian's chromium and chromium-driver (apt-get install -y "
           "chromium chromium-driver) and selenium (pip install selenium)")

EVAL = SHORT_EPISODES[:2]
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--disable-dev-shm-usage", "--window-size=1040,860")


def browser(profile):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in (*FLAGS, f"--user-data-dir={profile}"):
        opts.add_argument(flag)
    return webdriver.Chrome(options=opts, service=Service(executable_path=DRIVER))


def wait_for(driver, css, timeout=30):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout).until(
        ec.presence_of_element_located((By.CSS_SELECTOR, css)))


def test_play_by_keys_to_a_stop_and_resume(tmp_path, store):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    root = tmp_path / "results"
    app = HumanBaselineApp(root, Protocol(split="val_mini", episodes=EVAL, practice_episodes=1),
                           store=store)
    server = serve(app)
    episodes = load_split("val_mini").episodes
    actions = oracle_actions(episodes[EVAL[0]], store)
    keys = {0: [Keys.SPACE], 1: ["w", Keys.ARROW_UP], 2: ["a", Keys.ARROW_LEFT],
            3: ["d", Keys.ARROW_RIGHT]}
    driver = browser(tmp_path / "profile")
    try:
        driver.get(url(server))
        driver.find_element(By.ID, "pid").send_keys("tester-1")
        driver.find_element(By.CSS_SELECTOR, "#mode option[value=evaluation]").click()
        driver.find_element(By.ID, "start").click()
        wait_for(driver, "body[data-state=playing][data-step='0']")
        assert driver.find_element(By.ID, "goal").text == episodes[EVAL[0]].object_category
        img = driver.find_element(By.ID, "rgb")
        assert driver.execute_script("return arguments[0].naturalWidth", img) == 160
        assert driver.execute_script("return arguments[0].naturalHeight", img) == 120
        assert img.size["width"] == 480  # scaled up in CSS only
        body = driver.find_element(By.TAG_NAME, "body")
        for i, a in enumerate(actions):
            body.send_keys(keys[a][i % len(keys[a])])
            wait_for(driver, f"body[data-step='{i + 1}']")
            shot = os.environ.get("TORCHNAV_HUMAN_SCREENSHOT")
            if shot and i == len(actions) - 2:
                driver.save_screenshot(shot)
        wait_for(driver, "body[data-state=done]")
        assert "finished" in driver.find_element(By.ID, "msg").text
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
        assert driver.find_element(By.ID, "progress").text == "2 / 2"
        driver.find_element(By.CSS_SELECTOR, "button[data-action='0']").click()
        wait_for(driver, "body[data-state=done]")
        driver.find_element(By.ID, "next").click()
        wait_for(driver, "body[data-state=finished]")
        assert "All 2 evaluation episodes are done" in driver.find_element(By.ID, "msg").text
    finally:
        driver.quit()
        server.shutdown()
        server.server_close()
    second = ParticipantStore(root, "evaluation", "tester-1").record(f"e{EVAL[1]}")
    assert second["actions"] == [1, 2, 0]
