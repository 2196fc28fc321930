"""`npst bench cgda`'s constraint sweeps (thesis Tables 5-8): SST-IET on wax and paint with the spatial
constraint (the task's box dilated by 0.01 ... 0.3 m, or none) and with the velocity constraint (the
largest joint step per waypoint, or none). Each cell is executed on the simulated TEO; the thesis'
value is printed beside ours where the issue quotes it ("n/a (not in the issue)" where it does not)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from clients.commands.bench_cgda_common import Teo, log_rows, offline_episodes, print_table, stats
from clients.commands.bench_cgda_thesis import SWEEP_EVALUATIONS, UNKNOWN
from policies.cgda.config import CgdaConfig
from policies.cgda.paint import PaintWall
from policies.cgda.wax import WaxCircle, wax_optimizer

DILATIONS = (0.01, 0.05, 0.1, 0.2, 0.3, None)
SWEEPS = {
    "5": ("wax", "spatial", DILATIONS),
    "6": ("wax", "velocity", (5, 10, 20, 60, 80, None)),
    "7": ("paint", "spatial", DILATIONS),
    "8": ("paint", "velocity", (20, 60, 80, 100, 120, None)),
}


def constrained(config: CgdaConfig, kind: str, value: float | None) -> CgdaConfig:
    """``config`` with only the ``kind`` constraint at ``value`` (None: no constraint at all)."""
    constraints = replace(config.constraints, spatial=replace(config.constraints.spatial, enabled=False),
                          velocity=replace(config.constraints.velocity, enabled=False))
    if value is not None and kind == "spatial":
        constraints = replace(constraints, spatial=replace(constraints.spatial, enabled=True, dilation=float(value)))
    elif value is not None:
        constraints = replace(constraints, velocity=replace(constraints.velocity, enabled=True,
                                                            max_step_deg=float(value)))
    return replace(config, constraints=constraints)


def table_sweep(number: str, teo: Teo, config: CgdaConfig, reps: int, seed: int) -> None:
    task_name, kind, values = SWEEPS[number]
    thesis = SWEEP_EVALUATIONS[number]
    task: WaxCircle | PaintWall
    if task_name == "wax":
        task = WaxCircle(config.wax)
        config = replace(config, optimizer=wax_optimizer(config.optimizer, config.wax))
        stop, cells = config.optimizer.stop, None
    else:
        task = PaintWall(config.paint)
        stop, cells = config.optimizer.stop, task.centres
    action = task.action()
    rows = []
    for value in values:
        row = offline_episodes(teo, task, action, constrained(config, kind, value), "iet", "sst", stop, reps, seed,
                               cells)
        results = row.results
        if task_name == "wax":
            outcome = stats([float(np.max(np.linalg.norm(r.features - action.goals, axis=1))) * 100 for r in results], 2)
            discrepancy = stats([r.discrepancy * 100 for r in results], 2)
        else:
            outcome = stats([float(r.final[0]) for r in results], 1)
            discrepancy = stats([r.discrepancy for r in results], 2)
        label = "none" if value is None else (f"{value:g} m" if kind == "spatial" else f"{value:g} deg")
        log_rows(f"table{number}_{task_name}_{kind}", [replace(row, label=label.replace(" ", ""))])
        rows.append([label, str(reps), stats([r.evaluations for r in results], 0),
                     stats([r.allowed_evaluations for r in results], 0), thesis.get(value, UNKNOWN).text(),
                     discrepancy, outcome, f"{row.seconds / reps:.2f}"])
    what = ("dilatation of the task's box, checked at each waypoint" if kind == "spatial"
            else "largest joint step per waypoint")
    unit = "[cm]" if task_name == "wax" else "[%]"
    print_table(f"Table {number} - {task_name}, SST-IET with the {kind} constraint ({what}; executed; {reps} "
                f"repetitions)", [kind, "reps", "evaluations", "allowed", "thesis", f"discrepancy {unit}",
                                  "worst goal error [cm]" if task_name == "wax" else "painted [%]", "s/run"], rows)
    print("  evaluations: every candidate, the forbidden ones (death penalty, not executed) included; allowed: only "
          "the candidates the constraint let through, which is all the original code's constrained fitness "
          "functions count (docs/experiments.md)")
