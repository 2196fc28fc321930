import numpy as np

from policies.cgda.collaborator import SimulatedCollaborator
from policies.cgda.config import CollaboratorConfig
from policies.cgda.paint import PaintWall


def test_collaborator_paints_only_unpainted_cells_from_its_first_step():
    wall = PaintWall()
    person = SimulatedCollaborator(CollaboratorConfig(probability=1.0, max_cells=3, first_step=2),
                                   np.random.default_rng(0))
    state = wall.mark(wall.empty(), list(range(12)))
    assert person.visit(1, state) == []
    cells = person.visit(2, state)
    assert 1 <= len(cells) <= 3 and all(c >= 12 for c in cells)
    assert person.visit(5, wall.mark(wall.empty(), list(range(16)))) == []
    assert person.painted == cells


def test_collaborator_never_comes_with_zero_probability():
    person = SimulatedCollaborator(CollaboratorConfig(probability=0.0), np.random.default_rng(0))
    assert all(person.visit(step, PaintWall().empty()) == [] for step in range(50))
