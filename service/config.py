"""The daemon's configuration: typed dataclasses, loaded from YAML and validated at start.

Defaults are the values a user gets with an empty file; ``config/default.yaml`` spells them out.
The Panda's limits are Franka's published ones (joint space and Cartesian).

One path builds every config: the YAML file's data, with ``--set KEY=VALUE`` overrides (and the
daemon's own flags, turned into overrides) merged in, goes through ``config_schema.build``, so types,
bounds and unknown keys are checked the same way whichever way a value came in.

The daemon runs one mode, chosen by ``robot.model`` and ``teo.scene``. A section that only one mode
reads (``MODE_SECTIONS``) is validated when that mode runs and ignored (left at its defaults, with a
warning) otherwise: a TEO config never fails on the Panda's joint limits.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from policies.cgda.config import CgdaConfig, IronModeConfig
from policies.npst3.rest_fade import RestFadeConfig
from service.config_schema import ConfigError, bounded, build
from service.robots.teo import TeoConfig

Vector3 = list[float]
Mode = Literal["teleop", "paint", "iron"]

log = logging.getLogger(__name__)


@dataclass
class ZenohConfig:
    mode: Literal["peer", "client"] = "peer"
    listen: list[str] = field(default_factory=lambda: ["tcp/127.0.0.1:7447"])
    connect: list[str] = field(default_factory=list)
    multicast_scouting: bool = False
    key_prefix: str = "npst"
    config_file: str | None = None
    """Zenoh's own JSON5 config (TLS, mTLS, user/password, access control, ...), merged in: what it sets
    wins over ``mode``/``listen``/``connect``/``multicast_scouting`` left at their defaults here."""
    cmd_max_rate_hz: float = bounded(2000.0, min=1.0, max=100_000.0)
    """Zenoh downsampling of incoming ``cmd`` puts, per link: a flood is dropped before Python sees it."""
    max_message_bytes: int = bounded(1 << 20, min=4096, max=1 << 30)
    """Zenoh refuses larger messages on receipt (``transport/link/rx/max_message_size``)."""
    style_queue: int = bounded(16, min=1, max=10_000)
    """Style queries waiting for an answer; more are dropped (the querier times out)."""
    duplicate_check_s: float = bounded(1.0, min=0.0, max=30.0)
    """How long to look for a daemon already serving this robot name before starting (0: don't)."""
    close_timeout_s: float = bounded(2.0, min=0.1, max=60.0)
    """Longest wait at shutdown for the thread answering queries to finish."""


@dataclass
class CartesianLimits:
    max_velocity: float = bounded(1.7, min=1e-3, max=1.7)
    max_acceleration: float = bounded(13.0, min=1e-3, max=13.0)
    max_jerk: float = bounded(6500.0, min=1e-3, max=6500.0)
    hint_velocity_share: float = bounded(0.95, min=0.05, max=1.0)
    """Share of ``max_velocity`` an operator's velocity hint may reach once handed to Ruckig."""
    wall_deceleration_share: float = bounded(0.5, min=0.05, max=1.0)
    """Share of ``max_acceleration`` the arm is assumed to brake with before a workspace wall: a hint
    towards a wall is limited so that this braking still stops the arm inside the box."""
    target_deceleration_share: float = bounded(0.5, min=0.05, max=1.0)
    """Share of ``max_acceleration`` the arm is assumed to brake with before the target: a hint is
    limited so that it cannot carry the arm past the target by more than the distance still to go."""


@dataclass
class Workspace:
    """Axis-aligned box in the robot base frame that the end effector never leaves (metres)."""

    min: Vector3 = bounded(default_factory=lambda: [0.25, -0.45, 0.15], length=3, min=-2.0, max=2.0)
    max: Vector3 = bounded(default_factory=lambda: [0.75, 0.45, 0.75], length=3, min=-2.0, max=2.0)


@dataclass
class JointLimits:
    lower: list[float] = field(default_factory=lambda: [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
    upper: list[float] = field(default_factory=lambda: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    max_velocity: list[float] = field(default_factory=lambda: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
    max_acceleration: list[float] = field(default_factory=lambda: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
    max_jerk: list[float] = field(default_factory=lambda: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])
    """Used by the joint-space brake after a fault (the IK limits velocity and acceleration only)."""
    margin: float = bounded(0.05, min=0.0, max=0.5)
    """Radians kept clear of each position limit by the IK."""
    at_rest_speed: float = bounded(0.05, min=1e-4, max=1.0)
    """rad/s: after a fault the arm counts as braked to rest once every joint is slower than this (the IK
    may still settle its posture slowly in the null space)."""
    brake_share: float = bounded(0.9, min=0.05, max=1.0)
    """Share of each joint's ``max_acceleration`` and ``max_jerk`` the joint-space brake uses after a fault."""


@dataclass
class IkConfig:
    damping: float = bounded(0.05, min=1e-6, max=10.0)
    position_gain: float = bounded(1.0, min=0.0, max=1.0)
    orientation_weight: float = bounded(0.3, min=0.0, max=10.0)
    posture_gain: float = bounded(0.5, min=0.0, max=100.0)
    velocity_scale: float = bounded(0.9, min=0.05, max=1.0)
    """Fraction of each joint's velocity and acceleration limit the IK may command."""


@dataclass
class ActuatorConfig:
    stiffness: float = bounded(4000.0, min=1.0, max=1e6)
    damping: float = bounded(400.0, min=0.0, max=1e5)


@dataclass
class RobotConfig:
    name: str = "panda"
    model: Literal["panda", "teo"] = "panda"
    """``panda``: the teleoperation mode; ``teo``: TEO's collaborative paint (CGDA + OET)."""
    home: list[float] = field(default_factory=lambda: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
    joints: JointLimits = field(default_factory=JointLimits)
    cartesian: CartesianLimits = field(default_factory=CartesianLimits)
    workspace: Workspace = field(default_factory=Workspace)
    ik: IkConfig = field(default_factory=IkConfig)
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig)
    use_menagerie: bool = False


@dataclass
class CommandConfig:
    max_payload_bytes: int = bounded(4096, min=64, max=1 << 20)
    out_of_workspace: Literal["clamp", "reject"] = "clamp"
    max_target_speed: float = bounded(1.5, min=0.0, max=1.7)
    """Operator velocity hints are clipped to this (m/s) before Ruckig sees them."""
    velocity_filter: float = bounded(0.3, min=0.0, max=1.0)
    """Smoothing factor of the target-velocity estimate from consecutive commands (1 = no smoothing)."""
    max_age_s: float | None = bounded(None, min=0.001, max=3600.0)
    """Reject a command whose ``stamp`` (sender wall clock) is older than this, reason ``late``; None: off."""
    seq_reset_s: float = bounded(1.0, min=0.0, max=3600.0)
    """A ``seq`` lower than the sender's last is rejected, unless the sender was silent this long (a restart)."""
    max_rate_hz: float = bounded(2000.0, min=1.0, max=100_000.0)
    """Commands per second the inbox looks at; the rest are rejected unread (reason ``rate_limited``)."""


@dataclass
class ControlConfig:
    physics_rate_hz: int = bounded(1000, min=100, max=2000)
    state_rate_hz: float = bounded(100.0, min=1.0, max=1000.0)
    watchdog_timeout_s: float = bounded(0.1, min=0.005, max=10.0)
    require_operator: bool = False
    operator_policy: Literal["any", "exclusive", "takeover"] = "any"
    """``any``: every command counts; ``exclusive``: only the active operator's (until its token is lost);
    ``takeover``: any live operator's command makes it the active one."""
    fault_exit_after_s: float = bounded(2.0, min=0.1, max=600.0)
    """After a fault the arm is braked to rest, ``alive`` withdrawn, and the daemon exits non-zero this much later."""
    tick_stats_window: int = bounded(5000, min=10, max=1_000_000)
    isolation: Literal["process", "thread"] = "process"
    """``process``: the 1 kHz loop, the robot and the style stage run in a control process of their own, which
    Zenoh callbacks, publishing and recording (in the daemon's process) cannot delay; ``thread``: all in one process."""
    process_start_timeout_s: float = bounded(180.0, min=1.0, max=3600.0)
    """Longest wait for the control process to load the robot and the style policies (torch) at start."""
    process_stop_timeout_s: float = bounded(5.0, min=0.1, max=600.0)
    """Longest wait for the control process to stop cleanly before it is terminated."""
    process_reply_timeout_s: float = bounded(2.0, min=0.01, max=60.0)
    """Longest wait for the control process to answer a style request (the querier gets an error instead)."""
    process_link_period_s: float = bounded(0.005, min=0.0005, max=0.1)
    """How often the control process hands its events, style changes and policy steps to the daemon."""
    realtime_priority: int = bounded(10, min=0, max=99)
    """SCHED_FIFO priority of the control process's threads (``isolation: process``), so that ordinary
    processes cannot hold the loop off its CPU; needs CAP_SYS_NICE or an ``rtprio`` limit, else the loop runs
    with ordinary scheduling and says so. 0: ordinary scheduling. The policy worker stays ordinary."""
    cpus: list[int] = field(default_factory=list)
    """CPUs the control process (``isolation: process``) runs on; the daemon, Zenoh and the policy worker then
    run on the others. Empty: the operating system places every process. Give the loop a CPU nothing else
    needs (on Linux, one kept from other programs with ``isolcpus`` or a cpuset, where the lab can)."""
    wait: Literal["sleep", "spin"] = "sleep"
    """How the control process waits for each tick: ``sleep`` frees its CPU until the deadline; ``spin`` keeps
    it busy (the loop's caches stay warm, the tick's compute is shorter), so it needs ``cpus`` of its own. At a
    real-time priority the spin also leaves that CPU's own kernel threads only Linux's real-time throttling
    share (``kernel.sched_rt_runtime_us``, 5 % by default): give it a CPU kept free of other work."""
    thread_stop_timeout_s: float = bounded(5.0, min=0.1, max=120.0)
    """Longest wait at shutdown for each of the daemon's threads (control, I/O) to end."""
    planner_stop_timeout_s: float = bounded(10.0, min=0.1, max=600.0)
    """Longest wait at shutdown for OET's planner thread (paint, iron) to finish the plan under way."""

    @property
    def spins(self) -> bool:
        """Whether the loop busy-waits to each tick (``wait: spin``)."""
        return self.wait == "spin"


PREWARM_SHARE = 0.1  # most of a policy period the worker's prewarm may take (it polls up to twice that)


@dataclass
class PolicyConfig:
    style: str = "none"
    strength: float = bounded(1.0, min=0.0, max=1.0)
    rate_hz: float = bounded(10.0, min=1.0, max=100.0)
    window_s: float = bounded(5.0, min=0.5, max=60.0)
    weights_dir: str = "policies/weights"
    styles: list[str] = field(default_factory=lambda: ["angry", "happy", "calm", "sad"])
    max_offset_m: float = bounded(0.1, min=0.001, max=1.0)
    """A policy target farther than this from the operator's (or not finite) is dropped for the operator's."""
    step_timeout_s: float = bounded(1.0, min=0.01, max=60.0)
    """Longest wait for the worker's answer to one step; a later answer is recognised by its id and dropped."""
    worker_start_timeout_s: float = bounded(120.0, min=1.0, max=3600.0)
    """Longest wait for the worker process to load the style policies; styles are off if it takes longer."""
    worker_stop_timeout_s: float = bounded(5.0, min=0.1, max=120.0)
    """Longest wait at shutdown for the policy thread, then for the worker process before it is terminated."""
    worker_prewarm_ms: float = bounded(3.0, min=0.0, max=50.0)
    """The style worker wakes this long before the step it expects (one policy period after the last),
    runs its actor once on zeros, then polls the pipe without sleeping until the request comes, or this
    long past the expected time (then it blocks again). A step after a sleep runs several times slower
    than one back to back; the price is the polling, up to twice this much of one CPU per period while a style
    is on (at 10 Hz, 3 ms: 1.4-1.7 % of one core measured by ``npst bench policy``). At most a tenth of the
    period. 0: the worker blocks on the pipe between steps."""
    intent_seed: int = bounded(0, min=0, max=2**31 - 1)
    """Seed of the random intent a policy trained with one reads (policies/npst3/intent.py); each style its own
    stream, from this seed plus the style's place in ``styles``. Other policies ignore it."""
    rest: RestFadeConfig = field(default_factory=RestFadeConfig)
    """The style fades out while the operator holds still (policies/npst3/rest_fade.py)."""


@dataclass
class RecordingConfig:
    directory: str = "recordings"
    enabled: bool = True
    rate_hz: float = bounded(50.0, min=1.0, max=1000.0)
    trail_seconds: float = bounded(5.0, min=0.1, max=600.0)
    """How much history of the targets and the end effector the Trails view shows."""
    flush_interval_s: float = bounded(0.4, min=0.05, max=60.0)
    """Time between flushes of the buffered columns and of Rerun's batcher: what a SIGKILL can lose is
    at most about twice this; larger chunks keep the file's index smaller."""
    flush_timeout_s: float = bounded(5.0, min=0.1, max=600.0)
    """Longest wait for a live viewer (--rerun-connect) when flushing; the file never waits on it."""
    rotate_after_s: float = bounded(600.0, min=1.0, max=86_400.0)
    """A long run starts a new segment file after this long so the footer index stays bounded."""
    max_total_mb: float = bounded(10_000.0, min=0.0, max=1e9)
    """Retention: the oldest ``.rrd`` files in the directory are deleted beyond this total (0: no limit)."""
    max_age_h: float = bounded(0.0, min=0.0, max=1e6)
    """Retention: ``.rrd`` files older than this are deleted (0: no limit). Never the file being written."""
    min_free_mb: float = bounded(200.0, min=0.0, max=1e9)
    """Recording stops with an error event when the disk has less free space than this; control goes on."""


@dataclass
class PaintModeConfig:
    """The daemon's paint mode (``robot.model: teo``)."""

    seed: int = bounded(0, min=0, max=2**31 - 1)
    """Seed of the evolutionary search, so a run can be repeated."""
    paint_check_every: int = bounded(5, min=1, max=1000)
    """Physics ticks between two checks of which cells the executed tool has painted."""
    max_cells_per_message: int = bounded(256, min=1, max=100_000)
    restart_when_done: bool = False
    """Start a fresh wall by itself when the wall is finished (otherwise wait for a reset)."""


@dataclass
class DaemonConfig:
    zenoh: ZenohConfig = field(default_factory=ZenohConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    control: ControlConfig = field(default_factory=ControlConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    recording: RecordingConfig = field(default_factory=RecordingConfig)
    paint: PaintModeConfig = field(default_factory=PaintModeConfig)
    cgda: CgdaConfig = field(default_factory=CgdaConfig)
    teo: TeoConfig = field(default_factory=TeoConfig)
    iron: IronModeConfig = field(default_factory=IronModeConfig)  # TEO's iron mode (teo.scene: iron)

    @property
    def mode(self) -> Mode:
        """The mode the daemon runs: the Panda's teleoperation, or TEO's paint or iron."""
        return mode_of(self.robot.model, self.teo.scene)

    def __post_init__(self) -> None:
        if self.mode == "teleop":
            _check_panda(self)
            _check_placement(self.control)
            if self.policy.rest.problem():
                raise ConfigError(f"config section 'policy.rest': {self.policy.rest.problem()}")
            period_ms = 1000.0 / self.policy.rate_hz
            if self.policy.worker_prewarm_ms > PREWARM_SHARE * period_ms:
                raise ConfigError(f"config key 'policy.worker_prewarm_ms' = {self.policy.worker_prewarm_ms:g} is more "
                                  f"than {PREWARM_SHARE:.0%} of the policy period ({period_ms:g} ms at policy.rate_hz "
                                  f"{self.policy.rate_hz:g}): the worker would poll up to twice that each period")


def _check_placement(control: ControlConfig) -> None:
    """``cpus`` and ``wait`` place the control process: they need one (whether the CPUs exist is checked
    when it starts, on the machine that runs it)."""
    if control.cpus and control.isolation != "process":
        raise ConfigError("config key 'control.cpus' needs control.isolation: process (a thread cannot have CPUs "
                          "of its own)")
    if any(cpu < 0 for cpu in control.cpus) or len(set(control.cpus)) != len(control.cpus):
        raise ConfigError(f"config key 'control.cpus' = {control.cpus} must list distinct CPU numbers >= 0")
    if control.spins and not control.cpus:
        raise ConfigError("config key 'control.wait' = spin needs control.cpus: a spinning loop holds its CPU, "
                          "which the daemon's Zenoh threads and the policy worker would otherwise wait for")


def _check_panda(config: DaemonConfig) -> None:
    """What no single field can check: the Panda's workspace box, joint limits and home pose agree."""
    box = config.robot.workspace
    if any(lo >= hi for lo, hi in zip(box.min, box.max)):
        raise ConfigError("config key 'robot.workspace' needs min < max on every axis")
    joints, home = config.robot.joints, config.robot.home
    for key in ("lower", "upper", "max_velocity", "max_acceleration", "max_jerk"):
        if len(getattr(joints, key)) != len(home):
            raise ConfigError(f"config key 'robot.joints.{key}' must have {len(home)} elements")
    if any(v <= 0 for v in joints.max_velocity + joints.max_acceleration + joints.max_jerk):
        raise ConfigError("config key 'robot.joints' velocity and acceleration limits must be positive")
    if any(lo >= hi for lo, hi in zip(joints.lower, joints.upper)):
        raise ConfigError("config key 'robot.joints' needs lower < upper for every joint")
    for i, (q, lo, hi) in enumerate(zip(home, joints.lower, joints.upper)):
        if not lo <= q <= hi:
            raise ConfigError(f"config key 'robot.home[{i}]' = {q} is outside the joint limits [{lo}, {hi}]")


# The sections (and keys) only some modes read; every other section applies to all of them.
MODE_SECTIONS: dict[str, tuple[Mode, ...]] = {
    "robot.home": ("teleop",),
    "robot.joints": ("teleop",),
    "robot.cartesian": ("teleop",),
    "robot.workspace": ("teleop",),
    "robot.ik": ("teleop",),
    "robot.actuators": ("teleop",),
    "robot.use_menagerie": ("teleop",),
    "policy": ("teleop",),
    "command.out_of_workspace": ("teleop",),
    "command.max_target_speed": ("teleop",),
    "command.velocity_filter": ("teleop",),
    "command.max_age_s": ("teleop",),
    "command.seq_reset_s": ("teleop",),
    "command.max_rate_hz": ("teleop",),
    "control.watchdog_timeout_s": ("teleop",),
    "control.require_operator": ("teleop",),
    "control.operator_policy": ("teleop",),
    "control.tick_stats_window": ("teleop",),
    "control.isolation": ("teleop",),
    "control.process_start_timeout_s": ("teleop",),
    "control.process_stop_timeout_s": ("teleop",),
    "control.process_reply_timeout_s": ("teleop",),
    "control.process_link_period_s": ("teleop",),
    "control.realtime_priority": ("teleop",),
    "paint": ("paint",),
    "iron": ("iron",),
    "cgda": ("paint", "iron"),
    "teo": ("paint", "iron"),
}


def mode_of(model: str, scene: str) -> Mode:
    if model == "panda":
        return "teleop"
    return "iron" if scene == "iron" else "paint"


def parse_override(text: str) -> tuple[str, Any]:
    """``"control.watchdog_timeout_s=0.2"`` -> ``("control.watchdog_timeout_s", 0.2)``; the value is read
    as YAML, so ``true``, ``null``, ``[1, 2]`` and numbers get their types (validated later, as a file's)."""
    key, equals, value = text.partition("=")
    key = key.strip()
    if not equals or not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set wants KEY=VALUE with a dotted key, e.g. control.watchdog_timeout_s=0.2; got {text!r}")
    try:
        return key, yaml.safe_load(value)
    except yaml.YAMLError as error:
        raise ConfigError(f"config key '{key}': value {value!r} is not valid YAML: {error}") from None


def apply_overrides(data: Any, overrides: Sequence[tuple[str, Any]]) -> Any:
    """A copy of the YAML ``data`` with each dotted key set; ``build`` then validates the result."""
    merged = copy.deepcopy(data) if data is not None else {}
    for key, value in overrides:
        node = merged
        parts = key.split(".")
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict):
                break  # build names the section that is not a mapping
            child = node.setdefault(part, {})
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                raise ConfigError(f"config key '{'.'.join(parts[:depth + 1])}' is a value, not a section: "
                                  f"cannot set '{key}'")
            node = child
        if isinstance(node, dict):
            node[parts[-1]] = value
    return merged


def _mode_of_data(data: dict) -> Mode:
    """The mode a config's raw data asks for (its ``robot.model`` and ``teo.scene`` validated first)."""
    def picked(section: str, key: str) -> dict:
        value = data.get(section)
        return {key: value[key]} if isinstance(value, dict) and key in value else {}

    model = build(RobotConfig, picked("robot", "model"), "robot").model
    scene = build(TeoConfig, picked("teo", "scene"), "teo").scene if model != "panda" else "paint"
    return mode_of(model, scene)


def _without_other_modes(data: dict, mode: Mode) -> dict:
    """``data`` less the sections another mode reads, each one dropped with a warning."""
    kept = dict(data)
    for dotted, modes in MODE_SECTIONS.items():
        if mode in modes:
            continue
        section, _, key = dotted.partition(".")
        holder = kept
        if key:
            if not isinstance(kept.get(section), dict) or key not in kept[section]:
                continue
            holder = kept[section] = dict(kept[section])
        elif section not in kept:
            continue
        holder.pop(key or section)
        log.warning("config key '%s' is ignored: only the %s mode reads it, and this config runs %s",
                    dotted, " and ".join(modes), mode)
    return kept


def build_config(data: Any, overrides: Sequence[str] = (), values: Sequence[tuple[str, Any]] = ()) -> DaemonConfig:
    """Validate YAML ``data`` with ``--set`` style ``overrides`` (``KEY=VALUE``) applied on top, then
    ``values`` (dotted key, typed value: what a command-line flag stands for)."""
    merged = apply_overrides(data, [*(parse_override(text) for text in overrides), *values])
    if not isinstance(merged, dict):
        raise ConfigError(f"config key '<root>' must be a mapping, got {type(merged).__name__}")
    return build(DaemonConfig, _without_other_modes(merged, _mode_of_data(merged)))


def read_yaml(path: str | Path) -> Any:
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"config file {path} does not exist") from None
    except OSError as error:
        raise ConfigError(f"config file {path} cannot be read: {error}") from None
    except yaml.YAMLError as error:
        raise ConfigError(f"config file {path} is not valid YAML: {error}") from None


def load_config(path: str | Path | None, overrides: Sequence[str] = (),
                values: Sequence[tuple[str, Any]] = ()) -> DaemonConfig:
    """Read and validate a YAML config file (``None``: the defaults) with the ``KEY=VALUE`` overrides and
    the typed ``values`` applied on top."""
    return build_config(None if path is None else read_yaml(path), overrides, values)


def effective_data(config: DaemonConfig) -> dict:
    """The config as plain data, less the sections its mode does not read."""
    return _without_other_modes_quiet(_plain(dataclasses.asdict(config)), config.mode)


def _without_other_modes_quiet(data: dict, mode: Mode) -> dict:
    for dotted, modes in MODE_SECTIONS.items():
        if mode not in modes:
            section, _, key = dotted.partition(".")
            (data[section] if key else data).pop(key or section, None)
    return data


def _plain(value: Any) -> Any:
    """Tuples as lists, so that ``yaml.safe_dump`` writes them and they read back the same."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class _ConfigDumper(yaml.SafeDumper):
    """Sections in block style, lists of plain values on one line, as in ``config/default.yaml``."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (dict, list)) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_ConfigDumper.add_representer(list, _represent_list)


def dump_config(config: DaemonConfig) -> str:
    """The effective config as YAML, which ``load_config`` reads back to the same config."""
    header = f"# npst effective config, mode {config.mode}; the sections other modes read are left out\n"
    return header + yaml.dump(effective_data(config), Dumper=_ConfigDumper, sort_keys=False, default_flow_style=False)
