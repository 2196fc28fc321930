"""`npst bench npst`: the discrete NPST (Algorithm 8) on catch-ball and the grid-world, Tables 13 and 14.

The ``bench`` parent command belongs elsewhere; it wires this target with :func:`add_arguments` and
:func:`run` (``--quick`` and ``--seed`` are the bench's shared flags). It trains the policies that are
missing (IRL + DQN, checkpointed under ``--npst-checkpoints``; the ``quick`` preset for ``--quick``,
``fast`` otherwise, or ``--npst-preset``), then prints each table with the thesis' columns beside
ours: mean ± standard deviation over the NPST runs (one evaluation start and one Algorithm 8 run per
seed), the seeds, the policy seed and the preset that produced the numbers, and the issue's targets.
``--record FILE.rrd`` writes the episodes (frames, Q-values of Content and of the acting policy,
losses) and the grid-world's visit heat maps (Figure 23). ``--draw`` has the simulated TEO draw the
first seed's grid paths (Content's and the NPST runs') on its wall and prints the cells it reached.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import time
from pathlib import Path

import numpy as np

TABLE_TITLES = {"catch": "Table 13 - catch-ball", "grid": "Table 14 - grid-world"}
ROW_ORDER = ("Content", "Nervous style", "Fall style", "Nervous NPST", "Fall NPST")
DEFAULT_BOARD_CONFIG = Path(__file__).resolve().parents[2] / "config" / "teo-board.yaml"

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("npst (discrete NPST, Tables 13 and 14)")
    if "--record" not in parser._option_string_actions:  # shared with other bench targets: one --record FILE.rrd
        group.add_argument("--record", type=Path, metavar="FILE.rrd", help="write a Rerun recording of the episodes")
    group.add_argument("--npst-preset", help="policy preset (default: quick with --quick, else fast)")
    group.add_argument("--npst-runs", type=int, help="NPST runs (= evaluation seeds) per row (default: the preset's, 10)")
    group.add_argument("--npst-episodes", type=int, metavar="N",
                       help="Algorithm 8's episodes per NPST run (default: the preset's, 1 as the thesis); G acts, and "
                            "the wins and steps are read, in the last, from the same start each time")
    group.add_argument("--npst-tasks", default="catch,grid", help="comma-separated: catch, grid")
    group.add_argument("--policy-seed", type=int, default=0, help="seed of the trained Content and Style policies")
    group.add_argument("--npst-checkpoints", type=Path, default=Path("checkpoints/npst"))
    group.add_argument("--threads", type=int, default=1, help="torch CPU threads per process (default 1)")
    group.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                       help="worker processes for the trainings and the NPST runs (default: 2, or 1 on one core; "
                            "1: all in this process); the results do not depend on it")
    group.add_argument("--draw", action="store_true",
                       help="grid: the simulated TEO draws the first seed's Content and NPST paths on its wall")
    group.add_argument("--board-config", type=Path, default=DEFAULT_BOARD_CONFIG, metavar="FILE.yaml",
                       help="--draw's board on TEO's wall: cell size, centre, lift, IK (default "
                            "config/teo-board.yaml; its size is the grid game's)")


def _mean_sd(values, digits: int = 2) -> str:
    values = [v for v in (values or []) if v is not None and math.isfinite(v)]
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def _thesis(value, digits: int = 2, unit: str = "") -> str:
    if value is None:
        return "-"
    if isinstance(value, tuple):
        return " / ".join(f"{v:.0f}" for v in value)
    return f"{value:.{digits}f}{unit}"


def format_table(result) -> str:
    from policies.npst.tables import THESIS

    grid = result.task == "grid"
    header = ["actions", "L_style", "thesis", "L_content", "thesis"] + (["steps", "thesis"] if grid else []) + \
        ["wins [%]", "thesis"]
    rows = []
    for label in ROW_ORDER:
        row, thesis = result.rows[label], THESIS[result.task][label]
        if label == "Content":
            l_style = " / ".join(f"{v:.1f}" for v in row.l_style)
        else:
            l_style = _mean_sd(row.l_style)
        cells = [label, l_style, _thesis(thesis["l_style"]), _mean_sd(row.l_content, 3), _thesis(thesis["l_content"])]
        if grid:
            cells += [_mean_sd(row.steps, 1), _thesis(thesis["steps"], 1)]
        cells += [_mean_sd(row.wins, 0), _thesis(thesis["wins"], 0)]
        rows.append(cells)
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    lines = ["  " + "  ".join(h.ljust(w) for h, w in zip(header, widths)),
             "  " + "  ".join("-" * w for w in widths)]
    lines += ["  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(lines)


def describe(result) -> str:
    from policies.npst.presets import changes_from_thesis

    preset = result.preset
    seeds = result.seeds
    changed = changes_from_thesis(preset)
    lines = [f"  every number above: preset '{preset.name}', policy seed {result.policy_seed}, NPST/evaluation seeds "
             f"{seeds[0]}-{seeds[-1]} ({len(seeds)} runs; mean ± sd over them; Content's L_style: against nervous / "
             "fall, one pair of trained policies)"]
    if changed:
        lines.append("  preset differs from the thesis' in: " + ", ".join(f"{k} {v[0]} -> {v[1]}" for k, v in changed.items()))
    npst_seconds = ", ".join(f"{label} {result.rows[label].seconds:.2f} s/run" for label in ("Nervous NPST", "Fall NPST"))
    trained = ", ".join(f"{k} {v:.0f} s" for k, v in result.train_seconds.items())
    lines.append(f"  training (wall time when trained, on a shared machine): {trained}; Algorithm 8: {npst_seconds}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    import torch

    from policies.npst.presets import POLICIES, get_preset
    from policies.npst.recording import NpstRecording
    from policies.npst.workers import job_pool, pool_map, train_missing

    torch.set_num_threads(max(1, args.threads))
    quick = bool(getattr(args, "quick", False))
    preset_name = args.npst_preset or ("quick" if quick else "fast")
    tasks = [t.strip() for t in str(args.npst_tasks).split(",") if t.strip()]
    first_seed = int(getattr(args, "seed", 0) or 0)
    began = time.perf_counter()
    print(f"npst bench npst: {'quick' if quick else 'full'} run, preset '{preset_name}', policy seed {args.policy_seed}, "
          f"first NPST seed {first_seed}; policies missing under {args.npst_checkpoints} are trained first")
    try:
        presets = {task: get_preset(preset_name, task) for task in tasks}
        if args.npst_episodes is not None:
            presets = {task: preset.replace(npst_episodes=args.npst_episodes) for task, preset in presets.items()}
        if getattr(args, "draw", False) and "grid" in presets:  # a bad board file fails now, not after the runs
            from policies.npst.teo_drawing import load_board_config

            grid = presets["grid"]
            load_board_config(args.board_config, rows=grid.height, columns=grid.width)
    except ValueError as error:
        log.error("%s", error)
        return 2
    recording = NpstRecording(args.record) if args.record else None
    try:
        with job_pool(args.jobs, args.threads) as pool:
            if pool is not None:
                started = time.perf_counter()
                print(f"training the missing policies in {args.jobs} worker processes")
                train_missing(pool, [(presets[t], p) for t in tasks for p in POLICIES], args.policy_seed,
                              args.npst_checkpoints)
                print(f"all policies ready in {time.perf_counter() - started:.0f} s")
            for task in tasks:
                measure_task(args, presets[task], first_seed, pool_map(pool), recording)
    finally:
        if recording is not None:
            recording.close()
            print(f"\nrecording: {args.record}")
    print(f"\ndone in {time.perf_counter() - began:.1f} s")
    return 0


def measure_task(args: argparse.Namespace, preset, first_seed: int, map_function, recording) -> None:
    """One task's table (training what is still missing here), its recording and TEO's drawing."""
    from policies.npst.dqn import load_or_train
    from policies.npst.presets import POLICIES
    from policies.npst.recording import visit_counts
    from policies.npst.tables import measure, targets

    task = preset.task
    started = time.perf_counter()
    policies = {p: load_or_train(preset, p, args.policy_seed, args.npst_checkpoints, progress=True)
                for p in POLICIES}
    trained_in = time.perf_counter() - started
    runs = args.npst_runs or preset.npst_runs
    result = measure(task, policies, runs, first_seed, 2 if recording else 0, map_function)
    table = format_table(result)
    print(f"\n{TABLE_TITLES[task]} (policies ready in {trained_in:.0f} s, measured in "
          f"{time.perf_counter() - started - trained_in:.0f} s)")
    print(table)
    print(describe(result))
    for text, met in targets(result):
        print(f"  [{'met' if met else 'MISSED'}] {text}")
    if recording is not None:
        recording.text(f"{task}/table", f"{TABLE_TITLES[task]}\n\n{table}\n\n{describe(result)}")
        for row in result.rows.values():
            for episode in row.episodes:
                if episode.frames:
                    recording.episode(task, episode)
        if task == "grid":
            shape = (preset.height, preset.width)
            for label in ROW_ORDER:
                counts = visit_counts(result.rows[label].episodes, shape)
                recording.heat_map(label, counts, preset.grid_target)
                if label != "Content":
                    print(f"  visits of {label} over {runs} runs (rows top to bottom; target "
                          f"{preset.grid_target}): " + heat_summary(counts, preset.grid_target))
    if task == "grid" and getattr(args, "draw", False):
        draw_on_teo(result, preset, first_seed, recording, getattr(args, "board_config", DEFAULT_BOARD_CONFIG))


DRAWN_ROWS = ("Content", "Nervous NPST", "Fall NPST")
"""The paths TEO draws with ``--draw``: Content's and the two Generated policies' (NPST runs)."""


def _cells(cells) -> str:
    return "-".join(f"({r},{c})" for r, c in cells)


def draw_on_teo(result, preset, seed: int, recording, board_config: Path = DEFAULT_BOARD_CONFIG) -> None:
    """The simulated TEO draws each of :data:`DRAWN_ROWS`' grid path of NPST seed ``seed`` on the board
    of ``board_config``, sized as the preset's game, on its wall; prints the intended and the measured cells."""
    from policies.npst.teo_drawing import TeoDrawer, load_board_config

    drawer = TeoDrawer(load_board_config(board_config, rows=preset.height, columns=preset.width))
    size = drawer.config.cell_size
    print(f"\nTEO draws the grid paths of seed {seed} on its wall ({preset.height} x {preset.width} board of "
          f"{size * 100:.0f} cm cells at {[round(v, 2) for v in drawer.config.centre]} m; cells measured from "
          "the simulated brush)")
    for label in DRAWN_ROWS:
        episode = next((e for e in result.rows[label].episodes if e.seed == seed), None)
        if episode is None or not episode.positions:
            print(f"  {label}: no episode of seed {seed}")
            continue
        try:
            drawing = drawer.draw([(int(p[0]), int(p[1])) for p in episode.positions])
        except ValueError as error:
            print(f"  {label}: not drawn: {error}")
            continue
        print(f"  {label}: {len(drawing.measured)} cells reached / {len(drawing.intended)} intended "
              f"({'all, in order' if drawing.matches else 'DIFFERENT'}); max centre error "
              f"{drawing.max_centre_error * 1000:.1f} mm, max deviation {drawing.max_path_deviation * 1000:.1f} mm; "
              f"{drawing.simulated_s:.1f} s simulated in {drawing.wall_s:.2f} s")
        print(f"    intended {_cells(drawing.intended)}")
        if not drawing.matches:
            print(f"    reached  {_cells(drawing.measured)}")
        if recording is not None:
            recording.teo_drawing(label, drawer.board, drawing, drawer.teo.timestep)


def heat_summary(counts: np.ndarray, target: tuple[int, int]) -> str:
    """Where the visits are: share on the target's column, on the target and its vertical neighbours,
    between the target's row and the bottom."""
    total = counts.sum()
    if total == 0:
        return "none"
    r, c = target
    column = counts[:, c].sum() / total
    around = counts[max(r - 1, 0):r + 2, c].sum() / total
    below = counts[r:, :].sum() / total
    return (f"{around:.0%} on the target or its vertical neighbours, {column:.0%} on its column, "
            f"{below:.0%} from its row down")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="npst bench npst", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
