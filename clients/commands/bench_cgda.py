"""`npst bench cgda`: reproduce the CGDA/OET thesis tables on the TEO sim, thesis numbers beside ours.

The ``bench`` parent command belongs elsewhere; it wires this target with :func:`add_arguments` and
:func:`run`. Every episode plans with mental executions on their own MuJoCo data and then executes on a
separate, physically simulated TEO (Ruckig-smoothed, 1 kHz), whose real tool path paints the wall.

Tables (thesis values as the issues quote them; "n/a (not in the issue)" where they quote none):
- Table 4, paint, IET with SST / PSO / AFFG-PSO / FI-PSO: evaluations, discrepancy, painted %;
- Table 3, wax (x, y, z on a 30 cm circle), IET with the four optimisers;
- Tables 5-8, the constraint sweeps (wax and paint, spatial and velocity), :mod:`bench_cgda_sweeps`;
- Table 9, paint, FTE / IE / IET / OET: evaluations, discrepancy, RIT (planning + motion), painted %;
- a collaborative OET run (a simulated person paints random cells between waypoints);
- with ``--data``, the generalization of the real demonstrations (D_time, n) and OET against it;
- Table 10, iron, FTE / IET / OET with real contact force, :mod:`bench_cgda_iron`;
- the GMR baseline beside CGDA on paint and iron, :mod:`bench_cgda_gmr`.

Every row of Tables 3, 4 and 9 prints the thesis' cells beside ours (:mod:`bench_cgda_thesis`); a cell
that no issue quotes prints as "n/a (not in the issue)". Ours are mean ± sd over the repetitions shown.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np

from clients.commands import bench_cgda_common, bench_cgda_thesis
from clients.commands.bench_cgda_common import (
    FigureRecording,
    Row,
    Teo,
    log_rows,
    oet_episodes,
    offline_episodes,
    planning_line,
    print_table,
    stats,
    thesis_cell,
)
from clients.commands.bench_cgda_thesis import DEMONSTRATIONS, legend
from policies.cgda.config import CgdaConfig, CollaboratorConfig, GeneralizationConfig
from policies.cgda.demonstrations import DemonstrationsMissing, load_demonstrations
from policies.cgda.experiments import EpisodeResult
from policies.cgda.generalization import generalize
from policies.cgda.iron import load_iron_demonstrations
from policies.cgda.optimizers import OPTIMIZERS
from policies.cgda.paint import PaintWall
from policies.cgda.wax import WaxCircle, wax_optimizer

DEFAULT_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "cgda-icra2018"

OPTIMIZER_LABELS = {"sst": "SST", "pso": "PSO", "affg_pso": "AFFG-PSO", "fi_pso": "FI-PSO"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (about a minute)")
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA,
                        help="folder of the cgda-icra2018 demonstrations (skipped when absent)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first repetition")
    parser.add_argument("--record", type=Path, metavar="FILE.rrd",
                        help="also write the thesis' figures (evaluations per goal, features per strategy, GMR) "
                             "as Rerun time series")
    parser.add_argument("--repetitions", type=int, default=0, help="override the repetition count of every table")
    parser.add_argument("--tables", default="4,3,5,6,7,8,9,collab,data,10,gmr",
                        help="comma-separated subset of: 4, 3, 5, 6, 7, 8, 9, collab, data, 10, gmr")


# -- set-up ------------------------------------------------------------------------------------------


def _painted(results: list[EpisodeResult]) -> list[float]:
    return [float(r.final[0]) for r in results]


def _paint_rows(rows: list[Row]) -> list[list[str]]:
    out = []
    for row in rows:
        label = OPTIMIZER_LABELS.get(row.label, row.label)
        thesis = partial(bench_cgda_thesis.cell, "4", label)
        out.append([label, str(len(row.results)),
                    stats([r.evaluations for r in row.results], 0), thesis("evaluations"),
                    stats([r.discrepancy for r in row.results], 2), thesis("discrepancy"),
                    stats(_painted(row.results), 1), thesis("painted"),
                    f"{row.seconds / max(1, len(row.results)):.2f}"])
    return out


PAINT_HEADER = ["optimizer", "reps", "evaluations", "thesis", "discrepancy [%]", "thesis", "painted [%]", "thesis",
                "s/run"]


def table_paint(teo: Teo, config: CgdaConfig, reps: int, seed: int) -> list[Row]:
    wall = PaintWall(config.paint)
    rows = [offline_episodes(teo, wall, wall.action(), config, "iet", name, config.optimizer.stop, reps, seed,
                             wall.centres) for name in OPTIMIZERS]
    log_rows("table4_paint", rows)
    print_table(f"Table 4 - paint, IET (executed; {reps} repetitions)", PAINT_HEADER, _paint_rows(rows))
    print(legend("4"))
    sst = rows[0].results
    print(f"  SST per run: evaluations max {max(r.evaluations for r in sst)}, painted min "
          f"{min(_painted(sst)):.1f} %; targets: painted >= 94.4 % on average with no more evaluations than the "
          "thesis' 539")
    return rows


def table_wax(teo: Teo, config: CgdaConfig, reps: int, seed: int) -> list[Row]:
    wax = WaxCircle(config.wax)
    config = replace(config, optimizer=wax_optimizer(config.optimizer, config.wax))
    rows, episodes = [], []
    for name in OPTIMIZERS:
        row = offline_episodes(teo, wax, wax.action(), config, "iet", name, config.optimizer.stop, reps, seed)
        episodes.append(row)
        errors = [float(np.max(np.linalg.norm(r.features - wax.action().goals, axis=1))) * 100 for r in row.results]
        thesis = partial(bench_cgda_thesis.cell, "3", OPTIMIZER_LABELS[name])
        rows.append([OPTIMIZER_LABELS[name], str(reps), stats([r.evaluations for r in row.results], 0),
                     thesis("evaluations"), stats([r.discrepancy * 100 for r in row.results], 2),
                     thesis("discrepancy"), stats(errors, 2), f"{row.seconds / reps:.2f}"])
    print_table(f"Table 3 - wax, IET, {wax.config.goals} goals on a {wax.config.diameter * 100:.0f} cm circle "
                 f"(executed; {reps} repetitions)",
                 ["optimizer", "reps", "evaluations", "thesis", "discrepancy [cm]", "thesis",
                  "worst goal error [cm] (ours only)", "s/run"], rows)
    print(legend("3"))
    log_rows("table3_wax", episodes, feature_names=("x", "y", "z"), goals=wax.action().goals)
    return episodes


def table_strategies(teo: Teo, config: CgdaConfig, reps: int, seed: int) -> list[Row]:
    wall = PaintWall(config.paint)
    action = wall.action()
    fte_stop = replace(config.optimizer.stop, max_generations=config.strategy.fte_max_generations)
    rows = [replace(offline_episodes(teo, wall, action, config, "fte", "sst", fte_stop, reps, seed, wall.centres),
                    label="FTE"),
            replace(offline_episodes(teo, wall, action, config, "ie", "sst", config.optimizer.stop, reps, seed,
                                     wall.centres), label="IE (extra)"),
            replace(offline_episodes(teo, wall, action, config, "iet", "sst", config.optimizer.stop, reps, seed,
                                     wall.centres), label="IET"),
            replace(oet_episodes(teo, wall, action, config, reps, seed), label="OET")]
    log_rows("table9_paint", rows, feature_names=("painted",), goals=action.goals)
    out = []
    for row in rows:
        thesis = partial(bench_cgda_thesis.cell, "9", row.label)
        planning = [p for r in row.results for p in r.planning_s]
        motion = [m for r in row.results for m in r.motion_s]
        if row.label == "OET":
            rit = f"{np.median(planning) * 1e3:.1f} ms + {np.mean(motion):.2f} s"
        else:  # offline: the whole plan first, then the motions back to back
            rit = f"{np.mean(planning):.2f} s once + {np.mean(motion):.2f} s"
        out.append([row.label, str(len(row.results)), stats([r.evaluations for r in row.results], 0),
                    thesis("evaluations"), stats([r.discrepancy for r in row.results], 2), thesis("discrepancy"),
                    rit, thesis("rit"), stats(_painted(row.results), 1), thesis("painted"),
                    stats([r.waypoints for r in row.results], 1)])
    print_table(f"Table 9 - paint strategies with SST (executed; {reps} repetitions). RIT = planning (median per "
                 "waypoint for OET) + motion (mean per waypoint, simulated seconds)",
                 ["strategy", "reps", "evaluations", "thesis", "discrepancy [%]", "thesis", "RIT", "thesis",
                  "painted [%]", "thesis", "waypoints"], out)
    print(legend("9"))
    oet = rows[-1]
    print(f"  OET planning per waypoint: {planning_line(oet.results)}; targets: painted >= 94 % (mean "
          f"{np.mean(_painted(oet.results)):.1f} %), planning p90 <= 20 ms")
    return rows


def table_collaboration(teo: Teo, config: CgdaConfig, reps: int, seed: int, collaborator: CollaboratorConfig) -> None:
    wall = PaintWall(config.paint)
    row = oet_episodes(teo, wall, wall.action(), config, reps, seed, collaborator)
    log_rows("collaborative_paint", [row], feature_names=("painted",))
    rows = []
    for i, r in enumerate(row.results):
        rows.append([str(seed + i), f"{r.final[0]:.1f}", str(r.collaborator_cells), str(r.waypoints), str(r.wasted),
                     str(r.evaluations), f"{np.median(r.planning_s) * 1e3:.1f} ms",
                     f"{np.mean(r.motion_s):.2f} s" if r.motion_s else "-", r.reason])
    finished = sum(r.final[0] >= 100.0 - 1e-9 for r in row.results)
    print_table(f"Collaborative paint, OET + a simulated collaborator (p = {collaborator.probability} per waypoint, "
                 f"1-{collaborator.max_cells} cells, from waypoint {collaborator.first_step})",
                 ["seed", "painted [%]", "by collaborator", "robot waypoints", "wasted", "evaluations",
                  "median planning", "mean motion", "end"], rows)
    print(f"  wall finished {finished}/{len(row.results)} times (target: every time); wasted waypoints in total "
          f"{sum(r.wasted for r in row.results)}")


def table_data(teo: Teo, config: CgdaConfig, data: Path, reps: int, seed: int) -> list[float] | None:
    """The generalization of the real demonstrations, and OET against the paint one; the painted %."""
    try:
        paint = load_demonstrations(data, "paint")
        iron = load_iron_demonstrations(data)
    except (DemonstrationsMissing, OSError) as error:
        print(f"\nDemonstrations: skipped ({error}); pass --data DIR to the cgda-icra2018 folder")
        return None
    paint_action = generalize(paint, config.generalization)
    iron_action = generalize(iron, GeneralizationConfig(t_min_s=DEMONSTRATIONS["iron"]["t_min"]))
    rows = [["paint", str(len(paint)), f"{paint_action.d_time:.1f}", thesis_cell(DEMONSTRATIONS["paint"]["d_time"]),
             f"{config.generalization.t_min_s:g}", str(paint_action.n), str(DEMONSTRATIONS["paint"]["n"])],
            ["iron (arm + jr3)", str(len(iron)), f"{iron_action.d_time:.1f}", thesis_cell(DEMONSTRATIONS["iron"]["d_time"]),
             f"{DEMONSTRATIONS['iron']['t_min']:g}", str(iron_action.n), str(DEMONSTRATIONS["iron"]["n"])]]
    print_table(f"Generalization of the real demonstrations ({data})",
                 ["action", "demos", "D_time [s]", "thesis", "T_min [s]", "n", "thesis"], rows)
    wall = PaintWall(config.paint)
    half_cell = 100.0 / wall.cell_count / 2
    oet = replace(config.oet, goal_tolerance=half_cell)
    through_end = paint_action.through_end()
    row = oet_episodes(teo, wall, through_end, replace(config, oet=oet), reps, seed,
                       stop=replace(config.optimizer.stop, tolerance=half_cell))
    log_rows("demonstrated_paint", [row], feature_names=("painted",), goals=through_end.goals)
    print(f"  OET against the demonstrations' generalized paint trajectory (n = {paint_action.n} goals, then where the "
          f"demonstrations ended, {through_end.goals[-1, 0]:.1f} %; a goal counts as met within half a cell): painted "
          f"{stats(_painted(row.results))} %, evaluations {stats([r.evaluations for r in row.results], 0)}, discrepancy "
          f"{stats([r.discrepancy for r in row.results], 2)}, waypoints {stats([r.waypoints for r in row.results])}; "
          f"planning {planning_line(row.results)}")
    return _painted(row.results)


def table_iron_run(teo: Teo, config: CgdaConfig, data: Path, reps: int, seed: int):
    """Table 10; (the iron bench, the action, the episodes by strategy)."""
    from clients.commands.bench_cgda_iron import IronBench, table_iron

    bench = IronBench.build(config)
    try:
        action, source = bench.demonstrated(data), "the 4 demonstrations generalized"
    except (DemonstrationsMissing, OSError) as error:
        print(f"\nIron demonstrations: skipped ({error}); Table 10 runs on the built-in descend-press-ascend action")
        action, source = bench.task.action(), "built-in action"
    return bench, action, table_iron(bench, action, reps, seed, teo.motion, source)


def table_gmr(teo: Teo, config: CgdaConfig, data: Path, paint_oet: list[float] | None, iron) -> None:
    """The GMR baseline beside CGDA (OET) on the same demonstrations and the same simulated TEO."""
    from clients.commands.bench_cgda_gmr import THESIS_GMR, discrepancy_at_goals, gmr_iron, gmr_paint
    from clients.commands.bench_cgda_iron import IronBench

    began = time.perf_counter()
    try:
        paint = gmr_paint(teo, config, data)
        bench = iron[0] if iron else IronBench.build(config)
        action = bench.demonstrated(data)
        ironing, peak = gmr_iron(bench, data, action, teo.motion)
    except (DemonstrationsMissing, OSError) as error:
        print(f"\nGMR baseline: skipped ({error}); it needs the demonstrations (--data)")
        return
    oet_iron = iron[2]["OET"] if iron else []
    force_scale = config.iron.force_scale
    figures = bench_cgda_common.figures
    if figures is not None:
        for axis, name in enumerate("xyz"):
            figures.series(f"figures/gmr/paint/regressed/{name}", "sample", paint.positions[:, axis])
            figures.series(f"figures/gmr/iron/regressed/{name}", "sample", ironing.positions[:, axis])
            figures.series(f"figures/gmr/iron/executed/{name}", "sample", ironing.features[:, axis])
        figures.series("figures/gmr/paint/executed/painted", "sample", paint.features[:, 0])
        figures.series("figures/gmr/iron/executed/force", "sample", ironing.features[:, 3] * config.iron.force_scale)
        figures.series("figures/gmr/iron/regressed/force", "sample", ironing.regressed_force)
    rows = [["paint", f"K = {config.gmr.paint_components}", f"{paint.features[-1, 0]:.1f} % painted",
             f"{THESIS_GMR['paint']:.2f} %", f"{stats(paint_oet)} % painted (OET)" if paint_oet else "-", "-"],
            ["iron", f"K = {config.gmr.iron_components}",
             f"peak {peak:.1f} N, at samples {ironing.features[:, 3].max() * force_scale:.1f} N",
             "close to 0 N",
             f"peak {stats([e.peak_force for e in oet_iron])} N (OET)" if oet_iron else "-",
             f"{discrepancy_at_goals(ironing, action.goals, action.nodes):.2f} vs OET "
             f"{stats([e.result.discrepancy for e in oet_iron], 2)}" if oet_iron else "-"]]
    print_table(f"GMR baseline (GMM by EM over time + features, conditioned on time, {config.gmr.samples} "
                 f"positions by IK through the simulated TEO; {time.perf_counter() - began:.1f} s)",
                 ["task", "GMM", "GMR (ours)", "thesis GMR", "CGDA (ours, this run)", "discrepancy at the goals"],
                 rows)
    print(f"  EM: paint {paint.mixture.iterations} iterations, iron {ironing.mixture.iterations}; position-only "
          "imitation does not press (its force is regressed, but only positions can be commanded)")


def reachability(teo: Teo, config: CgdaConfig) -> None:
    wall = PaintWall(config.paint)
    points, _ = teo.simulator.workspace_samples(5.0)
    distance = np.linalg.norm(points[:, None, :] - wall.centres[None], axis=2).min(axis=0)
    unreachable = wall.unreachable(points)
    print(f"Reachability (searched box [{teo.config.search_lower_deg:g}, {teo.config.search_upper_deg:g}] deg, "
          f"5 deg grid): closest tool approach per cell [m] {np.array2string(distance, precision=3)}; "
          f"threshold {wall.config.threshold} m; "
          + ("every cell is paintable" if not unreachable else f"NOT paintable: cells {unreachable}"))


def run(args: argparse.Namespace) -> int:
    if args.record is None:
        return run_tables(args)
    bench_cgda_common.figures = FigureRecording(args.record)
    try:
        return run_tables(args)
    finally:
        bench_cgda_common.figures.close()
        bench_cgda_common.figures = None
        print(f"figures written to {args.record}")


def run_tables(args: argparse.Namespace) -> int:
    config = CgdaConfig()
    teo = Teo.build()
    quick = bool(args.quick)
    reps = args.repetitions or (2 if quick else 10)
    heavy = args.repetitions or (1 if quick else 10)  # wax, constraints and FTE take longest
    tables = {t.strip() for t in str(args.tables).split(",") if t.strip()}
    seed = int(args.seed)
    began = time.perf_counter()
    print(f"npst bench cgda: {'quick' if quick else 'full'} run, seed {seed}; episodes plan on mental executions, then "
          "execute on the physically simulated TEO (Ruckig, 1 kHz)")
    reachability(teo, config)
    if "4" in tables:
        table_paint(teo, config, reps, seed)
    if "3" in tables:
        table_wax(teo, config, heavy, seed)
    for number in ("5", "6", "7", "8"):
        if number in tables:
            from clients.commands.bench_cgda_sweeps import table_sweep

            table_sweep(number, teo, config, heavy, seed)
    if "9" in tables:
        table_strategies(teo, config, heavy if quick else reps, seed)
    if "collab" in tables:
        table_collaboration(teo, config, 3 if quick and not args.repetitions else reps, seed, CollaboratorConfig())
    paint_oet = iron = None
    if "data" in tables:
        paint_oet = table_data(teo, config, Path(args.data), 1 if quick and not args.repetitions else reps, seed)
    if "10" in tables:
        iron = table_iron_run(teo, config, Path(args.data), 3 if not args.repetitions else reps, seed)
    if "gmr" in tables:
        table_gmr(teo, config, Path(args.data), paint_oet, iron)
    print(f"\ndone in {time.perf_counter() - began:.1f} s")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="npst bench cgda", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
