"""Continuous Goal-Directed Actions (CGDA) with the Online Evolved Trajectories (OET) loop.

Pure algorithms (the demonstration loader is the only I/O, and takes a path):
- ``features``, ``generalization``, ``rbf``: demonstrations to a generalized feature trajectory;
- ``dtw``: recognition (discrepancy between feature trajectories);
- ``optimizers``: SST, PSO, AFFG-PSO, FI-PSO behind ``Optimizer.minimize``;
- ``mental``, ``constraints``: mental executions with a death penalty;
- ``strategies`` (FTE, IE, IET) and ``oet`` (``OetPlanner``, step by step, for a daemon);
- ``paint``, ``wax``: the tasks; ``collaborator``: a simulated person painting too;
- ``motion``, ``world``, ``experiments``: executed motion (Ruckig) and the benchmark's episodes.
"""
