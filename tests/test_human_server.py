"""The human-baseline server over plain HTTP: protocol rules, validation, records, scores."""

import base64
import http.client
import json

import cv2
import numpy as np
import pytest
import torch
from _human_util import SHORT_EPISODES, oracle_actions, post, serve, url

from torchnav.eval.metrics import episode_metrics
from torchnav.eval.runner import run_episodes, traces
from torchnav.human.app import HumanBaselineApp
from torchnav.human.participants import ParticipantStore
from torchnav.human.protocol import Protocol
from torchnav.human.scoring import participant_table, score_records, write_tables
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import load_split

EVAL = SHORT_EPISODES[:3]


@pytest.fixture(scope="module")
def study(tmp_path_factory, store):
    root = tmp_path_factory.mktemp("human") / "results"
    app = HumanBaselineApp(root, Protocol(split="val_mini", episodes=EVAL,
                                          practice_episodes=1, practice_min=0), store=store)
    server = serve(app)
    yield app, server, root
    server.shutdown()
    server.server_close()


def who(pid, mode="evaluation", **kw):
    return {"participant": pid, "mode": mode, **kw}


def play(server, pid, actions, mode="evaluation"):
    status, s = post(server, "/api/episode", who(pid, mode))
    assert status == 200, s
    for a in actions:
        status, s = post(server, "/api/step", who(pid, mode, episode=s["episode"],
                                                   step=s["step"], action=a))
        assert status == 200, s
    return s


def alive(server):
    with __import__("urllib.request").request.urlopen(url(server), timeout=10) as r:
        assert r.status == 200 and b"/api/step" in r.read()


def test_page_and_first_observation(study):
    app, server, _ = study
    alive(server)
    status, s = post(server, "/api/episode", who("obs"))
    assert status == 200
    assert (s["episode"], s["step"], s["max_steps"], s["progress"]) == (f"e{EVAL[0]}", 0, 500,
                                                                         [0, 3])
    assert s["goal"] == load_split("val_mini").episodes[EVAL[0]].object_category
    rgb = cv2.imdecode(np.frombuffer(base64.b64decode(s["rgb"].split(",")[1]), np.uint8),
                       cv2.IMREAD_UNCHANGED)
    depth = cv2.imdecode(np.frombuffer(base64.b64decode(s["depth"].split(",")[1]), np.uint8),
                         cv2.IMREAD_UNCHANGED)
    assert rgb.shape == (120, 160, 3) and depth.shape == (120, 160)
    # nothing privileged is sent: no pose, distance or map
    assert not {"pose", "distance", "distance_to_goal", "map"} & set(s)


def test_oracle_played_over_http_scores_like_the_agent_runner(study, store):
    app, server, root = study
    ep = load_split("val_mini").episodes[EVAL[0]]
    actions = oracle_actions(ep, store)
    s = play(server, "oracle", actions)
    assert s["done"] and s["step"] == len(actions) and "result" not in s  # evaluation: no score
    rec = ParticipantStore(root, "evaluation", "oracle").record(f"e{EVAL[0]}")
    assert rec["actions"] == actions and rec["success"] and rec["stopped"]
    assert rec["metrics"]["success"] == 1.0
    # the agents' runner on the same episode gives the same trajectory and metrics
    env = ObjectNavEnv(num_envs=1, store=store,
                       source=EpisodeSource("val_mini", store, episodes=[ep], sample=False))
    agent = run_episodes(env, GeodesicOracle(env), 1, progress=False)[0]
    assert torch.allclose(agent.distance, torch.tensor(rec["distance"]))
    ref = {k: float(v[0]) for k, v in episode_metrics(traces([agent])).items()}
    assert rec["metrics"] == pytest.approx(ref)
    assert score_records([rec])["SPL"] == pytest.approx(ref["spl"])


def test_once_per_participant_and_in_order(study):
    app, server, _ = study
    s = play(server, "ann", [2, 2, 0])
    first = s["episode"]
    assert s["done"] and first == f"e{EVAL[0]}"
    status, err = post(server, "/api/episode", who("ann", episode=first))
    assert status == 409 and "already played" in err["error"]
    status, err = post(server, "/api/step", who("ann", episode=first, step=3, action=1))
    assert status == 409
    status, s = post(server, "/api/episode", who("ann"))
    assert status == 200 and s["episode"] == f"e{EVAL[1]}" and s["progress"] == [1, 3]
    status, err = post(server, "/api/episode", who("ann", episode=f"e{EVAL[2]}"))
    assert status == 409 and "in progress" in err["error"]
    # a stale or repeated step (second tab, retried request) is refused, not applied twice
    status, s = post(server, "/api/step", who("ann", episode=s["episode"], step=0, action=2))
    assert status == 200 and s["step"] == 1
    status, err = post(server, "/api/step", who("ann", episode=s["episode"], step=0, action=2))
    assert status == 409 and "stale" in err["error"]


@pytest.mark.parametrize("episode", ["e999", "e0", "p0", "x1", "../e1", "", "e" + "1" * 60])
def test_unknown_episodes_are_404(study, episode):
    _, server, _ = study
    for path, extra in (("/api/episode", {}), ("/api/step", {"step": 0, "action": 1})):
        status, err = post(server, path, who("bob", episode=episode, **extra))
        assert status == 404, (path, episode, err)
    alive(server)


@pytest.mark.parametrize("body", [
    {"participant": "bob", "mode": "evaluation", "episode": f"e{EVAL[0]}", "step": 0,
     "action": 4},
    {"participant": "bob", "mode": "evaluation", "episode": f"e{EVAL[0]}", "step": 0,
     "action": "1"},
    {"participant": "bob", "mode": "evaluation", "episode": f"e{EVAL[0]}", "step": 0,
     "action": True},
    {"participant": "bob", "mode": "evaluation", "episode": f"e{EVAL[0]}", "step": 0.0,
     "action": 1},
    {"participant": "bob", "mode": "evaluation", "episode": 7, "step": 0, "action": 1},
    {"participant": "bob", "mode": "admin", "episode": f"e{EVAL[0]}", "step": 0, "action": 1},
    {"participant": "bob", "episode": f"e{EVAL[0]}", "step": 0, "action": 1},
])
def test_bad_fields_are_400(study, body):
    _, server, _ = study
    status, err = post(server, "/api/step", body)
    assert status == 400 and "error" in err
    alive(server)


@pytest.mark.parametrize("raw", [b"{", b"not json", b"[1, 2]", b'"text"', b"\xff\xfe",
                                 b"[" * 5000, b"null", b""])
def test_malformed_json_is_400(study, raw):
    _, server, _ = study
    status, err = post(server, "/api/episode", None, raw=raw[:4096])
    assert status == 400, raw
    alive(server)


def raw_request(server, method, path, body=b"", headers=()):
    host, port = server.server_address[:2]
    conn = http.client.HTTPConnection(host, port, timeout=10)
    conn.putrequest(method, path)
    for k, v in headers:
        conn.putheader(k, v)
    conn.endheaders()
    if body:
        conn.send(body)
    r = conn.getresponse()
    out = r.status, r.read()
    conn.close()
    return out


def test_transport_errors_are_4xx(study):
    _, server, _ = study
    big = json.dumps(who("bob", pad="x" * 100_000)).encode()
    assert post(server, "/api/episode", None, raw=big)[0] == 413
    # a huge announced length is refused before reading
    status, _ = raw_request(server, "POST", "/api/episode", b"{}",
                            [("Content-Type", "application/json"),
                             ("Content-Length", str(10**12))])
    assert status == 413
    assert raw_request(server, "POST", "/api/episode", b"",
                       [("Content-Type", "application/json")])[0] == 411
    assert raw_request(server, "POST", "/api/episode", b"{}",
                       [("Content-Length", "abc")])[0] == 400
    assert post(server, "/api/episode", who("bob"), headers={"Content-Type": "text/plain"}
                )[0] == 415
    assert post(server, "/api/nothing", who("bob"))[0] == 404
    assert raw_request(server, "GET", "/etc/passwd")[0] == 404
    assert raw_request(server, "GET", "/../../etc/passwd")[0] == 404
    for method in ("PUT", "DELETE", "PATCH"):
        assert raw_request(server, method, "/api/step", b"{}",
                           [("Content-Length", "2")])[0] == 405
    status, _ = raw_request(server, "GARBAGE", "/")
    assert 400 <= status < 500
    alive(server)


@pytest.mark.parametrize("pid", ["../evil", "..", ".", "/tmp/evil", "a/b", "a\\b", "", " ",
                                 ".hidden", "x" * 65, "a\x00b", "ünï", "~root", 5, None,
                                 ["a"], "a b"])
def test_participant_ids_are_sanitised(study, pid):
    _, server, root = study
    outside = sorted(p.name for p in root.parent.iterdir())
    status, err = post(server, "/api/episode", {"participant": pid, "mode": "evaluation"})
    assert status == 400 and "participant id" in err["error"]
    assert sorted(p.name for p in root.parent.iterdir()) == outside
    alive(server)


def test_resume_after_closed_browser_and_restart(study, store):
    app, server, root = study
    s = play(server, "carl", [1, 2, 1])
    assert s["step"] == 3 and not s["done"]
    # a closed browser asks again: the same episode at the same step
    status, again = post(server, "/api/episode", who("carl"))
    assert (again["episode"], again["step"], again["rgb"]) == (s["episode"], 3, s["rgb"])
    # a restarted server rebuilds the episode from the stored actions
    app2 = HumanBaselineApp(root, app.protocol, store=store)
    again = app2.episode(who("carl"))
    assert (again["episode"], again["step"], again["rgb"]) == (s["episode"], 3, s["rgb"])
    done = app2.step(who("carl", episode=s["episode"], step=3, action=0))
    assert done["done"]
    nxt = app2.episode(who("carl"))
    assert nxt["episode"] == f"e{EVAL[1]}" and nxt["step"] == 0


def test_practice_mode_and_tables(study):
    app, server, root = study
    s = play(server, "dora", [1, 0], mode="practice")
    assert s["done"] and s["episode"] == "p0" and set(s["result"]) == {"success", "spl", "dts",
                                                                       "steps", "collisions"}
    rec = ParticipantStore(root, "practice", "dora").record("p0")
    assert rec["split"] == "train" and rec["scene_id"] in EpisodeSource("train").scenes
    status, s = post(server, "/api/episode", who("dora", "practice"))
    assert status == 200 and s["finished"]  # one practice episode in this protocol
    for pid in ("eve", "fay"):
        for _ in EVAL:
            play(server, pid, [2, 0])
    table, rows = participant_table(root)
    names = [r["name"] for r in rows]
    assert {"eve", "fay"} <= set(names) and names[-1].startswith("mean over participants who")
    assert "| run | episodes | SR | SPL | DTS | D-SR | D-SPL | D-DTS |" in table
    eve = next(r for r in rows if r["name"] == "eve")
    assert eve["episodes"] == 3 and eve["SR"] == 0.0
    recs = ParticipantStore(root, "evaluation", "eve").records()
    assert eve["DTS"] == pytest.approx(np.mean([r["distance"][-1] for r in recs]))
    text = write_tables(root)
    assert (root / "evaluation_summary.md").exists() and "dora" in text


def test_concurrent_duplicate_steps_apply_once(study):
    from concurrent.futures import ThreadPoolExecutor

    _, server, _ = study
    status, s = post(server, "/api/episode", who("gil"))
    body = who("gil", episode=s["episode"], step=0, action=2)
    with ThreadPoolExecutor(6) as pool:
        statuses = sorted(st for st, _ in pool.map(lambda _: post(server, "/api/step", body),
                                                    range(6)))
    assert statuses == [200] + [409] * 5
    assert post(server, "/api/episode", who("gil"))[1]["step"] == 1


def test_a_bug_in_a_handler_is_500_and_the_server_survives(study, monkeypatch):
    app, server, _ = study

    def broken(body):
        raise RuntimeError("boom")

    monkeypatch.setattr(app, "step", broken)
    status, err = post(server, "/api/step", who("hal", episode="e1", step=0, action=1))
    assert status == 500 and "boom" not in err["error"]
    monkeypatch.undo()
    alive(server)
    assert post(server, "/api/episode", who("hal"))[0] == 200
