"""The person, the shell springs and the robot in one MuJoCo simulation (docs/physics.md).

* :mod:`shellguide.scenarios.physics_spec`: the scenario's ``physics:`` block (no MuJoCo needed);
* :mod:`shellguide.physics.model`: the MJCF of :mod:`shellguide.model.export` plus each shell's
  passive mechanism (springs, dampers, stops), velocity servos and the hand's mocap bodies;
* :mod:`shellguide.physics.hand`: the hand impedance between a mocap body and its shell;
* :mod:`shellguide.physics.physics_runner`: the control loop (physics at a finer step than control);
* :mod:`shellguide.physics.physics_metrics`: interaction force, work, time at the stops, energy;
* :mod:`shellguide.physics.render`: offscreen pictures (EGL or OSMesa);
* :mod:`shellguide.results.dispatch`: ``simulation: kinematic | physics`` for the CLI.

Importing this package does not import MuJoCo (the modules that need it do) and changes nothing
in the process: :func:`prefer_offscreen_rendering` is what the command line calls first.
"""

import os as _os

from shellguide.scenarios.physics_spec import PhysicsSpec

__all__ = ["PhysicsSpec", "prefer_offscreen_rendering"]


def prefer_offscreen_rendering() -> None:
    """Without a display (no ``DISPLAY``) and without ``MUJOCO_GL`` set, set ``MUJOCO_GL=egl``.

    MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, so this must run before: the
    command line (:func:`shellguide.cli.main`) calls it on start, so that ``--render`` works
    offscreen (docs/physics.md). An explicit ``MUJOCO_GL`` always wins.
    """
    if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
        _os.environ["MUJOCO_GL"] = "egl"
