"""One factory per kind of backend, shared by the command line, the session runner and the tests.

Speech (`typed`, `pocketsphinx`, `whisper`), grounder (`embedded`, `llm`), receiver
(`simulated`, `replay`, `camera`) and robot (`sim`, `ur5e`) are each chosen by name
and built from plain settings; `pipeline.handover.Handover` takes the built objects
and never branches on which they are. A backend that cannot run here (no model, no
device) raises the pipeline's `ModelError` or `HardwareError` with what to do.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Literal, Sequence

from pipeline.errors import InputError
from pipeline.handover import ExecutionOutcome
from pipeline.intent.records import Intent, Side, Utterance

logger = logging.getLogger(__name__)

SpeechKind = Literal["typed", "pocketsphinx", "whisper"]
GrounderKind = Literal["embedded", "llm"]
ReceiverKind = Literal["simulated", "replay", "camera"]
RobotKind = Literal["sim", "ur5e"]


# ---------------------------------------------------------------------- intent
@dataclass(frozen=True)
class LLMSettings:
    url: str = "http://127.0.0.1:11434/v1"
    model: str = "phi4-reasoning"
    timeout_s: float = 30.0
    retries: int = 2
    fallback: bool = False


def make_grounder(kind: GrounderKind = "embedded", llm: LLMSettings = LLMSettings()):
    """The grounding backend: the offline embedded grounder, or an LLM endpoint (optionally falling back)."""
    from pipeline.intent.grounding import EmbeddedGrounder

    embedded = EmbeddedGrounder()
    if kind == "embedded":
        return embedded
    if kind == "llm":
        from pipeline.intent.llm import LLMGrounder
        from pipeline.intent.openai_client import ChatEndpoint

        return LLMGrounder(ChatEndpoint(base_url=llm.url, model=llm.model, timeout_s=llm.timeout_s),
                           lexicon=embedded.lexicon, retries=llm.retries, fallback=embedded if llm.fallback else None)
    raise InputError(f"grounder: unknown backend {kind!r}; expected embedded or llm")


def make_speech(kind: SpeechKind, lexicon=None, whisper_model: Path | None = None):
    """A speech recogniser, or None for `typed` (the experimenter's transcript is the request)."""
    if kind == "typed":
        return None
    from pipeline.intent.asr import make_asr

    if kind not in ("pocketsphinx", "whisper"):
        raise InputError(f"speech: unknown backend {kind!r}; expected typed, pocketsphinx or whisper")
    return make_asr(kind, lexicon=lexicon, model_dir=whisper_model)


@dataclass
class IntentStage:
    """Typed text goes straight to the grounder; audio goes through the recogniser first."""

    grounder: object
    asr: object | None = None

    def understand(self, request: str | Utterance, scene: Sequence[str], default_hand: Side) -> Intent:
        from pipeline.intent.stage import intent_from_speech, intent_from_text

        if isinstance(request, Utterance):
            if self.asr is None:
                raise InputError("audio was given but the speech backend is 'typed'; choose pocketsphinx or whisper")
            it, _ = intent_from_speech(request, scene, self.asr, self.grounder, default_hand=default_hand)
            return it
        if not isinstance(request, str) or not request.strip():
            raise InputError("the request is empty")
        return intent_from_text(request, scene, self.grounder, default_hand=default_hand)


def make_intent_stage(speech: SpeechKind = "typed", grounder: GrounderKind = "embedded", *,
                      llm: LLMSettings = LLMSettings(), whisper_model: Path | None = None) -> IntentStage:
    g = make_grounder(grounder, llm)
    lexicon = getattr(g, "lexicon", None)
    return IntentStage(g, make_speech(speech, lexicon=lexicon, whisper_model=whisper_model))


# ---------------------------------------------------------------------- receiver
@dataclass
class SimulatedReceiverSource:
    """A seeded simulated receiver (ANSUR II body, seated posture) raising the asked-for arm.

    Each read draws a new receiver from `seed` and the number of reads so far, so results
    depend on the order of the trials; a session's simulated participant keeps one body instead.
    """

    desk_height_m: float
    seed: int = 0
    sex: str | None = None

    def __post_init__(self) -> None:
        self._reads = 0

    def read(self, side: Side | None = None):
        """A receiver raising the `side` arm (None: drawn with the body)."""
        from pipeline.perception import SimulatedKeypointSource

        src = SimulatedKeypointSource(self.desk_height_m, seed=self.seed + 7919 * self._reads, side=side, sex=self.sex)
        self._reads += 1
        return src.read()


@dataclass
class FixedReceiverSource:
    """Keypoints from a replayed recording or a camera: the side is the one observed."""

    source: object  # a pipeline.perception KeypointSource

    def read(self, side: Side | None = None):
        kp = self.source.read()
        if side is not None and kp.side != side:
            logger.info("receiver offers the %s hand; the request named the %s hand", kp.side, side)
        return kp


@dataclass(frozen=True)
class GivenKeypoints:
    """Keypoints already read (and checked), offered to the chain as its receiver."""

    keypoints: object

    def read(self, side: Side | None = None):
        return self.keypoints


def make_receiver(kind: ReceiverKind, lab, *, seed: int = 0, skeleton: Path | None = None, side_hint: str | None = None):
    """The receiver's keypoint source: simulated (seeded), replay (a recorded skeleton) or camera."""
    if kind == "simulated":
        return SimulatedReceiverSource(lab.table.height_m, seed=seed)
    if kind == "replay":
        from pipeline.perception import ReplayKeypointSource

        if skeleton is None:
            raise InputError("receiver replay needs a skeleton file (--skeleton)")
        return FixedReceiverSource(ReplayKeypointSource(skeleton))
    if kind == "camera":
        from pipeline.perception.camera import RealSensePoseSource

        cam = lab.camera
        return FixedReceiverSource(RealSensePoseSource(
            cam.pose_model_path, cam.matrix(), lab.table.height_m, side=side_hint or "auto",
            width=cam.width_px, height=cam.height_px, fps=cam.fps))
    raise InputError(f"receiver: unknown backend {kind!r}; expected simulated, replay or camera")


# ---------------------------------------------------------------------- robot
@dataclass
class SimExecutor:
    """The simulated UR5e + 2F-85 behind the safety envelope (a new simulation per trial)."""

    planning_time_s: float | None = None
    name: str = "sim"

    def execute(self, lab, target, vertices, faces, T_object_grasp, *, slot: str, seed: int,
                on_stage: Callable[[object], None] | None = None) -> ExecutionOutcome:
        from pipeline.robot.simulated_trial import simulate_handover

        sim = simulate_handover(lab, target, vertices, faces, T_object_grasp, slot=slot, seed=seed,
                                planning_time_s=self.planning_time_s, on_event=on_stage)
        return ExecutionOutcome(sim.execution, sim)

    def close(self) -> None:
        pass


@dataclass
class UR5eExecutor:
    """The real UR5e over ur-rtde with the Robotiq URCap socket, connected once per session."""

    robot: object
    planning_time_s: float | None = None
    name: str = "ur5e"

    def execute(self, lab, target, vertices, faces, T_object_grasp, *, slot: str, seed: int,
                on_stage: Callable[[object], None] | None = None) -> ExecutionOutcome:
        from pipeline.robot.simulated_trial import execute_on_robot

        e = execute_on_robot(lab, self.robot, target, vertices, faces, T_object_grasp, slot, seed,
                             self.planning_time_s, on_event=on_stage)
        return ExecutionOutcome(e, None)

    def close(self) -> None:
        self.robot.close()


def make_executor(kind: RobotKind, lab, *, planning_time_s: float | None = None, lab_source: str = "lab.yaml"):
    """The robot backend: `sim` (SimUR5e) or `ur5e` (connects now; HardwareError when it cannot,
    ProtocolError when the lab names no controller)."""
    if kind == "sim":
        return SimExecutor(planning_time_s)
    if kind == "ur5e":
        from pipeline.robot.robotiq import Robotiq2F85
        from pipeline.robot.rtde import URRTDERobot
        from protocols.loading import ProtocolError

        if not lab.robot.host:
            raise ProtocolError(f"{lab_source}: robot.host: not set; give the UR controller's address to use the UR5e")
        g = lab.gripper
        gripper = Robotiq2F85(g.host or lab.robot.host, g.port, g.timeout_s, g.motion_timeout_s, g.max_opening_m)
        return UR5eExecutor(URRTDERobot(lab, gripper=gripper).connect(), planning_time_s)
    raise InputError(f"robot: unknown backend {kind!r}; expected sim or ur5e")


def object_intent(spec, side: Side = "right", human_region: str | None = None) -> Intent:
    """An intent for a named object without a request (what `handover deliver --object` runs)."""
    from pipeline.intent.records import fill_template

    region = human_region or spec.human_part
    robot = spec.robot_part_for(region)
    return Intent(utterance="", object=spec.id, human_region=region, robot_region=robot, hand=side,
                  template=fill_template(spec.name, robot, region), confidence=1.0, alternatives=(),
                  ambiguous=False, candidates=(spec.id,), scene=(spec.id,), backend="given")


def deliver_object(lab, catalogue, object_id: str, keypoints, condition: str = "FS", *, seed: int = 0,
                   slot: str = "centre", executor=None, delivery_options=None):
    """One handover of a named object to a receiver whose keypoints are known (no request):
    what `handover deliver` and the robot benchmarks run. Returns (TrialResult, the chain)."""
    from pipeline.delivery import DeliveryOptions
    from pipeline.handover import Handover, TrialSpec
    from pipeline.hand.prior import default_hand_prior
    from pipeline.records import Constraints

    chain = Handover(lab, None, GivenKeypoints(keypoints), executor or SimExecutor(), catalogue,
                     delivery_options=delivery_options or DeliveryOptions())
    constraints = Constraints.for_condition(condition)
    spec = TrialSpec((object_id,), (slot,), condition, constraints, seed=seed, default_hand=keypoints.side,
                     hand_prior=default_hand_prior(constraints.region_awareness))
    return chain.run(spec, intent=object_intent(catalogue[object_id], side=keypoints.side)), chain


__all__ = [
    "IntentStage", "LLMSettings", "SimExecutor", "UR5eExecutor", "SimulatedReceiverSource", "FixedReceiverSource",
    "make_grounder", "make_speech", "make_intent_stage", "make_receiver", "make_executor", "object_intent",
    "GivenKeypoints", "deliver_object",
]
