"""NPST3: Neural Policy Style Transfer with TD3 (the thesis' method), as small single-concept modules.

- ``presets``: every hyperparameter, for the ``thesis`` and ``cpu`` presets
- ``trajectories``: resampling on timestamps, windows relative to their first point, RT scaling, padding
- ``motion_loaders`` / ``motion_generator`` / ``style_data``: recorded motion (.log, CSV/NPY, BVH, C3D),
  seeded synthetic motion, and style demonstrations as windows
- ``autoencoder`` / ``train_ae``: the loss network and its training (``npst train-ae``)
- ``losses``: content, style (Gram), L_p, L_ep, L_v and the reward
- ``networks`` / ``replay_buffer`` / ``environment`` / ``td3`` / ``train``: the execution network and its
  training (``npst train``); ``policy_file``: the shipped ``<style>.pt`` + ``.json``
- ``online``: the 10 Hz runtime the daemon calls; ``evaluation``: ``npst eval styles`` and ``npst eval select`` (judges, controls, motion targets)
"""
