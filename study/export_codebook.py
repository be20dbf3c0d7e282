"""Codebooks of the exported tables and the Psych-DS `dataset_description.json`.

Each table gets a sidecar (`trials.json` beside `trials.csv`, keys in the style of BIDS
sidecars: `Description`, `DataType`, `Units`, `Levels`, `MinValue`/`MaxValue`) for
every column it has; the items' codebook also lists every item of every questionnaire
with its text, scale, anchors, keying and subscale, built from the frozen definitions,
and the scores' codebook which items make each measure. `dataset_description.json`
follows Psych-DS (schema.org `Dataset`, `variableMeasured` as `PropertyValue`s).
"""
from __future__ import annotations

from typing import Any

import pandas as pd

CODEBOOK_SCHEMA = "handover.codebook.v1"

FAILURE_STAGES = {
    "intent": "the request named no object on the table, or the intent stage failed",
    "perception": "the receiver's hand keypoints were missing or implausible",
    "grasp": "no grasp satisfied the condition's constraints",
    "plan": "no chosen grasp was reachable, or a motion could not be planned",
    "pick": "the robot failed to pick the object",
    "transfer": "the robot failed to carry the object to the delivery pose",
    "hold": "the object was not held when it reached the receiver",
    "release": "the release to the receiver failed",
    "retreat": "the robot failed to move back after the release",
}
FAILURE_KINDS = {
    "input": "the participant's input or the scene (a request, a hand the robot cannot serve)",
    "hardware": "the robot, gripper or camera",
    "planning": "grasp selection, reachability or motion planning",
    "model": "a speech or language model",
    "configuration": "the lab or protocol files",
    "bug": "a defect of the software",
}
TRIAL_STATUS_LEVELS = {
    "completed": "the trial's final attempt, confirmed done by the experimenter",
    "failed": "the trial's final attempt, marked failed by the experimenter",
    "interrupted": "cut short by a crash (started, never finished) and run again",
    "repeated": "finished, but the experimenter repeated the trial",
}
PARTICIPANT_STATUS_LEVELS = {
    "completed": "the session finished",
    "withdrawn": "the participant withdrew; the data recorded until then is kept",
    "in_progress": "the session has not finished (it may be resumed)",
}
MISSING_REASON_LEVELS = {
    "not_asked": "the item was not presented (not in the questionnaire's item order, or the questionnaire was not given)",
    "skipped": "the item was presented and left unanswered",
    "does_not_fit": "the participant chose the questionnaire's 'does not fit' option (scored as missing)",
    "withdrawn": "the participant withdrew before answering",
    "pending": "the session is in progress and has not reached the item yet",
}
TEXT_NOTE = ("Text cells that would start with =, +, -, @, a tab or a carriage return are written with a leading "
             "apostrophe (') so that a spreadsheet shows them as text instead of running them as a formula.")


def _col(description: str, data_type: str, *, units: str | None = None, levels: dict[str, str] | None = None,
         min_value: float | None = None, max_value: float | None = None) -> dict[str, Any]:
    entry: dict[str, Any] = {"Description": description, "DataType": data_type}
    if units is not None:
        entry["Units"] = units
    if levels is not None:
        entry["Levels"] = levels
    if min_value is not None:
        entry["MinValue"] = _number(min_value)
    if max_value is not None:
        entry["MaxValue"] = _number(max_value)
    return entry


def _number(x: float) -> float | int:
    return int(x) if float(x).is_integer() else float(x)


def _conditions(loaded: Any) -> dict[str, str]:
    return {c.name: c.label or c.name for c in loaded.protocol.conditions}


def _objects(loaded: Any) -> dict[str, str]:
    return {o: loaded.catalogue[o].name for o in loaded.object_ids}


def participant_columns(loaded: Any) -> dict[str, dict[str, Any]]:
    cols = {
        "participant": _col("Pseudonymous participant ID (P01..P9999); the log is sub-<ID>/events.jsonl", "string"),
        "status": _col("Where the participant's session stands", "string", levels=PARTICIPANT_STATUS_LEVELS),
        "consent": _col("Whether the consent form was agreed to (blank: not yet answered)", "boolean"),
        "simulated": _col("Whether a simulated participant took part (simulation runs, not people)", "boolean"),
        "sessions": _col("Number of times the session runner started or resumed for this participant", "integer",
                         min_value=0),
        "condition_order": _col("The participant's conditions by block, from the design, separated by ';'", "string"),
        "blocks_finished": _col("Blocks whose questionnaires were done (block_finished events)", "integer",
                                min_value=0),
        "trials_done": _col("Trials of the design with a final outcome (completed or failed)", "integer", min_value=0),
        "trials_failed": _col("Trials whose final outcome the experimenter marked failed", "integer", min_value=0),
        "attempts": _col("Attempts started, repeats and interrupted runs included", "integer", min_value=0),
        "interrupted": _col("Attempts cut short by a crash and run again", "integer", min_value=0),
        "repeated": _col("Attempts the experimenter had repeated", "integer", min_value=0),
        "withdrawal_reason": _col("The reason recorded with the withdrawal (blank: did not withdraw)", "string"),
        "withdrawal_at": _col("The step of the session at which the participant withdrew", "string"),
        "duration_s": _col("Time from the log's first event to its last (pauses and resumptions included)",
                           "number", units="s", min_value=0),
    }
    for f in loaded.protocol.demographics:
        kind = {"integer": "integer", "choice": "string", "text": "string"}[f.type]
        levels = {c: c for c in f.choices} if f.type == "choice" else None
        cols[f.id] = _col(f"Demographics: {f.label} (from demographics/sub-<ID>.json; blank: not answered)", kind,
                          levels=levels, min_value=f.min, max_value=f.max)
    return cols


def trial_columns(loaded: Any) -> dict[str, dict[str, Any]]:
    conditions, objects = _conditions(loaded), _objects(loaded)
    return {
        "participant": _col("Pseudonymous participant ID", "string"),
        "block": _col("Block of the session (1-based); one condition per block", "integer", min_value=1),
        "condition": _col("Grasp-selection condition of the block", "string", levels=conditions),
        "trial": _col("Trial within the block (1-based), as in design.csv", "integer", min_value=1),
        "target": _col("Object the design asked the participant to request", "string", levels=objects),
        "attempt": _col("Attempt of the trial (1-based); a trial is run again after an interruption or a repeat",
                        "integer", min_value=1),
        "status": _col("What became of this attempt; each trial that was run has exactly one completed or failed row",
                       "string", levels=TRIAL_STATUS_LEVELS),
        "rerun": _col("Whether this attempt re-ran a trial whose earlier attempt was interrupted", "boolean"),
        "request_text": _col("The request as typed or recognised", "string"),
        "intent_object": _col("Object the intent stage settled on (after any clarification; blank: none)", "string",
                              levels=objects),
        "intent_correct": _col("Experimenter's judgement: the right object and grasp region were inferred "
                               "(blank: no outcome was recorded)", "boolean"),
        "clarified": _col("Whether a clarifying question was asked", "boolean"),
        "clarifications": _col("Number of clarifying questions asked and answered", "integer", min_value=0),
        "success": _col("Experimenter's judgement: the handover succeeded (blank: no outcome was recorded)", "boolean"),
        "pipeline_success": _col("The pipeline's own verdict on the handover (blank: no result was recorded)",
                                 "boolean"),
        "first_failure": _col("Stage of the pipeline's first failure (blank: none, or no result)", "string",
                              levels=FAILURE_STAGES),
        "failure_kind": _col("Whose failure the first failure was", "string", levels=FAILURE_KINDS),
        "outcome_reason": _col("The experimenter's reason for a failed or repeated outcome", "string"),
        "confirmed_by": _col("Who confirmed the outcome", "string",
                             levels={"experimenter": "the experimenter", "simulated": "a simulation run"}),
        "reasoning_s": _col("Computer time from the request to the chosen grasp and delivery target "
                            "(understanding, perception, selection)", "number", units="s", min_value=0),
        "execution_s": _col("Robot time from the first motion to the end of the retreat (blank: nothing executed)",
                            "number", units="s", min_value=0),
        "min_clearance_m": _col("Smallest gripper-to-hand distance over the motion up to the release", "number",
                                units="m"),
        "usage_region_covered": _col("Whether the chosen grasp's approach point or fingers lie on the part the "
                                     "receiver holds (what region awareness avoids)", "boolean"),
        "grasp_id": _col("Id of the chosen grasp candidate (re-runs offline from the logged record)", "string"),
        "hand": _col("The receiver's hand the object was delivered to", "string",
                     levels={"left": "left hand", "right": "right hand"}),
        "seed": _col("Seed of the attempt (random policies, simulated receiver)", "integer"),
        **_check_columns(),
    }


CHECK_LEVELS = {
    "stability": "the object between the pads is wider than the gripper opens, or nothing is between them",
    "plan": "no full-pose IK and collision-checked joint path reached the grasp and the delivery",
    "reach": "the delivered object misses the sphere of radius 0.10 m centred 0.12 m along the palm normal",
    "affordance": "the closed fingers hold part of the usage region (the part the receiver uses)",
    "safe": "the arm or the gripper touches the receiver's hand or forearm along the executed path",
}


def _check_columns() -> dict[str, dict[str, Any]]:
    """The objective checks of a trial (docs/objective.md); blank when no grasp was chosen."""
    cols = {f"check_{c}": _col(f"Objective check '{c}' passed (false: {why}; blank: does not apply)", "boolean")
            for c, why in CHECK_LEVELS.items()}
    cols["check_first_failure"] = _col("First failed objective check in the order stability, plan, reach, "
                                       "affordance, safe (blank: none failed)", "string", levels=CHECK_LEVELS)
    cols["check_success"] = _col("Every objective check that applies passed (stability, plan, reach and safe "
                                 "evaluated)", "boolean")
    cols["width_m"] = _col("Object extent between the pads along the closing axis (blank: wider than the "
                           "gripper opens)", "number", units="m", min_value=0)
    cols["min_gripper_hand_clearance_m"] = _col("Smallest gripper-to-hand distance along the whole executed path "
                                                "(retreat included; 0: contact)", "number", units="m", min_value=0)
    cols["min_arm_hand_clearance_m"] = _col("Smallest arm-link-to-hand distance along the whole executed path "
                                            "(0: contact)", "number", units="m", min_value=0)
    cols["finger_usage_share"] = _col("Share of the object surface the closed fingers enclose that lies on the "
                                      "usage region", "number", min_value=0, max_value=1)
    cols["reach_gap_m"] = _col("Distance from the reach sphere to the delivered object (0: they meet)", "number",
                               units="m", min_value=0)
    cols["plan_s"] = _col("Computer time to choose the grasp and plan the motion (reasoning, IK, planning)",
                          "number", units="s", min_value=0)
    cols["exec_s"] = _col("Robot time of the execution", "number", units="s", min_value=0)
    return cols


def item_columns(loaded: Any) -> dict[str, dict[str, Any]]:
    questionnaires = list(loaded.questionnaires)
    return {
        "participant": _col("Pseudonymous participant ID", "string"),
        "condition": _col("Condition of the block the questionnaire followed", "string", levels=_conditions(loaded)),
        "block": _col("Block the questionnaire followed (1-based)", "integer", min_value=1),
        "questionnaire": _col("Questionnaire the item belongs to", "string",
                              levels={q.name: q.label for q in questionnaires}),
        "item": _col("Item id; its text, scale, anchors, keying and subscale are under 'Items'", "string",
                     levels={i.id: i.text for q in questionnaires for i in q.items}),
        "position": _col("Position of the item in the order it was presented (1-based; blank: not presented)",
                         "integer", min_value=1),
        "response": _col("The answer on the questionnaire's scale, as given (not reverse-keyed); blank: no answer, "
                         "see missing_reason", "integer"),
        "missing_reason": _col("Why response is blank (blank: answered)", "string", levels=MISSING_REASON_LEVELS),
    }


def score_columns(loaded: Any) -> dict[str, dict[str, Any]]:
    plan = loaded.plan
    return {
        "participant": _col("Pseudonymous participant ID", "string"),
        "condition": _col("Condition the questionnaires followed", "string",
                          levels={c: _conditions(loaded).get(c, c) for c in plan.conditions}),
        "measure": _col("Measure (subscale) of the analysis plan; its items are under 'Measures'", "string",
                        levels={m: spec.label for m, spec in plan.measures.items()}),
        "score": _col("Mean of the measure's available items after reverse keying (min + max - response); "
                      "'does not fit' and unanswered items are missing; blank when no item is left",
                      "number", min_value=plan.scale.min, max_value=plan.scale.max),
    }


def items_section(questionnaires: list[Any]) -> dict[str, dict[str, Any]]:
    """Every item of every questionnaire: text, scale, anchors, keying, subscale."""
    out: dict[str, dict[str, Any]] = {}
    for q in questionnaires:
        for i in q.items:
            out[i.id] = {
                "Questionnaire": q.name,
                "Text": i.text,
                "Subscale": i.measure,
                "Reverse": bool(i.reverse),
                "Min": _number(q.scale.min),
                "Max": _number(q.scale.max),
                "Anchors": {str(k): v for k, v in sorted(q.anchors.items())},
                "DoesNotFit": q.does_not_fit.label if q.does_not_fit is not None else None,
            }
    return out


def questionnaires_section(questionnaires: list[Any]) -> dict[str, dict[str, Any]]:
    return {q.name: {"Label": q.label, "Citation": q.citation.strip(), "Instructions": q.instructions,
                     "Min": _number(q.scale.min), "Max": _number(q.scale.max),
                     "Anchors": {str(k): v for k, v in sorted(q.anchors.items())},
                     "DoesNotFit": q.does_not_fit.label if q.does_not_fit is not None else None,
                     "Items": [i.id for i in q.items]} for q in questionnaires}


def measures_section(loaded: Any) -> dict[str, dict[str, Any]]:
    items = [i for q in loaded.questionnaires for i in q.items]
    return {m: {"Label": spec.label, "Instrument": spec.instrument,
                "Items": [i.id for i in items if i.measure == m],
                "ReverseKeyed": [i.id for i in items if i.measure == m and i.reverse]}
            for m, spec in loaded.plan.measures.items()}


ROWS = {
    "participants": "one row per participant with a log",
    "trials": "one row per attempt of a trial; exactly one completed or failed row per trial that was run",
    "items": "one row per participant x block x questionnaire item (answered or not, with the reason)",
    "scores": "one row per participant x condition x measure of the analysis plan",
}


def build_codebooks(tables: dict[str, pd.DataFrame], loaded: Any) -> dict[str, dict[str, Any]]:
    """One codebook per table, describing exactly the table's columns, in order."""
    makers = {"participants": participant_columns, "trials": trial_columns, "items": item_columns,
              "scores": score_columns}
    books = {}
    for name, table in tables.items():
        described = makers[name](loaded)
        missing = [c for c in table.columns if c not in described]
        if missing:  # a column without a description is a defect of this module, not of the data
            raise AssertionError(f"{name}.csv: no codebook entry for column(s) {', '.join(missing)}")
        book: dict[str, Any] = {
            "schema": CODEBOOK_SCHEMA, "table": f"{name}.csv", "rows": ROWS[name],
            "missing": "an empty cell", "text_cells": TEXT_NOTE,
            "columns": {c: described[c] for c in table.columns},
        }
        if name == "items":
            book["Items"] = items_section(list(loaded.questionnaires))
            book["Questionnaires"] = questionnaires_section(list(loaded.questionnaires))
        if name == "scores":
            book["Measures"] = measures_section(loaded)
        books[name] = book
    return books


def dataset_description(tables: dict[str, pd.DataFrame], codebooks: dict[str, dict[str, Any]], loaded: Any,
                        provenance: dict[str, Any]) -> dict[str, Any]:
    """Psych-DS metadata: every column of every table once in `variableMeasured`."""
    variables: dict[str, dict[str, Any]] = {}
    for name in tables:
        for col, entry in codebooks[name]["columns"].items():
            if col in variables:  # a column shared by tables (participant, condition) means the same in each
                continue
            pv: dict[str, Any] = {"@type": "PropertyValue", "name": col, "description": entry["Description"]}
            if "Units" in entry:
                pv["unitText"] = entry["Units"]
            if "MinValue" in entry:
                pv["minValue"] = entry["MinValue"]
            if "MaxValue" in entry:
                pv["maxValue"] = entry["MaxValue"]
            if "Levels" in entry:
                pv["valueReference"] = [{"@type": "PropertyValue", "value": k, "name": v}
                                        for k, v in entry["Levels"].items()]
            variables[col] = pv
    p = loaded.protocol
    return {
        "@context": "https://schema.org/",
        "@type": "Dataset",
        "name": p.title or p.name,
        "description": (f"Tidy tables exported from the event logs of the study {provenance['study']!r} "
                        f"(protocol SHA-256 {provenance['protocol_sha256']}): participants, trials, "
                        "questionnaire items and scores. Each table's codebook is the JSON file beside it."),
        "identifier": f"sha256:{provenance['protocol_sha256']}",
        "keywords": ["robot-to-human handover", "user study", "trust", "MDMT"],
        "variableMeasured": list(variables.values()),
    }
