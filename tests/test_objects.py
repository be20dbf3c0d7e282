"""Object catalogue: the 16 study objects, validation errors, labelled meshes."""
from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest
import trimesh

from pipeline.objects import build_object_mesh, default_regions, load_catalogue
from protocols.loading import ProtocolError

# The table: id -> (part the human usually holds, part the robot usually takes).
EXPECTED_PARTS = {
    "mug": ("handle", "body"), "knife": ("handle", "blade"), "scissors": ("handles", "blades"),
    "drill": ("handle", "head"), "screwdriver": ("handle", "shaft"), "hammer": ("handle", "head"),
    "spatula": ("handle", "blade"), "pan": ("handle", "body"), "wrench": ("handle", "head"),
    "pliers": ("handles", "jaws"), "toothbrush": ("handle", "head"), "hairbrush": ("handle", "head"),
    "controller": ("grips", "body"), "flashlight": ("barrel", "head"), "bottle": ("body", "neck"),
    "marker": ("barrel", "cap"),
}


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def test_catalogue_has_the_sixteen_study_objects_with_their_parts(catalogue):
    assert set(catalogue.ids) == set(EXPECTED_PARTS)
    for oid, parts in EXPECTED_PARTS.items():
        obj = catalogue.objects[oid]
        assert obj.parts == parts
        assert default_regions(obj) == parts
        assert obj.name and obj.synonyms
        assert len(obj.uses) >= 3
        for use in obj.uses:
            assert len(use.phrases) >= 2 and use.human_part in obj.parts


def test_lookup_by_synonym_and_use(catalogue):
    assert catalogue.find("Cup").id == "mug"
    assert catalogue.find("spanner").id == "wrench"
    assert catalogue.find("giraffe") is None
    phrases = {p for u in catalogue["scissors"].uses for p in u.phrases}
    assert {"cut paper", "cut the string", "trim"} <= phrases  # "cut the string": shared with the knife
    assert catalogue["bottle"].regions_for_use("open") == ("neck", "body")
    with pytest.raises(KeyError, match="unknown object 'giraffe'"):
        catalogue["giraffe"]


@pytest.mark.parametrize("oid", sorted(EXPECTED_PARTS))
def test_meshes_are_labelled_and_of_realistic_size(catalogue, oid):
    om = build_object_mesh(catalogue[oid])
    assert len(om.face_parts) == len(om.mesh.faces)
    assert set(np.unique(om.face_parts)) == set(range(len(om.parts)))
    ext = om.mesh.extents
    assert 0.1 <= ext.max() <= 0.4, ext  # hand-held objects, 10-40 cm long
    assert ext.min() >= 0.005
    # every primitive is closed: each connected piece is watertight
    for piece in om.mesh.split(only_watertight=False):
        assert piece.is_watertight


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


BASE = """
id: thing
name: Thing
parts: [grip, top]
uses:
  - {verb: use, phrases: [use it], human_part: %s}
mesh:
  recipe:
    - {part: grip, shape: box, size: [0.1, 0.02, 0.02], at: [-0.05, 0, 0]}
    - {part: %s, shape: box, size: %s, at: [0.05, 0, 0]}
"""


def test_unknown_part_is_refused_naming_file_and_field(tmp_path):
    p = _write(tmp_path, "thing.yaml", BASE % ("lid", "top", "[0.1, 0.02, 0.02]"))
    with pytest.raises(ProtocolError) as err:
        load_catalogue(p)
    assert str(p) in str(err.value) and "uses.0.human_part" in str(err.value)
    assert "unknown part 'lid'" in str(err.value)


def test_looks_must_be_single_lower_case_words(tmp_path):
    p = _write(tmp_path, "thing.yaml", (BASE % ("grip", "top", "[0.1, 0.02, 0.02]")).replace(
        "mesh:", "looks: [metal, Stainless Steel]\nmesh:", 1))
    with pytest.raises(ProtocolError) as err:
        load_catalogue(p)
    assert str(p) in str(err.value) and "looks" in str(err.value) and "'Stainless Steel'" in str(err.value)


def test_situations_are_read_with_their_use(tmp_path):
    p = _write(tmp_path, "thing.yaml", (BASE % ("grip", "top", "[0.1, 0.02, 0.02]")).replace(
        "phrases: [use it], human_part: grip}", "phrases: [use it], situations: [the thing is stuck], human_part: grip}", 1))
    use = load_catalogue(p)["thing"].uses[0]
    assert use.situations == ("the thing is stuck",)


def test_implausible_size_is_refused(tmp_path):
    p = _write(tmp_path, "thing.yaml", BASE % ("grip", "top", "[2.0, 0.02, 0.02]"))
    with pytest.raises(ProtocolError, match=r"mesh\.recipe\.1.*implausible size"):
        load_catalogue(p)


def test_recipe_part_must_exist(tmp_path):
    p = _write(tmp_path, "thing.yaml", BASE % ("grip", "tip", "[0.1, 0.02, 0.02]"))
    with pytest.raises(ProtocolError, match=r"unknown part 'tip'"):
        load_catalogue(p)


def _user_object(tmp_path, labels):
    mesh = trimesh.creation.box(extents=[0.12, 0.03, 0.03])
    mesh.export(tmp_path / "bar.obj")
    (tmp_path / "bar.labels.json").write_text(json.dumps(labels))
    return _write(tmp_path, "bar.yaml", """
        id: bar
        name: Bar
        parts: [left, right]
        mesh: {file: bar.obj, labels: bar.labels.json}
    """), mesh


def test_user_mesh_with_labels_replaces_a_recipe(tmp_path):
    mesh = trimesh.creation.box(extents=[0.12, 0.03, 0.03])
    centers = mesh.triangles_center
    labels = ["left" if c[0] < 0 else "right" for c in centers]
    p, _ = _user_object(tmp_path, labels)
    om = build_object_mesh(load_catalogue(p)["bar"])
    assert [om.parts[i] for i in om.face_parts] == labels


def test_user_mesh_label_count_mismatch_is_refused(tmp_path):
    p, mesh = _user_object(tmp_path, ["left"] * 5)
    with pytest.raises(ProtocolError) as err:
        load_catalogue(p)
    assert f"5 labels for {len(mesh.faces)} faces" in str(err.value)
    assert "mesh.labels" in str(err.value) and str(p) in str(err.value)


def test_duplicate_ids_across_files_are_refused(tmp_path):
    text = BASE % ("grip", "top", "[0.1, 0.02, 0.02]")
    _write(tmp_path, "a.yaml", text)
    _write(tmp_path, "b.yaml", text)
    with pytest.raises(ProtocolError, match="already defined"):
        load_catalogue(tmp_path)


OTHER = BASE.replace("id: thing", "id: other").replace("name: Thing", "name: Other").replace("[use it]", "[use the other]")


def test_a_shared_use_is_appended_to_each_of_its_objects_with_its_part(tmp_path):
    _write(tmp_path, "thing.yaml", BASE % ("grip", "top", "[0.1, 0.02, 0.02]"))
    _write(tmp_path, "other.yaml", OTHER % ("grip", "top", "[0.1, 0.02, 0.02]"))
    _write(tmp_path, "shared.yaml", """
        shared_uses:
          - {verb: poke, phrases: [poke the fire], objects: {thing: top, other: null}}
        """)
    cat = load_catalogue(tmp_path)
    for oid, part, other in (("thing", "top", ("other",)), ("other", "grip", ("thing",))):
        use = cat[oid].uses[-1]
        assert (use.verb, use.phrases, use.human_part, use.shared_with) == ("poke", ("poke the fire",), part, other)
        assert cat[oid].uses[0].shared_with == ()  # the object's own use is untouched
        assert cat[oid].regions_for_use("poke")[0] == part


@pytest.mark.parametrize("body, message", [
    ("{verb: poke, phrases: [poke it], objects: {thing: top, ghost: null}}", "shared_uses.0.objects: unknown object 'ghost'"),
    ("{verb: poke, phrases: [poke it], objects: {thing: lid, other: null}}", "shared_uses.0.objects.thing: unknown part 'lid'"),
    ("{verb: poke, phrases: [Use  it], objects: {thing: top, other: null}}", "phrase 'Use  it' is also one of thing's own uses"),
    ("{verb: poke, phrases: [poke it], objects: {thing: top}}", "shared_uses.0.objects"),
])
def test_bad_shared_uses_are_refused_naming_file_entry_and_field(tmp_path, body, message):
    _write(tmp_path, "thing.yaml", BASE % ("grip", "top", "[0.1, 0.02, 0.02]"))
    _write(tmp_path, "other.yaml", OTHER % ("grip", "top", "[0.1, 0.02, 0.02]"))
    p = _write(tmp_path, "shared.yaml", f"shared_uses:\n  - {body}\n")
    with pytest.raises(ProtocolError) as err:
        load_catalogue(tmp_path)
    assert str(p) in str(err.value) and message in str(err.value)


def test_other_things_are_read_and_bad_entries_named(tmp_path):
    _write(tmp_path, "thing.yaml", BASE % ("grip", "top", "[0.1, 0.02, 0.02]"))
    p = _write(tmp_path, "other_things.yaml", "other_things: [Spoon, wine  glass, spoon]\n")
    assert load_catalogue(tmp_path).other_things == ("spoon", "wine glass")
    p.write_text("other_things: [spoon, 3]\n")
    with pytest.raises(ProtocolError, match=r"other_things\.1: expected a non-empty name"):
        load_catalogue(tmp_path)


def test_shipped_shared_uses_cover_the_customary_pairs(catalogue):
    def sharing(oid):
        return {o for u in catalogue[oid].uses for o in u.shared_with}

    assert {"scissors", "pliers"} <= sharing("knife")  # cable ties: all three cut them
    assert "spatula" in sharing("pan") and "bottle" in sharing("mug") and "drill" in sharing("screwdriver")
    # pliers on a bolt are makeshift: no use the wrench shares with the pliers is about bolts or nuts
    bolts = [p for u in catalogue["wrench"].uses if "pliers" in u.shared_with for p in u.phrases
             if "bolt" in p or "nut" in p]
    assert bolts == []
    assert {o.id for o in catalogue if o.vessel} == {"pan", "mug", "bottle"}
