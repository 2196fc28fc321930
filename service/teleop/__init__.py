"""Teleoperation of the Panda: operator commands, the style stage and worker, the 1 kHz Cartesian loop, its recording."""
