"""Discrete NPST: the thesis' first style-transfer method (deep MaxEnt IRL, DQN policies, Algorithm 8).

One concept per module:

- ``presets``: every hyperparameter, one frozen dataclass; the ``thesis``, ``fast`` and ``quick`` presets
- ``games``: catch-ball and the grid-world, rendered to frames
- ``latent``: the small latent MDPs and hand-crafted features phi(s) that the IRL works on
- ``demonstrators``: scripted, seeded Content, nervous and fall demonstrators
- ``irl``: deep Maximum-Entropy IRL (Wulfmeier et al.)
- ``networks``: the Q-network Content, Style and Generated share
- ``dqn``: DQN training on the IRL reward (``npst train-discrete``), checkpoints, the policy files
- ``lbfgsb``: a projected L-BFGS-B in torch (scipy is not a dependency)
- ``algorithm8``: Algorithm 8 and the measured episodes; ``tables``: Tables 13 and 14 (``npst bench npst``)
- ``recording``: the Rerun recording of the bench (frames, Q-values, Figure 23's heat maps)
"""
import os

os.environ.setdefault("RERUN_ANALYTICS", "0")
