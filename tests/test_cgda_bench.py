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
