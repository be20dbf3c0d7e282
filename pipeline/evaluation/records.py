"""The objective record of one trial: the companion benchmark's five checks and the numbers behind them.

Checks (R2HandoverSim, first failure in this order): stability (the object's extent
between the pads fits the gripper), plan (full-pose IK and a collision-checked joint
path to it), reach (the delivered object meets the sphere in front of the palm),
affordance (the fingers stay off the usage region), safe (arm and gripper never touch
the receiver along the executed path). Each is evaluated on its own; `None` means the
check does not apply to the trial (e.g. no grasp was chosen, nothing was executed).
Metres and seconds throughout.
"""
from __future__ import annotations

from dataclasses import dataclass, field

CHECKS: tuple[str, ...] = ("stability", "plan", "reach", "affordance", "safe")
METRICS_SCHEMA = "handover.metrics.v1"


def first_failure(flags: dict[str, bool | None]) -> str | None:
    """The first check in `CHECKS` order that failed (None: none failed)."""
    for name in CHECKS:
        if flags.get(name) is False:
            return name
    return None


@dataclass(frozen=True)
class TrialMetrics:
    """The five checks of one trial and what they were decided on.

    - `width_m`: the object's extent between the pads along the closing axis (inf: wider
      than the fully open gripper at the pads; 0: nothing between the pads).
    - `min_gripper_hand_clearance_m` / `min_arm_hand_clearance_m`: smallest distance of the
      gripper / the arm links to the receiver's hand and forearm along the whole executed
      path, found by conservative advancement (certified to `clearance_tolerance_m`);
      `clearance_lower_bound_m` the certified bound on the smaller of the two.
    - `finger_usage_share`: of the object surface the closed fingers enclose, the share
      on the usage region (0: fingers off it).
    - `reach_gap_m`: distance from the reach sphere to the delivered object (0: they meet).
    - `plan_s`: computer time to choose the grasp and plan the motion; `exec_s` robot time.
    """

    stability: bool | None
    plan: bool | None
    reach: bool | None
    affordance: bool | None
    safe: bool | None
    first_failure: str | None
    success: bool
    width_m: float | None = None
    max_opening_m: float | None = None
    min_gripper_hand_clearance_m: float | None = None
    min_arm_hand_clearance_m: float | None = None
    clearance_lower_bound_m: float | None = None
    clearance_tolerance_m: float | None = None
    path_samples: int = 0
    finger_usage_share: float | None = None
    reach_gap_m: float | None = None
    plan_s: float | None = None
    exec_s: float | None = None
    reasons: dict[str, str] = field(default_factory=dict)
    source: str = "harness"
    schema: str = METRICS_SCHEMA

    @property
    def flags(self) -> dict[str, bool | None]:
        return {c: getattr(self, c) for c in CHECKS}

    @property
    def min_clearance_m(self) -> float | None:
        """The smaller of the gripper-hand and arm-hand clearances (None: nothing measured)."""
        vals = [v for v in (self.min_gripper_hand_clearance_m, self.min_arm_hand_clearance_m) if v is not None]
        return min(vals) if vals else None


#: Checks that must have been evaluated (and passed) for a trial to count as a success.
REQUIRED: tuple[str, ...] = ("stability", "plan", "reach", "safe")


def make_metrics(flags: dict[str, bool | None], **numbers) -> TrialMetrics:
    """A TrialMetrics whose first failure and success follow from `flags`.

    Success: no check failed and every check in `REQUIRED` was evaluated (affordance
    may not apply: an object without a usage region).
    """
    ff = first_failure(flags)
    ok = ff is None and all(flags.get(c) is True for c in REQUIRED)
    return TrialMetrics(**{c: flags.get(c) for c in CHECKS}, first_failure=ff, success=ok, **numbers)
