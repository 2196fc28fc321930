"""``npst train``: train one NPST3 style policy, with TD3 or (``--preset backprop``) through the rollout.

    npst train --style angry [--preset cpu|sliding|backprop|thesis] [--set KEY=VALUE ...] [--data DIR] [--resume] [--steps N] [--seed S]
    npst train --style-file demo.csv --name proud
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

log = logging.getLogger(__name__)

DEFAULT_WEIGHTS = Path(__file__).resolve().parents[2] / "policies" / "weights"


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("train", help="train an NPST3 style policy (TD3, or backprop)",
                                   description="Train one NPST3 style policy and write <weights>/<style>.pt/.json.")
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--style", help="style name; its demonstration comes from --data, else the procedural generator")
    which.add_argument("--style-file", type=Path, help="a demonstration of your own (.csv/.npy/.log/.bvh/.c3d)")
    parser.add_argument("--name", help="the style name for --style-file")
    parser.add_argument("--preset", default="cpu",
                        help="hyperparameter preset: cpu (default), sliding, backprop (no TD3: the return's gradient "
                             "through the rollout) or thesis")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a preset field, e.g. --set offset_limit_mm=30 --set reward.endpoint=300")
    parser.add_argument("--data", type=Path, help="folder of recorded style takes (e.g. ../shared/data/npst3-styles)")
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoint of this style/preset/seed")
    parser.add_argument("--steps", type=int, help="environment steps in total (TD3: = updates; backprop: "
                                                  "iterations x batch x episode steps); default from the preset")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS, help="where <style>.pt and .json go")
    parser.add_argument("--checkpoints", type=Path, default=Path("checkpoints"))
    parser.add_argument("--runs", type=Path, default=Path("runs"), help="where the Rerun recording goes")
    parser.add_argument("--snapshots", type=Path, metavar="DIR",
                        help="also write the actor every --snapshot-every episodes under DIR/<run>/, "
                             "to choose one with `npst eval select`")
    parser.add_argument("--snapshot-every", type=int, default=25, metavar="EPISODES",
                        help="TD3: episodes; backprop: iterations")
    parser.add_argument("--autoencoder", type=Path, help="loss network weights (default: the shipped one, trained if missing)")
    parser.add_argument("--device", help="torch device (default: cuda when available)")
    parser.add_argument("--no-progress", action="store_true")
    parser.set_defaults(handler=run_train)
    return parser


def run_train(args: argparse.Namespace) -> int:
    from policies.npst3.evaluation.evaluate import style_fidelity
    from policies.npst3.motion_generator import STYLES
    from policies.npst3.policy_file import load_policy
    from policies.npst3.presets import get_preset, with_overrides
    from policies.npst3.style_data import load_style_file, load_style_set, procedural_style_data
    from policies.npst3.train import TrainConfig, train_style
    from policies.npst3.train_ae import load_or_train_autoencoder
    from policies.npst3.train_backprop import train_backprop

    try:
        preset = with_overrides(get_preset(args.preset), args.overrides)
        if args.style_file is not None:
            if not args.name:
                raise ValueError("--style-file needs --name (the new style's name)")
            style, data = args.name, load_style_file(args.style_file, preset, args.name)
        else:
            style = args.style
            if args.data is not None:
                styles = STYLES if style in STYLES else (style,)
                data = load_style_set(args.data, preset, styles)[style]
            elif style in STYLES:
                data = procedural_style_data(style, preset, seed=args.seed)
            else:
                raise ValueError(f"style {style!r} has no procedural generator; give --data DIR or --style-file")
        if args.steps is not None and args.steps < 1:
            raise ValueError("--steps must be positive")
        if args.snapshot_every < 1:
            raise ValueError("--snapshot-every must be positive")
        loss_network = load_or_train_autoencoder(preset, args.autoencoder, progress=not args.no_progress)
    except (ValueError, FileNotFoundError) as error:
        log.error("%s", error)
        return 2

    config = TrainConfig(style=style, preset=preset, seed=args.seed, total_steps=args.steps,
                         checkpoint_dir=args.checkpoints, weights_dir=args.weights, run_dir=args.runs,
                         resume=args.resume, snapshot_dir=args.snapshots, snapshot_every=args.snapshot_every,
                         device=args.device, progress=not args.no_progress)
    result = (train_backprop if preset.trainer == "backprop" else train_style)(config, data, loss_network)
    weights_path = result.weights_path
    assert weights_path is not None  # train_style writes the weights whenever weights_dir is set: --weights always is
    policy = load_policy(weights_path)
    figures, _ = style_fidelity(policy, data.windows, loss_network)
    meta_path = weights_path.with_suffix(".json")
    meta = json.loads(meta_path.read_text())
    meta["evaluation"] = {"content_mean_mm": round(figures.content_mean_mm, 2),
                          "content_max_mm": round(figures.content_max_mm, 2),
                          "endpoint_mm": round(figures.endpoint_mm, 2), "style_loss": round(figures.style_loss, 5),
                          "velocity_distance_mm": round(figures.velocity_distance_mm, 3),
                          "step_p99_ms": round(figures.step_p99_ms, 3),
                          "note": "quick figures written by `npst train`; `npst eval styles` adds recognisability"}
    meta_path.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    print(f"wrote {weights_path} ({result.episodes} episodes, {result.steps} steps, {result.seconds:.0f} s): "
          f"content mean {figures.content_mean_mm:.1f} mm, endpoint {figures.endpoint_mm:.1f} mm, "
          f"velocity distance {figures.velocity_distance_mm:.2f} mm/step")
    return 0
