"""`npst bench npst` end to end on tiny presets: trains what is missing, prints both tables, records."""

import os
import subprocess
import sys
from pathlib import Path

from clients.commands import bench_npst
from policies.npst import presets
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture

RERUN = str(Path(sys.executable).with_name("rerun"))
TINY = dict(name="tiny", exploration_epochs=2, training_epochs=2, replay=200, batch_size=8, npst_batch=10)


def test_bench_prints_both_tables_and_writes_a_verified_recording(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(presets.PRESETS, ("tiny", "catch"), presets.QUICK_CATCH.replace(**TINY, height=8))
    monkeypatch.setitem(presets.PRESETS, ("tiny", "grid"), presets.QUICK_GRID.replace(**TINY, max_steps=8,
                                                                                      lbfgs_iterations=2))
    record = tmp_path / "npst.rrd"
    argv = ["--npst-preset", "tiny", "--npst-runs", "2", "--seed", "3", "--npst-checkpoints", str(tmp_path / "ck"),
            "--record", str(record)]
    assert bench_npst.main(argv) == 0
    out = capsys.readouterr().out
    for title in ("Table 13 - catch-ball", "Table 14 - grid-world"):
        assert title in out
    for label in ("Content", "Nervous style", "Fall style", "Nervous NPST", "Fall NPST"):
        assert out.count(label) >= 2
    assert "preset 'tiny', policy seed 0, NPST/evaluation seeds 3-4 (2 runs" in out
    assert "16796 / 16809" in out and "715.29" in out  # the thesis' columns
    assert " ± " in out and ("[met]" in out or "[MISSED]" in out)
    assert len(list((tmp_path / "ck").glob("*.pt"))) == 6
    result = subprocess.run([RERUN, "rrd", "verify", str(record)], capture_output=True, text=True,
                            env=dict(os.environ, RERUN_ANALYTICS="0"), timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    # a second run trains nothing, also with more Algorithm 8 episodes (not a training field)
    assert bench_npst.main(argv[:-2] + ["--npst-episodes", "2"]) == 0
    out = capsys.readouterr().out
    assert "policies ready in 0 s" in out and "npst_episodes 1 -> 2" in out
    assert bench_npst.main(argv[:-2] + ["--npst-episodes", "0"]) == 2  # refused before anything runs


def test_bench_is_wired_into_the_cli():
    from clients.cli import build_parser

    args = build_parser().parse_args(["bench", "npst", "--quick", "--record", "x.rrd"])
    assert args.target == "npst" and args.quick and args.record == Path("x.rrd")
    args = build_parser().parse_args(["train-discrete", "--task", "grid", "--policy", "fall"])
    assert args.task == "grid" and args.policy == "fall" and args.preset == "fast"


def test_a_bad_board_file_stops_the_bench_before_any_training(tmp_path):
    board = tmp_path / "board.yaml"
    board.write_text("cell_size: -1\n")
    argv = ["--quick", "--draw", "--board-config", str(board), "--npst-checkpoints", str(tmp_path / "ck")]
    assert bench_npst.main(argv) == 2
    assert not (tmp_path / "ck").exists()
