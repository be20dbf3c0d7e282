"""The word lists of request analysis (protocols/objects/language/words.yaml): their examples, and bad files."""
import pytest
import yaml

from pipeline.intent.evidence import content_stage, mention_stage
from pipeline.intent.lexicon import lexicon_for
from pipeline.intent.text import clean_request
from pipeline.intent.words import WORDS_PATH, load_words
from protocols.loading import ProtocolError

WORDS = load_words()


def _cases(*kinds):
    return [pytest.param(e, id=f"{k}: {e.said}") for k in kinds for e in getattr(WORDS.examples, k)]


@pytest.mark.parametrize("example", _cases("corrections", "negations", "fillers"))
def test_cleaning_examples(example):
    r = clean_request(example.said)
    assert r.positive == example.positive
    assert list(r.negative) == example.ruled_out


@pytest.mark.parametrize("example", _cases("carriers", "held_parts"))
def test_content_examples(example):
    c = clean_request(example.said)
    lex = lexicon_for()
    assert content_stage(c, mention_stage(c, lex, [], [])) == example.content


def test_every_list_has_examples():
    ex = WORDS.examples
    assert all(len(getattr(ex, k)) >= 3 for k in ("corrections", "negations", "fillers", "carriers", "held_parts"))


def _write(tmp_path, **change):
    data = yaml.safe_load(WORDS_PATH.read_text())
    data.update(change)
    p = tmp_path / "words.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_a_bad_carrier_names_the_file_field_and_entry(tmp_path):
    p = _write(tmp_path, carriers=["give me", "(?:unclosed"])
    with pytest.raises(ProtocolError, match=rf"{p}: carriers: .*entry 1 .*not a regular expression"):
        load_words(p)


def test_an_empty_word_names_the_field(tmp_path):
    p = _write(tmp_path, negation_cues=["not", " "])
    with pytest.raises(ProtocolError, match=rf"{p}: negation_cues: .*entry 1 is empty"):
        load_words(p)


def test_an_unknown_field_and_a_wrong_schema_are_refused(tmp_path):
    with pytest.raises(ProtocolError, match=r"negation_cue: Extra inputs"):
        load_words(_write(tmp_path, negation_cue=["not"]))
    with pytest.raises(ProtocolError, match=r"schema: Input should be 'handover.words.v1'"):
        load_words(_write(tmp_path, schema="handover.words.v0"))
