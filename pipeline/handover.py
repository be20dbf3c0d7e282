"""One handover, all stages: the one place where the stages are chained, timed and recorded.

request (typed text or audio) -> intent (a clarifying question when it is ambiguous,
the answer grounded against the candidates) -> receiver keypoints for the hand the
intent names -> delivery pose -> grasp selection with the condition's constraints and
the robot's reachability -> delivery target -> execution on the robot backend ->
`TrialResult`: every stage's record, its times (seconds), success, and the first
failure with its stage and whose failure it is (`pipeline.errors.failure_kind`).

Backends (speech, grounder, receiver, robot) arrive built (`pipeline.backends`);
nothing here chooses between them. `on_event(kind, record)` is called as each stage
finishes, so a session log holds what happened even when a trial is cut short.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from pipeline.clarify import clarifying_question, merge_clarified
from pipeline.delivery import DeliveryOptions, DeliveryPose, DeliveryTarget, compute_delivery_pose, delivery_target
from pipeline.errors import FailureKind, InputError, PipelineError
from pipeline.evaluation.harness import evaluate_trial
from pipeline.evaluation.records import TrialMetrics
from pipeline.intent.records import Intent, Side, Utterance
from pipeline.perception.keypoints import ReceiverKeypoints
from pipeline.perception.plausibility import check_keypoints
from pipeline.records import Constraints
from pipeline.robot.execution import Execution
from pipeline.robot.grasp_choice import MAX_REACH_CHECKS, GraspChoice, choose_grasp

TRIAL_SCHEMA = "handover.trial.v1"
Request = str | Utterance
EventSink = Callable[[str, object], None]


@dataclass(frozen=True)
class TrialSpec:
    """What the session decides for one trial: the table, the condition, the seed."""

    scene: tuple[str, ...]
    slots: tuple[str, ...]
    condition: str
    constraints: Constraints
    policy: str = "quality"
    seed: int = 0
    default_hand: Side = "right"
    max_clarifications: int = 2
    hand_prior: str = "intent"  # the part the hand is predicted on (pipeline.hand.prior)
    method: str | None = None  # a benchmark method by name (pipeline.methods); None: the condition as above

    def __post_init__(self) -> None:
        if len(self.scene) != len(self.slots):
            raise InputError(f"scene and slots differ in length ({len(self.scene)} objects, {len(self.slots)} slots)")
        if len(set(self.scene)) != len(self.scene):
            raise InputError(f"scene: an object appears twice ({', '.join(self.scene)})")
        if self.method is not None:
            from pipeline.methods import METHOD_NAMES

            if self.method not in METHOD_NAMES:
                raise InputError(f"method: unknown method {self.method!r}; expected one of {', '.join(METHOD_NAMES)}")

    def slot_of(self, object_id: str) -> str:
        return self.slots[self.scene.index(object_id)]


@dataclass(frozen=True)
class Clarification:
    """One clarifying exchange: what was asked, which objects it offered, what came back."""

    question: str
    candidates: tuple[str, ...]
    answer: str
    intent: Intent


@dataclass(frozen=True)
class TrialResult:
    """Everything one handover decided and measured (seconds, metres).

    `reasoning_s` is the computer's time from the request to the chosen grasp and
    delivery target (understanding, perception, selection); `execution_s` the robot's
    time from the first motion to the end of the retreat. `failure_stage` is one of
    intent, perception, grasp, plan, pick, transfer, hold, release, retreat.
    """

    spec: TrialSpec
    request_text: str
    intent: Intent | None
    clarifications: tuple[Clarification, ...]
    object_id: str | None
    slot: str | None
    keypoints: ReceiverKeypoints | None
    delivery: DeliveryPose | None
    grasp: GraspChoice | None
    target: DeliveryTarget | None
    execution: Execution | None
    success: bool
    failure_stage: str | None
    failure: str | None
    failure_kind: FailureKind | None
    timings_s: dict[str, float]
    reasoning_s: float
    execution_s: float
    schema: str = TRIAL_SCHEMA
    metrics: TrialMetrics | None = None  # the objective checks (pipeline.evaluation); None: no grasp was chosen

    @property
    def mode(self) -> str:
        """The condition's name (the command line's `--mode`)."""
        return self.spec.condition

    @property
    def hand_side(self) -> Side | None:
        return None if self.keypoints is None else self.keypoints.side


class Understanding(Protocol):
    """The intent stage: a request and the objects on the table in, an Intent out."""

    def understand(self, request: Request, scene: Sequence[str], default_hand: Side) -> Intent: ...


class ReceiverSource(Protocol):
    """The receiver's keypoints for one trial, for the hand the intent names."""

    def read(self, side: Side) -> ReceiverKeypoints: ...


@dataclass(frozen=True)
class ExecutionOutcome:
    execution: Execution
    simulation: object | None = None  # the SimulatedTrial of a simulated run (for pictures)


class Executor(Protocol):
    """A robot backend that runs pick -> transfer -> hold -> release -> retreat."""

    name: str

    def execute(self, lab, target: DeliveryTarget, vertices: np.ndarray, faces: np.ndarray,
                T_object_grasp: np.ndarray, *, slot: str, seed: int,
                on_stage: Callable[[object], None] | None = None) -> ExecutionOutcome: ...


@dataclass
class Handover:
    """The chain with its backends; `run(spec, request, ask)` performs one trial."""

    lab: object
    understanding: Understanding | None
    receiver: ReceiverSource
    executor: Executor
    catalogue: object
    delivery_options: DeliveryOptions = DeliveryOptions()
    check_receiver: bool = True
    last_simulation: object | None = field(default=None, init=False, repr=False)  # for pictures of the last trial

    def mesh(self, object_id: str) -> tuple[np.ndarray, np.ndarray]:
        """Object mesh (object frame) as arrays; `build_object_mesh` caches it per geometry."""
        from pipeline.objects import build_object_mesh

        om = build_object_mesh(self.catalogue[object_id])
        return np.asarray(om.mesh.vertices, float), np.asarray(om.mesh.faces)

    # ------------------------------------------------------------------ stages
    def _understand(self, spec: TrialSpec, request: Request | None, intent: Intent | None,
                    ask: Callable[[str, tuple[str, ...]], Request] | None,
                    emit: EventSink) -> tuple[Intent, tuple[Clarification, ...], str]:
        if intent is None:
            if self.understanding is None:
                raise InputError("no intent stage configured and no intent given")
            intent = self.understanding.understand(request, spec.scene, spec.default_hand)
        emit("intent", intent)
        text = intent.transcript.text if intent.transcript is not None else intent.utterance
        rounds: list[Clarification] = []
        current = intent
        names = {o: self.catalogue[o].name for o in spec.scene}
        while current.needs_clarification and ask is not None and len(rounds) < spec.max_clarifications:
            question, candidates = clarifying_question(current, names)
            answer = ask(question, candidates)
            heard = self.understanding.understand(answer, candidates, spec.default_hand)
            merged = merge_clarified(intent, heard, None if heard.object is None else self.catalogue[heard.object])
            answer_text = heard.transcript.text if heard.transcript is not None else heard.utterance
            rounds.append(Clarification(question, candidates, answer_text, merged))
            emit("clarification", rounds[-1])
            current = merged
        return current, tuple(rounds), text

    def run(
        self,
        spec: TrialSpec,
        request: Request | None = None,
        ask: Callable[[str, tuple[str, ...]], Request] | None = None,
        *,
        intent: Intent | None = None,
        on_event: EventSink | None = None,
        receiver: ReceiverSource | None = None,
        delivery: DeliveryPose | None = None,
    ) -> TrialResult:
        """One trial. `ask(question, candidates)` answers a clarifying question; without it the
        best guess is taken. `intent` skips the intent stage (e.g. `handover deliver`);
        `receiver` replaces the chain's receiver for this trial (a simulated participant's body);
        `delivery` is a receiver's hand pose given outright (a static receiver of the benchmark)
        instead of the one computed from the keypoints."""
        emit: EventSink = on_event or (lambda kind, record: None)
        timings: dict[str, float] = {}
        state: dict = {"request_text": "" if not isinstance(request, str) else request, "intent": None,
                       "clarifications": (), "object_id": None, "slot": None, "keypoints": None,
                       "delivery": None, "grasp": None, "target": None, "execution": None}

        def result(stage: str | None, failure: str | None, kind: FailureKind | None) -> TrialResult:
            e = state["execution"]
            reasoning = sum(v for k, v in timings.items() if k != "execution_wall")
            res = TrialResult(
                spec=spec, **state, success=stage is None and e is not None and e.success,
                failure_stage=stage, failure=failure, failure_kind=kind, timings_s=dict(timings),
                reasoning_s=reasoning, execution_s=0.0 if e is None else float(e.execution_time_s),
            )
            res = dataclasses.replace(res, metrics=evaluate_trial(res, self.lab, self.catalogue))
            emit("result", res)
            return res

        # intent, with clarifications
        t0 = time.perf_counter()
        try:
            it, rounds, text = self._understand(spec, request, intent, ask, emit)
        except PipelineError as exc:
            timings["intent"] = time.perf_counter() - t0
            return result("intent", f"intent: {exc}", exc.kind)
        timings["intent"] = time.perf_counter() - t0
        state.update(intent=it, clarifications=rounds, request_text=text or state["request_text"])
        if it.object is None or it.object not in spec.scene:
            why = it.reason or "the request does not name an object on the table"
            return result("intent", f"intent: {why}", "input")
        obj = it.object
        object_spec = self.catalogue[obj]
        state.update(object_id=obj, slot=spec.slot_of(obj))

        # receiver keypoints for the hand the intent names, and the delivery pose
        t0 = time.perf_counter()
        try:
            kp = (receiver or self.receiver).read(it.hand)
            if self.check_receiver:
                check_keypoints(kp, self.lab.handover.receiver_region)
        except PipelineError as exc:
            timings["perception"] = time.perf_counter() - t0
            return result("perception", f"perception: {exc}", exc.kind)
        state["keypoints"] = kp
        emit("keypoints", kp)
        pose = delivery or compute_delivery_pose(kp, self.delivery_options, robot_position=self.lab.T_world_base()[:3, 3])
        state["delivery"] = pose
        timings["perception"] = time.perf_counter() - t0

        # grasp selection with the condition's constraints and reachability
        from pipeline.robot.execution import resting_pose
        from pipeline.robot.simulated_trial import make_scene, surface_height

        t0 = time.perf_counter()
        vertices, faces = self.mesh(obj)
        slot = self.lab.slot(state["slot"])
        T_pick = resting_pose(vertices, faces, slot.xy, np.radians(slot.yaw_deg), surface_height(self.lab, slot))
        region = it.human_region if it.human_region in object_spec.parts else object_spec.human_part
        if spec.method is not None:  # the method fixes constraints, hand and presentation
            from pipeline.methods import choose_for_method

            chosen = choose_for_method(
                spec.method, self.lab, object_spec, human_region=region, side=kp.side, T_world_object_pick=T_pick,
                delivery_pose=pose, scene=make_scene(self.lab), vertices=vertices, faces=faces, seed=spec.seed,
                policy=spec.policy,
            )
            choice, pose = chosen.grasp, chosen.delivery
            state["delivery"] = pose
        else:
            choice = choose_grasp(
                self.lab, object_spec, human_region=region, side=kp.side, condition=spec.condition,
                constraints=spec.constraints, policy=spec.policy, seed=spec.seed, T_world_object_pick=T_pick,
                delivery_pose=pose, scene=make_scene(self.lab), vertices=vertices, faces=faces,
                hand_prior=spec.hand_prior,
            )
        timings["grasp"] = time.perf_counter() - t0
        if choice.delivery_roll_rad:  # the turn about the hand axis the reachability check delivered at
            pose = state["delivery"] = choice.delivered_at(pose)
        state["grasp"] = choice
        emit("grasp", choice)
        if choice.T_object_grasp is None:
            if choice.exhausted:
                last = choice.unreachable[-1][1] if choice.unreachable else ""
                return result("plan", f"plan: none of the {MAX_REACH_CHECKS} grasps the selection chose in turn "
                                      f"is reachable (last: {last})", "planning")
            if choice.unreachable:  # every feasible grasp was dropped as unreachable before the budget ran out
                return result("plan", f"plan: none of the {len(choice.unreachable)} feasible grasps is reachable "
                                      f"(last: {choice.unreachable[-1][1]})", "planning")
            return result("grasp", f"grasp: no feasible grasp ({choice.status})", "planning")

        t0 = time.perf_counter()
        target = delivery_target(pose, choice.hand, choice.T_object_grasp, self.lab.T_world_base())
        timings["delivery_target"] = time.perf_counter() - t0
        state["target"] = target

        # execution
        t0 = time.perf_counter()
        outcome = self.executor.execute(self.lab, target, vertices, faces, choice.T_object_grasp,
                                        slot=state["slot"], seed=spec.seed,
                                        on_stage=lambda ev: emit("stage", ev))
        timings["execution_wall"] = time.perf_counter() - t0
        e = outcome.execution
        state["execution"] = e
        self.last_simulation = outcome.simulation
        if not e.success:
            stage = e.failure_stage or "execution"
            kind: FailureKind = {"plan": "planning", "hold": "input"}.get(stage, "hardware")
            return result(stage, e.failure, kind)
        return result(None, None, None)

