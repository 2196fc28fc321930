"""TEO's upper body in MuJoCo, written from its published kinematics.

World frame: origin on the floor below the waist, x forward (towards the wall), y to the robot's left,
z up. The waist origin is 0.3 m above the floor, the trunk joint 0.1932 m above the waist and each
shoulder 0.305 m above the trunk joint and 0.338 m from the mid-plane, so the right shoulder sits at
(0, -0.338, 0.7982). Upper arm 0.329 m to the elbow, forearm 0.202 m to the wrist and a 0.267 m brush
on the right hand (its tip is the tool centre point).

Joint signs, as in the issue: shoulder flexion (about y) positive raises the arm forward, abduction
(about x) positive raises it outward (away from the body), shoulder axial about z, elbow flexion (about
y) positive bends the forearm forward, then wrist axial (z) and wrist flexion (y). At zero every arm
hangs straight down.

Three classes:
- :class:`TeoBackend` is the *executed* robot (position servos with gravity compensation, stepped
  physics) behind :class:`service.robots.base.RobotBackend`;
- :class:`TeoMentalSimulator` runs CGDA's "mental executions": kinematics only, on its own ``MjData``
  (never the executed robot's), moving the three searched joints with the others held at zero;
- :class:`TeoConfig` holds the geometry, the limits and the searched joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from service.robots.base import LinkFrame, LinkGeometry, RobotBackend

JOINT_NAMES: tuple[str, ...] = (
    "trunk_axial", "trunk_frontal",
    "r_shoulder_flexion", "r_shoulder_abduction", "r_shoulder_axial", "r_elbow_flexion",
    "r_wrist_axial", "r_wrist_flexion",
    "l_shoulder_flexion", "l_shoulder_abduction", "l_shoulder_axial", "l_elbow_flexion",
    "l_wrist_axial", "l_wrist_flexion",
)
"""Order of TEO's joint vector everywhere (``joint_positions``, ``command``, limits)."""

_DEG = math.pi / 180.0


def _point(vector: np.ndarray) -> tuple[float, float, float]:
    """A 3-vector as plain floats, the form LinkGeometry keeps."""
    x, y, z = (float(v) for v in vector)
    return x, y, z


def _deg(values: list[float]) -> list[float]:
    return [v * _DEG for v in values]


@dataclass
class TeoGeometry:
    """Link lengths and offsets (metres)."""

    waist_height: float = 0.3
    trunk_above_waist: float = 0.1932
    shoulder_above_trunk: float = 0.305
    shoulder_half_width: float = 0.338
    upper_arm: float = 0.329
    forearm: float = 0.202
    brush: float = 0.267


@dataclass
class TeoLimits:
    """Joint limits in radians, per joint in :data:`JOINT_NAMES` order.

    Position limits contain the searched box [-15 deg, 100 deg] on the three searched joints; velocity
    and acceleration limits are what Ruckig smooths the executed motion to.
    """

    lower: list[float] = field(default_factory=lambda: _deg(
        [-59.3, -10.1, -98.1, -30.0, -80.1, -20.0, -82.0, -30.0, -98.1, -30.0, -80.1, -20.0, -82.0, -30.0]))
    upper: list[float] = field(default_factory=lambda: _deg(
        [46.3, 10.1, 106.0, 105.0, 57.0, 110.0, 73.0, 30.0, 106.0, 105.0, 57.0, 110.0, 73.0, 30.0]))
    max_velocity: list[float] = field(default_factory=lambda: [1.0] * len(JOINT_NAMES))
    max_acceleration: list[float] = field(default_factory=lambda: [3.0] * len(JOINT_NAMES))
    max_jerk: list[float] = field(default_factory=lambda: [30.0] * len(JOINT_NAMES))


@dataclass
class TeoServoConfig:
    stiffness: float = 400.0
    damping: float = 40.0
    armature: float = 0.05


@dataclass
class TeoIronScene:
    """The iron scene (ours, sized to TEO's reach with the searched joints in their box): an ironing
    board in front of the right arm and an iron in the right hand instead of the brush. The iron's sole
    is a sphere (its contact does not depend on the arm's orientation); the tool centre point is the
    sole's centre. A force sensor between the wrist and the hand plays the JR3."""

    board_centre: list[float] = field(default_factory=lambda: [0.35, -0.5, 0.18])
    """Centre of the board's top surface (m, world frame)."""
    board_half_size: list[float] = field(default_factory=lambda: [0.20, 0.20])
    """Half length (x) and half width (y) of the board."""
    iron_length: float = 0.2
    """From the wrist to the sole's centre, along the hand."""
    sole_radius: float = 0.02
    iron_mass: float = 0.3
    path_resolution: float = 0.08
    """Replaces ``TeoConfig.path_resolution`` in this scene: pressing depends on where a move ends and
    on whether it comes onto the board from above, which coarser samples still tell."""
    sole_friction: float = 0.05
    """Sole and board (MuJoCo takes the larger of the two): the sole glides on the cloth. Higher values
    stiffen the arm's answer to pressing, since the servos then also push sideways against the contact."""


@dataclass
class TeoConfig:
    geometry: TeoGeometry = field(default_factory=TeoGeometry)
    limits: TeoLimits = field(default_factory=TeoLimits)
    servo: TeoServoConfig = field(default_factory=TeoServoConfig)
    timestep: float = 0.001
    search_joints: list[str] = field(
        default_factory=lambda: ["r_shoulder_flexion", "r_shoulder_abduction", "r_elbow_flexion"])
    """The joints CGDA's evolutionary search moves; all the others are held at zero."""
    search_lower_deg: float = -15.0
    search_upper_deg: float = 100.0
    path_resolution: float = 0.04
    """Largest tool displacement (m) between two samples of a mental execution's path."""
    scene: Literal["paint", "iron"] = "paint"
    """``paint``: a brush in the right hand (and the wall's cells when given); ``iron``: the ironing
    board and an iron in the right hand, with the wrist force sensor."""
    iron: TeoIronScene = field(default_factory=TeoIronScene)

    def mental_path_resolution(self) -> float:
        return self.iron.path_resolution if self.scene == "iron" else self.path_resolution

    def tool_length(self) -> float:
        """From the wrist to the tool centre point."""
        return self.iron.iron_length if self.scene == "iron" else self.geometry.brush

    def search_indices(self) -> list[int]:
        return [JOINT_NAMES.index(name) for name in self.search_joints]

    def search_box(self) -> tuple[np.ndarray, np.ndarray]:
        count = len(self.search_joints)
        return (np.full(count, self.search_lower_deg * _DEG), np.full(count, self.search_upper_deg * _DEG))


# -- the model ---------------------------------------------------------------------------------------


def _tool_xml(side: str, config: TeoConfig) -> str:
    """The right hand's tool: the brush, or the iron with the wrist force sensor's site."""
    if config.scene == "iron":
        iron = config.iron
        # The sole collides with the board only (contype 1 against the board's conaffinity 1).
        return (f'<site name="{side}_wrist_ft" pos="0 0 0" size="0.01"/>'
                f'<geom name="{side}_iron_handle" type="capsule" fromto="0 0 0 0 0 {-(iron.iron_length - iron.sole_radius)}" '
                f'size="0.012" rgba="0.2 0.4 0.8 1" mass="{iron.iron_mass / 2}"/>'
                f'<geom name="{side}_iron_sole" type="sphere" pos="0 0 {-iron.iron_length}" size="{iron.sole_radius}" '
                f'rgba="0.75 0.75 0.8 1" mass="{iron.iron_mass / 2}" contype="1" conaffinity="0" condim="3" '
                f'friction="{iron.sole_friction} 0.005 0.0001"/>'
                f'<site name="{side}_tool" pos="0 0 {-iron.iron_length}" size="0.015" rgba="1 0.2 0.2 1"/>')
    g = config.geometry
    return (f'<geom name="{side}_brush" type="capsule" fromto="0 0 0 0 0 {-g.brush}" size="0.012" '
            f'rgba="0.55 0.35 0.2 1" mass="0.1"/>'
            f'<site name="{side}_tool" pos="0 0 {-g.brush}" size="0.015" rgba="1 0.2 0.2 1"/>')


def _board_xml(config: TeoConfig) -> str:
    """The board on its stand: one block from the floor up to the board's top, so that the sole can
    land on it from above or hit its sides, never slip underneath (the mental model's view too)."""
    if config.scene != "iron":
        return ""
    iron = config.iron
    cx, cy, top = iron.board_centre
    hx, hy = iron.board_half_size
    half = top / 2
    return (f'<body name="board" pos="{cx} {cy} {half}" mocap="true">'
            f'<geom name="board" type="box" size="{hx} {hy} {half}" rgba="0.55 0.7 0.55 1" contype="0" '
            f'conaffinity="1" condim="3" friction="{iron.sole_friction} 0.005 0.0001"/></body>')


def _arm_xml(side: str, sign: float, g: TeoGeometry, tool: str) -> str:
    """One arm. ``sign`` is -1 for the right arm (at -y), +1 for the left."""
    y = sign * g.shoulder_half_width
    # Abduction raises the arm away from the body: towards -y on the right, +y on the left.
    abduction_axis = "-1 0 0" if sign < 0 else "1 0 0"
    brush = tool
    return f"""
      <body name="{side}_shoulder" pos="0 {y} {g.shoulder_above_trunk}" gravcomp="1">
        <joint name="{side}_shoulder_flexion" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.001 0.001 0.001"/>
        <body name="{side}_shoulder_abduction_link" gravcomp="1">
          <joint name="{side}_shoulder_abduction" axis="{abduction_axis}"/>
          <inertial pos="0 0 0" mass="0.3" diaginertia="0.001 0.001 0.001"/>
          <body name="{side}_upper_arm" gravcomp="1">
            <joint name="{side}_shoulder_axial" axis="0 0 1"/>
            <geom name="{side}_upper_arm" type="capsule" fromto="0 0 0 0 0 {-g.upper_arm}" size="0.045"
                  rgba="0.8 0.8 0.85 1" mass="1.5"/>
            <body name="{side}_forearm" pos="0 0 {-g.upper_arm}" gravcomp="1">
              <joint name="{side}_elbow_flexion" axis="0 -1 0"/>
              <geom name="{side}_forearm" type="capsule" fromto="0 0 0 0 0 {-g.forearm}" size="0.04"
                    rgba="0.8 0.8 0.85 1" mass="1.0"/>
              <body name="{side}_wrist" pos="0 0 {-g.forearm}" gravcomp="1">
                <joint name="{side}_wrist_axial" axis="0 0 1"/>
                <inertial pos="0 0 0" mass="0.2" diaginertia="0.0005 0.0005 0.0005"/>
                <body name="{side}_hand" gravcomp="1">
                  <joint name="{side}_wrist_flexion" axis="0 -1 0"/>
                  <geom name="{side}_hand" type="box" size="0.03 0.02 0.04" pos="0 0 -0.04"
                        rgba="0.3 0.3 0.35 1" mass="0.3"/>
                  {brush}
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>"""


def teo_mjcf(config: TeoConfig | None = None, wall_cells: np.ndarray | None = None,
             cell_size: tuple[float, float] = (0.23, 0.13)) -> str:
    """MJCF of TEO's upper body; ``wall_cells`` (N, 3) adds one visual (non-colliding) box per cell."""
    config = config or TeoConfig()
    g, servo, limits = config.geometry, config.servo, config.limits
    actuators = "\n".join(
        f'<position name="{name}" joint="{name}" kp="{servo.stiffness}" kv="{servo.damping}" '
        f'ctrlrange="{lo} {hi}" ctrllimited="true"/>'
        for name, lo, hi in zip(JOINT_NAMES, limits.lower, limits.upper))
    cells = ""
    if wall_cells is not None:
        w, h = cell_size
        cells = "\n".join(
            f'<geom name="cell_{i}" type="box" pos="{c[0] + 0.005} {c[1]} {c[2]}" size="0.005 {w / 2 * 0.97} '
            f'{h / 2 * 0.97}" rgba="0.9 0.9 0.9 1" contype="0" conaffinity="0" group="2"/>'
            for i, c in enumerate(np.asarray(wall_cells)))
    xml = f"""
<mujoco model="teo_upper_body">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{config.timestep}" integrator="implicitfast"/>
  <default>
    <joint type="hinge" damping="1.0" armature="{servo.armature}"/>
    <geom contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.6 0.6 0.6 1"/>
    {cells}
    {_board_xml(config)}
    <body name="waist" pos="0 0 {g.waist_height}">
      <geom name="pedestal" type="cylinder" fromto="0 0 {-g.waist_height} 0 0 0" size="0.12"
            rgba="0.35 0.35 0.4 1" mass="10"/>
      <body name="trunk" pos="0 0 {g.trunk_above_waist}" gravcomp="1">
        <joint name="trunk_axial" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.01 0.01 0.01"/>
        <body name="torso" gravcomp="1">
          <joint name="trunk_frontal" axis="0 1 0"/>
          <geom name="torso" type="box" pos="0 0 {g.shoulder_above_trunk / 2}"
                size="0.1 {g.shoulder_half_width - 0.06} {g.shoulder_above_trunk / 2}" rgba="0.85 0.85 0.9 1"
                mass="8"/>
          <geom name="head" type="sphere" pos="0 0 {g.shoulder_above_trunk + 0.15}" size="0.1"
                rgba="0.85 0.85 0.9 1" mass="2"/>
          {_arm_xml("r", -1.0, g, _tool_xml("r", config))}
          {_arm_xml("l", 1.0, g, "")}
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
  {'<sensor><force name="r_wrist_force" site="r_wrist_ft"/></sensor>' if config.scene == "iron" else ""}
</mujoco>"""
    for name, lo, hi in zip(JOINT_NAMES, limits.lower, limits.upper):
        xml = xml.replace(f'<joint name="{name}" ', f'<joint name="{name}" range="{lo} {hi}" ', 1)
    return xml


def build_model(config: TeoConfig | None = None, wall_cells: np.ndarray | None = None) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(teo_mjcf(config or TeoConfig(), wall_cells))


# -- mental executions -------------------------------------------------------------------------------


class TeoMentalSimulator:
    """Kinematic "mental" executions of the searched joints, on this object's own ``MjData``.

    ``tool_path(q_from, q_to)`` is where the brush tip passes when the searched joints move along the
    straight joint-space line from ``q_from`` to ``q_to`` (the path a phase-synchronised Ruckig motion
    takes), sampled so that the tip moves at most ``path_resolution`` between samples (bounded by each
    joint's lever arm times its change).
    """

    def __init__(self, config: TeoConfig | None = None, model: mujoco.MjModel | None = None) -> None:
        self.config = config or TeoConfig()
        self.model = model if model is not None else build_model(self.config)
        self.data = mujoco.MjData(self.model)
        self._qadr = np.array([self.model.joint(name).qposadr[0] for name in self.config.search_joints])
        self._addresses = self._qadr.tolist()
        self._site = self.model.site("r_tool").id
        g = self.config.geometry
        # Largest distance from each searched joint's axis to the tool: the tool moves at most
        # sum(lever_i * |dq_i|) for a joint change dq, which bounds the spacing of the path's samples.
        tool = self.config.tool_length()
        beyond = {"shoulder": g.upper_arm + g.forearm + tool, "elbow": g.forearm + tool, "wrist": tool,
                  "trunk": g.shoulder_above_trunk + g.shoulder_half_width + g.upper_arm + g.forearm + tool}
        self._levers = np.array([next(v for k, v in beyond.items() if k in name) for name in self.config.search_joints])
        self.lower, self.upper = self.config.search_box()
        self._resolution = self.config.mental_path_resolution()
        self._chain = np.array([self.model.joint(name).dofadr[0] for name in JOINT_NAMES
                                if name.startswith(("trunk", "r_"))])
        self.kinematics_calls = 0

    @property
    def dof(self) -> int:
        return len(self._qadr)

    def tool_position(self, q: np.ndarray) -> np.ndarray:
        data = self.data
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, data)
        self.kinematics_calls += 1
        return data.site_xpos[self._site].copy()

    def tool_path(self, q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
        q_from = np.asarray(q_from, dtype=float)
        q_to = np.asarray(q_to, dtype=float)
        step = q_to - q_from
        travel = float(np.abs(step) @ self._levers)
        samples = max(1, int(math.ceil(travel / self._resolution)))
        model, data = self.model, self.data
        # Per sample, the searched joints written one float at a time and the tool read as a list: at a
        # few joints and a dozen samples cheaper than numpy's row and fancy-index assignments (CGDA
        # runs this once per candidate waypoint; the same points to the bit).
        qpos, tool = data.qpos, data.site_xpos[self._site]
        rows = (q_from + (np.arange(1, samples + 1) / samples)[:, None] * step).tolist()
        kinematics = mujoco.mj_kinematics
        points = []
        for row in rows:
            for address, value in zip(self._addresses, row):
                qpos[address] = value
            kinematics(model, data)
            points.append(tool.tolist())
        self.kinematics_calls += samples
        return np.array(points)

    def vertical_compliance(self, q: np.ndarray) -> np.ndarray:
        """(3,) metres per newton the tool moves at ``q`` when pushed up, with every joint of the right
        arm's chain held by its position servo: ``J K^-1 J_z^T`` (the quasi-static answer of servos of
        stiffness K to a vertical force at the tool); the last entry is the vertical give."""
        data, model = self.data, self.model
        data.qpos[:] = 0.0
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        jacobian = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacobian, None, self._site)
        self.kinematics_calls += 1
        chain = jacobian[:, self._chain]
        return chain @ chain[2] / self.config.servo.stiffness

    def workspace_samples(self, step_deg: float = 5.0) -> tuple[np.ndarray, np.ndarray]:
        """(tool positions (K, 3), joint positions (K, dof)) on a regular grid of the searched box."""
        axes = [np.arange(lo, hi + 1e-9, step_deg * _DEG) for lo, hi in zip(self.lower, self.upper)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
        return np.array([self.tool_position(q) for q in grid]), grid


# -- the executed robot ------------------------------------------------------------------------------


class TeoBackend(RobotBackend):
    """The executed TEO: position servos (with gravity compensation) stepped at ``config.timestep``."""

    def __init__(self, config: TeoConfig | None = None, wall_cells: np.ndarray | None = None) -> None:
        self.config = config or TeoConfig()
        self.model = build_model(self.config, wall_cells)
        self.data = mujoco.MjData(self.model)
        self.joint_count = len(JOINT_NAMES)
        self.timestep = float(self.model.opt.timestep)
        self._qadr = np.array([self.model.joint(n).qposadr[0] for n in JOINT_NAMES])
        self._dadr = np.array([self.model.joint(n).dofadr[0] for n in JOINT_NAMES])
        self._act = np.array([self.model.actuator(n).id for n in JOINT_NAMES])
        self._site = self.model.site("r_tool").id
        self._bodies = [self.model.body(i).name for i in range(1, self.model.nbody) if self.model.body(i).name != "board"]
        self._forearm = self.model.body("r_forearm").id
        if self.config.scene == "iron":
            self._wrist_site = self.model.site("r_wrist_ft").id
            self._board = int(self.model.body("board").mocapid[0])
            hand = self.model.body("r_hand").id
            self._hand_mass = float(self.model.body_subtreemass[hand])
        self.reset(np.zeros(self.joint_count))

    def reset(self, joint_positions: np.ndarray) -> None:
        q = np.asarray(joint_positions, dtype=float)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = q
        self.data.ctrl[self._act] = q
        mujoco.mj_forward(self.model, self.data)

    def command(self, joint_targets: np.ndarray, joint_velocities: np.ndarray | None = None) -> None:
        # TEO's servos take positions only; its waypoint motion is slow enough not to need feed-forward.
        limits = self.config.limits
        self.data.ctrl[self._act] = np.clip(joint_targets, limits.lower, limits.upper)

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)

    def joint_positions(self) -> np.ndarray:
        return self.data.qpos[self._qadr].copy()

    def joint_velocities(self) -> np.ndarray:
        return self.data.qvel[self._dadr].copy()

    def tool_position(self) -> np.ndarray:
        return self.data.site_xpos[self._site].copy()

    def link_frames(self) -> list[LinkFrame]:
        return [LinkFrame(name=name, position=self.data.xpos[i + 1].copy(),
                          rotation=self.data.xmat[i + 1].reshape(3, 3).copy())
                for i, name in enumerate(self._bodies)]

    def link_geometry(self) -> list[LinkGeometry]:
        shapes = []
        model = self.model
        for gid in range(model.ngeom):
            if model.geom_type[gid] != mujoco.mjtGeom.mjGEOM_CAPSULE or model.geom_bodyid[gid] == 0:
                continue
            half = float(model.geom_size[gid][1])
            pos = model.geom_pos[gid]
            mat = np.zeros(9)
            mujoco.mju_quat2Mat(mat, model.geom_quat[gid])
            axis = mat.reshape(3, 3)[:, 2] * half
            shapes.append(LinkGeometry(name=model.body(int(model.geom_bodyid[gid])).name,
                                       radius=float(model.geom_size[gid][0]),
                                       start=_point(pos - axis), end=_point(pos + axis)))
        return shapes

    # TEO extras ------------------------------------------------------------------------------------

    def search_positions(self) -> np.ndarray:
        """The searched joints' positions (the space CGDA's waypoints live in)."""
        return self.data.qpos[self._qadr[self.config.search_indices()]].copy()

    def full_targets(self, search_targets: np.ndarray) -> np.ndarray:
        """A whole joint vector: ``search_targets`` on the searched joints, zero elsewhere."""
        q = np.zeros(self.joint_count)
        q[self.config.search_indices()] = search_targets
        return q

    def set_cell_colour(self, index: int, rgba: tuple[float, float, float, float]) -> None:
        self.model.geom_rgba[self.model.geom(f"cell_{index}").id] = rgba

    # Iron scene --------------------------------------------------------------------------------------

    def _require_iron(self) -> None:
        if self.config.scene != "iron":
            raise RuntimeError("this TEO has no iron (TeoConfig.scene is not 'iron')")

    def pressing_force(self) -> float:
        """The wrist sensor's force, gravity compensated, along the world's vertical: how hard the board
        pushes the iron up (N), i.e. how hard TEO presses; about zero in free air.

        MuJoCo's force sensor gives the force the hand (with the iron) exerts on the wrist, in the
        sensor's frame; in free air and at rest that is the hand's and the iron's weight, which is
        subtracted (what a JR3's gravity compensation does). Servo acceleration adds a little while
        the arm moves."""
        self._require_iron()
        model, data = self.model, self.data
        sensor = model.sensor("r_wrist_force")
        local = data.sensordata[sensor.adr[0]: sensor.adr[0] + 3]
        world = data.site_xmat[self._wrist_site].reshape(3, 3) @ local
        weight = self._hand_mass * float(-model.opt.gravity[2])
        # At rest in free air the hand hangs on the sensor with its weight (+z); the board's push up
        # takes that much off.
        return float(weight - world[2])

    def board_top(self) -> np.ndarray:
        """Where the board's top surface centre is now (it may have been moved)."""
        self._require_iron()
        return self.data.mocap_pos[self._board] * [1.0, 1.0, 2.0]

    def move_board(self, offset: np.ndarray) -> np.ndarray:
        """Move the board by ``offset`` (m, world frame); returns its new top centre."""
        self._require_iron()
        self.data.mocap_pos[self._board] += np.asarray(offset, dtype=float)
        mujoco.mj_forward(self.model, self.data)
        return self.board_top()

    def push_arm(self, force: np.ndarray) -> None:
        """Apply an external force (N, world frame) on the right forearm until :meth:`release_arm`."""
        self.data.xfrc_applied[self._forearm, :3] = np.asarray(force, dtype=float)

    def release_arm(self) -> None:
        self.data.xfrc_applied[self._forearm, :3] = 0.0
