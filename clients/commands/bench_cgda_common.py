"""What the `npst bench cgda` tables share: TEO (its mental simulator and executed worlds through the
daemon's joint executor), episodes, and the printing of numbers beside the thesis'."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from policies.cgda.collaborator import SimulatedCollaborator
from policies.cgda.config import CgdaConfig, CollaboratorConfig, StopConfig
from policies.cgda.constraints import build_constraints
from policies.cgda.experiments import EpisodeResult, run_oet, run_offline
from policies.cgda.generalization import GeneralizedAction
from policies.cgda.mental import MentalExecutor
from policies.cgda.motion import JointMotion, MotionLimits
from policies.cgda.oet import OetPlanner
from policies.cgda.optimizers import make_optimizer
from policies.cgda.paint import PaintWall
from policies.cgda.world import ExecutedWorld
from service.robots.teo import TeoBackend, TeoConfig, TeoMentalSimulator


@dataclass
class Teo:
    config: TeoConfig
    simulator: TeoMentalSimulator

    @classmethod
    def build(cls, config: TeoConfig | None = None) -> Teo:
        config = config or TeoConfig()
        return cls(config, TeoMentalSimulator(config))

    def world(self, task, wall_cells: np.ndarray | None = None) -> ExecutedWorld:
        return ExecutedWorld(self.motion(TeoBackend(self.config, wall_cells)), task)

    def motion(self, robot: TeoBackend) -> JointMotion:
        """The daemon's joint executor (``WaypointStepper``) on ``robot``."""
        indices = self.config.search_indices()
        low, high = self.config.search_box()
        return JointMotion(robot, indices, MotionLimits.of(self.config.limits, indices), low, high)


@dataclass
class Row:
    label: str
    results: list[EpisodeResult]
    seconds: float


def stats(values: list[float], digits: int = 1) -> str:
    values = [v for v in values if v is not None and math.isfinite(v)]
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def thesis_cell(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def print_table(title: str, header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print(f"\n{title}")
    print("  " + "  ".join(h.ljust(w) for h, w in zip(header, widths)))
    print("  " + "  ".join("-" * w for w in widths))
    for r in rows:
        print("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)))



def offline_episodes(teo: Teo, task, action: GeneralizedAction, config: CgdaConfig, strategy: str, optimizer: str,
                     stop: StopConfig, repetitions: int, seed: int, wall_cells: np.ndarray | None = None) -> Row:
    began = time.perf_counter()
    results = []
    constraints = build_constraints(config.constraints, task.bounds())
    for rep in range(repetitions):
        rng = np.random.default_rng(seed + rep)
        executor = MentalExecutor(teo.simulator, task, replace(constraints, rejected=0))
        world = teo.world(task, wall_cells)
        results.append(run_offline(strategy, executor, action, make_optimizer(config.optimizer, optimizer), stop,
                                   rng, world, config.strategy.seeding, config.strategy.seed_spread))
    return Row(optimizer, results, time.perf_counter() - began)


def oet_episodes(teo: Teo, wall: PaintWall, action: GeneralizedAction, config: CgdaConfig, repetitions: int,
                 seed: int, collaborator: CollaboratorConfig | None = None, stop: StopConfig | None = None) -> Row:
    began = time.perf_counter()
    results = []
    constraints = build_constraints(config.constraints, wall.bounds())
    for rep in range(repetitions):
        rng = np.random.default_rng(seed + rep)
        planner = OetPlanner(MentalExecutor(teo.simulator, wall, replace(constraints, rejected=0)), action,
                             make_optimizer(config.optimizer), stop or config.optimizer.stop, config.oet, rng)
        person = SimulatedCollaborator(collaborator, np.random.default_rng(10_000 + seed + rep)) if collaborator else None
        results.append(run_oet(planner, teo.world(wall, wall.centres), person, wall))
    return Row("oet", results, time.perf_counter() - began)



def planning_line(results: list[EpisodeResult]) -> str:
    """Median, p90 and max of OET's planning per waypoint: wall-clock (the thesis' RIT) and the planning
    thread's CPU time (what planning costs, whatever else shares the machine)."""
    wall = np.array([p for r in results for p in r.planning_s]) * 1e3
    cpu = np.array([p for r in results for p in r.planning_cpu_s]) * 1e3
    evaluations = np.array([e for r in results for e in r.goal_evaluations])

    def spread(x: np.ndarray) -> str:
        return f"{np.median(x):.1f} / {np.percentile(x, 90):.1f} / {x.max():.1f} ms" if len(x) else "-"

    return (f"median / p90 / max wall-clock {spread(wall)}, CPU {spread(cpu)}; evaluations per waypoint median "
            f"{np.median(evaluations):.0f}, p90 {np.percentile(evaluations, 90):.0f}")


class FigureRecording:
    """``npst bench cgda --record FILE.rrd``: the thesis' figures as Rerun time series.

    - ``figures/evaluations/<table>/<row>/rep<k>``: evaluations per goal (Figures 8, 10-14), on the
      ``goal`` sequence;
    - ``figures/features/<table>/<row>/<feature>``: the executed features after each waypoint of the
      first repetition, and ``.../generalized/<feature>`` the goals (Figure 17), on ``waypoint``;
    - ``figures/gmr/<task>/...``: the GMR baseline's regressed and executed trajectories (Figures 16
      and 18), on ``sample``.
    """

    def __init__(self, path) -> None:
        import rerun as rr

        self._rr = rr
        self.stream = rr.RecordingStream("npst-bench-cgda")
        self.stream.save(str(path))

    def series(self, entity: str, timeline: str, values) -> None:
        rr = self._rr
        values = np.asarray(values, dtype=float).reshape(-1)
        if values.size:
            self.stream.send_columns(entity, indexes=[rr.TimeColumn(timeline, sequence=np.arange(1, values.size + 1))],
                                     columns=rr.Scalars.columns(scalars=values))

    def rows(self, table: str, rows: list[Row], feature_names: tuple[str, ...] = (), scale=None,
             goals: np.ndarray | None = None) -> None:
        for row in rows:
            label = row.label.split()[0].lower()
            for k, result in enumerate(row.results):
                self.series(f"figures/evaluations/{table}/{label}/rep{k}", "goal", result.goal_evaluations)
            if feature_names and row.results:
                self.features(table, label, row.results[0].features, feature_names, scale)
        if goals is not None and feature_names:
            self.features(table, "generalized", goals, feature_names, scale)

    def features(self, table: str, label: str, features: np.ndarray, names: tuple[str, ...], scale=None) -> None:
        features = np.atleast_2d(features) * (1.0 if scale is None else np.asarray(scale))
        for i, name in enumerate(names):
            self.series(f"figures/features/{table}/{label}/{name}", "waypoint", features[:, i])

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()


figures: FigureRecording | None = None
"""Set by ``npst bench cgda --record FILE.rrd``; the tables log their rows to it."""


def log_rows(table: str, rows: list[Row], **kwargs) -> None:
    if figures is not None:
        figures.rows(table, rows, **kwargs)
