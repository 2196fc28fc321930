"""Several policy files per style (training seeds, or snapshots): each judged and measured alone, then
reported as mean ± sd per style, with the median seed's verdict (not only the best one's).

A seed's forced choice is made among it and the main evaluation's policies of the other styles (their
runs on the same shapes, through the main evaluation's path); DTW and Laban judge its windows alone.
Seeds are ranked by their judges' mean diagonal, and the median seed is the lower middle one. Equal
means are ordered by file name, and the report names the seeds tied with the median.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from policies.npst3.evaluation.evaluate import policy_runs
from policies.npst3.evaluation.judges import FittedJudges, diagonal, forced_choice_possible, judge_confusion
from policies.npst3.evaluation.motion_targets import MotionFigures, pool
from policies.npst3.networks import Actor
from policies.npst3.style_data import StyleData


def policy_files(folder: str | Path) -> list[Path]:
    """Every ``*.pt`` under ``folder`` (``<style>-seed<N>.pt`` files, or one folder per run), in name order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such folder of policy files")
    files = sorted(folder.rglob("*.pt"))
    if not files:
        raise ValueError(f"{folder}: no policy files (*.pt)")
    return files


def seed_names(folder: str | Path, files: list[Path]) -> dict[str, Path]:
    """Each file by its path under ``folder``: with one folder per run the file names alone repeat."""
    return {str(path.relative_to(folder)): path for path in files}


def group_by_style(policies: dict[str, Actor], styles: tuple[str, ...]) -> dict[str, dict[str, Actor]]:
    """The policies of each of ``styles``, by the style their file records (others are left out)."""
    grouped: dict[str, dict[str, Actor]] = {}
    for name, policy in policies.items():
        style = policy.info.get("style")
        if style in styles:
            grouped.setdefault(style, {})[name] = policy
    return grouped


@dataclass
class SeedResult:
    name: str
    diagonals: dict[str, float]  # per judge, this seed's share recognised as its style
    motion: MotionFigures

    @property
    def judged(self) -> float:
        return float(np.mean(list(self.diagonals.values())))


@dataclass
class StyleSeeds:
    style: str
    seeds: list[SeedResult]

    @property
    def median(self) -> SeedResult:
        ranked = sorted(self.seeds, key=lambda s: (s.judged, s.name))
        return ranked[(len(ranked) - 1) // 2]

    @property
    def tied_with_median(self) -> list[str]:
        """The other seeds whose judges' mean equals the median's: the file-name order chose between them."""
        median = self.median
        return [s.name for s in self.seeds if s is not median and np.isclose(s.judged, median.judged)]

    def spread(self, judge: str) -> tuple[float, float]:
        values = [s.diagonals[judge] for s in self.seeds]
        return float(np.mean(values)), float(np.std(values))


def evaluate_seeds(grouped: dict[str, dict[str, Actor]], style_data: dict[str, StyleData], judges: FittedJudges,
                   reference_windows: dict[str, np.ndarray], shapes: dict[str, np.ndarray],
                   path: str) -> dict[str, StyleSeeds]:
    """``reference_windows``: every judged style's windows from the main evaluation (the same shapes),
    which a seed stands in for in the forced choice."""
    out = {}
    for style, candidates in grouped.items():
        index = judges.styles.index(style)
        results = []
        for name, policy in candidates.items():
            runs = policy_runs(policy, shapes, path)
            diagonals = {}
            for judge_name, judge in judges.judges.items():
                if judge_name == "forced-choice":
                    offered = dict(reference_windows) | {style: runs.windows}
                    if not forced_choice_possible(len(offered)):
                        continue  # no figure to average in
                else:
                    offered = {style: runs.windows}
                matrix = judge_confusion(judge, offered, judges.parameters)
                diagonals[judge_name] = float(diagonal(matrix)[index])
            results.append(SeedResult(name, diagonals, pool(runs.runs, style_data[style].windows)))
        out[style] = StyleSeeds(style, results)
    return out


def format_seeds(seeds: dict[str, StyleSeeds], path: str, judge_target: float = 0.8) -> str:
    if not seeds:
        return ""
    judge_names = list(next(iter(seeds.values())).seeds[0].diagonals)
    lines = [f"Seeds (path {path}): each judge's diagonal as mean ± sd over the files of a style; the median "
             f"seed (by the judges' mean) against the targets",
             f"{'style':8}{'files':>6}" + "".join(f"{n + ' mean±sd':>22}" for n in judge_names)
             + f"{'targets met':>13}  median seed"]
    for style, result in seeds.items():
        cells = "".join(f"{f'{100 * m:.0f} ± {100 * sd:.0f}%':>22}" for m, sd in map(result.spread, judge_names))
        met = [sum(s.motion.checks().values()) for s in result.seeds]
        median = result.median
        misses = [k for k, ok in median.motion.checks().items() if not ok]
        judged = all(v >= judge_target for v in median.diagonals.values())
        verdict = "meets the targets" if not misses and judged else (
            "misses " + ", ".join(misses + ([] if judged else ["judges"])))
        total = len(seeds[style].seeds[0].motion.checks())
        tied = ", ".join(result.tied_with_median)
        tie = f" (tied with {tied}, chosen by file name)" if tied else ""
        lines.append(f"{style:8}{len(result.seeds):>6}{cells}{f'{np.mean(met):.1f} of {total}':>13}  "
                     f"{median.name}{tie}: {verdict}")
    return "\n".join(lines)
