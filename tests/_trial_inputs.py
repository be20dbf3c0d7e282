"""One trial's inputs for the grasp methods (lab, receiver's delivery pose, resting pose), built once."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np


@dataclass(frozen=True, eq=False)
class TrialInputs:
    lab: object
    catalogue: object
    poses: dict  # side -> DeliveryPose of the simulated receiver

    def object_inputs(self, object_id: str, slot: str = "centre") -> dict:
        """choose_grasp's object-dependent keyword arguments for `object_id` resting at `slot`."""
        from pipeline.objects import build_object_mesh
        from pipeline.robot.execution import resting_pose
        from pipeline.robot.simulated_trial import make_scene, surface_height

        om = build_object_mesh(self.catalogue[object_id])
        V, F = np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)
        s = self.lab.slot(slot)
        T_pick = resting_pose(V, F, s.xy, np.radians(s.yaw_deg), surface_height(self.lab, s))
        return dict(T_world_object_pick=T_pick, scene=make_scene(self.lab), vertices=V, faces=F)

    def choose(self, method: str, object_id: str, side: str, human_region: str | None = None, seed: int = 0):
        from pipeline.methods import choose_for_method

        spec = self.catalogue[object_id]
        return choose_for_method(method, self.lab, spec, human_region=human_region or spec.human_part, side=side,
                                 delivery_pose=self.poses[side], seed=seed, **self.object_inputs(object_id))


@lru_cache(maxsize=1)
def trial_inputs() -> TrialInputs:
    from pipeline.backends import make_receiver
    from pipeline.delivery import compute_delivery_pose
    from pipeline.lab import load_lab
    from pipeline.objects import load_catalogue

    lab = load_lab()
    receiver = make_receiver("simulated", lab, seed=2)
    base = lab.T_world_base()[:3, 3]
    poses = {side: compute_delivery_pose(receiver.read(side), robot_position=base) for side in ("right", "left")}
    return TrialInputs(lab, load_catalogue(), poses)
