"""Episodes of the benchmark: an offline strategy (plan, then execute) or the OET loop, on an executed
world, with the measures the thesis reports (evaluations, DTW discrepancy, RIT, final features)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from policies.cgda.collaborator import SimulatedCollaborator
from policies.cgda.config import StopConfig
from policies.cgda.dtw import dtw
from policies.cgda.generalization import GeneralizedAction
from policies.cgda.mental import MentalExecutor, WorldState
from policies.cgda.oet import OetPlanner, run_loop
from policies.cgda.optimizers import Optimizer
from policies.cgda.paint import PaintWall
from policies.cgda.strategies import plan
from policies.cgda.world import ExecutedWorld


@dataclass
class EpisodeResult:
    strategy: str
    evaluations: int
    features: np.ndarray
    """(k, m) the executed features after each waypoint."""
    discrepancy: float
    planning_s: list[float] = field(default_factory=list)
    """Offline: one entry (the whole plan); OET: one per waypoint."""
    motion_s: list[float] = field(default_factory=list)
    wasted: int = 0
    """Executed waypoints after which the features did not change (painted nothing new)."""
    collaborator_cells: int = 0
    reason: str = ""
    final: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """The features perceived at the end (with the collaborator's last cells)."""
    goal_evaluations: list[int] = field(default_factory=list)
    """Evaluations spent on each goal (OET: on each waypoint; FTE: one entry)."""
    planning_cpu_s: list[float] = field(default_factory=list)
    """OET: the planning thread's CPU time per waypoint (``planning_s`` is wall-clock)."""
    forbidden: int = 0
    """Offline: of ``evaluations``, the candidates a constraint forbade (death penalty, not executed)."""

    @property
    def waypoints(self) -> int:
        return len(self.features)

    @property
    def allowed_evaluations(self) -> int:
        """The evaluations of candidates that the constraints allowed: the original code's count for
        constrained runs (its constrained fitness functions count only those)."""
        return self.evaluations - self.forbidden

    @property
    def rit_s(self) -> list[float]:
        if len(self.planning_s) != len(self.motion_s):
            return []
        return [p + m for p, m in zip(self.planning_s, self.motion_s)]


def _discrepancy(features: list[np.ndarray], goals: np.ndarray) -> float:
    return dtw(np.array(features), goals) if features else float("inf")


def run_offline(strategy: str, executor: MentalExecutor, action: GeneralizedAction, optimizer: Optimizer,
                stop: StopConfig, rng: np.random.Generator, world: ExecutedWorld, seeding: str = "none",
                seed_spread: float = 0.0) -> EpisodeResult:
    start = WorldState(world.searched_joints(), world.state)
    trajectory = plan(strategy, executor, action, optimizer, stop, rng, start, seeding, seed_spread)
    features, motions, wasted = [], [], 0
    for waypoint in trajectory.waypoints:
        step = world.execute(waypoint)
        features.append(step.features_after)
        motions.append(step.motion.duration_s)
        wasted += not step.changed
    return EpisodeResult(strategy, trajectory.evaluations, np.array(features), _discrepancy(features, action.goals),
                         [trajectory.planning_s], motions, wasted, final=world.features(),
                         goal_evaluations=list(trajectory.goal_evaluations), forbidden=trajectory.forbidden)


def run_oet(planner: OetPlanner, world: ExecutedWorld, collaborator: SimulatedCollaborator | None = None,
            wall: PaintWall | None = None) -> EpisodeResult:
    """The OET loop on ``world``; with a ``collaborator`` (paint only), cells get painted between steps."""
    features, counts = [], {"wasted": 0, "marked": 0}

    def execute(waypoint: np.ndarray) -> float:
        step = world.execute(waypoint)
        features.append(step.features_after)
        counts["wasted"] += not step.changed
        if collaborator is not None and wall is not None:
            cells = collaborator.visit(planner.status.steps, world.state)
            if cells:
                before = np.count_nonzero(world.state)
                world.update_task(lambda s: wall.mark(s, cells))
                counts["marked"] += int(np.count_nonzero(world.state) - before)
        return step.motion.duration_s

    run_loop(planner, world.perceive, execute)
    final = world.features()
    return EpisodeResult("oet", planner.status.evaluations, np.array(features) if features else final[None],
                         _discrepancy(features, planner.action.goals), list(planner.planning_times()),
                         list(planner.motion_times()), counts["wasted"], counts["marked"], planner.status.reason, final,
                         [s.evaluations for s in planner.history], list(planner.planning_cpu_times()))
