"""The grasp-and-delivery methods a benchmark compares, by name, over the same candidates and robot.

- `FS+reach`: the paper's full strategy with the robot's reachability check on (what the
  study chain runs in FS).
- `FS`, `A1`, `A2`, `A3`: the paper's method and its ablations as published, reachability
  off (`pipeline.grasp.select_grasp` with the condition's constraints, nothing masked); the
  hand is predicted as the study's conditions predict it (`hand_prior`: A1 and A3 without
  the usage, `pipeline.hand.prior`).
- `fc-handover`, `handover-va`, `contact-handover`: re-implementations of the field's
  baselines (`pipeline.grasp.baselines`, each module names its source), reachability off
  as published.

`choose_for_method` takes the inputs `choose_grasp` takes and returns a `MethodChoice`: the
usual `GraspChoice` record (condition = the method's name) and the delivery pose to deliver
to, which only a method with its own presentation changes (`handover-va`). Every method
draws on the same cached antipodal candidates (`object_candidates`) and the same robot.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from pipeline.delivery.pose import DeliveryPose
from pipeline.records import Constraints, HandPose, Side
from pipeline.robot.grasp_choice import GraspChoice

MethodKind = Literal["paper", "baseline"]
PAPER = "Intent-Handover (the paper in /work/shared/paper/intent-handover.tex), Sec. III-A.3"


@dataclass(frozen=True)
class Method:
    """One method of the benchmark: its name, what it is, where it comes from."""

    name: str
    label: str
    kind: MethodKind
    reachability: bool
    source: str
    condition: str | None = None  # the paper's condition behind a paper method (FS, A1, A2, A3)

    @property
    def hand_prior(self) -> str:
        """A paper method's hand prediction: the study's default for its condition's region awareness."""
        from pipeline.hand.prior import default_hand_prior

        if self.condition is None:
            return "intent"
        return default_hand_prior(Constraints.for_condition(self.condition).region_awareness)


_METHODS: tuple[Method, ...] = (
    Method("FS+reach", "Full strategy with the robot's reachability check", "paper", True,
           PAPER + "; reachability: this project's key-pose IK check (pipeline.robot.reach)", "FS"),
    Method("FS", "Full strategy as published (reachability off)", "paper", False, PAPER, "FS"),
    Method("A1", "Without usage-region awareness (reachability off)", "paper", False, PAPER, "A1"),
    Method("A2", "Without hand-gripper collision avoidance (reachability off)", "paper", False, PAPER, "A2"),
    Method("A3", "Without either criterion (reachability off)", "paper", False, PAPER, "A3"),
    Method("fc-handover", "Grasp opposite the hand, 180 deg from its direction", "baseline", False,
           "Meng et al., fast and comfortable robot-to-human handover (refs. meng2022fast, meng2024fast of "
           "Intent-Handover, Sec. II); FC-Handover of R2HandoverSim, Table I"),
    Method("handover-va", "Grasp in the static functional part, handle presented to the receiver", "baseline",
           False, "Lehotsky et al., robot-to-human handovers with vision-based affordance information "
                  "(ref. lehotsky2023optimizing of Intent-Handover, Sec. II); Handover-VA of R2HandoverSim, Table I"),
    Method("contact-handover", "Away from the predicted hand contacts, least hand-collision cost", "baseline",
           False, "Wang et al., ContactHandover: contact-guided robot-to-human object handover "
                  "(ref. wang2024contacthandover of Intent-Handover, Sec. II); Contact-Handover of R2HandoverSim, "
                  "Table I"),
)
METHOD_NAMES: tuple[str, ...] = tuple(m.name for m in _METHODS)


def list_methods() -> tuple[Method, ...]:
    """Every method, in `METHOD_NAMES` order."""
    return _METHODS


def get_method(name: str) -> Method:
    """The method called `name`; an unknown name is refused with the known ones listed."""
    for m in _METHODS:
        if m.name == name:
            return m
    raise ValueError(f"method: unknown method {name!r}; expected one of {', '.join(METHOD_NAMES)}")


@dataclass(frozen=True, eq=False)
class MethodChoice:
    """What a method chose for one trial: the grasp record and the delivery pose to deliver to.

    `grasp.hand` is the receiving hand (object frame) the object is delivered into;
    `grasp.human_region` the trial's usage region (what the affordance check uses, whether
    or not the method looked at it). `hand_region` is the part the method predicted the
    hand on (None: the whole object). `score` is the chosen candidate's value of the
    method's own criterion (`score_name`; None for the paper's methods, whose cost is
    `grasp.selected.avoidance_cost`).
    """

    method: str
    grasp: GraspChoice
    delivery: DeliveryPose
    hand_region: str | None
    score_name: str | None = None
    score: float | None = None

    @property
    def T_object_grasp(self) -> np.ndarray | None:
        return self.grasp.T_object_grasp

    def target(self, T_world_base: np.ndarray):
        """The `DeliveryTarget` for this choice, or None when the method found no grasp."""
        from pipeline.delivery.target import delivery_target

        if self.grasp.T_object_grasp is None:
            return None
        return delivery_target(self.delivery, self.grasp.hand, self.grasp.T_object_grasp, T_world_base)


def choose_for_method(
    method: str,
    lab,
    spec,
    *,
    human_region: str,
    side: Side,
    T_world_object_pick: np.ndarray,
    delivery_pose: DeliveryPose,
    scene,
    vertices: np.ndarray,
    faces: np.ndarray,
    seed: int = 0,
    policy: str = "quality",
) -> MethodChoice:
    """One trial's grasp and delivery for `method` (a name of `METHOD_NAMES`).

    The inputs are `choose_grasp`'s; `policy` is what A2 and A3 pick once avoidance is off
    (the baselines have their own criterion). `scene`, `vertices` and `faces` matter only
    to a method that checks reachability.
    """
    from pipeline.robot.grasp_choice import choose_grasp

    m = get_method(method)
    if human_region not in spec.parts:
        raise ValueError(f"human_region: unknown part {human_region!r} of {spec.id}; parts are {', '.join(spec.parts)}")
    if m.kind == "paper":
        constraints = replace(Constraints.for_condition(m.condition), reachability=m.reachability)
        choice = choose_grasp(
            lab, spec, human_region=human_region, side=side, condition=m.name, constraints=constraints,
            policy=policy, seed=seed, T_world_object_pick=T_world_object_pick, delivery_pose=delivery_pose,
            scene=scene, vertices=vertices, faces=faces, hand_prior=m.hand_prior,
        )
        return MethodChoice(m.name, choice, choice.delivered_at(delivery_pose), choice.hand_region or human_region)
    return _baseline(m, lab, spec, human_region, side, np.asarray(T_world_object_pick, float), delivery_pose, seed)


def _baseline(m: Method, lab, spec, human_region: str, side: Side, T_pick: np.ndarray, pose: DeliveryPose,
              seed: int, hand: HandPose | None = None) -> MethodChoice:
    """A baseline's choice; `hand` given (an offline re-run) skips the prediction and the presentation."""
    from pipeline.grasp.candidates import object_candidates
    from pipeline.grasp.select import SelectionOptions
    from pipeline.robot.reach import from_below

    options = SelectionOptions(policy="quality", seed=seed, max_opening_m=lab.gripper.max_opening_m)
    t0 = time.perf_counter()
    cands = object_candidates(spec)
    candidates_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    bs, hand, pose, hand_region = _run_baseline(m.name, cands, spec, human_region, side, pose, options, hand)
    selection_s = time.perf_counter() - t0
    sel = bs.selection
    chosen = sel.selected
    choice = GraspChoice(
        object_id=spec.id, condition=m.name,
        constraints=Constraints(region_awareness=False, collision_avoidance=False, reachability=False),
        policy=m.name, seed=seed, human_region=human_region, side=side, hand=hand,
        max_opening_m=options.max_opening_m, T_world_object_pick=T_pick, selected_id=sel.selected_id,
        T_object_grasp=None if chosen is None else np.asarray(chosen.T_object_grasp, float), selected=chosen,
        status=sel.status, n_candidates=sel.n_candidates, n_valid=sel.n_valid,
        rejection_counts=dict(sel.rejection_counts), unreachable=(),
        n_from_below=int(from_below(T_pick, cands.grasps.T).sum()), reach_checks=0, reach_time_s=0.0,
        selection_time_s=selection_s, candidates_time_s=candidates_s,
    )
    return MethodChoice(m.name, choice, pose, hand_region, bs.score_name, bs.chosen_score)


def _run_baseline(name: str, cands, spec, human_region: str, side: Side, pose: DeliveryPose | None, options,
                  hand: HandPose | None):
    """(BaselineSelection, hand delivered into, delivery pose, part the hand was predicted on)."""
    from pipeline.grasp.baselines import contact_handover, fc_handover, handover_va
    from pipeline.hand.predictor import DEFAULT_PREDICTOR

    region = (human_region,)
    if name == fc_handover.NAME:
        hand = hand or fc_handover.fc_hand(cands, side)
        return fc_handover.select_fc_handover(cands, hand, region, options), hand, pose, None
    if name == handover_va.NAME:
        handle, functional = spec.human_part, spec.robot_part
        if hand is None:
            from pipeline.delivery.present import handle_towards_receiver

            on_handle = DEFAULT_PREDICTOR.predict(cands.geometry, (handle,), side).pose
            pose, hand, _ = handle_towards_receiver(
                pose, on_handle, handover_va.part_centroid(cands, handle), handover_va.part_centroid(cands, functional),
                cands.geometry.mesh.vertices)
        return handover_va.select_handover_va(cands, hand, region, functional, options), hand, pose, handle
    if name == contact_handover.NAME:
        contact = spec.human_part
        hand = hand or DEFAULT_PREDICTOR.predict(cands.geometry, (contact,), side).pose
        return contact_handover.select_contact_handover(cands, hand, region, contact, options), hand, pose, contact
    raise ValueError(f"method: {name!r} is not a baseline")


def rerun_method_choice(choice: MethodChoice | GraspChoice, spec) -> str | None:
    """Re-run a recorded choice offline (no robot): the candidate id it selects.

    `choice` is a MethodChoice or the GraspChoice a trial recorded (its `condition` names
    the method). A paper method goes through `rerun_grasp_choice`; a baseline re-selects
    over the same cached candidates with the recorded hand (which already holds any
    presentation). Must equal the recorded `selected_id`.
    """
    from pipeline.robot.grasp_choice import rerun_grasp_choice

    g = choice.grasp if isinstance(choice, MethodChoice) else choice
    m = get_method(g.condition)
    if m.kind == "paper":
        return rerun_grasp_choice(g, spec)
    from pipeline.grasp.candidates import object_candidates
    from pipeline.grasp.select import SelectionOptions

    options = SelectionOptions(policy="quality", seed=g.seed, max_opening_m=g.max_opening_m)
    bs, *_ = _run_baseline(m.name, object_candidates(spec), spec, g.human_region, g.side, None, options, g.hand)
    return bs.selection.selected_id
