"""The shell defined once: the robot-file schema's fields and defaults reach the runtime
shell and the scenario overrides without being written again (issue 19, item 3)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from tests.helpers import ROBOT, scenario_dict, scenario_writer

import shellguide as sg
from shellguide.core.errors import ConfigError
from shellguide.model.robot_file import ShellSpec
from shellguide.model.shells import Shell
from shellguide.scenarios.scenario import SHELL_IDENTITY, ShellOverride, load_scenario

#: Runtime fields resolved against the model rather than copied from the spec.
RESOLVED = {"frame_id", "reacting"}
#: Spec fields that only say how to resolve a runtime field.
SPEC_ONLY = {"reacting_joints"}


def test_every_runtime_shell_field_comes_from_the_schema() -> None:
    runtime = {f.name for f in dataclasses.fields(Shell) if f.init}
    assert runtime - RESOLVED == set(ShellSpec.model_fields) - SPEC_ONLY
    assert all(f.default is dataclasses.MISSING for f in dataclasses.fields(Shell) if f.init)


def test_the_runtime_shell_has_the_schema_defaults() -> None:
    spec = ShellSpec(name="s", link="link3")
    shell = sg.load_robot(ROBOT).shell("link3")
    for name in ("weight_along", "weight_axial", "ramp_rotation", "stiffness_translation"):
        assert getattr(shell, name) == getattr(spec, name)


def test_every_schema_field_but_the_identity_is_overridable() -> None:
    assert set(ShellOverride.model_fields) == set(ShellSpec.model_fields) - set(SHELL_IDENTITY)
    assert all(info.default is None for info in ShellOverride.model_fields.values())


def test_an_override_reaches_the_runtime_shell(tmp_path: Path) -> None:
    """weight_along was not overridable before ShellOverride was derived from ShellSpec."""
    data = scenario_dict(shells={"link3": {"weight_along": 0.5, "gain_translation": "pi"}})
    scenario = load_scenario(scenario_writer(tmp_path)(data))
    shell = scenario.robot.shell("link3")
    assert shell.weight_along == 0.5 and shell.gain_translation == pytest.approx(3.14159265)


@pytest.mark.parametrize(
    ("override", "where"),
    [({"gain_translation": -1}, "gain_translation"), ({"dofs": ["tx", "tx"]}, "dofs")],
)
def test_a_bad_override_names_the_shell_and_field(
    tmp_path: Path, override: dict[str, object], where: str
) -> None:
    data = scenario_dict(shells={"link3": override})
    with pytest.raises(ConfigError, match=rf"shells\.link3\.{where}"):
        load_scenario(scenario_writer(tmp_path)(data))


def test_weights_are_resolved_in_one_place() -> None:
    """The controller's tasks, the scenario and the live configuration all resolve a shell's
    weights with Shell.resolved_weights: a part left out (None) keeps the robot file's."""
    robot = sg.load_robot(ROBOT)
    shell = robot.shell("link3")
    own = (shell.weight_translation, shell.weight_rotation, shell.weight_along)
    assert shell.resolved_weights({})[:3] == own
    assert shell.resolved_weights({"along": 0.5, "rotation": None})[1:3] == (own[1], 0.5)
    ctrl = sg.Controller(robot, weights={"link3": {"along": 0.5, "axial": 7.0}})
    task = ctrl.shell_tasks["link3"]
    assert task.translation.weight == shell.weight_translation
    assert task._row_weights == (0.5, shell.weight_across)
    axial = next(t for t in ctrl.tasks if t.name == "link3.axial")
    assert axial.terms[0].weight == 7.0
