"""docs/scenario_reference.md is generated from the schema and must be current."""

import dataclasses
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from usv_drake.scenario.schema import Scenario

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "tools" / "scenario_reference.py"
_spec = importlib.util.spec_from_file_location("scenario_reference", SCRIPT)
reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(reference)


def test_the_committed_page_is_what_the_schema_generates():
    committed = (ROOT / "docs" / "scenario_reference.md").read_text(encoding="utf-8")
    assert committed == reference.render(), (
        "docs/scenario_reference.md is stale: run `make docs` and commit it"
    )


def test_check_mode_exits_0_when_current():
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr
    assert "is current" in done.stdout


def _key_paths(cls: type, path: str = "") -> list[str]:
    keys = []
    for field in dataclasses.fields(cls):
        key = f"{path}.{field.name}" if path else field.name
        keys.append(key)
        child, suffix = reference._section_type(field.type)
        if child is not None:
            keys += _key_paths(child, key + suffix)
    return keys


def test_every_key_of_the_schema_has_a_row():
    page = reference.render()
    keys = _key_paths(Scenario)
    assert len(keys) > 80  # the walk reaches the nested and list sections
    for key in keys:
        assert f"| `{key}` |" in page, key
    assert "| `vessels[i].pose` | list of numbers | `[0.0, 0.0, 0.0]` |" in page
    assert "| `generate.obstacles.count` | integer, optional | *unset* |" in page
    assert "| `sensing.followers_see_vessels` | true or false | `true` |" in page


@dataclasses.dataclass
class _Inner:
    """Inner part.

    Attributes:
        depth: How deep (m), a long
            description on two lines.
        tags: Labels | with a bar.
    """

    depth: float = 1.5
    tags: list[str] = dataclasses.field(default_factory=lambda: ["a"])


@dataclasses.dataclass
class _Outer:
    """Outer part.

    More text that is not the summary.

    Attributes:
        inner: The inner part.
        items: A list of parts.
        limit: An optional limit.

    Raises:
        Nothing: this section is not an attribute.
    """

    inner: _Inner = dataclasses.field(default_factory=_Inner)
    items: list[_Inner] = dataclasses.field(default_factory=list)
    limit: int | None = None


def test_a_small_schema_renders_exactly():
    text = "\n".join(reference.render_section(p, c) for p, c in reference.sections(_Outer))
    assert text == (
        "## Top level\n\nOuter part. (`_Outer`)\n\n"
        "| key | type | default | meaning |\n|---|---|---|---|\n"
        "| `inner` | `_Inner` | see below | The inner part. See [`inner`](#inner). |\n"
        "| `items` | list of `_Inner` | `[]` | A list of parts. See [`items[i]`](#itemsi). |\n"
        "| `limit` | integer, optional | *unset* | An optional limit. |\n"
        "\n## `inner`\n\nInner part. (`_Inner`)\n\n"
        "| key | type | default | meaning |\n|---|---|---|---|\n"
        "| `inner.depth` | number | `1.5` | How deep (m), a long description on two lines. |\n"
        "| `inner.tags` | list of texts | `['a']` | Labels \\| with a bar. |\n"
        "\n## `items[i]`\n\nInner part. (`_Inner`)\n\n"
        "| key | type | default | meaning |\n|---|---|---|---|\n"
        "| `items[i].depth` | number | `1.5` | How deep (m), a long description on two lines. |\n"
        "| `items[i].tags` | list of texts | `['a']` | Labels \\| with a bar. |\n"
    )


@dataclasses.dataclass
class _Undocumented:
    """A field without a description.

    Attributes:
        known: Described.
    """

    known: int = 0
    new_field: float = 0.0


@dataclasses.dataclass
class _Stale:
    """A description without a field.

    Attributes:
        known: Described.
        removed: Once a field.
    """

    known: int = 0


def test_a_field_without_a_description_is_an_error():
    with pytest.raises(reference.SchemaDocError, match="does not describe new_field"):
        reference.render_section("", _Undocumented)


def test_a_description_without_a_field_is_an_error():
    with pytest.raises(reference.SchemaDocError, match="describes removed, which is not a field"):
        reference.render_section("", _Stale)
