"""``npst eval styles``, ``npst eval select`` and ``npst eval gate``: how well the NPST3 policies carry their style.

- ``parameters``: every frozen number of the judges, in one place
- ``shapes``: the operator trajectories (evaluation shapes for reporting, validation shapes for choosing)
- ``folds``: consecutive blocks of a take in time, for cross-fitting
- ``dtw_judge`` / ``laban_judge`` / ``forced_choice`` / ``geometry_judge``: the judges, none of them a
  training reward; ``centroids``: the nearest-centroid part three of them share
- ``judges``: the judges fitted on the takes (open set: they may answer no style), their held-out accuracy
  and their confusion matrices
- ``classifier``: the kinematic-statistics classifier, a diagnostic only (it reads what the cpu reward reads)
- ``controls``: the operator alone, a random oscillator and hand-made jitter, judged beside the policies
- ``rollout``: a policy or control driven online (ideal tracking, smoother, or the daemon's whole path)
- ``motion_targets``: continuity, frozen and pinned shares, speed and acceleration distances, smoothness
- ``evaluate`` / ``report``: ``npst eval styles`` and its text; ``selection``: ``npst eval select``;
  ``gate``: ``npst eval gate``; ``intent_use``: whether an actor reads its intent input; ``operator_use``: whether
  a style's offset follows the operator
- ``seeds`` / ``recording`` / ``reward_share``: several files per style, the Rerun recording, the
  return as a share of the reward's direct optimum
"""
