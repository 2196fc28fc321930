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
