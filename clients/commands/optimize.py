"""``npst optimize``: what a preset's reward asks for, without RL (the Generated trajectory optimised directly).

    npst optimize --style calm|all [--preset thesis|cpu] [--loss-network FILE] [--data DIR]
                  [--content line|sine|square|<shape> ...] [--only TERM ...] [--record FILE.rrd]

For each style and content it prints every loss term (summed over the episode's steps) before (G = the
content, as the unstyled operator gives it) and after, the return under the reward optimised, and how
the optimised G's speeds compare with the style take's (Wasserstein-1, mm per step) and its size
(RMS distance from the start, mm) with the style window's. ``--only style`` optimises the Gram term
alone, to see whether it steers the motion's character or only its size.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
from pathlib import Path

log = logging.getLogger(__name__)

DEFAULT_TESTS = Path(__file__).resolve().parents[3] / "shared" / "data" / "npst3-original" / "test-trajectories"
TERMS = ("content", "style", "position", "endpoint", "velocity", "kinematic")


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("optimize", help="optimise G directly against an NPST3 reward (its upper bound)",
                                   description="Optimise the Generated trajectory directly against a preset's "
                                               "reward, for each style and content, and print every term.")
    parser.add_argument("--style", required=True, help="a style name, or 'all' (happy, calm, sad, angry)")
    parser.add_argument("--preset", default="thesis", help="thesis (default), cpu, or another preset by name")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a preset field, e.g. --set gram_orientation=channels")
    parser.add_argument("--loss-network", type=Path,
                        help="loss-network file (default: the thesis' from `npst import-ae` for the thesis preset, "
                             "the shipped one otherwise)")
    parser.add_argument("--data", type=Path, help="folder of recorded style takes (default: procedural demonstrations)")
    parser.add_argument("--tests", type=Path, default=DEFAULT_TESTS,
                        help="folder of the thesis' test trajectories (line/sine/square-test.txt)")
    parser.add_argument("--content", nargs="+", metavar="SHAPE",
                        help="line, sine, square (the thesis' test trajectories, where --tests exists) or an "
                             "evaluation shape; default: all of them")
    parser.add_argument("--only", nargs="+", choices=TERMS, metavar="TERM",
                        help=f"optimise only these reward terms, at the preset's weights ({', '.join(TERMS)})")
    parser.add_argument("--style-window", type=int,
                        help="the demonstration window used as S (default: the preset's style_cut, else 0)")
    parser.add_argument("--method", choices=("lbfgs", "adam"), default="lbfgs")
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--record", type=Path, metavar="FILE.rrd", help="record content, style and optimised G to Rerun")
    parser.set_defaults(handler=run_optimize)
    return parser


def _evaluation_shapes() -> dict:
    try:
        from policies.npst3.evaluation.shapes import evaluation_shapes
    except ImportError:
        # the older module layout; its function has the same signature
        from policies.npst3.evaluate import content_shapes as evaluation_shapes  # type: ignore[no-redef]
    return evaluation_shapes()


def _contents(args: argparse.Namespace, preset) -> dict:
    import numpy as np

    from policies.npst3.direct_optimization import TEST_TRAJECTORIES, load_test_trajectories

    steps = preset.episode_steps + 1 if getattr(preset, "window_mode", "restart") == "sliding" else preset.window_steps
    tests = load_test_trajectories(args.tests, preset.robot_threshold_mm) if Path(args.tests).is_dir() else {}
    shapes = {f"{name}-test": shape for name, shape in tests.items() if len(shape) >= steps}
    shapes |= {name: np.asarray(shape[:steps]) - shape[0] for name, shape in _evaluation_shapes().items()}
    if not args.content:
        return shapes
    chosen = {}
    for name in args.content:  # line, sine, square: the thesis' test trajectory where there is one
        key = f"{name}-test" if f"{name}-test" in shapes else name
        if key not in shapes:
            absent = "" if tests else f" (the thesis' test trajectories {', '.join(TEST_TRAJECTORIES)} are not in {args.tests})"
            raise ValueError(f"unknown content {name!r}; known: {', '.join(shapes)}{absent}")
        chosen[key] = shapes[key]
    return chosen


def _recording(path: Path):
    import os

    os.environ.setdefault("RERUN_ANALYTICS", "0")
    import rerun as rr

    path.parent.mkdir(parents=True, exist_ok=True)
    stream = rr.RecordingStream("npst-optimize")
    stream.save(str(path))
    return stream


def _record(stream, entity: str, content, style_window, generated) -> None:
    """Content (grey), the style window (blue) and the optimised G (orange) as 3-D lines, in mm."""
    import rerun as rr

    for part, points, colour in (("content", content, (160, 160, 160)), ("style", style_window, (60, 120, 230)),
                                 ("generated", generated, (240, 140, 30))):
        stream.log(f"{entity}/{part}", rr.LineStrips3D([points], colors=[colour]))


def _weights(preset, only: list[str] | None):
    if not only:
        return preset.reward
    return dataclasses.replace(preset.reward, **{term: 0.0 for term in TERMS if term not in only}, overflow=0.0)


def run_optimize(args: argparse.Namespace) -> int:
    import numpy as np
    import torch

    from policies.npst3.direct_optimization import extent_mm, optimize_generated, speed_distance
    from policies.npst3.losses import kinematic_target
    from policies.npst3.motion_generator import STYLES
    from policies.npst3.presets import get_preset, with_overrides
    from policies.npst3.style_data import style_set, training_windows
    from policies.npst3.train_ae import default_loss_network_path, load_or_train_autoencoder

    try:
        preset = with_overrides(get_preset(args.preset), args.overrides)
        styles = STYLES if args.style == "all" else (args.style,)
        if args.data is None and any(style not in STYLES for style in styles):
            raise ValueError(f"style {args.style!r} has no procedural generator; give --data DIR")
        if args.iterations < 1:
            raise ValueError("--iterations must be positive")
        network_path = args.loss_network or default_loss_network_path(preset)
        loss_network = load_or_train_autoencoder(preset, network_path)
        data = style_set(args.data, preset, STYLES if args.data is None or args.style == "all" else styles)
        contents = _contents(args, preset)
        windows = {style: training_windows(data[style], preset) for style in styles}
        index = args.style_window if args.style_window is not None else 0
        for style in styles:
            if not 0 <= index < len(windows[style]):
                raise ValueError(f"--style-window {index}: {style!r} has {len(windows[style])} windows")
    except (ValueError, FileNotFoundError) as error:
        log.error("%s", error)
        return 2

    torch.set_num_threads(1)
    weights = _weights(preset, args.only)
    recording = _recording(args.record) if args.record is not None else None
    terms = ("content", "style", "p", "ep", "v", "kinematic")
    print(f"preset {preset.name}, loss network {network_path}, "
          f"optimising {', '.join(args.only) if args.only else 'the whole reward'} ({args.method})")
    print("each loss is summed over the episode's steps: before (G = content) -> after")
    for style in styles:
        take = data[style].windows
        style_window = windows[style][index]
        reference = kinematic_target(torch.as_tensor(windows[style], dtype=torch.float32), preset.kinematic_span)
        for name, content in contents.items():
            result = optimize_generated(loss_network, content, style_window, preset, weights, method=args.method,
                                        iterations=args.iterations, kinematic_reference=reference)
            losses = "  ".join(f"{t} {result.losses_before[t]:.4g}->{result.losses_after[t]:.4g}" for t in terms)
            print(f"{style:6s} {name:12s} return {result.return_before:.4g} -> {result.return_after:.4g}  {losses}")
            print(f"{'':19s} speed W1 to the take {speed_distance(result.start[None], take):.2f} -> "
                  f"{speed_distance(result.generated[None], take):.2f} mm/step, to S "
                  f"{speed_distance(result.start[None], style_window[None]):.2f} -> "
                  f"{speed_distance(result.generated[None], style_window[None]):.2f};  size "
                  f"{extent_mm(result.start):.0f} -> {extent_mm(result.generated):.0f} mm (S {extent_mm(style_window):.0f})"
                  f";  {result.evaluations} evaluations, {result.seconds:.1f} s")
            if recording is not None:
                _record(recording, f"optimize/{style}/{name}", np.asarray(content), style_window, result.generated)
    if recording is not None:
        recording.flush()
        print(f"wrote {args.record}")
    return 0
