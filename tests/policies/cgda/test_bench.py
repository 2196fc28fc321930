import argparse

from rerun.chunk import RrdReader

from clients.commands import bench_cgda, bench_cgda_common
from clients.commands.bench_cgda_common import FigureRecording, Teo
from clients.commands.bench_cgda_iron import IronBench, table_iron
from policies.cgda.config import CgdaConfig, IronConfig
from tests.helpers import verify


def test_bench_arguments():
    parser = argparse.ArgumentParser()
    bench_cgda.add_arguments(parser)
    args = parser.parse_args(["--quick", "--seed", "4", "--data", "/nowhere"])
    assert args.quick and args.seed == 4 and str(args.data) == "/nowhere"


def test_bench_prints_a_table_beside_the_thesis(capsys):
    parser = argparse.ArgumentParser()
    bench_cgda.add_arguments(parser)
    args = parser.parse_args(["--tables", "collab,data", "--repetitions", "1", "--data", "/nowhere"])
    assert bench_cgda.run(args) == 0
    out = capsys.readouterr().out
    assert "every cell is paintable" in out
    assert "Collaborative paint" in out and "wall finished 1/1 times" in out
    assert "Demonstrations: skipped" in out


def test_table_10_irons_the_built_in_action_and_records_the_figures(capsys, tmp_path):
    bench = IronBench.build(CgdaConfig(iron=IronConfig(generations=10, stagnation=10)))  # a thirtieth of the budget
    bench_cgda_common.figures = FigureRecording(tmp_path / "figures.rrd")
    try:
        table_iron(bench, bench.task.action(), 1, 0, Teo.build().motion, "built-in action")
    finally:
        bench_cgda_common.figures.close()
        bench_cgda_common.figures = None
    out = capsys.readouterr().out
    rows = {line.split()[0]: line for line in out.splitlines() if line.strip().startswith(("FTE", "IET", "OET"))}
    assert set(rows) == {"FTE", "IET", "OET"} and "110" in rows["FTE"].split()[1]  # 10 + 10 generations of 10
    cost = next(line for line in out.splitlines() if "OET planning cost" in line)
    assert 0 < float(cost.split("cost: ")[1].split(" us")[0]) < 10_000 and "load average" in cost
    verify(tmp_path / "figures.rrd")
    entities = {chunk.entity_path.lstrip("/") for chunk in RrdReader(tmp_path / "figures.rrd").stream()}
    for strategy in ("fte", "iet", "oet"):
        assert f"figures/evaluations/table10_iron/{strategy}/rep0" in entities
        assert f"figures/features/table10_iron/{strategy}/force" in entities
    assert "figures/features/table10_iron/generalized/z" in entities


def test_bench_skips_what_needs_the_demonstrations(capsys):
    parser = argparse.ArgumentParser()
    bench_cgda.add_arguments(parser)
    assert bench_cgda.run(parser.parse_args(["--tables", "gmr", "--data", "/nowhere"])) == 0
    assert "GMR baseline: skipped" in capsys.readouterr().out


def _table_rows(out: str, title: str) -> dict[str, list[str]]:
    """The rows of the printed table titled ``title...``, by their first column, cells split on 2+ spaces."""
    import re

    lines = out.split(f"\n{title}", 1)[1].splitlines()[3:]  # the title's rest, the header, its rule
    rows = {}
    for line in lines:
        if not line.startswith("  ") or line.startswith("   ") or "thesis: mean ± sd as the issues" in line:
            break
        cells = re.split(r" {2,}", line.strip())
        rows[cells[0]] = cells
    return rows


def test_tables_3_4_and_9_print_every_strategy_row_beside_the_thesis(capsys):
    from dataclasses import replace

    from clients.commands.bench_cgda_thesis import NOT_IN_ISSUE
    from policies.cgda.config import OptimizerConfig, PaintConfig, StopConfig, StrategyConfig, WaxConfig

    # A two-cell wall, two wax goals and one generation per evolution: the rows, not the results, are checked.
    config = CgdaConfig(paint=PaintConfig(centres_y=[-0.34], centres_z=[0.58, 0.45]),
                        wax=WaxConfig(goals=2, max_generations=1),
                        optimizer=OptimizerConfig(stop=StopConfig(max_generations=1)),
                        strategy=StrategyConfig(fte_max_generations=1))
    config = replace(config, oet=replace(config.oet, max_steps_factor=1.0))
    teo = Teo.build()
    bench_cgda.table_paint(teo, config, 2, 0)
    bench_cgda.table_wax(teo, config, 1, 0)
    bench_cgda.table_strategies(teo, config, 1, 0)
    out = capsys.readouterr().out

    paint = _table_rows(out, "Table 4 - paint")
    assert list(paint) == ["SST", "PSO", "AFFG-PSO", "FI-PSO"]
    assert paint["SST"][1] == "2" and "±" in paint["SST"][2]  # two repetitions: mean ± sd
    assert paint["SST"][3::2][:3] == ["539 ± n/a", "7.25 ± n/a", "94.4 ± n/a"]
    assert paint["PSO"][3::2][:3] == paint["AFFG-PSO"][3::2][:3] == [NOT_IN_ISSUE] * 3
    assert paint["FI-PSO"][3::2][:3] == [NOT_IN_ISSUE, NOT_IN_ISSUE, "87.88 ± n/a"]

    wax = _table_rows(out, "Table 3 - wax")
    assert list(wax) == ["SST", "PSO", "AFFG-PSO", "FI-PSO"]
    assert wax["SST"][3] == "9679 ± n/a" and wax["SST"][5] == NOT_IN_ISSUE
    assert all(wax[name][3] == wax[name][5] == NOT_IN_ISSUE for name in ("PSO", "AFFG-PSO", "FI-PSO"))

    strategies = _table_rows(out, "Table 9 - paint strategies")
    assert list(strategies) == ["FTE", "IE (extra)", "IET", "OET"]
    assert strategies["OET"][3::2][:4] == ["1603 ± n/a", "40.19 ± n/a", "4.0 ± n/a s", "89.58 ± n/a"]
    for name in ("FTE", "IE (extra)", "IET"):
        assert strategies[name][3::2][:4] == [NOT_IN_ISSUE] * 4
    assert out.count("thesis: mean ± sd as the issues quote them") == 3
