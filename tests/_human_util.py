"""Helpers shared by the human-baseline tests (not a test module)."""

from __future__ import annotations

import json
import shutil
import threading
import urllib.error
import urllib.request

import pytest
import torch

from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import Episode

# val_mini episodes with short geodesic distances (1.7-2.6 m): quick to play
SHORT_EPISODES = (25, 42, 3, 33)


def oracle_actions(episode: Episode, store, max_steps: int = 500) -> list[int]:
    """The geodesic oracle's actions on one episode (it ends with stop)."""
    env = ObjectNavEnv(num_envs=1, max_steps=max_steps, store=store,
                       source=EpisodeSource("val_mini", store, episodes=[episode], sample=False))
    oracle = GeodesicOracle(env)
    td = env.reset()
    actions = []
    while True:
        td = oracle(td)
        actions.append(int(td["action"][0]))
        td = env.step(td)["next"]
        if bool(td["done"][0]):
            return actions


def forwards_to_first_collision(episode: Episode, store, limit: int = 200) -> int:
    """How many forward moves from the start until the first blocked one (1-based)."""
    from torchnav.human.game import HumanEpisode
    from torchnav.sim.env import FORWARD

    game = HumanEpisode(episode, 0, "e0", store, split="val_mini")
    for k in range(1, limit + 1):
        game.step(FORWARD)
        if game.collided[-1]:
            return k
    raise AssertionError(f"no collision in {limit} forward moves")


def serve(app, **kw):
    """Start ``app`` on an ephemeral 127.0.0.1 port in a daemon thread; return the server."""
    from torchnav.human.server import make_server

    server = make_server(app, port=0, **kw)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def stop(server) -> None:
    server.shutdown()
    server.server_close()


# ---------------------------------------------------------------- real Chromium
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
try:
    import selenium  # noqa: F401

    HAVE_SELENIUM = True
except ImportError:
    HAVE_SELENIUM = False

needs_browser = pytest.mark.skipif(
    not (CHROMIUM and DRIVER and HAVE_SELENIUM),
    reason="browser test needs Debian's chromium and chromium-driver (apt-get install -y "
           "chromium chromium-driver) and selenium (pip install selenium)")
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--disable-dev-shm-usage", "--hide-scrollbars")


def browser(profile, size=(1100, 900)):
    """A headless Chromium with its own profile folder, at window ``size``."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in (*FLAGS, f"--window-size={size[0]},{size[1]}", f"--user-data-dir={profile}"):
        opts.add_argument(flag)
    return webdriver.Chrome(options=opts, service=Service(executable_path=DRIVER))


def wait_for(driver, css, timeout=30):
    """The element matching ``css``, once there (fails after ``timeout`` seconds)."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as ec
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout).until(
        ec.presence_of_element_located((By.CSS_SELECTOR, css)))


def text(driver, element_id: str) -> str:
    from selenium.webdriver.common.by import By

    return driver.find_element(By.ID, element_id).text


def log_in(driver, server, pid: str) -> None:
    """Open the page, enter ``pid`` and wait for the instructions."""
    from selenium.webdriver.common.by import By

    driver.get(url(server))
    driver.find_element(By.ID, "pid").send_keys(pid)
    driver.find_element(By.ID, "start").click()
    wait_for(driver, "body[data-state=instructions]")


def press_stop(driver) -> None:
    """Space, the confirmation, Space again: the episode ends."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    body = driver.find_element(By.TAG_NAME, "body")
    body.send_keys(Keys.SPACE)
    wait_for(driver, "body[data-confirm='1']")
    body.send_keys(Keys.SPACE)
    wait_for(driver, "body[data-state=done]")


def screenshot(driver, name: str, scale: float = 0.6) -> None:
    """With ``TORCHNAV_HUMAN_SCREENSHOTS=DIR``: save the page, downscaled, as DIR/name.png."""
    import os

    import cv2
    import numpy as np

    folder = os.environ.get("TORCHNAV_HUMAN_SCREENSHOTS")
    if not folder:
        return
    png = np.frombuffer(driver.get_screenshot_as_png(), np.uint8)
    img = cv2.imdecode(png, cv2.IMREAD_COLOR)
    bottom = driver.execute_script("return Math.max(...[...document.body.children].filter("
                                   "e => !e.hidden).map(e => e.getBoundingClientRect().bottom))")
    img = img[: min(img.shape[0], int(bottom) + 16)]  # the page, not the empty window below
    img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    cv2.imwrite(os.path.join(folder, f"{name}.png"), img, [cv2.IMWRITE_PNG_COMPRESSION, 9])


def url(server, path: str = "/") -> str:
    host, port = server.server_address[:2]
    return f"http://{host}:{port}{path}"


def post(server, path: str, body, raw: bytes | None = None,
         headers: dict | None = None) -> tuple[int, dict]:
    """POST JSON (or raw bytes); return (status, decoded JSON answer)."""
    data = raw if raw is not None else json.dumps(body).encode()
    req = urllib.request.Request(url(server, path), data=data, method="POST",
                                 headers={"Content-Type": "application/json",
                                          **(headers or {})})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"{}")


torch.set_num_threads(1)
