"""``npst eval styles``: the style-fidelity evaluation of the shipped NPST3 policies; ``npst eval select``:
choose one of a style's candidate policies (seeds, snapshots) on the validation shapes; ``npst eval gate``:
whether a candidate set replaces the shipped one, judged on the evaluation shapes.

    npst eval styles [--data DIR] [--weights DIR] [--styles angry happy ...] [--json PATH] [--update-metadata]
                     [--validation] [--path daemon] [--strengths 0.25 0.5 0.75] [--policies DIR] [--record FILE.rrd]
                     [--classifier] [--reward-share] [--closed-set]
    npst eval select --style sad CANDIDATE.pt|DIR ... [--data DIR] [--install WEIGHTS_DIR] [--path smoother]
    npst eval gate CANDIDATE_DIR [--weights DIR] [--data DIR] [--json PATH] [--path smoother]

``--closed-set`` (all three) judges with every window given its nearest style, as before the judges could
answer none, to compare with figures made then.

``npst eval gate`` exits 0 when the candidate set replaces the shipped one, 1 when it does not, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from policies.npst3.evaluation.judges import FittedJudges
    from policies.npst3.style_data import StyleData

log = logging.getLogger(__name__)

DEFAULT_WEIGHTS = Path(__file__).resolve().parents[2] / "policies" / "weights"
EVAL_STYLES = ("happy", "calm", "sad", "angry")  # the order pairs classifier seeds with classes: keep it fixed


def _add_steps_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--steps", type=int, help="length of each content trajectory in 10 Hz samples (default 300)")


def _add_path_argument(parser: argparse.ArgumentParser, default: str) -> None:
    parser.add_argument("--path", choices=("ideal", "smoother", "daemon"), default=default,
                        help="how the targets reach the robot: ideal tracking, the daemon's Ruckig smoother (set-point "
                             "taken as reached), or the daemon's whole path (smoother, IK, the Panda in MuJoCo; slowest)"
                             f" (default {default})")


def _add_closed_set_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--closed-set", action="store_true",
                        help="judges that give every window its nearest style, never none (the judges before "
                             "reject_quantile; for comparing with figures made then)")


def _fit_judges(data: dict[str, StyleData], closed_set: bool) -> FittedJudges:
    """The judges of the takes in ``data``: the committed ones, or their closed-set form."""
    from dataclasses import replace

    from policies.npst3.evaluation.judges import fit_judges
    from policies.npst3.evaluation.parameters import JUDGE_PARAMETERS

    parameters = replace(JUDGE_PARAMETERS, reject_quantile=None) if closed_set else JUDGE_PARAMETERS
    return fit_judges({s: d.windows for s, d in data.items()}, parameters)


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
    _add_path_argument(styles, "smoother")
    styles.add_argument("--rest-fade", action="store_true",
                        help="run the policies with the daemon's rest fade on (policy.rest.enabled: true; off by "
                             "default, as in the daemon)")
    styles.add_argument("--sweep-path", choices=("ideal", "smoother", "daemon"), default="smoother",
                        help="the path for the lower strengths and the --policies seeds (default smoother)")
    styles.add_argument("--strengths", type=float, nargs="*", default=[0.25, 0.5, 0.75],
                        help="lower strengths to evaluate too (default 0.25 0.5 0.75; none: --strengths)")
    styles.add_argument("--policies", type=Path, metavar="DIR",
                        help="several policy files per style (<style>-seed<N>.pt, or one folder per run): "
                             "mean ± sd per style and the median seed's verdict")
    styles.add_argument("--record", type=Path, metavar="FILE.rrd",
                        help="write content, generated motion and the style take side by side for each shape")
    styles.add_argument("--classifier", action="store_true",
                        help="also fit the kinematic classifier, a diagnostic (about half a minute)")
    styles.add_argument("--reward-share", action="store_true",
                        help="each policy's return as a share of the direct optimum of its reward (minutes)")
    _add_closed_set_argument(styles)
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
    _add_path_argument(select, "smoother")
    _add_steps_argument(select)
    _add_closed_set_argument(select)
    select.set_defaults(handler=run_eval_select)

    gate = targets.add_parser("gate", help="whether a candidate set of style policies replaces the shipped set, "
                                           "both judged on the evaluation shapes in one run")
    gate.add_argument("candidate", type=Path,
                      help="folder of <style>.pt files (with their .json); the styles it lacks come from --weights")
    gate.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS, help="the shipped set (default: the tree's)")
    gate.add_argument("--data", type=Path, help="folder of recorded style takes (default: procedural demonstrations)")
    gate.add_argument("--json", type=Path, help="also write both sets' figures and the verdict as JSON here")
    _add_steps_argument(gate)
    _add_path_argument(gate, "smoother")
    _add_closed_set_argument(gate)
    gate.set_defaults(handler=run_eval_gate)
    return styles


def run_eval_styles(args: argparse.Namespace) -> int:
    import torch

    from policies.npst3.evaluation.evaluate import EVAL_STEPS, EvaluationSettings, evaluate_styles
    from policies.npst3.evaluation.report import format_evaluation
    from policies.npst3.evaluation.seeds import evaluate_seeds, format_seeds, group_by_style, policy_files, seed_names
    from policies.npst3.evaluation.shapes import evaluation_shapes
    from policies.npst3.online import PolicyFileError, load_style_policies
    from policies.npst3.policy_file import load_policy
    from policies.npst3.style_data import style_set

    torch.set_num_threads(1)  # the daemon's policy worker runs on one thread too; timings are per step
    if args.validation and args.update_metadata:
        log.error("--update-metadata records the default shapes' figures; drop --validation")
        return 2
    try:
        _check_steps(args.steps)
        steps = args.steps if args.steps is not None else EVAL_STEPS
        settings = EvaluationSettings(steps=steps, path=args.path, sweep_path=args.sweep_path,
                                      strengths=tuple(args.strengths), validation=args.validation,
                                      classifier=args.classifier, seed=args.seed, rest_fade=args.rest_fade)
        if args.record is not None and args.record.suffix != ".rrd":
            raise ValueError(f"--record needs a .rrd file, got {args.record}")
        policies = load_style_policies(args.weights, list(args.styles))
        first = next(iter(policies.values()))
        judged = tuple(dict.fromkeys([*args.styles, *EVAL_STYLES]))  # the judges tell every style from the others
        data = style_set(args.data, first.info["preset"], judged)
        seed_files = policy_files(args.policies) if args.policies is not None else []
        seed_policies = group_by_style({name: load_policy(path) for name, path in
                                        seed_names(args.policies, seed_files).items()}, tuple(args.styles))
        if args.policies is not None and not seed_policies:
            raise ValueError(f"{args.policies}: no policy files of the styles {', '.join(args.styles)}")
    except (PolicyFileError, FileNotFoundError, ValueError) as error:
        log.error("%s", error)
        return 2
    judges = _fit_judges(data, args.closed_set)
    evaluation = evaluate_styles(policies, data, first.info["loss_network"], settings, judges)
    source = f"recorded takes in {args.data}" if args.data else "procedural demonstrations (no --data given)"
    shapes = "validation shapes" if args.validation else "evaluation shapes"
    print(f"demonstrations: {source}; weights: {args.weights}; {shapes}")
    print(format_evaluation(evaluation))
    report = evaluation.to_dict()
    if seed_policies:
        seeds = evaluate_seeds(seed_policies, data, judges, {s: r.windows for s, r in evaluation.runs.items()},
                               settings.shapes(), settings.sweep_path)
        print()
        print(format_seeds(seeds, settings.sweep_path))
        report["seeds"] = {style: [{"name": r.name, "diagonals": r.diagonals, "motion": r.motion.to_dict()}
                                   for r in result.seeds] for style, result in seeds.items()}
    if args.reward_share:
        from policies.npst3.evaluation.reward_share import format_reward_shares, reward_shares

        shares = reward_shares(policies, data, evaluation_shapes(steps))
        print()
        print(format_reward_shares(shares))
        report["reward_share"] = shares if isinstance(shares, str) else {s: vars(v) for s, v in shares.items()}
    if args.record is not None:
        from policies.npst3.evaluation.recording import record_evaluation

        path = record_evaluation(args.record, evaluation.shape_names, evaluation.runs,
                                 {s: data[s].windows for s in policies}, first.info["preset"].style_window_stride)
        print(f"recorded content, generated motion and the style takes to {path}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2) + "\n")
    if args.update_metadata:
        for style, figures in report["figures"].items():
            meta_path = Path(args.weights) / f"{style}.json"
            meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
            meta["evaluation"] = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in figures.items()
                                  if k != "per_shape"} | {
                "demonstrations": source, "path": settings.path,
                "judges": {name: round(float(m[i, i] / max(m[i].sum(), 1e-12)), 4)
                           for name, m in evaluation.judges.items() for i in [evaluation.styles.index(style)]},
                "motion_targets": report["motion"][style]["checks"],
                "command": "npst eval styles" + (f" --data {args.data}" if args.data else "")
                           + f" --steps {steps} --path {settings.path}"}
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
    import shutil

    import torch

    from policies.npst3.evaluation.selection import SelectionLimits, format_scores, score_candidates
    from policies.npst3.evaluation.shapes import EVAL_STEPS
    from policies.npst3.online import PolicyFileError
    from policies.npst3.policy_file import load_policy
    from policies.npst3.style_data import style_set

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
        log.error("%s", error)
        return 2
    judges = _fit_judges(data, args.closed_set)
    scores = score_candidates(candidates, args.style, data, judges, first.info["loss_network"],
                              SelectionLimits(args.max_content_mm, args.max_endpoint_mm), args.steps or EVAL_STEPS,
                              args.neighbours, args.path)
    print(format_scores(scores, args.style))
    best = scores[0]
    if not best.qualifies:
        log.error("no candidate is within the content limits; nothing installed")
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
        meta["selection"] = {"candidates": len(scores), "chosen": source.name, "path": args.path,
                             "validation_recognised": round(best.recognised, 4),
                             "validation_targets_met": best.targets_met,
                             "validation_recognised_with_neighbours": round(best.smoothed, 4),
                             "validation_content_mean_mm": round(best.content_mean_mm, 2),
                             "validation_endpoint_mm": round(best.endpoint_mm, 2)}
        target.with_suffix(".json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        print(f"installed {target}")
    return 0


def run_eval_gate(args: argparse.Namespace) -> int:
    import torch

    from policies.npst3.evaluation.gate import format_gate, gate, judge_sets
    from policies.npst3.evaluation.shapes import EVAL_STEPS, evaluation_shapes
    from policies.npst3.online import PolicyFileError
    from policies.npst3.policy_file import load_policy
    from policies.npst3.style_data import style_set

    torch.set_num_threads(1)
    try:
        _check_steps(args.steps)
        if not args.candidate.is_dir():
            raise ValueError(f"{args.candidate}: not a folder of <style>.pt files")
        brought = [style for style in EVAL_STYLES if (args.candidate / f"{style}.pt").is_file()]
        if not brought:
            raise ValueError(f"{args.candidate}: no policy of any style ({', '.join(f'{s}.pt' for s in EVAL_STYLES)})")
        shipped = {style: load_policy(args.weights / f"{style}.pt") for style in EVAL_STYLES}
        replacements = {style: load_policy(args.candidate / f"{style}.pt") for style in brought}
        for folder, policies in ((args.weights, shipped), (args.candidate, replacements)):
            for style, policy in policies.items():
                if policy.info["style"] != style:
                    raise ValueError(f"{folder}/{style}.pt is a {policy.info['style']} policy")
        data = style_set(args.data, shipped[EVAL_STYLES[0]].info["preset"], EVAL_STYLES)
    except (PolicyFileError, FileNotFoundError, ValueError) as error:
        log.error("%s", error)
        return 2
    judges = _fit_judges(data, args.closed_set)
    shapes = evaluation_shapes(args.steps or EVAL_STEPS)
    scores = dict(zip(("shipped", "candidate"), judge_sets(shipped, replacements, data, judges, shapes, args.path)))
    verdict = gate(scores["shipped"], scores["candidate"])
    source = f"recorded takes in {args.data}" if args.data else "procedural demonstrations (no --data given)"
    quantile = judges.parameters.reject_quantile
    judged = "closed-set judges" if quantile is None else f"open-set judges (reject_quantile {quantile})"
    print(f"demonstrations: {source}; shipped: {args.weights}; candidate: {args.candidate}; evaluation shapes, "
          f"path {args.path}; {judged}")
    print(format_gate(scores["shipped"], scores["candidate"], verdict, brought))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        report = {label: {"diagonals": score.diagonals, "checks": score.checks, "mean": score.mean}
                  for label, score in scores.items()}
        report["verdict"] = {"replaces": verdict.replaces, "reasons": verdict.reasons, "replaced": brought}
        args.json.write_text(json.dumps(report, indent=2) + "\n")
    return 0 if verdict.replaces else 1
