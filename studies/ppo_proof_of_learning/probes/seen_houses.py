"""SR and SPL of goal policies on fresh episodes in the houses a PPO run trained in.

    python studies/ppo_proof_of_learning/probes/seen_houses.py \
        --policy before=outputs/train/<run>/policy_init.pt \
        --policy after=outputs/train/<run>/policy.pt     # table + results/seen_houses.txt

Draws ``--episodes`` episodes with SemExp's sampling rule from the training houses of
``--experiment`` (default run 14's; this study's experiments included; its
``train.num_scenes`` first train houses) at ``--seed``, which is not the training run's
seed, so the houses are seen and the episodes are new. Every ``--policy`` (a policy.pt;
actions sampled; its env built from its own stored network settings) and the random-goal
policy run those same episodes in the training envs (the training's test-time strategies:
none by default), so the runs pair episode by episode. Set beside a val evaluation of the
same policies, this says whether what a run gained in training holds on unseen houses.
"""

from __future__ import annotations

import argparse
import functools
from dataclasses import replace

import torch
from goal_step_rollout import policies_from_args
from study import RESULTS, compose_config, machine, write_report

from torchnav.chains import goal_policy, policy_env, policy_spec
from torchnav.eval.metrics import episode_metrics, summarize
from torchnav.eval.paired import compare
from torchnav.eval.runner import objectnav_env, run_episodes, traces
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.scene_store import SceneStore
from torchnav.training import training_env_options


def successes_by_policy(experiment: str, policies: dict, episodes: int, envs: int,
                        seed: int) -> tuple[dict[str, dict[str, float]], dict[str, dict]]:
    """Return ({name: summary}, {name: per-episode success}) over one frozen episode list;
    ``policies`` maps names to ActorCritics, and ``random`` (the random-goal rule) is added."""
    cfg = compose_config("train_ppo", [f"experiment={experiment}", f"seed={seed}"])
    options, reward = training_env_options(cfg)
    options = replace(options, num_envs=envs)
    store = SceneStore()
    draw = EpisodeSource(options.split, store, seed, num_scenes=options.num_scenes)
    frozen = [draw.next()[1] for _ in range(episodes)]
    runs = {n: (ac.spec, functools.partial(ac.act, sample=True)) for n, ac in policies.items()}
    runs["random"] = (replace(policy_spec(cfg), action="continuous"),  # it names a goal
                      goal_policy("random", cfg.mapping.map_size, seed))
    summaries, wins = {}, {}
    for name, (spec, act) in runs.items():
        env = policy_env(spec, options, **reward, store=store)  # the policy's own obs
        objectnav_env(env).source = EpisodeSource(options.split, store, seed,
                                                  sample=False, episodes=frozen)
        torch.manual_seed(seed)
        recs = run_episodes(env, act, episodes, progress=True)
        env.close()
        summaries[name] = summarize(episode_metrics(traces(recs), max_steps=cfg.train.max_steps))
        wins[name] = {r.episode_index: float(r.success) for r in recs}
    return summaries, wins


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="proof_of_learning_beta_free")
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=PATH")
    ap.add_argument("--episodes", type=int, default=80)
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(2)
    summaries, wins = successes_by_policy(args.experiment, policies_from_args(ap, args.policy),
                                          args.episodes, args.envs, args.seed)
    names = list(summaries)
    rows = [[n, f"{s['SR']:.3f} ± {s['SR_ci']:.3f}", f"{s['SPL']:.3f} ± {s['SPL_ci']:.3f}"]
            + ["{} / {} ({})".format(*compare(wins[n], wins[m])) for m in names]
            for n, s in summaries.items()]
    title = (f"Goal policies on {args.episodes} new episodes in the training houses of "
             f"experiment={args.experiment} (seed {args.seed}), {machine()}")
    print(write_report(RESULTS / "seen_houses.txt", title, ["policy", "SR", "SPL"]
                       + [f"won / lost vs {m} (p)" for m in names], rows))


if __name__ == "__main__":
    main()
