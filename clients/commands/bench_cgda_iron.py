"""`npst bench cgda`'s iron tables: Table 10 (FTE, IET, OET with SST on the generalized demonstrations)
with the peak force against the thesis' ~30 N, on TEO's iron scene (real MuJoCo contact, wrist force
sensor), and the GMR baseline beside CGDA.

Every episode starts from the same pose, above the board at the action's start, and plans with
mental executions (quasi-static pressing model, :mod:`policies.cgda.iron`) before or while the
physically simulated TEO executes through the daemon's joint executor.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from clients.commands.bench_cgda_common import Row, log_rows, planning_line, print_table, stats
from policies.cgda.config import CgdaConfig, GeneralizationConfig, OetConfig, StopConfig
from policies.cgda.experiments import EpisodeResult, run_oet, run_offline
from policies.cgda.generalization import GeneralizedAction, generalize
from policies.cgda.iron import (
    IronTask,
    IronWorld,
    iron_oet,
    iron_optimizer,
    iron_stops,
    joints_for,
    load_iron_demonstrations,
)
from policies.cgda.mental import MentalExecutor
from policies.cgda.oet import OetPlanner
from policies.cgda.optimizers import make_optimizer
from service.robots.teo import TeoBackend, TeoConfig, TeoMentalSimulator

THESIS_TABLE10 = {
    "FTE": {"evaluations": "3010", "discrepancy": "0.70 ± 0.09", "rit": "2481 s"},
    "IET": {"evaluations": "1588 ± 114", "discrepancy": "0.59 ± 0.05", "rit": "30.3 ± 2.7 s"},
    "OET": {"evaluations": "1010 ± 400", "discrepancy": "0.30 ± 0.07", "rit": "1.44 ± 0.16 s"},
}


@dataclass
class IronBench:
    """TEO's iron scene: the configs, one mental simulator, the task and the start pose."""

    teo: TeoConfig
    config: CgdaConfig
    simulator: TeoMentalSimulator
    task: IronTask

    @classmethod
    def build(cls, config: CgdaConfig | None = None, teo: TeoConfig | None = None) -> IronBench:
        config = config or CgdaConfig()
        teo = teo or TeoConfig(scene="iron")
        simulator = TeoMentalSimulator(teo)
        return cls(teo, config, simulator, IronTask.for_teo(config.iron, teo, simulator))

    def generalized(self, data) -> GeneralizedAction:
        """The demonstrations generalized (n by the original rule), in their own frame and units."""
        return generalize(load_iron_demonstrations(data), GeneralizationConfig(t_min_s=self.config.iron.t_min_s))

    def demonstrated(self, data) -> GeneralizedAction:
        """The generalized demonstrations placed on this board (the task's features)."""
        return self.task.place_demonstrated(self.generalized(data))

    def start_joints(self, action: GeneralizedAction) -> np.ndarray:
        return joints_for(self.simulator, action.start[:3])

    def world(self, action: GeneralizedAction, motion_factory) -> IronWorld:
        robot = TeoBackend(self.teo)
        q = robot.full_targets(self.start_joints(action))
        robot.reset(q)
        motion = motion_factory(robot)
        motion.hold(q)
        return IronWorld(motion, self.task)

    def stops(self, n: int) -> tuple[StopConfig, StopConfig]:
        return iron_stops(self.config.iron, n)

    def oet_config(self) -> OetConfig:
        return iron_oet(self.config.iron, self.config.oet)


@dataclass
class IronEpisode:
    result: EpisodeResult
    peak_force: float
    forces: np.ndarray
    """(k,) the perceived force after each executed waypoint."""


def iron_episodes(bench: IronBench, action: GeneralizedAction, strategy: str, repetitions: int, seed: int,
                  motion_factory) -> list[IronEpisode]:
    fte_stop, goal_stop = bench.stops(action.n)
    out = []
    for rep in range(repetitions):
        rng = np.random.default_rng(seed + rep)
        executor = MentalExecutor(bench.simulator, bench.task)
        world = bench.world(action, motion_factory)
        optimizer = make_optimizer(iron_optimizer(bench.config.optimizer, bench.config.iron), "sst")
        if strategy == "oet":
            planner = OetPlanner(executor, action, optimizer, goal_stop, bench.oet_config(), rng)
            result = run_oet(planner, world)
        else:
            result = run_offline(strategy, executor, action, optimizer, fte_stop if strategy == "fte" else goal_stop,
                                 rng, world, seeding="around", seed_spread=bench.config.iron.seed_spread)
        forces = result.features[:, 3] * bench.config.iron.force_scale
        out.append(IronEpisode(result, world.peak_force, forces))
    return out


def table_iron(bench: IronBench, action: GeneralizedAction, reps: int, seed: int, motion_factory,
               source: str) -> dict[str, list[IronEpisode]]:
    rows, episodes = [], {}
    for label, strategy in (("FTE", "fte"), ("IET", "iet"), ("OET", "oet")):
        runs = iron_episodes(bench, action, strategy, reps, seed, motion_factory)
        episodes[label] = runs
        results = [e.result for e in runs]
        planning = [p for r in results for p in r.planning_s]
        motion = [m for r in results for m in r.motion_s]
        if strategy == "oet":
            rit = f"{np.median(planning) * 1e3:.1f} ms + {np.mean(motion):.2f} s"
        else:
            rit = f"{np.mean(planning):.2f} s once + {np.mean(motion):.2f} s"
        thesis = THESIS_TABLE10[label]
        rows.append([label, stats([r.evaluations for r in results], 0), thesis["evaluations"],
                     stats([r.discrepancy for r in results], 2), thesis["discrepancy"], rit, thesis["rit"],
                     stats([e.peak_force for e in runs], 1), stats([float(e.forces.max()) for e in runs], 1),
                     stats([r.waypoints for r in results], 1)])
    print_table(f"Table 10 - iron ({source}; n = {action.n}), SST, executed on TEO with real contact "
                f"({reps} repetitions). RIT = planning (median per goal for OET) + motion (mean per waypoint)",
                ["strategy", "evaluations", "thesis", "discrepancy", "thesis", "RIT", "thesis",
                 "peak force [N]", "at waypoints [N]", "waypoints"], rows)
    log_rows("table10_iron", [Row(label, [e.result for e in runs], 0.0) for label, runs in episodes.items()],
             feature_names=("x", "y", "z", "force"), scale=[1.0, 1.0, 1.0, bench.config.iron.force_scale],
             goals=action.goals)
    goal_force = float(np.max(action.goals[:, 3])) * bench.config.iron.force_scale
    print(f"  target force about {bench.config.iron.target_force:g} N (the generalized goals peak at "
          f"{goal_force:.1f} N); OET planning per goal: {planning_line([e.result for e in episodes['OET']])} "
          "(target <= 20 ms)")
    print(f"  OET planning cost: {cpu_per_evaluation_us([e.result for e in episodes['OET']]):.0f} us CPU per "
          f"evaluation; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs (planning times grow with "
          "what else the machine runs)")
    return episodes


def cpu_per_evaluation_us(results: list[EpisodeResult]) -> float:
    """The planning thread's CPU time per mental evaluation (us): the planner's cost whatever the
    evaluation counts, comparable between runs that drew different numbers of candidates."""
    evaluations = sum(sum(r.goal_evaluations) for r in results)
    cpu = sum(sum(r.planning_cpu_s) for r in results)
    return cpu / evaluations * 1e6 if evaluations else float("nan")
