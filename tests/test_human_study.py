"""The study's flow over HTTP: ids normalised, practice before evaluation, registered ids,
collisions shown and recorded, idle envs released."""

import os
import re
import signal
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from _human_util import SHORT_EPISODES, forwards_to_first_collision, post, serve, stop

from torchnav.human.app import HumanBaselineApp
from torchnav.human.participants import ParticipantStore, registered_participants
from torchnav.human.protocol import Protocol
from torchnav.sim.env import FORWARD, LEFT, STOP
from torchnav.sim.episodes import load_split

EVAL = SHORT_EPISODES[:2]


@pytest.fixture()
def study(tmp_path, store):
    root = tmp_path / "results"
    app = HumanBaselineApp(root, Protocol(split="val_mini", episodes=EVAL, practice_episodes=2,
                                          practice_min=1), store=store,
                           participants=["Ann", "bob "])
    server = serve(app)
    yield app, server, root
    stop(server)


def step(server, pid, s, action, mode):
    status, out = post(server, "/api/step", {"participant": pid, "mode": mode,
                                             "episode": s["episode"], "step": s["step"],
                                             "action": action})
    assert status == 200, out
    return out


def test_evaluation_needs_practice_and_a_registered_id(study):
    app, server, root = study
    assert registered_participants(root) == {"ann", "bob"}
    status, p = post(server, "/api/participant", {"participant": " ANN"})
    assert status == 200 and p["participant"] == "ann" and p["registered"] is True
    assert (p["practice"], p["practice_min"], p["evaluation"]) == ([0, 2], 1, [0, 2])
    assert not p["evaluation_open"] and "at least 1 practice" in p["evaluation_refusal"]
    assert p["rules"] == {"forward_m": 0.25, "turn_deg": 30.0, "max_steps": 500,
                          "success_m": 1.0}
    status, err = post(server, "/api/episode", {"participant": "ann", "mode": "evaluation"})
    assert status == 403 and "practice" in err["error"]
    # one practice episode, under another spelling of the same id, opens the evaluation
    status, s = post(server, "/api/episode", {"participant": "Ann", "mode": "practice"})
    assert status == 200 and s["participant"] == "ann"
    s = step(server, "ann ", s, STOP, "practice")
    assert s["done"] and "result" in s and s["remaining"] == 1
    assert ParticipantStore(root, "practice", "ann").played() == {"p0"}
    status, p = post(server, "/api/participant", {"participant": "ann"})
    assert p["evaluation_open"] and p["practice"] == [1, 2]
    status, s = post(server, "/api/episode", {"participant": "ann", "mode": "evaluation"})
    assert status == 200 and s["episode"] == f"e{EVAL[0]}" and s["remaining"] == 2
    s = step(server, "ann", s, STOP, "evaluation")
    assert s["done"] and "result" not in s and s["remaining"] == 1  # recorded, 1 remains
    status, p = post(server, "/api/participant", {"participant": "ann"})
    assert p["evaluation"] == [1, 2] and p["active"] is None


def test_an_unregistered_id_may_practise_but_not_play_the_evaluation(study):
    app, server, root = study
    status, p = post(server, "/api/participant", {"participant": "anne"})  # a typo
    assert status == 200 and p["registered"] is False and not p["evaluation_open"]
    assert "not registered" in p["evaluation_refusal"]
    status, s = post(server, "/api/episode", {"participant": "anne", "mode": "practice"})
    step(server, "anne", s, STOP, "practice")
    for body in ({"participant": "anne", "mode": "evaluation"},
                 {"participant": "anne", "mode": "evaluation", "episode": f"e{EVAL[0]}",
                  "step": 0, "action": 1}):
        path = "/api/episode" if "step" not in body else "/api/step"
        status, err = post(server, path, body)
        assert status == 403 and "'anne' is not registered" in err["error"]
    assert not (root / "evaluation" / "anne").exists()
    # a later start registers more ids; the earlier ones stay
    app2 = HumanBaselineApp(root, app.protocol, store=app.store, participants=["Anne"])
    assert app2.registered == {"ann", "bob", "anne"}
    assert app2.episode({"participant": "anne", "mode": "evaluation"})["step"] == 0


def test_a_study_without_registration_takes_any_id(tmp_path, store):
    app = HumanBaselineApp(tmp_path, Protocol(split="val_mini", episodes=EVAL,
                                              practice_episodes=1, practice_min=0), store=store)
    p = app.participant({"participant": "Zed"})
    assert p["registered"] is None and p["evaluation_open"]


def test_a_blocked_move_is_shown_and_recorded(study, store):
    app, server, root = study
    # bob practises once, then walks into the first wall of evaluation episode EVAL[0]
    status, s = post(server, "/api/episode", {"participant": "bob", "mode": "practice"})
    step(server, "bob", s, STOP, "practice")
    k = forwards_to_first_collision(load_split("val_mini").episodes[EVAL[0]], store)
    status, s = post(server, "/api/episode", {"participant": "bob", "mode": "evaluation"})
    assert not s["collided"] and s["collisions"] == 0
    seen = []
    for _ in range(k):
        s = step(server, "bob", s, FORWARD, "evaluation")
        seen.append(s["collided"])
    assert seen == [False] * (k - 1) + [True] and s["collisions"] == 1
    s = step(server, "bob", s, LEFT, "evaluation")
    assert not s["collided"] and s["collisions"] == 1  # the count stays, the flag clears
    step(server, "bob", s, STOP, "evaluation")
    rec = ParticipantStore(root, "evaluation", "bob").record(f"e{EVAL[0]}")
    assert rec["collided"] == [False] * (k - 1) + [True, False, False]
    assert rec["poses"][k] == rec["poses"][k - 1]  # the blocked move left the robot in place


def test_idle_envs_are_released_and_rebuilt_exactly(tmp_path, store):
    now = [0.0]
    app = HumanBaselineApp(tmp_path, Protocol(split="val_mini", episodes=EVAL,
                                              practice_episodes=1, practice_min=0),
                           store=store, idle_release_s=60.0, clock=lambda: now[0])
    a = app.episode({"participant": "a", "mode": "evaluation"})
    a = app.step({"participant": "a", "mode": "evaluation", "episode": a["episode"],
                  "step": 0, "action": FORWARD})
    now[0] = 50.0
    app.episode({"participant": "b", "mode": "evaluation"})
    now[0] = 100.0  # a idle for 100 s, b for 50 s
    assert app.release_idle() == 1 and set(app._games) == {("evaluation", "b")}
    again = app.episode({"participant": "a", "mode": "evaluation"})  # rebuilt from disk
    assert (again["step"], again["rgb"]) == (1, a["rgb"])
    now[0] = 1000.0
    assert app.release_idle() == 2 and not app._games
    with app.lock:  # a request in progress: the sweep waits for the next call
        assert app.release_idle() == 0


def test_serve_registers_participants_and_ends_on_sigterm(tmp_path):

    recipe = Path(__file__).resolve().parents[1] / "recipes" / "human_baseline.py"
    results = tmp_path / "results"
    proc = subprocess.Popen(
        [sys.executable, str(recipe), "serve", "--split", "val_mini", "--episodes",
         ",".join(map(str, EVAL)), "--results", str(results), "--participants", "P01, p02",
         "--practice-episodes", "1", "--practice-min", "0", "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"})
    try:
        line = proc.stdout.readline()
        assert "evaluation open to 2 registered ids after 0 practice episodes" in line, line
        port = int(re.search(r"http://127\.0\.0\.1:(\d+)/", line).group(1))
        at = SimpleNamespace(server_address=("127.0.0.1", port))  # what post() reads
        assert post(at, "/api/episode", {"participant": "p01", "mode": "evaluation"})[0] == 200
        status, err = post(at, "/api/episode", {"participant": "p03", "mode": "evaluation"})
        assert status == 403 and "not registered" in err["error"]
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0 and "## evaluation" in out
    assert registered_participants(results) == {"p01", "p02"}
