import argparse

from clients.commands import bench_cgda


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


def test_bench_irons_the_built_in_action_without_the_demonstrations(capsys):
    parser = argparse.ArgumentParser()
    bench_cgda.add_arguments(parser)
    args = parser.parse_args(["--tables", "10,gmr", "--repetitions", "1", "--data", "/nowhere"])
    assert bench_cgda.run(args) == 0
    out = capsys.readouterr().out
    assert "Iron demonstrations: skipped" in out and "Table 10 - iron (built-in action" in out
    rows = {line.split()[0]: line for line in out.splitlines() if line.strip().startswith(("FTE", "IET", "OET"))}
    assert set(rows) == {"FTE", "IET", "OET"} and "3010" in rows["FTE"]  # 10 + 300 generations of 10
    assert "GMR baseline: skipped" in out
