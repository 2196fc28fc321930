"""Every CGDA parameter, as dataclasses with the thesis' values as defaults.

Fields carry :func:`policies.config_fields.bounded` metadata, so ``service.config_schema.build``
validates a YAML section into these classes.

Values the issue quotes from the thesis: T_min = 10 s; SST population 10, tournament 3, mutation
probability 0.6; PSO c1 = c2 = 2 with one random factor per particle; AFFG-PSO at most 3 granules;
FI-PSO inherits 55 %; the wall (4 x 4 cells of 0.23 x 0.13 m at x = 0.6 m, painted within 0.13 m);
the wax circle of 30 cm; the searched joints' box [-15 deg, 100 deg]. Values the issue does not quote
are marked "(ours)" and chosen as documented next to them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from policies.config_fields import bounded

OptimizerName = Literal["sst", "pso", "affg_pso", "fi_pso"]


@dataclass
class GeneralizationConfig:
    t_min_s: float = bounded(10.0, min=1e-3, max=1e4)
    """Shortest interval between two intermediate goals; n = floor(D_time / T_min)."""
    rbf_kernel: Literal["multiquadric", "gaussian", "linear", "cubic", "thin_plate"] = "multiquadric"
    rbf_epsilon: float = bounded(0.0, min=0.0, max=1e6)
    """RBF shape parameter; 0 means the mean spacing of the nodes (ours, as scipy's ``Rbf``)."""


@dataclass
class StopConfig:
    """When one evolution stops: a fitness at or below ``target`` (set per goal), or a budget."""

    max_generations: int = bounded(20, min=1, max=1_000_000)
    """(ours) Per evolution; a generation is one population's worth of evaluations."""
    max_evaluations: int = bounded(0, min=0, max=100_000_000)
    """0 means no evaluation budget beyond ``max_generations``."""
    tolerance: float = bounded(1e-6, min=0.0, max=1e9)
    """A goal is met when its fitness is within this of the goal's target fitness."""
    stagnation_generations: int = bounded(0, min=0, max=1_000_000)
    """Stop after this many generations without a better fitness; 0 never does."""
    stagnation_delta: float = bounded(0.0, min=0.0, max=1e9)
    """(ours) A better fitness counts as an improvement for ``stagnation_generations`` only when it
    is better by more than this."""


@dataclass
class SstConfig:
    population: int = bounded(10, min=3, max=100_000)
    tournament: int = bounded(3, min=3, max=100)
    mutation_probability: float = bounded(0.6, min=0.0, max=1.0)
    crossover_alpha: float = bounded(1.0, min=0.0, max=5.0)
    """(ours) BLX-alpha crossover: each child gene uniform in the parents' interval widened by alpha times
    its length on both sides, then clipped to the box. 1.0: the wall's hardest cells are reached on the
    box's faces, which a wide interval and the clipping make likely (docs/experiments.md)."""
    mutation: Literal["uniform_gene", "gaussian"] = "uniform_gene"
    """(ours) Redraw one gene uniformly in its range (ECF's simple mutation), or add Gaussian noise to it."""
    mutation_sigma: float = bounded(0.1, min=1e-6, max=10.0)
    """(ours) Gaussian mutation's standard deviation, as a fraction of the gene's range."""


@dataclass
class PsoConfig:
    swarm: int = bounded(10, min=2, max=100_000)
    """(ours) The same population as SST."""
    inertia: float = bounded(0.8, min=0.0, max=2.0)
    """(ours) Constant inertia weight."""
    c1: float = bounded(2.0, min=0.0, max=10.0)
    c2: float = bounded(2.0, min=0.0, max=10.0)
    velocity_clamp: float = bounded(1.0, min=1e-6, max=10.0)
    """(ours) Largest velocity per dimension, as a fraction of that dimension's range. 1.0: the wall's
    hardest cells are on the box's faces, which fast particles reach (docs/experiments.md)."""


@dataclass
class AffgConfig:
    """Adaptive fuzzy fitness granulation: a particle close to a granule takes the granule's fitness."""

    max_granules: int = bounded(3, min=1, max=10_000)
    similarity_threshold: float = bounded(0.9, min=0.0, max=1.0)
    """(ours) Gaussian similarity above which the granule's fitness is inherited."""
    width: float = bounded(0.05, min=1e-9, max=10.0)
    """(ours) Gaussian width, as a fraction of the box diagonal."""


@dataclass
class FiConfig:
    inherited_share: float = bounded(0.55, min=0.0, max=1.0)
    """Share of the swarm whose fitness is inherited (not evaluated) in each iteration."""


@dataclass
class OptimizerConfig:
    name: OptimizerName = "sst"
    sst: SstConfig = field(default_factory=SstConfig)
    pso: PsoConfig = field(default_factory=PsoConfig)
    affg: AffgConfig = field(default_factory=AffgConfig)
    fi: FiConfig = field(default_factory=FiConfig)
    stop: StopConfig = field(default_factory=StopConfig)


@dataclass
class StrategyConfig:
    seeding: Literal["none", "population", "waypoints", "around"] = "none"
    """(ours) How IET seeds each goal's first population: at random, with the previous goal's final
    population, with the waypoints found so far (most recent first), or around the joints the previous
    waypoint reached (``seed_spread``)."""
    seed_spread: float = bounded(0.02, min=0.0, max=1.0)
    """(ours) With seeding ``around``: the neighbours' sd, as a fraction of each joint's range (0: the joints
    alone, the rest uniform over the box)."""
    fte_max_generations: int = bounded(100, min=1, max=1_000_000)
    """(ours) FTE evolves all the waypoints at once, in one evolution of this many generations."""


@dataclass
class SpatialConstraintConfig:
    enabled: bool = False
    dilation: float = bounded(0.1, min=0.0, max=10.0)
    """(ours) Metres added on every side of the task's bounding box."""
    check: Literal["waypoint", "path"] = "waypoint"
    """Whether the waypoint's tool position, or every point of its tool path, must stay in the box."""


@dataclass
class VelocityConstraintConfig:
    enabled: bool = False
    max_step_deg: float = bounded(75.0, min=0.1, max=360.0)
    """(ours) Largest change of any searched joint between two consecutive waypoints."""


@dataclass
class ConstraintConfig:
    spatial: SpatialConstraintConfig = field(default_factory=SpatialConstraintConfig)
    velocity: VelocityConstraintConfig = field(default_factory=VelocityConstraintConfig)
    death_penalty: float = bounded(1e9, min=0.0, max=1e300)
    """Fitness of a candidate that breaks a constraint (it is not executed)."""


@dataclass
class PaintConfig:
    """The wall: a grid of cells in the plane x = ``plane_x``; indices are row-major from the top left
    as the robot sees it (row 0 highest, column 0 nearest the robot's mid-plane)."""

    plane_x: float = bounded(0.6, min=-10.0, max=10.0)
    centres_y: list[float] = field(default_factory=lambda: [-0.11, -0.34, -0.57, -0.8])
    centres_z: list[float] = field(default_factory=lambda: [0.71, 0.58, 0.45, 0.32])
    cell_width: float = bounded(0.23, min=1e-3, max=10.0)
    cell_height: float = bounded(0.13, min=1e-3, max=10.0)
    threshold: float = bounded(0.13, min=1e-4, max=10.0)
    """A cell is painted when the tool comes within this distance of its centre."""
    along_path: bool = True
    """Paint every cell the tool passes near while moving (True), or only at each waypoint."""


@dataclass
class WaxConfig:
    centre: list[float] = bounded(default_factory=lambda: [0.55, -0.40, 0.55], length=3, min=-10.0, max=10.0)
    """(ours) Centre of the circle, in a vertical plane facing the robot."""
    diameter: float = bounded(0.30, min=1e-3, max=10.0)
    goals: int = bounded(12, min=2, max=10_000)
    """(ours) Intermediate goals on the one revolution."""
    tolerance: float = bounded(0.005, min=0.0, max=10.0)
    """(ours) Metres of DTW discrepancy a goal may add before its evolution stops."""
    max_generations: int = bounded(100, min=1, max=1_000_000)
    """(ours) Per goal."""
    pso_velocity_clamp: float = bounded(5.0 / 115.0, min=1e-6, max=10.0)
    """The PSOs' velocity clamp on this task, as a fraction of each dimension's range: the original code's
    ``maxVelocity`` of 5 deg over the [-15, 100] deg box. Paint keeps ``PsoConfig.velocity_clamp`` (1.0):
    reaching a 3 cm circle needs small steps, the wall's face cells large ones (docs/experiments.md)."""


@dataclass
class OetConfig:
    max_steps_factor: float = bounded(3.0, min=1.0, max=1000.0)
    """(ours) The loop stops after ceil(factor * n) executed waypoints if the goal is not reached."""
    goal_tolerance: float = bounded(1e-6, min=0.0, max=1e9)
    """The final goal is reached when the perceived features are this close to it; the loop also ends there
    when no candidate would get closer to it by more than this."""
    localization_window: int = bounded(0, min=0, max=1_000_000)
    """0: localize over every goal at or after the last one reached; k > 0: only the next k."""
    seed_current: bool = False
    """(ours) Put the perceived joints into each evolution's first population, so that small moves
    from where the arm is are searched from the start (the iron task turns it on)."""
    seed_spread: float = bounded(0.0, min=0.0, max=1.0)
    """(ours) With ``seed_current``, draw the rest of that first population around the perceived joints
    (Gaussian, this sd as a fraction of each joint's range, clipped to the box); 0: the rest uniform over the
    box."""
    retries_without_change: int = bounded(2, min=0, max=1000)
    """(ours) When the best waypoint of an evolution is predicted to move the features by no more than
    ``goal_tolerance`` (it would be a wasted waypoint), evolve again from a fresh population, up to this
    many more times; the best attempt is executed."""
    skip_unreachable: bool = False
    """(ours) When no waypoint gets closer to X_{j+1} than staying, evolve for the goal after it instead
    (the iron task turns it on: some of its generalized goals cannot be met, e.g. a force in the air)."""


@dataclass
class IronConfig:
    """The iron task (thesis Table 10): features x, y, z of the iron's sole and the pressing force Fz.

    The thesis' values: per-goal fitness sqrt(dx^2 + dy^2 + dz^2 + (dFz / 300)^2), T_min = 3 s, a
    target force of about 30 N, SST with population 10 / tournament 3 / mutation 0.6, FTE stopping at
    300 generations or 75 without improvement, IET and OET at 300 / n or 75 / n per goal, localization
    over goals j..j+2, 3 repetitions. The rest is ours."""

    force_scale: float = bounded(300.0, min=1e-6, max=1e6)
    """Newtons per feature unit: the force enters every distance as Fz / force_scale."""
    target_force: float = bounded(30.0, min=0.0, max=1000.0)
    t_min_s: float = bounded(3.0, min=1e-3, max=1e4)
    generations: int = bounded(300, min=1, max=1_000_000)
    stagnation: int = bounded(75, min=1, max=1_000_000)
    stagnation_delta: float = bounded(0.001, min=0.0, max=10.0)
    """(ours) Improvements smaller than this (1 mm, or 0.3 N) do not reset the stagnation count."""
    localization_window: int = bounded(2, min=0, max=1_000_000)
    goal_tolerance: float = bounded(0.01, min=0.0, max=10.0)
    """(ours) A goal is met within this distance (features' units: 1 cm, or 3 N): IET's and OET's
    evolution of it stops there, and OET ends there at the last goal, or when no candidate would get
    closer to the last goal by more than this."""
    seed_spread: float = bounded(0.02, min=0.0, max=1.0)
    """(ours) IET's and OET's first population per goal around the arm's joints (IET seeding ``around``,
    ``OetConfig.seed_spread``; 0: the joints and the rest uniform over the box): fewer evaluations than
    uniform over the box on three sets of ten seeds (docs/experiments.md)."""
    demo_offset_xy: list[float] = bounded(default_factory=lambda: [0.0, 0.0], length=2, min=-10.0, max=10.0)
    """(ours) Added to the demonstrations' x and y (their frame's origin below TEO's mid-plane, as ours).
    Their z is shifted so that the lowest generalized z lies on the board, where the demonstrator pressed."""
    hover: float = bounded(0.08, min=0.0, max=1.0)
    """(ours) The built-in action (no demonstrations): starts and ends this high above the board."""
    stroke: list[float] = bounded(default_factory=lambda: [0.27, -0.50, 0.34, -0.56], length=4, min=-10.0, max=10.0)
    """(ours) The built-in action's stroke on the board: x, y where the iron lands, x, y where it lifts."""
    goals: int = bounded(9, min=3, max=10_000)
    """(ours) The built-in action's goals: 2 descending, the stroke pressing at ``target_force``, 2 ascending."""
    sensing_s: float = bounded(0.05, min=0.0, max=10.0)
    """(ours) The perceived force is the mean of the wrist sensor over the last this much of a move."""
    contact_slack: float = bounded(0.005, min=0.0, max=0.1)
    """(ours) A sole perceived this little below the board's surface is on it (MuJoCo's soft contact
    lets it sink a fraction of a millimetre): a move from there presses rather than hits a side."""
    compliance_grid_deg: float = bounded(5.0, min=0.5, max=45.0)
    """(ours) Joint grid on which the mental model samples the arm's vertical compliance over the board."""
    sst_mutation: Literal["uniform_gene", "gaussian"] = "gaussian"
    sst_mutation_sigma: float = bounded(0.05, min=1e-6, max=10.0)
    """(ours) SST's mutation on this task, for every strategy (``SstConfig.mutation`` and ``mutation_sigma``):
    pressing and sliding are small moves from where the arm is, which a gene redrawn over its whole range
    rarely makes. Gaussian at 0.05 of the range gave OET a lower discrepancy than the uniform redraw at about
    as many evaluations (chosen on seeds 100-119, not the bench's), and FTE and IET too on the bench's
    seeds (docs/experiments.md)."""


@dataclass
class IronModeConfig:
    """The daemon's iron mode (``teo.scene: iron``): OET irons live; disturbances on ``npst/<robot>/iron``."""

    seed: int = bounded(0, min=0, max=2**31 - 1)
    demonstrations: str = "../shared/data/cgda-icra2018"
    """Folder of the cgda-icra2018 demonstrations; when absent the mode irons the built-in action."""
    max_board_shift: float = bounded(0.1, min=0.0, max=1.0)
    """Largest board move one message may ask for, per axis (m)."""
    max_push_force: float = bounded(80.0, min=0.0, max=1000.0)
    """Largest push on the arm one message may ask for, per axis (N)."""
    max_push_s: float = bounded(2.0, min=0.0, max=60.0)


@dataclass
class GmrConfig:
    """The GMR baseline: the thesis' K = 7 components for paint and K = 5 for iron; the rest is ours."""

    paint_components: int = bounded(7, min=1, max=1000)
    iron_components: int = bounded(5, min=1, max=1000)
    iterations: int = bounded(200, min=1, max=100_000)
    tolerance: float = bounded(1e-6, min=0.0, max=1e3)
    """EM stops once the mean log-likelihood gains less than this."""
    regularization: float = bounded(1e-6, min=0.0, max=1.0)
    """Added to every covariance's diagonal (time in [0, 1], positions in m, forces in N)."""
    samples: int = bounded(60, min=2, max=100_000)
    """Times at which the regressed trajectory is executed (each by IK, then the joint executor)."""


@dataclass
class CgdaConfig:
    generalization: GeneralizationConfig = field(default_factory=GeneralizationConfig)
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    strategy: StrategyConfig = field(default_factory=StrategyConfig)
    constraints: ConstraintConfig = field(default_factory=ConstraintConfig)
    paint: PaintConfig = field(default_factory=PaintConfig)
    wax: WaxConfig = field(default_factory=WaxConfig)
    oet: OetConfig = field(default_factory=OetConfig)
    iron: IronConfig = field(default_factory=IronConfig)
    gmr: GmrConfig = field(default_factory=GmrConfig)


@dataclass
class CollaboratorConfig:
    """The simulated collaborator of the benchmark: between two robot waypoints, from ``first_step``
    on, with ``probability`` it paints 1 to ``max_cells`` random unpainted cells (ours)."""

    probability: float = bounded(0.3, min=0.0, max=1.0)
    max_cells: int = bounded(2, min=1, max=1000)
    first_step: int = bounded(2, min=0, max=1_000_000)
