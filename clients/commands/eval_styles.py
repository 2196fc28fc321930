"""``npst eval styles``: the style-fidelity evaluation of the shipped NPST3 policies, and
``npst eval select``: choose one of a style's candidate policies (seeds, snapshots) on the validation shapes.

    npst eval styles [--data DIR] [--weights DIR] [--styles angry happy ...] [--json PATH] [--update-metadata]
                     [--validation]
    npst eval select --style sad CANDIDATE.pt|DIR ... [--data DIR] [--install WEIGHTS_DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

DEFAULT_WEIGHTS = Path(__file__).resolve().parents[2] / "policies" / "weights"
EVAL_STYLES = ("happy", "calm", "sad", "angry")  # the order pairs classifier seeds with classes: keep it fixed


def _add_steps_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--steps", type=int, help="length of each content trajectory in 10 Hz samples (default 300)")


def _check_steps(steps: int | None) -> None:
    if steps is not None and steps < 50:
        raise ValueError(f"--steps must be at least 50 (one 5 s window), got {steps}")


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``eval styles``; reuses an ``eval`` command another module already registered."""
    parser = subparsers.choices.get("eval")
    if parser is None:
        parser = subparsers.add_parser("eval", help="evaluations")
    targets = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    if targets is None:
        targets = parser.add_subparsers(dest="eval_target", metavar="TARGET", required=True)
    styles = targets.add_parser("styles", help="content fidelity, style losses and recognisability of the style policies")
    styles.add_argument("--data", type=Path, help="folder of recorded style takes (default: procedural demonstrations)")
    styles.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS)
    styles.add_argument("--styles", nargs="+", default=list(EVAL_STYLES))
    styles.add_argument("--json", type=Path, help="also write the figures as JSON here")
    styles.add_argument("--update-metadata", action="store_true",
                        help="write each style's figures into its <style>.json")
    styles.add_argument("--seed", type=int, default=0)
    _add_steps_argument(styles)
    styles.add_argument("--validation", action="store_true",
                        help="on the validation shapes: choose between seeds or checkpoints there, report on the default")
    styles.set_defaults(handler=run_eval_styles)

    select = targets.add_parser("select", help="choose one of a style's candidate policies on the validation shapes")
    select.add_argument("candidates", nargs="+", type=Path, help="policy files, or folders searched for *.pt")
    select.add_argument("--style", required=True)
    select.add_argument("--data", type=Path, help="folder of recorded style takes (default: procedural demonstrations)")
    select.add_argument("--max-content-mm", type=float, default=50.0, help="qualifying mean content distance")
    select.add_argument("--max-endpoint-mm", type=float, default=30.0, help="qualifying endpoint error")
    select.add_argument("--install", type=Path, metavar="WEIGHTS_DIR",
                        help="copy the best qualifying candidate to WEIGHTS_DIR/<style>.pt and .json")
    select.add_argument("--neighbours", type=int, default=1,
                        help="average each snapshot's score with this many of its run's snapshots either side (0: off)")
    select.add_argument("--seed", type=int, default=0)
    _add_steps_argument(select)
    select.set_defaults(handler=run_eval_select)
    return styles


def run_eval_styles(args: argparse.Namespace) -> int:
    import torch  # noqa: PLC0415

    from policies.npst3.evaluation.evaluate import EVAL_STEPS, evaluate_styles, format_evaluation  # noqa: PLC0415
    from policies.npst3.online import PolicyFileError, load_style_policies  # noqa: PLC0415
    from policies.npst3.style_data import style_set  # noqa: PLC0415

    torch.set_num_threads(1)  # the daemon's policy worker runs on one thread too; timings are per step
    if args.validation and args.update_metadata:
        print("npst eval styles: --update-metadata records the default shapes' figures; drop --validation",
              file=sys.stderr)
        return 2
    try:
        _check_steps(args.steps)
        policies = load_style_policies(args.weights, list(args.styles))
        first = next(iter(policies.values()))
        data = style_set(args.data, first.info["preset"], tuple(args.styles))
    except (PolicyFileError, FileNotFoundError, ValueError) as error:
        print(f"npst eval styles: {error}", file=sys.stderr)
        return 2
    steps = args.steps if args.steps is not None else EVAL_STEPS
    evaluation = evaluate_styles(policies, data, first.info["loss_network"], seed=args.seed, steps=steps,
                                 validation=args.validation)
    source = f"recorded takes in {args.data}" if args.data else "procedural demonstrations (no --data given)"
    shapes = "validation shapes" if args.validation else "evaluation shapes"
    print(f"demonstrations: {source}; weights: {args.weights}; {shapes}")
    print(format_evaluation(evaluation))
    report = evaluation.to_dict()
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2) + "\n")
    if args.update_metadata:
        for style, figures in report["figures"].items():
            meta_path = Path(args.weights) / f"{style}.json"
            meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
            meta["evaluation"] = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in figures.items()
                                  if k != "per_shape"} | {
                "demonstrations": source, "classifier_held_out_accuracy": report["classifier_held_out_accuracy"],
                "command": "npst eval styles" + (f" --data {args.data}" if args.data else "") + f" --steps {steps}"}
            meta_path.write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return 0


def _candidate_files(paths: list[Path]) -> list[Path]:
    files = []
    for path in paths:
        if path.is_dir():
            files += sorted(path.rglob("*.pt"))
        else:
            files.append(path)
    return files


def run_eval_select(args: argparse.Namespace) -> int:
    import shutil  # noqa: PLC0415

    import torch  # noqa: PLC0415

    from policies.npst3.evaluation.evaluate import EVAL_STEPS, fit_classifier  # noqa: PLC0415
    from policies.npst3.online import PolicyFileError  # noqa: PLC0415
    from policies.npst3.policy_file import load_policy  # noqa: PLC0415
    from policies.npst3.evaluation.selection import SelectionLimits, format_scores, score_candidates  # noqa: PLC0415
    from policies.npst3.style_data import style_set  # noqa: PLC0415

    torch.set_num_threads(1)
    files = _candidate_files(args.candidates)
    try:
        _check_steps(args.steps)
        if args.neighbours < 0:
            raise ValueError(f"--neighbours must be 0 or more, got {args.neighbours}")
        if not files:
            raise ValueError("no candidate policy files (*.pt) found")
        candidates = {str(path): load_policy(path) for path in files}
        wrong = [name for name, policy in candidates.items() if policy.info["style"] != args.style]
        if wrong:
            raise ValueError(f"not {args.style} policies: {', '.join(wrong)}")
        first = next(iter(candidates.values()))
        styles = tuple(dict.fromkeys([*EVAL_STYLES, args.style]))
        data = style_set(args.data, first.info["preset"], styles)
    except (PolicyFileError, FileNotFoundError, ValueError) as error:
        print(f"npst eval select: {error}", file=sys.stderr)
        return 2
    classifier, _ = fit_classifier(data, args.seed)
    scores = score_candidates(candidates, args.style, data, classifier, first.info["loss_network"],
                              SelectionLimits(args.max_content_mm, args.max_endpoint_mm), args.steps or EVAL_STEPS,
                              args.neighbours)
    print(format_scores(scores, args.style))
    best = scores[0]
    if not best.qualifies:
        print("npst eval select: no candidate is within the content limits; nothing installed", file=sys.stderr)
        return 1
    print(f"best: {best.name}")
    if args.install:
        source = Path(best.name)
        args.install.mkdir(parents=True, exist_ok=True)
        target = args.install / f"{args.style}.pt"
        shutil.copyfile(source, target.with_suffix(".pt.tmp"))
        target.with_suffix(".pt.tmp").replace(target)
        meta_path = source.with_suffix(".json")
        meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
        meta.pop("evaluation", None)  # measured for the file it was; `npst eval styles --update-metadata` re-measures
        meta["selection"] = {"candidates": len(scores), "chosen": source.name,
                             "validation_recognised": round(best.recognised, 4),
                             "validation_recognised_with_neighbours": round(best.smoothed, 4),
                             "validation_content_mean_mm": round(best.content_mean_mm, 2),
                             "validation_endpoint_mm": round(best.endpoint_mm, 2)}
        target.with_suffix(".json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        print(f"installed {target}")
    return 0
