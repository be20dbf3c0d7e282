"""The study protocol (`protocols/study.yaml`): conditions, trials, scenes, ordering,
questionnaires, consent, demographics, analysis plan and default backends.

Validated with pydantic; every error names the file and the field. The files a
protocol refers to (the lab, the questionnaires, the analysis plan) are resolved
relative to the protocol file, so that a study folder can hold frozen copies of all of
them beside its own `study.yaml` (see `study.folder`).
"""
from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveInt, field_validator, model_validator

from pipeline.records import Constraints
from protocols import protocol_path
from protocols.loading import ProtocolError, load_yaml_model

STUDY_SCHEMA = "handover.study.v1"
DEFAULT_STUDY_PROTOCOL = protocol_path("study.yaml")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ConditionSpec(_Strict):
    """One condition: the grasp criteria it switches on and the ablation policy."""

    name: str = Field(pattern=r"^[A-Za-z0-9_]{1,16}$")
    label: str = ""
    region_awareness: bool
    collision_avoidance: bool
    reachability: bool = True
    policy: Literal["quality", "random", "first"] = "quality"
    # the part the receiving hand is predicted on: the intent's region, or (no usage
    # information at all) a seeded part of the object; see pipeline/hand/prior.py.
    # Unset: `intent` with usage-region awareness, `object` without.
    hand_prior: Literal["intent", "object"] | None = None

    @property
    def receiving_hand_prior(self) -> str:
        from pipeline.hand.prior import default_hand_prior

        return self.hand_prior or default_hand_prior(self.region_awareness)

    @property
    def constraints(self) -> Constraints:
        return Constraints(self.region_awareness, self.collision_avoidance, self.reachability)


class QuestionnairePlan(_Strict):
    after_each_block: list[str] = Field(min_length=1)
    item_order: Literal["shuffled", "fixed"] = "shuffled"


class Consent(_Strict):
    text: str = Field(min_length=1)
    statements: list[str] = Field(default_factory=list)


class DemographicField(_Strict):
    id: str = Field(pattern=r"^[a-z][a-z0-9_]{0,39}$")
    label: str
    type: Literal["integer", "choice", "text"]
    min: int | None = None
    max: int | None = None
    choices: list[str] = Field(default_factory=list)
    required: bool = True

    @model_validator(mode="after")
    def _typed(self) -> "DemographicField":
        if self.type == "choice" and len(self.choices) < 2:
            raise ValueError(f"{self.id}: a choice field needs at least two choices")
        if self.type != "choice" and self.choices:
            raise ValueError(f"{self.id}: choices are only for type 'choice'")
        if self.type == "integer" and self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"{self.id}: min {self.min} is above max {self.max}")
        return self


class AnalysisRef(_Strict):
    plan: str = "plans/paper.yaml"


class Backends(_Strict):
    robot: Literal["sim", "ur5e"] = "sim"
    speech: Literal["typed", "pocketsphinx", "whisper"] = "typed"
    receiver: Literal["simulated", "camera", "replay"] = "simulated"
    grounder: Literal["embedded", "llm"] = "embedded"


class StudyProtocol(_Strict):
    """The whole protocol of one study; `source` is the file it was read from."""

    schema_: Literal["handover.study.v1"] = Field(STUDY_SCHEMA, alias="schema")
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    title: str = ""
    conditions: list[ConditionSpec] = Field(min_length=2)
    trials_per_condition: PositiveInt
    objects: Literal["all"] | list[str] = "all"
    objects_per_scene: PositiveInt = 3
    slots: list[str] = Field(min_length=1)
    lab: str = "lab.yaml"
    ordering: Literal["williams", "random"] = "williams"
    confusable_pairs: list[tuple[str, str]] = Field(default_factory=list)
    confusable_share: float = Field(0.5, ge=0.0, le=1.0)
    questionnaires: QuestionnairePlan
    consent: Consent
    demographics: list[DemographicField] = Field(default_factory=list)
    analysis: AnalysisRef = AnalysisRef()
    backends: Backends = Backends()

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    @field_validator("conditions")
    @classmethod
    def _unique_conditions(cls, v: list[ConditionSpec]) -> list[ConditionSpec]:
        names = [c.name for c in v]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"condition names repeat: {', '.join(dup)}")
        return v

    @field_validator("slots")
    @classmethod
    def _unique_slots(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError("slot names repeat")
        return v

    @model_validator(mode="after")
    def _scene_fits(self) -> "StudyProtocol":
        if self.objects_per_scene > len(self.slots):
            raise ValueError(
                f"objects_per_scene: {self.objects_per_scene} objects need as many slots; {len(self.slots)} given"
            )
        ids = [d.id for d in self.demographics]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"demographics: field ids repeat: {', '.join(dup)}")
        return self

    @property
    def condition_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.conditions)

    def condition(self, name: str) -> ConditionSpec:
        for c in self.conditions:
            if c.name == name:
                return c
        raise KeyError(f"unknown condition {name!r}; the protocol has {', '.join(self.condition_names)}")


class LoadedProtocol:
    """A validated protocol with the files it refers to resolved and checked.

    Everything the design and the sessions need: the protocol itself, the lab, the
    object ids, the questionnaires in administration order and the analysis plan.
    """

    def __init__(self, protocol: StudyProtocol, source: Path, *, frozen: bool = False):
        self.protocol = protocol
        self.source = Path(source)
        self.frozen = frozen  # a study folder's copy: referenced files by their fixed names beside it

    # the referenced files, resolved relative to the protocol's own folder
    @property
    def lab_path(self) -> Path:
        if self.frozen:
            return self.source.parent / "lab.yaml"
        return _relative(self.source, self.protocol.lab)

    def questionnaire_path(self, name: str) -> Path:
        p = Path(name)
        if self.frozen:
            return self.source.parent / "questionnaires" / f"{p.stem}.yaml"
        if p.suffix in (".yaml", ".yml"):
            return _relative(self.source, name)
        local = self.source.parent / "questionnaires" / f"{name}.yaml"
        return local if local.exists() else protocol_path("questionnaires", f"{name}.yaml")

    @property
    def plan_path(self) -> Path:
        if self.frozen:
            return self.source.parent / "plan.yaml"
        local = self.source.parent / self.protocol.analysis.plan
        if local.exists():
            return local
        p = Path(self.protocol.analysis.plan)
        return p if p.is_absolute() else protocol_path(*p.parts)

    @cached_property
    def lab(self):
        from pipeline.lab import load_lab

        return load_lab(self.lab_path)

    @cached_property
    def catalogue(self):
        from pipeline.objects import load_catalogue

        return load_catalogue()

    @cached_property
    def object_ids(self) -> tuple[str, ...]:
        ids = tuple(self.catalogue.ids)
        return ids if self.protocol.objects == "all" else tuple(self.protocol.objects)

    @cached_property
    def questionnaires(self):
        from analysis.scoring import load_questionnaires

        return load_questionnaires([self.questionnaire_path(n) for n in self.protocol.questionnaires.after_each_block])

    @cached_property
    def plan(self):
        from analysis.plan import load_plan

        return load_plan(self.plan_path)

    def design_spec(self):
        """What the design generator must satisfy (`study.design.DesignSpec`)."""
        from study.design import DesignSpec

        p = self.protocol
        return DesignSpec(
            conditions=p.condition_names, trials_per_condition=p.trials_per_condition, objects=self.object_ids,
            objects_per_scene=p.objects_per_scene, slots=tuple(p.slots), ordering=p.ordering,
            confusable_pairs=tuple(tuple(x) for x in p.confusable_pairs), confusable_share=p.confusable_share,
        )

    def referenced_files(self) -> dict[str, Path]:
        """The files a study folder freezes beside its protocol, by their name there."""
        files = {"lab.yaml": self.lab_path, "plan.yaml": self.plan_path}
        for n in self.protocol.questionnaires.after_each_block:
            files[f"questionnaires/{Path(n).stem}.yaml"] = self.questionnaire_path(n)
        return files

    def check(self) -> "LoadedProtocol":
        """Load every referenced file and check the protocol against them; ProtocolError names the field."""
        src = self.source
        p = self.protocol
        lab = self.lab
        lab_slots = [s.name for s in lab.object_slots]
        for i, s in enumerate(p.slots):
            if s not in lab_slots:
                raise ProtocolError(f"{src}: slots.{i}: {s!r} is not a slot of {self.lab_path} ({', '.join(lab_slots)})")
        known = set(self.catalogue.ids)
        if p.objects != "all":
            for i, o in enumerate(p.objects):
                if o not in known:
                    raise ProtocolError(f"{src}: objects.{i}: unknown object {o!r}")
            if len(set(p.objects)) != len(p.objects):
                raise ProtocolError(f"{src}: objects: object ids repeat")
        if p.objects_per_scene > len(self.object_ids):
            raise ProtocolError(f"{src}: objects_per_scene: larger than the {len(self.object_ids)} objects")
        for i, pair in enumerate(p.confusable_pairs):
            for j, o in enumerate(pair):
                if o not in self.object_ids:
                    raise ProtocolError(f"{src}: confusable_pairs.{i}.{j}: {o!r} is not one of the study's objects")
        for i, n in enumerate(p.questionnaires.after_each_block):
            if not self.questionnaire_path(n).exists():
                raise ProtocolError(f"{src}: questionnaires.after_each_block.{i}: no questionnaire {n!r} "
                                    f"({self.questionnaire_path(n)} not found)")
        self.questionnaires  # noqa: B018  (validates them)
        plan = self.plan
        missing = sorted(set(plan.conditions) - set(p.condition_names))
        if missing:
            raise ProtocolError(f"{src}: analysis.plan: the plan {self.plan_path} names conditions the protocol "
                                f"does not have: {', '.join(missing)}")
        measured = {m for q in self.questionnaires for m in q.measures}
        unmeasured = sorted(set(plan.measures) - measured)
        if unmeasured:
            raise ProtocolError(f"{src}: questionnaires: no item measures {', '.join(unmeasured)}, "
                                f"which the analysis plan {self.plan_path} analyses")
        return self


def _relative(source: Path, ref: str) -> Path:
    p = Path(ref)
    return p if p.is_absolute() else (source.parent / p)


def load_study_protocol(path: str | Path | None = None, *, frozen: bool = False) -> LoadedProtocol:
    """Read, validate and check a study protocol (default: the shipped `protocols/study.yaml`).

    `frozen`: the copy inside a study folder, whose lab, plan and questionnaires are the
    copies beside it (`lab.yaml`, `plan.yaml`, `questionnaires/NAME.yaml`).
    """
    path = Path(path or DEFAULT_STUDY_PROTOCOL)
    return LoadedProtocol(load_yaml_model(path, StudyProtocol), path, frozen=frozen).check()
