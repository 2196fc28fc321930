"""``npst train-ae``: train the NPST3 loss network (1-D convolutional autoencoder).

    npst train-ae [--preset cpu|thesis] [--seed S] [--epochs N] [--motion FILE ...] [--out PATH]
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

log = logging.getLogger(__name__)


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("train-ae", help="train the NPST3 loss network (autoencoder)",
                                   description="Train the loss network on the seeded human-motion corpus, "
                                               "plus any motion-capture files given.")
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--epochs", type=int, help="default from the preset")
    parser.add_argument("--motion", type=Path, nargs="*", default=[],
                        help="motion files or folders to add (.log .csv .npy .bvh .c3d)")
    parser.add_argument("--out", type=Path, help="default: policies/weights/autoencoder.pt")
    parser.add_argument("--no-progress", action="store_true")
    parser.set_defaults(handler=run_train_ae)
    return parser


def _motion_files(paths: list[Path]) -> list[Path]:
    from policies.npst3.style_data import MOTION_SUFFIXES

    files: list[Path] = []
    for path in paths:
        if path.is_dir():
            files += sorted(p for p in path.iterdir() if p.suffix.lower() in MOTION_SUFFIXES)
        else:
            files.append(path)
    return files


def run_train_ae(args: argparse.Namespace) -> int:
    import numpy as np

    from policies.npst3.autoencoder import save_autoencoder
    from policies.npst3.motion_loaders import MotionFormatError, load_motion
    from policies.npst3.presets import get_preset
    from policies.npst3.train_ae import DEFAULT_AUTOENCODER_PATH, train_autoencoder
    from policies.npst3.trajectories import motion_to_windows, scale_each_to_threshold

    try:
        preset = get_preset(args.preset)
        windows = []
        files = _motion_files(args.motion)
        for path in files:
            motion = load_motion(path)
            windows.append(motion_to_windows(motion.times_s, motion.positions_m, rate_hz=preset.rate_hz,
                                             max_gap_s=preset.max_gap_s, length=preset.window_steps,
                                             stride=preset.window_steps // 2))
        extra = scale_each_to_threshold(np.concatenate(windows), preset.robot_threshold_mm) if windows else None
    except (ValueError, FileNotFoundError, MotionFormatError) as error:
        log.error("%s", error)
        return 2
    result = train_autoencoder(preset, args.seed, extra, args.epochs, progress=not args.no_progress)
    out = args.out or DEFAULT_AUTOENCODER_PATH
    save_autoencoder(result.model, out, {"preset": preset.name, "seed": args.seed, "windows": result.windows,
                                         "data": ["procedural human-motion corpus", *[p.name for p in files]],
                                         "held_out_mse_rt": result.held_out_loss})
    print(f"wrote {out}: {result.windows} windows, reconstruction MSE (RT units) "
          f"train {result.train_loss:.2e}, held out {result.held_out_loss:.2e}")
    return 0
