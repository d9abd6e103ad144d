"""ControllerConfig in Python behaves as scenario files do (issue 11, item 7)."""

from __future__ import annotations

import pytest

import shellguide as sg
from shellguide.control import ControllerConfig
from shellguide.core.errors import FieldError


def test_unknown_keyword_lists_the_valid_fields_like_controller(paper_robot: sg.Robot) -> None:
    with pytest.raises(FieldError) as cfg_err:
        ControllerConfig(solvr="qp")  # type: ignore[call-arg]
    with pytest.raises(FieldError) as ctrl_err:
        sg.Controller(paper_robot, dampin=0.1)
    assert cfg_err.value.path == ("solvr",)
    assert "'solver'" in str(cfg_err.value) and "'damping'" in str(ctrl_err.value)
    tail = str(cfg_err.value).split("; valid:")[1]
    assert tail == str(ctrl_err.value).split("; valid:")[1]


def test_weights_mapping_is_accepted_in_python() -> None:
    cfg = ControllerConfig(weights={"link3": {"translation": 2.0, "rotation": 0.5}})
    assert cfg.weights == {"link3": (2.0, 0.5)}
    part = ControllerConfig(weights={"link3": {"rotation": 0.5}})
    assert part.weights == {"link3": (None, 0.5)}
    assert ControllerConfig(weights={"link3": (1.0, 2.0)}).weights == {"link3": (1.0, 2.0)}


def test_weights_mapping_errors_name_the_key() -> None:
    with pytest.raises(FieldError, match="valid keys here are") as err:
        ControllerConfig(weights={"link3": {"translaton": 2.0}})
    assert err.value.path == ("weights", "link3", "translaton")
    with pytest.raises(FieldError, match=r"weights\['link3'\]"):
        ControllerConfig(weights={"link3": {"translation": -1.0}})


def test_weights_mapping_reaches_the_qp(paper_robot: sg.Robot) -> None:
    a = sg.Controller(paper_robot, weights={"link3": {"translation": 5.0, "rotation": 1.0}})
    b = sg.Controller(paper_robot, weights={"link3": (5.0, 1.0)})
    import numpy as np

    q = np.array([0.0, np.pi, 0.0, np.pi / 2, 0.0])
    push = {"link3": [0.01, 0.0, 0.02], "link5": [0.0, 0.01, 0.0]}
    assert np.array_equal(a.step(q, push, 0.001).qdot, b.step(q, push, 0.001).qdot)
