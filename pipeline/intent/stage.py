"""The intent stage as one call: audio (or typed text) and a scene in, `Intent` out.

This is what the session runner and `pipeline/handover.py` use; the command line
calls the same functions. The end-pointed audio is returned so the caller can keep it
with the trial.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Sequence

from pipeline.intent.asr import ASR
from pipeline.intent.endpoint import trim
from pipeline.intent.grounding import Grounder
from pipeline.intent.records import Intent, Side, Transcript, Utterance


def intent_from_text(text: str, scene: Sequence[str], grounder: Grounder, *, default_hand: Side = "right",
                     backend: str = "typed") -> Intent:
    """Ground what the experimenter typed; the transcript records it as `typed`."""
    it = grounder.ground(text, scene, default_hand=default_hand)
    return replace(it, transcript=Transcript(text=text, backend=backend, search=backend))


def intent_from_speech(utterance: Utterance, scene: Sequence[str], asr: ASR, grounder: Grounder, *,
                       default_hand: Side = "right", endpoint: bool = True) -> tuple[Intent, Utterance]:
    """Recognise (after end-pointing, unless the audio already was) and ground one request.

    An utterance in which nothing was recognised gives an intent with no object and
    `reason` saying so, so the runner asks the participant to repeat.
    """
    heard = trim(utterance) if endpoint else utterance
    tr = asr.transcribe(heard, scene=tuple(scene))
    if not tr.text.strip():
        it = Intent(
            utterance="", object=None, human_region=None, robot_region=None, hand=default_hand, template="",
            confidence=0.0, alternatives=(), ambiguous=False, candidates=(), scene=tuple(scene),
            reason="nothing was recognised in the audio", backend=getattr(grounder, "name", "grounder"),
            transcript=tr,
        )
        return it, heard
    it = grounder.ground(tr.text, scene, default_hand=default_hand)
    return replace(it, transcript=tr), heard
