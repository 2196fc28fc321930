"""``npst train-discrete``: one discrete-NPST policy (deep MaxEnt IRL reward, then a DQN).

    npst train-discrete --task catch|grid --policy content|nervous|fall [--preset fast|quick|thesis]
                        [--seed S] [--resume] [--epochs N] [--checkpoints DIR]
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

log = logging.getLogger(__name__)


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "train-discrete", help="train a discrete-NPST policy (catch-ball / grid-world; IRL + DQN)",
        description="Deep MaxEnt IRL on seeded scripted demonstrations, then a DQN on the rendered game; "
                    "writes <checkpoints>/<task>-<policy>-<preset>-seed<S>.pt (checkpoint: .ckpt).")
    parser.add_argument("--task", required=True, choices=("catch", "grid"))
    parser.add_argument("--policy", required=True, choices=("content", "nervous", "fall"))
    parser.add_argument("--preset", default="fast", help="fast (default), quick, or thesis (the thesis' values; slow)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--resume", action="store_true", help="continue this task/policy/preset/seed's checkpoint")
    parser.add_argument("--epochs", type=int, help="stop after this many epochs in all (checkpointed; --resume goes on)")
    parser.add_argument("--checkpoints", type=Path, default=Path("checkpoints/npst"))
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    parser.add_argument("--no-progress", action="store_true")
    parser.set_defaults(handler=run_train_discrete)
    return parser


def run_train_discrete(args: argparse.Namespace) -> int:
    import torch

    from policies.npst.dqn import policy_path, train_policy
    from policies.npst.presets import changes_from_thesis, get_preset

    try:
        preset = get_preset(args.preset, args.task)
    except ValueError as error:
        log.error("%s", error)
        return 2
    torch.set_num_threads(max(1, args.threads))
    trained = train_policy(preset, args.policy, args.seed, args.checkpoints, resume=args.resume,
                           progress=not args.no_progress, epochs=args.epochs)
    meta = trained.metadata
    where = policy_path(args.checkpoints, preset, args.policy, args.seed)
    state = f"wrote {where}" if meta["complete"] else f"checkpointed at epoch {meta['epochs']} (--resume goes on)"
    print(f"npst train-discrete: {args.task}/{args.policy} preset {preset.name} seed {args.seed}: {state}; "
          f"{meta['epochs']} epochs, {meta['updates']} updates, {meta['train_seconds']:.0f} s; last 50 episodes: "
          f"return {meta['final_return_mean50']:.2f}, won {meta['final_won_mean50']:.0%}; IRL reward by feature "
          f"{meta['feature_names']}: {meta['irl_reward_by_feature']}")
    changed = changes_from_thesis(preset)
    if changed:
        print("  differs from the thesis preset in: " + ", ".join(f"{k}={v[1]}" for k, v in changed.items()))
    return 0
