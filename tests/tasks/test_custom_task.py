"""The task protocol from the user's side: docs/api.md's worked example, run as written."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest
from tests.helpers import ROOT

import shellguide as sg
from shellguide.core.diagnostics import Flag
from shellguide.limits import Limit
from shellguide.solvers.backends import QPBackend, QPResult

Q0 = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])


def _example() -> str:
    text = (ROOT / "docs" / "api.md").read_text()
    block = text.split("### Worked example", 1)[1]
    found = re.search(r"```python\n(.*?)```", block, re.S)
    assert found is not None
    return found.group(1)


def test_the_documented_custom_task_runs_and_changes_the_answer(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(ROOT)
    namespace: dict[str, object] = {}
    exec(compile(_example(), "docs/api.md", "exec"), namespace)  # its asserts must hold
    assert namespace["pulled"] is not namespace["plain"]
    pulled, plain = namespace["pulled"], namespace["plain"]
    assert isinstance(pulled, sg.StepResult) and isinstance(plain, sg.StepResult)
    assert not np.allclose(pulled.qdot, plain.qdot)
    assert os.path.exists(ROOT / "configs" / "robot_5dof.yaml")


class _Objective(sg.Task):
    """A task with its own objective block: a linear term pushing joint 4 (QP only)."""

    closed_form = False
    has_objective = True

    def __init__(self, nv: int) -> None:
        self.name = "linear"
        self.terms = ()
        self.calls = 0

    def update(self, ctx: sg.TickContext) -> None:
        self.calls += 1

    def add_objective(self, H: np.ndarray, g: np.ndarray) -> None:
        g[4] -= 0.05


def test_add_objective_is_called_and_moves_the_answer(paper_robot: sg.Robot) -> None:
    push = {"link3": [0.01, 0.0, 0.0]}
    task = _Objective(paper_robot.nv)
    out = sg.Controller(paper_robot, tasks=[task]).step(Q0, push, 0.001)
    ref = sg.Controller(paper_robot).step(Q0, push, 0.001)
    assert task.calls == 1
    assert ref.qdot[4] == 0.0 and out.qdot[4] > 1e-4


class _Cap(Limit):
    """A user limit: |qdot_1| <= cap."""

    name = "cap"
    may_invert = False

    def __init__(self, nv: int, cap: float) -> None:
        super().__init__(nv)
        self.lower[:], self.upper[:] = -np.inf, np.inf
        self.lower[1], self.upper[1] = -cap, cap

    def compute_bounds(self, q: np.ndarray, qdot_prev: np.ndarray, dt: float) -> None:
        """Constant."""


def test_user_limit_joins_the_box_and_is_reported(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot, limits=[_Cap(paper_robot.nv, 1e-4)])
    out = ctrl.step(Q0, {"link3": [0.03, 0.0, 0.0]}, 0.001)
    assert abs(out.qdot[1]) <= 1e-4 + 1e-15
    bounds = [b for b in out.info.active_limits if b.limit == "cap"]
    assert (bounds and bounds[0].joint_index == 1 and str(bounds[0]).endswith(":cap_upper")) or (
        bounds and str(bounds[0]).endswith(":cap_lower")
    )
    # acceleration wins over the user limit: a previous command beyond the cap decelerates
    ctrl.reset(qdot=np.array([0.0, 0.5, 0.0, 0.0, 0.0]))
    out = ctrl.step(Q0, {}, 0.001)
    assert Flag("unreachable", paper_robot.joint_names[1], "cap") in out.info.flags
    assert [f.kind for f in out.info.flags if f.limit == "cap"] == ["unreachable"]


class _Counting(QPBackend):
    name = "counting"

    def __init__(self, nv: int) -> None:
        self.inner = sg.solvers.backends.make_backend("daqp", nv)
        self.calls = 0

    def solve(self, H, g, lb, ub, x0):  # type: ignore[no-untyped-def]
        self.calls += 1
        result: QPResult = self.inner.solve(H, g, lb, ub, x0)
        return result


def test_backend_instance_is_used(paper_robot: sg.Robot) -> None:
    backend = _Counting(paper_robot.nv)
    ctrl = sg.Controller(paper_robot, backend=backend)
    out = ctrl.step(Q0, {"link3": [0.01, 0.0, 0.0]}, 0.001)
    ref = sg.Controller(paper_robot).step(Q0, {"link3": [0.01, 0.0, 0.0]}, 0.001)
    assert backend.calls == 1 and out.info.solver == "qp/counting" and not out.info.fallback
    assert out.info.iterations is not None
    np.testing.assert_array_equal(out.qdot, ref.qdot)


def test_help_names_the_solvers_and_the_field_docs() -> None:
    doc = sg.Controller.__doc__ or ""
    for name in sg.SOLVERS:
        assert name in doc
    assert "docs/api.md" in doc


def test_unknown_shell_is_a_specific_value_error(paper_robot: sg.Robot) -> None:
    ctrl = sg.Controller(paper_robot)
    with pytest.raises(sg.UnknownShellError, match="readings: unknown shell 'link9'"):
        ctrl.step(Q0, {"link9": [0.0, 0.0, 0.0]}, 0.001)
    with pytest.raises(ValueError, match="unknown shell"):
        paper_robot.shell("link9")
    with pytest.raises(sg.FieldError) as exc:
        sg.Controller(paper_robot, dampin=0.1)
    assert exc.value.path == ("dampin",) and "valid:" in str(exc.value)


def test_docs_example_file_is_where_the_test_says() -> None:
    assert Path(ROOT / "docs" / "api.md").is_file()
