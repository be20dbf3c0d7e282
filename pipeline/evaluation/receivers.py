"""Static receivers of the companion benchmark: a hand held still at a sampled palm pose.

The companion (`protocols/benchmark/r2handoversim_receivers.json`) samples the palm
position uniformly in a box (world, metres), roll and pitch within +-25 deg and yaw in
[-150, -50] deg (extrinsic x-y-z), applied to a MANO template's palm normal and wrist ->
middle-finger direction; left and right hands alternate. Taken as the file states
it: the palm position in this lab's world frame (robot base at the origin of x and y,
on the table 0.735 m up), and the turned template axes as they come, although they
point the palm away from the robot in nearly every sample (the robot then hands the
object in from the palm's side, beyond the hand).

`delivery_pose` turns a receiver into the `DeliveryPose` the chain delivers to (the
palm at the sampled position, no roll policy: the hand is where it is; the runner's
hand volume, a forearm capsule behind the wrist included), and
`keypoints` gives a forearm and shoulders behind the wrist so the trial record has the
usual receiver fields.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.delivery.pose import DeliveryPose
from pipeline.records import Side

RECEIVERS_SCHEMA = "handover.receivers.v1"


def default_receivers_path() -> Path:
    import protocols

    return Path(protocols.__file__).parent / "benchmark" / "r2handoversim_receivers.json"


@dataclass(frozen=True)
class ReceiverSampling:
    """The templates' hand axes per side and the sampling ranges (metres, degrees)."""

    palm_normal: dict[str, tuple[float, float, float]]
    finger_direction: dict[str, tuple[float, float, float]]
    position_min: tuple[float, float, float]
    position_max: tuple[float, float, float]
    rpy_min_deg: tuple[float, float, float]
    rpy_max_deg: tuple[float, float, float]


def load_sampling(path: str | Path | None = None) -> ReceiverSampling:
    """Read a `handover.receivers.v1` file; errors name the file and the field."""
    p = Path(path) if path is not None else default_receivers_path()
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{p}: cannot read the receivers ({exc})") from None
    if data.get("schema_version") != RECEIVERS_SCHEMA:
        raise ValueError(f"{p}: field 'schema_version' must be {RECEIVERS_SCHEMA!r}")
    normals, fingers = {}, {}
    for i, t in enumerate(data.get("templates", [])):
        side = t.get("side")
        if side not in ("left", "right"):
            raise ValueError(f"{p}: templates[{i}].side must be left or right, got {side!r}")
        for key, out in (("palm_normal_mesh", normals), ("finger_direction_mesh", fingers)):
            v = np.asarray(t.get(key, ()), float)
            if v.shape != (3,) or not np.linalg.norm(v) > 0:
                raise ValueError(f"{p}: templates[{i}].{key} must be a non-zero 3-vector")
            out.setdefault(side, tuple(float(x) for x in v / np.linalg.norm(v)))
    if set(normals) != {"left", "right"}:
        raise ValueError(f"{p}: templates must include a left and a right hand")
    s = data.get("sampling", {})
    try:
        pos = np.asarray(s["position_bounds_m"], float)
        rpy = np.asarray(s["rpy_bounds_deg"], float)
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{p}: sampling needs position_bounds_m and rpy_bounds_deg (2 x 3 numbers each)") from None
    for name, b in (("position_bounds_m", pos), ("rpy_bounds_deg", rpy)):
        if b.shape != (2, 3) or np.any(b[0] > b[1]):
            raise ValueError(f"{p}: sampling.{name} must be [min, max] of 3 numbers with min <= max")
    return ReceiverSampling(normals, fingers, tuple(pos[0]), tuple(pos[1]), tuple(rpy[0]), tuple(rpy[1]))


@dataclass(frozen=True)
class StaticReceiver:
    """One sampled receiver: the hand, its palm centre and axes (world, unit vectors)."""

    index: int
    side: Side
    palm_position: tuple[float, float, float]
    palm_normal: tuple[float, float, float]
    finger_direction: tuple[float, float, float]
    rpy_deg: tuple[float, float, float]

    @property
    def id(self) -> str:
        return f"R{self.index:03d}-{self.side[0].upper()}"

    def T_world_hand(self) -> np.ndarray:
        """Hand frame: X the finger direction (made orthogonal to the normal), Z the palm normal."""
        n = np.asarray(self.palm_normal, float)
        f = np.asarray(self.finger_direction, float)
        x = f - n * float(f @ n)
        x /= np.linalg.norm(x)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([x, np.cross(n, x), n])
        T[:3, 3] = self.palm_position
        return T


def _rot_xyz(rpy_deg: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()


def sample_receivers(n: int, seed: int, sampling: ReceiverSampling | None = None) -> list[StaticReceiver]:
    """`n` receivers, seeded, left and right alternating (the first is left)."""
    s = sampling or load_sampling()
    rng = np.random.default_rng(seed)
    pos = rng.uniform(s.position_min, s.position_max, size=(n, 3))
    rpy = rng.uniform(s.rpy_min_deg, s.rpy_max_deg, size=(n, 3))
    out = []
    for i in range(n):
        side: Side = "left" if i % 2 == 0 else "right"
        R = _rot_xyz(rpy[i])
        normal = R @ np.asarray(s.palm_normal[side])
        finger = R @ np.asarray(s.finger_direction[side])
        out.append(StaticReceiver(i, side, tuple(float(x) for x in pos[i]), tuple(float(x) for x in normal),
                                  tuple(float(x) for x in finger), tuple(float(x) for x in rpy[i])))
    return out


#: Where the receiver's body is assumed behind the hand (for the pull at the release and the record).
FOREARM_M = 0.26
UPPER_ARM_M = 0.30


def _away_from(base: np.ndarray, p: np.ndarray) -> np.ndarray:
    a = p - base
    a[2] = 0.0
    return a / max(float(np.linalg.norm(a)), 1e-9)


def delivery_pose(r: StaticReceiver, robot_position) -> DeliveryPose:
    """The chain's delivery pose for a static receiver: the palm where it was sampled."""
    from pipeline.delivery.pose import DeliveryOptions

    T = r.T_world_hand()
    p = T[:3, 3]
    back = _away_from(np.asarray(robot_position, float), p)
    torso = p + back * 0.40
    torso[2] = p[2]
    shoulders = torso + np.array([0.0, 0.0, 0.25])
    mat = tuple(tuple(float(x) for x in row) for row in T[:3, :3])
    fa = T[:3, 0]
    return DeliveryPose(
        shoulder_midpoint=tuple(float(x) for x in shoulders), torso_center=tuple(float(x) for x in torso),
        upper_arm_length_m=UPPER_ARM_M, forearm_length_m=FOREARM_M,
        comfortable_radius_m=float(np.hypot(UPPER_ARM_M, FOREARM_M)),
        facing_direction=tuple(float(x) for x in -back), position=tuple(float(x) for x in p),
        forearm_direction=tuple(float(x) for x in fa), extension_axis=None, wrist_extension_deg=0.0,
        hand_direction=tuple(float(x) for x in fa), rotation=mat, palm_normal=tuple(float(x) for x in T[:3, 2]),
        hand_rotation=mat, side=r.side, options=DeliveryOptions(roll="minimal"),
    )


def keypoints(r: StaticReceiver, robot_position):
    """Receiver keypoints consistent with the static hand: wrist behind the palm, forearm along the hand."""
    from pipeline.perception.keypoints import ReceiverKeypoints

    T = r.T_world_hand()
    p = T[:3, 3]
    back = _away_from(np.asarray(robot_position, float), p)
    wrist = p - 0.07 * T[:3, 0]
    elbow = wrist - FOREARM_M * T[:3, 0]
    centre = p + back * 0.40
    lateral = np.cross([0.0, 0.0, 1.0], back)
    lateral /= np.linalg.norm(lateral)
    top = centre[2] + 0.45
    left = centre + lateral * 0.19
    right = centre - lateral * 0.19
    left[2] = right[2] = top
    v = lambda a: tuple(float(x) for x in a)  # noqa: E731
    return ReceiverKeypoints(left_shoulder=v(left), right_shoulder=v(right), elbow=v(elbow), wrist=v(wrist),
                             side=r.side, desk_height_m=float(p[2] - 0.15), source="static")


@dataclass
class StaticReceiverSource:
    """A ReceiverSource for one static receiver (the chain asks it for the hand's keypoints)."""

    receiver: StaticReceiver
    robot_position: tuple[float, float, float]

    def read(self, side: Side):
        return keypoints(self.receiver, self.robot_position)
