"""The scenario's ``physics:`` block: step sizes, servos, the hand, encoders, paths, pictures.

Only read when the scenario runs with ``simulation: physics`` (or ``--physics``); every field
has a documented default (docs/physics.md), so ``physics: {}`` is a valid block. The shells'
own springs, dampers and mass are robot-file fields (docs/configuration.md).

Defaults of the hand impedance (``hand``): a relaxed human arm holding a handle has an
endpoint stiffness of a few hundred N/m and a viscosity of the order of 10 N s/m
(Mussa-Ivaldi, Hogan, Bizzi 1985, J. Neurosci. 5(10):2732-2743; Tsuji, Morasso, Goto, Ito
1995, Biol. Cybern. 72:475-485, "Human hand impedance characteristics during maintained
posture"). shellguide takes 400 N/m and 15 N s/m; the wrist's rotational values are of the
order of 1 N m/rad (2 N m/rad and 0.05 N m s/rad here).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, NonNegativeInt

from shellguide.hand.paths import WorldPathSpec
from shellguide.model.robot_file import NonNegativeNumber, PositiveNumber, _Strict

__all__ = ["EncoderSpec", "HandSpec", "PhysicsSpec", "RenderSpec", "ServoSpec"]


class ServoSpec(_Strict):
    """The joint actuators: velocity servos ``tau = kv (qdot_cmd - qdot)``, saturated.

    ``kv`` (N m s/rad) and ``force_limit`` (N m) are one value for every joint or one per
    joint; ``armature`` (kg m^2) is the reflected rotor inertia added to each joint;
    ``joint_damping`` (N m s/rad) is the joints' friction.
    """

    kv: PositiveNumber | list[PositiveNumber] = 50.0
    force_limit: PositiveNumber | list[PositiveNumber] = 150.0
    armature: NonNegativeNumber | list[NonNegativeNumber] = 0.05
    joint_damping: NonNegativeNumber = 0.0


class HandSpec(_Strict):
    """The person's hand: a spring-damper between a mocap body (on the path) and the shell.

    Translation: ``stiffness`` (N/m), ``damping`` (N s/m). Rotation (only where the path
    holds the shell's orientation: a rotation input, ``hold_rotation`` or a world path's
    ``hold_orientation``): ``rotational_stiffness`` (N m/rad), ``rotational_damping``.
    """

    stiffness: PositiveNumber = 400.0
    damping: NonNegativeNumber = 15.0
    rotational_stiffness: NonNegativeNumber = 2.0
    rotational_damping: NonNegativeNumber = 0.05


class EncoderSpec(_Strict):
    """The shell encoders: Gaussian noise (standard deviation) and quantisation step.

    Translation in m, rotation in rad; 0 turns each off. ``seed`` makes the noise repeatable
    (every method of a comparison sees the same noise sequence).
    """

    noise_translation: NonNegativeNumber = 0.0
    noise_rotation: NonNegativeNumber = 0.0
    resolution_translation: NonNegativeNumber = 0.0
    resolution_rotation: NonNegativeNumber = 0.0
    seed: NonNegativeInt = 0


class RenderSpec(_Strict):
    """Offscreen pictures of the run: ``frames`` evenly spaced frames (0: none)."""

    frames: NonNegativeInt = 0
    width: int = Field(default=480, ge=16, le=4096)
    height: int = Field(default=360, ge=16, le=4096)
    distance: PositiveNumber = 1.5
    azimuth: float = 135.0
    elevation: float = -20.0


class PhysicsSpec(_Strict):
    """The ``physics:`` block of a scenario (docs/physics.md).

    ``timestep`` is MuJoCo's step (s); the scenario's ``dt`` (the control period) must be an
    integer multiple of it. ``paths`` gives a shell a world-coordinate hand path instead of
    its ``inputs`` entry (eq. 30). ``divergence_speed`` (m/s or rad/s) on any joint stops a
    run as diverged, as does a NaN in MuJoCo's state.
    """

    timestep: PositiveNumber = 0.0005
    integrator: Literal["implicitfast", "euler"] = "implicitfast"
    servo: ServoSpec = Field(default_factory=ServoSpec)
    hand: HandSpec = Field(default_factory=HandSpec)
    encoders: EncoderSpec = Field(default_factory=EncoderSpec)
    paths: dict[str, WorldPathSpec] = Field(default_factory=dict)
    render: RenderSpec = Field(default_factory=RenderSpec)
    divergence_speed: PositiveNumber = 1e3
