"""A small study folder for the tablet-page tests (the terminal tests' protocol: two blocks,
two questionnaires of two items each, one with a does-not-fit option)."""
from __future__ import annotations

from pathlib import Path

from test_session_terminal import PLAN_YAML, SAFETY_YAML, STUDY_YAML, TRUST_YAML

from study.design import make_design
from study.design_io import write_design
from study.folder import init_study

TEXT_FIELD = "  - {id: notes, label: Anything else, type: text, required: false}\n"


def make_study(tmp_path: Path, *, shuffled: bool = False):
    """The folder (`study.folder.StudyFolder`) of a 4-participant design; `shuffled`: item order shuffled."""
    proto = tmp_path / "proto"
    (proto / "questionnaires").mkdir(parents=True)
    text = STUDY_YAML.replace("item_order: fixed", "item_order: shuffled") if shuffled else STUDY_YAML
    (proto / "study.yaml").write_text(text)
    (proto / "plan.yaml").write_text(PLAN_YAML)
    (proto / "questionnaires" / "trust_mini.yaml").write_text(TRUST_YAML)
    (proto / "questionnaires" / "safety_mini.yaml").write_text(SAFETY_YAML)
    folder = init_study(tmp_path / "study", proto / "study.yaml")
    write_design(folder.root, make_design(folder.loaded.design_spec(), 4, seed=3), folder.protocol_sha256, "test")
    return folder
