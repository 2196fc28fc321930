"""Tables 13 and 14: the measurements behind ``npst bench npst``, and the thesis' numbers beside them.

For a task, with the Content policy C and the two Style policies S (all trained with one policy seed):

- Content row: C played greedily from each evaluation start; L_style = ||w_C - w_S|| against each style;
- Style rows: S played greedily; L_content = ||q_S - q_C|| per state, averaged over the episode;
- NPST rows: one Algorithm 8 run per seed (``npst_runs`` of them, seeds first_seed...).

The evaluation starts are those of :meth:`CatchGame.evaluation_start` / :meth:`GridWorld.evaluation_start`
for the same seeds in every row. Means and standard deviations are over those seeds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from policies.npst.algorithm8 import Episode, play
from policies.npst.dqn import TrainedPolicy
from policies.npst.networks import weight_distance
from policies.npst.presets import STYLES, Preset
from policies.npst.workers import MapFunction, npst_episodes

# Tables 13 and 14 as the issue quotes them (means over 10 NPST runs); None where the thesis has "-".
# A value is a number, None, or (for Content's L_style) one distance per style.
THESIS: dict[str, dict[str, dict[str, Any]]] = {
    "catch": {
        "Content": {"l_style": (16796, 16809), "l_content": None, "wins": 100},
        "Nervous style": {"l_style": None, "l_content": 1.33, "wins": 0},
        "Fall style": {"l_style": None, "l_content": 0.50, "wins": 0},
        "Nervous NPST": {"l_style": 62.21, "l_content": 0.81, "wins": 70},
        "Fall NPST": {"l_style": 47.91, "l_content": 0.39, "wins": 80},
    },
    "grid": {
        "Content": {"l_style": (1086, 1056), "l_content": None, "steps": 16.0, "wins": 100},
        "Nervous style": {"l_style": None, "l_content": 3.02, "steps": 50, "wins": 0},
        "Fall style": {"l_style": None, "l_content": 10.87, "steps": 50, "wins": 0},
        "Nervous NPST": {"l_style": 715.29, "l_content": 0.07, "steps": 43.6, "wins": 100},
        "Fall NPST": {"l_style": 336.75, "l_content": 1.30, "steps": 34.6, "wins": 40},
    },
}


@dataclass
class Row:
    label: str
    episodes: list[Episode]
    l_style: list[float] | None = None  # Content: one distance per style; NPST: per run
    l_content: list[float] | None = None  # per episode
    seconds: float = 0.0

    @property
    def wins(self) -> list[float]:
        return [100.0 * e.won for e in self.episodes]

    @property
    def steps(self) -> list[float]:
        return [float(e.steps) for e in self.episodes]


@dataclass
class TaskResult:
    task: str
    preset: Preset
    policy_seed: int
    seeds: list[int]
    rows: dict[str, Row] = field(default_factory=dict)
    train_seconds: dict[str, float] = field(default_factory=dict)


def measure(task: str, policies: dict[str, TrainedPolicy], runs: int, first_seed: int = 0,
            keep_frames: int = 0, map_function: MapFunction = map) -> TaskResult:
    """Every row of the task's table; ``keep_frames`` runs per row keep their frames for the recording.

    The NPST runs go through ``map_function`` (:func:`~policies.npst.workers.pool_map`: worker processes).
    """
    content = policies["content"]
    preset = content.preset
    seeds = list(range(first_seed, first_seed + runs))
    result = TaskResult(task, preset, content.seed, seeds,
                        train_seconds={k: v.metadata.get("train_seconds", float("nan")) for k, v in policies.items()})
    began = time.perf_counter()
    episodes = [play(preset, content.net, content.net, s, "Content", i < keep_frames) for i, s in enumerate(seeds)]
    result.rows["Content"] = Row("Content", episodes, [weight_distance(content.net, policies[s].net) for s in STYLES],
                                 None, time.perf_counter() - began)
    for style in STYLES:
        began = time.perf_counter()
        label = f"{style.capitalize()} style"
        episodes = [play(preset, policies[style].net, content.net, s, label, i < keep_frames)
                    for i, s in enumerate(seeds)]
        result.rows[label] = Row(label, episodes, None, [e.mean_content for e in episodes], time.perf_counter() - began)
    for style in STYLES:
        label = f"{style.capitalize()} NPST"
        episodes = npst_episodes(map_function, preset, content.net, policies[style].net, seeds, label, keep_frames)
        result.rows[label] = Row(label, episodes, [e.mean_style for e in episodes], [e.mean_content for e in episodes],
                                 float(np.mean([e.seconds for e in episodes])))
    return result


def targets(result: TaskResult) -> list[tuple[str, bool]]:
    """The issue's targets, each with whether it is met: orderings, and wins at least the thesis'."""
    rows, out = result.rows, []
    content_l_style = rows["Content"].l_style
    assert content_l_style is not None  # measure() gives the Content row one L_style per style
    content_style = dict(zip(STYLES, content_l_style))
    for style in STYLES:
        npst, alone = rows[f"{style.capitalize()} NPST"], rows[f"{style.capitalize()} style"]
        # measure() gives the NPST rows both losses and the style rows L_content
        assert npst.l_content is not None and npst.l_style is not None and alone.l_content is not None
        out.append((f"{style} NPST: L_content {np.mean(npst.l_content):.3g} < the style's {np.mean(alone.l_content):.3g}",
                    np.mean(npst.l_content) < np.mean(alone.l_content)))
        # absolute L_style depends on the parameter count; its ratio to Content's does not
        thesis = THESIS[result.task]
        thesis_ratio = thesis[f"{style.capitalize()} NPST"]["l_style"] / thesis["Content"]["l_style"][STYLES.index(style)]
        ratio = np.mean(npst.l_style) / content_style[style]
        out.append((f"{style} NPST: L_style {np.mean(npst.l_style):.3g} is {ratio:.3f} of Content's {content_style[style]:.3g}"
                    f", at most the thesis' ratio {thesis_ratio:.3f}", ratio <= thesis_ratio))
        thesis_wins = thesis[f"{style.capitalize()} NPST"]["wins"]
        out.append((f"{style} NPST: wins {np.mean(npst.wins):.0f} % >= the thesis' {thesis_wins} %",
                    np.mean(npst.wins) >= thesis_wins))
    return out
