"""TEO draws grid-world cell paths on its wall: real MuJoCo, the project's IK and Ruckig stepper."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from policies.npst.teo_drawing import TeoBoard, TeoBoardConfig, TeoDrawer, load_board_config
from service.config_schema import ConfigError

SHIPPED_BOARD = Path(__file__).resolve().parents[3] / "config" / "teo-board.yaml"


@pytest.fixture(scope="module")
def drawer() -> TeoDrawer:
    return TeoDrawer()


def test_the_default_board_is_the_thesis_16_by_16():
    config = TeoBoardConfig()
    assert (config.rows, config.columns) == (16, 16)


def test_a_board_without_cells_is_refused():
    with pytest.raises(ValueError, match="at least one cell"):
        TeoBoardConfig(rows=0)


def test_the_shipped_board_file_is_the_defaults_at_the_games_size():
    assert load_board_config(SHIPPED_BOARD, rows=5, columns=5) == TeoBoardConfig(rows=5, columns=5)


def test_a_board_file_sets_what_it_names_and_keeps_the_rest(tmp_path):
    path = tmp_path / "board.yaml"
    path.write_text("cell_size: 0.015\ncentre: [0.6, -0.4, 0.55]\n")
    config = load_board_config(path, rows=16, columns=16)
    assert (config.cell_size, config.centre, config.lift) == (0.015, [0.6, -0.4, 0.55], TeoBoardConfig().lift)


@pytest.mark.parametrize("text, message", [
    ("cell_size: 5.0\n", "cell_size"),  # past its bound
    ("centre: [0.6, 0.5]\n", "centre"),  # two numbers
    ("brush: 1\n", "brush"),  # unknown key
    ("rows: 8\n", "grid game has 16"),  # another size than the game's
    ("- 1\n", "mapping"),
])
def test_a_bad_board_file_is_refused_with_the_key_named(tmp_path, text, message):
    path = tmp_path / "board.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_board_config(path, rows=16, columns=16)


def test_cell_centres_map_back_to_their_cells():
    board = TeoBoard()
    for cell in [(0, 0), (0, 15), (15, 0), (7, 9), (15, 15)]:
        assert board.cell_at(board.point(cell)) == cell
    # Row 0 is the top, column 0 the robot's left (+y) as it faces the wall.
    assert board.point((0, 0))[2] > board.point((1, 0))[2]
    assert board.point((0, 0))[1] > board.point((0, 1))[1]


def test_an_l_shaped_path_is_drawn_over_exactly_its_cells(drawer):
    path = [(3, 3), (3, 4), (3, 5), (4, 5)]
    drawing = drawer.draw(path)
    assert drawing.measured == path
    assert drawing.max_centre_error < drawer.config.cell_size / 4
    assert drawing.max_path_deviation < drawer.config.cell_size / 2
    assert drawing.simulated_s > 0.0
    # The brush really was on the wall for part of the motion, and off it at the start and the end.
    assert drawing.touching.any() and not drawing.touching[0] and not drawing.touching[-1]
    on_wall = drawing.tool_points[drawing.touching]
    assert np.all(np.abs(on_wall[:, 0] - drawer.board.centre[0]) <= drawer.config.contact_tolerance)


def test_a_jump_is_measured_as_the_cells_the_brush_crossed(drawer):
    # Two cells apart: the brush passes over the one in between, which the measurement must show.
    drawing = drawer.draw([(10, 2), (10, 4)])
    assert drawing.measured == [(10, 2), (10, 3), (10, 4)]
    assert not drawing.matches


@pytest.mark.parametrize("path", [[(0, 0), (-1, 0)], [(15, 15), (15, 16)], []])
def test_a_path_leaving_the_board_is_refused(drawer, path):
    with pytest.raises(ValueError, match="board|empty"):
        drawer.draw(path)


def test_bench_draw_prints_the_cells_and_records_a_verified_drawing(tmp_path, capsys):
    from clients.commands.bench_npst import draw_on_teo
    from policies.npst.algorithm8 import Episode
    from policies.npst.presets import QUICK_GRID
    from policies.npst.recording import NpstRecording
    from policies.npst.tables import Row, TaskResult

    seed = 4
    content = [(8, 0), (8, 1), (7, 1)]
    generated = [(8, 0), (9, 0), (9, 0), (10, 0)]  # a step that stayed put (the grid's edge) is one cell
    result = TaskResult("grid", QUICK_GRID, 0, [seed], rows={
        "Content": Row("Content", [Episode("Content", seed, positions=content)]),
        "Nervous NPST": Row("Nervous NPST", [Episode("Nervous NPST", seed, positions=generated)]),
        "Fall NPST": Row("Fall NPST", [Episode("Fall NPST", seed + 1, positions=generated)]),
    })
    record = tmp_path / "draw.rrd"
    recording = NpstRecording(record)
    draw_on_teo(result, QUICK_GRID, seed, recording)
    recording.close()
    out = capsys.readouterr().out
    assert "Content: 3 cells reached / 3 intended (all, in order)" in out
    assert "Nervous NPST: 3 cells reached / 3 intended (all, in order)" in out
    assert "Fall NPST: no episode of seed 4" in out
    verified = subprocess.run([str(Path(sys.executable).with_name("rerun")), "rrd", "verify", str(record)],
                              capture_output=True, text=True, env=dict(os.environ, RERUN_ANALYTICS="0"), timeout=60)
    assert verified.returncode == 0, verified.stdout + verified.stderr
