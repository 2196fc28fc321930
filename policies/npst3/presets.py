"""Every NPST3 hyperparameter, in one place: a frozen dataclass and the two named presets.

``thesis`` is the thesis' NPST3 as its original code ran it (Table 15 hyperparameters, the original
networks, losses, exploration and content process), meant for a GPU. Where the thesis text and the
original code differ, a named field says which one a preset follows, and ``thesis`` follows the code.
``cpu`` is the project's own setup for one CPU core (see the README for every departure).

Each field added for the thesis defaults to the behaviour the ``cpu`` preset and the shipped policies
were trained with, so their files load and run unchanged.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass, field

import yaml


@dataclass(frozen=True)
class RewardWeights:
    content: float = 100.0
    style: float = 1.0
    position: float = 0.1  # L_p
    endpoint: float = 1.0  # L_ep
    velocity: float = 20.0  # L_v
    kinematic: float = 0.0  # log speed/acceleration/jerk against the demonstration's (not in the thesis)
    overflow: float = 0.0  # content_velocity: the part of an action the offset limit cuts off (not in the thesis)


@dataclass(frozen=True)
class Preset:
    name: str
    # -- trajectories
    robot_threshold_mm: float = 300.0  # RT
    window_steps: int = 50  # 5 s at 10 Hz
    rate_hz: float = 10.0
    max_gap_s: float = 1.0  # longer timestamp gaps split a take instead of being interpolated over
    style_window_stride: int = 5  # samples between consecutive demonstration windows
    # -- loss network (autoencoder)
    # "project": the project's own, trained by `npst train-ae` on the procedural human-motion corpus;
    # "thesis": the thesis' trained one, imported with `npst import-ae` (train_ae.default_loss_network_path)
    loss_network: str = "project"
    ae_channels: int = 256
    ae_kernel: int = 5
    ae_dropout: float = 0.2
    ae_corpus_windows: int = 4000
    ae_epochs: int = 30
    ae_batch_size: int = 64
    ae_lr: float = 1e-3
    # -- execution network (TD3 actor and critic)
    conv_channels: tuple[int, ...] = (256, 128, 128)
    conv_kernel: int = 5
    actor_hidden: tuple[int, ...] = (512, 512, 400, 300)
    critic_extra_hidden: int = 512
    output_init: float = 3e-3  # output layers uniform in +-output_init
    # "valid": no padding, no batch norm in the convolution stacks; "same": 'same' padding with batch norm
    # after each convolution (the original code)
    conv_padding: str = "valid"
    # "concat": the raw action joins the critic after its first dense layer, one more hidden layer comes
    # after the last; "dense" (original code): the action enters through its own Dense + batch norm, the
    # two branches are concatenated and go through critic_extra_hidden, then actor_hidden[2:]
    critic_action_path: str = "concat"
    inputs_in_mm: bool = False  # execution-network inputs in mm (original code), else divided by RT
    # "batch": batch norm normalises minibatches while training, running statistics when acting; "inference":
    # always the running statistics, which then never move from their initial 0 and 1 (the original code
    # called its Keras models without training=True, so batch norm ran in inference mode throughout)
    batch_norm_mode: str = "batch"
    batch_norm_eps: float = 1e-5  # torch's default; Keras' is 1e-3
    # "torch": torch's default initialisation; "keras" (original code): Glorot-uniform weights and zero biases,
    # Keras' defaults, for every layer but the small-uniform outputs
    weight_init: str = "torch"
    adam_eps: float = 1e-8  # torch's default; Keras' is 1e-7
    action_scale: float = 0.1  # tanh output times action_scale * RT, in mm per step
    input_features: str = "positions"  # "kinematic": also velocities and the G-C offset (networks.py)
    input_alignment: str = "left"  # "left": samples from index 0, zeros after; "right": newest sample last
    # "velocity" (thesis): G[t+1] = G[t] + a.  "content_offset": G[t+1] = C[t+1] + a.  "content_velocity":
    # G[t+1] = G[t] + (C[t+1] - C[t]) + a, offset G - C clipped to offset_limit_mm (environment.py)
    action_mode: str = "velocity"  # also "squashed_velocity", "squashed_tempo": see policies/npst3/actions.py
    # "restart": each 50-sample window starts afresh (the thesis). "sliding": the windows the policy sees and
    # the losses score are the newest window_steps samples of an episode_steps-long trajectory, so online
    # there is no window start at all (policies/npst3/actions.py, environment.py)
    window_mode: str = "restart"
    offset_limit_mm: float = float("inf")  # content_velocity: |G - C| per axis at most this
    # ... narrowing linearly over the window's last offset_taper_steps samples to offset_limit_end_mm at its end,
    # so that a style may swing wide mid-window yet hand over to the next window close to the operator
    offset_limit_end_mm: float = float("inf")
    offset_taper_steps: int = 10
    # offset modes: the offset decays with this time constant before each action is added (actions.py); inf: never
    offset_leak_time_s: float = float("inf")
    initial_offset_mm: float = 0.0  # G[0] uniform in +-this per axis (C[0] = 0): online windows start off-content
    # -- TD3 (thesis Table 15)
    critic_lr: float = 1e-5
    actor_lr: float = 1e-6
    gamma: float = 0.99
    tau: float = 1e-3
    buffer_size: int = 10_000
    batch_size: int = 64
    policy_noise: float = 0.002  # target smoothing noise std, times RT
    noise_clip: float = 0.005  # target smoothing noise clip, times RT
    action_noise: float = 0.02  # exploration noise std, times RT
    action_noise_clip: float = float("inf")  # exploration noise clipped to +-this, times RT
    # the exploration std falls linearly from action_noise to action_noise * action_noise_final over the run's
    # episodes after the random ones (1: constant). The thesis says the noise decays without a schedule: a guess
    action_noise_final: float = 1.0
    policy_delay: int = 2
    # "q1": the actor maximises the first critic (Fujimoto et al.); "mean": the mean of both critics
    actor_critics: str = "q1"
    target_update_every_step: bool = False  # soft target updates at every critic update, not with the actor
    actor_saturation_penalty: float = 0.0  # times the mean squared pre-tanh output: keeps the actor off its bounds
    learning_starts: int = 1_000  # environment steps with random actions before updates begin
    episodes: int = 2_500
    episode_steps: int = 49
    # -- trainer. "td3" (the thesis): TD3 on the environment (train.py). "backprop": the actor alone, trained by
    # gradient ascent on the return of batches of episodes, differentiated through the rollout (train_backprop.py):
    # every loss, the squash and the actor are differentiable, so the critic's estimate of that gradient is not needed
    trainer: str = "td3"
    backprop_iterations: int = 300  # gradient steps; each rolls out backprop_batch_episodes episodes
    backprop_batch_episodes: int = 8
    backprop_lr: float = 1e-3  # Adam
    backprop_grad_clip: float = 10.0  # the gradient's global norm is clipped to this
    # -- intent input (intent.py; backprop trainer and sliding windows only): the actor also reads this many
    # channels of a random process with unit variance and this correlation time, so it need not repeat itself
    intent_channels: int = 0
    intent_time_constant_s: float = 1.0
    # each batch holds backprop_batch_episodes / intent_repeats contents (with their style windows and starts),
    # each under this many intents: copies that move alike add nothing to the batch's spread, so the
    # distribution term pays the actor to make its intent matter
    intent_repeats: int = 1
    # where the intent comes from: "process", the random process above; "window", a learned code per
    # training style window (the code of the window an episode is scored against, held over the episode), so
    # the actor can tell the windows apart instead of learning the one motion nearest all of them. Online the
    # codes of windows drawn at random in turn, each held intent_hold_s, then blended linearly into the next
    # over intent_blend_s (intent.py)
    intent_source: str = "process"
    intent_windows: int = 0  # "window": the code table's rows; the trainer sets it to its style windows' count
    intent_hold_s: float = 0.0
    intent_blend_s: float = 5.0
    # what the kinematic term compares G with: "pooled", the statistics of every training window together;
    # "window", those of the episode's own style window. Pooled, a motion per window gains nothing over one
    # motion for all (docs/experiments.md)
    kinematic_reference: str = "pooled"
    # False: the actor is shown zeros for the Generated window, so its action depends on the content and the
    # intent only: its own motion cannot feed back through what it sees (not in the thesis, whose actor sees G)
    actor_reads_generated: bool = True
    # k > 0: the actor sees the features (position, velocity, offset from the content) of the Generated window's
    # newest k samples only, the rest as zeros: where it stands and how it moves now, not the history of its own
    # motion that a cycle feeds back on; 0: the whole window (with actor_reads_generated)
    actor_generated_recent: int = 0
    # False: G's velocity channels are shown as zeros too. With actor_generated_recent=1 the actor then sees where it
    # stands relative to the operator but not how it moves: the closed loop has no velocity state of its own, so it
    # cannot swing back and forth along one line (needs input_features "kinematic", whose channels it masks)
    actor_reads_generated_velocity: bool = True
    # -- backprop trainer: times the energy distance between the batch's Generated windows (the last one of each
    # episode and every distribution_every samples before it) and as many demonstration windows, described by
    # their sorted speeds (window_distribution.py); 0: off
    distribution_weight: float = 0.0
    distribution_every: int = 10
    # the same weight also times a second energy distance, over windows this many samples long cut end to end
    # (the Generated episodes from their newest sample back, the demonstration's windows likewise): a steady cycle
    # gives every second the same sorted speeds, where the take's seconds differ; 0: off
    distribution_short_steps: int = 0
    # > 0: both speed terms describe a window by log(speed + this floor) instead of the speed: a pause (speeds
    # under a millimetre per step) then weighs as much as a burst, where in millimetres it is lost beside the fast
    # steps; the logarithm's unit is smaller, so the weight must be larger for the same pull; 0: millimetres
    distribution_log_speed_floor_mm: float = 0.0
    # "short" or "both": the short windows' term, or both speed terms, describe a window by its speeds over the
    # mean speed of the motion it styles (a take's 5 s window: its own; a Generated window: the content's over the
    # same samples, at least distribution_relative_floor_mm), the short windows cut from the end of each 5 s
    # window: the take's rhythm, its pauses and bursts around its own pace, asked of G around the operator's pace,
    # whatever that pace is. "none": speeds in millimetres, which the content's pace (content_speed_mm) mostly sets
    distribution_relative: str = "none"
    distribution_relative_floor_mm: float = 1.0
    # times (p_G - p_S)², p a share of steps slower than distribution_pause_below of a pace, counted softly (a
    # logistic of width distribution_pause_softness) so that it has a gradient: p_S of the take's steps against
    # their window's mean speed, p_G of the batch's Generated steps against the content's same step, over the steps
    # where the content moves at least distribution_relative_floor_mm (hesitating while the operator moves, not
    # stopping with the operator). A pause is a few steps of the take's that the energy distances hardly see; 0: off
    distribution_pause_weight: float = 0.0
    distribution_pause_below: float = 0.15
    distribution_pause_softness: float = 0.1
    # times the mean squared difference between the slowest distribution_slow_tail_share of G's steps and of the
    # take's, as quantiles (distribution_slow_tail_levels of them), each step's speed read against a pace as by the
    # pause count above: where the energy distances and the count leave G's slowest steps at half the pace, this
    # pulls exactly those steps towards the take's hesitations; 0: off
    distribution_slow_tail_weight: float = 0.0
    distribution_slow_tail_share: float = 0.1
    distribution_slow_tail_levels: int = 20
    # the short windows' term's weight; 0: distribution_weight (relative speeds are unitless, so the same pull
    # needs another weight than millimetres do)
    distribution_short_weight: float = 0.0
    # times a third energy distance, between the same windows described by their velocity's autocorrelation at
    # lags 1..distribution_autocorrelation_lags (window_distribution.py): sorted speeds do not see order, and a
    # cycle repeats itself at its period where the take does not; 0: off. The evaluation's periodicity
    # diagnostic reads the same profile, so it cannot judge a policy trained with this term
    distribution_autocorrelation_weight: float = 0.0
    distribution_autocorrelation_lags: int = 25
    # whose windows that term describes: "generated" (G, the operator's motion and the style's together) or
    # "offset" (G minus the content: what the style adds, where the shipped policies' cycles are)
    distribution_autocorrelation_of: str = "generated"
    # -- content of the training episodes (content.py)
    # "walk": a piecewise constant-velocity walk (speed uniform in content_speed_mm, a new direction with
    # content_turn_probability, a pause with content_pause_probability). "thesis" (original code): each axis
    # steps by U(+-content_axis_step_mm) per step, all three re-drawn with content_turn_probability per step
    content_process: str = "walk"
    content_speed_mm: tuple[float, float] = (1.0, 6.0)  # per step, uniform
    content_turn_probability: float = 0.08  # per step, a new random direction and speed
    content_pause_probability: float = 0.1  # per direction change, the walk stands still instead
    content_axis_step_mm: float = 6.0  # "thesis" content process
    # -- style demonstration
    # "resample": the take resampled on its timestamps at rate_hz; "every_tenth" (original code): every 10th
    # line of the file, whatever its timestamps
    style_sampling: str = "resample"
    style_cut: int = -1  # -1: a random demonstration window per episode; N >= 0: always window N (original: one fixed 5 s cut)
    # -- reward and bookkeeping
    reward: RewardWeights = field(default_factory=RewardWeights)
    # "channels": Gram = Fᵀ·F over time, channels x channels (256 x 256); "time" (original code): F·Fᵀ of the
    # pooled 25 x 256 features, time x time (25 x 25)
    gram_orientation: str = "channels"
    # "speed": L_v = (|ΔG| - |ΔS|)² of the speeds; "axis" (original code): the per-axis mean of (|ΔG_k| - |ΔS_k|)²;
    # "quantiles" (not in the thesis): the window's sorted speeds against S's (losses.speed_quantile_loss)
    velocity_loss: str = "speed"
    kinematic_span: int = 1  # samples whose kinematic mean and spread the kinematic loss compares (losses.py)
    checkpoint_every_episodes: int = 50
    log_every_episodes: int = 5

    @property
    def scores_batches(self) -> bool:
        """True when a batch-level term (train_backprop.distribution_term) is on."""
        return bool(self.distribution_weight or self.distribution_autocorrelation_weight
                    or self.distribution_pause_weight or self.distribution_slow_tail_weight)

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"preset field {name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        if not 0.0 <= self.action_noise_final <= 1.0:
            raise ValueError(f"preset field action_noise_final must be within [0, 1], got {self.action_noise_final}")
        if self.action_noise_clip <= 0 or self.content_axis_step_mm < 0 or self.batch_norm_eps <= 0 or self.adam_eps <= 0:
            raise ValueError("preset fields action_noise_clip, batch_norm_eps and adam_eps must be positive, "
                             "content_axis_step_mm not negative")
        if min(self.backprop_iterations, self.backprop_batch_episodes) < 1 or min(self.backprop_lr,
                                                                                   self.backprop_grad_clip) <= 0:
            raise ValueError("preset fields backprop_iterations, backprop_batch_episodes, backprop_lr and "
                             "backprop_grad_clip must be positive")
        if self.offset_leak_time_s <= 0:
            raise ValueError(f"preset field offset_leak_time_s must be positive (inf: no leak), got "
                             f"{self.offset_leak_time_s}")
        if self.intent_channels < 0 or self.intent_time_constant_s <= 0:
            raise ValueError(f"preset field intent_channels must not be negative (got {self.intent_channels}) and "
                             f"intent_time_constant_s must be positive (got {self.intent_time_constant_s})")
        if self.intent_repeats < 1 or self.backprop_batch_episodes % self.intent_repeats:
            raise ValueError(f"preset field intent_repeats must be at least 1 and divide backprop_batch_episodes "
                             f"({self.backprop_batch_episodes}), got {self.intent_repeats}")
        if self.intent_source == "window" and (not self.intent_channels or self.intent_repeats != 1):
            raise ValueError("preset field intent_source 'window' needs intent_channels and intent_repeats 1: "
                             "an episode's intent is its window's code, the same for every copy")
        if self.intent_windows < 0 or self.intent_hold_s < 0 or self.intent_blend_s < 0 \
                or self.intent_hold_s + self.intent_blend_s <= 0:
            raise ValueError(f"preset fields intent_windows, intent_hold_s and intent_blend_s must not be negative "
                             f"and a code must last: got {self.intent_windows}, {self.intent_hold_s}, "
                             f"{self.intent_blend_s}")
        if self.intent_repeats > 1 and not self.intent_channels:
            raise ValueError("preset field intent_repeats needs intent_channels: it repeats contents under other "
                             "intents")
        if self.distribution_weight < 0 or self.distribution_every < 1:
            raise ValueError("preset field distribution_weight must not be negative and distribution_every must be "
                             f"at least 1, got {self.distribution_weight} and {self.distribution_every}")
        if not 0 <= self.actor_generated_recent <= self.window_steps or (
                self.actor_generated_recent and not self.actor_reads_generated):
            raise ValueError(f"preset field actor_generated_recent must be within [0, window_steps {self.window_steps}] "
                             f"and needs actor_reads_generated, got {self.actor_generated_recent} with "
                             f"actor_reads_generated={self.actor_reads_generated}")
        if not self.actor_reads_generated_velocity and (self.input_features != "kinematic"
                                                        or not self.actor_reads_generated):
            raise ValueError("preset field actor_reads_generated_velocity=false needs input_features 'kinematic' (the "
                             "only inputs with a velocity channel) and actor_reads_generated")
        if self.distribution_short_steps and not (2 <= self.distribution_short_steps <= self.window_steps
                                                  and self.distribution_weight):
            raise ValueError(f"preset field distribution_short_steps must be 0 or within [2, window_steps "
                             f"({self.window_steps})], and needs distribution_weight; got "
                             f"{self.distribution_short_steps} with weight {self.distribution_weight}")
        if self.distribution_log_speed_floor_mm < 0 or self.distribution_log_speed_floor_mm and not self.distribution_weight:
            raise ValueError(f"preset field distribution_log_speed_floor_mm must not be negative and needs "
                             f"distribution_weight; got {self.distribution_log_speed_floor_mm} with weight "
                             f"{self.distribution_weight}")
        if self.distribution_relative != "none" and not (self.distribution_weight and self.distribution_relative_floor_mm > 0
                                                         and not self.distribution_log_speed_floor_mm):
            raise ValueError(f"preset field distribution_relative needs distribution_weight and a positive "
                             f"distribution_relative_floor_mm, and excludes distribution_log_speed_floor_mm; got "
                             f"weight {self.distribution_weight}, floor {self.distribution_relative_floor_mm} and log "
                             f"floor {self.distribution_log_speed_floor_mm}")
        if self.distribution_relative == "short" and not self.distribution_short_steps:
            raise ValueError("preset field distribution_relative 'short' needs distribution_short_steps")
        if self.distribution_pause_weight < 0 or self.distribution_pause_weight and not (
                0 < self.distribution_pause_below < 1 and self.distribution_pause_softness > 0):
            raise ValueError(f"preset field distribution_pause_weight must not be negative, distribution_pause_below "
                             f"must lie within (0, 1) and distribution_pause_softness be positive; got "
                             f"{self.distribution_pause_weight}, {self.distribution_pause_below} and "
                             f"{self.distribution_pause_softness}")
        if self.distribution_slow_tail_weight < 0 or self.distribution_slow_tail_weight and not (
                0 < self.distribution_slow_tail_share <= 1 and self.distribution_slow_tail_levels >= 1):
            raise ValueError(f"preset field distribution_slow_tail_weight must not be negative, "
                             f"distribution_slow_tail_share must lie within (0, 1] and distribution_slow_tail_levels "
                             f"be at least 1; got {self.distribution_slow_tail_weight}, "
                             f"{self.distribution_slow_tail_share} and {self.distribution_slow_tail_levels}")
        if self.distribution_short_weight < 0 or self.distribution_short_weight and not self.distribution_short_steps:
            raise ValueError(f"preset field distribution_short_weight must not be negative and needs "
                             f"distribution_short_steps, got {self.distribution_short_weight}")
        if self.distribution_autocorrelation_weight < 0 or self.distribution_autocorrelation_weight and not (
                1 <= self.distribution_autocorrelation_lags <= self.window_steps - 3):
            raise ValueError(f"preset field distribution_autocorrelation_weight must not be negative and "
                             f"distribution_autocorrelation_lags must be within [1, window_steps - 3 "
                             f"({self.window_steps - 3})], got {self.distribution_autocorrelation_weight} and "
                             f"{self.distribution_autocorrelation_lags}")
        if self.scores_batches and self.trainer != "backprop":
            raise ValueError("preset field distribution_weight needs trainer 'backprop', as do "
                             "distribution_autocorrelation_weight, distribution_pause_weight and "
                             "distribution_slow_tail_weight: they score a batch of episodes")
        if self.intent_channels and (self.trainer != "backprop" or self.window_mode != "sliding"):
            raise ValueError("preset field intent_channels needs trainer 'backprop' and window_mode 'sliding': "
                             "only the backprop trainer and the sliding online policy feed the intent")


# the named choices of the preset's string fields (the modules that read them say what each means)
CHOICES: dict[str, tuple[str, ...]] = {
    "conv_padding": ("valid", "same"), "critic_action_path": ("concat", "dense"),
    "batch_norm_mode": ("batch", "inference"), "actor_critics": ("q1", "mean"),
    "distribution_autocorrelation_of": ("generated", "offset"),
    "distribution_relative": ("none", "short", "both"),
    "content_process": ("walk", "thesis"), "style_sampling": ("resample", "every_tenth"),
    "gram_orientation": ("channels", "time"), "velocity_loss": ("speed", "axis", "quantiles"),
    "loss_network": ("project", "thesis"), "weight_init": ("torch", "keras"), "trainer": ("td3", "backprop"),
    "intent_source": ("process", "window"), "kinematic_reference": ("pooled", "window"),
}


def offset_limits(preset: Preset) -> tuple[float, ...]:
    """The per-axis |G - C| limit at each sample index of a window (offset action modes); for
    ``content_offset`` actions, which are the offset, the action's own bound."""
    if preset.action_mode == "content_offset":
        return (preset.action_scale * preset.robot_threshold_mm,) * preset.window_steps
    widest, end, steps = preset.offset_limit_mm, preset.offset_limit_end_mm, max(preset.offset_taper_steps, 1)
    if end >= widest:
        return (widest,) * preset.window_steps
    last = preset.window_steps - 1
    return tuple(widest + (end - widest) * min(max(i - (last - steps), 0) / steps, 1.0) for i in range(last + 1))


THESIS = Preset(
    name="thesis",
    loss_network="thesis",
    conv_padding="same",
    critic_action_path="dense",
    inputs_in_mm=True,
    batch_norm_mode="inference",
    batch_norm_eps=1e-3,
    weight_init="keras",
    adam_eps=1e-7,
    noise_clip=0.05,  # +-15 mm
    action_noise_clip=0.05,  # +-15 mm
    action_noise_final=0.0,
    actor_critics="mean",
    target_update_every_step=True,
    learning_starts=50 * 49,  # 50 episodes of random actions
    content_process="thesis",
    content_turn_probability=0.02,
    style_sampling="every_tenth",
    style_cut=0,
    gram_orientation="time",
    velocity_loss="axis",
)

CPU = Preset(
    name="cpu",
    ae_channels=256,  # the loss network is cheap; keep it as in the thesis
    conv_channels=(16, 16, 16),
    actor_hidden=(128, 128),
    critic_extra_hidden=128,
    input_features="kinematic",
    input_alignment="right",  # the current sample at a fixed index: far fewer updates to learn tracking
    # velocities relative to the content's, within a bounded offset: in this budget plain velocities drift off
    # into states that cost far more, and absolute offsets saturate at the bounds (docs/experiments.md)
    action_mode="content_velocity",
    action_scale=0.06,  # +-18 mm per step per axis on top of the content's own step: angry needs ~20 mm/step
    offset_limit_mm=17.0,  # the robot target stays within 17 mm per axis (29 mm) of the operator's
    initial_offset_mm=17.0,  # a window starts where the previous one's offset left the robot
    action_noise=0.01,  # 3 mm: the calm and sad styles live in millimetre wobbles
    actor_saturation_penalty=0.05,
    critic_lr=1e-3,
    actor_lr=3e-4,
    gamma=0.9,  # every loss but the Gram ones depends on the last few actions only: a short horizon suffices
    tau=5e-3,
    buffer_size=25_000,
    batch_size=64,
    learning_starts=2_000,
    episodes=400,
    ae_corpus_windows=3000,
    ae_epochs=15,
    checkpoint_every_episodes=25,
    # the Gram style loss hardly separates the styles (see losses.py); the kinematic term carries the style,
    # and L_p keeps the offsets no larger than the style needs
    reward=RewardWeights(position=10.0, endpoint=10.0, kinematic=1.0),
)

# The cpu preset on a stream: sliding windows (no window starts, online or in training) and a squashed
# offset limit instead of a clip (no absorbing walls). Episodes are 10 s; the content walk spans the
# operator speeds a user drives at (up to 15 mm per 0.1 s).
SLIDING = dataclasses.replace(
    CPU,
    name="sliding",
    window_mode="sliding",
    action_mode="squashed_velocity",
    offset_limit_mm=30.0,
    initial_offset_mm=10.0,
    episode_steps=99,
    episodes=150,
    content_speed_mm=(0.5, 15.0),
    kinematic_span=10,
)

# The sliding preset's environment, reward and actor, trained by backpropagation through the rollout instead of
# TD3. The actor stays in eval mode (batch norm as its affine map), as it then runs in the daemon.
BACKPROP = dataclasses.replace(
    SLIDING,
    name="backprop",
    trainer="backprop",
    batch_norm_mode="inference",
    backprop_iterations=600,  # docs/experiments.md
)

PRESETS: dict[str, Preset] = {p.name: p for p in (THESIS, CPU, SLIDING, BACKPROP)}


NAME_IN_FILES_MAX = 100  # characters of a preset's name in a file name; most file systems stop at 255 bytes


def file_name_of(preset: Preset) -> str:
    """The preset's name as file names carry it (checkpoints, recordings): itself if short, else its first
    characters and a digest of the whole, so that many ``--set`` overrides still give a distinct, valid name."""
    if len(preset.name) <= NAME_IN_FILES_MAX:
        return preset.name
    digest = hashlib.sha1(preset.name.encode()).hexdigest()[:12]
    return f"{preset.name[:NAME_IN_FILES_MAX - len(digest) - 1]}~{digest}"


def get_preset(name: str) -> Preset:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; known presets: {', '.join(PRESETS)}") from None


def preset_to_dict(preset: Preset) -> dict:
    return dataclasses.asdict(preset)


def preset_from_dict(data: dict) -> Preset:
    values = dict(data)
    values["reward"] = RewardWeights(**values.get("reward", {}))
    for key in ("conv_channels", "actor_hidden", "content_speed_mm"):
        if key in values:
            values[key] = tuple(values[key])
    return Preset(**values)


def _parse_value(key: str, text: str, current: object) -> object:
    """``text`` as YAML, checked against the type of the field's ``current`` value."""
    value = yaml.safe_load(text)
    if isinstance(current, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if isinstance(current, tuple) and isinstance(value, list) and all(type(v) is type(current[0]) for v in value):
        value = tuple(value)
    if type(value) is not type(current):
        raise ValueError(f"preset field {key}: {text!r} is not a {type(current).__name__}")
    return value


def with_overrides(preset: Preset, overrides: list[str]) -> Preset:
    """``preset`` with ``KEY=VALUE`` fields replaced (``offset_limit_mm=30``, ``reward.endpoint=300``).

    The name records the overrides (``cpu+offset_limit_mm=30``), so checkpoints of different settings
    never resume one another and a policy file says how it was trained."""
    if not overrides:
        return preset
    fields, rewards = preset_to_dict(preset), dataclasses.asdict(preset.reward)
    for item in overrides:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"preset override {item!r} is not KEY=VALUE")
        if key.startswith("reward."):
            name = key.removeprefix("reward.")
            if name not in rewards:
                raise ValueError(f"unknown reward weight {name!r}; known: {', '.join(rewards)}")
            rewards[name] = _parse_value(key, text, rewards[name])
        elif key in fields and key not in ("name", "reward"):
            fields[key] = _parse_value(key, text, getattr(preset, key))
        else:
            known = ", ".join(k for k in fields if k not in ("name", "reward"))
            raise ValueError(f"unknown preset field {key!r}; known: {known}, reward.<weight>")
    fields["reward"] = rewards
    fields["name"] = "+".join([preset.name, *(item.replace(" ", "") for item in overrides)])
    return preset_from_dict(fields)
