"""A seeded OET run is reproducible to the evaluation: speeding up the mental executions, the task's
features or the SST optimiser must not change which candidates are drawn or what they score.

The figures were recorded from the planner before its performance work; any change to the random
draws, to the order of the evaluations or to the arithmetic of a fitness changes them.
"""

from dataclasses import replace

import numpy as np
import pytest

from clients.commands.bench_cgda_common import Teo
from clients.commands.bench_cgda_iron import IronBench
from policies.cgda.config import OetConfig, StopConfig
from policies.cgda.experiments import run_oet
from policies.cgda.mental import MentalExecutor
from policies.cgda.oet import OetPlanner
from policies.cgda.optimizers import make_optimizer
from policies.cgda.paint import PaintWall


@pytest.fixture(scope="module")
def teo():
    return Teo.build()


def test_a_seeded_iron_oet_run_gives_the_recorded_evaluations_and_fitness(teo):
    bench = IronBench.build()
    action = bench.task.action()
    _, goal_stop = bench.stops(action.n)
    rng = np.random.default_rng(0)
    # the first populations as they were drawn when these figures were recorded: the joints + uniform
    oet = replace(bench.oet_config(), seed_spread=0.0)
    planner = OetPlanner(MentalExecutor(bench.simulator, bench.task), action,
                         make_optimizer(bench.config.optimizer, "sst"), goal_stop, oet, rng)
    result = run_oet(planner, bench.world(action, teo.motion))
    # Recorded with eleven waypoints; since the final goal ends once no candidate gets closer to it by more
    # than the goal tolerance, the run stops after the seventh, its draws up to there unchanged.
    recorded_evaluations = [130, 330, 230, 180, 300, 420, 260, 140, 90, 140, 270]
    recorded_fitness = [0.029809000140628615, 0.03279922145274437, 0.015583032770406319, 0.08885664762524781,
                        0.04304610103784441, 0.06092021550174415, 0.03648325418521479, 0.06872865041545777,
                        0.06874650969384462, 0.06011372845096021, 0.016048135545971308]
    assert result.goal_evaluations == recorded_evaluations[:7]
    assert [s.fitness for s in planner.history] == pytest.approx(recorded_fitness[:7], rel=1e-12)
    assert planner.status.reason == "final goal, as close as reachable"
    assert result.evaluations == 1990
    assert result.discrepancy == pytest.approx(0.3781763996185965, rel=1e-12)


def test_a_seeded_paint_oet_run_gives_the_recorded_evaluations(teo):
    wall = PaintWall()
    planner = OetPlanner(MentalExecutor(teo.simulator, wall), wall.action(), make_optimizer(), StopConfig(),
                         OetConfig(), np.random.default_rng(0))
    result = run_oet(planner, teo.world(wall, wall.centres))
    assert result.goal_evaluations == [43, 34, 2, 26, 5, 15, 4, 6, 5, 8, 2, 24, 3, 64, 3, 112]
    assert result.evaluations == 356 and result.discrepancy == 0.0
