"""The teleoperation protocol without HTTP: which episode a participant plays next, steps.

:class:`HumanBaselineApp` answers three requests, all given as parsed JSON objects:

* ``participant(participant)``: where the participant stands (the normalised id,
  whether it is registered, practice and evaluation progress, the episode in progress,
  whether the evaluation is open and why not) and the rules the instructions state.
* ``episode(participant, mode, episode=None)``: the episode in progress (a closed
  browser or a restarted server continues it, replaying its stored actions), else the
  next unplayed one; ``{"finished": true}`` when none is left. Naming an episode that
  the mode does not offer is a 404, one already played (or another while one is in
  progress) a 409: each episode is playable once per participant.
* ``step(participant, mode, episode, step, action)``: one action on the episode in
  progress; ``step`` is the client's step count, so duplicated or stale key presses
  (two tabs, a retried request) are refused with 409 instead of applied twice.

Modes: ``practice`` (episodes sampled on the practice split, default ``train``) and
``evaluation`` (the protocol's subset of ``val``). The evaluation is refused (403) to a
participant who has finished fewer than ``protocol.practice_min`` practice episodes and,
once ids are registered (``participants``), to an unregistered id. Ids are normalised
(:func:`normalize_participant_id`). Finished episodes are written by
:class:`ParticipantStore` with their metrics; practice answers show the outcome,
evaluation answers say how many episodes remain. Requests are served one at a time (a
lock), so threads of the HTTP server never step an env concurrently. A participant's env
idle for ``idle_release_s`` is released by :meth:`HumanBaselineApp.release_idle` (the
server calls it); the next request rebuilds it from the stored actions.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from torchnav.human.game import FORWARD_M, SUCCESS_M, TURN_DEG, HumanEpisode
from torchnav.human.participants import (
    MODES,
    ParticipantStore,
    normalize_participant_id,
    register_participants,
    registered_participants,
)
from torchnav.human.protocol import Protocol
from torchnav.human.scoring import episode_metrics_row
from torchnav.sim.camera import Camera
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import Episode, load_split
from torchnav.sim.scene_store import SceneStore

__all__ = ["HttpError", "HumanBaselineApp"]


class HttpError(Exception):
    """A refused request: HTTP status and a message for the client.

    Args:
        status: the HTTP status code (400 bad request, 403 not allowed yet, 404 unknown
            episode, 409 refused).
        message: the explanation sent to the client.

    Examples:
        >>> e = HttpError(404, "unknown evaluation episode 'e99'")
        >>> e.status, str(e)
        (404, "404: unknown evaluation episode 'e99'")
    """

    def __init__(self, status: int, message: str):
        super().__init__(f"{status}: {message}")
        self.status, self.message = status, message


def _field(body: dict, name: str, kind: type, required: bool = True):
    value = body.get(name)
    if value is None and not required:
        return None
    if isinstance(value, bool) or not isinstance(value, kind):
        raise HttpError(400, f"field {name!r}: expected {kind.__name__}, got {value!r}"[:200])
    return value


class HumanBaselineApp:
    """Protocol state of all participants (see the module doc).

    Args:
        root: the study's directory (protocol file and participant records); a protocol
            saved there earlier must equal ``protocol``.
        protocol: the study's fixed conditions.
        store: scene cache shared by all episodes; default: a fresh :class:`SceneStore`.
        participants: ids to register (added to those registered earlier in ``root``);
            once any are registered, only they may play the evaluation.
        idle_release_s: seconds after which an idle participant's env is released.
        clock: the clock of ``idle_release_s`` (a test passes its own).

    Examples:
        >>> import tempfile
        >>> from torchnav.human.protocol import Protocol
        >>> app = HumanBaselineApp(tempfile.mkdtemp(), Protocol(
        ...     split="val_mini", episodes=(4, 7), practice_min=0), participants=["Ann"])
        >>> app.participant({"participant": "ANN "})["evaluation_open"]
        True
        >>> obs = app.episode({"participant": "ann", "mode": "evaluation"})
        >>> obs["episode"], obs["step"], obs["progress"]
        ('e4', 0, [0, 2])
        >>> done = app.step({"participant": "ann", "mode": "evaluation", "episode": "e4",
        ...                  "step": 0, "action": 0})
        >>> done["done"], done["remaining"]
        (True, 1)
        >>> app.episode({"participant": "ann", "mode": "evaluation", "episode": "e4"})
        Traceback (most recent call last):
        ...
        torchnav.human.app.HttpError: 409: episode e4 was already played by ann
    """

    def __init__(self, root: str | Path, protocol: Protocol, store: SceneStore | None = None,
                 participants: Iterable[str] | None = None, idle_release_s: float = 300.0,
                 clock: Callable[[], float] = time.monotonic):
        self.root = Path(root).resolve()
        self.protocol = protocol.save_or_check(self.root)
        self.registered = (register_participants(self.root, list(participants))
                           if participants is not None else registered_participants(self.root))
        self.idle_release_s, self.clock = idle_release_s, clock
        self._last_used: dict[tuple[str, str], float] = {}
        self.store = store or SceneStore()
        self.camera = Camera(width=protocol.width, height=protocol.height)
        split = load_split(protocol.split)
        bad = [i for i in protocol.episodes if not 0 <= i < len(split.episodes)]
        if bad:
            raise ValueError(f"protocol.episodes: {bad[:5]} outside split {protocol.split!r} "
                             f"(0..{len(split.episodes) - 1})")
        self.eval_episodes = {f"e{i}": (i, split.episodes[i]) for i in protocol.episodes}
        self.eval_order = [f"e{i}" for i in protocol.episodes]
        self._practice_source = EpisodeSource(protocol.practice_split, self.store,
                                              seed=protocol.practice_seed, sample=True)
        self._practice: list[Episode] = []
        self._games: dict[tuple[str, str], HumanEpisode] = {}
        self.lock = threading.Lock()

    # ------------------------------------------------------------------ episodes
    def _order(self, mode: str) -> list[str]:
        if mode == "evaluation":
            return self.eval_order
        return [f"p{k}" for k in range(self.protocol.practice_episodes)]

    def _episode(self, mode: str, key: str) -> tuple[int, Episode, str]:
        if mode == "evaluation":
            index, ep = self.eval_episodes[key]
            return index, ep, self.protocol.split
        k = int(key[1:])
        while len(self._practice) <= k:  # the practice sequence is the same for everyone
            self._practice.append(self._practice_source.next()[1])
        return -1, self._practice[k], self.protocol.practice_split

    def _new_game(self, mode: str, key: str, actions: list[int] = ()) -> HumanEpisode:
        index, ep, split = self._episode(mode, key)
        game = HumanEpisode(ep, index, key, self.store, self.camera, self.protocol.max_steps,
                            split)
        for a in actions:
            if not game.done:
                game.step(int(a))
        return game

    def _active_key(self, pstore: ParticipantStore) -> str | None:
        """Key of the participant's episode in progress, in memory or on disk."""
        slot = (pstore.mode, pstore.participant)
        if slot in self._games:
            return self._games[slot].key
        active = pstore.active()
        if active is None or active["key"] not in self._order(pstore.mode) or \
                active["key"] in pstore.played():
            return None
        return active["key"]

    def _game(self, pstore: ParticipantStore) -> HumanEpisode | None:
        """The participant's episode in progress, rebuilt from disk if the server restarted."""
        slot = (pstore.mode, pstore.participant)
        if slot not in self._games:
            if self._active_key(pstore) is None:
                return None
            active = pstore.active()
            self._games[slot] = self._new_game(pstore.mode, active["key"], active["actions"])
        self._last_used[slot] = self.clock()
        return self._games[slot]

    def release_idle(self) -> int:
        """Release the envs of participants idle for ``idle_release_s``; return how many.

        Skipped (0) while a request holds the lock: the server calls it between requests.
        """
        if not self.lock.acquire(blocking=False):
            return 0
        try:
            now = self.clock()
            idle = [slot for slot in self._games
                    if now - self._last_used.get(slot, now) >= self.idle_release_s]
            for slot in idle:
                del self._games[slot]
                self._last_used.pop(slot, None)
            return len(idle)
        finally:
            self.lock.release()

    def _pid(self, body: dict) -> str:
        if not isinstance(body, dict):
            raise HttpError(400, "expected a JSON object")
        try:
            return normalize_participant_id(body.get("participant"))
        except ValueError as e:
            raise HttpError(400, str(e)[:200]) from None

    def _evaluation_refusal(self, pid: str) -> str | None:
        """Why ``pid`` may not play the evaluation yet (``None``: it may)."""
        if self.registered is not None and pid not in self.registered:
            return (f"participant id {pid!r} is not registered for this study: check the "
                    "spelling, or ask the experimenter to register it")
        done = len(self._done(ParticipantStore(self.root, "practice", pid), "practice"))
        if done < self.protocol.practice_min:
            need = self.protocol.practice_min
            return (f"finish at least {need} practice episode{'s' * (need != 1)} before the "
                    f"evaluation ({done} done)")
        return None

    def _parse(self, body: dict) -> ParticipantStore:
        pid = self._pid(body)
        mode = body.get("mode")
        if mode not in MODES:
            raise HttpError(400, f"field 'mode': expected one of {list(MODES)}")
        if mode == "evaluation":
            refusal = self._evaluation_refusal(pid)
            if refusal:
                raise HttpError(403, refusal)
        return ParticipantStore(self.root, mode, pid)

    def _done(self, pstore: ParticipantStore, mode: str) -> set[str]:
        return pstore.played() & set(self._order(mode))

    def _state(self, pstore: ParticipantStore, game: HumanEpisode) -> dict:
        order = self._order(pstore.mode)
        done = len(self._done(pstore, pstore.mode))
        out = dict(game.observation(), mode=pstore.mode, participant=pstore.participant,
                   progress=[done, len(order)], remaining=len(order) - done)
        if pstore.mode == "practice":
            out["practice_min"] = self.protocol.practice_min
        return out

    # ------------------------------------------------------------------ requests
    def participant(self, body: dict) -> dict:
        """Where a participant stands, and the rules (see the module doc)."""
        with self.lock:
            pid = self._pid(body)
            stores = {m: ParticipantStore(self.root, m, pid) for m in MODES}
            active = [m for m in MODES if self._active_key(stores[m]) is not None]
            refusal = self._evaluation_refusal(pid)
            p = self.protocol
            return {
                "participant": pid,
                "registered": None if self.registered is None else pid in self.registered,
                "practice": [len(self._done(stores["practice"], "practice")),
                             p.practice_episodes],
                "practice_min": p.practice_min,
                "evaluation": [len(self._done(stores["evaluation"], "evaluation")),
                               len(self.eval_order)],
                "active": active[-1] if active else None,
                "evaluation_open": refusal is None, "evaluation_refusal": refusal,
                "rules": {"forward_m": FORWARD_M, "turn_deg": TURN_DEG,
                          "max_steps": p.max_steps, "success_m": SUCCESS_M}}

    def episode(self, body: dict) -> dict:
        """Start or continue an episode (see the module doc)."""
        with self.lock:
            pstore = self._parse(body)
            key = _field(body, "episode", str, required=False)
            order = self._order(pstore.mode)
            if key is not None and key not in order:
                raise HttpError(404, f"unknown {pstore.mode} episode {key[:40]!r}")
            played = pstore.played()
            game = self._game(pstore)
            if game is not None:
                if key is not None and key != game.key:
                    raise HttpError(409, f"episode {game.key} is in progress; finish it first")
                return self._state(pstore, game)
            if key is not None and key in played:
                raise HttpError(409, f"episode {key} was already played by "
                                     f"{pstore.participant}")
            todo = [k for k in order if k not in played]
            if not todo:
                return {"finished": True, "mode": pstore.mode, "remaining": 0,
                        "participant": pstore.participant, "progress": [len(order)] * 2,
                        "practice_min": self.protocol.practice_min}
            if key is not None and key != todo[0]:
                raise HttpError(409, f"episodes are played in order; the next is {todo[0]}")
            game = self._new_game(pstore.mode, todo[0])
            pstore.write_active(game.key, [])
            self._games[(pstore.mode, pstore.participant)] = game
            self._last_used[(pstore.mode, pstore.participant)] = self.clock()
            return self._state(pstore, game)

    def step(self, body: dict) -> dict:
        """Apply one action to the episode in progress (see the module doc)."""
        with self.lock:
            pstore = self._parse(body)
            key = _field(body, "episode", str)
            step = _field(body, "step", int)
            action = _field(body, "action", int)
            if not 0 <= action <= 3:
                raise HttpError(400, f"field 'action': expected 0..3, got {action}")
            if key not in self._order(pstore.mode):
                raise HttpError(404, f"unknown {pstore.mode} episode {key[:40]!r}")
            game = self._game(pstore)
            if game is None or game.key != key:
                if key in pstore.played():
                    raise HttpError(409, f"episode {key} was already played by "
                                         f"{pstore.participant}")
                raise HttpError(409, f"episode {key} is not in progress")
            if step != game.steps:
                raise HttpError(409, f"step {step} is stale: episode {key} is at step "
                                     f"{game.steps}")
            game.step(action)
            if not game.done:
                pstore.write_active(game.key, game.actions)
                return self._state(pstore, game)
            record = dict(game.record(), participant=pstore.participant, mode=pstore.mode,
                          finished_at=time.time())
            record["metrics"] = episode_metrics_row(game.episode_record(),
                                                    self.protocol.max_steps)
            record["failure"] = game.episode_record().failure
            pstore.write_record(game.key, record)
            del self._games[(pstore.mode, pstore.participant)]
            self._last_used.pop((pstore.mode, pstore.participant), None)
            out = self._state(pstore, game)
            if pstore.mode == "practice":
                m = record["metrics"]
                out["result"] = {"success": game.success, "spl": round(m["spl"], 3),
                                 "dts": round(m["dts"], 2), "steps": game.steps,
                                 "collisions": sum(game.collided)}
            return out
