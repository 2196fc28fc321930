"""The Franka Emika Panda simulated in MuJoCo.

The model is built from Franka's published kinematics (Craig's modified Denavit-Hartenberg
parameters), so every body frame ``link1``..``link7`` is the DH frame of that joint and ``hand`` is
the flange frame turned as Franka's hand is mounted. Names follow MuJoCo Menagerie's panda.xml
(``link0``..``link7``, ``hand``, ``joint1``..``joint7``, ``actuator1``..``actuator7``), so the
backend drives either model.
"""

from __future__ import annotations

import importlib.util
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from service.config import ControlConfig, RobotConfig
from service.robots.base import LinkFrame, LinkGeometry, RobotBackend


@dataclass(frozen=True)
class DhRow:
    """One row of Craig's convention: the frame of joint i seen from joint i-1 is
    RotX(alpha) * TransX(a) * RotZ(theta_i) * TransZ(d)."""

    a: float
    d: float
    alpha: float


PANDA_DH: tuple[DhRow, ...] = (
    DhRow(0.0, 0.333, 0.0),
    DhRow(0.0, 0.0, -math.pi / 2),
    DhRow(0.0, 0.316, math.pi / 2),
    DhRow(0.0825, 0.0, math.pi / 2),
    DhRow(-0.0825, 0.384, -math.pi / 2),
    DhRow(0.0, 0.0, math.pi / 2),
    DhRow(0.088, 0.0, math.pi / 2),
)
FLANGE_OFFSET = 0.107
"""Distance from the joint-7 frame to the flange along its z axis (m)."""
TCP_OFFSET = 0.1034
"""Distance from the flange to the tool centre point of Franka's hand, along the flange z axis (m)."""
HAND_YAW = -math.pi / 4
"""Franka's hand is mounted on the flange turned by this angle about the flange z axis."""

ARM_JOINTS = tuple(f"joint{i}" for i in range(1, 8))
LINK_BODIES = tuple(f"link{i}" for i in range(1, 8)) + ("hand",)
TCP_SITE = "tcp"

DEFAULT_ARMATURE = 0.1
"""Reflected rotor inertia added to every joint (kg m^2). Besides standing in for the drives, it keeps
the light distal joints' natural frequency under the actuator stiffness far below the physics rate."""
DEFAULT_JOINT_DAMPING = 0.5
"""Viscous joint friction (N m s/rad)."""


@dataclass(frozen=True)
class LinkShape:
    """Display and inertia shape of one body: a capsule, in that body's frame."""

    body: str
    mass: float
    radius: float
    start: tuple[float, float, float]
    end: tuple[float, float, float]


# Masses are the published identified link masses (Gaz et al., 2019), rounded; inertias follow from
# the capsules, which trace the links' outline loosely.
# link1's capsule reaches down to the floor and so also draws the fixed base, which only turns
# about its own axis with joint 1.
PANDA_SHAPES: tuple[LinkShape, ...] = (
    LinkShape("link1", 4.97, 0.065, (0.0, 0.0, -0.28), (0.0, 0.0, 0.0)),
    LinkShape("link2", 0.65, 0.06, (0.0, 0.0, 0.0), (0.0, -0.316, 0.0)),
    LinkShape("link3", 3.23, 0.055, (0.0, 0.0, -0.1), (0.0825, 0.0, 0.0)),
    LinkShape("link4", 3.59, 0.055, (0.0, 0.0, 0.0), (-0.0825, 0.384, 0.0)),
    LinkShape("link5", 1.23, 0.05, (0.0, 0.0, -0.22), (0.0, 0.0, 0.0)),
    LinkShape("link6", 1.67, 0.05, (0.0, 0.0, -0.04), (0.088, 0.0, 0.0)),
    LinkShape("link7", 0.74, 0.045, (0.0, 0.0, -0.02), (0.0, 0.0, FLANGE_OFFSET)),
    LinkShape("hand", 0.73, 0.03, (0.0, -0.09, 0.06), (0.0, 0.09, 0.06)),
)


def _numbers(*values: float) -> str:
    """Exact MJCF text of numbers, whatever numeric type they come in."""
    return " ".join(repr(float(value)) for value in values)


def _rot_x_quat(angle: float) -> tuple[float, float, float, float]:
    return (math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0)


def _rot_z_quat(angle: float) -> tuple[float, float, float, float]:
    return (math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2))


def _geom_xml(shape: LinkShape) -> str:
    return (f'<geom type="capsule" fromto="{_numbers(*shape.start, *shape.end)}" size="{_numbers(shape.radius)}" '
            f'mass="{_numbers(shape.mass)}"/>')


def panda_mjcf(config: RobotConfig, timestep: float, *, armature: float = DEFAULT_ARMATURE,
               joint_damping: float = DEFAULT_JOINT_DAMPING) -> str:
    """MJCF text of the Panda arm with its hand (without fingers) and a ``tcp`` site."""
    limits = config.joints
    if len(limits.lower) != len(PANDA_DH) or len(limits.upper) != len(PANDA_DH):
        raise ValueError(f"the Panda has {len(PANDA_DH)} joints; config gives {len(limits.lower)} limits")
    shapes = {shape.body: shape for shape in PANDA_SHAPES}

    hand = (f'<body name="hand" pos="{_numbers(0, 0, FLANGE_OFFSET)}" quat="{_numbers(*_rot_z_quat(HAND_YAW))}" '
            f'gravcomp="1">{_geom_xml(shapes["hand"])}'
            f'<site name="{TCP_SITE}" pos="{_numbers(0, 0, TCP_OFFSET)}" size="0.01"/></body>')
    chain = hand
    for index in reversed(range(len(PANDA_DH))):
        row = PANDA_DH[index]
        name = f"link{index + 1}"
        # RotX(alpha) TransX(a) RotZ(theta) TransZ(d): TransZ commutes with the joint's RotZ, so the
        # body sits at TransX(a) + RotX(alpha) * (0, 0, d) and the hinge turns about its own z.
        position = (row.a, -math.sin(row.alpha) * row.d, math.cos(row.alpha) * row.d)
        chain = (f'<body name="{name}" pos="{_numbers(*position)}" quat="{_numbers(*_rot_x_quat(row.alpha))}" '
                 f'gravcomp="1"><joint name="joint{index + 1}" '
                 f'range="{_numbers(limits.lower[index], limits.upper[index])}"/>'
                 f'{_geom_xml(shapes[name])}{chain}</body>')

    stiffness, damping = config.actuators.stiffness, config.actuators.damping
    # A position servo plus a velocity damper whose set-point is the commanded joint velocity: the
    # damping then acts on the velocity error, so the arm does not lag a moving command.
    joints = range(len(PANDA_DH))
    actuators = "".join(
        f'<position name="actuator{i + 1}" joint="joint{i + 1}" kp="{_numbers(stiffness)}" '
        f'ctrlrange="{_numbers(limits.lower[i], limits.upper[i])}"/>' for i in joints) + "".join(
        f'<velocity name="damper{i + 1}" joint="joint{i + 1}" kv="{_numbers(damping)}"/>' for i in joints)
    # implicitfast integrates the actuators' velocity feedback implicitly, so large kv stays stable.
    return f"""<mujoco model="{config.name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_numbers(timestep)}" integrator="implicitfast"/>
  <default>
    <joint type="hinge" axis="0 0 1" armature="{_numbers(armature)}" damping="{_numbers(joint_damping)}"/>
    <geom contype="0" conaffinity="0" rgba="0.9 0.9 0.92 1"/>
  </default>
  <worldbody>
    <body name="link0">{chain}</body>
  </worldbody>
  <actuator>{actuators}</actuator>
</mujoco>
"""


MENAGERIE_PANDA = Path("franka_emika_panda") / "panda.xml"


def find_menagerie_panda() -> Path | None:
    """The Menagerie's panda.xml if a local package or the robot_descriptions cache has it."""
    roots: list[Path] = []
    for package in ("mujoco_menagerie", "robot_descriptions"):
        spec = importlib.util.find_spec(package)
        if spec is not None and spec.submodule_search_locations:
            roots.extend(Path(location) for location in spec.submodule_search_locations)
    cache = os.environ.get("ROBOT_DESCRIPTIONS_CACHE", str(Path.home() / ".cache" / "robot_descriptions"))
    roots.append(Path(cache) / "mujoco_menagerie")
    for root in roots:
        for candidate in (root / MENAGERIE_PANDA, *root.glob(f"*/{MENAGERIE_PANDA}")):
            if candidate.is_file():
                return candidate
    return None


def load_menagerie_panda(path: Path, timestep: float) -> mujoco.MjModel:
    """Menagerie's Panda, keeping its own joint ranges and actuators, with our timestep and a ``tcp``
    site on the hand."""
    spec = mujoco.MjSpec.from_file(str(path))
    spec.option.timestep = timestep
    hand = spec.body("hand")
    if hand is None:
        raise ValueError(f"{path} has no body named 'hand'")
    if spec.site(TCP_SITE) is None:
        hand.add_site(name=TCP_SITE, pos=[0.0, 0.0, TCP_OFFSET])
    return spec.compile()


def build_panda_model(config: RobotConfig, timestep: float, **model_options: float) -> mujoco.MjModel:
    if config.use_menagerie:
        path = find_menagerie_panda()
        if path is not None:
            return load_menagerie_panda(path, timestep)
        warnings.warn("robot.use_menagerie is set but no local package provides "
                      f"{MENAGERIE_PANDA}; using the built-in Panda model", stacklevel=2)
    return mujoco.MjModel.from_xml_string(panda_mjcf(config, timestep, **model_options))


def _contiguous(addresses: list[int], what: str) -> slice:
    if addresses != list(range(addresses[0], addresses[0] + len(addresses))):
        raise ValueError(f"the arm's {what} are not contiguous in the model: {addresses}")
    return slice(addresses[0], addresses[0] + len(addresses))


class MujocoPanda(RobotBackend):
    """The Panda arm in MuJoCo, driven through joint position actuators."""

    def __init__(self, config: RobotConfig | None = None,
                 timestep: float = 1.0 / ControlConfig().physics_rate_hz,
                 *, armature: float = DEFAULT_ARMATURE, joint_damping: float = DEFAULT_JOINT_DAMPING) -> None:
        config = config or RobotConfig()
        self.model = build_panda_model(config, timestep, armature=armature, joint_damping=joint_damping)
        self.data = mujoco.MjData(self.model)
        self.timestep = timestep
        self.joint_count = len(ARM_JOINTS)
        self.tcp_site_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE)

        joint_ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in ARM_JOINTS]
        if min(joint_ids) < 0 or self.tcp_site_id < 0:
            raise ValueError("the Panda model lacks an arm joint or the tcp site")
        self._qpos = _contiguous([int(self.model.jnt_qposadr[j]) for j in joint_ids], "joint positions")
        self._qvel = _contiguous([int(self.model.jnt_dofadr[j]) for j in joint_ids], "joint velocities")
        actuator_of_joint: dict[int, int] = {}
        for a in range(self.model.nu):  # the first joint actuator of each joint is its position servo
            if self.model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
                actuator_of_joint.setdefault(int(self.model.actuator_trnid[a, 0]), a)
        self._ctrl = _contiguous([actuator_of_joint[j] for j in joint_ids], "actuators")
        dampers = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"damper{i + 1}")
                   for i in range(len(joint_ids))]
        self._damper = _contiguous(dampers, "dampers") if min(dampers) >= 0 else None
        self._max_velocity = np.asarray(config.joints.max_velocity, dtype=float)
        self._link_ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name) for name in LINK_BODIES]
        self._kinematics_stale = False
        self.reset(np.asarray(config.home, dtype=float))

    def _joint_vector(self, values: np.ndarray, what: str) -> np.ndarray:
        vector = np.asarray(values, dtype=float)
        if vector.shape != (self.joint_count,):
            raise ValueError(f"{what} must have shape ({self.joint_count},), got {vector.shape}")
        if not np.isfinite(vector).all():
            raise ValueError(f"{what} must be finite, got {vector}")
        return vector

    def reset(self, joint_positions: np.ndarray) -> None:
        q = self._joint_vector(joint_positions, "joint positions")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qpos] = q
        self.data.ctrl[self._ctrl] = q
        if self._damper is not None:
            self.data.ctrl[self._damper] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._kinematics_stale = False

    def command(self, joint_targets: np.ndarray, joint_velocities: np.ndarray | None = None) -> None:
        q = self._joint_vector(joint_targets, "joint targets")
        self.data.ctrl[self._ctrl] = q
        if self._damper is not None:
            velocity = 0.0 if joint_velocities is None else self._joint_vector(joint_velocities, "joint velocities")
            self.data.ctrl[self._damper] = np.clip(velocity, -self._max_velocity, self._max_velocity)

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)
        # mj_step leaves the frames of the state it started from; refresh them only when asked.
        self._kinematics_stale = True

    def _fresh_kinematics(self) -> mujoco.MjData:
        if self._kinematics_stale:
            mujoco.mj_kinematics(self.model, self.data)
            self._kinematics_stale = False
        return self.data

    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[self._qpos].copy()

    def joint_velocities(self) -> np.ndarray:
        return self.data.qvel[self._qvel].copy()

    def tool_position(self) -> np.ndarray:
        return self._fresh_kinematics().site_xpos[self.tcp_site_id].copy()

    def link_frames(self) -> list[LinkFrame]:
        data = self._fresh_kinematics()
        return [LinkFrame(name, data.xpos[body].copy(), data.xmat[body].reshape(3, 3).copy())
                for name, body in zip(LINK_BODIES, self._link_ids)]

    def link_poses(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        data = self._fresh_kinematics()
        return list(LINK_BODIES), data.xpos[self._link_ids], data.xmat[self._link_ids].reshape(-1, 3, 3)

    def link_geometry(self) -> list[LinkGeometry]:
        # Drawn from the shape table rather than the model's geoms: Menagerie's bodies share our DH
        # frames but carry meshes.
        return [LinkGeometry(shape.body, shape.radius, shape.start, shape.end) for shape in PANDA_SHAPES]
