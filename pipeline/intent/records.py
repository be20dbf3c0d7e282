"""Records of the intent stage: what was heard, what is on the table, what is wanted.

Plain frozen dataclasses; `pipeline.jsonable.to_jsonable` turns each into JSON. The
`Intent` keys are the contract with the grasp stage and the session runner: `object`,
`human_region`, `robot_region`, `hand`, `template`, `confidence`, `alternatives`,
`ambiguous`, `candidates`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Side = Literal["left", "right"]

TEMPLATE = "the robot grasps the {object} {robot_region}, the human grasps the {human_region}"


def fill_template(display_name: str, robot_region: str, human_region: str) -> str:
    """The paper's fixed template (Sec. III-A.1), e.g. 'the robot grasps the drill head, ...'."""
    return TEMPLATE.format(object=display_name, robot_region=robot_region, human_region=human_region)


@dataclass(frozen=True)
class Utterance:
    """Audio of one spoken request, kept with the trial (16 kHz mono float32 in [-1, 1])."""

    samples: np.ndarray
    sample_rate: int
    source: str  # "file:<path>", "microphone:<device>" or "synthetic"
    started_s: float = 0.0  # speech onset inside the recording (end-pointer), seconds
    ended_s: float = 0.0  # speech offset inside the recording, seconds

    @property
    def duration_s(self) -> float:
        return float(len(self.samples)) / float(self.sample_rate)


@dataclass(frozen=True)
class Transcript:
    """What an ASR backend (or the experimenter, `typed`) says was said."""

    text: str
    backend: str  # "typed", "pocketsphinx", "whisper"
    elapsed_ms: float = 0.0
    audio_s: float = 0.0  # length of the audio decoded (0 for typed)
    search: str = ""  # decoding constraint used (e.g. "jsgf", "lm", "generic")
    confidence: float | None = None  # backend's own posterior, where it has one


@dataclass(frozen=True)
class Scene:
    """The objects on the table (catalogue ids), and where that list came from."""

    objects: tuple[str, ...]
    source: str  # "design", "vision:<model>", "cli"
    rejected: tuple[str, ...] = ()  # labels a describer returned that are not catalogue objects


@dataclass(frozen=True)
class Alternative:
    """One ranked reading of the request: an object, the part the human holds, a score."""

    object: str
    human_region: str
    score: float
    use: str | None = None  # the catalogue use that matched, None when the object was named


@dataclass(frozen=True)
class Intent:
    """The structured intent of Sec. III-A.1, plus what is needed to ask instead of guess.

    `object` is None only when nothing on the table fits (`reason` says why). When
    `ambiguous` is true, `candidates` lists the objects the evidence does not separate
    and the session runner asks a clarifying question; `object` is then the best guess.
    """

    utterance: str
    object: str | None
    human_region: str | None
    robot_region: str | None
    hand: Side
    template: str
    confidence: float
    alternatives: tuple[Alternative, ...]
    ambiguous: bool
    candidates: tuple[str, ...]
    use: str | None = None
    hand_stated: bool = False  # the participant named the receiving hand
    excluded: tuple[str, ...] = ()  # objects the participant ruled out ("not the knife")
    scene: tuple[str, ...] = ()
    reason: str = ""  # why ambiguous / why no object; empty when clear
    backend: str = "embedded"
    elapsed_ms: float = 0.0
    transcript: Transcript | None = None
    extra: dict = field(default_factory=dict)
    decided_by: str = ""  # the decision rule that settled it (`pipeline.intent.rules`); '' for other backends
    trace: tuple[str, ...] = ()  # a short account of the evidence and the rules passed

    @property
    def needs_clarification(self) -> bool:
        """True when the runner must ask before grasping (ambiguous or nothing fits)."""
        return self.ambiguous or self.object is None
