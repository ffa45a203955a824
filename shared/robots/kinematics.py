"""Forward kinematics of the end effector and its position Jacobian, from the URDF.

Pinocchio (`pin`) rather than a kinematics-only PyBullet client: measured here, a 7-DOF
FK + Jacobian costs a few microseconds in pinocchio against about 10 us for PyBullet's
`calculateJacobian` alone (which also needs `resetJointState` calls first), and pinocchio
keeps PyBullet out of the controller's process. Every joint the catalogue does not
control is locked at its `fixed_joints` value (0 by default) in a reduced model.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from shared.robots.catalogue import RobotSpec
from shared.robots.urdf_limits import URDFError


class Kinematics:
    """`fk(q)` -> end-effector position (3,), `jacobian(q)` -> (3, dof), world frame."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        try:
            full = pin.buildModelFromUrdf(str(spec.urdf))
        except (RuntimeError, ValueError) as exc:
            raise URDFError(
                f"robot {spec.name!r}: pinocchio cannot load {spec.urdf}: {exc}"
            ) from None
        reference = pin.neutral(full)
        locked = []
        for joint_id in range(1, full.njoints):
            name = full.names[joint_id]
            if name in spec.joint_names:
                continue
            locked.append(joint_id)
            if name in spec.fixed_joints and full.joints[joint_id].nq == 1:
                reference[full.joints[joint_id].idx_q] = spec.fixed_joints[name]
        self.model = pin.buildReducedModel(full, locked, reference)
        order = [self.model.getJointId(name) for name in spec.joint_names]
        if any(self.model.joints[j].nq != 1 for j in order):
            raise URDFError(f"robot {spec.name!r}: only 1-DOF controlled joints are supported")
        # Our q is in catalogue order; pinocchio's is in tree order.
        self._q_index = np.array([self.model.joints[j].idx_q for j in order])
        self._v_index = np.array([self.model.joints[j].idx_v for j in order])
        self._frame = self.model.getFrameId(spec.ee_link)
        self.data = self.model.createData()
        # Robots with equal layouts can be configured and read out together (fk_jacobian_batch).
        self.layout = (self.model.nq, self.model.nv, *self._q_index, -1, *self._v_index)
        self._R_base = Rotation.from_quat(spec.base_orientation).as_matrix()
        self._p_base = np.asarray(spec.base_position, dtype=float)

    @property
    def dof(self) -> int:
        return self.spec.dof

    def _configure(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.dof,):
            raise ValueError(f"{self.spec.name}: q has shape {q.shape}, expected ({self.dof},)")
        q_pin = np.zeros(self.model.nq)
        q_pin[self._q_index] = q
        return q_pin

    def fk(self, q: np.ndarray) -> np.ndarray:
        """End-effector (link origin) position in the world frame."""
        pin.framesForwardKinematics(self.model, self.data, self._configure(q))
        return self._R_base @ self.data.oMf[self._frame].translation + self._p_base

    def joint_origins(self, q: np.ndarray) -> np.ndarray:
        """World positions (m, 3) of every joint's frame of the reduced model, base to tip."""
        pin.forwardKinematics(self.model, self.data, self._configure(q))
        origins = np.array([m.translation for m in self.data.oMi[1:]])
        return origins @ self._R_base.T + self._p_base

    def fk_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) and position Jacobian (3, dof), both in the world frame."""
        J6 = pin.computeFrameJacobian(
            self.model, self.data, self._configure(q), self._frame, pin.LOCAL_WORLD_ALIGNED
        )
        position = self._R_base @ self.data.oMf[self._frame].translation + self._p_base
        return position, self._R_base @ J6[:3, self._v_index]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return self.fk_jacobian(q)[1]


def fk_jacobian_batch(
    kinematics: Sequence[Kinematics], Q: Sequence[np.ndarray]
) -> tuple[np.ndarray, list[np.ndarray]]:
    """`fk_jacobian` of N robots, robot i by its own kinematics at Q[i]: positions (N, 3)
    and Jacobians [(3, dof_i)], the same bits as `fk_jacobian` robot by robot.

    Pinocchio is called once per robot (under a microsecond); the joint reordering and the
    base transform, most of a single call's cost, are done once per kinematics layout.
    """
    if len(kinematics) == 1:  # the plain call: the same bits at two thirds of the cost
        x, J = kinematics[0].fk_jacobian(Q[0])
        return x[None], [J]
    X = np.empty((len(kinematics), 3))
    J: list[np.ndarray] = [np.empty(0)] * len(kinematics)
    layouts: dict[tuple, list[int]] = defaultdict(list)
    for i, k in enumerate(kinematics):
        layouts[k.layout].append(i)
    for rows in layouts.values():
        X[rows], J_rows = _fk_jacobian_layout(
            [kinematics[i] for i in rows], np.array([Q[i] for i in rows])
        )
        for i, J_row in zip(rows, J_rows, strict=True):
            J[i] = J_row
    return X, J


def _fk_jacobian_layout(
    kinematics: Sequence[Kinematics], Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """`fk_jacobian_batch` of robots of one layout (their bases may differ): Q (N, dof) ->
    positions (N, 3) and Jacobians (N, 3, dof)."""
    first = kinematics[0]
    N = len(kinematics)
    Q_pin = np.zeros((N, first.model.nq))
    Q_pin[:, first._q_index] = Q
    J6 = np.empty((N, 6, first.model.nv))
    T = np.empty((N, 3))
    for i, k in enumerate(kinematics):
        J6[i] = pin.computeFrameJacobian(
            k.model, k.data, Q_pin[i], k._frame, pin.LOCAL_WORLD_ALIGNED
        )
        T[i] = k.data.oMf[k._frame].translation  # a view into k.data: copied here
    R = np.array([k._R_base for k in kinematics])
    P = np.array([k._p_base for k in kinematics])
    # Stacked matmuls: each robot's product is the one fk_jacobian computes, bit for bit.
    return (R @ T[..., None])[..., 0] + P, R @ J6[:, :3, first._v_index]
