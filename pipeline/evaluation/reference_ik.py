"""The reference IK a static receiver must have to be kept (`"require_reference_ik": true`).

The companion's receiver file asks that a sampled receiver be kept only when a reference
IK exists for it, without saying which pose that IK is for. Read here as: the UR5e of this
lab can present the open gripper at the hand, pointing into the palm, where the reach check
looks for the object. The reference tool pose (grasp frame, `design.md`):

- origin at the reach sphere's centre, `REACH_OFFSET_M` (0.12 m) along the palm normal
  from the palm centre;
- approach axis (+Z) into the palm (minus the palm normal);
- closing axis (+Y) across the palm (the hand frame's Y), so X is minus the finger direction;

or its parallel-jaw twin, turned 180 deg about the approach axis (the runner tries both
for every grasp). A branch counts when it lies within the study's joint limits, puts the
tool point inside the lab's workspace box, and the arm and the open gripper touch neither
the table, the slots' posts, nor the receiver's hand volume (hand box and forearm,
`pipeline.robot.collision.HandVolume`): the same kinematics and collision scene the runner
plans with. A receiver the arm cannot present even this empty pose to is one no method
could deliver to, which is what the companion's filter leaves out.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.delivery.frames import inv_T, make_T, rot_z
from pipeline.evaluation.harness import REACH_OFFSET_M


def reference_tool_pose(T_world_hand: np.ndarray, offset_m: float = REACH_OFFSET_M) -> np.ndarray:
    """`T_world_grasp` (4x4) of the reference pose for a hand frame (X fingers, Z palm normal)."""
    T = np.asarray(T_world_hand, float)
    x, y, n = T[:3, 0], T[:3, 1], T[:3, 2]
    out = np.eye(4)
    out[:3, :3] = np.column_stack([-x, y, -n])
    out[:3, 3] = T[:3, 3] + offset_m * n
    return out


@dataclass
class ReferenceIK:
    """The lab's UR5e, joint limits, workspace box and collision scene, built once for many receivers."""

    lab: object
    _scene: object = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from pipeline.robot.kinematics import JointLimits
        from pipeline.robot.simulated_trial import make_scene

        r = self.lab.robot
        self._scene = make_scene(self.lab)
        self._scene.set_opening(self.lab.gripper.max_opening_m)
        self._limits = JointLimits(np.array(r.joint_lower_rad, float), np.array(r.joint_upper_rad, float))
        self._T_bw = inv_T(self.lab.T_world_base())
        self._T_gf = inv_T(self.lab.gripper.T_flange_grasp())
        self._ws = (np.array(r.workspace.min, float), np.array(r.workspace.max, float))

    def solutions(self, T_world_hand: np.ndarray) -> np.ndarray:
        """Every valid branch (k, 6) for the reference pose or its twin; empty when there is none."""
        from pipeline.robot.collision import HandVolume
        from pipeline.robot.kinematics import ik_wrapped

        T_wg = reference_tool_pose(T_world_hand)
        self._scene.set_hand(HandVolume.from_hand(np.asarray(T_world_hand, float)))
        try:
            found = []
            for T in (T_wg, T_wg @ make_T(rot_z(np.pi))):
                W = ik_wrapped(self._T_bw @ T @ self._T_gf, self._limits, tol=1e-5)
                if not len(W):
                    continue
                p = T[:3, 3]
                if np.any(p < self._ws[0]) or np.any(p > self._ws[1]):
                    continue
                ok = self._scene.valid_many(W, 0.0)
                found.append(W[ok])
            return np.vstack(found) if found else np.zeros((0, 6))
        finally:
            self._scene.set_hand(None)

    def exists(self, T_world_hand: np.ndarray) -> bool:
        """True when some branch presents the reference pose (see the module docstring)."""
        return len(self.solutions(T_world_hand)) > 0
