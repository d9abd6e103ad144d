"""Schema of robot configuration files (YAML), validated with pydantic.

A robot file describes the kinematics either as rows of Denavit-Hartenberg parameters in the
paper's distal convention (Table 1) or as a URDF file, the joint limits (Table 2) and the
shells. Numbers may be written as arithmetic on ``pi`` (``pi/2``, ``4*pi/3``).

Every problem is reported as a :class:`~shellguide.core.errors.ConfigError` naming the file, the
field path and what would be valid.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    create_model,
    field_validator,
    model_validator,
)
from pydantic.fields import FieldInfo

from shellguide.core.errors import ConfigError, short_repr
from shellguide.core.guards import (
    MAX_EXPRESSION_CHARS,
    MAX_NESTING,
    max_file_bytes,
    repeated,
    too_deep,
)
from shellguide.model.file_validation import valid_keys, validate_file, validate_partial

__all__ = [
    "SHELL_IDENTITY",
    "DHRow",
    "JointSpec",
    "RobotFile",
    "ShellOverride",
    "ShellSpec",
    "load_yaml",
    "parse_number",
    "valid_keys",
    "validate_file",
    "validate_partial",
]

_BINARY: dict[type[ast.operator], Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}


def _eval_node(node: ast.AST) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
        if isinstance(node.value, bool):
            raise ValueError("booleans are not numbers")
        return float(node.value)
    if isinstance(node, ast.Name) and node.id == "pi":
        return math.pi
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        value = _eval_node(node.operand)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_eval_node(node.left), _eval_node(node.right))
    raise ValueError("only numbers, 'pi', + - * / ** and parentheses are allowed")


def parse_number(value: Any) -> Any:
    """Turn ``"pi/2"``-style strings into floats; leave other values to pydantic."""
    if isinstance(value, bool):
        raise ValueError("expected a number, got a boolean")
    if isinstance(value, str):
        text = value.strip()
        if len(text) > MAX_EXPRESSION_CHARS:
            raise ValueError(
                f"expected a number or an expression such as 'pi/2' of at most "
                f"{MAX_EXPRESSION_CHARS} characters, got {short_repr(value)}"
            )
        try:
            tree = ast.parse(text, mode="eval")
            result = _eval_node(tree.body)
        except (
            SyntaxError,
            ValueError,
            ZeroDivisionError,
            OverflowError,
            TypeError,
            RecursionError,
            MemoryError,
        ) as exc:
            detail = "nested too deeply" if isinstance(exc, (RecursionError, MemoryError)) else exc
            raise ValueError(
                f"expected a number or an expression such as 'pi/2', got {short_repr(value)} "
                f"({detail})"
            ) from None
        return result
    return value


FiniteNumber = Annotated[float, BeforeValidator(parse_number), Field(allow_inf_nan=False)]
PositiveNumber = Annotated[float, BeforeValidator(parse_number), Field(gt=0, allow_inf_nan=False)]
NonNegativeNumber = Annotated[
    float, BeforeValidator(parse_number), Field(ge=0, allow_inf_nan=False)
]


def _exactly(n: int, what: str) -> Callable[[Any], Any]:
    def check(value: Any) -> Any:
        if isinstance(value, (list, tuple)) and len(value) != n:
            raise ValueError(f"expected exactly {n} values {what}, got {len(value)}")
        return value

    return check


Vector3 = Annotated[list[FiniteNumber], BeforeValidator(_exactly(3, "[x, y, z]"))]
Interval = Annotated[list[FiniteNumber], BeforeValidator(_exactly(2, "[lower, upper]"))]

DofName = Literal["tx", "ty", "tz", "rx", "ry", "rz"]
_DEFAULT_DOFS: tuple[DofName, ...] = ("tx", "ty", "rz")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class DHRow(_Strict):
    """One row of Table 1: frame i to i+1 is ``Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i)``.

    ``theta_i = q_i + theta_offset``.
    """

    a: FiniteNumber = 0.0
    b: FiniteNumber = 0.0
    alpha: FiniteNumber = 0.0
    theta_offset: FiniteNumber = 0.0


class JointSpec(_Strict):
    """Limits of one joint (Table 2). Units: rad/s, rad/s^2, rad."""

    name: str
    velocity_limit: PositiveNumber | None = None
    acceleration_limit: PositiveNumber | None = None
    position_limit: Interval | None = None

    @field_validator("position_limit")
    @classmethod
    def _ordered(cls, v: list[float] | None) -> list[float] | None:
        if v is not None and v[0] >= v[1]:
            raise ValueError(f"must be [lower, upper] with lower < upper, got {v}")
        return v


class ShellSpec(_Strict):
    """A passive shell on a link.

    The shell frame has its origin at ``point`` (link frame, m) and its z axis along ``axis``
    (the link's axis, link frame). Its DOFs select rows of the twist in that frame (the
    selection matrix S of eq. 21); ``reacting_joints`` lists the joints that respond to it (the
    reduction matrix R of eq. 22; default: every joint up to the link).
    """

    name: str
    link: str
    point: Vector3 | None = None
    axis: Vector3 | None = None
    dofs: list[DofName] = Field(default_factory=lambda: list(_DEFAULT_DOFS), min_length=1)
    reacting_joints: list[str] | None = Field(default=None, min_length=1)
    gain_translation: PositiveNumber = 50.0
    gain_rotation: PositiveNumber = 50.0
    range_translation: PositiveNumber = 0.04
    range_rotation: PositiveNumber = 0.35
    deadband_translation: NonNegativeNumber = 1e-4
    deadband_rotation: NonNegativeNumber = 1e-3
    hold: bool = False
    direct_rotation_joint: str | None = None
    weight_translation: NonNegativeNumber = 1.0
    weight_rotation: NonNegativeNumber = 1.0
    weight_along: NonNegativeNumber = 0.25
    weight_across: NonNegativeNumber = 1.0
    weight_axial: NonNegativeNumber = 10000.0
    ramp_translation: NonNegativeNumber = 1e-3
    ramp_rotation: NonNegativeNumber = 1e-2
    # The passive mechanism, used by the physics simulation (shellguide.physics, docs/physics.md).
    stiffness_translation: PositiveNumber = 300.0  # N/m per slide
    stiffness_rotation: PositiveNumber = 1.5  # N m/rad
    damping_translation: NonNegativeNumber = 3.0  # N s/m
    damping_rotation: NonNegativeNumber = 0.01  # N m s/rad
    mass: PositiveNumber = 0.25  # kg, the moving sleeve

    @field_validator("dofs")
    @classmethod
    def _unique(cls, v: list[DofName]) -> list[DofName]:
        if len(set(v)) != len(v):
            raise ValueError(f"must not repeat a DOF, got {v}")
        return v

    @field_validator("axis")
    @classmethod
    def _nonzero(cls, v: list[float] | None) -> list[float] | None:
        if v is not None and math.fsum(c * c for c in v) < 1e-12:
            raise ValueError(f"must be a non-zero vector, got {v}")
        return v


#: The fields of a robot file's shell a scenario may not change (what identifies it).
SHELL_IDENTITY = ("name", "link")


def _optional(info: FieldInfo) -> tuple[Any, None]:
    """A :class:`ShellSpec` field's type and constraints, made optional (default ``None``)."""
    annotated: Any = Annotated
    inner: Any = info.annotation
    if info.metadata:
        inner = annotated[tuple([inner, *info.metadata])]
    return (inner | None, None)


if TYPE_CHECKING:
    ShellOverride = _Strict
else:
    #: Scenario-level changes to one shell of the robot file (``None`` keeps the robot's
    #: value): every field of :class:`~shellguide.model.robot_file.ShellSpec` but its name and link,
    #: made optional, so that a field added to the robot-file schema can be overridden
    #: without another edit. The merged shell is validated by ``ShellSpec`` itself.
    ShellOverride = create_model(
        "ShellOverride",
        __base__=_Strict,
        __doc__="Scenario-level changes to one shell of the robot file (None keeps its value).",
        **{
            name: _optional(info)
            for name, info in ShellSpec.model_fields.items()
            if name not in SHELL_IDENTITY
        },
    )


class RobotFile(_Strict):
    """Top level of a robot configuration file.

    Exactly one of ``dh`` (Table 1 rows) and ``urdf`` (a path, relative to the YAML file) is
    given. ``joints`` gives limits: for DH robots one entry per row, in order; for URDF robots
    any subset, by name, overriding the URDF (which has no acceleration limits, hence
    ``default_acceleration_limit``). A URDF that is a tree (an arm with fingers) is made a
    serial chain with ``tip_link`` (the chain from the root to that link is the robot) and/or
    ``locked_joints`` (``{joint: value}``, held at that angle or position).
    """

    name: str = "robot"
    dh: list[DHRow] | None = Field(default=None, min_length=1)
    urdf: str | None = None
    tip_link: str | None = None
    locked_joints: dict[str, FiniteNumber] = Field(default_factory=dict)
    joints: list[JointSpec] = Field(default_factory=list)
    default_velocity_limit: PositiveNumber | None = None
    default_acceleration_limit: PositiveNumber | None = None
    shells: list[ShellSpec] = Field(default_factory=list)
    #: Collision geometry and world obstacles (docs/obstacles.md), validated by
    #: :mod:`shellguide.geometry.schema` (a layer above this one) when the robot is loaded.
    collision: dict[str, Any] | None = None
    obstacles: list[Any] = Field(default_factory=list)

    @field_validator("joints")
    @classmethod
    def _unique_joints(cls, joints: list[JointSpec]) -> list[JointSpec]:
        if dup := set(repeated([j.name for j in joints])):
            raise ValueError(f"joint names must be unique, repeated: {sorted(dup)}")
        return joints

    @field_validator("shells")
    @classmethod
    def _unique_shells(cls, shells: list[ShellSpec]) -> list[ShellSpec]:
        if dup := set(repeated([s.name for s in shells])):
            raise ValueError(f"shell names must be unique, repeated: {sorted(dup)}")
        return shells

    @model_validator(mode="after")
    def _one_kinematics(self) -> RobotFile:
        if (self.dh is None) == (self.urdf is None):
            raise ValueError("give exactly one of 'dh' (a list of DH rows) and 'urdf' (a path)")
        if self.dh is not None and (self.tip_link is not None or self.locked_joints):
            raise ValueError("tip_link and locked_joints apply to URDF robots only (not 'dh')")
        return self


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning I/O and syntax problems into :class:`ConfigError`."""
    p = Path(path)
    if not p.exists():
        raise ConfigError(p, [((), "file not found")])
    if not p.is_file():
        raise ConfigError(p, [((), "is not a regular file")])
    limit = max_file_bytes()
    try:
        size = p.stat().st_size
        if size > limit:
            raise ConfigError(
                p,
                [
                    (
                        (),
                        f"file is {size} bytes, more than the {limit} bytes a robot or scenario "
                        "file may have (set SHELLGUIDE_MAX_FILE_BYTES to raise the limit)",
                    )
                ],
            )
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(p, [((), f"cannot be read ({exc})")]) from None
    try:
        data = yaml.safe_load(text)
    except (RecursionError, MemoryError):
        data = None
        deep = True
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(p, [((), f"malformed YAML{where}: {problem}")]) from None
    else:
        deep = too_deep(data)
    if deep:
        raise ConfigError(p, [((), f"lists or mappings nested deeper than {MAX_NESTING} levels")])
    return data
