"""The schema-valid rest of a bad file, so that its other problems are reported with the
schema's (issue 22 item 2)."""

from __future__ import annotations

import pytest
from pydantic import Field

from shellguide.core.errors import ConfigError
from shellguide.model.file_validation import validate_partial
from shellguide.model.robot_file import PositiveNumber, _Strict


class _Entry(_Strict):
    name: str
    size: PositiveNumber = 1.0


class _File(_Strict):
    title: str
    scale: PositiveNumber = 2.0
    entries: list[_Entry] = Field(default_factory=list)


def test_a_valid_file_has_no_problems_and_is_whole() -> None:
    partial = validate_partial(_File, {"title": "t", "entries": [{"name": "a"}]}, "f.yaml")
    assert partial.problems == [] and partial.spec.entries[0].name == "a"


def test_bad_keys_and_entries_are_left_out_and_paths_stay_the_files() -> None:
    data = {
        "title": "t",
        "scale": -1,
        "typo": 3,
        "entries": [{"name": "a"}, {"size": 1}, {"name": "c", "size": 0}, {"name": "d"}],
    }
    partial = validate_partial(_File, data, "f.yaml")
    assert [list(p) for p, _ in partial.problems] == [
        ["scale"],
        ["entries", 1, "name"],
        ["entries", 2, "size"],
        ["typo"],
    ]
    assert partial.spec.scale == 2.0  # the default holds for the removed key
    assert [e.name for e in partial.spec.entries] == ["a", "c", "d"]
    assert partial.spec.entries[1].size == 1.0
    assert data["scale"] == -1  # the caller's mapping is not changed
    # "d" is entry 2 of the rest, entry 3 of the file; "c" keeps its index
    assert partial.original_path(["entries", 2, "name"]) == ("entries", 3, "name")
    assert partial.original_path(["entries", 1]) == ("entries", 2)
    merged = partial.with_more([(["entries", 2, "name"], "x"), (["entries", 1, "size"], "y")])
    assert merged[-1] == (("entries", 3, "name"), "x")  # entries[2].size repeats a problem
    assert len(merged) == len(partial.problems) + 1


def test_no_rest_without_a_required_field_the_schema_problems_are_raised() -> None:
    with pytest.raises(ConfigError) as err:
        validate_partial(_File, {"title": 3.5j, "scale": -1}, "f.yaml")
    assert [f for f, _ in err.value.problems] == ["title", "scale"]
