# The board the simulated TEO draws the grid-world on (npst bench npst --draw [--board-config FILE]).
# Its rows and columns are the grid game's (the preset's); leave them out. Every key is optional:
# one not given keeps the default below.

cell_size: 0.02                  # side of one square cell (m)
centre: [0.6, -0.45, 0.5]        # the board's centre (m, world frame); x is the paint wall's plane
lift: 0.05                       # the brush comes to the first cell and leaves the last this far from the wall (m)
contact_tolerance: 0.01          # the brush draws while this close to the wall's plane (m)
ik_period_s: 0.01                # period of the IK's steps toward a cell centre (s)
ik_max_steps: 2000               # IK steps allowed per cell
ik_tolerance: 0.0002             # a cell is reached once the brush is this close to its centre (m)
ik:
  orientation_weight: 0.0        # no orientation hold: the brush's tip draws, whatever way it points
