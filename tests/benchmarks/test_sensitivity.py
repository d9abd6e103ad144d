"""The sensitivity study: overrides land where they should and every combination is run."""

from __future__ import annotations

from benchmarks.sensitivity import VARIANTS, apply_overrides, run_variants, to_markdown
from tests.helpers import scenario_dict


def test_apply_overrides_sets_nested_fields_without_touching_the_original() -> None:
    data = scenario_dict()
    out = apply_overrides(
        data, {"dt": 0.005, "inputs.0.hold_rotation": True, "shells.link3.range_translation": 0.03}
    )
    assert out["dt"] == 0.005 and data["dt"] == 0.001
    assert out["inputs"][0]["hold_rotation"] is True
    assert "hold_rotation" not in data["inputs"][0]
    assert out["shells"] == {"link3": {"range_translation": 0.03}}


def test_run_variants_covers_every_combination(write_scenario) -> None:
    path = write_scenario(scenario_dict(duration=0.01))
    variants = [VARIANTS[0], ("p_max = 5 mm", {"shells.link3.range_translation": 0.005})]
    rows = run_variants([path], variants)
    assert len(rows) == 2 * 4
    base = next(r for r in rows if r["variant"] == "baseline" and r["method"] == "dls")
    tight = next(r for r in rows if r["variant"] == "p_max = 5 mm" and r["method"] == "dls")
    assert base["summary"]["max_deflection_m"] > 0.005 >= tight["summary"]["max_deflection_m"]
    assert "| p_max = 5 mm |" in to_markdown(rows)
