"""NPST3: Neural Policy Style Transfer with TD3 (thesis method), as small single-concept modules.

- ``presets``: every hyperparameter, for the ``thesis`` and ``cpu`` presets
- ``trajectories``: resampling, windows relative to their first point, RT scaling, zero padding
- ``motion_loaders`` / ``motion_generator``: real motion capture, and seeded synthetic motion
- ``autoencoder`` / ``train_ae``: the loss network and its training
- ``losses``: content, style (Gram), L_p, L_ep, L_v and the reward
- ``networks`` / ``replay_buffer`` / ``environment`` / ``td3`` / ``train``: the execution network
- ``online``: the 10 Hz runtime the daemon calls; ``evaluate`` / ``classifier``: ``npst eval styles``
"""
