import numpy as np
import pytest

from policies.cgda.config import PaintConfig
from policies.cgda.paint import COLLABORATOR, ROBOT, UNPAINTED, LiveWall, PaintWall


def test_wall_geometry_follows_the_issue():
    wall = PaintWall()
    assert wall.cell_count == 16 and (wall.rows, wall.columns) == (4, 4)
    assert np.allclose(wall.centres[:, 0], 0.6)
    assert set(np.round(wall.centres[:, 1], 3)) == {-0.8, -0.57, -0.34, -0.11}
    assert set(np.round(wall.centres[:, 2], 3)) == {0.32, 0.45, 0.58, 0.71}
    # row-major from the top left as the robot sees it: row 0 highest, column 0 nearest the mid-plane
    assert np.allclose(wall.centres[0], [0.6, -0.11, 0.71])
    assert np.allclose(wall.centres[3], [0.6, -0.8, 0.71])
    assert np.allclose(wall.centres[15], [0.6, -0.8, 0.32])
    lower, upper = wall.bounds()
    assert np.allclose(lower, [0.6, -0.915, 0.255]) and np.allclose(upper, [0.6, 0.005, 0.775])


def test_a_cell_is_painted_within_the_threshold_of_its_centre():
    wall = PaintWall()
    state = wall.empty()
    near = wall.centres[5] + np.array([-0.12, 0.0, 0.0])
    far = wall.centres[5] + np.array([-0.14, 0.0, 0.0])
    assert wall.advance(state, far[None]).sum() == 0
    after = wall.advance(state, near[None])
    assert np.flatnonzero(after).tolist() == [5] and after[5] == ROBOT
    assert state.sum() == 0  # pure: the input state is unchanged
    assert wall.painted_percentage(after) == pytest.approx(6.25)


def test_painting_along_a_path_or_only_at_the_waypoint():
    path = np.array([wall_centre for wall_centre in PaintWall().centres[[0, 1, 2]]])
    assert np.count_nonzero(PaintWall().advance(PaintWall().empty(), path)) == 3
    endpoint_only = PaintWall(PaintConfig(along_path=False))
    assert np.flatnonzero(endpoint_only.advance(endpoint_only.empty(), path)).tolist() == [2]


def test_first_painter_keeps_the_cell():
    wall = PaintWall()
    state = wall.mark(wall.empty(), [3, 7])
    assert state[3] == COLLABORATOR and state[7] == COLLABORATOR
    state = wall.advance(state, wall.centres[[3, 4]])
    assert state[3] == COLLABORATOR and state[4] == ROBOT
    assert wall.mark(state, [4])[4] == ROBOT
    with pytest.raises(ValueError):
        wall.mark(state, [16])


def test_live_wall_reports_who_painted_each_cell():
    live = LiveWall(PaintWall())
    assert live.mark_collaborator([2, 2, 9]) == [2, 9]
    assert live.paint_with_tool(PaintWall().centres[[2, 10]]) == [10]
    owners = live.owners()
    assert owners[2] == "collaborator" and owners[10] == "robot" and owners[0] == "none"
    assert live.painted_percentage() == pytest.approx(3 * 6.25)
    live.reset()
    assert np.all(live.snapshot() == UNPAINTED)


def test_generalized_paint_action_is_one_cell_per_goal():
    action = PaintWall().action()
    assert action.n == 16 and np.allclose(np.diff(action.with_start()[:, 0]), 6.25)


def test_unreachable_cells_are_reported():
    wall = PaintWall()
    assert wall.unreachable(wall.centres) == []
    assert wall.unreachable(wall.centres[:15]) == [15]
