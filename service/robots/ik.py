"""Damped-least-squares differential IK that turns a tool position target into a joint trajectory.

Every call advances a commanded joint state by one control period. By construction the output keeps
inside the joint position limits shrunk by a margin and within the scaled velocity and acceleration
limits, braking in time before a position limit. It runs in the 1 kHz control loop, so the step
works on preallocated arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from service.config import IkConfig, JointLimits

AT_LIMIT_RAD = 1e-6
"""A joint this close to its (shrunk) position limit counts as at it: the braking in ``_limit_velocity``
lands a joint on its limit exactly, so this only absorbs rounding."""

NULL_SPACE_DAMPING_RATIO = 0.01
"""Damping of the position task's null-space projector, relative to ``ik.damping``: small enough that
the lower tasks' motion leaves the tool position alone, large enough to stay finite at singularities."""


def braking_speed(distance: float, deceleration: float, dt: float) -> float:
    """Fastest speed toward a point ``distance`` away from which the IK's discrete trajectory still
    stops at or before it: each period the velocity changes by at most ``deceleration * dt``, then
    the position advances by ``velocity * dt``, and the step taken at this speed counts. Never above
    sqrt(2 * deceleration * distance); ``distance / dt`` within one step's reach.
    """
    if distance <= 0.0:
        return 0.0
    # With D = distance / (deceleration * dt^2), a speed of n velocity steps (integer n) covers
    # n + (n-1) + ... + 1 = n(n+1)/2 and each further unit of speed adds n + 1. Inverted, with
    # m = n + 1 = floor((sqrt(8D + 1) + 1) / 2): speed = D / m + (m - 1) / 2 velocity steps.
    steps = math.floor((math.sqrt(8.0 * distance / (deceleration * dt * dt) + 1.0) + 1.0) * 0.5)
    return distance / (steps * dt) + (steps - 1) * 0.5 * deceleration * dt


def _symmetric_inverse(matrix: list[float], damping: float) -> list[float]:
    """Inverse of the symmetric 3x3 ``matrix`` (9 numbers, row-major) with ``damping`` added to its
    diagonal, row-major, by cofactors: at this size cheaper than any numpy call."""
    m00, m01, m02, _, m11, m12, _, _, m22 = matrix
    m00, m11, m22 = m00 + damping, m11 + damping, m22 + damping
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    scale = 1.0 / (m00 * c00 + m01 * c01 + m02 * c02)
    c00, c01, c02 = c00 * scale, c01 * scale, c02 * scale
    c11 = (m00 * m22 - m02 * m02) * scale
    c12 = (m01 * m02 - m00 * m12) * scale
    c22 = (m00 * m11 - m01 * m01) * scale
    return [c00, c01, c02, c01, c11, c12, c02, c12, c22]


def _arm_addresses(model: mujoco.MjModel, site_id: int) -> tuple[slice, slice]:
    """qpos and qvel slices of the hinge joints between the world and the site's body."""
    joints: list[int] = []
    body = int(model.site_bodyid[site_id])
    while body > 0:
        first, count = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        joints[:0] = range(first, first + count)
        body = int(model.body_parentid[body])
    if not joints or any(model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE for j in joints):
        raise ValueError("the IK needs a chain of hinge joints from the world to the site")
    slices = []
    for addresses in ([int(model.jnt_qposadr[j]) for j in joints], [int(model.jnt_dofadr[j]) for j in joints]):
        if addresses != list(range(addresses[0], addresses[0] + len(addresses))):
            raise ValueError(f"the site's joints must be contiguous in the model, got addresses {addresses}")
        slices.append(slice(addresses[0], addresses[0] + len(addresses)))
    return slices[0], slices[1]


@dataclass(frozen=True)
class _JointConstants:
    """One joint's limits as the IK keeps them: shrunk positions, scaled speed and acceleration."""

    lower: float
    upper: float
    velocity: float
    acceleration: float
    velocity_change: float


class DifferentialIK:
    """Tool position tracking with an orientation hold and a posture task, on its own MjData.

    The tasks are strictly ordered. The tool position comes first (damped least squares, gain
    ``ik.position_gain`` per period). Within its null space the tool keeps the orientation it had at
    ``reset``, solved by least squares weighted by ``ik.orientation_weight`` against the joint motion
    it costs (so the weight decides how hard the hold fights near an orientation the arm cannot keep,
    and never keeps the tool off a reachable target). In the room left, the joints drift toward
    ``home`` at the rate ``ik.posture_gain`` (1/s).
    """

    def __init__(self, model: mujoco.MjModel, site_id: int, joints: JointLimits, ik: IkConfig, dt: float,
                 home) -> None:
        self._model = model
        self._data = mujoco.MjData(model)
        self._site = site_id
        self._qpos, dofs = _arm_addresses(model, site_id)
        n = self._qpos.stop - self._qpos.start
        for key in ("lower", "upper", "max_velocity", "max_acceleration"):
            if len(getattr(joints, key)) != n:
                raise ValueError(f"the site is driven by {n} joints but joints.{key} has {len(getattr(joints, key))}")
        self._dt = dt
        self._lower = np.asarray(joints.lower, dtype=float) + joints.margin
        self._upper = np.asarray(joints.upper, dtype=float) - joints.margin
        if np.any(self._lower >= self._upper):
            raise ValueError("the joint margin leaves no room between the position limits")
        max_velocity = np.asarray(joints.max_velocity, dtype=float) * ik.velocity_scale
        max_acceleration = np.asarray(joints.max_acceleration, dtype=float) * ik.velocity_scale
        self._joint_constants = [
            _JointConstants(float(low), float(high), float(velocity), float(acceleration), float(acceleration * dt))
            for low, high, velocity, acceleration in zip(self._lower, self._upper, max_velocity, max_acceleration)]
        self._home = np.array(home, dtype=float)
        if self._home.shape != (n,):
            raise ValueError(f"home must have {n} elements")
        self._position_gain = ik.position_gain
        self._posture_step = ik.posture_gain * dt

        self._jacobian = np.zeros((6, model.nv))
        self._position_jacobian = self._jacobian[:3, dofs]
        self._rotation_jacobian = self._jacobian[3:, dofs]
        self._identity = np.eye(n)
        self._position_damping = ik.damping**2
        self._projector_damping = (NULL_SPACE_DAMPING_RATIO * ik.damping) ** 2
        self._orientation_damping = ((ik.damping / ik.orientation_weight) ** 2 * np.eye(3)
                                     if ik.orientation_weight > 0.0 else None)
        self._normal = np.zeros((3, 3))
        self._position_normal = np.zeros((3, 3))
        self._inverses = np.zeros((6, 3))  # of Jp Jp^T damped for the step, then for the projector
        self._gains = np.zeros((6, n))  # G, then the projector's (Jp Jp^T + eps^2 I)^-1 Jp
        self._projector = np.zeros((n, n))
        self._position_errors = np.zeros((2, 3))  # to the target, and the target's last motion
        self._steps = np.zeros((2, n))  # joint displacement toward the target; the target's own motion
        self._orientation_error = np.zeros(3)
        self._local_rotation = np.zeros(3)
        self._solution = np.zeros(3)
        self._tool_quat = np.zeros(4)
        self._held_quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._posture = np.zeros(n)
        self._restricted_jacobian = np.zeros((3, n))
        self._previous_target = np.zeros(3)
        self._q = self._home.copy()
        self._dq = np.zeros(n)
        self.reset(self._home)

    @property
    def q(self) -> np.ndarray:
        """Commanded joint positions."""
        return self._q.copy()

    @property
    def dq(self) -> np.ndarray:
        """Commanded joint velocities."""
        return self._dq.copy()

    def reset(self, q) -> None:
        """Start a new trajectory at rest at ``q`` and hold the tool orientation it has there.

        Started outside the shrunk position limits, a joint only ever moves back toward them."""
        q = np.asarray(q, dtype=float)
        if q.shape != self._q.shape or not np.isfinite(q).all():
            raise ValueError(f"q must be {self._q.shape[0]} finite numbers, got {q}")
        self._q[:] = q
        self._dq[:] = 0.0
        self._update_kinematics()
        mujoco.mju_mat2Quat(self._held_quat, self._data.site_xmat[self._site])
        self._previous_target[:] = self._data.site_xpos[self._site]

    def _update_kinematics(self) -> None:
        self._data.qpos[self._qpos] = self._q
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)

    def step(self, target_position) -> np.ndarray:
        """The next commanded joint positions, one period on toward ``target_position``."""
        target = np.asarray(target_position, dtype=float)
        if target.shape != (3,):
            raise ValueError(f"target position must have shape (3,), got {target.shape}")
        if not all(map(math.isfinite, target.tolist())):
            raise ValueError(f"target position must be finite, got {target}")
        displacement = self._solve_displacement(target)
        self._limit_velocity(displacement)
        self._q += self._dq * self._dt
        return self._q.copy()

    def _solve_displacement(self, target: np.ndarray) -> np.ndarray:
        """Joint displacement that, linearised, brings the tool to the target, and with what that
        leaves free moves toward the home posture and holds the orientation."""
        self._update_kinematics()
        data = self._data
        mujoco.mj_jacSite(self._model, data, self._jacobian[:3], self._jacobian[3:], self._site)
        # The displacement toward the target and the part of it that is the target's own motion over
        # the last period, which needs no braking because the goal moves on with it.
        errors = self._position_errors
        np.subtract(target, data.site_xpos[self._site], out=errors[0])
        errors[0] *= self._position_gain
        np.subtract(target, self._previous_target, out=errors[1])
        self._previous_target[:] = target
        displacement = self._solve_tasks()
        # A joint at a limit that the solution pushes further in stays there (the velocity limits stop
        # it), and the other joints, moved as if it went on, then miss the target: the tool can stay stuck
        # far from a reachable target. So such joints are taken out of the tasks and the rest solved again.
        blocked: list[int] = []
        positions = self._q.tolist()
        while True:  # (seven joints go faster as Python floats than through numpy calls)
            pushed = [index for index, (wish, position, joint) in enumerate(
                zip(displacement.tolist(), positions, self._joint_constants))
                if ((wish > 0.0 and position >= joint.upper - AT_LIMIT_RAD)
                    or (wish < 0.0 and position <= joint.lower + AT_LIMIT_RAD)) and index not in blocked]
            if not pushed:
                return displacement
            blocked += pushed  # their columns are zero from now on: the solution leaves them alone
            self._position_jacobian[:, blocked] = 0.0
            self._rotation_jacobian[:, blocked] = 0.0
            displacement = self._solve_tasks()

    def _solve_tasks(self) -> np.ndarray:
        """The prioritised tasks' joint displacement for the position errors and the Jacobian in place."""
        data, position_jacobian, rotation_jacobian = self._data, self._position_jacobian, self._rotation_jacobian
        # Position by damped least squares: G = (Jp Jp^T + l^2 I)^-1 Jp, step G^T e. The null-space
        # projector N = I - Jp^T (Jp Jp^T + eps^2 I)^-1 Jp uses a far smaller damping: whatever the
        # later tasks do must not leak into the position, or an orientation the arm cannot hold at
        # the target would keep the tool off it.
        np.matmul(position_jacobian, position_jacobian.T, out=self._position_normal)
        position_normal = self._position_normal.ravel().tolist()
        self._inverses.ravel()[:] = (_symmetric_inverse(position_normal, self._position_damping)
                                     + _symmetric_inverse(position_normal, self._projector_damping))
        np.matmul(self._inverses, position_jacobian, out=self._gains)
        gain_matrix, projector = self._gains[:3], self._projector
        np.matmul(position_jacobian.T, self._gains[3:], out=projector)
        np.subtract(self._identity, projector, out=projector)
        np.matmul(self._position_errors, gain_matrix, out=self._steps)
        displacement = self._steps[0]

        # The posture step toward home, within the position task's null space.
        posture = self._posture
        np.subtract(self._home, self._q, out=posture)
        posture *= self._posture_step
        displacement += projector @ posture
        if self._orientation_damping is not None:
            # What the steps so far leave of the rotation back to the held orientation, undone by
            # damped least squares on Jr N (the rotation Jacobian within the position task's null
            # space), damped by l / weight: min w^2 |Jr N y - e|^2 + l^2 |y|^2.
            error, normal = self._orientation_error, self._normal
            mujoco.mju_mat2Quat(self._tool_quat, data.site_xmat[self._site])
            mujoco.mju_subQuat(self._local_rotation, self._held_quat, self._tool_quat)
            mujoco.mju_rotVecQuat(error, self._local_rotation, self._tool_quat)
            error -= rotation_jacobian @ displacement
            restricted = self._restricted_jacobian
            np.matmul(rotation_jacobian, projector, out=restricted)
            np.matmul(restricted, restricted.T, out=normal)
            normal += self._orientation_damping
            mujoco.mju_cholFactor(normal, 0.0)
            mujoco.mju_cholSolve(self._solution, normal, error)
            displacement += restricted.T @ self._solution
        return displacement

    def _limit_velocity(self, displacement: np.ndarray) -> None:
        """Turn the wished displacement into this period's admissible velocity ``self._dq``.

        The part of the displacement that closes the gap to the goal (beyond the goal's own motion)
        is slowed to speeds from which every joint can still stop at the goal; the whole velocity is
        then slowed to the velocity limits and to the acceleration limits. These scalings are
        uniform, so the tool keeps its direction. Last, each joint is clipped to the speed from which
        it can still brake before its position limit; that clip stays within the acceleration limits
        whenever the previous state came from here. (Seven joints go faster as Python floats than
        through numpy calls.)"""
        dt, joints = self._dt, self._joint_constants
        feedforward, previous = self._steps[1].tolist(), self._dq.tolist()
        gaps = [wish - ahead for wish, ahead in zip(displacement.tolist(), feedforward)]
        slowest = 1.0
        for gap, joint in zip(gaps, joints):
            distance = abs(gap)
            if distance > 0.0:
                slowest = max(slowest, distance / (dt * braking_speed(distance, joint.acceleration, dt)))
        velocity = [(ahead + gap / slowest) / dt for ahead, gap in zip(feedforward, gaps)]

        fastest = 1.0
        for v, joint in zip(velocity, joints):
            fastest = max(fastest, abs(v) / joint.velocity)
        harshest = 1.0
        for index, (v, before, joint) in enumerate(zip(velocity, previous, joints)):
            velocity[index] = v = v / fastest
            harshest = max(harshest, abs(v - before) / joint.velocity_change)

        admissible = self._dq
        for index, (v, before, position, joint) in enumerate(zip(velocity, previous, self._q.tolist(), joints)):
            v = before + (v - before) / harshest
            lowest = max(before - joint.velocity_change, -braking_speed(position - joint.lower, joint.acceleration, dt))
            highest = min(before + joint.velocity_change, braking_speed(joint.upper - position, joint.acceleration, dt))
            admissible[index] = min(max(v, lowest), highest)  # if rounding crossed the bounds, the upper limit wins
