"""Damped-least-squares differential IK that turns a tool position target into a joint trajectory.

Every call advances a commanded joint state by one control period. By construction the output keeps
inside the joint position limits shrunk by a margin and within the scaled velocity and acceleration
limits, braking in time before a position limit. It runs in the 1 kHz control loop, so the step
works on preallocated arrays.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from service.config import IkConfig, JointLimits


class BrakingProfile:
    """Fastest speeds from which a discrete trajectory can still stop within a given distance.

    The trajectory is the IK's: each period the velocity changes by at most ``deceleration * dt``,
    then the position advances by ``velocity * dt``. The speed returned counts the step taken at it,
    never exceeds sqrt(2 * deceleration * distance), and is ``distance / dt`` within one step's reach.
    """

    def __init__(self, deceleration: np.ndarray, dt: float) -> None:
        self._dt = dt
        self._inverse_unit = 8.0 / (deceleration * dt * dt)
        self._half_step = 0.5 * deceleration * dt

    def speed(self, distance: np.ndarray, out: np.ndarray) -> np.ndarray:
        # With D = distance / (deceleration * dt^2), a speed of n velocity steps (integer n) covers
        # n + (n-1) + ... + 1 = n(n+1)/2 and each further unit of speed adds n + 1. Inverted, with
        # m = n + 1 = floor((sqrt(8D + 1) + 1) / 2): speed = D / m + (m - 1) / 2 velocity steps.
        np.maximum(distance, 0.0, out=out)
        steps = out * self._inverse_unit
        steps += 1.0
        np.sqrt(steps, out=steps)
        steps += 1.0
        steps *= 0.5
        np.floor(steps, out=steps)
        out /= steps
        out *= 1.0 / self._dt
        steps -= 1.0
        steps *= self._half_step
        out += steps
        return out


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


class DifferentialIK:
    """Tool position tracking with an orientation hold and a posture task, on its own MjData.

    The task is the tool position plus the orientation held since ``reset`` (its rows weighted by
    ``ik.orientation_weight``); the posture task pulls toward ``home`` in the task's null space.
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
        self._max_velocity = np.asarray(joints.max_velocity, dtype=float) * ik.velocity_scale
        max_acceleration = np.asarray(joints.max_acceleration, dtype=float) * ik.velocity_scale
        self._max_velocity_change = max_acceleration * dt
        self._braking = BrakingProfile(max_acceleration, dt)
        self._home = np.array(home, dtype=float)
        if self._home.shape != (n,):
            raise ValueError(f"home must have {n} elements")
        self._position_gain = ik.position_gain
        self._posture_step = ik.posture_gain * dt

        self._jacobian = np.zeros((6, model.nv))
        self._position_jacobian = self._jacobian[:3, dofs]
        self._rotation_jacobian = self._jacobian[3:, dofs]
        self._identity = np.eye(n)
        self._identity3 = np.eye(3)
        self._position_damping = ik.damping**2 * np.eye(3)
        self._orientation_damping = ((ik.damping / ik.orientation_weight) ** 2 * np.eye(3)
                                     if ik.orientation_weight > 0.0 else None)
        self._normal = np.zeros((3, 3))
        self._inverse_normal = np.zeros((3, 3))
        self._gain_matrix = np.zeros((3, n))
        self._projector = np.zeros((n, n))
        self._position_error = np.zeros(3)
        self._orientation_error = np.zeros(3)
        self._local_rotation = np.zeros(3)
        self._solution = np.zeros(3)
        self._tool_quat = np.zeros(4)
        self._held_quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._secondary = np.zeros(n)
        self._velocity = np.zeros(n)
        self._magnitude = np.zeros(n)
        self._distances = np.zeros((3, n))  # to the upper limit, to the lower limit, to the goal
        self._speeds = np.zeros((3, n))
        self._bound = np.zeros(n)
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

    def _update_kinematics(self) -> None:
        self._data.qpos[self._qpos] = self._q
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)

    def step(self, target_position) -> np.ndarray:
        """The next commanded joint positions, one period on toward ``target_position``."""
        target = np.asarray(target_position, dtype=float)
        if target.shape != (3,):
            raise ValueError(f"target position must have shape (3,), got {target.shape}")
        if not math.isfinite(target[0] + target[1] + target[2]):
            raise ValueError(f"target position must be finite, got {target}")
        displacement = self._solve_displacement(target)
        self._limit_velocity(displacement)
        self._q += self._velocity * self._dt
        return self._q.copy()

    def _solve_displacement(self, target: np.ndarray) -> np.ndarray:
        """Joint displacement that, linearised, brings the tool to the target and, in what that
        leaves free, holds the orientation and then the home posture.

        The position task comes first so that an orientation the arm cannot keep at a reachable
        target never holds the tool away from it. The secondary step is solved on its own and
        projected onto the position task's damped null space, which cannot become singular."""
        self._update_kinematics()
        data, position_jacobian, rotation_jacobian = self._data, self._position_jacobian, self._rotation_jacobian
        mujoco.mj_jacSite(self._model, data, self._jacobian[:3], self._jacobian[3:], self._site)

        # Position by damped least squares: G = (Jp Jp^T + l^2 I)^-1 Jp, step G^T e, N = I - Jp^T G.
        normal, inverse, gain_matrix, projector = self._normal, self._inverse_normal, self._gain_matrix, self._projector
        np.matmul(position_jacobian, position_jacobian.T, out=normal)
        normal += self._position_damping
        mujoco.mju_cholFactor(normal, 0.0)
        for row, unit in zip(inverse, self._identity3):
            mujoco.mju_cholSolve(row, normal, unit)
        np.matmul(inverse, position_jacobian, out=gain_matrix)
        np.matmul(position_jacobian.T, gain_matrix, out=projector)
        np.subtract(self._identity, projector, out=projector)
        error = self._position_error
        np.subtract(target, data.site_xpos[self._site], out=error)
        error *= self._position_gain
        displacement = self._velocity
        np.matmul(gain_matrix.T, error, out=displacement)

        # Secondary: the posture step p, corrected by weighted least squares on the orientation,
        # min w^2 |Jr s - e_r|^2 + l^2 |s - p|^2  =>  s = p + Jr^T (Jr Jr^T + (l/w)^2 I)^-1 (e_r - Jr p).
        secondary = self._secondary
        np.subtract(self._home, self._q, out=secondary)
        secondary *= self._posture_step
        if self._orientation_damping is not None:
            error = self._orientation_error
            mujoco.mju_mat2Quat(self._tool_quat, data.site_xmat[self._site])
            mujoco.mju_subQuat(self._local_rotation, self._held_quat, self._tool_quat)
            mujoco.mju_rotVecQuat(error, self._local_rotation, self._tool_quat)
            error -= rotation_jacobian @ secondary
            np.matmul(rotation_jacobian, rotation_jacobian.T, out=normal)
            normal += self._orientation_damping
            mujoco.mju_cholFactor(normal, 0.0)
            mujoco.mju_cholSolve(self._solution, normal, error)
            secondary += rotation_jacobian.T @ self._solution
        # Projected twice: the damped projector lets a fraction l^2 / (sigma^2 + l^2) through, and a
        # secondary task that cannot be met would otherwise keep the tool off the target.
        displacement += projector @ (projector @ secondary)
        return displacement

    def _limit_velocity(self, displacement: np.ndarray) -> None:
        """Turn the wished displacement into this period's admissible velocity, in place.

        The wished velocity is slowed down uniformly (so the tool keeps its direction) to the velocity
        limits, to speeds from which every joint can stop at its goal, and to the acceleration limits.
        Then each joint is clipped to the speed from which it can still brake before its position
        limit; that clip stays within the acceleration limits whenever the previous state came from
        here."""
        velocity, magnitude, dq, dt = displacement, self._magnitude, self._dq, self._dt
        distances, speeds = self._distances, self._speeds
        np.subtract(self._upper, self._q, out=distances[0])
        np.subtract(self._q, self._lower, out=distances[1])
        np.abs(displacement, out=distances[2])
        self._braking.speed(distances, out=speeds)

        allowed = speeds[2]
        np.minimum(allowed, self._max_velocity, out=allowed)
        np.maximum(allowed, 1e-12, out=allowed)  # a joint with nothing to do divides 0 by this
        velocity *= 1.0 / dt
        np.abs(velocity, out=magnitude)
        magnitude /= allowed
        _shrink_to_one(velocity, magnitude.max())

        velocity -= dq
        np.abs(velocity, out=magnitude)
        magnitude /= self._max_velocity_change
        _shrink_to_one(velocity, magnitude.max())
        velocity += dq

        bound = self._bound
        np.subtract(dq, self._max_velocity_change, out=bound)
        np.maximum(bound, np.negative(speeds[1], out=speeds[1]), out=bound)
        np.maximum(velocity, bound, out=velocity)
        np.add(dq, self._max_velocity_change, out=bound)
        np.minimum(bound, speeds[0], out=bound)
        np.minimum(velocity, bound, out=velocity)  # last: if rounding crossed the bounds, the position limit wins
        dq[:] = velocity


def _shrink_to_one(vector: np.ndarray, ratio: float) -> None:
    if ratio > 1.0:
        vector *= 1.0 / ratio
