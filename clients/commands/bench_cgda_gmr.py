"""`npst bench cgda`'s GMR baseline (Calinon et al.) beside CGDA: a GMM over time and the end
effector's position (and force, for iron), conditioned on time, executed by IK through the same
simulated TEO, one regressed position after another, with the daemon's joint executor.

Paint: the demonstrations painted with TEO's left arm; they are mirrored onto the right arm (y -> -y)
and shifted so that their first sample, the arm hanging at rest, is the brush's tip at rest. Iron: the
demonstrations placed on the board as CGDA's generalization is (lowest z on the board). Position-only
imitation: the force dimension of the iron mixture is regressed but cannot be commanded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from policies.cgda.config import CgdaConfig
from policies.cgda.demonstrations import load_demonstrations
from policies.cgda.dtw import dtw
from policies.cgda.features import FeatureTrajectory
from policies.cgda.gmr import GaussianMixture, time_feature_data
from policies.cgda.iron import joints_for, load_iron_demonstrations
from policies.cgda.paint import PaintWall

THESIS_GMR = {"paint": 43.75}
LEFT_ARM_STREAM = "teo/leftArm"


@dataclass
class GmrRun:
    positions: np.ndarray
    """(samples, 3) the regressed positions, in the world frame."""
    features: np.ndarray
    """(samples, m) the executed features after each regressed position."""
    mixture: GaussianMixture
    regressed_force: np.ndarray | None = None
    """Iron: the force the mixture regresses (N), which position-only execution cannot command."""


def mirrored_paint_demonstrations(data, rest_tool: np.ndarray) -> list[FeatureTrajectory]:
    out = []
    for demo in load_demonstrations(data, "paint", LEFT_ARM_STREAM, columns=[0, 1, 2]):
        values = demo.values * [1.0, -1.0, 1.0]
        out.append(FeatureTrajectory(demo.times, values - values[0] + rest_tool, demo.name))
    return out


def execute_positions(world, simulator, positions: np.ndarray) -> np.ndarray:
    """IK each position (warm-started from the last), execute it; the features after each."""
    guess, features = None, []
    for point in positions:
        guess = joints_for(simulator, point, guess)
        features.append(world.execute(guess).features_after)
    return np.array(features)


def gmr_paint(teo, config: CgdaConfig, data) -> GmrRun:
    wall = PaintWall(config.paint)
    world = teo.world(wall, wall.centres)
    demos = mirrored_paint_demonstrations(data, world.robot.tool_position())
    gmr = config.gmr
    mixture = GaussianMixture.fit(time_feature_data(demos), gmr.paint_components, gmr.iterations, gmr.tolerance,
                                  gmr.regularization)
    positions = mixture.regress(np.linspace(0.0, 1.0, gmr.samples))
    return GmrRun(positions, execute_positions(world, teo.simulator, positions), mixture)


def gmr_iron(bench, data, action, motion_factory) -> tuple[GmrRun, float]:
    """(the run, its peak force) on the iron scene, placed on the board as CGDA's ``action`` was."""
    demos = load_iron_demonstrations(data)
    gmr = bench.config.gmr
    mixture = GaussianMixture.fit(time_feature_data(demos), gmr.iron_components, gmr.iterations, gmr.tolerance,
                                  gmr.regularization)
    regressed = mixture.regress(np.linspace(0.0, 1.0, gmr.samples))
    positions = regressed[:, :3] + bench.task.demo_shift(bench.generalized(data))[:3]
    world = bench.world(action, motion_factory)
    features = execute_positions(world, bench.simulator, positions)
    return GmrRun(positions, features, mixture, regressed[:, 3]), world.peak_force


def at_goals(run: GmrRun, nodes: np.ndarray) -> np.ndarray:
    """The executed features at the goals' normalised times (the nearest regressed sample)."""
    times = np.linspace(0.0, 1.0, len(run.features))
    return run.features[[int(np.argmin(np.abs(times - t))) for t in nodes]]


def discrepancy_at_goals(run: GmrRun, goals: np.ndarray, nodes: np.ndarray) -> float:
    return dtw(at_goals(run, nodes), goals)
