"""The object catalogue: ids, names, synonyms, uses, parts and mesh recipes (pydantic).

One YAML file per object in `protocols/objects/` (or one file holding an `objects:`
list), plus optional `shared_uses:` files: uses that several objects customarily serve
("open this parcel": knife and scissors), written once with every object that serves
them, so that no object's phrasing of a shared use is closer than another's. Loading
appends each shared use to each of its objects. Intent grounding reads names, synonyms and use phrases; the grasp stage reads
parts and the mesh recipe. Validation refuses unknown parts, implausible sizes and
user meshes whose label count does not match their faces, naming file and field.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, field_validator, model_validator

from protocols import protocol_path
from protocols.loading import ProtocolError, read_yaml, validate_model

#: Shapes a recipe may compose; local +Z is the primitive's axis (see `axis`).
Shape = Literal["box", "cylinder", "tube", "capsule", "sphere", "ellipsoid", "cone", "torus"]
Vec3 = tuple[float, float, float]

#: Plausible dimensions of a hand-held study object, metres.
MIN_DIMENSION_M = 0.0005
MAX_DIMENSION_M = 0.5
MAX_OBJECT_EXTENT_M = 0.8

_REQUIRED: dict[str, tuple[str, ...]] = {
    "box": ("size",),
    "ellipsoid": ("size",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
    "cone": ("radius", "length"),
    "tube": ("radius", "inner_radius", "length"),
    "sphere": ("radius",),
    "torus": ("major_radius", "minor_radius"),
}
_DIMENSIONS = ("size", "radius", "inner_radius", "length", "major_radius", "minor_radius")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Primitive(_Strict):
    """One trimesh primitive of a recipe, labelled with the part it belongs to.

    `size` is the full box size or the ellipsoid's semi-axes; `length` runs along the
    primitive's axis (a capsule's includes its caps); `axis` turns local +Z onto the
    object's x, y or z axis, then `rpy_deg` (roll, pitch, yaw about the object's fixed
    axes) rotates it, then `at` moves its centre.
    """

    part: str
    shape: Shape
    size: Vec3 | None = None
    radius: float | None = None
    inner_radius: float | None = None
    length: float | None = None
    major_radius: float | None = None
    minor_radius: float | None = None
    at: Vec3 = (0.0, 0.0, 0.0)
    axis: Literal["x", "y", "z"] = "z"
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _check_dimensions(self) -> "Primitive":
        needed = _REQUIRED[self.shape]
        missing = [f for f in needed if getattr(self, f) is None]
        if missing:
            raise ValueError(f"shape {self.shape!r} needs {', '.join(missing)}")
        extra = [f for f in _DIMENSIONS if f not in needed and getattr(self, f) is not None]
        if extra:
            raise ValueError(f"shape {self.shape!r} does not take {', '.join(extra)}")
        for f in needed:
            values = getattr(self, f)
            for v in values if isinstance(values, tuple) else (values,):
                if not (MIN_DIMENSION_M <= v <= MAX_DIMENSION_M):
                    raise ValueError(
                        f"implausible size: {f}={v} m is outside "
                        f"[{MIN_DIMENSION_M}, {MAX_DIMENSION_M}] m"
                    )
        if self.shape == "tube" and self.inner_radius >= self.radius:
            raise ValueError("tube inner_radius must be smaller than radius")
        if self.shape == "capsule" and self.length <= 2 * self.radius:
            raise ValueError("capsule length (caps included) must exceed its diameter")
        if self.shape == "torus" and self.minor_radius >= self.major_radius:
            raise ValueError("torus minor_radius must be smaller than major_radius")
        if max(abs(c) for c in self.at) > MAX_DIMENSION_M:
            raise ValueError(f"implausible position: at={list(self.at)} is more than 0.5 m out")
        return self

    def bounding_radius(self) -> float:
        """Radius of a sphere about `at` that contains the primitive (for size checks)."""
        s = self.shape
        if s in ("box",):
            return 0.5 * math.dist((0, 0, 0), self.size)
        if s == "ellipsoid":
            return max(self.size)
        if s == "sphere":
            return self.radius
        if s == "torus":
            return self.major_radius + self.minor_radius
        return math.hypot(self.radius, 0.5 * self.length)


class MeshSpec(_Strict):
    """Either a procedural `recipe` or a user mesh `file` with per-face `labels`.

    `labels` is a text file with one part name per face (blank lines and `#` comments
    ignored) or a JSON list; relative paths are resolved against the YAML file.
    `scale` converts the file's units to metres (e.g. 0.001 for millimetres).
    """

    recipe: list[Primitive] | None = None
    file: str | None = None
    labels: str | None = None
    scale: float = Field(1.0, gt=0)

    @model_validator(mode="after")
    def _one_source(self) -> "MeshSpec":
        if (self.recipe is None) == (self.file is None):
            raise ValueError("give exactly one of 'recipe' or 'file'")
        if self.file is not None and self.labels is None:
            raise ValueError("a mesh 'file' needs a 'labels' file with one part per face")
        if self.recipe is not None and not self.recipe:
            raise ValueError("recipe is empty")
        return self


class UseSpec(_Strict):
    """A use the object serves: a verb, phrases that express it, and who holds what."""

    verb: str
    phrases: tuple[str, ...] = Field(min_length=1)
    #: situations that call for the use, said without naming it ("the onion for the soup
    #: is still whole"); matched like phrases, but not used as word cues or verbs
    situations: tuple[str, ...] = ()
    human_part: str
    robot_part: str | None = None
    shared_with: tuple[str, ...] = ()  # the other objects that serve it (from a shared use)


class SharedUseSpec(_Strict):
    """A use several objects customarily serve; `objects` maps each to the part the human
    holds for it (null: that object's default human part)."""

    verb: str
    phrases: tuple[str, ...] = Field(min_length=1)
    objects: dict[str, str | None] = Field(min_length=2)


class ObjectSpec(_Strict):
    """One catalogue object. `parts` is the ordered tuple of part names."""

    id: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    name: str
    synonyms: tuple[str, ...] = ()
    parts: tuple[str, ...] = Field(min_length=1)
    part_descriptions: dict[str, str] = Field(default_factory=dict)
    uses: tuple[UseSpec, ...] = ()
    default_human_part: str | None = None
    default_robot_part: str | None = None
    vessel: bool = False  # things are cooked, carried or drunk *in* it ("what you cook an omelette in")
    #: what the object is commonly made of and looks or feels like ("ceramic", "heavy",
    #: "round"), for descriptions such as "the ceramic one"; size is read from the mesh
    looks: tuple[str, ...] = ()
    mesh: MeshSpec

    _source: Path | None = PrivateAttr(default=None)

    @model_validator(mode="before")
    @classmethod
    def _split_parts(cls, data: Any) -> Any:
        """Accept parts as names or as `{name, description}` mappings."""
        if isinstance(data, dict) and isinstance(data.get("parts"), list):
            data = dict(data)
            names, descriptions = [], dict(data.get("part_descriptions") or {})
            for p in data["parts"]:
                if isinstance(p, dict) and "name" in p:
                    names.append(p["name"])
                    if p.get("description"):
                        descriptions[p["name"]] = p["description"]
                    unknown = set(p) - {"name", "description"}
                    if unknown:
                        raise ValueError(f"part {p['name']!r}: unknown keys {sorted(unknown)}")
                else:
                    names.append(p)
            data["parts"], data["part_descriptions"] = names, descriptions
        return data

    @field_validator("parts")
    @classmethod
    def _unique_parts(cls, parts: tuple[str, ...]) -> tuple[str, ...]:
        dupes = sorted({p for p in parts if parts.count(p) > 1})
        if dupes:
            raise ValueError(f"duplicate part names: {', '.join(dupes)}")
        return parts

    @field_validator("looks")
    @classmethod
    def _single_words(cls, looks: tuple[str, ...]) -> tuple[str, ...]:
        bad = [w for w in looks if not re.fullmatch(r"[a-z]+", w)]
        if bad:
            raise ValueError(f"looks: {', '.join(repr(w) for w in bad)} is not one lower-case word")
        return looks

    @model_validator(mode="after")
    def _known_parts(self) -> "ObjectSpec":
        known = set(self.parts)

        def check(value: str | None, where: str) -> None:
            if value is not None and value not in known:
                raise ValueError(
                    f"{where}: unknown part {value!r}; parts are {', '.join(self.parts)}"
                )

        check(self.default_human_part, "default_human_part")
        check(self.default_robot_part, "default_robot_part")
        for name in self.part_descriptions:
            check(name, "part_descriptions")
        for i, use in enumerate(self.uses):
            check(use.human_part, f"uses.{i}.human_part")
            check(use.robot_part, f"uses.{i}.robot_part")
        if self.mesh.recipe is not None:
            for i, prim in enumerate(self.mesh.recipe):
                check(prim.part, f"mesh.recipe.{i}.part")
            extent = max(math.dist((0, 0, 0), p.at) + p.bounding_radius() for p in self.mesh.recipe)
            if 2 * extent > MAX_OBJECT_EXTENT_M:
                raise ValueError(
                    f"mesh.recipe: implausible size: the object spans up to {2 * extent:.2f} m "
                    f"(limit {MAX_OBJECT_EXTENT_M} m)"
                )
            unused = [p for p in self.parts if p not in {q.part for q in self.mesh.recipe}]
            if unused:
                raise ValueError(f"mesh.recipe: no primitive for part(s) {', '.join(unused)}")
        return self

    # --- defaults used by intent grounding and grasp selection -------------------
    @property
    def human_part(self) -> str:
        """The part the human holds by default (the first part unless overridden)."""
        return self.default_human_part or self.parts[0]

    @property
    def robot_part(self) -> str:
        """The part the robot takes by default (the second part, else the first other)."""
        return self.robot_part_for(self.human_part)

    def robot_part_for(self, human_part: str) -> str:
        """The part the robot should take when the human holds `human_part`."""
        if human_part not in self.parts:
            raise KeyError(f"{self.id}: unknown part {human_part!r}; parts are {', '.join(self.parts)}")
        if self.default_robot_part and self.default_robot_part != human_part:
            return self.default_robot_part
        others = [p for p in self.parts if p != human_part]
        return others[0] if others else human_part

    def default_regions(self) -> tuple[str, str]:
        """`(human_region, robot_region)` for an utterance that names only the object."""
        return self.human_part, self.robot_part

    def regions_for_use(self, verb: str) -> tuple[str, str]:
        """`(human_region, robot_region)` for a use given by its verb."""
        for use in self.uses:
            if use.verb == verb:
                return use.human_part, use.robot_part or self.robot_part_for(use.human_part)
        raise KeyError(f"{self.id}: no use {verb!r}; uses are {', '.join(u.verb for u in self.uses)}")

    @property
    def source(self) -> Path | None:
        """The YAML file this entry came from (relative mesh paths resolve against it)."""
        return self._source

    def resolve(self, relative: str) -> Path:
        """A path from the entry, resolved against the entry's YAML file."""
        p = Path(relative).expanduser()
        if p.is_absolute() or self._source is None:
            return p
        return (self._source.parent / p).resolve()


class Catalogue:
    """All objects by id, with lookup by id, display name or synonym."""

    def __init__(
        self, objects: dict[str, ObjectSpec], sources: tuple[Path, ...] = (), other_things: tuple[str, ...] = ()
    ):
        self.objects: dict[str, ObjectSpec] = dict(objects)
        self.sources = sources
        #: names of everyday things that are not catalogue objects ("pencil", "glass")
        self.other_things = other_things

    def __getitem__(self, object_id: str) -> ObjectSpec:
        try:
            return self.objects[object_id]
        except KeyError:
            raise KeyError(
                f"unknown object {object_id!r}; known objects: {', '.join(sorted(self.objects))}"
            ) from None

    def __contains__(self, object_id: object) -> bool:
        return object_id in self.objects

    def __iter__(self):
        return iter(self.objects.values())

    def __len__(self) -> int:
        return len(self.objects)

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(self.objects)

    def find(self, name: str) -> ObjectSpec | None:
        """The object whose id, display name or synonym equals `name` (case-insensitive)."""
        key = name.strip().lower()
        for obj in self.objects.values():
            if key in {obj.id, obj.name.lower(), *(s.lower() for s in obj.synonyms)}:
                return obj
        return None


def default_catalogue_path() -> Path:
    """The shipped catalogue directory, `protocols/objects/`."""
    return protocol_path("objects")


def _entries(data: object, source: Path) -> list[tuple[object, str]]:
    """Split one YAML document into (entry, field prefix) pairs."""
    if isinstance(data, dict) and "objects" in data and "id" not in data:
        items = data["objects"]
        if not isinstance(items, list):
            raise ProtocolError(f"{source}: objects: expected a list of objects")
        unknown = set(data) - {"objects", "schema"}
        if unknown:
            raise ProtocolError(f"{source}: (top level): unknown keys {sorted(unknown)}")
        return [(item, f"objects.{i}") for i, item in enumerate(items)]
    if isinstance(data, dict):
        data = {k: v for k, v in data.items() if k != "schema"}
        return [(data, "")]
    raise ProtocolError(f"{source}: (top level): expected a mapping with an object entry")


def load_object_file(path: str | Path, data: object = None) -> list[ObjectSpec]:
    """Validate one catalogue file (a single object or an `objects:` list); `data`: its
    already-read YAML."""
    path = Path(path)
    out = []
    for entry, prefix in _entries(read_yaml(path) if data is None else data, path):
        try:
            spec = validate_model(ObjectSpec, entry, path)
        except ProtocolError as err:
            if prefix:
                lines = [
                    line.replace(f"{path}: ", f"{path}: {prefix}.", 1) for line in str(err).splitlines()
                ]
                raise ProtocolError("\n".join(lines)) from None
            raise
        spec._source = path.resolve()
        out.append(spec)
    return out


def load_catalogue(path: str | Path | None = None, *, check_meshes: bool = True) -> Catalogue:
    """Load and validate the catalogue from a directory of YAML files or one file.

    With `check_meshes`, user mesh files are opened to check that they exist and that
    their label count matches their face count (procedural recipes are always valid
    once their fields are).
    """
    root = Path(path) if path is not None else default_catalogue_path()
    if root.is_dir():
        files = sorted([*root.glob("*.yaml"), *root.glob("*.yml")])
        if not files:
            raise ProtocolError(f"{root}: no object files (*.yaml) found")
    elif root.exists():
        files = [root]
    else:
        raise ProtocolError(f"{root}: file not found")
    objects: dict[str, ObjectSpec] = {}
    where: dict[str, Path] = {}
    shared: list[tuple[Path, int, SharedUseSpec]] = []
    others: list[str] = []
    for f in files:
        data = read_yaml(f)
        if isinstance(data, dict) and "shared_uses" in data:
            shared += [(f, i, u) for i, u in enumerate(load_shared_uses(f, data))]
            continue
        if isinstance(data, dict) and "other_things" in data:
            others += load_other_things(f, data)
            continue
        for spec in load_object_file(f, data):
            if spec.id in objects:
                raise ProtocolError(f"{f}: id: object {spec.id!r} is already defined in {where[spec.id]}")
            objects[spec.id], where[spec.id] = spec, f
            if check_meshes and spec.mesh.file is not None:
                from pipeline.objects.mesh import check_user_mesh

                check_user_mesh(spec)
    if shared and not objects:
        raise ProtocolError(f"{root}: no object files (*.yaml) found")
    for f, i, use in shared:
        _attach_shared_use(objects, where, f, i, use)
    return Catalogue(objects, tuple(files), tuple(dict.fromkeys(others)))


def load_other_things(path: Path, data: dict) -> list[str]:
    """Validate an `other_things:` file (a list of names of things outside the catalogue)."""
    items = data.get("other_things")
    unknown = set(data) - {"other_things", "schema"}
    if unknown:
        raise ProtocolError(f"{path}: (top level): unknown keys {sorted(unknown)}")
    if not isinstance(items, list):
        raise ProtocolError(f"{path}: other_things: expected a list of names")
    out = []
    for i, name in enumerate(items):
        if not isinstance(name, str) or not name.strip():
            raise ProtocolError(f"{path}: other_things.{i}: expected a non-empty name, got {name!r}")
        out.append(normalise_phrase(name))
    return out


def load_shared_uses(path: Path, data: object) -> list[SharedUseSpec]:
    """Validate a `shared_uses:` file (a list of `{verb, phrases, objects}`)."""
    if not isinstance(data, dict) or not isinstance(data.get("shared_uses"), list):
        raise ProtocolError(f"{path}: shared_uses: expected a list of shared uses")
    unknown = set(data) - {"shared_uses", "schema"}
    if unknown:
        raise ProtocolError(f"{path}: (top level): unknown keys {sorted(unknown)}")
    out = []
    for i, item in enumerate(data["shared_uses"]):
        try:
            out.append(validate_model(SharedUseSpec, item, path))
        except ProtocolError as err:
            raise ProtocolError(str(err).replace(f"{path}: ", f"{path}: shared_uses.{i}.", 1)) from None
    return out


def _attach_shared_use(
    objects: dict[str, ObjectSpec], where: dict[str, Path], path: Path, index: int, use: SharedUseSpec
) -> None:
    """Append a shared use to each of its objects, checking ids and parts."""
    field = f"{path}: shared_uses.{index}.objects"
    for oid, part in use.objects.items():
        if oid not in objects:
            raise ProtocolError(f"{field}: unknown object {oid!r}; known objects: {', '.join(sorted(objects))}")
        spec = objects[oid]
        human = part or spec.human_part
        if human not in spec.parts:
            raise ProtocolError(f"{field}.{oid}: unknown part {human!r}; parts of {oid} are {', '.join(spec.parts)}")
        own = {normalise_phrase(p) for u in spec.uses for p in u.phrases}
        clash = [p for p in use.phrases if normalise_phrase(p) in own]
        if clash:
            raise ProtocolError(
                f"{field}.{oid}: phrase {clash[0]!r} is also one of {oid}'s own uses ({where[oid]}); "
                "list it in one place"
            )
        others = tuple(o for o in use.objects if o != oid)
        extra = UseSpec(verb=use.verb, phrases=use.phrases, human_part=human, shared_with=others)
        updated = spec.model_copy(update={"uses": (*spec.uses, extra)})
        updated._source = spec._source
        objects[oid] = updated


def normalise_phrase(text: str) -> str:
    """Lower case, single spaces: how two phrases are compared for duplicates."""
    return " ".join(text.lower().split())
