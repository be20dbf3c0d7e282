"""Static receivers of the companion benchmark: a hand held still at a sampled palm pose.

The companion (`protocols/benchmark/r2handoversim_receivers.json`) samples the palm
position uniformly in a box (world, metres), roll and pitch within +-25 deg and yaw in
[-150, -50] deg (extrinsic x-y-z), applied to a MANO template's palm normal and wrist ->
middle-finger direction; left and right hands alternate. Taken as the file states
it: the palm position in this lab's world frame (robot base at the origin of x and y,
on the table 0.735 m up), and the turned template axes as they come, although they
point the palm away from the robot in nearly every sample (the robot then hands the
object in from the palm's side, beyond the hand).

Two readings of the file, each what it says:

- `"require_reference_ik": true`: a draw is kept only when the lab's UR5e has a
  reference IK for it (`pipeline.evaluation.reference_ik`: the open gripper at the reach
  sphere's centre, pointing into the palm, collision-free with the table and the hand).
  Rejection sampling, seeded: draws come in blocks of `n` (palm positions, then angles, as
  without the filter, so a file without it gives the same receivers as before) and each
  is tried for the next receiver's hand (left and right still alternate); `draw_receivers`
  records how many draws it took and how many were rejected. Under this lab's reading of
  the frame only a few percent of draws pass (the palm faces away from the robot in most),
  so the kept receivers are those the arm can hand to at all.
- The static hand is open and does not close on the object, so the object is presented in
  front of the palm: `delivery_pose` sets `DeliveryOptions.presentation_offset_m`
  (`PRESENTATION_OFFSET_M`) and the chain delivers the object that far out along the palm
  normal from where the hand predictor puts it in the hand, and `palm_side`, so the
  predictor's mirrored left hand (palm facing away from the object) is turned over about
  its finger axis first and the object is never pushed through the back of an open hand.
  The study's seated receivers keep the defaults (0, off): their delivery is unchanged.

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
from typing import Callable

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
    require_reference_ik: bool = False
    source: str = ""  # the file it was read from (named in errors)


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
    require = s.get("require_reference_ik", False)
    if not isinstance(require, bool):
        raise ValueError(f"{p}: sampling.require_reference_ik must be true or false, got {require!r}")
    return ReceiverSampling(normals, fingers, tuple(float(x) for x in pos[0]), tuple(float(x) for x in pos[1]),
                            tuple(float(x) for x in rpy[0]), tuple(float(x) for x in rpy[1]), require, str(p))


@dataclass(frozen=True)
class StaticReceiver:
    """One sampled receiver: the hand, its palm centre and axes (world, unit vectors)."""

    index: int
    side: Side
    palm_position: tuple[float, float, float]
    palm_normal: tuple[float, float, float]
    finger_direction: tuple[float, float, float]
    rpy_deg: tuple[float, float, float]
    draw: int | None = None  # which draw of the seeded stream it is (0-based); None: built by hand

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


#: Draws tried per receiver asked for before the sampling gives up (acceptance is a few percent).
MAX_DRAWS_PER_RECEIVER = 1000


@dataclass(frozen=True)
class ReceiverSample:
    """Sampled receivers and the draws behind them: `draws` tried, `rejected` of them without
    a reference IK (0 when the file does not require one)."""

    receivers: tuple[StaticReceiver, ...]
    draws: int
    rejected: int
    require_reference_ik: bool


def receiver_from_draw(index: int, draw: int, side: Side, pos: np.ndarray, rpy: np.ndarray, s: ReceiverSampling
                       ) -> StaticReceiver:
    """The receiver of one draw: the side's template axes turned by the drawn angles (extrinsic x-y-z)."""
    R = _rot_xyz(rpy)
    normal = R @ np.asarray(s.palm_normal[side])
    finger = R @ np.asarray(s.finger_direction[side])
    return StaticReceiver(index, side, tuple(float(x) for x in pos), tuple(float(x) for x in normal),
                          tuple(float(x) for x in finger), tuple(float(x) for x in rpy), draw)


def draw_receivers(n: int, seed: int, sampling: ReceiverSampling | None = None, lab=None,
                   accept: Callable[[StaticReceiver], bool] | None = None) -> ReceiverSample:
    """`n` receivers, seeded, left and right alternating (the first is left), with the draws it took.

    With `require_reference_ik` each draw is kept only when `accept(receiver)` holds,
    by default the lab's reference IK (`pipeline.evaluation.reference_ik`; `lab`: the
    shipped lab when None). Draws come in blocks of `n`, positions then angles.
    """
    if n < 1:
        raise ValueError(f"receivers: need at least 1, got {n}")
    s = sampling or load_sampling()
    if s.require_reference_ik and accept is None:
        from pipeline.evaluation.reference_ik import ReferenceIK

        if lab is None:
            from pipeline.lab import load_lab

            lab = load_lab()
        accept = lambda r, _ik=ReferenceIK(lab): _ik.exists(r.T_world_hand())  # noqa: E731
    rng = np.random.default_rng(seed)
    out: list[StaticReceiver] = []
    draws = 0
    while len(out) < n:
        if draws >= MAX_DRAWS_PER_RECEIVER * n:
            raise ValueError(f"{s.source or 'receivers'}: sampling.require_reference_ik: only {len(out)} of {n} "
                             f"receivers have a reference IK after {draws} draws")
        pos = rng.uniform(s.position_min, s.position_max, size=(n, 3))
        rpy = rng.uniform(s.rpy_min_deg, s.rpy_max_deg, size=(n, 3))
        for k in range(n):
            i = len(out)
            side: Side = "left" if i % 2 == 0 else "right"
            r = receiver_from_draw(i, draws, side, pos[k], rpy[k], s)
            draws += 1
            if not s.require_reference_ik or accept(r):
                out.append(r)
                if len(out) == n:
                    break
    return ReceiverSample(tuple(out), draws, draws - n, s.require_reference_ik)


def sample_receivers(n: int, seed: int, sampling: ReceiverSampling | None = None, lab=None) -> list[StaticReceiver]:
    """`n` receivers, seeded, left and right alternating (the first is left); see `draw_receivers`."""
    return list(draw_receivers(n, seed, sampling, lab).receivers)


#: How far out along the palm normal a static receiver's object is presented (metres). The reach
#: sphere's near side lies REACH_OFFSET_M - REACH_RADIUS_M = 0.02 m in front of the palm; the
#: thinnest held parts of the catalogue (a mug's handle, the scissors' loop) reach 0.021 m short of
#: it where the hand predictor puts them. At 0.06 m every catalogue object, placed as the hand
#: predictor puts it for either hand (the left one on the palm side), meets the sphere by >= 0.02 m.
PRESENTATION_OFFSET_M = 0.06


#: Where the receiver's body is assumed behind the hand (for the pull at the release and the record).
FOREARM_M = 0.26
UPPER_ARM_M = 0.30


def _away_from(base: np.ndarray, p: np.ndarray) -> np.ndarray:
    a = p - base
    a[2] = 0.0
    return a / max(float(np.linalg.norm(a)), 1e-9)


def delivery_pose(r: StaticReceiver, robot_position, presentation_offset_m: float = PRESENTATION_OFFSET_M
                  ) -> DeliveryPose:
    """The chain's delivery pose for a static receiver: the palm where it was sampled, the object
    presented `presentation_offset_m` out along the palm normal (the open hand does not close on it)."""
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
        hand_rotation=mat, side=r.side,
        options=DeliveryOptions(roll="minimal", presentation_offset_m=presentation_offset_m, palm_side=True),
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
