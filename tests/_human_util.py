"""Helpers shared by the human-baseline tests (not a test module)."""

from __future__ import annotations

import json
import threading
import urllib.error
import urllib.request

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


def serve(app):
    """Start ``app`` on an ephemeral 127.0.0.1 port in a daemon thread; return the server."""
    from torchnav.human.server import make_server

    server = make_server(app, port=0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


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
