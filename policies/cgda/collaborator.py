"""A simulated collaborator who paints random unpainted cells of the wall now and then."""

from __future__ import annotations

import numpy as np

from policies.cgda.config import CollaboratorConfig
from policies.cgda.paint import UNPAINTED


class SimulatedCollaborator:
    def __init__(self, config: CollaboratorConfig | None = None, rng: np.random.Generator | None = None) -> None:
        self.config = config or CollaboratorConfig()
        self.rng = rng or np.random.default_rng()
        self.painted: list[int] = []

    def visit(self, step: int, wall_state: np.ndarray) -> list[int]:
        """The cells the collaborator paints after the robot's ``step``-th waypoint (maybe none)."""
        cfg = self.config
        unpainted = np.flatnonzero(np.asarray(wall_state) == UNPAINTED)
        if step < cfg.first_step or unpainted.size == 0 or self.rng.random() >= cfg.probability:
            return []
        count = int(self.rng.integers(1, cfg.max_cells + 1))
        cells = self.rng.choice(unpainted, size=min(count, unpainted.size), replace=False)
        chosen = sorted(int(c) for c in cells)
        self.painted.extend(chosen)
        return chosen
