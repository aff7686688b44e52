"""docs/scene-format.md is the generated page, and it documents every key the schema has."""

from conftest import ROOT

from mfisph.case.scene import SCENE_SCHEMA
from mfisph.case.scene_doc import KEYS, markdown
from mfisph.defaults import Numerics


def test_every_schema_key_and_numerics_field_is_documented():
    assert {k[0] for k in KEYS} == set(SCENE_SCHEMA["properties"])
    page = markdown()
    for name in Numerics.__dataclass_fields__:
        row = next(line for line in page.splitlines() if line.startswith(f"| `{name}` |"))
        assert len(row.split("|")[-2].strip()) > 10, f"{name} has no description"


def test_committed_page_is_the_generated_one():
    assert (ROOT / "docs" / "scene-format.md").read_text() == markdown(), \
        "regenerate it: mfisph scene-doc > docs/scene-format.md"
